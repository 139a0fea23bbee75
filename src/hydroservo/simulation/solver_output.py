"""Continuous (dense) output and result buffers of the compiled solver (numba, cached).

* :func:`dense`: the Rosenbrock interpolant ``y(t_n + theta h)`` from the step's end points
  and the coefficient rows ``K = H U`` of the tableau (Hairer & Wanner, *Solving ODEs II*,
  Sec. IV.7; the ``H`` rows of :mod:`.solver_tableaus`).
* :func:`dense_bdf`: the BDF interpolant, the polynomial of the backward differences
  (Shampine & Reichelt 1997; scipy's ``BdfDenseOutput``).
* :func:`result_arrays`: the output table, stats vector and event log the kernel returns.
"""

from __future__ import annotations

import numba as nb
import numpy as np

from .solver_status import N_STATS


@nb.njit(cache=True, _nrt=False, error_model="numpy", inline="always")
def dense(theta, y0, y1, K, out, r):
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


@nb.njit(cache=True, error_model="numpy")
def result_arrays(n_out, n, max_events):
    """The kernel's results: the output table (rows past the last valid one are set to NaN
    at the end), the counters and the event log (time, index, direction)."""
    m = max(max_events, 0)
    return (np.empty((n_out, n)), np.zeros(N_STATS, np.int64), np.full(m, np.nan), np.full(m, -1, np.int64),
            np.zeros(m, np.int64))
