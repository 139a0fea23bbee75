"""SciPy reference path on the same jitted right-hand side.

:func:`solve_scipy` runs ``scipy.integrate.solve_ivp`` (Radau, LSODA, BDF, ...)
on the very ``rhs(t, y, p, dydt)`` (and optional ``jac(t, y, p, J)``) that the
compiled solver uses, so accuracy tests and benchmarks compare integrators,
not models.  ``tstops`` are honoured by integrating segment by segment; each
segment ends one ulp before its stop, so a right-continuous input
("new value for t >= t_k") is seen exactly as the compiled solver sees it.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np


@dataclass
class ScipyResult:
    t: np.ndarray
    y: np.ndarray  # (len(t), n), same layout as SolveResult.y
    success: bool
    message: str
    nfev: int
    njev: int
    nlu: int
    n_steps: int
    wall_time: float


def scipy_functions(rhs, jac, p, n):
    """Python callables ``f(t, y)`` and ``J(t, y)`` (or None) around jitted model functions."""
    p = np.ascontiguousarray(p, dtype=np.float64)

    def f(t, y):
        out = np.empty(n)
        rhs(float(t), np.ascontiguousarray(y, dtype=np.float64), p, out)
        return out

    if jac is None:
        return f, None

    def J(t, y):
        out = np.zeros((n, n))
        jac(float(t), np.ascontiguousarray(y, dtype=np.float64), p, out)
        return out

    return f, J


def _counting(method, counter: list):
    """scipy's solver class ``method`` that counts its steps in ``counter[0]`` and keeps the
    time it reached in ``counter[1]`` (with ``t_eval`` solve_ivp returns only the output
    times, not the steps, nor where a failed run stopped)."""
    import scipy.integrate

    base = getattr(scipy.integrate, method) if isinstance(method, str) else method  # "LSODA" -> scipy.integrate.LSODA

    class Counting(base):
        def _step_impl(self):
            counter[0] += 1
            out = super()._step_impl()
            counter[1] = self.t
            return out

    Counting.__name__ = f"Counting{base.__name__}"
    return Counting


def solve_scipy(
    rhs,
    t0,
    t1,
    y0,
    p,
    t_eval=None,
    method="Radau",
    rtol=1e-10,
    atol=1e-12,
    jac=None,
    tstops=None,
    h_max=math.inf,
):
    """``solve_ivp`` on the jitted ``rhs``; output rows at ``t_eval`` (default ``[t0, t1]``).

    Returns a :class:`ScipyResult` (``y`` has one row per output time, like
    :class:`~hydroservo.simulation.solver.SolveResult`).  ``wall_time``
    excludes the first (compiling) call of the wrapped functions.
    """
    from scipy.integrate import solve_ivp  # imported lazily: keeps `import hydroservo.simulation` light
    y0 = np.asarray(y0, dtype=np.float64).ravel().copy()
    n = y0.size
    f, J = scipy_functions(rhs, jac, p, n)
    f(t0, y0)  # compile/load before timing
    if J is not None:
        J(t0, y0)
    te = np.array([t0, t1], float) if t_eval is None else np.asarray(t_eval, float).ravel()
    stops = [] if tstops is None else [float(s) for s in np.asarray(tstops, float).ravel() if t0 < s < t1]
    bounds = [float(t0)] + stops + [float(t1)]
    ys = np.full((te.size, n), np.nan)
    y = y0
    nfev = njev = nlu = nsteps = 0
    ok = True
    msg = ""
    kw = {} if J is None else {"jac": J}
    if math.isfinite(h_max):
        kw["max_step"] = h_max
    counter = [0, float(t0)]
    solver_class = _counting(method, counter)
    start = time.perf_counter()
    for i in range(len(bounds) - 1):
        a, b = bounds[i], bounds[i + 1]
        last = i == len(bounds) - 2
        # end interior segments one ulp early: no evaluation at t >= stop
        b_int = b if last else float(np.nextafter(b, -np.inf))
        sel = (te >= a) & (te <= b) if i == 0 else (te > a) & (te <= b)
        idx = np.nonzero(sel)[0]
        inner = idx[te[idx] <= b_int]
        # outputs through solve_ivp's t_eval (how one calls it; ~5 % faster than
        # dense_output=True and evaluating afterwards), plus the segment's end for the next one
        seg_t = te[inner]
        if not (seg_t.size and seg_t[-1] == b_int):
            seg_t = np.append(seg_t, b_int)
        steps_before = counter[0]
        sol = solve_ivp(f, (a, b_int), y, method=solver_class, rtol=rtol, atol=atol, t_eval=seg_t, **kw)
        nfev += sol.nfev
        njev += sol.njev
        nlu += sol.nlu
        nsteps += counter[0] - steps_before
        got = sol.y.shape[1]  # t_eval points reached
        k = min(got, inner.size)
        if k:
            ys[inner[:k]] = sol.y[:, :k].T
        if not sol.success:
            ok = False
            msg = f"{sol.message} (t = {counter[1]:.10g})"  # where the solver stopped
            break
        y = sol.y[:, -1].copy()
        ys[idx[te[idx] > b_int]] = y
    wall = time.perf_counter() - start
    return ScipyResult(te, ys, ok, msg or "ok", nfev, njev, nlu, nsteps, wall)
