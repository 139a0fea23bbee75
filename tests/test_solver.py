"""Tests of the compiled Rosenbrock solver (hydroservo.simulation.solver)."""

from __future__ import annotations

import math
import os
import subprocess
import sys
import textwrap

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.linalg import expm

from hydroservo.errors import CalculationError, InputError
from hydroservo.simulation import (
    MAX_STEPS,
    NON_FINITE,
    OK,
    STEP_UNDERFLOW,
    STOPPED,
    column_groups,
    continue_at_event,
    events_function,
    handler_function,
    jac_function,
    rhs_function,
    dfdt_function,
    solve,
    solve_scipy,
)

METHODS = ["rodas5p", "rodas4"]


# --- models ------------------------------------------------------------------


@rhs_function
def linear_rhs(t, y, p, d):
    # p holds the n x n matrix row by row
    n = y.size
    for i in range(n):
        s = 0.0
        for j in range(n):
            s += p[i * n + j] * y[j]
        d[i] = s


@jac_function
def linear_jac(t, y, p, J):
    n = y.size
    for i in range(n):
        for j in range(n):
            J[i, j] = p[i * n + j]


@rhs_function
def vdp_rhs(t, y, p, d):
    d[0] = y[1]
    d[1] = p[0] * (1.0 - y[0] * y[0]) * y[1] - y[0]


@rhs_function
def robertson_rhs(t, y, p, d):
    r1 = 0.04 * y[0]
    r2 = 1e4 * y[1] * y[2]
    r3 = 3e7 * y[1] * y[1]
    d[0] = -r1 + r2
    d[1] = r1 - r2 - r3
    d[2] = r3


@rhs_function
def smooth_rhs(t, y, p, d):
    # non-autonomous, nonlinear, mildly stiff
    d[0] = -2.0 * y[0] + y[1] * y[1] + math.sin(3.0 * t)
    d[1] = y[0] - y[1] - 0.5 * y[1] ** 3 + math.cos(t)


@dfdt_function
def smooth_dfdt(t, y, p, ft):
    ft[0] = 3.0 * math.cos(3.0 * t)
    ft[1] = -math.sin(t)


def smooth_py(t, y):
    return [-2 * y[0] + y[1] ** 2 + np.sin(3 * t), y[0] - y[1] - 0.5 * y[1] ** 3 + np.cos(t)]


@rhs_function
def step_input_rhs(t, y, p, d):
    # u = 1 on [p[2], p[3]), else 0 (right-continuous steps at the tstops)
    u = 1.0 if (t >= p[2] and t < p[3]) else 0.0
    seg = int(p[0])
    if seg < 2 and t >= p[2 + seg]:
        p[1] = 1.0  # a step that ends at a tstop looked past it
    d[0] = -y[0] + u


@handler_function
def step_input_handler(t, y, p, index, direction):
    if index < 0:
        k = -index - 1
        p[4 + k] = t
        p[0] = k + 1.0
    return 0


@rhs_function
def ramp_rhs(t, y, p, d):
    d[0] = 1.0


@events_function
def half_event(t, y, p, g):
    g[0] = y[0] - 0.5


@rhs_function
def fall_rhs(t, y, p, d):
    d[0] = y[1]
    d[1] = -p[0]


@events_function
def floor_event(t, y, p, g):
    g[0] = y[0]


@handler_function
def bounce_handler(t, y, p, index, direction):
    if index == 0:
        y[0] = 0.0  # exactly on the surface: g = 0 counts as "not yet left"
        y[1] = -p[1] * y[1]
        p[2] += 1.0
        if p[2] >= 3.0:
            return 1
    return 0


@rhs_function
def thermostat_rhs(t, y, p, d):
    d[0] = 1.0 if p[0] == 1.0 else -1.0


@events_function
def thermostat_events(t, y, p, g):
    # g = 0 marks an inactive switching function
    g[0] = y[0] - 1.0 if p[0] == 1.0 else 0.0
    g[1] = y[0] if p[0] == 0.0 else 0.0


@handler_function
def thermostat_handler(t, y, p, index, direction):
    if index >= 0:
        p[0] = 1.0 - p[0]
    return 0


@rhs_function
def blowup_rhs(t, y, p, d):
    d[0] = y[0] * y[0]


@rhs_function
def nan_after_half_rhs(t, y, p, d):
    d[0] = -1.0 + 0.0 * math.sqrt(0.5 - t)  # NaN for t > 0.5


# --- helpers -----------------------------------------------------------------


def stiff_matrix():
    rng = np.random.default_rng(3)
    lam = np.diag([-1.0, -10.0, -1e3, -1e5])
    blk = np.zeros((6, 6))
    blk[:4, :4] = lam
    blk[4:, 4:] = [[-2.0, 50.0], [-50.0, -2.0]]
    V = np.eye(6) + 0.3 * rng.standard_normal((6, 6))
    return V @ blk @ np.linalg.inv(V)


@pytest.fixture(scope="module")
def vdp_reference():
    te = np.linspace(0.0, 2000.0, 21)
    ref = solve_scipy(vdp_rhs, 0.0, 2000.0, [2.0, 0.0], [1000.0], te, method="Radau", rtol=1e-10, atol=1e-12)
    assert ref.success
    return te, ref.y


@pytest.fixture(scope="module")
def smooth_reference():
    te = np.linspace(0.0, 3.0, 301)
    sol = solve_ivp(smooth_py, (0, 3), [1.0, 0.5], method="DOP853", rtol=1e-13, atol=1e-14, dense_output=True)
    return te, sol.sol(te).T, sol.sol


# --- accuracy ----------------------------------------------------------------


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("analytic_jac", [False, True])
def test_linear_matches_matrix_exponential(method, analytic_jac):
    A = stiff_matrix()
    y0 = np.linspace(1.0, 2.0, 6)
    te = np.linspace(0.0, 2.0, 41)
    r = solve(
        linear_rhs,
        linear_jac if analytic_jac else None,
        0.0,
        2.0,
        y0,
        A.ravel(),
        te,
        rtol=1e-9,
        atol=1e-12,
        autonomous=True,
        method=method,
    )
    assert r.status == OK and r.n_valid == te.size
    exact = np.array([expm(A * t) @ y0 for t in te])
    assert np.max(np.abs(r.y - exact)) < 1e-7 * np.max(np.abs(exact))
    if analytic_jac:
        assert r.n_rhs < r.n_steps * 9  # no finite-difference columns
    assert r.n_jac == r.n_steps  # one Jacobian per accepted step (reused after rejections)


@pytest.mark.parametrize("rtol", [1e-5, 1e-8])
def test_predictive_controller_is_as_accurate(rtol, vdp_reference):
    """controller="predictive" (Gustafsson's step-size rule, as in RODAS) meets the same
    accuracy as the default PI controller: the stiff linear system against its matrix
    exponential, and Van der Pol (mu = 1000) against Radau at rtol 1e-10."""
    A = stiff_matrix()
    y0 = np.linspace(1.0, 2.0, 6)
    te = np.linspace(0.0, 2.0, 41)
    exact = np.array([expm(A * t) @ y0 for t in te])
    errs = {}
    for ctl in ("pi", "predictive"):
        r = solve(linear_rhs, linear_jac, 0.0, 2.0, y0, A.ravel(), te, rtol=rtol, atol=rtol * 1e-3,
                  autonomous=True, controller=ctl)
        assert r.status == OK
        errs[ctl] = np.max(np.abs(r.y - exact)) / np.max(np.abs(exact))
    assert errs["predictive"] < 100 * rtol
    assert errs["predictive"] < 10 * errs["pi"]
    tv, yv = vdp_reference
    r = solve(vdp_rhs, None, 0.0, 2000.0, [2.0, 0.0], [1000.0], tv, rtol=rtol, atol=rtol, autonomous=True,
              controller="predictive")
    assert r.status == OK
    assert np.max(np.abs(r.y[:, 0] - yv[:, 0])) < 1e3 * rtol
    with pytest.raises(InputError):
        solve(vdp_rhs, None, 0.0, 1.0, [2.0, 0.0], [1000.0], controller="nope")


def test_sparse_finite_difference_jacobian_groups_columns():
    A = stiff_matrix()
    S = np.zeros((6, 6), bool)
    for k in range(0, 6, 2):
        S[k : k + 2, k : k + 2] = True
    A = np.where(S, A, 0.0)  # three decoupled 2 x 2 blocks
    groups = column_groups(S)
    assert groups[0].size - 1 == 2  # two rhs calls per Jacobian instead of six
    y0 = np.linspace(1.0, 2.0, 6)
    te = np.linspace(0.0, 1.0, 11)
    dense = solve(linear_rhs, None, 0.0, 1.0, y0, A.ravel(), te, rtol=1e-9, atol=1e-12, autonomous=True)
    sparse = solve(linear_rhs, None, 0.0, 1.0, y0, A.ravel(), te, rtol=1e-9, atol=1e-12, autonomous=True,
                   jac_sparsity=S)
    exact = np.array([expm(A * t) @ y0 for t in te])
    assert sparse.n_jac_groups == 2 and dense.n_jac_groups == 6
    assert sparse.n_rhs < dense.n_rhs
    assert np.max(np.abs(sparse.y - exact)) < 1e-7 * np.max(np.abs(exact))
    # a coupled row forces separate groups for the columns it touches
    S2 = S.copy()
    S2[0, :] = True
    assert column_groups(S2)[0].size - 1 == 6


@pytest.mark.parametrize("method", METHODS)
def test_van_der_pol_stiff_matches_radau(method, vdp_reference):
    te, ref = vdp_reference
    r = solve(vdp_rhs, None, 0.0, 2000.0, [2.0, 0.0], [1000.0], te, rtol=1e-8, atol=1e-10, method=method)
    assert r.status == OK
    assert np.max(np.abs(r.y[:, 0] - ref[:, 0])) < 1e-5
    # stiffness: an explicit method would need ~mu * t1 steps
    assert r.n_steps < 20000


def test_robertson_matches_radau():
    te = np.array([0.0, 1e-3, 1e-1, 1.0, 10.0, 100.0, 1e3, 1e4, 1e5])
    y0 = [1.0, 0.0, 0.0]
    atol = np.array([1e-12, 1e-16, 1e-12])
    r = solve(robertson_rhs, None, 0.0, 1e5, y0, [0.0], te, rtol=1e-9, atol=atol, autonomous=True)
    ref = solve_scipy(robertson_rhs, 0.0, 1e5, y0, [0.0], te, method="Radau", rtol=1e-10, atol=atol * 0.1)
    assert r.status == OK and ref.success
    rel = np.abs(r.y - ref.y) / (np.abs(ref.y) + atol)
    assert np.max(rel[1:]) < 1e-6
    assert np.allclose(r.y.sum(axis=1), 1.0, atol=1e-12)


@pytest.mark.parametrize("method,order", [("rodas5p", 5), ("rodas4", 4)])
def test_fixed_step_order_and_dense_order(method, order):
    # rtol = 1 and a large atol accept every step, so h = h_max throughout
    sol = solve_ivp(smooth_py, (0, 1), [1.0, 0.5], method="DOP853", rtol=1e-13, atol=1e-14, dense_output=True)
    errs, derrs = [], []
    for N in (10, 20, 40):
        h = 1.0 / N
        mid = (np.arange(N) + 0.37) * h
        r = solve(
            smooth_rhs, None, 0.0, 1.0, [1.0, 0.5], [0.0], mid, rtol=1.0, atol=1e3, h_max=h, h_init=h, method=method
        )
        assert r.n_steps == N and r.n_rejected == 0
        errs.append(np.max(np.abs(r.y_final - sol.sol(1.0))))
        derrs.append(np.max(np.abs(r.y - sol.sol(mid).T)))
    rates = np.log2(np.array(errs[:-1]) / np.array(errs[1:]))
    assert np.all(rates > order - 0.6), rates
    drates = np.log2(np.array(derrs[:-1]) / np.array(derrs[1:]))
    assert np.all(drates > order - 1.6), drates  # dense output: Rodas4 order 3, Rodas5P order 4


@pytest.mark.parametrize("method,order", [("rodas5p", 5), ("rodas4", 4)])
def test_error_and_work_scale_with_rtol(method, order, smooth_reference):
    te, ref, _ = smooth_reference
    errs, steps = [], []
    tols = [1e-4, 1e-6, 1e-8, 1e-10]
    for tol in tols:
        r = solve(smooth_rhs, None, 0.0, 3.0, [1.0, 0.5], [0.0], te, rtol=tol, atol=tol, method=method)
        assert r.status == OK
        errs.append(np.max(np.abs(r.y - ref)))
        steps.append(r.n_steps)
    errs, steps = np.array(errs), np.array(steps)
    assert np.all(np.diff(errs) < 0) and np.all(np.diff(steps) > 0)
    # tolerance proportionality: error ~ rtol (within a modest factor)
    slope = np.polyfit(np.log10(tols), np.log10(errs), 1)[0]
    assert 0.75 < slope < 1.25, slope
    # steps ~ rtol^(-1/order)
    p_est = -np.polyfit(np.log10(steps), np.log10(tols), 1)[0]
    assert order - 1.5 < p_est < order + 1.5, p_est
    assert np.all(errs < 30 * np.array(tols))


def test_dense_output_costs_no_steps(smooth_reference):
    te, ref, _ = smooth_reference
    few = solve(smooth_rhs, None, 0.0, 3.0, [1.0, 0.5], [0.0], None, rtol=1e-8, atol=1e-8)
    many = solve(smooth_rhs, None, 0.0, 3.0, [1.0, 0.5], [0.0], te, rtol=1e-8, atol=1e-8)
    assert few.n_steps == many.n_steps and few.n_rhs == many.n_rhs
    assert np.max(np.abs(many.y - ref)) < 2e-7
    assert np.array_equal(many.y[-1], many.y_final)


def test_analytic_dfdt_and_autonomous_paths(smooth_reference):
    te, ref, _ = smooth_reference
    fd = solve(smooth_rhs, None, 0.0, 3.0, [1.0, 0.5], [0.0], te, rtol=1e-9, atol=1e-9)
    an = solve(smooth_rhs, None, 0.0, 3.0, [1.0, 0.5], [0.0], te, rtol=1e-9, atol=1e-9, dfdt=smooth_dfdt)
    assert an.n_rhs < fd.n_rhs
    assert np.max(np.abs(an.y - ref)) < 3e-8 and np.max(np.abs(fd.y - ref)) < 3e-8


# --- discontinuities -----------------------------------------------------------


def test_tstops_landed_exactly_and_never_crossed():
    stops = np.array([0.3, 0.7])
    p = np.array([0.0, 0.0, 0.3, 0.7, np.nan, np.nan])
    te = np.array([0.0, 0.1, 0.3, 0.5, 0.7, 0.9, 1.2])
    r = solve(step_input_rhs, None, 0.0, 1.2, [0.0], p, te, rtol=1e-10, atol=1e-12, tstops=stops,
              handler=step_input_handler)
    assert r.status == OK
    assert r.p[4] == 0.3 and r.p[5] == 0.7  # the handler saw the stop times exactly
    assert r.p[1] == 0.0  # no evaluation past a stop before landing on it
    assert r.n_restarts == 3
    y07 = 1.0 - math.exp(-0.4)

    def exact(t):
        if t < 0.3:
            return 0.0
        if t < 0.7:
            return 1.0 - math.exp(-(t - 0.3))
        return y07 * math.exp(-(t - 0.7))

    assert np.max(np.abs(r.y[:, 0] - [exact(t) for t in te])) < 1e-10
    # the scipy reference path honours the same stops
    ref = solve_scipy(step_input_rhs, 0.0, 1.2, [0.0], p, te, method="Radau", rtol=1e-10, atol=1e-12, tstops=stops)
    assert ref.success and np.max(np.abs(ref.y[:, 0] - [exact(t) for t in te])) < 1e-8


# --- events --------------------------------------------------------------------


@pytest.mark.parametrize("method", METHODS)
def test_event_linear_crossing(method):
    te = np.linspace(0.0, 1.0, 11)
    r = solve(ramp_rhs, None, 0.0, 1.0, [0.0], [0.0], te, events=half_event, n_events=1, method=method)
    assert r.status == STOPPED
    assert abs(r.t_final - 0.5) < 1e-12
    assert r.events_logged[0][1:] == (0, 1)
    assert abs(r.y_final[0] - 0.5) < 1e-12
    # rows up to the event time are kept (0.5 itself only if located at or after it)
    assert r.n_valid == np.count_nonzero(te <= r.t_final) and r.n_valid in (5, 6)
    assert np.all(np.isfinite(r.y[: r.n_valid])) and np.all(np.isnan(r.y[r.n_valid :]))
    assert np.allclose(r.y[: r.n_valid, 0], te[: r.n_valid], atol=1e-14)


def test_falling_mass_hits_floor():
    g, h = 9.81, 10.0
    r = solve(fall_rhs, None, 0.0, 5.0, [h, 0.0], [g], None, rtol=1e-8, atol=1e-10, events=floor_event, n_events=1)
    assert r.status == STOPPED
    assert abs(r.t_final - math.sqrt(2 * h / g)) < 1e-12 * 5
    assert abs(r.y_final[1] + math.sqrt(2 * g * h)) < 1e-8


def test_event_direction_filter():
    r = solve(fall_rhs, None, 0.0, 5.0, [1.0, 0.0], [9.81], None, events=floor_event, n_events=1, directions=[1])
    assert r.status == OK and r.n_events == 0


def test_bouncing_ball_handler_changes_state():
    g, e, h = 9.81, 0.8, 1.0
    p = np.array([g, e, 0.0])
    r = solve(fall_rhs, None, 0.0, 10.0, [h, 0.0], p, None, rtol=1e-10, atol=1e-12, events=floor_event,
              n_events=1, directions=[-1], handler=bounce_handler)
    assert r.status == STOPPED and r.p[2] == 3.0
    t1 = math.sqrt(2 * h / g)
    v1 = g * t1
    expected = [t1, t1 + 2 * e * v1 / g, t1 + 2 * e * v1 / g + 2 * e * e * v1 / g]
    assert np.allclose(r.event_t[:3], expected, rtol=0, atol=1e-9)
    assert list(r.event_direction[:3]) == [-1, -1, -1]


def test_mode_switching_through_p():
    te = np.linspace(0.0, 4.4, 23)
    r = solve(thermostat_rhs, None, 0.0, 4.4, [0.5], [1.0], te, events=thermostat_events, n_events=2,
              handler=thermostat_handler)
    assert r.status == OK
    assert np.allclose(r.event_t[: r.n_events], [0.5, 1.5, 2.5, 3.5], atol=1e-12)
    assert list(r.event_index[:4]) == [0, 1, 0, 1]
    s = (te + 0.5) % 2.0
    saw = np.where(s <= 1.0, s, 2.0 - s)  # triangle wave between 0 and 1
    assert np.max(np.abs(r.y[:, 0] - saw)) < 1e-10
    assert r.p[0] == 1.0  # heating again after the 4th switch


def test_continue_handler_records_and_goes_on():
    r = solve(ramp_rhs, None, 0.0, 1.0, [0.0], [0.0], None, events=half_event, n_events=1,
              handler=continue_at_event)
    assert r.status == OK and r.n_events == 1 and abs(r.event_t[0] - 0.5) < 1e-12
    assert abs(r.y_final[0] - 1.0) < 1e-12


def test_event_within_rounding_of_a_tstop():
    stop = float(np.nextafter(0.5, np.inf))
    r = solve(ramp_rhs, None, 0.0, 1.0, [0.0], [0.0], None, events=half_event, n_events=1,
              handler=continue_at_event, tstops=[stop])
    assert r.status == OK and r.n_events == 1
    assert abs(r.y_final[0] - 1.0) < 1e-12


# --- failures --------------------------------------------------------------------


def test_blow_up_is_reported_with_valid_rows_kept():
    te = np.linspace(0.0, 2.0, 21)
    r = solve(blowup_rhs, None, 0.0, 2.0, [1.0], [0.0], te, rtol=1e-6, atol=1e-9, autonomous=True)
    assert r.status in (STEP_UNDERFLOW, NON_FINITE)
    assert not r.success
    assert 0.999 < r.t_final < 1.001  # blow-up of y' = y^2, y(0) = 1 at t = 1
    # every output time the integration passed is kept (t = 0 .. 0.9, and t = 1 if the
    # numerical blow-up came just after it), nothing later
    assert r.n_valid == np.count_nonzero(te <= r.t_final) and r.n_valid in (10, 11)
    valid = r.y[: r.n_valid, 0]
    assert np.all(np.isfinite(valid))
    assert np.allclose(valid[:10], 1.0 / (1.0 - te[:10]), rtol=1e-5)
    assert np.all(np.isnan(r.y[r.n_valid :]))
    assert "t = 0.99" in r.message or "t = 1" in r.message
    assert r.fail_component == 0
    with pytest.raises(CalculationError):
        r.raise_for_status()


def test_non_finite_rhs_is_reported():
    r = solve(nan_after_half_rhs, None, 0.0, 1.0, [1.0], [0.0], np.linspace(0, 1, 11))
    assert r.status == NON_FINITE
    assert 0.49 < r.t_final <= 0.5
    assert r.n_valid == np.count_nonzero(r.t <= r.t_final) and r.n_valid >= 5
    assert np.all(np.isfinite(r.y[: r.n_valid])) and np.all(np.isnan(r.y[r.n_valid :]))
    assert "non-finite" in r.message


def test_max_steps_guard():
    r = solve(vdp_rhs, None, 0.0, 2000.0, [2.0, 0.0], [1000.0], None, max_steps=50)
    assert r.status == MAX_STEPS
    assert r.n_steps + r.n_rejected == 50
    assert 0.0 < r.t_final < 2000.0 and np.all(np.isfinite(r.y_final))
    assert r.n_valid == 1  # only t0


def test_input_validation():
    with pytest.raises(InputError):
        solve(ramp_rhs, None, 1.0, 0.0, [0.0], [0.0])
    with pytest.raises(InputError):
        solve(ramp_rhs, None, 0.0, 1.0, [0.0], [0.0], [0.5, 0.2])
    with pytest.raises(InputError):
        solve(ramp_rhs, None, 0.0, 1.0, [0.0], [0.0], rtol=[1e-6, 1e-6])
    with pytest.raises(InputError):
        solve(ramp_rhs, None, 0.0, 1.0, [0.0], [0.0], events=half_event)
    with pytest.raises(InputError):
        solve(ramp_rhs, None, 0.0, 1.0, [0.0], [0.0], method="euler")


# --- compilation cache -----------------------------------------------------------


def test_second_process_loads_everything_from_cache(tmp_path):
    model = tmp_path / "cache_model.py"
    model.write_text(
        textwrap.dedent(
            """
            import numba as nb
            from hydroservo.simulation import rhs_function

            @rhs_function
            def decay(t, y, p, d):
                for i in range(y.size):
                    d[i] = -p[0] * y[i]
            """
        )
    )
    script = textwrap.dedent(
        """
        import time
        t0 = time.perf_counter()
        import numpy as np
        from hydroservo.simulation import solve
        from hydroservo.simulation import solver_kernel
        from cache_model import decay
        r = solve(decay, None, 0.0, 1.0, np.ones(6), [2.0])
        dt = time.perf_counter() - t0
        assert r.status == 0
        print(sum(solver_kernel.integrate.stats.cache_misses.values()), sum(decay.stats.cache_misses.values()), dt)
        """
    )
    env = dict(os.environ, PYTHONPATH=str(tmp_path) + os.pathsep + os.environ.get("PYTHONPATH", ""))
    runs = []
    for _ in range(2):
        out = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, env=env, timeout=300)
        assert out.returncode == 0, out.stderr
        runs.append(out.stdout.split())
    kernel_misses, model_misses, seconds = runs[1]
    assert int(kernel_misses) == 0 and int(model_misses) == 0
    assert float(seconds) < 5.0  # generous for CI; ~1 s on the development machine


def _arrow_system(nb_, bs, nblk, seed=42):
    """A stable linear system with a bordered block-diagonal matrix (border nb_, nblk blocks
    of bs), stiff in the blocks, and a random initial state."""
    rng = np.random.default_rng(seed)
    n = nb_ + bs * nblk
    A = rng.normal(size=(n, n))
    for k in range(nblk):
        for kk in range(nblk):
            if k != kk:
                A[nb_ + k * bs:nb_ + (k + 1) * bs, nb_ + kk * bs:nb_ + (kk + 1) * bs] = 0.0
    A -= (np.max(np.real(np.linalg.eigvals(A))) + 1.0) * np.eye(n)   # stable
    A[nb_:, nb_:] -= 50.0 * np.eye(n - nb_)                         # and stiff in the blocks
    return A, rng.normal(size=n)


def test_arrow_structured_factorisation_matches_dense_and_expm():
    """A bordered block-diagonal linear system (border 4, three blocks of 3): the Schur-complement
    factorisation gives the dense result to rounding, and both the matrix exponential."""
    nb_, bs = 4, 3
    A, y0 = _arrow_system(nb_, bs, 3)
    te = np.linspace(0.0, 2.0, 11)
    dense = solve(linear_rhs, linear_jac, 0.0, 2.0, y0, A.ravel(), te, rtol=1e-10, atol=1e-12, autonomous=True)
    arrow = solve(linear_rhs, linear_jac, 0.0, 2.0, y0, A.ravel(), te, rtol=1e-10, atol=1e-12, autonomous=True,
                  arrow=(nb_, bs))
    assert arrow.success and dense.success
    assert arrow.n_steps == dense.n_steps
    np.testing.assert_allclose(arrow.y, dense.y, rtol=1e-9, atol=1e-12)
    exact = np.array([expm(A * t) @ y0 for t in te])
    np.testing.assert_allclose(arrow.y, exact, rtol=1e-7, atol=1e-9)
    with pytest.raises(InputError):
        solve(linear_rhs, linear_jac, 0.0, 1.0, y0, A.ravel(), arrow=(4, 4))


# --- the BDF (NDF) kernel ---------------------------------------------------------


@pytest.mark.parametrize("analytic_jac", [False, True])
def test_bdf_linear_matches_matrix_exponential_and_reuses_its_jacobian(analytic_jac):
    A = stiff_matrix()
    y0 = np.linspace(1.0, 2.0, 6)
    te = np.linspace(0.0, 2.0, 41)
    r = solve(linear_rhs, linear_jac if analytic_jac else None, 0.0, 2.0, y0, A.ravel(), te, rtol=1e-9,
              atol=1e-12, method="bdf")
    assert r.status == OK and r.n_valid == te.size
    exact = np.array([expm(A * t) @ y0 for t in te])
    assert np.max(np.abs(r.y - exact)) < 1e-6 * np.max(np.abs(exact))
    # a linear problem: the Jacobian of the start is never replaced (Newton always converges)
    assert r.n_jac == 1
    assert r.n_lu < r.n_steps


def test_bdf_stiff_problems_match_radau(vdp_reference):
    te, ref = vdp_reference
    r = solve(vdp_rhs, None, 0.0, 2000.0, [2.0, 0.0], [1000.0], te, rtol=1e-8, atol=1e-10, method="bdf")
    assert r.status == OK
    assert np.max(np.abs(r.y[:, 0] - ref[:, 0])) < 1e-4
    assert r.n_steps < 20000 and r.n_jac < r.n_steps / 3
    te = np.array([0.0, 1e-3, 1e-1, 1.0, 10.0, 100.0, 1e3, 1e4, 1e5])
    atol = np.array([1e-12, 1e-16, 1e-12])
    r = solve(robertson_rhs, None, 0.0, 1e5, [1.0, 0.0, 0.0], [0.0], te, rtol=1e-9, atol=atol, method="bdf")
    ref = solve_scipy(robertson_rhs, 0.0, 1e5, [1.0, 0.0, 0.0], [0.0], te, method="Radau", rtol=1e-10, atol=atol * 0.1)
    assert r.status == OK and ref.success
    assert np.max((np.abs(r.y - ref.y) / (np.abs(ref.y) + atol))[1:]) < 1e-5
    assert np.allclose(r.y.sum(axis=1), 1.0, atol=1e-11)


def test_bdf_error_falls_with_rtol(smooth_reference):
    te, ref, _ = smooth_reference
    errs = []
    for tol in (1e-4, 1e-6, 1e-8, 1e-10):
        r = solve(smooth_rhs, None, 0.0, 3.0, [1.0, 0.5], [0.0], te, rtol=tol, atol=tol, method="bdf")
        assert r.status == OK
        errs.append(np.max(np.abs(r.y - ref)))
        assert errs[-1] < 100 * tol
    assert np.all(np.diff(errs) < 0)


def test_bdf_tstops_events_and_handlers():
    stops = np.array([0.3, 0.7])
    p = np.array([0.0, 0.0, 0.3, 0.7, np.nan, np.nan])
    te = np.array([0.0, 0.1, 0.3, 0.5, 0.7, 0.9, 1.2])
    r = solve(step_input_rhs, None, 0.0, 1.2, [0.0], p, te, rtol=1e-10, atol=1e-12, tstops=stops,
              handler=step_input_handler, method="bdf")
    assert r.status == OK and r.p[4] == 0.3 and r.p[5] == 0.7 and r.p[1] == 0.0 and r.n_restarts == 3
    y07 = 1.0 - math.exp(-0.4)
    exact = [0.0 if t < 0.3 else (1.0 - math.exp(-(t - 0.3)) if t < 0.7 else y07 * math.exp(-(t - 0.7))) for t in te]
    assert np.max(np.abs(r.y[:, 0] - exact)) < 1e-8
    # an event on the continuous output, then a handler that changes the state
    r = solve(ramp_rhs, None, 0.0, 1.0, [0.0], [0.0], np.linspace(0.0, 1.0, 11), events=half_event, n_events=1,
              method="bdf")
    assert r.status == STOPPED and abs(r.t_final - 0.5) < 1e-12 and abs(r.y_final[0] - 0.5) < 1e-12
    g, e, h = 9.81, 0.8, 1.0
    r = solve(fall_rhs, None, 0.0, 10.0, [h, 0.0], np.array([g, e, 0.0]), None, rtol=1e-10, atol=1e-12,
              events=floor_event, n_events=1, directions=[-1], handler=bounce_handler, method="bdf")
    t1 = math.sqrt(2 * h / g)
    v1 = g * t1
    expected = [t1, t1 + 2 * e * v1 / g, t1 + 2 * e * v1 / g + 2 * e * e * v1 / g]
    assert r.status == STOPPED and np.allclose(r.event_t[:3], expected, rtol=0, atol=1e-8)


def test_bdf_arrow_factorisation_and_failures():
    nb_, bs = 4, 3
    A, y0 = _arrow_system(nb_, bs, 3)
    te = np.linspace(0.0, 2.0, 11)
    dense = solve(linear_rhs, linear_jac, 0.0, 2.0, y0, A.ravel(), te, rtol=1e-10, atol=1e-12, method="bdf")
    arrow = solve(linear_rhs, linear_jac, 0.0, 2.0, y0, A.ravel(), te, rtol=1e-10, atol=1e-12, method="bdf",
                  arrow=(nb_, bs))
    assert dense.success and arrow.success and arrow.n_steps == dense.n_steps
    np.testing.assert_allclose(arrow.y, dense.y, rtol=1e-8, atol=1e-11)
    np.testing.assert_allclose(arrow.y, np.array([expm(A * t) @ y0 for t in te]), rtol=1e-6, atol=1e-8)
    # a blow-up is reported with the valid rows kept, and the step budget is honoured
    r = solve(blowup_rhs, None, 0.0, 2.0, [1.0], [0.0], np.linspace(0.0, 2.0, 21), method="bdf")
    assert r.status in (NON_FINITE, STEP_UNDERFLOW) and 0 < r.n_valid < 21
    assert np.all(np.isfinite(r.y[: r.n_valid])) and np.all(np.isnan(r.y[r.n_valid:]))
    r = solve(vdp_rhs, None, 0.0, 2000.0, [2.0, 0.0], [1000.0], None, max_steps=50, method="bdf")
    assert r.status == MAX_STEPS


def test_direct_call_checks_its_arguments():
    """The kernels are called through their compiled entry point (no per-call type dispatch);
    an array of any other type, layout or rank goes through numba's dispatcher, which converts
    or refuses it: never to the entry point unchecked."""
    import numba as nb
    from numba import types

    from hydroservo.simulation.solver_types import DirectCall

    @nb.njit(types.float64(types.float64[::1], types.int64))
    def pick(y, i):
        return y[i]

    call = DirectCall(pick)
    y = np.arange(1.0, 5.0)
    assert call(y, 2) == 3.0
    dispatched = []

    def spy(*args):
        dispatched.append(args)
        return pick(*args)

    call.dispatcher = spy
    assert call(y, 1) == 2.0 and not dispatched  # the entry point, checked
    for bad in (y[::2], y.astype(np.float32), y.reshape(2, 2), list(y)):
        with pytest.raises(TypeError):
            call(bad, 0)
    assert len(dispatched) == 4


def test_model_functions_reach_the_kernel_by_their_addresses():
    """Every compiled model function goes to the kernel as [c_address, jit_address], looked
    up once per function object: an allocation-free dispatcher, a dispatcher compiled with
    the runtime (both with their jit address, so exceptions come back), a cfunc (no jit
    address).  A wrong signature or a plain object is refused; a function that allocates
    does not compile allocation-free."""
    import numba as nb

    from hydroservo.simulation.solver_types import JAC_SIGNATURE, RHS_SIGNATURE, addresses, no_jac

    @rhs_function(allocation_free=True)
    def decay(t, y, p, d):
        d[0] = -p[0] * y[0]

    a1, a2 = addresses(decay, RHS_SIGNATURE), addresses(decay, RHS_SIGNATURE)
    assert a1 is a2 and a1.dtype == np.int64 and a1[0] > 0 and a1[1] > 0
    assert addresses(ramp_rhs, RHS_SIGNATURE)[1] > 0  # compiled with the runtime: same path
    stand_in = addresses(no_jac, JAC_SIGNATURE)
    assert stand_in[0] == no_jac.address and stand_in[1] == 0
    with pytest.raises(TypeError):
        addresses(no_jac, RHS_SIGNATURE)
    with pytest.raises(TypeError):
        addresses(lambda t, y, p, d: None, RHS_SIGNATURE)
    r = solve(decay, None, 0.0, 1.0, [1.0], [2.0], [0.0, 1.0], rtol=1e-10, atol=1e-12, autonomous=True)
    assert r.y[-1, 0] == pytest.approx(math.exp(-2.0), rel=1e-8)

    @nb.njit
    def lazy(t, y, p, d):  # no signature yet: compiled for the solver's when first passed
        d[0] = -p[0] * y[0]

    r2 = solve(lazy, None, 0.0, 1.0, [1.0], [2.0], [0.0, 1.0], rtol=1e-10, atol=1e-12, autonomous=True)
    np.testing.assert_array_equal(r2.y, r.y)
    with pytest.raises(Exception):
        @rhs_function(allocation_free=True)
        def allocating(t, y, p, d):
            tmp = np.zeros(1)
            d[0] = tmp[0]


def test_exception_in_a_model_function_reaches_the_caller():
    """A model function called through its jit address carries its exception back out of
    the kernel (with or without the reference-counting runtime)."""
    import numba as nb

    @nb.njit
    def fails_late(t, y, p, d):
        if t > 0.5:
            raise ValueError("rhs refused t > 0.5")
        d[0] = -y[0]

    @rhs_function(allocation_free=True)
    def fails_late_nrt_free(t, y, p, d):
        if t > 0.5:
            raise ValueError("allocation-free rhs refused t > 0.5")
        d[0] = -y[0]

    for fn, msg in ((fails_late, "rhs refused"), (fails_late_nrt_free, "allocation-free rhs refused")):
        with pytest.raises(ValueError, match=msg):
            solve(fn, None, 0.0, 1.0, [1.0], [0.0], [0.0, 1.0], autonomous=True)


def test_gauss_jordan_inverse_every_size():
    """The in-place Gauss-Jordan inverse (a copy compiled per constant size for 4-14 states,
    the general loop otherwise) equals numpy's inverse at every size, with row exchanges
    forced by a zero leading pivot, on contiguous arrays and on the corner view the platform's
    Schur complement uses; an exactly singular matrix is reported, not inverted."""
    from hydroservo.simulation.solver_linalg import gj_invert

    rng = np.random.default_rng(3)
    for n in range(1, 18):
        a = rng.standard_normal((n, n)) + 0.5 * n * np.eye(n)
        if n > 1:
            a[0, 0] = 0.0  # the first pivot needs a row exchange
        w = a.copy()
        assert gj_invert(w, np.empty(n, np.int64), np.empty(n))
        np.testing.assert_allclose(w, np.linalg.inv(a), rtol=1e-10, atol=1e-12)
        big = np.zeros((n + 3, n + 3))
        big[:n, :n] = a
        assert gj_invert(big[:n, :n], np.empty(n, np.int64), np.empty(n))
        np.testing.assert_allclose(big[:n, :n], np.linalg.inv(a), rtol=1e-10, atol=1e-12)
        if n > 1:
            s = a.copy()
            s[:, 1] = 0.0  # exactly singular: a zero pivot column
            assert not gj_invert(s, np.empty(n, np.int64), np.empty(n))


def test_scipy_reference_reports_where_it_failed():
    """y' = y^2, y(0) = 1 blows up at t = 1 (y = 1 / (1 - t)): the reference path through
    solve_ivp's t_eval still says where the solver stopped, not the last output time, and
    keeps the outputs before it."""
    import numba as nb

    from hydroservo.simulation.solver_reference import solve_scipy

    @nb.njit
    def blow_up(t, y, p, d):
        d[0] = y[0] * y[0]

    r = solve_scipy(blow_up, 0.0, 2.0, [1.0], np.zeros(1), t_eval=np.linspace(0.0, 2.0, 5), method="RK45",
                    rtol=1e-6, atol=1e-9)
    assert not r.success
    t_stop = float(r.message.rsplit("t = ", 1)[1].rstrip(")"))
    assert 1.0 <= t_stop < 1.0 + 1e-4
    assert r.y[1, 0] == pytest.approx(2.0, rel=1e-5)  # y(0.5) = 1 / (1 - 0.5)
    assert np.isnan(r.y[3:, 0]).all()


def test_cache_guard_clears_kernels_when_any_compiled_source_changes(tmp_path):
    """numba checks a cached function against its own file only; the kernels inline across
    modules, so an edit of layout.py must drop the platform's cached code too."""
    from hydroservo.simulation.cache_guard import PACKAGES, STAMP, ensure_consistent_cache

    for pkg in PACKAGES:
        (tmp_path / pkg / "__pycache__").mkdir(parents=True)
        (tmp_path / pkg / "mod.py").write_text("x = 1\n")
    nbi = tmp_path / "platform" / "__pycache__" / "dynamics_model.rhs-1.py311.nbi"
    nbi.write_bytes(b"index")
    assert ensure_consistent_cache(tmp_path) is True  # no stamp yet: cleared, stamp written
    assert not nbi.exists() and (tmp_path / "simulation" / "__pycache__" / STAMP).is_file()
    nbi.write_bytes(b"index")
    assert ensure_consistent_cache(tmp_path) is False and nbi.exists()  # unchanged sources: kept
    (tmp_path / "simulation" / "mod.py").write_text("x = 2\n")  # e.g. a new parameter in layout
    assert ensure_consistent_cache(tmp_path) is True and not nbi.exists()
