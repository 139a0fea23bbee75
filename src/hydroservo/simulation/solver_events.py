"""State-event location for the compiled solver (numba, nopython, cached).

:func:`first_event` finds the earliest sign change of a switching function in its allowed
direction over an accepted step and :func:`locate` brackets it by the Illinois method
(modified regula falsi; Dahlquist & Bjorck, *Numerical Methods*, 1974) on the kernel's dense
output -- the Rosenbrock interpolant, or the BDF one when ``bdf_order`` > 0.  The point
returned is the first one *strictly* past the surface (docs/solver.md, *Method*);
:func:`same_signs` checks that a re-integrated state at the event agrees with the dense
output about every surface before the Rosenbrock kernel restarts from it.
"""

from __future__ import annotations

import math

import numba as nb

from .solver_output import dense, dense_bdf
from .solver_status import ST_EVENT_EVALS


@nb.njit(cache=True, _nrt=False, error_model="numpy")
def _crossed(g_ref, g):
    """True when g has left the sign of the (non-zero) reference value g_ref."""
    if g == 0.0:
        return True
    return (g > 0.0) != (g_ref > 0.0)


@nb.njit(cache=True, _nrt=False, error_model="numpy")
def locate(events, k, t, h, y0, y1, K, p, gl, gr, tol_th, yrow, gbuf, stats, bdf_order):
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
            dense(th, y0, y1, K, yrow, 0)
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
def first_event(events, n_events, directions, t, h, t_new, y, ynew, K, p, g0, g1, yrow, gbuf, stats, bdf_order):
    """The first state event in the step (t, t_new = t + h], y -> ynew, on the continuous
    output K (``bdf_order``: see :func:`locate`): (index, direction, theta) of the earliest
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
            th = locate(events, k, t, h, y, ynew, K, p, gl, gr, tol_th, yrow, gbuf, stats, bdf_order)
            if th < th_ev:
                th_ev = th
                ev_k = k
                ev_dirn = dr
    return ev_k, ev_dirn, th_ev


@nb.njit(cache=True, _nrt=False, error_model="numpy")
def same_signs(g1, g2, n_events, k, g_ref_k):
    """True when the state with switching values g1 (the re-integrated one) is on the same
    side of every surface as the one with g2 (the dense output), and past surface k -- not
    on it while g2 is past it (see locate)."""
    for j in range(n_events):
        if j == k:
            if not _crossed(g_ref_k, g1[j]) or (g1[j] == 0.0 and g2[j] != 0.0):
                return False
        elif (g1[j] > 0.0) != (g2[j] > 0.0) or (g1[j] < 0.0) != (g2[j] < 0.0):
            return False
    return True
