"""The compiled integrator's arguments, packed: model functions, integer options, real options
and the Rosenbrock tableau as four arrays with named slots.

:func:`.solver_kernel.integrate` takes fourteen arrays instead of some forty scalars and
arrays: the five model functions as one ``(5, 2)`` int64 table of addresses (rows ``FN_*``,
:func:`.solver_types.addresses`), the integer options (``IO_*``) and real options (``FO_*``)
as two vectors, and the tableau as one matrix (:func:`pack_tableau`), followed by the
problem's own arrays.  :func:`.solver.solve` packs them; nothing else needs to.  Plain
module-level ints, so that numba reads the slots as compile-time constants.
"""

from __future__ import annotations

import numba as nb
import numpy as np

#: the integration methods the kernel runs (``options[IO_METHOD]``)
ROSENBROCK = 0
BDF = 1

# rows of the functions table
FN_RHS, FN_JAC, FN_DFDT, FN_EVENTS, FN_HANDLER = range(5)
N_FUNCTIONS = 5

# integer options
IO_METHOD = 0  #: ROSENBROCK or BDF
IO_USE_JAC = 1  #: 1: the model's analytic Jacobian, 0: finite differences
IO_TIME_MODE = 2  #: df/dt: 0 finite difference, 1 autonomous (zero), 2 the model's dfdt
IO_N_EVENTS = 3  #: number of switching functions
IO_MAX_STEPS = 4  #: guard on step attempts
IO_MAX_EVENTS = 5  #: size of the event log
IO_ORDER = 6  #: the Rosenbrock method's order (Hairer's initial step)
IO_ERROR_ORDER = 7  #: the order of its embedded error estimate (step-size control)
IO_CONTROLLER = 8  #: 0 PI (Gustafsson / Soederlind), 1 predictive (Gustafsson 1994, RODAS)
IO_ARROW_NB = 9  #: border of a bordered block-diagonal Jacobian (0: dense)
IO_ARROW_BS = 10  #: its block size
IO_STAGES = 11  #: Rosenbrock stages s (tableau rows per block, see pack_tableau)
IO_DENSE_ROWS = 12  #: rows of the dense-output matrix H
N_INT_OPTIONS = 13

# real options
FO_T0 = 0
FO_T1 = 1
FO_H_MAX = 2
FO_H_INIT = 3  #: <= 0: automatic (Hairer's estimate)
FO_GAMMA = 4  #: the Rosenbrock method's diagonal gamma
N_REAL_OPTIONS = 5


def pack_tableau(A, C, c, d, m, e, H) -> np.ndarray:
    """One ``(2 s + 4 + nq, s)`` matrix of a Rosenbrock tableau: rows ``A`` (s), ``C`` (s),
    ``c``, ``d``, ``m``, ``e`` (one each) and ``H`` (nq) -- the layout :func:`unpack_tableau`
    reads."""
    s = len(c)
    rows = [np.asarray(A, float).reshape(s, s), np.asarray(C, float).reshape(s, s)]
    rows += [np.asarray(v, float).reshape(1, s) for v in (c, d, m, e)]
    rows.append(np.asarray(H, float).reshape(-1, s))
    return np.ascontiguousarray(np.vstack(rows))


_TABLES: dict = {}


def pack_functions(rhs_at, jac_at, dfdt_at, events_at, handler_at) -> np.ndarray:
    """The ``(5, 2)`` table of the model functions' address pairs (rows ``FN_*``), made once
    per combination of the (cached, :func:`.solver_types.addresses`) address arrays."""
    key = (id(rhs_at), id(jac_at), id(dfdt_at), id(events_at), id(handler_at))
    hit = _TABLES.get(key)
    if hit is not None and all(a is b for a, b in zip(hit[0], (rhs_at, jac_at, dfdt_at, events_at, handler_at))):
        return hit[1]
    table = np.ascontiguousarray(np.vstack((rhs_at, jac_at, dfdt_at, events_at, handler_at)), dtype=np.int64)
    _TABLES[key] = ((rhs_at, jac_at, dfdt_at, events_at, handler_at), table)  # the arrays kept alive with their ids
    return table


@nb.njit(cache=True, error_model="numpy")
def unpack_tableau(tableau, s, nq):
    """``(A, C, c, d, m, e, H)`` of a packed tableau, as contiguous copies (made once per run)."""
    A = tableau[0:s].copy()
    C = tableau[s:2 * s].copy()
    c = tableau[2 * s].copy()
    d = tableau[2 * s + 1].copy()
    m = tableau[2 * s + 2].copy()
    e = tableau[2 * s + 3].copy()
    H = tableau[2 * s + 4:2 * s + 4 + nq].copy()
    return A, C, c, d, m, e, H
