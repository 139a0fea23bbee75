"""The variable-order BDF (NDF) method's step for the compiled integrator: the
Jacobian-reusing alternative to the Rosenbrock method (``solve(..., method="bdf")``).

Method: the numerical differentiation formulas of orders 1-5 in backward-difference form
with quasi-constant step size (Shampine & Reichelt, "The MATLAB ODE suite", SIAM J. Sci.
Comput. 18, 1997, Sec. 2.3 -- the ``ode15s`` method; the algorithm, constants and order/step
rules of scipy's ``BDF``, except that a step increase below 1.5x is skipped, as in CVODE,
so the iteration matrix stays factored): predictor from the differences, simplified Newton
iteration on ``(I - c J) dy = c f - psi - d`` with ``c = h / alpha_k``, error estimate
``error_const_k * d``, order raised or lowered after k + 1 steps of equal size.  The Jacobian
is kept until a Newton iteration fails to converge (then re-evaluated at the predicted
state), and the iteration matrix is factored again only when ``c`` changes -- so most steps
cost one to three right-hand sides and no Jacobian, against a Rosenbrock step's seven
right-hand sides, Jacobian and factorisation.  Not L-stable above order 2: lightly damped
modes far outside the step's resolution are damped by the order selection, not by the
formula.

The pieces the driver loop (:func:`.solver_kernel.integrate`) calls, as for the Rosenbrock
method (:mod:`.solver_rosenbrock`): :func:`restart`, :func:`propose`, :func:`attempt`
(``(outcome, err, h, component)``), :func:`accept`, :func:`event_state` and
:func:`next_step`; the continuous output is the differences ``D`` (:func:`.solver_output.dense_bdf`).
The method's scalars (order, steps of equal size, factorisation state) live in the float64
vector ``ms``, slots ``MS_*`` below; its vectors in the rows ``V_*`` of one matrix.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from .solver_control import EPS, first_nonfinite, first_nonfinite_row
from .solver_jacobian import jacobian
from .solver_linalg import FASTMATH, combine_rows, factor_any, matvec_row, solve_arrow
from .solver_output import dense_bdf
from .solver_status import (
    ACCEPTED,
    KEEP,
    REJECTED,
    REJECTED_NONFINITE,
    REJECTED_UNSOLVED,
    ST_JAC,
    ST_LU,
    ST_REJECTED,
    ST_RHS,
)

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

# the method's scalars in ``ms``
MS_ORDER = 0  #: the current order k
MS_N_EQUAL = 1  #: steps of equal size since the last change
MS_LU_OK = 2  #: 1: the iteration matrix is factored for c = MS_C_LU
MS_C_LU = 3
MS_JAC_CURRENT = 4  #: 1: the Jacobian was evaluated for this step (a stale one is refreshed once)
MS_SAFETY = 5  #: the step-size safety factor of the last Newton iteration
N_MS = 6

# rows of the method's vector buffer
V_PRED, V_PSI, V_FPRED, V_DSUM, V_B, V_SCALE = range(6)
N_V = 6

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
    combine_rows(RU, D, tmp, m, m, True)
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



@nb.njit(cache=True, error_model="numpy")
def buffers(n):
    """The method's arrays for ``n`` states: the differences ``D``, the re-spacing matrices
    (``Ru[k] = R(k, 1)`` precomputed for every order), their work space, the vector rows
    ``V_*`` and the one-row Newton correction."""
    D = np.zeros((MAX_ORDER + 3, n))
    R = np.empty((MAX_ORDER + 1, MAX_ORDER + 1))
    Ru = np.empty((MAX_ORDER + 1, MAX_ORDER + 1, MAX_ORDER + 1))
    for k in range(1, MAX_ORDER + 1):
        _compute_R(k, 1.0, Ru[k])
    RU = np.empty((MAX_ORDER + 1, MAX_ORDER + 1))
    tmp = np.empty((MAX_ORDER + 1, n))
    V = np.empty((N_V, n))
    U1 = np.empty((1, n))
    return D, R, Ru, RU, tmp, V, U1


@nb.njit(cache=True, _nrt=False, error_model="numpy")
def newton_tolerance(rtol):
    """The Newton iteration's convergence tolerance (scipy's BDF) for the smallest rtol."""
    rt_min = 1.0
    for k in range(rtol.size):
        if rtol[k] > 0.0:
            rt_min = min(rt_min, rtol[k])
    return max(10.0 * EPS / rt_min, min(0.03, math.sqrt(rt_min)))


@nb.njit(cache=True, _nrt=False, error_model="numpy", inline="always")
def restart(rhs, jac, dfdt, t, y, p, f, h, ft, t_cap, la, jc, wk, D, stats, ms):
    """At a (re)start from (t, y) with f = f(t, y) and first step h: order 1, the differences
    ``y, h f``, and a fresh Jacobian (grouped arguments: see :func:`attempt`)."""
    J = la[0]
    use_jac, _, color_ptr, color_cols, pattern, typ, dt_scale = jc
    ytmp, ftmp, dlt, _ = wk
    n = y.size
    for k in range(n):
        D[0, k] = y[k]
        D[1, k] = h * f[k]
    for i in range(2, MAX_ORDER + 3):
        for k in range(n):
            D[i, k] = 0.0
    ms[MS_ORDER] = 1.0
    ms[MS_N_EQUAL] = 0.0
    stats[ST_RHS] += jacobian(rhs, jac, use_jac, dfdt, 1, t, y, p, f, J, ft, typ, t, t_cap, dt_scale,
                              ytmp, ftmp, dlt, color_ptr, color_cols, pattern)
    stats[ST_JAC] += 1
    ms[MS_JAC_CURRENT] = 1.0
    ms[MS_LU_OK] = 0.0


@nb.njit(cache=True, _nrt=False, error_model="numpy", inline="always")
def propose(h, h_max, dist, D, rs, ms):
    """The step to attempt, ``(h, land)``: at most ``h_max``, and exactly onto the segment end
    when that is within 1 % (the differences re-spaced for any change of h; ``rs``: the
    re-spacing matrices and their work space, :func:`buffers`)."""
    R, Ru, RU, tmp = rs
    order = int(ms[MS_ORDER])
    land = False
    if h > h_max:
        _change_D(D, order, h_max / h, R, Ru, RU, tmp)
        h = h_max
        ms[MS_N_EQUAL] = 0.0
    if dist <= h or dist <= 1.01 * h:
        _change_D(D, order, dist / h, R, Ru, RU, tmp)
        h = dist
        ms[MS_N_EQUAL] = 0.0
        land = True
    return h, land


@nb.njit(cache=True, _nrt=False, error_model="numpy", inline="always")
def attempt(rhs, jac, dfdt, p, h, t_f, t_cap, t_seg_start, f, ft, ynew, D, V, U1, la, jc, wk, rtol, atol, newton_tol,
            rs, stats, ms):
    """One attempt of the step ``h`` (right-hand sides at ``t_f``, the step's end kept before
    a tstop): prediction, simplified Newton iteration, error test.  ``ynew`` and
    ``(outcome, err, h, component)`` as :func:`.solver_rosenbrock.attempt`; a rejection
    re-spaces the differences for the smaller step.  Grouped arguments (tuples, unpacked here):
    ``la`` the linear algebra's buffers and shape, ``jc`` the Jacobian's settings, ``wk`` work
    vectors (see :func:`.solver_kernel.integrate`), ``rs`` the re-spacing matrices."""
    J, W, piv, row, tP, tQ, zbuf, arrow_nb, arrow_bs = la
    use_jac, _, color_ptr, color_cols, pattern, typ, dt_scale = jc
    ytmp, ftmp, dlt, errvec = wk
    R, Ru, RU, tmp = rs
    n = ynew.size
    order = int(ms[MS_ORDER])
    ypred = V[V_PRED]
    psi = V[V_PSI]
    fpred = V[V_FPRED]
    dsum = V[V_DSUM]
    bvec = V[V_B]
    scale = V[V_SCALE]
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
    nonfinite = False
    n_iter = 0
    while True:
        if ms[MS_LU_OK] == 0.0 or ms[MS_C_LU] != cc:
            stats[ST_LU] += 1
            if not factor_any(J, cc, 1.0, W, piv, row, arrow_nb, arrow_bs, tP, tQ):
                break  # singular iteration matrix: treated as a failed iteration
            ms[MS_LU_OK] = 1.0
            ms[MS_C_LU] = cc
        for k in range(n):
            ynew[k] = ypred[k]
            dsum[k] = 0.0
        dy_old = -1.0
        for it in range(NEWTON_MAXITER):
            n_iter = it + 1
            rhs(t_f, ynew, p, f)
            stats[ST_RHS] += 1
            if first_nonfinite(f) >= 0:
                nonfinite = True
                break
            for k in range(n):
                bvec[k] = cc * f[k] - psi[k] - dsum[k]
            _lin_solve(W, bvec, U1, cc, arrow_nb, arrow_bs, zbuf)
            for k in range(n):
                errvec[k] = U1[0, k]
            dy_norm = _norm(errvec, scale)
            rate = dy_norm / dy_old if dy_old > 0.0 else -1.0
            if rate >= 0.0:
                rpow = rate
                for _ in range(NEWTON_MAXITER - it - 1):
                    rpow *= rate
                if rate >= 1.0 or rpow / (1.0 - rate) * dy_norm > newton_tol:
                    break
            for k in range(n):
                ynew[k] += U1[0, k]
                dsum[k] += U1[0, k]
            if dy_norm == 0.0 or (rate >= 0.0 and rate / (1.0 - rate) * dy_norm < newton_tol):
                converged = True
                break
            dy_old = dy_norm
        if converged or ms[MS_JAC_CURRENT] != 0.0:
            break
        # a stale Jacobian: evaluate it at the prediction and iterate again
        rhs(t_f, ypred, p, fpred)
        stats[ST_RHS] += 1
        if first_nonfinite(fpred) >= 0:
            nonfinite = True
            break
        stats[ST_RHS] += jacobian(rhs, jac, use_jac, dfdt, 1, t_f, ypred, p, fpred, J, ft, typ, t_seg_start,
                                  t_cap, dt_scale, ytmp, ftmp, dlt, color_ptr, color_cols, pattern)
        stats[ST_JAC] += 1
        ms[MS_JAC_CURRENT] = 1.0
        ms[MS_LU_OK] = 0.0
        if first_nonfinite_row(J) >= 0:
            break

    if not converged:
        stats[ST_REJECTED] += 1
        _change_D(D, order, 0.5, R, Ru, RU, tmp)
        ms[MS_N_EQUAL] = 0.0
        return (REJECTED_NONFINITE if nonfinite else REJECTED_UNSOLVED), 0.0, 0.5 * h, KEEP

    safety = 0.9 * (2 * NEWTON_MAXITER + 1) / (2 * NEWTON_MAXITER + n_iter)
    ms[MS_SAFETY] = safety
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
        ms[MS_N_EQUAL] = 0.0
        return REJECTED, err, h * fac, KEEP
    return ACCEPTED, err, h, KEEP


@nb.njit(cache=True, _nrt=False, error_model="numpy", inline="always")
def accept(D, V, ms):
    """The differences after an accepted step (the Newton correction in ``V[V_DSUM]``)."""
    order = int(ms[MS_ORDER])
    dsum = V[V_DSUM]
    n = dsum.size
    for k in range(n):
        D[order + 2, k] = dsum[k] - D[order + 1, k]
        D[order + 1, k] = dsum[k]
    for i in range(order, -1, -1):
        for k in range(n):
            D[i, k] += D[i + 1, k]
    ms[MS_N_EQUAL] += 1.0
    ms[MS_JAC_CURRENT] = 0.0


@nb.njit(cache=True, _nrt=False, error_model="numpy", inline="always")
def event_state(th_ev, t, h, t_new, ynew, D, ms, yev):
    """The time of the event found at ``th_ev`` in the accepted step and the state there
    (into ``yev``), from the continuous output."""
    if th_ev >= 1.0:
        for k in range(yev.size):
            yev[k] = ynew[k]
        return t_new
    t_ev = t + th_ev * h
    if not (t_ev > t):
        t_ev = np.nextafter(t, np.inf)
    dense_bdf((t_ev - t) / h, D, int(ms[MS_ORDER]), yev)
    return t_ev


@nb.njit(cache=True, _nrt=False, error_model="numpy", inline="always")
def next_step(h, err, D, V, errvec, rs, ms):
    """Order and step size after ``order + 1`` accepted steps of equal size (scipy's rule;
    a marginal increase below ``KEEP_BELOW`` keeps h and the factorisation); else h."""
    R, Ru, RU, tmp = rs
    order = int(ms[MS_ORDER])
    if ms[MS_N_EQUAL] < order + 1:
        return h
    n = errvec.size
    scale = V[V_SCALE]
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
    fac = min(MAX_FACTOR, ms[MS_SAFETY] * best)
    if d_order == 0 and 1.0 <= fac < KEEP_BELOW:
        return h
    order += d_order
    ms[MS_ORDER] = float(order)
    _change_D(D, order, fac, R, Ru, RU, tmp)
    ms[MS_N_EQUAL] = 0.0
    return h * fac
