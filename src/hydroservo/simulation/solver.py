"""Compiled stiff integrator for hydroservo's simulations (Python API).

:func:`solve` integrates ``y' = f(t, y, p)`` with an L-stable, stiffly accurate
Rosenbrock method (Rodas5P, order 5(4), of Steinebach 2023 by default; Rodas4,
order 4(3), of Hairer & Wanner 1996 on request; coefficients and sources in
:mod:`.solver_tableaus`), embedded error estimate, PI step-size control,
Hairer's initial-step selection, continuous (dense) output at ``t_eval``,
exact landing on input discontinuities (``tstops``) and located state events
with restart; or, with ``method="bdf"``, the variable-order NDF that keeps its Jacobian.
The integration loop is one numba kernel (:func:`.solver_kernel.integrate`, ``cache=True``:
one driver loop, the methods' steps in :mod:`.solver_rosenbrock` and :mod:`.solver_bdf`)
that takes the model's functions as compiled addresses, so it is compiled once for all
models and methods and later processes load it from numba's on-disk cache.

Model functions (see :mod:`.solver_types`; decorate with ``@rhs_function``
etc., or any ``numba.njit(cache=True)`` function with the same arguments)::

    rhs(t, y, p, dydt)                  write f into dydt
    jac(t, y, p, J)                     optional analytic df/dy (J pre-zeroed)
    dfdt(t, y, p, ft)                   optional analytic df/dt
    events(t, y, p, g)                  optional n_events switching functions
    handler(t, y, p, index, direction)  optional; 0 = continue, 1 = stop

Status codes: 0 reached t1, 1 max_steps exceeded, 2 step size underflow,
3 non-finite state, right-hand side or Jacobian, 4 stopped by the event
handler (a terminal event; the default handler stops at the first state
event).  On any status the rows of ``y`` up to ``n_valid`` are computed
values, the later rows are NaN, and ``t_final``/``y_final`` are the last
accepted time and state.  See docs/solver.md for the full contract and the
event / mode-switching pattern.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Callable, Sequence

import numba as nb
import numpy as np

from ..errors import CalculationError, InputError
from .solver_status import (
    MAX_STEPS,
    NON_FINITE,
    OK,
    ST_EVENT_EVALS,
    ST_JAC,
    ST_LU,
    ST_REJECTED,
    ST_RESTARTS,
    ST_RHS,
    ST_STEPS,
    STATUS_TEXT,
    STEP_UNDERFLOW,
    STOPPED,
)
from .solver_options import (
    BDF,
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
    N_INT_OPTIONS,
    N_REAL_OPTIONS,
    ROSENBROCK,
    pack_functions,
    pack_tableau,
)
from .solver_tableaus import TABLEAUS
from .solver_types import (
    CONTINUE,
    DFDT_SIGNATURE,
    EVENTS_SIGNATURE,
    HANDLER_SIGNATURE,
    JAC_SIGNATURE,
    RHS_SIGNATURE,
    STOP,
    DirectCall,
    addresses,
    continue_at_event,
    no_dfdt,
    no_events,
    no_jac,
    stop_at_event,
)

__all__ = [
    "OK",
    "MAX_STEPS",
    "STEP_UNDERFLOW",
    "NON_FINITE",
    "STOPPED",
    "CONTINUE",
    "STOP",
    "STATUS_TEXT",
    "SolveResult",
    "solve",
    "tableau_arrays",
    "METHODS",
    "check_method",
    "column_groups",
    "stop_at_event",
    "continue_at_event",
]

_TAB_CACHE: dict[str, tuple] = {}
#: the integration methods of :func:`solve`: the Rosenbrock tableaus and the BDF (NDF) kernel
METHODS = (*sorted(TABLEAUS), "bdf")


def check_method(method: str) -> str:
    """``method`` in lower case, or an InputError naming the known methods."""
    key = str(method).lower()
    if key not in METHODS:
        raise InputError("method", method, f"is not a known method; expected one of {', '.join(METHODS)}")
    return key


_CONTROLLERS = {"pi": 0, "predictive": 1}


def tableau_arrays(method: str = "rodas5p") -> tuple:
    """The tableau arguments ``(A, C, c, d, m, e, H, gamma, order, error_order)`` of the kernel."""
    key = method.lower()
    if key not in TABLEAUS:
        raise InputError("method", method, f"is not a known method; expected one of {sorted(TABLEAUS)}")
    if key not in _TAB_CACHE:
        tb = TABLEAUS[key]
        f = lambda a: np.ascontiguousarray(a, dtype=np.float64)  # noqa: E731
        _TAB_CACHE[key] = (
            f(tb.A),
            f(tb.C),
            f(tb.c),
            f(tb.d),
            f(tb.m),
            f(tb.e),
            f(tb.H),
            float(tb.gamma),
            int(tb.order),
            int(tb.error_order),
        )
    return _TAB_CACHE[key]


#: the BDF method has no tableau: an empty one of the packed shape (no stages, no dense rows)
_NO_TABLEAU = np.zeros((4, 0))


def packed_tableau(method: str) -> tuple:
    """``(tableau, gamma, order, error_order)`` of ``method`` as the kernel takes them
    (:func:`.solver_options.pack_tableau`); the BDF method has none (its constants are its own)."""
    key = method.lower()
    if key == "bdf":
        return _NO_TABLEAU, 0.0, 1, 1
    hit = _PACKED.get(key)
    if hit is None:
        A, C, c, d, m, e, H, gamma, order, error_order = tableau_arrays(key)
        hit = _PACKED[key] = (pack_tableau(A, C, c, d, m, e, H), gamma, order, error_order)
    return hit


_PACKED: dict[str, tuple] = {}


@dataclass
class SolveResult:
    """Outcome of :func:`solve`.

    ``y[i]`` is the state at ``t[i]`` (rows = output times, columns = states);
    rows ``i >= n_valid`` were not reached and hold NaN.
    """

    t: np.ndarray
    y: np.ndarray
    n_valid: int
    status: int
    t_final: float
    y_final: np.ndarray
    fail_component: int
    h_last: float
    n_steps: int
    n_rejected: int
    n_rhs: int
    n_jac: int
    n_lu: int
    n_event_evals: int
    n_restarts: int
    n_jac_groups: int
    event_t: np.ndarray
    event_index: np.ndarray
    event_direction: np.ndarray
    n_events_total: int
    p: np.ndarray
    method: str
    wall_time: float = 0.0
    state_names: Sequence[str] | None = field(default=None, repr=False)

    @property
    def success(self) -> bool:
        """True when the run reached t1 or was stopped on purpose by the handler."""
        return self.status in (OK, STOPPED)

    @property
    def n_events(self) -> int:
        """Number of state events located (events beyond the log size are counted, not logged)."""
        return self.n_events_total

    @property
    def events_logged(self) -> list[tuple[float, int, int]]:
        """Logged events as (time, index, direction)."""
        k = min(self.n_events_total, self.event_t.size)
        return [(float(self.event_t[i]), int(self.event_index[i]), int(self.event_direction[i])) for i in range(k)]

    def _name(self, i: int) -> str:
        if self.state_names is not None and 0 <= i < len(self.state_names):
            return f"{self.state_names[i]} (y[{i}])"
        return f"y[{i}]"

    @property
    def message(self) -> str:
        """One line saying what happened, when and (on failure) where."""
        text = STATUS_TEXT.get(self.status, f"unknown status {self.status}")
        if self.status == OK:
            return f"{text} t = {self.t_final:.10g} s in {self.n_steps} steps"
        if self.status == STOPPED:
            return f"{text} at t = {self.t_final:.10g} s"
        where = ""
        if self.fail_component >= 0:
            v = self.y_final[self.fail_component]
            what = "first non-finite component" if self.status == NON_FINITE else "component limiting the step"
            where = f"; {what}: {self._name(self.fail_component)}, {v:.6g} at the last accepted step"
        extra = f" after {self.n_steps + self.n_rejected} step attempts" if self.status == MAX_STEPS else ""
        return (
            f"{text}{extra}: integration stopped at t = {self.t_final:.10g} s (last step size tried "
            f"{self.h_last:.3g} s){where}; {self.n_valid} of {self.t.size} output rows are valid"
        )

    def raise_for_status(self) -> "SolveResult":
        """Raise :class:`~hydroservo.errors.CalculationError` unless :attr:`success`."""
        if not self.success:
            raise CalculationError(self.message)
        return self


@nb.njit(nb.int64(nb.float64, nb.float64, *[nb.float64[::1]] * 5), cache=True, _nrt=False, error_model="numpy")
def _first_invalid(t0, t1, y0, te, rt, at, ts):
    """0 if the arrays are valid, else the number of the first failed check (_raise_invalid).

    Compiled: ten numpy reductions and temporaries on a 10 001-sample ``t_eval`` took ~15 us
    of a 0.45 ms solve.  Every comparison is written so that a NaN fails it."""
    for v in y0:
        if not math.isfinite(v):
            return 1
    if te.size:
        if not (te[0] >= t0 and te[-1] <= t1):
            return 2
        bad = 0  # counted without an early exit, so the loop vectorises (10 001 samples: ~2 us)
        for i in range(1, te.size):
            bad += not te[i] >= te[i - 1]
        if bad:
            return 2
    for r in rt:
        if not (0.0 <= r <= 1.0):
            return 3
    for r in rt:
        if 0.0 < r < 1e-14:
            return 4
    for a in at:
        if not a > 0.0:
            return 5
    for i in range(ts.size):
        if not math.isfinite(ts[i]) or (i > 0 and not ts[i] > ts[i - 1]):
            return 6
    return 0


_FIRST_INVALID = DirectCall(_first_invalid)


def _raise_invalid(code: int, t0, t1, y0, te, rtol, atol, tstops) -> None:
    if code == 1:
        raise InputError("y0", y0, "must be finite")
    if code == 2:
        raise InputError("t_eval", f"[{te[0]:g} .. {te[-1]:g}] ({te.size} values)", f"must be increasing within [{t0}, {t1}]")
    if code == 3:
        raise InputError("rtol", rtol, "must be within [0, 1]")
    if code == 4:
        raise InputError("rtol", rtol, "must be at least 1e-14 (double precision limit)")
    if code == 5:
        raise InputError("atol", atol, "must be positive")
    raise InputError("tstops", tstops, "must be finite and strictly increasing")


def _as_vector(name: str, value, n: int) -> np.ndarray:
    if isinstance(value, (float, int)) and not isinstance(value, bool):  # the common case, checked as a scalar
        if not math.isfinite(value):
            raise InputError(name, value, "must be finite")
        return np.full(n, float(value))
    arr = np.asarray(value, dtype=np.float64)
    if arr.ndim == 0:
        arr = np.full(n, float(arr))
    if arr.shape != (n,):
        raise InputError(name, value, f"must be a scalar or have one value per state ({n})")
    if not np.isfinite(arr).all():
        raise InputError(name, value, "must be finite")
    return np.ascontiguousarray(arr)


_DENSE_GROUPS: dict[int, tuple] = {}


def column_groups(sparsity) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Group structurally orthogonal Jacobian columns (greedy colouring, largest degree first).

    ``sparsity[i, j]`` true where df_i/dy_j may be non-zero.  Returns the
    kernel's ``(color_ptr, color_cols, pattern)``: columns of group g are
    ``color_cols[color_ptr[g]:color_ptr[g + 1]]``; no row has two of them
    (Curtis, Powell & Reid 1974), so one rhs call per group gives their columns.
    """
    S = np.ascontiguousarray(np.asarray(sparsity, dtype=bool))
    n = S.shape[0]
    if S.shape != (n, n):
        raise InputError("jac_sparsity", S.shape, "must be a square n x n array")
    order = np.argsort(-S.sum(axis=0), kind="stable")
    color = np.full(n, -1, np.int64)
    rows_used: list[np.ndarray] = []  # per group: rows already touched
    for j in order:
        rows = S[:, j]
        for g, used in enumerate(rows_used):
            if not np.any(used & rows):
                color[j] = g
                used |= rows
                break
        else:
            color[j] = len(rows_used)
            rows_used.append(rows.copy())
    cols = np.argsort(color, kind="stable").astype(np.int64)
    counts = np.bincount(color, minlength=len(rows_used))
    ptr = np.concatenate([[0], np.cumsum(counts)]).astype(np.int64)
    return np.ascontiguousarray(ptr), np.ascontiguousarray(cols), S


def _dense_groups(n: int) -> tuple:
    if n not in _DENSE_GROUPS:
        _DENSE_GROUPS[n] = (np.arange(n + 1, dtype=np.int64), np.arange(n, dtype=np.int64), np.ones((n, n), bool))
    return _DENSE_GROUPS[n]


_DIRECT: dict = {}


def _kernel() -> DirectCall:
    """The compiled integrator (:func:`.solver_kernel.integrate`, every method), called through
    its compiled entry point (:class:`DirectCall`); the module is imported, i.e. the cached
    kernel loaded, on first use."""
    hit = _DIRECT.get("kernel")
    if hit is None:
        from .solver_kernel import integrate

        hit = _DIRECT["kernel"] = DirectCall(integrate)
    return hit


def _check_compiled(name: str, fn) -> None:
    if not (hasattr(fn, "py_func") or hasattr(fn, "address") or hasattr(fn, "__wrapper_address__")):
        raise InputError(
            name,
            getattr(fn, "__name__", fn),
            "must be a numba-compiled function (numba.njit or the hydroservo.simulation decorators such as "
            "@rhs_function), not a plain Python function",
        )


def solve(
    rhs: Callable,
    jac: Callable | None,
    t0: float,
    t1: float,
    y0,
    p,
    t_eval=None,
    rtol=1e-6,
    atol=1e-9,
    h_max: float = math.inf,
    max_steps: int = 1_000_000,
    tstops=None,
    events: Callable | None = None,
    n_events: int = 0,
    *,
    handler: Callable | None = None,
    directions=None,
    dfdt: Callable | None = None,
    autonomous: bool = False,
    jac_sparsity=None,
    h_init: float = 0.0,
    max_events: int = 1_000,
    method: str = "rodas5p",
    copy_p: bool = True,
    state_names: Sequence[str] | None = None,
    controller: str = "pi",
    arrow: tuple[int, int] | None = None,
) -> SolveResult:
    """Integrate ``y' = rhs(t, y, p)`` from ``t0`` to ``t1`` (``t1 > t0``).

    Parameters
    ----------
    rhs, jac
        Jitted model functions (``jac`` may be None: compiled forward-difference
        Jacobian with increments ``sqrt(eps) * max(|y_j|, atol_j / rtol_j)``).
    y0, p
        Initial state and flat float64 parameter vector (the model defines its
        layout; mode flags live in it too, see docs/solver.md).
    t_eval
        Increasing output times in [t0, t1] (dense output, no extra steps).
        None gives ``[t0, t1]``.
    rtol, atol
        Scalars or one value per state; error test on
        ``atol_i + rtol_i * max(|y_i|)``, RMS norm.
    h_max, max_steps, h_init
        Largest step, guard on step attempts (accepted + rejected), first step
        (0: Hairer's automatic choice, also used at every restart).
    tstops
        Strictly increasing times at which the model's inputs jump. The solver
        lands on each exactly and restarts; no right-hand-side evaluation of a
        step ending at a tstop uses ``t >= tstop``, so an input written as
        "new value for t >= t_k" is seen only after the stop.
    events, n_events, directions
        ``events(t, y, p, g)`` writes ``n_events`` switching functions; a sign
        change (filtered by ``directions[k]``: +1 rising only, -1 falling only,
        0 both) is located on the dense output to ~1e-12 relative in t.  A
        function exactly 0 counts as "inactive": leaving 0 is not a crossing.
    handler
        ``handler(t, y, p, index, direction) -> int`` called at each event
        (index >= 0) and at each tstop (index = -(k + 1) for ``tstops[k]``,
        direction 0); may change ``y`` and ``p``; return 0 to restart and go
        on, 1 to stop (status 4).  Default: stop at the first state event.
    jac_sparsity
        Optional n x n boolean pattern of df/dy for the finite-difference
        Jacobian: structurally orthogonal columns are perturbed together
        (one rhs call per column group instead of one per state).  May also
        be the tuple returned by :func:`column_groups` (computed once).
    dfdt, autonomous
        df/dt for the Rosenbrock stages: analytic ``dfdt``, zero
        (``autonomous=True``) or a forward difference (default).
    max_events
        Size of the event log (``event_t`` etc.); further events are counted
        in ``n_events_total`` but not logged.
    method
        ``"rodas5p"`` (default) or ``"rodas4"`` (Rosenbrock, :mod:`.solver_kernel`), or
        ``"bdf"``: the variable-order NDF of :mod:`.solver_bdf`, which keeps its Jacobian
        and factorisation over many steps (``dfdt``, ``autonomous`` and ``controller`` do
        not apply to it).
    copy_p
        Work on a copy of ``p`` (returned as ``result.p``); False lets the
        handler's changes land in the caller's array.
    state_names
        Optional names of the states, used in ``result.message``.
    controller
        Step-size rule after an accepted step: ``"pi"`` (default; PI controller,
        Gustafsson / Soederlind) or ``"predictive"`` (Gustafsson's predictive
        rule, Hairer & Wanner II, IV.8, eq. 8.21, as in RODAS; about 16 % fewer
        rhs calls on the servo benchmarks, docs/performance.md).
    arrow
        ``(border, block)``: the Jacobian is bordered block-diagonal -- the first
        ``border`` states couple to all, the others form diagonal blocks of
        ``block`` states coupled only to themselves and the border (the
        platform: 12 rigid-body states and one block per actuator channel).
        ``W`` is then factored through its Schur complement, O(border^2 n)
        instead of O(n^3).  Entries outside the pattern are ignored, so give it
        only for a model whose Jacobian has that structure.

    Each call has a fixed cost of roughly 0.04-0.07 ms on top of the integration: argument
    checks, and the kernel called through its compiled entry point
    (:class:`~hydroservo.simulation.solver_types.DirectCall`: no per-call type dispatch).  The
    model functions reach the kernel as their compiled addresses, looked up once per function
    object (:func:`~hydroservo.simulation.solver_types.addresses`), so any numba dispatcher of
    the right signature costs the same, and an exception raised in one reaches the caller.
    """
    import time

    _check_compiled("rhs", rhs)
    for name, fn in (("jac", jac), ("events", events), ("handler", handler), ("dfdt", dfdt)):
        if fn is not None:
            _check_compiled(name, fn)
    t0 = float(t0)
    t1 = float(t1)
    if not (math.isfinite(t0) and math.isfinite(t1)):
        raise InputError("t_span", (t0, t1), "must be finite")
    if not t1 > t0:
        raise InputError("t1", t1, f"must be greater than t0 = {t0}")
    y0a = np.ascontiguousarray(np.asarray(y0, dtype=np.float64).ravel().copy())
    n = y0a.size
    if n == 0:
        raise InputError("y0", y0, "must have at least one state")
    if copy_p:
        pa = np.ascontiguousarray(np.asarray(p, dtype=np.float64).ravel().copy())
        if pa.size == 0:
            pa = np.zeros(1)
    else:
        if not (
            isinstance(p, np.ndarray) and p.dtype == np.float64 and p.ndim == 1 and p.flags.c_contiguous and p.size
        ):
            raise InputError("p", type(p).__name__, "must be a 1-D contiguous float64 array when copy_p=False")
        pa = p

    if t_eval is None:
        te = np.array([t0, t1])
    else:
        te = np.ascontiguousarray(np.asarray(t_eval, dtype=np.float64).ravel())

    rt = _as_vector("rtol", rtol, n)
    at = _as_vector("atol", atol, n)

    h_max = float(h_max)
    if not h_max > 0:
        raise InputError("h_max", h_max, "must be positive")
    h_max = min(h_max, t1 - t0)
    if int(max_steps) < 1:
        raise InputError("max_steps", max_steps, "must be at least 1")

    if tstops is None:
        ts = np.zeros(0)
    else:
        ts = np.ascontiguousarray(np.asarray(tstops, dtype=np.float64).ravel())
    bad = _FIRST_INVALID(t0, t1, y0a, te, rt, at, ts)  # the array checks, compiled (one pass each)
    if bad:
        _raise_invalid(bad, t0, t1, y0, te, rtol, atol, tstops)

    n_events = int(n_events)
    if events is None:
        if n_events:
            raise InputError("n_events", n_events, "needs an events function")
        events = no_events
    elif n_events < 1:
        raise InputError("n_events", n_events, "must be at least 1 when an events function is given")
    if directions is None:
        dirs = np.zeros(max(n_events, 1), np.int64)
    else:
        dirs = np.ascontiguousarray(np.asarray(directions, dtype=np.int64).ravel())
        if dirs.size != n_events or np.any(np.abs(dirs) > 1):
            raise InputError("directions", directions, f"must hold {n_events} values of -1, 0 or +1")

    if dfdt is not None:
        time_mode = 2
    elif autonomous:
        time_mode = 1
        dfdt = no_dfdt
    else:
        time_mode = 0
        dfdt = no_dfdt

    if jac is not None or jac_sparsity is None:
        color_ptr, color_cols, pattern = _dense_groups(n)
    else:
        if isinstance(jac_sparsity, tuple) and len(jac_sparsity) == 3:
            color_ptr, color_cols, pattern = jac_sparsity  # precomputed by column_groups()
        else:
            color_ptr, color_cols, pattern = column_groups(jac_sparsity)
        if pattern.shape != (n, n):
            raise InputError("jac_sparsity", pattern.shape, f"must be {n} x {n}")

    if controller not in _CONTROLLERS:
        raise InputError("controller", controller, f"must be one of {sorted(_CONTROLLERS)}")
    arrow_nb, arrow_bs = 0, 1
    if arrow is not None:
        arrow_nb, arrow_bs = int(arrow[0]), int(arrow[1])
        if arrow_nb < 1 or arrow_bs < 1 or (n - arrow_nb) % arrow_bs or arrow_nb >= n:
            raise InputError("arrow", arrow, f"must be (border, block) with border >= 1 and {n} - border a multiple of block")
    method = check_method(method)
    kernel = _kernel()
    tableau, gamma, order, error_order = packed_tableau(method)
    functions = pack_functions(
        addresses(rhs, RHS_SIGNATURE),
        addresses(no_jac if jac is None else jac, JAC_SIGNATURE),
        addresses(dfdt, DFDT_SIGNATURE),
        addresses(events, EVENTS_SIGNATURE),
        addresses(stop_at_event if handler is None else handler, HANDLER_SIGNATURE),
    )
    opts = [0] * N_INT_OPTIONS  # filled as a list, one array made at the end (~1 us, not ~3)
    opts[IO_METHOD] = BDF if method == "bdf" else ROSENBROCK
    opts[IO_USE_JAC] = 0 if jac is None else 1
    opts[IO_TIME_MODE] = time_mode
    opts[IO_N_EVENTS] = n_events
    opts[IO_MAX_STEPS] = int(max_steps)
    opts[IO_MAX_EVENTS] = int(max_events)
    opts[IO_ORDER] = order
    opts[IO_ERROR_ORDER] = error_order
    opts[IO_CONTROLLER] = _CONTROLLERS[controller]
    opts[IO_ARROW_NB] = arrow_nb
    opts[IO_ARROW_BS] = arrow_bs
    opts[IO_STAGES] = tableau.shape[1]
    opts[IO_DENSE_ROWS] = tableau.shape[0] - 2 * tableau.shape[1] - 4
    options = np.array(opts, np.int64)
    vals = [0.0] * N_REAL_OPTIONS
    vals[FO_T0] = t0
    vals[FO_T1] = t1
    vals[FO_H_MAX] = h_max
    vals[FO_H_INIT] = float(h_init)
    vals[FO_GAMMA] = gamma
    reals = np.array(vals)
    start = time.perf_counter()
    (out, n_valid, tf, yf, status, fail_comp, h_last, stats, ev_t, ev_idx, ev_dir, n_ev) = kernel(
        functions, options, reals, tableau, color_ptr, color_cols, pattern, dirs, y0a, pa, te, rt, at, ts)
    wall = time.perf_counter() - start
    return SolveResult(
        t=te,
        y=out,
        n_valid=int(n_valid),
        status=int(status),
        t_final=float(tf),
        y_final=yf,
        fail_component=int(fail_comp),
        h_last=float(h_last),
        n_steps=int(stats[ST_STEPS]),
        n_rejected=int(stats[ST_REJECTED]),
        n_rhs=int(stats[ST_RHS]),
        n_jac=int(stats[ST_JAC]),
        n_lu=int(stats[ST_LU]),
        n_event_evals=int(stats[ST_EVENT_EVALS]),
        n_restarts=int(stats[ST_RESTARTS]),
        n_jac_groups=int(color_ptr.size - 1) if jac is None else 0,
        event_t=ev_t,
        event_index=ev_idx,
        event_direction=ev_dir,
        n_events_total=int(n_ev),
        p=pa,
        method=method.lower(),
        wall_time=wall,
        state_names=state_names,
    )
