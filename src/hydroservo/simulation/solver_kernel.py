"""Compiled core of the Rosenbrock solver (numba, nopython, cached).

Everything here is plain numba on float64 arrays.  The public entry point is
:func:`integrate`; :mod:`hydroservo.simulation.solver` wraps it for Python
callers.  ``integrate`` has an explicit signature (:data:`.solver_types.KERNEL_SIGNATURE`)
in which the model's functions are first-class function types (:mod:`.solver_types`), so it
is compiled once for every model and loaded from numba's on-disk cache by later
processes.  Importing this module is what loads (or, the very first time,
compiles) the kernel.

Method: L-stable, stiffly accurate Rosenbrock methods in Hairer & Wanner's
transformed form with embedded error estimate and continuous output; the
coefficients and their sources are in :mod:`.solver_tableaus` (Rodas5P of
Steinebach 2023 by default, Rodas4 of Hairer & Wanner).  Here: the Rosenbrock step, its
error norm and step-size controllers (PI and predictive) and the integration loop.  The
pieces shared with the BDF kernel (:mod:`.solver_bdf`) are modules of their own:
linear algebra (:mod:`.solver_linalg`), Jacobian (:mod:`.solver_jacobian`), initial step
and restarts (:mod:`.solver_control`), dense output and result buffers
(:mod:`.solver_output`), event location (:mod:`.solver_events`), status codes and stats
slots (:mod:`.solver_status`).

Linear algebra: ``W = I/(h*gamma) - J`` is inverted once per step attempt
(hand-written Gauss-Jordan with partial pivoting, :func:`.solver_linalg.gj_invert`) and
reused for every stage; ``J`` is reused after a rejected step.  See the timings in
:mod:`.solver_linalg` for why this beats a triangular-solve LU here.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from .solver_control import EPS, first_nonfinite, restart_segment, start_run, worst
from .solver_events import first_event, same_signs
from .solver_jacobian import jacobian, typical
from .solver_linalg import FASTMATH, factor_any, linear_algebra_buffers, matvec_row, solve_arrow
from .solver_output import dense, result_arrays
from .solver_status import (
    MAX_STEPS,
    NON_FINITE,
    OK,
    ST_EVENT_EVALS,
    ST_EVENTS,
    ST_JAC,
    ST_LU,
    ST_REJECTED,
    ST_RESTARTS,
    ST_RHS,
    ST_STEPS,
    STEP_UNDERFLOW,
    STOPPED,
)
from .solver_types import KERNEL_SIGNATURE, model_functions

# step-size factors of the Rosenbrock controllers (safety factor, smallest and largest change)
_SAFE = 0.9
_FACMIN = 0.2
_FACMAX = 6.0
#: the first step after a state event is at most this multiple of the step that found it
_EVENT_RESTART_GROWTH = 3.0


@nb.njit(cache=True, _nrt=False, error_model="numpy", fastmath=FASTMATH)
def _ros_step(rhs, t, y, p, h, t_cap, f0, ft, Winv, A, C, c, d, m, U, ytmp, ftmp, ynew, nb_, bs, zbuf):
    """One Rosenbrock step with W^-1 given. Writes y_1 to ynew. Returns rhs calls.

    The channel's sizes (6-12 states) get a copy compiled for that constant size (as
    :func:`.solver_linalg.gj_invert`): unrolled state loops without run-time overlap checks, ~0.13 us of
    ~0.7 us less per step at 8-9 states.  The results agree to rounding, not bitwise: the
    compiler fuses a different set of multiply-adds (``contract``) in the unrolled code.
    Other sizes, and the bordered ("arrow") solve, use the general code."""
    n = y.size
    if nb_ == 0:
        if n == 8:
            return _ros_step_n(8, rhs, t, y, p, h, t_cap, f0, ft, Winv, A, C, c, d, m, U, ytmp, ftmp, ynew, 0, 1, zbuf)
        if n == 9:
            return _ros_step_n(9, rhs, t, y, p, h, t_cap, f0, ft, Winv, A, C, c, d, m, U, ytmp, ftmp, ynew, 0, 1, zbuf)
        if n == 10:
            return _ros_step_n(10, rhs, t, y, p, h, t_cap, f0, ft, Winv, A, C, c, d, m, U, ytmp, ftmp, ynew, 0, 1, zbuf)
        if n == 11:
            return _ros_step_n(11, rhs, t, y, p, h, t_cap, f0, ft, Winv, A, C, c, d, m, U, ytmp, ftmp, ynew, 0, 1, zbuf)
        if n == 12:
            return _ros_step_n(12, rhs, t, y, p, h, t_cap, f0, ft, Winv, A, C, c, d, m, U, ytmp, ftmp, ynew, 0, 1, zbuf)
        if n == 7:
            return _ros_step_n(7, rhs, t, y, p, h, t_cap, f0, ft, Winv, A, C, c, d, m, U, ytmp, ftmp, ynew, 0, 1, zbuf)
        if n == 6:
            return _ros_step_n(6, rhs, t, y, p, h, t_cap, f0, ft, Winv, A, C, c, d, m, U, ytmp, ftmp, ynew, 0, 1, zbuf)
    return _ros_step_n(n, rhs, t, y, p, h, t_cap, f0, ft, Winv, A, C, c, d, m, U, ytmp, ftmp, ynew, nb_, bs, zbuf)


@nb.njit(cache=True, _nrt=False, error_model="numpy", fastmath=FASTMATH, inline="always")
def _ros_step_n(n, rhs, t, y, p, h, t_cap, f0, ft, Winv, A, C, c, d, m, U, ytmp, ftmp, ynew, nb_, bs, zbuf):
    """:func:`_ros_step` for ``n`` states.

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
def _error_norm(U, e, y, ynew, rtol, atol, errvec):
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


@nb.njit(KERNEL_SIGNATURE, cache=True, error_model="numpy")
def integrate(
    rhs_at,
    jac_at,
    use_jac,
    color_ptr,
    color_cols,
    pattern,
    dfdt_at,
    time_mode,
    events_at,
    n_events,
    directions,
    handler_at,
    t0,
    t1,
    y0,
    p,
    t_eval,
    rtol,
    atol,
    h_max,
    h_init,
    max_steps,
    tstops,
    max_events,
    A,
    C,
    c,
    d,
    m,
    e,
    H,
    gamma,
    order,
    error_order,
    controller,
    arrow_nb,
    arrow_bs,
):
    """Integrate y' = rhs(t, y, p) from t0 to t1 (t1 > t0); see solver.solve for the contract."""
    rhs, jac, dfdt, events, handler = model_functions(rhs_at, jac_at, dfdt_at, events_at, handler_at)
    n = y0.size
    s = c.size
    nq = H.shape[0]
    n_out = t_eval.size
    n_stops = tstops.size

    out, stats, ev_t, ev_idx, ev_dir = result_arrays(n_out, n, max_events)
    n_ev = 0

    y = y0.copy()
    t = t0
    f0 = np.empty(n)
    J, W, piv, row, tP, tQ, zbuf = linear_algebra_buffers(n, arrow_nb, arrow_bs)
    ft = np.zeros(n)
    U = np.empty((s, n))
    K = np.empty((nq, n))
    ytmp = np.empty(n)
    ftmp = np.empty(n)
    ynew = np.empty(n)
    yrow = np.empty((1, n))  # one-row buffers for the dense output (dense writes rows)
    yint = yrow[0]
    yevrow = np.empty((1, n))
    yev = yevrow[0]
    errvec = np.zeros(n)
    dlt = np.empty(n)
    ne = max(n_events, 1)
    g0 = np.zeros(ne)
    g1 = np.zeros(ne)
    gbuf = np.zeros(ne)
    gbuf2 = np.zeros(ne)
    typ = np.empty(n)
    typical(rtol, atol, typ)

    k_ctrl = error_order + 1.0
    beta1 = 0.7 / k_ctrl
    beta2 = 0.4 / k_ctrl
    err_t = _SAFE**k_ctrl  # the PI controller's target error (see below)
    dt_scale = abs(t1 - t0)

    ie, ks = start_run(t_eval, tstops, t0, y, out)

    status = OK
    fail_comp = -1
    restart = True
    need_jac = True
    first_segment = True
    reject_prev = False
    nonfinite_prev = False
    errold = 1.0
    h = 0.0
    hs = 0.0
    hacc = 0.0
    erracc = 1.0
    n_acc_seg = 0
    inv_k = 1.0 / k_ctrl
    t_seg_start = t0
    n_attempts = 0
    h_event = 0.0  # size of the step that ended at a state event (0: the last restart was not one)

    while t < t1:
        is_stop = ks < n_stops and tstops[ks] < t1
        t_seg_end = tstops[ks] if is_stop else t1
        # stage times of a step that lands on a tstop stay strictly before it, so
        # a right-continuous input (new value for t >= tstop) is never seen early
        t_cap = np.nextafter(t_seg_end, -np.inf) if is_stop else np.inf

        if restart:
            h, bad = restart_segment(rhs, events, n_events, t, y, p, f0, g0, stats, first_segment, h_init,
                                     h_max, rtol, atol, order, t_seg_end - t, ytmp, ftmp)
            if h_event > 0.0:
                # after a state event, no more than _EVENT_RESTART_GROWTH x the step that found it:
                # Hairer's estimate, made for a start from rest, guessed 4-16x too long there
                h = min(h, _EVENT_RESTART_GROWTH * h_event)
                h_event = 0.0
            if bad >= 0:
                status = NON_FINITE
                fail_comp = bad
                break
            first_segment = False
            errold = 1.0
            n_acc_seg = 0
            reject_prev = False
            need_jac = True
            t_seg_start = t
            stats[ST_RESTARTS] += 1
            restart = False

        if need_jac:
            stats[ST_RHS] += jacobian(
                rhs, jac, use_jac, dfdt, time_mode, t, y, p, f0, J, ft, typ, t_seg_start, t_cap, dt_scale, ytmp, ftmp,
                dlt, color_ptr, color_cols, pattern,
            )
            stats[ST_JAC] += 1
            need_jac = False
            jbad = False
            for i in range(n):
                for j in range(n):
                    if not math.isfinite(J[i, j]):
                        jbad = True
                        fail_comp = i
                        break
                if jbad:
                    break
            if not jbad:
                bad = first_nonfinite(ft)
                if bad >= 0:
                    jbad = True
                    fail_comp = bad
            if jbad:
                status = NON_FINITE
                break

        # step size for this attempt
        dist = t_seg_end - t
        hs = min(h, h_max)
        land = False
        if dist <= hs or t + hs >= t_seg_end or (dist <= 1.01 * hs and dist <= h_max * (1.0 + 1e-6)):
            # land exactly (stretching the step by at most 1 %, not beyond h_max but for rounding)
            hs = dist
            land = True
        elif 2.0 * hs > dist:
            # two equal steps rather than a long one and a sliver
            hs = 0.5 * dist
        if land and not (dist > 10.0 * EPS * abs(t_seg_end)):
            # the stop is within rounding of t (e.g. an event just before it):
            # step onto it without integrating
            t = t_seg_end
            while ie < n_out and t_eval[ie] <= t:
                for k in range(n):
                    out[ie, k] = y[k]
                ie += 1
            if is_stop:
                ks += 1
                action = handler(t, y, p, -ks, 0)
                if action != 0:
                    status = STOPPED
                    break
                restart = True
                continue
            break
        if not (hs > 10.0 * EPS * abs(t)) or hs < 1e-300:
            if nonfinite_prev:
                status = NON_FINITE
            else:
                status = STEP_UNDERFLOW
                if n_attempts > 0:
                    fail_comp = worst(errvec)  # the component that limits the step
            break
        n_attempts += 1
        if n_attempts > max_steps:
            status = MAX_STEPS
            fail_comp = worst(errvec) if n_attempts > 1 else -1
            break

        stats[ST_LU] += 1
        if not factor_any(J, hs, gamma, W, piv, row, arrow_nb, arrow_bs, tP, tQ):
            stats[ST_REJECTED] += 1
            h = 0.25 * hs
            reject_prev = True
            continue
        stats[ST_RHS] += _ros_step(rhs, t, y, p, hs, t_cap, f0, ft, W, A, C, c, d, m, U, ytmp, ftmp, ynew,
                                   arrow_nb, arrow_bs, zbuf)
        err = _error_norm(U, e, y, ynew, rtol, atol, errvec)
        bad = first_nonfinite(ynew)
        if bad >= 0 or not math.isfinite(err):
            stats[ST_REJECTED] += 1
            fail_comp = bad if bad >= 0 else worst(errvec)
            nonfinite_prev = True
            h = 0.25 * hs
            reject_prev = True
            continue

        if err > 1.0:
            stats[ST_REJECTED] += 1
            fail_comp = worst(errvec)
            nonfinite_prev = False
            h = hs * max(_FACMIN, _SAFE * err ** (-1.0 / k_ctrl))
            reject_prev = True
            continue

        # ---- accepted -------------------------------------------------------
        nonfinite_prev = False
        t_new = t_seg_end if land else t + hs
        if n_events > 0 or (ie < n_out and t_eval[ie] <= t_new):
            for q in range(nq):
                for k in range(n):
                    K[q, k] = 0.0
                for j in range(s):
                    hqj = H[q, j]
                    if hqj != 0.0:
                        for k in range(n):
                            K[q, k] += hqj * U[j, k]

        # state events
        ev_k, ev_dirn, th_ev = first_event(events, n_events, directions, t, hs, t_new, y, ynew, K, p, g0, g1,
                                           yrow, gbuf, stats, 0)

        if ev_k >= 0:
            # end the step at the crossing: state from a re-integration of the
            # shortened step when it agrees with the dense output about which side
            # of every switching surface it is on, else from the dense output
            if th_ev >= 1.0:
                t_ev = t_new
                for k in range(n):
                    yev[k] = ynew[k]
            else:
                t_ev = t + th_ev * hs
                if not (t_ev > t):
                    t_ev = np.nextafter(t, np.inf)
                dense(th_ev, y, ynew, K, yevrow, 0)
                he = t_ev - t
                stats[ST_LU] += 1
                if he > 10.0 * EPS * abs(t) and factor_any(J, he, gamma, W, piv, row, arrow_nb, arrow_bs, tP, tQ):
                    # yint <- re-integrated state at t_ev (ynew is kept for the dense output)
                    stats[ST_RHS] += _ros_step(
                        rhs, t, y, p, he, t_cap, f0, ft, W, A, C, c, d, m, U, ytmp, ftmp, yint, arrow_nb, arrow_bs, zbuf
                    )
                    err_e = _error_norm(U, e, y, yint, rtol, atol, errvec)
                    if math.isfinite(err_e) and err_e <= 1.0 and first_nonfinite(yint) < 0:
                        events(t_ev, yev, p, gbuf)
                        events(t_ev, yint, p, gbuf2)
                        stats[ST_EVENT_EVALS] += 2
                        if same_signs(gbuf2, gbuf, n_events, ev_k, g0[ev_k]):
                            for k in range(n):
                                yev[k] = yint[k]
            # outputs inside the shortened step
            while ie < n_out and t_eval[ie] <= t_ev:
                if t_eval[ie] == t_ev:
                    for k in range(n):
                        out[ie, k] = yev[k]
                else:
                    dense((t_eval[ie] - t) / hs, y, ynew, K, out, ie)
                ie += 1
            stats[ST_STEPS] += 1
            t = t_ev
            for k in range(n):
                y[k] = yev[k]
            if n_ev < max_events:
                ev_t[n_ev] = t_ev
                ev_idx[n_ev] = ev_k
                ev_dir[n_ev] = ev_dirn
            n_ev += 1
            stats[ST_EVENTS] += 1
            action = handler(t, y, p, ev_k, ev_dirn)
            h_event = hs
            if action != 0:
                status = STOPPED
                break
            if is_stop and t == t_seg_end:
                ks += 1
                action = handler(t, y, p, -ks, 0)
                if action != 0:
                    status = STOPPED
                    break
            restart = True
            continue

        # no event: outputs in (t, t_new]
        while ie < n_out and t_eval[ie] <= t_new:
            if t_eval[ie] == t_new:
                for k in range(n):
                    out[ie, k] = ynew[k]
            else:
                dense((t_eval[ie] - t) / hs, y, ynew, K, out, ie)
            ie += 1

        stats[ST_STEPS] += 1
        t = t_new
        for k in range(n):
            y[k] = ynew[k]

        if controller == 1:
            # predictive controller (Gustafsson 1994; Hairer & Wanner II, IV.8, eq. 8.21;
            # the step-size rule of RODAS): h_new = h / max(fac, fac_gus)
            fac = err**inv_k / _SAFE
            fac = min(1.0 / _FACMIN, max(1.0 / _FACMAX, fac))
            if n_acc_seg > 0:
                facgus = (hacc / hs) * (err * err / erracc) ** inv_k / _SAFE
                facgus = min(1.0 / _FACMIN, max(1.0 / _FACMAX, facgus))
                fac = max(fac, facgus)
            h = hs / fac
            if reject_prev and h > hs:
                h = hs
            hacc = hs
            erracc = max(1e-2, err)
            n_acc_seg += 1
        else:
            # PI step-size controller (Gustafsson 1991; Hairer & Wanner II, IV.8, eq. 8.20) on
            # the error relative to the elementary controller's target err_t = SAFE^k (the
            # err at which h * SAFE * err^(-1/k) keeps h): in steady state err -> err_t.
            # Written as h * SAFE * err^(-beta1) * errold^beta2 the fixed point would be
            # SAFE^(1/(beta1 - beta2)) = SAFE^(k/0.3) = 0.17 at k = 5, a third of err_t:
            # ~15 % more steps than the tolerance asks for (docs/solver.md).
            if err == 0.0:
                fac = _FACMAX
            else:
                fac = (err_t / err) ** beta1 * (errold / err_t) ** beta2
            fac = min(1.0 if reject_prev else _FACMAX, max(_FACMIN, fac))
            h = hs * fac
        errold = max(err, 1e-4)
        reject_prev = False

        if land:
            if is_stop:
                ks += 1
                action = handler(t, y, p, -ks, 0)
                if action != 0:
                    status = STOPPED
                    break
                restart = True
                continue
            break  # reached t1

        rhs(t, y, p, f0)
        stats[ST_RHS] += 1
        bad = first_nonfinite(f0)
        if bad >= 0:
            status = NON_FINITE
            fail_comp = bad
            break
        need_jac = True
        if n_events > 0:
            for k in range(n_events):
                g0[k] = g1[k]

    for i in range(ie, n_out):
        for k in range(n):
            out[i, k] = np.nan
    if status == OK or status == STOPPED:
        fail_comp = -1
    return out, ie, t, y, status, fail_comp, hs, stats, ev_t, ev_idx, ev_dir, n_ev
