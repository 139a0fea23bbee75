"""The Rosenbrock method's step for the compiled integrator (numba, nopython, cached).

L-stable, stiffly accurate Rosenbrock methods in Hairer & Wanner's transformed form
(*Solving ODEs II*, Sec. IV.7, eq. 7.25) with embedded error estimate and continuous output;
the coefficients and their sources are in :mod:`.solver_tableaus` (Rodas5P of Steinebach
2023 by default, Rodas4 of Hairer & Wanner).  The pieces the driver loop
(:func:`.solver_kernel.integrate`) calls:

* :func:`restart`, :func:`attempt`: the method's state at a (re)start, and one step attempt
  -- the Jacobian when it is due, ``W = I/(h gamma) - J`` factored, the stages, the error
  norm -- returning ``(outcome, err, h, failing component)`` (outcomes: :mod:`.solver_status`);
* :func:`dense_coefficients`, :func:`event_state`: the continuous output ``K = H U`` of an
  accepted step, and the state at an event inside it;
* :func:`next_step`: the step-size controllers after an accepted step (PI and predictive).

``W`` is inverted once per attempt (hand-written Gauss-Jordan, :func:`.solver_linalg.gj_invert`)
and reused for every stage; ``J`` is kept after a rejected step.  The method's own scalars
(previous error, step and acceptance history) live in the float64 vector ``ms``, slots
``MS_*`` below.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from .solver_control import EPS, first_nonfinite, first_nonfinite_row, worst
from .solver_events import same_signs
from .solver_jacobian import jacobian
from .solver_linalg import FASTMATH, combine_rows, factor_any, matvec_row, solve_arrow
from .solver_output import dense
from .solver_status import (
    ACCEPTED,
    FAILED,
    KEEP,
    REJECTED,
    REJECTED_NONFINITE,
    REJECTED_UNSOLVED,
    ST_EVENT_EVALS,
    ST_JAC,
    ST_LU,
    ST_REJECTED,
    ST_RHS,
)

# step-size factors of the controllers (safety factor, smallest and largest change)
_SAFE = 0.9
_FACMIN = 0.2
_FACMAX = 6.0
#: the first step after a state event is at most this multiple of the step that found it
EVENT_RESTART_GROWTH = 3.0

# the method's scalars in ``ms``
MS_NEED_JAC = 0  #: 1: evaluate the Jacobian before the next attempt
MS_REJECT_PREV = 1  #: 1: the last attempt was rejected (no step increase now)
MS_ERR_OLD = 2  #: the previous accepted step's error (PI controller)
MS_H_ACC = 3  #: the previous accepted step (predictive controller)
MS_ERR_ACC = 4  #: its error
MS_N_ACC = 5  #: accepted steps since the (re)start
# the controllers' constants (controller_constants): 1/k, the PI gains, the PI target error
MS_INV_K = 6
MS_BETA1 = 7
MS_BETA2 = 8
MS_ERR_TARGET = 9
N_MS = 10


@nb.njit(cache=True, _nrt=False, error_model="numpy", fastmath=FASTMATH)
def ros_step(rhs, t, y, p, h, t_cap, f0, ft, Winv, A, C, c, d, m, U, ytmp, ftmp, ynew, nb_, bs, zbuf):
    """One Rosenbrock step with W^-1 given. Writes y_1 to ynew. Returns rhs calls.

    The channel's sizes (6-12 states) get a copy compiled for that constant size (as
    :func:`.solver_linalg.gj_invert`): unrolled state loops without run-time overlap checks, ~0.13 us of
    ~0.7 us less per step at 8-9 states.  The results agree to rounding, not bitwise: the
    compiler fuses a different set of multiply-adds (``contract``) in the unrolled code.
    Other sizes, and the bordered ("arrow") solve, use the general code."""
    n = y.size
    if nb_ == 0:
        if n == 8:
            return ros_step_n(8, rhs, t, y, p, h, t_cap, f0, ft, Winv, A, C, c, d, m, U, ytmp, ftmp, ynew, 0, 1, zbuf)
        if n == 9:
            return ros_step_n(9, rhs, t, y, p, h, t_cap, f0, ft, Winv, A, C, c, d, m, U, ytmp, ftmp, ynew, 0, 1, zbuf)
        if n == 10:
            return ros_step_n(10, rhs, t, y, p, h, t_cap, f0, ft, Winv, A, C, c, d, m, U, ytmp, ftmp, ynew, 0, 1, zbuf)
        if n == 11:
            return ros_step_n(11, rhs, t, y, p, h, t_cap, f0, ft, Winv, A, C, c, d, m, U, ytmp, ftmp, ynew, 0, 1, zbuf)
        if n == 12:
            return ros_step_n(12, rhs, t, y, p, h, t_cap, f0, ft, Winv, A, C, c, d, m, U, ytmp, ftmp, ynew, 0, 1, zbuf)
        if n == 7:
            return ros_step_n(7, rhs, t, y, p, h, t_cap, f0, ft, Winv, A, C, c, d, m, U, ytmp, ftmp, ynew, 0, 1, zbuf)
        if n == 6:
            return ros_step_n(6, rhs, t, y, p, h, t_cap, f0, ft, Winv, A, C, c, d, m, U, ytmp, ftmp, ynew, 0, 1, zbuf)
    return ros_step_n(n, rhs, t, y, p, h, t_cap, f0, ft, Winv, A, C, c, d, m, U, ytmp, ftmp, ynew, nb_, bs, zbuf)


@nb.njit(cache=True, _nrt=False, error_model="numpy", fastmath=FASTMATH, inline="always")
def ros_step_n(n, rhs, t, y, p, h, t_cap, f0, ft, Winv, A, C, c, d, m, U, ytmp, ftmp, ynew, nb_, bs, zbuf):
    """:func:`ros_step` for ``n`` states.

    The stage combinations run over the state index innermost (U is row-major, one row per
    stage): independent accumulators the compiler pipelines and vectorises, where a sum over
    the stage index innermost is one dependent chain per state (latency-bound, ~3x slower
    at 8 states).  The order of the additions per state is unchanged."""
    s = c.size
    inv_h = 1.0 / h
    for i in range(s):
        if i == 0:
            for k in range(n):
                ftmp[k] = f0[k]
        else:
            for k in range(n):
                ytmp[k] = y[k]
            for j in range(i):
                a = A[i, j]
                if a != 0.0:
                    for k in range(n):
                        ytmp[k] += a * U[j, k]
            ti = t + c[i] * h
            if ti > t_cap:
                ti = t_cap
            rhs(ti, ytmp, p, ftmp)
        hd = h * d[i]
        for k in range(n):
            ftmp[k] = ftmp[k] + hd * ft[k]
        for j in range(i):
            cij = C[i, j] * inv_h
            if cij != 0.0:
                for k in range(n):
                    ftmp[k] += cij * U[j, k]
        if nb_ > 0:
            solve_arrow(Winv, ftmp, U, i, nb_, bs, zbuf)
        else:
            matvec_row(Winv, ftmp, U, i, n)
    for k in range(n):
        ynew[k] = y[k]
    for j in range(s):
        mj = m[j]
        if mj != 0.0:
            for k in range(n):
                ynew[k] += mj * U[j, k]
    return s - 1


@nb.njit(cache=True, _nrt=False, error_model="numpy")
def error_norm(U, e, y, ynew, rtol, atol, errvec):
    n = y.size
    s = e.size
    for k in range(n):
        errvec[k] = 0.0
    for j in range(s):
        ej = e[j]
        if ej != 0.0:
            for k in range(n):
                errvec[k] += ej * U[j, k]
    tot = 0.0
    for k in range(n):
        sk = atol[k] + rtol[k] * max(abs(y[k]), abs(ynew[k]))
        r = errvec[k] / sk
        errvec[k] = r
        tot += r * r
    return math.sqrt(tot / n)




@nb.njit(cache=True, _nrt=False, error_model="numpy", inline="always")
def controller_constants(k_ctrl, ms):
    """The step-size controllers' constants for an error estimate of order ``k_ctrl - 1``
    (set once per run): 1/k, the PI gains 0.7/k and 0.4/k (Gustafsson 1991) and the PI
    controller's target error SAFE^k (see :func:`next_step`)."""
    ms[MS_INV_K] = 1.0 / k_ctrl
    ms[MS_BETA1] = 0.7 / k_ctrl
    ms[MS_BETA2] = 0.4 / k_ctrl
    ms[MS_ERR_TARGET] = _SAFE**k_ctrl


@nb.njit(cache=True, _nrt=False, error_model="numpy", inline="always")
def restart(ms):
    """The method's state at a (re)start: no error history, a fresh Jacobian due."""
    ms[MS_ERR_OLD] = 1.0
    ms[MS_N_ACC] = 0.0
    ms[MS_REJECT_PREV] = 0.0
    ms[MS_NEED_JAC] = 1.0


@nb.njit(cache=True, _nrt=False, error_model="numpy", inline="always")
def propose(h, h_max, dist, t, t_seg_end):
    """The step to attempt from ``t`` for a proposed ``h``, ``dist`` before the segment end:
    ``(hs, land)``; lands exactly on the end when it is within 1 % (not beyond ``h_max`` but
    for rounding), and takes two equal steps rather than a long one and a sliver."""
    hs = min(h, h_max)
    if dist <= hs or t + hs >= t_seg_end or (dist <= 1.01 * hs and dist <= h_max * (1.0 + 1e-6)):
        return dist, True
    if 2.0 * hs > dist:
        return 0.5 * dist, False
    return hs, False


@nb.njit(cache=True, _nrt=False, error_model="numpy", inline="always")
def attempt(rhs, jac, dfdt, t, y, p, hs, t_cap, t_seg_start, f0, ft, ynew, U, la, tab, jc, wk, rtol, atol, stats,
            ms):
    """One attempt of the step ``hs`` from (t, y) with f0 = f(t, y): ``ynew`` and
    ``(outcome, err, h, component)`` -- the step to try next after a rejection, and the
    component that failed or limits the step (``KEEP``: none to report).  The Jacobian is
    evaluated first when it is due (after an accepted step or a restart; kept after a
    rejection).  Grouped arguments (tuples, unpacked here): ``la`` the linear algebra's
    buffers and shape, ``tab`` the tableau, ``jc`` the Jacobian's settings, ``wk`` work vectors
    (see :func:`.solver_kernel.integrate`)."""
    J, W, piv, row, tP, tQ, zbuf, arrow_nb, arrow_bs = la
    A, C, c, d, m, e, H, gamma = tab
    use_jac, time_mode, color_ptr, color_cols, pattern, typ, dt_scale = jc
    ytmp, ftmp, dlt, errvec = wk
    if ms[MS_NEED_JAC] != 0.0:
        stats[ST_RHS] += jacobian(rhs, jac, use_jac, dfdt, time_mode, t, y, p, f0, J, ft, typ, t_seg_start, t_cap,
                                  dt_scale, ytmp, ftmp, dlt, color_ptr, color_cols, pattern)
        stats[ST_JAC] += 1
        ms[MS_NEED_JAC] = 0.0
        bad = first_nonfinite_row(J)
        if bad < 0:
            bad = first_nonfinite(ft)
        if bad >= 0:
            return FAILED, 0.0, hs, bad
    stats[ST_LU] += 1
    if not factor_any(J, hs, gamma, W, piv, row, arrow_nb, arrow_bs, tP, tQ):
        stats[ST_REJECTED] += 1
        ms[MS_REJECT_PREV] = 1.0
        return REJECTED_UNSOLVED, 0.0, 0.25 * hs, KEEP
    stats[ST_RHS] += ros_step(rhs, t, y, p, hs, t_cap, f0, ft, W, A, C, c, d, m, U, ytmp, ftmp, ynew, arrow_nb,
                              arrow_bs, zbuf)
    err = error_norm(U, e, y, ynew, rtol, atol, errvec)
    bad = first_nonfinite(ynew)
    if bad >= 0 or not math.isfinite(err):
        stats[ST_REJECTED] += 1
        ms[MS_REJECT_PREV] = 1.0
        return REJECTED_NONFINITE, err, 0.25 * hs, bad if bad >= 0 else worst(errvec)
    if err > 1.0:
        stats[ST_REJECTED] += 1
        ms[MS_REJECT_PREV] = 1.0
        return REJECTED, err, hs * max(_FACMIN, _SAFE * err ** (-ms[MS_INV_K])), worst(errvec)
    return ACCEPTED, err, hs, KEEP


@nb.njit(cache=True, _nrt=False, error_model="numpy", inline="always")
def dense_coefficients(H, U, K):
    """K = H U: the coefficient rows of the continuous output of the accepted step."""
    combine_rows(H, U, K, H.shape[0], U.shape[0], False)


@nb.njit(cache=True, _nrt=False, error_model="numpy", inline="always")
def event_state(rhs, events, n_events, t, y, p, hs, th_ev, t_new, ynew, K, ev_k, g0, t_cap, f0, ft, la, tab, U, wk,
                yrow, yevrow, rtol, atol, gbuf, gbuf2, stats):
    """The time of the event found at ``th_ev`` in the accepted step, and the state there
    (into ``yevrow[0]``): from a re-integration of the shortened step when it agrees with the
    dense output about which side of every switching surface it is on, else from the dense
    output.  ``yrow``: a one-row scratch array; ``ynew`` and ``K`` are left for the outputs."""
    J, W, piv, row, tP, tQ, zbuf, arrow_nb, arrow_bs = la
    A, C, c, d, m, e, H, gamma = tab
    ytmp, ftmp, dlt, errvec = wk
    yev = yevrow[0]
    n = y.size
    if th_ev >= 1.0:
        for k in range(n):
            yev[k] = ynew[k]
        return t_new
    t_ev = t + th_ev * hs
    if not (t_ev > t):
        t_ev = np.nextafter(t, np.inf)
    dense(th_ev, y, ynew, K, yevrow, 0)
    he = t_ev - t
    stats[ST_LU] += 1
    if he > 10.0 * EPS * abs(t) and factor_any(J, he, gamma, W, piv, row, arrow_nb, arrow_bs, tP, tQ):
        yint = yrow[0]
        stats[ST_RHS] += ros_step(rhs, t, y, p, he, t_cap, f0, ft, W, A, C, c, d, m, U, ytmp, ftmp, yint, arrow_nb,
                                  arrow_bs, zbuf)
        err_e = error_norm(U, e, y, yint, rtol, atol, errvec)
        if math.isfinite(err_e) and err_e <= 1.0 and first_nonfinite(yint) < 0:
            events(t_ev, yev, p, gbuf)
            events(t_ev, yint, p, gbuf2)
            stats[ST_EVENT_EVALS] += 2
            if same_signs(gbuf2, gbuf, n_events, ev_k, g0[ev_k]):
                for k in range(n):
                    yev[k] = yint[k]
    return t_ev


@nb.njit(cache=True, _nrt=False, error_model="numpy", inline="always")
def next_step(err, hs, controller, ms):
    """The step after an accepted step ``hs`` of error ``err`` (the controllers' constants for the
    method's error order in ``ms``, :func:`controller_constants`).

    * ``controller = 1``: predictive controller (Gustafsson 1994; Hairer & Wanner II, IV.8,
      eq. 8.21; the step-size rule of RODAS): h_new = h / max(fac, fac_gus).
    * ``controller = 0``: PI controller (Gustafsson 1991; Hairer & Wanner II, IV.8, eq. 8.20)
      on the error relative to the elementary controller's target err_t = SAFE^k (the err at
      which h * SAFE * err^(-1/k) keeps h): in steady state err -> err_t.  Written as
      h * SAFE * err^(-beta1) * errold^beta2 the fixed point would be SAFE^(1/(beta1 - beta2))
      = SAFE^(k/0.3) = 0.17 at k = 5, a third of err_t: ~15 % more steps than the tolerance
      asks for (docs/solver.md).
    """
    inv_k = ms[MS_INV_K]
    reject_prev = ms[MS_REJECT_PREV] != 0.0
    if controller == 1:
        fac = err**inv_k / _SAFE
        fac = min(1.0 / _FACMIN, max(1.0 / _FACMAX, fac))
        if ms[MS_N_ACC] > 0.0:
            facgus = (ms[MS_H_ACC] / hs) * (err * err / ms[MS_ERR_ACC]) ** inv_k / _SAFE
            facgus = min(1.0 / _FACMIN, max(1.0 / _FACMAX, facgus))
            fac = max(fac, facgus)
        h = hs / fac
        if reject_prev and h > hs:
            h = hs
        ms[MS_H_ACC] = hs
        ms[MS_ERR_ACC] = max(1e-2, err)
        ms[MS_N_ACC] += 1.0
    else:
        beta1 = ms[MS_BETA1]
        beta2 = ms[MS_BETA2]
        err_t = ms[MS_ERR_TARGET]
        if err == 0.0:
            fac = _FACMAX
        else:
            fac = (err_t / err) ** beta1 * (ms[MS_ERR_OLD] / err_t) ** beta2
        fac = min(1.0 if reject_prev else _FACMAX, max(_FACMIN, fac))
        h = hs * fac
    ms[MS_ERR_OLD] = max(err, 1e-4)
    ms[MS_REJECT_PREV] = 0.0
    return h


@nb.njit(cache=True, _nrt=False, error_model="numpy", inline="always")
def after_step(rhs, t, y, p, f0, stats, ms):
    """After an accepted step that does not end the segment: f0 = f(t, y) for the next step
    and a new Jacobian due.  Returns the first non-finite component of f0 or -1."""
    rhs(t, y, p, f0)
    stats[ST_RHS] += 1
    ms[MS_NEED_JAC] = 1.0
    return first_nonfinite(f0)
