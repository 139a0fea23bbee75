"""Linear algebra of the compiled solver (numba, nopython, cached): the iteration matrix
``W = I/(h gamma) - J`` (Rosenbrock) or ``I/c - J`` (BDF) inverted once per factorisation and
applied to each right-hand side as a matrix-vector product.

* :func:`gj_invert`: in-place Gauss-Jordan inversion with partial pivoting, compiled per
  constant size for 4-14 states (the channel's sizes and the platform's blocks).
* :func:`factor_any`: ``W <- (I/(h gamma) - J)^-1`` densely, or for a bordered block-diagonal
  ("arrow") Jacobian through its Schur complement (Golub & Van Loan, *Matrix Computations*,
  4th ed., sec. 3.2.11 / 4.5); :func:`solve_arrow` applies those factors, :func:`matvec_row`
  the dense inverse.
* :func:`linear_algebra_buffers`: the storage the kernel allocates for the above.
* :data:`FASTMATH`, :data:`FASTMATH_DOT`: the fast-math flag sets of the solver's loops.

Assumes float64, C-contiguous arrays (the Schur complement's corner ``W[:nb, :nb]`` is a
strided view, which :func:`gj_invert` accepts).  The timings that chose an inverse over a
triangular-solve LU are below and in docs/solver.md (*Linear algebra*).
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

#: fast-math flags of the solver loops: no nnan/ninf, so that the NaN checks survive
FASTMATH = {"contract", "nsz", "arcp"}
#: for dot products, which may also be reordered (vectorised)
FASTMATH_DOT = {"contract", "nsz", "arcp", "reassoc"}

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


@nb.njit(cache=True, _nrt=False, error_model="numpy", fastmath=FASTMATH, inline="always")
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


@nb.njit(cache=True, _nrt=False, error_model="numpy", fastmath=FASTMATH)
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


@nb.njit(cache=True, _nrt=False, error_model="numpy", fastmath=FASTMATH_DOT)
def matvec_row(a, x, out, r, n):
    """out[r, :] = a @ x for the n x n ``a``.  Not inlined by numba: its reassociating
    fast-math flags (the vectorised dot products) must not become the caller's; LLVM inlines
    it into a sized caller, where ``n`` is a constant."""
    for i in range(n):
        s = 0.0
        for j in range(n):
            s += a[i, j] * x[j]
        out[r, i] = s


@nb.njit(cache=True, _nrt=False, error_model="numpy", inline="always")
def combine_rows(coef, X, out, n_rows, n_terms, transposed):
    """out[i] = sum_j coef[i, j] X[j] for the first ``n_rows`` rows (``coef[j, i]`` when
    ``transposed``): the rows of a small coefficient matrix times a row-major block of vectors,
    state index innermost, zero coefficients skipped.  Inlined: it runs with its caller's
    floating-point flags."""
    n = X.shape[1]
    for i in range(n_rows):
        for k in range(n):
            out[i, k] = 0.0
        for j in range(n_terms):
            cij = coef[j, i] if transposed else coef[i, j]
            if cij != 0.0:
                for k in range(n):
                    out[i, k] += cij * X[j, k]


@nb.njit(cache=True, _nrt=False, error_model="numpy")
def _factor_dense(J, h, gamma, W, piv, row):
    """W <- (I/(h gamma) - J)^-1."""
    n = J.shape[0]
    fac = 1.0 / (h * gamma)
    for i in range(n):
        for j in range(n):
            W[i, j] = -J[i, j]
        W[i, i] += fac
    return gj_invert(W, piv, row)


@nb.njit(cache=True, _nrt=False, error_model="numpy", fastmath=FASTMATH)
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


@nb.njit(cache=True, _nrt=False, error_model="numpy", fastmath=FASTMATH_DOT)
def solve_arrow(W, b, U, r, nb_, bs, z):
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
def factor_any(J, h, gamma, W, piv, row, nb_, bs, tP, tQ):
    if nb_ > 0:
        return _factor_arrow(J, h, gamma, W, piv, row, nb_, bs, tP, tQ)
    return _factor_dense(J, h, gamma, W, piv, row)


@nb.njit(cache=True, error_model="numpy")
def linear_algebra_buffers(n, arrow_nb, arrow_bs):
    """The kernel's Jacobian and factorisation storage, sized as factor_any / solve_arrow
    read it: J, W, piv, row, tP (P rows, then a D-block buffer), tQ, zbuf."""
    return (np.zeros((n, n)), np.empty((n, n)), np.empty(n, np.int64), np.empty(n),
            np.empty((2 * max(arrow_bs, 1), max(arrow_nb, arrow_bs, 1))), np.empty((max(arrow_nb, 1), max(arrow_bs, 1))),
            np.empty(n))
