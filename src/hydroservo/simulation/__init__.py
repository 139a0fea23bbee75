"""Simulation layer: the compiled stiff integrators (Rosenbrock and BDF), the servo-actuator
channel model and its scenarios, and the direct-drive valve of seed 002.

See docs/solver.md.  Importing this package is cheap; the compiled kernel is
loaded from numba's cache on the first :func:`solve` call.
"""

from .cache_guard import ensure_consistent_cache

ensure_consistent_cache()  # before any compiled kernel is loaded from numba's cache

from .solver import (  # noqa: E402
    MAX_STEPS,
    NON_FINITE,
    OK,
    STATUS_TEXT,
    STEP_UNDERFLOW,
    STOPPED,
    SolveResult,
    column_groups,
    solve,
    tableau_arrays,
)
from .solver_types import (
    CONTINUE,
    STOP,
    continue_at_event,
    dfdt_function,
    events_function,
    handler_function,
    jac_function,
    rhs_function,
    stop_at_event,
)

__all__ = [
    "solve",
    "SolveResult",
    "tableau_arrays",
    "column_groups",
    "OK",
    "MAX_STEPS",
    "STEP_UNDERFLOW",
    "NON_FINITE",
    "STOPPED",
    "STATUS_TEXT",
    "CONTINUE",
    "STOP",
    "rhs_function",
    "jac_function",
    "events_function",
    "dfdt_function",
    "handler_function",
    "stop_at_event",
    "continue_at_event",
]


def __getattr__(name):  # scipy.integrate is imported only when the reference path is used
    if name in ("solve_scipy", "ScipyResult"):
        from . import solver_reference

        return getattr(solver_reference, name)
    raise AttributeError(name)
