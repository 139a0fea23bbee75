"""Status codes and the statistics vector of the compiled solver kernels: the one definition.

Both kernels (:func:`.solver_kernel.integrate`, Rosenbrock, and :func:`.solver_bdf.integrate_bdf`,
BDF) return ``status`` as one of the codes below and count their work in an int64 vector whose
slots are the ``ST_*`` indices; :func:`.solver.solve` reads both and explains a status with
:data:`STATUS_TEXT`.  Plain module-level ints (no ``IntEnum``), so that numba reads them as
compile-time constants in the kernels.
"""

from __future__ import annotations

# status codes (``SolveResult.status``)
OK = 0  #: reached t1
MAX_STEPS = 1  #: max_steps step attempts exceeded
STEP_UNDERFLOW = 2  #: the step size fell below rounding of t
NON_FINITE = 3  #: non-finite state, right-hand side or Jacobian
STOPPED = 4  #: the event handler asked to stop (a terminal event or tstop)

STATUS_TEXT = {
    OK: "reached the end time",
    MAX_STEPS: "maximum number of steps exceeded",
    STEP_UNDERFLOW: "step size underflow (the solution changes faster than the step size can resolve)",
    NON_FINITE: "non-finite value in the state, right-hand side or Jacobian",
    STOPPED: "stopped by the event handler",
}

# slots of the kernels' stats vector (``SolveResult.n_steps`` etc.)
ST_STEPS = 0  #: accepted steps
ST_REJECTED = 1  #: rejected step attempts
ST_RHS = 2  #: right-hand-side evaluations (the finite-difference Jacobian's included)
ST_JAC = 3  #: Jacobian evaluations
ST_LU = 4  #: factorisations of the iteration matrix
ST_EVENTS = 5  #: state events found (also those past the event log's size)
ST_EVENT_EVALS = 6  #: evaluations of the switching functions
ST_RESTARTS = 7  #: integration starts and restarts (tstops, events)
N_STATS = 8  #: length of the stats vector
