"""The compiled integrator's driver loop (numba, nopython, cached): one loop for every method.

Everything here is plain numba on float64 arrays.  The public entry point is
:func:`integrate`; :mod:`hydroservo.simulation.solver` wraps it for Python callers.
``integrate`` has an explicit signature (:data:`.solver_types.KERNEL_SIGNATURE`) in which the
model's functions arrive as a table of compiled addresses (:mod:`.solver_types`), so it is
compiled once for every model and loaded from numba's on-disk cache by later processes.
Importing this module is what loads (or, the very first time, compiles) the kernel.

The loop owns what does not depend on the method: integration segments between tstops
(landing exactly on each, the model's handler there), the checks on the step size and on
the number of attempts, continuous output at the requested times, state events (located on
the method's continuous output, :mod:`.solver_events`; logged; handled; restarted from), and
the diagnosis of a failed run.  The method supplies its pieces -- the Rosenbrock methods in
:mod:`.solver_rosenbrock` (Rodas5P, Rodas4), the variable-order BDF (NDF) in
:mod:`.solver_bdf` -- each with the same shape: ``restart`` at a (re)start, ``propose`` the
step to attempt, ``attempt`` it (``(outcome, err, h, component)``), the continuous output of
an accepted step, the state at an event inside it, and ``next_step`` (the step-size
controller).  Shared pieces: linear algebra (:mod:`.solver_linalg`), Jacobian
(:mod:`.solver_jacobian`), initial step and restarts (:mod:`.solver_control`), dense output
and result buffers (:mod:`.solver_output`), status codes, attempt outcomes and stats slots
(:mod:`.solver_status`), the packed arguments (:mod:`.solver_options`).

The methods' pieces are inlined into the loop (``inline="always"``), which is compiled without
numba's reference counting (:func:`_drive`; :func:`integrate` allocates): the kernel runs within
noise of the loops written out per method on the platform and the longer servo benchmarks and
2-4 % slower on the shortest (0.5 ms) step cases, with a lower fixed cost per call.  Called as
functions, or inlined into a loop with reference counting (their array views and grouped
arguments each an atomic increment and decrement), the pieces cost 8-10 % of a Rosenbrock step
and 15-18 % of a BDF step.
"""

from __future__ import annotations

import numba as nb
import numpy as np

from . import solver_bdf as bdf
from . import solver_rosenbrock as ros
from .solver_control import EPS, restart_segment, start_run, worst
from .solver_events import first_event
from .solver_jacobian import typical
from .solver_linalg import linear_algebra_buffers
from .solver_options import (
    BDF,
    FN_DFDT,
    FN_EVENTS,
    FN_HANDLER,
    FN_JAC,
    FN_RHS,
    FO_GAMMA,
    FO_H_INIT,
    FO_H_MAX,
    FO_T0,
    FO_T1,
    IO_ARROW_BS,
    IO_ARROW_NB,
    IO_CONTROLLER,
    IO_DENSE_ROWS,
    IO_ERROR_ORDER,
    IO_MAX_EVENTS,
    IO_MAX_STEPS,
    IO_METHOD,
    IO_N_EVENTS,
    IO_ORDER,
    IO_STAGES,
    IO_TIME_MODE,
    IO_USE_JAC,
    ROSENBROCK,
    unpack_tableau,
)
from .solver_output import dense, dense_bdf, result_arrays
from .solver_status import (
    ACCEPTED,
    FAILED,
    KEEP,
    MAX_STEPS,
    NON_FINITE,
    OK,
    REJECTED,
    REJECTED_NONFINITE,
    ST_EVENTS,
    ST_RESTARTS,
    ST_STEPS,
    STEP_UNDERFLOW,
    STOPPED,
)
from .solver_types import KERNEL_SIGNATURE, model_functions


@nb.njit(cache=True, _nrt=False, error_model="numpy", inline="always")
def _outputs(t_eval, ie, t_end, t, h, y, ynew, y_end, Q, bdf_order, out):
    """Output rows at the requested times in (t, t_end] of the accepted step t -> t + h:
    from the continuous output ``Q`` (Rosenbrock coefficients ``K``, or the BDF differences
    when ``bdf_order`` > 0), a time exactly at the end of a Rosenbrock step from ``y_end``.
    Returns the next row to fill."""
    n = y.size
    n_out = t_eval.size
    if bdf_order > 0:
        while ie < n_out and t_eval[ie] <= t_end:
            dense_bdf((t_eval[ie] - t) / h, Q, bdf_order, out[ie])
            ie += 1
        return ie
    while ie < n_out and t_eval[ie] <= t_end:
        if t_eval[ie] == t_end:
            for k in range(n):
                out[ie, k] = y_end[k]
        else:
            dense((t_eval[ie] - t) / h, y, ynew, Q, out, ie)
        ie += 1
    return ie


@nb.njit(cache=True, _nrt=False, error_model="numpy")
def _drive(fn, cfg, la, tab, jc, wk, rs, ev, vec, ros_buf, bdf_buf, p, t_eval, rtol, atol, tstops, out, stats):
    """The driver loop on the arrays :func:`integrate` allocated: ``(rows filled, t, status,
    failing component, last step, events)``; the output table, state, stats and event log
    are filled in place."""
    rhs, jac, dfdt, events, handler = fn
    method, n_events, max_steps, max_events, order, controller, k_ctrl, t0, t1, h_max, h_init = cfg
    ytmp, ftmp, dlt, errvec = wk
    directions, g0, g1, gbuf, gbuf2, ev_t, ev_idx, ev_dir = ev
    y, f0, ft, ynew, yrow, yevrow, ms = vec
    U, K = ros_buf
    D, V, U1, newton_tol = bdf_buf
    A, C, c, d, m, e, H, gamma = tab
    is_bdf = method == BDF
    Q = D if is_bdf else K  # the continuous output the event search reads
    yev = yevrow[0]
    n = y.size
    n_out = t_eval.size
    n_stops = tstops.size
    n_ev = 0
    t = t0
    if not is_bdf:
        ros.controller_constants(k_ctrl, ms)

    ie, ks = start_run(t_eval, tstops, t0, y, out)

    status = OK
    fail_comp = -1
    restart = True
    first_segment = True
    nonfinite_prev = False
    h = 0.0
    hs = 0.0
    err = 1.0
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
                                     h_max, rtol, atol, 1 if is_bdf else order, t_seg_end - t, ytmp, ftmp)
            if h_event > 0.0 and not is_bdf:
                # after a state event, no more than EVENT_RESTART_GROWTH x the step that found it:
                # Hairer's estimate, made for a start from rest, guessed 4-16x too long there
                h = min(h, ros.EVENT_RESTART_GROWTH * h_event)
            h_event = 0.0
            if bad >= 0:
                status = NON_FINITE
                fail_comp = bad
                break
            first_segment = False
            t_seg_start = t
            stats[ST_RESTARTS] += 1
            restart = False
            if is_bdf:
                bdf.restart(rhs, jac, dfdt, t, y, p, f0, h, ft, t_cap, la, jc, wk, D, stats, ms)
            else:
                ros.restart(ms)

        # the step to attempt
        dist = t_seg_end - t
        if is_bdf:
            hs, land = bdf.propose(h, h_max, dist, D, rs, ms)
        else:
            hs, land = ros.propose(h, h_max, dist, t, t_seg_end)
        h = hs
        if land and not (dist > 10.0 * EPS * abs(t_seg_end)):
            # the stop is within rounding of t (e.g. an event just before it):
            # step onto it without integrating.  (The end of a segment -- the tstop's handler and a
            # restart, or t1 -- is written out at each of its three exits: one shared exit at the
            # bottom of the loop made the servo benchmarks 3-5 % slower.)
            t = t_seg_end
            while ie < n_out and t_eval[ie] <= t:
                for k in range(n):
                    out[ie, k] = y[k]
                ie += 1
            if is_stop:
                ks += 1
                if handler(t, y, p, -ks, 0) != 0:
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

        t_new = t_seg_end if land else t + hs
        if is_bdf:
            outcome, err, h, comp = bdf.attempt(rhs, jac, dfdt, p, hs, min(t_new, t_cap), t_cap, t_seg_start, f0, ft,
                                                ynew, D, V, U1, la, jc, wk, rtol, atol, newton_tol, rs, stats, ms)
        else:
            outcome, err, h, comp = ros.attempt(rhs, jac, dfdt, t, y, p, hs, t_cap, t_seg_start, f0, ft, ynew, U, la,
                                                tab, jc, wk, rtol, atol, stats, ms)
        if comp != KEEP:
            fail_comp = comp
        if outcome == FAILED:
            status = NON_FINITE
            break
        if outcome == REJECTED_NONFINITE:
            nonfinite_prev = True
        elif outcome == REJECTED:
            nonfinite_prev = False
        if outcome != ACCEPTED:
            continue

        # ---- accepted -------------------------------------------------------
        nonfinite_prev = False
        if is_bdf:
            bdf.accept(D, V, ms)
            q_order = int(ms[bdf.MS_ORDER])
        else:
            q_order = 0
            if n_events > 0 or (ie < n_out and t_eval[ie] <= t_new):
                ros.dense_coefficients(H, U, K)
        ev_k, ev_dirn, th_ev = first_event(events, n_events, directions, t, hs, t_new, y, ynew, Q, p, g0, g1,
                                           yrow, gbuf, stats, q_order)
        if ev_k >= 0:
            # end the step at the crossing
            if is_bdf:
                t_ev = bdf.event_state(th_ev, t, hs, t_new, ynew, D, ms, yev)
            else:
                t_ev = ros.event_state(rhs, events, n_events, t, y, p, hs, th_ev, t_new, ynew, K, ev_k, g0, t_cap,
                                       f0, ft, la, tab, U, wk, yrow, yevrow, rtol, atol, gbuf, gbuf2, stats)
            ie = _outputs(t_eval, ie, t_ev, t, hs, y, ynew, yev, Q, q_order, out)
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
            h_event = hs
            if handler(t, y, p, ev_k, ev_dirn) != 0:
                status = STOPPED
                break
            if is_stop and t == t_seg_end:
                ks += 1
                if handler(t, y, p, -ks, 0) != 0:
                    status = STOPPED
                    break
            restart = True
            continue

        # no event: outputs in (t, t_new]
        ie = _outputs(t_eval, ie, t_new, t, hs, y, ynew, ynew, Q, q_order, out)
        stats[ST_STEPS] += 1
        t = t_new
        for k in range(n):
            y[k] = ynew[k]
        for k in range(n_events):
            g0[k] = g1[k]

        if land:
            if is_stop:
                ks += 1
                if handler(t, y, p, -ks, 0) != 0:
                    status = STOPPED
                    break
                restart = True
                continue
            break  # reached t1

        if is_bdf:
            h = bdf.next_step(hs, err, D, V, errvec, rs, ms)
        else:
            h = ros.next_step(err, hs, controller, ms)
            bad = ros.after_step(rhs, t, y, p, f0, stats, ms)
            if bad >= 0:
                status = NON_FINITE
                fail_comp = bad
                break

    for i in range(ie, n_out):
        for k in range(n):
            out[i, k] = np.nan
    if status == OK or status == STOPPED:
        fail_comp = -1
    return ie, t, status, fail_comp, hs, n_ev


@nb.njit(KERNEL_SIGNATURE, cache=True, error_model="numpy")
def integrate(functions, options, reals, tableau, color_ptr, color_cols, pattern, directions, y0, p, t_eval, rtol,
              atol, tstops):
    """Integrate y' = rhs(t, y, p) from t0 to t1 (t1 > t0); see solver.solve for the contract.

    Allocates the run's arrays and hands them to the loop (:func:`_drive`, compiled without
    numba's reference counting, so that the views and grouped arguments of the methods'
    inlined pieces cost nothing)."""
    fn = model_functions(functions[FN_RHS], functions[FN_JAC], functions[FN_DFDT], functions[FN_EVENTS],
                         functions[FN_HANDLER])
    method = options[IO_METHOD]
    n_events = options[IO_N_EVENTS]
    max_events = options[IO_MAX_EVENTS]
    arrow_nb = options[IO_ARROW_NB]
    arrow_bs = options[IO_ARROW_BS]
    t0 = reals[FO_T0]
    t1 = reals[FO_T1]
    A, C, c, d, m, e, H = unpack_tableau(tableau, options[IO_STAGES], options[IO_DENSE_ROWS])
    is_bdf = method == BDF
    cfg = (method, n_events, options[IO_MAX_STEPS], max_events, options[IO_ORDER], options[IO_CONTROLLER],
           options[IO_ERROR_ORDER] + 1.0, t0, t1, reals[FO_H_MAX], reals[FO_H_INIT])

    n = y0.size
    out, stats, ev_t, ev_idx, ev_dir = result_arrays(t_eval.size, n, max_events)
    y = y0.copy()
    J, W, piv, row, tP, tQ, zbuf = linear_algebra_buffers(n, arrow_nb, arrow_bs)
    typ = np.empty(n)
    typical(rtol, atol, typ)
    ne = max(n_events, 1)
    # grouped arguments of the loop and of the methods' pieces (tuples: a call of more than 30
    # arguments cannot be inlined): linear algebra, tableau, Jacobian settings, work vectors,
    # BDF re-spacing, events, state vectors
    la = (J, W, piv, row, tP, tQ, zbuf, arrow_nb, arrow_bs)
    tab = (A, C, c, d, m, e, H, reals[FO_GAMMA])
    jc = (options[IO_USE_JAC], options[IO_TIME_MODE], color_ptr, color_cols, pattern, typ, abs(t1 - t0))
    wk = (np.empty(n), np.empty(n), np.empty(n), np.zeros(n))  # ytmp, ftmp, dlt, errvec
    D, R, Ru, RU, tmp, V, U1 = bdf.buffers(n if is_bdf else 0)
    rs = (R, Ru, RU, tmp)
    ev = (directions, np.zeros(ne), np.zeros(ne), np.zeros(ne), np.zeros(ne), ev_t, ev_idx, ev_dir)
    # y, f0, df/dt, y_new, one-row buffers for the dense output (dense writes rows), the method's scalars
    vec = (y, np.empty(n), np.zeros(n), np.empty(n), np.empty((1, n)), np.empty((1, n)),
           np.zeros(max(ros.N_MS, bdf.N_MS)))
    ros_buf = (np.empty((c.size, n)), np.empty((H.shape[0], n)))  # stages U, continuous output K = H U
    bdf_buf = (D, V, U1, bdf.newton_tolerance(rtol))
    ie, t, status, fail_comp, hs, n_ev = _drive(fn, cfg, la, tab, jc, wk, rs, ev, vec, ros_buf, bdf_buf, p, t_eval,
                                                rtol, atol, tstops, out, stats)
    return out, ie, t, y, status, fail_comp, hs, stats, ev_t, ev_idx, ev_dir, n_ev
