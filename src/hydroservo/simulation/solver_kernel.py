"""Compiled core of the Rosenbrock solver (numba, nopython, cached).

Everything here is plain numba on float64 arrays.  The public entry point is
:func:`integrate`; :mod:`hydroservo.simulation.solver` wraps it for Python
callers.  ``integrate`` has an explicit signature in which the model's
functions are first-class function types (:mod:`.solver_types`), so it is
compiled once for every model and loaded from numba's on-disk cache by later
processes.  Importing this module is what loads (or, the very first time,
compiles) the kernel.

Method: L-stable, stiffly accurate Rosenbrock methods in Hairer & Wanner's
transformed form with embedded error estimate and continuous output; the
coefficients and their sources are in :mod:`.solver_tableaus` (Rodas5P of
Steinebach 2023 by default, Rodas4 of Hairer & Wanner).

Linear algebra: ``W = I/(h*gamma) - J`` is inverted once per step attempt
(hand-written Gauss-Jordan with partial pivoting) and reused for every stage;
``J`` is reused after a rejected step.  See the timings next to
:func:`gj_invert` for why this beats a triangular-solve LU here.
"""

# Module length: the Rosenbrock step, its error control, event location, dense output and the
# arrow-structured linear algebra are compiled together into one cached kernel; numba's cache
# ties a kernel to its module, so keeping them here is what lets every model load it compiled.

from __future__ import annotations

import math

import numba as nb
import numpy as np
from numba import types

from .solver_types import ADDRESS_TYPE, as_dfdt, as_events, as_handler, as_jac, as_rhs

# status codes (kept in sync with solver.py)
OK = 0
MAX_STEPS = 1
STEP_UNDERFLOW = 2
NON_FINITE = 3
STOPPED = 4

# stats vector layout
ST_STEPS = 0
ST_REJECTED = 1
ST_RHS = 2
ST_JAC = 3
ST_LU = 4
ST_EVENTS = 5
ST_EVENT_EVALS = 6
ST_RESTARTS = 7
N_STATS = 8

_EPS = 2.220446049250313e-16
_SQRT_EPS = 1.4901161193847656e-08
_SAFE = 0.9
_FACMIN = 0.2
_FACMAX = 6.0
#: the first step after a state event is at most this multiple of the step that found it
_EVENT_RESTART_GROWTH = 3.0

_FM = {"contract", "nsz", "arcp"}  # no nnan/ninf: the NaN checks must survive
_FM_DOT = {"contract", "nsz", "arcp", "reassoc"}  # dot products may be reordered (vectorised)


# --- small dense linear algebra -------------------------------------------
#
# W = I/(h gamma) - J is inverted once per step attempt (Gauss-Jordan with
# partial pivoting, in place) and each stage then costs one matrix-vector
# product.  Measured on the development machine (2-core Xeon VM, numba 0.68),
# one factorisation + 8 stage solves:
#
#     n     hand LU + 8 triangular solves    Gauss-Jordan inverse + 8 matvecs
#     6              0.82 us                        0.68 us
#    20              6.8  us                        5.1  us
#    60            113    us                       64    us
#
# and numpy.linalg.inv inside numba costs 2.0 us (n = 6) / 89 us (n = 60) for
# the inverse alone, so the hand-written inverse is used for every size.
# Triangular solves are latency bound (serial dependencies through the
# solution vector); the products below are independent dot products.


@nb.njit(cache=True, _nrt=False, error_model="numpy", fastmath=_FM, inline="always")
def _gj(a, piv, n):
    """Invert the n x n ``a`` in place (Gauss-Jordan, partial pivoting). False if singular."""
    for k in range(n):
        p = k
        m = abs(a[k, k])
        for i in range(k + 1, n):
            v = abs(a[i, k])
            if v > m:
                m = v
                p = i
        if not (m > 0.0) or not math.isfinite(m):
            return False
        piv[k] = p
        if p != k:
            for j in range(n):
                tmp = a[k, j]
                a[k, j] = a[p, j]
                a[p, j] = tmp
        pk = 1.0 / a[k, k]
        a[k, k] = 1.0
        for j in range(n):
            a[k, j] *= pk
        # the pivot row is read in place (rows i != k never overlap it): a copy into a
        # scratch row first cost ~40 % of the inversion at n = 8
        for i in range(n):
            if i != k:
                f = a[i, k]
                if f != 0.0:
                    a[i, k] = 0.0
                    for j in range(n):
                        a[i, j] -= f * a[k, j]
    for k in range(n - 1, -1, -1):
        p = piv[k]
        if p != k:
            for i in range(n):
                tmp = a[i, k]
                a[i, k] = a[i, p]
                a[i, p] = tmp
    return True


@nb.njit(cache=True, _nrt=False, error_model="numpy", fastmath=_FM)
def gj_invert(a, piv, row):
    """Invert ``a`` in place (Gauss-Jordan, partial pivoting). False if singular.
    (``row`` is unused scratch, kept in the signature of the callers.)

    The sizes of the channel (4-14 states) and of the platform's blocks get a copy of the
    elimination compiled for that constant size: with a known trip count the compiler
    unrolls the row updates and drops its run-time overlap checks, ~1.5x faster at n = 8-9
    (0.41 against 0.60-0.76 us) and bitwise the same inverse; other sizes use the general
    loop."""
    n = a.shape[0]
    if n == 8:
        return _gj(a, piv, 8)
    if n == 9:
        return _gj(a, piv, 9)
    if n == 10:
        return _gj(a, piv, 10)
    if n == 11:
        return _gj(a, piv, 11)
    if n == 12:
        return _gj(a, piv, 12)
    if n == 6:
        return _gj(a, piv, 6)
    if n == 7:
        return _gj(a, piv, 7)
    if n == 13:
        return _gj(a, piv, 13)
    if n == 14:
        return _gj(a, piv, 14)
    if n == 4:
        return _gj(a, piv, 4)
    if n == 5:
        return _gj(a, piv, 5)
    return _gj(a, piv, n)


@nb.njit(cache=True, _nrt=False, error_model="numpy", fastmath=_FM_DOT)
def _matvec_row(a, x, out, r, n):
    """out[r, :] = a @ x for the n x n ``a``.  Not inlined by numba: its reassociating
    fast-math flags (the vectorised dot products) must not become the caller's; LLVM inlines
    it into a sized caller, where ``n`` is a constant."""
    for i in range(n):
        s = 0.0
        for j in range(n):
            s += a[i, j] * x[j]
        out[r, i] = s


# --- helpers --------------------------------------------------------------


@nb.njit(cache=True, _nrt=False, error_model="numpy")
def _first_nonfinite(v):
    for k in range(v.size):
        if not math.isfinite(v[k]):
            return k
    return -1


@nb.njit(cache=True, _nrt=False, error_model="numpy")
def _worst(errvec):
    """Component with the largest scaled error (the first non-finite one if any)."""
    bad = _first_nonfinite(errvec)
    if bad >= 0:
        return bad
    worst = 0
    for k in range(errvec.size):
        if abs(errvec[k]) > abs(errvec[worst]):
            worst = k
    return worst


@nb.njit(cache=True, _nrt=False, error_model="numpy", inline="always")
def _dense(theta, y0, y1, K, out, r):
    """Continuous output y(t_n + theta h) of the last step, written into row ``r`` of ``out``
    (the output table; a one-row buffer where a vector is wanted).  The polynomial in theta
    is spelled out for the tableaus' two and three coefficient rows: a loop of variable
    length per state is ~3x slower (36 vs 10 ns per output time at 8 states), which was a
    third of a 10,001-sample run (docs/performance.md)."""
    nq = K.shape[0]
    th1 = 1.0 - theta
    if nq == 3:  # Rodas5P
        for k in range(y0.size):
            acc = K[0, k] + theta * (K[1, k] + theta * K[2, k])
            out[r, k] = th1 * y0[k] + theta * (y1[k] + th1 * acc)
    elif nq == 2:  # Rodas4
        for k in range(y0.size):
            acc = K[0, k] + theta * K[1, k]
            out[r, k] = th1 * y0[k] + theta * (y1[k] + th1 * acc)
    else:
        for k in range(y0.size):
            acc = K[nq - 1, k]
            for q in range(nq - 2, -1, -1):
                acc = K[q, k] + theta * acc
            out[r, k] = th1 * y0[k] + theta * (y1[k] + th1 * acc)


@nb.njit(cache=True, _nrt=False, error_model="numpy", inline="always")
def dense_bdf(theta, D, order, out):
    """Continuous output of a BDF step from t_new - h to t_new at t_new - h + theta h: the
    interpolating polynomial of the backward differences D[0..order] (taken after the step),
    y = D_0 + sum_j D_(j+1) prod_(i<=j) (theta - 1 + i) / (1 + i) (scipy's BdfDenseOutput;
    Shampine & Reichelt 1997)."""
    n = out.size
    for k in range(n):
        out[k] = D[0, k]
    pr = 1.0
    for j in range(order):
        pr *= (theta - 1.0 + j) / (1.0 + j)
        for k in range(n):
            out[k] += D[j + 1, k] * pr


@nb.njit(cache=True, _nrt=False, error_model="numpy")
def _jacobian(
    rhs, jac, use_jac, dfdt, time_mode, t, y, p, f0, J, ft, typ, t_lo, t_hi, dt_scale, ytmp, ftmp, dlt,
    color_ptr, color_cols, pattern,
):
    """Fill J = df/dy and ft = df/dt at (t, y). Returns the number of rhs calls.

    Finite differences perturb one group of structurally orthogonal columns per
    rhs call (``color_cols[color_ptr[g]:color_ptr[g+1]]``); ``pattern[i, j]``
    says which column a changed row belongs to.  Dense: one column per group.
    """
    n = y.size
    nrhs = 0
    if use_jac != 0:
        for i in range(n):
            for j in range(n):
                J[i, j] = 0.0
        jac(t, y, p, J)
    else:
        for k in range(n):
            ytmp[k] = y[k]
        n_groups = color_ptr.size - 1
        for g in range(n_groups):
            for q in range(color_ptr[g], color_ptr[g + 1]):
                j = color_cols[q]
                yj = y[j]
                delta = _SQRT_EPS * max(abs(yj), typ[j])
                if not (delta > 0.0):
                    delta = _SQRT_EPS
                ytmp[j] = yj + delta
                dlt[j] = ytmp[j] - yj
            rhs(t, ytmp, p, ftmp)
            nrhs += 1
            for q in range(color_ptr[g], color_ptr[g + 1]):
                j = color_cols[q]
                inv = 1.0 / dlt[j]
                for i in range(n):
                    if pattern[i, j]:
                        J[i, j] = (ftmp[i] - f0[i]) * inv
                    else:
                        J[i, j] = 0.0
                ytmp[j] = y[j]
    if time_mode == 1:
        for k in range(n):
            ft[k] = 0.0
    elif time_mode == 2:
        dfdt(t, y, p, ft)
    else:
        # forward difference unless that would reach the next discontinuity
        dt = _SQRT_EPS * max(abs(t), dt_scale)
        tf = t + dt
        if tf < t_hi:
            dt = tf - t
            rhs(tf, y, p, ftmp)
            nrhs += 1
            inv = 1.0 / dt
            for k in range(n):
                ft[k] = (ftmp[k] - f0[k]) * inv
        else:
            tb = t - dt
            if tb >= t_lo:
                dt = t - tb
                rhs(tb, y, p, ftmp)
                nrhs += 1
                inv = 1.0 / dt
                for k in range(n):
                    ft[k] = (f0[k] - ftmp[k]) * inv
            else:
                for k in range(n):
                    ft[k] = 0.0
    return nrhs


@nb.njit(cache=True, _nrt=False, error_model="numpy")
def _rms_scaled(v, y, rtol, atol):
    n = v.size
    s = 0.0
    for k in range(n):
        sk = atol[k] + rtol[k] * abs(y[k])
        r = v[k] / sk
        s += r * r
    return math.sqrt(s / n)


@nb.njit(cache=True, _nrt=False, error_model="numpy")
def _initial_step(rhs, t, y, p, f0, rtol, atol, order, h_max, dist, ytmp, ftmp):
    """Hairer, Norsett & Wanner, Solving ODEs I, Sec. II.4 (subroutine HINIT)."""
    n = y.size
    d0 = _rms_scaled(y, y, rtol, atol)
    d1 = _rms_scaled(f0, y, rtol, atol)
    if d0 < 1e-5 or d1 < 1e-5:
        h0 = 1e-6
    else:
        h0 = 0.01 * d0 / d1
    h0 = min(h0, h_max, 0.5 * dist)
    for k in range(n):
        ytmp[k] = y[k] + h0 * f0[k]
    rhs(t + h0, ytmp, p, ftmp)
    for k in range(n):
        ftmp[k] -= f0[k]
    d2 = _rms_scaled(ftmp, y, rtol, atol) / h0
    if not math.isfinite(d2):
        return min(h0 * 1e-2, h_max, dist)
    dm = max(d1, d2)
    if dm <= 1e-15:
        h1 = max(1e-6, h0 * 1e-3)
    else:
        h1 = (0.01 / dm) ** (1.0 / (order + 1))
    return min(100.0 * h0, h1, h_max, dist)


@nb.njit(cache=True, error_model="numpy")
def _result_arrays(n_out, n, max_events):
    """Both kernels' results: the output table (rows past the last valid one are set to NaN
    at the end), the counters and the event log (time, index, direction)."""
    m = max(max_events, 0)
    return (np.empty((n_out, n)), np.zeros(N_STATS, np.int64), np.full(m, np.nan), np.full(m, -1, np.int64),
            np.zeros(m, np.int64))


@nb.njit(cache=True, error_model="numpy")
def _linear_algebra_buffers(n, arrow_nb, arrow_bs):
    """Both kernels' Jacobian and factorisation storage, sized as _factor_any / _solve_arrow
    read it: J, W, piv, row, tP (P rows, then a D-block buffer), tQ, zbuf."""
    return (np.zeros((n, n)), np.empty((n, n)), np.empty(n, np.int64), np.empty(n),
            np.empty((2 * max(arrow_bs, 1), max(arrow_nb, arrow_bs, 1))), np.empty((max(arrow_nb, 1), max(arrow_bs, 1))),
            np.empty(n))


@nb.njit(cache=True, _nrt=False, error_model="numpy")
def _typical(rtol, atol, typ):
    """typ[k] = atol[k] / rtol[k] (0 where rtol is 0): the scale below which a state counts
    as zero in the finite-difference increments."""
    for k in range(typ.size):
        typ[k] = atol[k] / rtol[k] if rtol[k] > 0.0 else 0.0


@nb.njit(cache=True, _nrt=False, error_model="numpy")
def _start(t_eval, tstops, t0, y, out):
    """Both kernels' start: the output rows at t <= t0 get y; returns (first output row
    still to fill, first tstop after t0)."""
    ie = 0
    while ie < t_eval.size and t_eval[ie] <= t0:
        for k in range(y.size):
            out[ie, k] = y[k]
        ie += 1
    ks = 0
    while ks < tstops.size and tstops[ks] <= t0:
        ks += 1
    return ie, ks


@nb.njit(cache=True, _nrt=False, error_model="numpy")
def _restart(rhs, events, n_events, t, y, p, f0, g0, stats, use_h_init, h_init, h_max, rtol, atol, order, dist,
             ytmp, ftmp):
    """At the start and every restart (tstop, event): f0 = f(t, y), the switching functions
    into g0 and the first step (``h_init`` on the first segment if given, else Hairer's
    estimate for a method of ``order``).  Returns (h, index of a non-finite f0 entry or -1)."""
    rhs(t, y, p, f0)
    stats[ST_RHS] += 1
    bad = _first_nonfinite(f0)
    if bad >= 0:
        return 0.0, bad
    if n_events > 0:
        events(t, y, p, g0)
        stats[ST_EVENT_EVALS] += 1
    if use_h_init and h_init > 0.0:
        return min(h_init, h_max), -1
    stats[ST_RHS] += 1
    return _initial_step(rhs, t, y, p, f0, rtol, atol, order, h_max, dist, ytmp, ftmp), -1


@nb.njit(cache=True, _nrt=False, error_model="numpy", fastmath=_FM)
def _ros_step(rhs, t, y, p, h, t_cap, f0, ft, Winv, A, C, c, d, m, U, ytmp, ftmp, ynew, nb_, bs, zbuf):
    """One Rosenbrock step with W^-1 given. Writes y_1 to ynew. Returns rhs calls.

    The channel's sizes (6-12 states) get a copy compiled for that constant size (as
    :func:`gj_invert`): unrolled state loops without run-time overlap checks, ~0.13 us of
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


@nb.njit(cache=True, _nrt=False, error_model="numpy", fastmath=_FM, inline="always")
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
            _solve_arrow(Winv, ftmp, U, i, nb_, bs, zbuf)
        else:
            _matvec_row(Winv, ftmp, U, i, n)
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


@nb.njit(cache=True, _nrt=False, error_model="numpy")
def _factor(J, h, gamma, W, piv, row):
    """W <- (I/(h gamma) - J)^-1."""
    n = J.shape[0]
    fac = 1.0 / (h * gamma)
    for i in range(n):
        for j in range(n):
            W[i, j] = -J[i, j]
        W[i, i] += fac
    return gj_invert(W, piv, row)


@nb.njit(cache=True, _nrt=False, error_model="numpy", fastmath=_FM)
def _factor_arrow(J, h, gamma, W, piv, row, nb_, bs, tP, tQ):
    """Factors of W = I/(h gamma) - J for a bordered block-diagonal ("arrow") J: the first
    ``nb_`` states (the border) couple to everything, the rest form diagonal blocks of ``bs``
    states that couple only to themselves and to the border (e.g. six actuator channels and
    the rigid body they carry).  With W = [[A, B], [C, D]], D block-diagonal, the Schur
    complement S = A - B D^-1 C gives  x1 = S^-1 (b1 - B D^-1 b2),  x2 = D^-1 b2 - D^-1 C x1.
    Stored in W: S^-1 in the border block, Q = B D^-1 above, P = D^-1 C below, D^-1 on the
    diagonal blocks (Golub & Van Loan, Matrix Computations, 4th ed., sec. 4.5 / 3.2.11).
    Costs O(nb^2 n + n bs^2) instead of O(n^3).  False if singular."""
    n = J.shape[0]
    fac = 1.0 / (h * gamma)
    nblk = (n - nb_) // bs
    # only the entries the factorisation reads: the border rows and columns and the blocks
    for i in range(nb_):
        for j in range(n):
            W[i, j] = -J[i, j]
        W[i, i] += fac
    tD = tP[bs:2 * bs, 0:bs]   # contiguous scratch rows below the P buffer (see integrate)
    tC = tP[0:bs, 0:nb_]
    # Products below run with the column index innermost: independent accumulators that
    # pipeline and vectorise (a dot product innermost is one dependent chain per entry).
    for k in range(nblk):
        o = nb_ + k * bs
        # D_k^-1 on a contiguous copy; C_k and B_k copies
        for i in range(bs):
            for j in range(bs):
                tD[i, j] = -J[o + i, o + j]
            tD[i, i] += fac
            for j in range(nb_):
                tC[i, j] = -J[o + i, j]
        if not gj_invert(tD, piv, row):
            return False
        for i in range(nb_):
            for j in range(bs):
                tQ[i, j] = W[i, o + j]
        # P_k = D_k^-1 C_k (into W below the border)
        for i in range(bs):
            for j in range(nb_):
                W[o + i, j] = 0.0
            for l in range(bs):
                dil = tD[i, l]
                if dil != 0.0:
                    for j in range(nb_):
                        W[o + i, j] += dil * tC[l, j]
        # S -= B_k P_k ;  Q_k = B_k D_k^-1 (into W right of the border); D_k^-1 on the diagonal
        for i in range(nb_):
            for j in range(bs):
                W[i, o + j] = 0.0
            for l in range(bs):
                q = tQ[i, l]
                if q != 0.0:
                    for j in range(nb_):
                        W[i, j] -= q * W[o + l, j]
                    for j in range(bs):
                        W[i, o + j] += q * tD[l, j]
        for i in range(bs):
            for j in range(bs):
                W[o + i, o + j] = tD[i, j]
    return gj_invert(W[0:nb_, 0:nb_], piv, row)


@nb.njit(cache=True, _nrt=False, error_model="numpy", fastmath=_FM_DOT)
def _solve_arrow(W, b, U, r, nb_, bs, z):
    """U[r, :] = W^-1 b with the factors of _factor_arrow."""
    n = W.shape[0]
    nblk = (n - nb_) // bs
    for k in range(nblk):
        o = nb_ + k * bs
        for i in range(bs):
            acc = 0.0
            for l in range(bs):
                acc += W[o + i, o + l] * b[o + l]
            z[o + i] = acc
    for i in range(nb_):
        acc = b[i]
        for j in range(nb_, n):
            acc -= W[i, j] * b[j]
        z[i] = acc
    for i in range(nb_):
        acc = 0.0
        for j in range(nb_):
            acc += W[i, j] * z[j]
        U[r, i] = acc
    for i in range(nb_, n):
        acc = z[i]
        for j in range(nb_):
            acc -= W[i, j] * U[r, j]
        U[r, i] = acc


@nb.njit(cache=True, _nrt=False, error_model="numpy")
def _factor_any(J, h, gamma, W, piv, row, nb_, bs, tP, tQ):
    if nb_ > 0:
        return _factor_arrow(J, h, gamma, W, piv, row, nb_, bs, tP, tQ)
    return _factor(J, h, gamma, W, piv, row)


@nb.njit(cache=True, _nrt=False, error_model="numpy")
def _crossed(g_ref, g):
    """True when g has left the sign of the (non-zero) reference value g_ref."""
    if g == 0.0:
        return True
    return (g > 0.0) != (g_ref > 0.0)


@nb.njit(cache=True, _nrt=False, error_model="numpy")
def _locate(events, k, t, h, y0, y1, K, p, gl, gr, tol_th, yrow, gbuf, stats, bdf_order):
    """Illinois (modified regula falsi) for the first crossing of g_k in the step.

    Works on theta in [0, 1] on the dense output (the Rosenbrock interpolant of K, or with
    ``bdf_order`` > 0 the BDF interpolant of the differences in K); returns theta of the
    right end of the final bracket, where g_k has crossed strictly (zero only if it is zero
    at the end of the step).  A point where g_k is exactly zero counts as not yet across:
    the solver restarts from the returned state, and there the Jacobian must be that of the
    side the solution moves into (at a kink such as the spool reaching its stop, a state
    exactly on the surface picks one branch; industrial-step once restarted with the other
    and needed five rejected steps).  ``yrow``: a one-row scratch array.
    """
    yint = yrow[0]
    a = 0.0
    b = 1.0
    fa = gl
    fb = gr
    side = 0
    for _ in range(200):
        if b - a <= tol_th:
            break
        if fb != fa:
            th = b - fb * (b - a) / (fb - fa)
        else:
            th = 0.5 * (a + b)
        if not (th > a and th < b) or not math.isfinite(th):
            th = 0.5 * (a + b)
        if bdf_order > 0:
            dense_bdf(th, K, bdf_order, yint)
        else:
            _dense(th, y0, y1, K, yrow, 0)
        events(t + th * h, yint, p, gbuf)
        stats[ST_EVENT_EVALS] += 1
        gm = gbuf[k]
        if not math.isfinite(gm):
            # cannot use the value: bisect towards the left
            b = th
            side = 0
            continue
        if gm != 0.0 and _crossed(gl, gm):
            b = th
            fb = gm
            if side == -1:
                fa *= 0.5
            side = -1
        else:
            a = th
            fa = gm
            if side == 1:
                fb *= 0.5
            side = 1
    return b


@nb.njit(cache=True, _nrt=False, error_model="numpy")
def _first_event(events, n_events, directions, t, h, t_new, y, ynew, K, p, g0, g1, yrow, gbuf, stats, bdf_order):
    """The first state event in the step (t, t_new = t + h], y -> ynew, on the continuous
    output K (``bdf_order``: see :func:`_locate`): (index, direction, theta) of the earliest
    crossing of a switching function in its allowed direction, or (-1, 0, 2.0) for none.
    g0 holds the functions at t; g1 receives them at t_new."""
    ev_k = -1
    ev_dirn = 0
    th_ev = 2.0
    if n_events == 0:
        return ev_k, ev_dirn, th_ev
    events(t_new, ynew, p, g1)
    stats[ST_EVENT_EVALS] += 1
    tol_th = 1e-12 * max(abs(t_new), h) / h
    for k in range(n_events):
        gl = g0[k]
        gr = g1[k]
        if gl == 0.0 or not math.isfinite(gl) or not math.isfinite(gr):
            continue
        if _crossed(gl, gr):
            dr = 1 if gl < 0.0 else -1
            if directions[k] != 0 and directions[k] != dr:
                continue
            th = _locate(events, k, t, h, y, ynew, K, p, gl, gr, tol_th, yrow, gbuf, stats, bdf_order)
            if th < th_ev:
                th_ev = th
                ev_k = k
                ev_dirn = dr
    return ev_k, ev_dirn, th_ev


@nb.njit(cache=True, _nrt=False, error_model="numpy")
def _same_signs(g1, g2, n_events, k, g_ref_k):
    """True when the state with switching values g1 (the re-integrated one) is on the same
    side of every surface as the one with g2 (the dense output), and past surface k -- not
    on it while g2 is past it (see _locate)."""
    for j in range(n_events):
        if j == k:
            if not _crossed(g_ref_k, g1[j]) or (g1[j] == 0.0 and g2[j] != 0.0):
                return False
        elif (g1[j] > 0.0) != (g2[j] > 0.0) or (g1[j] < 0.0) != (g2[j] < 0.0):
            return False
    return True


@nb.njit(cache=True, error_model="numpy", inline="always")
def _functions(rhs_at, jac_at, dfdt_at, events_at, handler_at):
    """Both kernels' model functions from their address arrays (solver_types.addresses)."""
    return (as_rhs(rhs_at[0], rhs_at[1]), as_jac(jac_at[0], jac_at[1]), as_dfdt(dfdt_at[0], dfdt_at[1]),
            as_events(events_at[0], events_at[1]), as_handler(handler_at[0], handler_at[1]))


_RETURN = types.Tuple(
    (
        types.float64[:, ::1],  # out
        types.int64,  # n_valid
        types.float64,  # t_final (last accepted t)
        types.float64[::1],  # y_final (last accepted y)
        types.int64,  # status
        types.int64,  # fail_component
        types.float64,  # h_last
        types.int64[::1],  # stats
        types.float64[::1],  # event times
        types.int64[::1],  # event indices
        types.int64[::1],  # event directions
        types.int64,  # number of events (may exceed the log size)
    )
)

_SIGNATURE = _RETURN(
    ADDRESS_TYPE,  # rhs: [c_address, jit_address] (solver_types.addresses)
    ADDRESS_TYPE,  # jac: [c_address, jit_address] (solver_types.addresses)
    types.int64,  # use_jac
    types.int64[::1],  # color_ptr: column groups for the finite-difference Jacobian
    types.int64[::1],  # color_cols
    types.boolean[:, ::1],  # pattern: sparsity of df/dy
    ADDRESS_TYPE,  # dfdt: [c_address, jit_address] (solver_types.addresses)
    types.int64,  # time_mode: 0 finite difference, 1 autonomous, 2 dfdt()
    ADDRESS_TYPE,  # events: [c_address, jit_address] (solver_types.addresses)
    types.int64,  # n_events
    types.int64[::1],  # directions
    ADDRESS_TYPE,  # handler: [c_address, jit_address] (solver_types.addresses)
    types.float64,  # t0
    types.float64,  # t1
    types.float64[::1],  # y0
    types.float64[::1],  # p (modified in place by handlers)
    types.float64[::1],  # t_eval
    types.float64[::1],  # rtol
    types.float64[::1],  # atol
    types.float64,  # h_max
    types.float64,  # h_init (<= 0: automatic)
    types.int64,  # max_steps
    types.float64[::1],  # tstops
    types.int64,  # max_events (log size)
    types.float64[:, ::1],  # A
    types.float64[:, ::1],  # C
    types.float64[::1],  # c
    types.float64[::1],  # d
    types.float64[::1],  # m
    types.float64[::1],  # e
    types.float64[:, ::1],  # H
    types.float64,  # gamma
    types.int64,  # order
    types.int64,  # error_order
    types.int64,  # controller: 0 PI (Gustafsson/Soederlind), 1 predictive (Gustafsson 1994, as in RODAS)
    types.int64,  # arrow_nb: border size of a bordered block-diagonal Jacobian (0: dense)
    types.int64,  # arrow_bs: its block size
)


@nb.njit(_SIGNATURE, cache=True, error_model="numpy")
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
    rhs, jac, dfdt, events, handler = _functions(rhs_at, jac_at, dfdt_at, events_at, handler_at)
    n = y0.size
    s = c.size
    nq = H.shape[0]
    n_out = t_eval.size
    n_stops = tstops.size

    out, stats, ev_t, ev_idx, ev_dir = _result_arrays(n_out, n, max_events)
    n_ev = 0

    y = y0.copy()
    t = t0
    f0 = np.empty(n)
    J, W, piv, row, tP, tQ, zbuf = _linear_algebra_buffers(n, arrow_nb, arrow_bs)
    ft = np.zeros(n)
    U = np.empty((s, n))
    K = np.empty((nq, n))
    ytmp = np.empty(n)
    ftmp = np.empty(n)
    ynew = np.empty(n)
    yrow = np.empty((1, n))  # one-row buffers for the dense output (_dense writes rows)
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
    _typical(rtol, atol, typ)

    k_ctrl = error_order + 1.0
    beta1 = 0.7 / k_ctrl
    beta2 = 0.4 / k_ctrl
    err_t = _SAFE**k_ctrl  # the PI controller's target error (see below)
    dt_scale = abs(t1 - t0)

    ie, ks = _start(t_eval, tstops, t0, y, out)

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
            h, bad = _restart(rhs, events, n_events, t, y, p, f0, g0, stats, first_segment, h_init, h_max, rtol,
                              atol, order, t_seg_end - t, ytmp, ftmp)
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
            stats[ST_RHS] += _jacobian(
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
                bad = _first_nonfinite(ft)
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
        if land and not (dist > 10.0 * _EPS * abs(t_seg_end)):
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
        if not (hs > 10.0 * _EPS * abs(t)) or hs < 1e-300:
            if nonfinite_prev:
                status = NON_FINITE
            else:
                status = STEP_UNDERFLOW
                if n_attempts > 0:
                    fail_comp = _worst(errvec)  # the component that limits the step
            break
        n_attempts += 1
        if n_attempts > max_steps:
            status = MAX_STEPS
            fail_comp = _worst(errvec) if n_attempts > 1 else -1
            break

        stats[ST_LU] += 1
        if not _factor_any(J, hs, gamma, W, piv, row, arrow_nb, arrow_bs, tP, tQ):
            stats[ST_REJECTED] += 1
            h = 0.25 * hs
            reject_prev = True
            continue
        stats[ST_RHS] += _ros_step(rhs, t, y, p, hs, t_cap, f0, ft, W, A, C, c, d, m, U, ytmp, ftmp, ynew,
                                   arrow_nb, arrow_bs, zbuf)
        err = _error_norm(U, e, y, ynew, rtol, atol, errvec)
        bad = _first_nonfinite(ynew)
        if bad >= 0 or not math.isfinite(err):
            stats[ST_REJECTED] += 1
            fail_comp = bad if bad >= 0 else _worst(errvec)
            nonfinite_prev = True
            h = 0.25 * hs
            reject_prev = True
            continue

        if err > 1.0:
            stats[ST_REJECTED] += 1
            fail_comp = _worst(errvec)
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
        ev_k, ev_dirn, th_ev = _first_event(events, n_events, directions, t, hs, t_new, y, ynew, K, p, g0, g1,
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
                _dense(th_ev, y, ynew, K, yevrow, 0)
                he = t_ev - t
                stats[ST_LU] += 1
                if he > 10.0 * _EPS * abs(t) and _factor_any(J, he, gamma, W, piv, row, arrow_nb, arrow_bs, tP, tQ):
                    # yint <- re-integrated state at t_ev (ynew is kept for the dense output)
                    stats[ST_RHS] += _ros_step(
                        rhs, t, y, p, he, t_cap, f0, ft, W, A, C, c, d, m, U, ytmp, ftmp, yint, arrow_nb, arrow_bs, zbuf
                    )
                    err_e = _error_norm(U, e, y, yint, rtol, atol, errvec)
                    if math.isfinite(err_e) and err_e <= 1.0 and _first_nonfinite(yint) < 0:
                        events(t_ev, yev, p, gbuf)
                        events(t_ev, yint, p, gbuf2)
                        stats[ST_EVENT_EVALS] += 2
                        if _same_signs(gbuf2, gbuf, n_events, ev_k, g0[ev_k]):
                            for k in range(n):
                                yev[k] = yint[k]
            # outputs inside the shortened step
            while ie < n_out and t_eval[ie] <= t_ev:
                if t_eval[ie] == t_ev:
                    for k in range(n):
                        out[ie, k] = yev[k]
                else:
                    _dense((t_eval[ie] - t) / hs, y, ynew, K, out, ie)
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
                _dense((t_eval[ie] - t) / hs, y, ynew, K, out, ie)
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
        bad = _first_nonfinite(f0)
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
