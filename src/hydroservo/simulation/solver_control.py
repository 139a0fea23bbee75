"""Step control shared by the compiled solver (numba, nopython, cached): machine
constants, finiteness checks, the component that limits a step, Hairer's initial step and
the (re)start of an integration segment.

* :func:`initial_step`: Hairer, Norsett & Wanner, *Solving ODEs I*, Sec. II.4 (subroutine
  HINIT), with the RMS norm scaled by ``atol + rtol |y|``.
* :func:`restart_segment`: at the start and at every tstop / state event, f0, the switching
  functions and the first step of the new segment.
* :func:`start_run`: the output rows at or before t0 and the first tstop after it.

The step-size controllers themselves are the methods' own (the PI and predictive rules in
:mod:`.solver_rosenbrock`, the NDF order / step rule in :mod:`.solver_bdf`).
"""

from __future__ import annotations

import math

import numba as nb

from .solver_status import ST_EVENT_EVALS, ST_RHS

#: float64 machine epsilon and its square root (finite-difference increments)
EPS = 2.220446049250313e-16
SQRT_EPS = 1.4901161193847656e-08


@nb.njit(cache=True, _nrt=False, error_model="numpy")
def first_nonfinite(v):
    for k in range(v.size):
        if not math.isfinite(v[k]):
            return k
    return -1


@nb.njit(cache=True, _nrt=False, error_model="numpy")
def first_nonfinite_row(J):
    """The first row of J holding a non-finite entry, or -1."""
    for i in range(J.shape[0]):
        for j in range(J.shape[1]):
            if not math.isfinite(J[i, j]):
                return i
    return -1


@nb.njit(cache=True, _nrt=False, error_model="numpy")
def worst(errvec):
    """Component with the largest scaled error (the first non-finite one if any)."""
    bad = first_nonfinite(errvec)
    if bad >= 0:
        return bad
    k_max = 0
    for k in range(errvec.size):
        if abs(errvec[k]) > abs(errvec[k_max]):
            k_max = k
    return k_max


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
def initial_step(rhs, t, y, p, f0, rtol, atol, order, h_max, dist, ytmp, ftmp):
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


@nb.njit(cache=True, _nrt=False, error_model="numpy")
def start_run(t_eval, tstops, t0, y, out):
    """The run's start: the output rows at t <= t0 get y; returns (first output row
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
def restart_segment(rhs, events, n_events, t, y, p, f0, g0, stats, use_h_init, h_init, h_max, rtol, atol, order,
                    dist, ytmp, ftmp):
    """At the start and every restart (tstop, event): f0 = f(t, y), the switching functions
    into g0 and the first step (``h_init`` on the first segment if given, else Hairer's
    estimate for a method of ``order``).  Returns (h, index of a non-finite f0 entry or -1)."""
    rhs(t, y, p, f0)
    stats[ST_RHS] += 1
    bad = first_nonfinite(f0)
    if bad >= 0:
        return 0.0, bad
    if n_events > 0:
        events(t, y, p, g0)
        stats[ST_EVENT_EVALS] += 1
    if use_h_init and h_init > 0.0:
        return min(h_init, h_max), -1
    stats[ST_RHS] += 1
    return initial_step(rhs, t, y, p, f0, rtol, atol, order, h_max, dist, ytmp, ftmp), -1
