"""Compiled variable-order BDF (NDF) integrator: the Jacobian-reusing alternative to the
Rosenbrock kernel (``solve(..., method="bdf")``).

Method: the numerical differentiation formulas of orders 1-5 in backward-difference form
with quasi-constant step size (Shampine & Reichelt, "The MATLAB ODE suite", SIAM J. Sci.
Comput. 18, 1997, Sec. 2.3 -- the ``ode15s`` method; the algorithm, constants and order/step
rules of scipy's ``BDF``, except that a step increase below 1.5x is skipped, as in CVODE,
so the iteration matrix stays factored): predictor from the
differences, simplified Newton iteration on ``(I - c J) dy = c f - psi - d`` with
``c = h / alpha_k``, error estimate ``error_const_k * d``, order raised or lowered after
k + 1 steps of equal size.  The Jacobian is kept until a Newton iteration fails to
converge (then re-evaluated at the predicted state), and the iteration matrix is factored
again only when ``c`` changes -- so most steps cost one to three right-hand sides and no
Jacobian, against a Rosenbrock step's seven right-hand sides, Jacobian and factorisation.

It has the Rosenbrock kernel's contract (:func:`hydroservo.simulation.solver_kernel.integrate`:
the same signature, :data:`.solver_types.KERNEL_SIGNATURE` -- the tableau arguments are
ignored -- and results, events located on the continuous output, tstops, handlers, status
codes of :mod:`.solver_status`) and shares its helpers: the Jacobian (analytic, or finite
differences by column groups; :mod:`.solver_jacobian`), the initial step and restarts
(:mod:`.solver_control`), the factorisation ``(I/c - J)^-1`` (dense Gauss-Jordan or the
bordered block-diagonal Schur complement; :mod:`.solver_linalg`), the result buffers and
dense output (:mod:`.solver_output`) and the event location (:mod:`.solver_events`).  Not L-stable above order 2: lightly damped modes far outside the
step's resolution are damped by the order selection, not by the formula.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from .solver_control import EPS, first_nonfinite, restart_segment, start_run, worst
from .solver_events import first_event
from .solver_jacobian import jacobian, typical
from .solver_linalg import FASTMATH, factor_any, linear_algebra_buffers, matvec_row, solve_arrow
from .solver_output import dense_bdf, result_arrays
from .solver_status import (
    MAX_STEPS,
    NON_FINITE,
    OK,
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

MAX_ORDER = 5
NEWTON_MAXITER = 4
MIN_FACTOR = 0.2
MAX_FACTOR = 10.0
#: step increases below this factor are skipped (the iteration matrix stays factored): CVODE's
#: threshold THRESH = 1.5 (Hindmarsh et al., ACM TOMS 31, 2005, Sec. 2.1) -- scipy changes the
#: step at every opportunity; on industrial-chirp 1.5 gave 2 % fewer factorisations than 1.2
#: and a smaller error (5.9e-7 against 8.7e-7 m), series500-chirp 1.4e-5 against 3.4e-5 m
KEEP_BELOW = 1.5
# Shampine & Reichelt 1997, Table 1 (NDF kappa; kappa = 0 at order 5 as in ode15s)
_KAPPA = np.array([0.0, -0.1850, -1.0 / 9.0, -0.0823, -0.0415, 0.0])
_GAMMA = np.concatenate((np.zeros(1), np.cumsum(1.0 / np.arange(1, MAX_ORDER + 1))))
_ALPHA = (1.0 - _KAPPA) * _GAMMA
_ERROR_CONST = _KAPPA * _GAMMA + 1.0 / np.arange(1, MAX_ORDER + 2)

@nb.njit(cache=True, _nrt=False, error_model="numpy", fastmath=FASTMATH)
def _norm(v, scale):
    s = 0.0
    for k in range(v.size):
        r = v[k] / scale[k]
        s += r * r
    return math.sqrt(s / v.size)


@nb.njit(cache=True, _nrt=False, error_model="numpy")
def _compute_R(order, factor, R):
    """The matrix that re-spaces the differences for a step-size ratio ``factor``
    (Shampine & Reichelt 1997, eq. 2.4; scipy's compute_R)."""
    for i in range(order + 1):
        for j in range(order + 1):
            R[i, j] = 1.0 if i == 0 else ((i - 1 - factor * j) / i if j > 0 else 0.0)
    for i in range(1, order + 1):
        for j in range(order + 1):
            R[i, j] *= R[i - 1, j]


@nb.njit(cache=True, _nrt=False, error_model="numpy", fastmath=FASTMATH)
def _change_D(D, order, factor, R, Ru, RU, tmp):
    """D[:order + 1] <- (R U)^T D[:order + 1]: the differences for the step h * factor.
    ``Ru[order]`` holds U = R(order, 1), which depends on the order only (precomputed)."""
    _compute_R(order, factor, R)
    m = order + 1
    n = D.shape[1]
    for i in range(m):
        for j in range(m):
            acc = 0.0
            for q in range(m):
                acc += R[i, q] * Ru[order, q, j]
            RU[i, j] = acc
    for i in range(m):
        for k in range(n):
            tmp[i, k] = 0.0
        for j in range(m):
            cji = RU[j, i]
            if cji != 0.0:
                for k in range(n):
                    tmp[i, k] += cji * D[j, k]
    for i in range(m):
        for k in range(n):
            D[i, k] = tmp[i, k]


@nb.njit(cache=True, _nrt=False, error_model="numpy", inline="always")
def _lin_solve(W, b, U, c, nb_, bs, zbuf):
    """U[0] <- (I - c J)^-1 b with W = (I/c - J)^-1."""
    if nb_ > 0:
        solve_arrow(W, b, U, 0, nb_, bs, zbuf)
    else:
        matvec_row(W, b, U, 0, b.size)
    inv = 1.0 / c
    for k in range(b.size):
        U[0, k] *= inv


@nb.njit(KERNEL_SIGNATURE, cache=True, error_model="numpy")
def integrate_bdf(
    rhs_at, jac_at, use_jac, color_ptr, color_cols, pattern, dfdt_at, time_mode, events_at, n_events, directions,
    handler_at,
    t0, t1, y0, p, t_eval, rtol, atol, h_max, h_init, max_steps, tstops, max_events,
    A, C, c_, d_, m_, e_, H, gamma_, order_, error_order, controller, arrow_nb, arrow_bs,
):
    """Integrate y' = rhs(t, y, p) from t0 to t1 by the NDF; the contract of solver_kernel.integrate.

    The Rosenbrock tableau and controller arguments (``A, C, c_, d_, m_, e_, H, gamma_, order_,
    error_order, controller``) are only there so that both kernels share one signature
    (:data:`.solver_types.KERNEL_SIGNATURE`) and :func:`.solver.solve` calls them alike; they
    are ignored (the NDF has its own constants above)."""
    rhs, jac, dfdt, events, handler = model_functions(rhs_at, jac_at, dfdt_at, events_at, handler_at)
    n = y0.size
    n_out = t_eval.size
    n_stops = tstops.size
    out, stats, ev_t, ev_idx, ev_dir = result_arrays(n_out, n, max_events)
    n_ev = 0

    y = y0.copy()
    t = t0
    f = np.empty(n)
    J, W, piv, row, tP, tQ, zbuf = linear_algebra_buffers(n, arrow_nb, arrow_bs)
    ft = np.zeros(n)
    U = np.empty((1, n))
    D = np.zeros((MAX_ORDER + 3, n))
    R = np.empty((MAX_ORDER + 1, MAX_ORDER + 1))
    Ru = np.empty((MAX_ORDER + 1, MAX_ORDER + 1, MAX_ORDER + 1))  # U = R(k, 1) of each order k
    for k in range(1, MAX_ORDER + 1):
        _compute_R(k, 1.0, Ru[k])
    RU = np.empty((MAX_ORDER + 1, MAX_ORDER + 1))
    tmp = np.empty((MAX_ORDER + 1, n))
    ypred = np.empty(n)
    psi = np.empty(n)
    ynew = np.empty(n)
    fpred = np.empty(n)
    dsum = np.empty(n)
    bvec = np.empty(n)
    scale = np.empty(n)
    errvec = np.zeros(n)
    ytmp = np.empty(n)
    ftmp = np.empty(n)
    dlt = np.empty(n)
    yrow = np.empty((1, n))  # one-row buffer for the event search (see solver_output.dense)
    yint = yrow[0]
    ne = max(n_events, 1)
    g0 = np.zeros(ne)
    g1 = np.zeros(ne)
    gbuf = np.zeros(ne)
    typ = np.empty(n)
    typical(rtol, atol, typ)
    rt_min = 1.0
    for k in range(n):
        if rtol[k] > 0.0:
            rt_min = min(rt_min, rtol[k])
    newton_tol = max(10.0 * EPS / rt_min, min(0.03, math.sqrt(rt_min)))
    dt_scale = abs(t1 - t0)

    ie, ks = start_run(t_eval, tstops, t0, y, out)

    status = OK
    fail_comp = -1
    restart = True
    first_segment = True
    h = 0.0
    order = 1
    n_equal = 0
    lu_ok = False
    jac_current = False
    c_lu = 0.0
    n_attempts = 0
    nonfinite_prev = False
    t_seg_start = t0
    safety = 0.9

    while t < t1:
        is_stop = ks < n_stops and tstops[ks] < t1
        t_seg_end = tstops[ks] if is_stop else t1
        t_cap = np.nextafter(t_seg_end, -np.inf) if is_stop else np.inf

        if restart:
            h, bad = restart_segment(rhs, events, n_events, t, y, p, f, g0, stats, first_segment, h_init,
                                     h_max, rtol, atol, 1, t_seg_end - t, ytmp, ftmp)
            if bad >= 0:
                status = NON_FINITE
                fail_comp = bad
                break
            first_segment = False
            for k in range(n):
                D[0, k] = y[k]
                D[1, k] = h * f[k]
            for i in range(2, MAX_ORDER + 3):
                for k in range(n):
                    D[i, k] = 0.0
            order = 1
            n_equal = 0
            stats[ST_RHS] += jacobian(rhs, jac, use_jac, dfdt, 1, t, y, p, f, J, ft, typ, t, t_cap, dt_scale,
                                      ytmp, ftmp, dlt, color_ptr, color_cols, pattern)
            stats[ST_JAC] += 1
            jac_current = True
            lu_ok = False
            t_seg_start = t
            stats[ST_RESTARTS] += 1
            restart = False

        # ---- one step: attempts until accepted --------------------------------------
        dist = t_seg_end - t
        land = False
        if h > h_max:
            _change_D(D, order, h_max / h, R, Ru, RU, tmp)
            h = h_max
            n_equal = 0
        if dist <= h or dist <= 1.01 * h:
            # land exactly on the segment end (stretching the step by at most 1 %)
            _change_D(D, order, dist / h, R, Ru, RU, tmp)
            h = dist
            n_equal = 0
            land = True
        if land and not (dist > 10.0 * EPS * abs(t_seg_end)):
            t = t_seg_end  # within rounding of the stop: step onto it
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
        if not (h > 10.0 * EPS * abs(t)) or h < 1e-300:
            status = NON_FINITE if nonfinite_prev else STEP_UNDERFLOW
            if not nonfinite_prev and n_attempts > 0:
                fail_comp = worst(errvec)
            break
        n_attempts += 1
        if n_attempts > max_steps:
            status = MAX_STEPS
            fail_comp = worst(errvec) if n_attempts > 1 else -1
            break

        t_new = t_seg_end if land else t + h
        t_f = min(t_new, t_cap)  # a right-continuous input at a tstop is not seen early
        for k in range(n):
            acc = 0.0
            for j in range(order + 1):
                acc += D[j, k]
            ypred[k] = acc
            scale[k] = atol[k] + rtol[k] * abs(acc)
        al = _ALPHA[order]
        for k in range(n):
            acc = 0.0
            for j in range(1, order + 1):
                acc += _GAMMA[j] * D[j, k]
            psi[k] = acc / al
        cc = h / al

        converged = False
        n_iter = 0
        while True:
            if not lu_ok or c_lu != cc:
                stats[ST_LU] += 1
                if not factor_any(J, cc, 1.0, W, piv, row, arrow_nb, arrow_bs, tP, tQ):
                    break  # singular iteration matrix: treated as a failed iteration
                lu_ok = True
                c_lu = cc
            for k in range(n):
                ynew[k] = ypred[k]
                dsum[k] = 0.0
            dy_old = -1.0
            for it in range(NEWTON_MAXITER):
                n_iter = it + 1
                rhs(t_f, ynew, p, f)
                stats[ST_RHS] += 1
                if first_nonfinite(f) >= 0:
                    nonfinite_prev = True
                    break
                for k in range(n):
                    bvec[k] = cc * f[k] - psi[k] - dsum[k]
                _lin_solve(W, bvec, U, cc, arrow_nb, arrow_bs, zbuf)
                for k in range(n):
                    errvec[k] = U[0, k]
                dy_norm = _norm(errvec, scale)
                rate = dy_norm / dy_old if dy_old > 0.0 else -1.0
                if rate >= 0.0:
                    rpow = rate
                    for _ in range(NEWTON_MAXITER - it - 1):
                        rpow *= rate
                    if rate >= 1.0 or rpow / (1.0 - rate) * dy_norm > newton_tol:
                        break
                for k in range(n):
                    ynew[k] += U[0, k]
                    dsum[k] += U[0, k]
                if dy_norm == 0.0 or (rate >= 0.0 and rate / (1.0 - rate) * dy_norm < newton_tol):
                    converged = True
                    break
                dy_old = dy_norm
            if converged or jac_current:
                break
            # a stale Jacobian: evaluate it at the prediction and iterate again
            rhs(t_f, ypred, p, fpred)
            stats[ST_RHS] += 1
            if first_nonfinite(fpred) >= 0:
                nonfinite_prev = True
                break
            stats[ST_RHS] += jacobian(rhs, jac, use_jac, dfdt, 1, t_f, ypred, p, fpred, J, ft, typ, t_seg_start,
                                      t_cap, dt_scale, ytmp, ftmp, dlt, color_ptr, color_cols, pattern)
            stats[ST_JAC] += 1
            jac_current = True
            lu_ok = False
            bad_j = False
            for i in range(n):
                for j in range(n):
                    if not math.isfinite(J[i, j]):
                        bad_j = True
            if bad_j:
                break

        if not converged:
            stats[ST_REJECTED] += 1
            _change_D(D, order, 0.5, R, Ru, RU, tmp)
            h *= 0.5
            n_equal = 0
            continue

        safety = 0.9 * (2 * NEWTON_MAXITER + 1) / (2 * NEWTON_MAXITER + n_iter)
        for k in range(n):
            scale[k] = atol[k] + rtol[k] * abs(ynew[k])
            errvec[k] = _ERROR_CONST[order] * dsum[k] / scale[k]
        err = 0.0
        for k in range(n):
            err += errvec[k] * errvec[k]
        err = math.sqrt(err / n)
        if err > 1.0:
            stats[ST_REJECTED] += 1
            fac = max(MIN_FACTOR, safety * err ** (-1.0 / (order + 1)))
            _change_D(D, order, fac, R, Ru, RU, tmp)
            h *= fac
            n_equal = 0
            continue

        # ---- accepted ---------------------------------------------------------------
        nonfinite_prev = False
        jac_current = False
        for k in range(n):
            D[order + 2, k] = dsum[k] - D[order + 1, k]
            D[order + 1, k] = dsum[k]
        for i in range(order, -1, -1):
            for k in range(n):
                D[i, k] += D[i + 1, k]
        n_equal += 1
        t_old = t

        ev_k, ev_dirn, th_ev = first_event(events, n_events, directions, t_old, h, t_new, y, ynew, D, p, g0, g1,
                                           yrow, gbuf, stats, order)
        t_end_step = t_new
        if ev_k >= 0 and th_ev < 1.0:
            t_end_step = t_old + th_ev * h
            if not (t_end_step > t_old):
                t_end_step = np.nextafter(t_old, np.inf)
        # outputs in (t_old, t_end_step]
        while ie < n_out and t_eval[ie] <= t_end_step:
            dense_bdf((t_eval[ie] - t_old) / h, D, order, yint)
            for k in range(n):
                out[ie, k] = yint[k]
            ie += 1
        stats[ST_STEPS] += 1

        if ev_k >= 0:
            if th_ev < 1.0:
                dense_bdf((t_end_step - t_old) / h, D, order, yint)
                for k in range(n):
                    y[k] = yint[k]
            else:
                for k in range(n):
                    y[k] = ynew[k]
            t = t_end_step
            if n_ev < max_events:
                ev_t[n_ev] = t
                ev_idx[n_ev] = ev_k
                ev_dir[n_ev] = ev_dirn
            n_ev += 1
            stats[ST_EVENTS] += 1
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

        t = t_new
        for k in range(n):
            y[k] = ynew[k]
        if n_events > 0:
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
            break

        # order and step size after order + 1 steps of equal size (scipy's rule)
        if n_equal < order + 1:
            continue
        em = np.inf
        if order > 1:
            for k in range(n):
                errvec[k] = _ERROR_CONST[order - 1] * D[order, k]
            em = _norm(errvec, scale)
        ep = np.inf
        if order < MAX_ORDER:
            for k in range(n):
                errvec[k] = _ERROR_CONST[order + 1] * D[order + 2, k]
            ep = _norm(errvec, scale)
        f_m = em ** (-1.0 / order) if em > 0.0 else np.inf
        f_0 = err ** (-1.0 / (order + 1)) if err > 0.0 else np.inf
        f_p = ep ** (-1.0 / (order + 2)) if ep > 0.0 else np.inf
        best = f_0
        d_order = 0
        if f_m > best:
            best = f_m
            d_order = -1
        if f_p > best:
            best = f_p
            d_order = 1
        fac = min(MAX_FACTOR, safety * best)
        if d_order == 0 and 1.0 <= fac < KEEP_BELOW:
            continue  # a marginal increase is not worth a new factorisation: keep h (and count on)
        order += d_order
        _change_D(D, order, fac, R, Ru, RU, tmp)
        h *= fac
        n_equal = 0

    for i in range(ie, n_out):
        for k in range(n):
            out[i, k] = np.nan
    if status == OK or status == STOPPED:
        fail_comp = -1
    return out, ie, t, y, status, fail_comp, h, stats, ev_t, ev_idx, ev_dir, n_ev
