"""Status codes and the statistics vector of the compiled solver: the one definition.

The kernel (:func:`.solver_kernel.integrate`, every method) returns ``status`` as one of the
codes below and counts its work in an int64 vector whose slots are the ``ST_*`` indices;
:func:`.solver.solve` reads both and explains a status with :data:`STATUS_TEXT`.  A method's
step attempt reports one of the outcomes ``ACCEPTED`` ... ``FAILED`` to the driver loop.  Plain
module-level ints (no ``IntEnum``), so that numba reads them as compile-time constants in
the kernel.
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

# outcomes of one step attempt (a method's ``attempt``, read by the driver loop)
ACCEPTED = 0  #: the step passed its error test
REJECTED = 1  #: the error test failed (the values were finite): a smaller step
REJECTED_NONFINITE = 2  #: a non-finite value in the step: a smaller step, remembered for the diagnosis
REJECTED_UNSOLVED = 3  #: the iteration matrix was singular or the Newton iteration did not converge
FAILED = 4  #: the run cannot go on (a non-finite Jacobian): ends with NON_FINITE
#: "no component to report" in an attempt's result
KEEP = -2

# slots of the kernel's stats vector (``SolveResult.n_steps`` etc.)
ST_STEPS = 0  #: accepted steps
ST_REJECTED = 1  #: rejected step attempts
ST_RHS = 2  #: right-hand-side evaluations (the finite-difference Jacobian's included)
ST_JAC = 3  #: Jacobian evaluations
ST_LU = 4  #: factorisations of the iteration matrix
ST_EVENTS = 5  #: state events found (also those past the event log's size)
ST_EVENT_EVALS = 6  #: evaluations of the switching functions
ST_RESTARTS = 7  #: integration starts and restarts (tstops, events)
N_STATS = 8  #: length of the stats vector
