"""The Jacobian ``df/dy`` and ``df/dt`` for the compiled solver (numba, nopython, cached).

:func:`jacobian`: the model's analytic ``jac`` or forward differences, one right-hand side
per group of structurally orthogonal columns (Curtis, Powell & Reid 1974; the groups come
from :func:`.solver.column_groups`), with increments ``sqrt(eps) max(|y_j|, typ_j)`` where
:func:`typical` gives ``typ = atol / rtol``; ``df/dt`` zero, from the model's ``dfdt`` or by a
forward (else backward) difference that does not reach the next discontinuity.
"""

from __future__ import annotations

import numba as nb

from .solver_control import SQRT_EPS


@nb.njit(cache=True, _nrt=False, error_model="numpy")
def typical(rtol, atol, typ):
    """typ[k] = atol[k] / rtol[k] (0 where rtol is 0): the scale below which a state counts
    as zero in the finite-difference increments."""
    for k in range(typ.size):
        typ[k] = atol[k] / rtol[k] if rtol[k] > 0.0 else 0.0


@nb.njit(cache=True, _nrt=False, error_model="numpy")
def jacobian(
    rhs, jac, use_jac, dfdt, time_mode, t, y, p, f0, J, ft, typ, t_lo, t_hi, dt_scale, ytmp, ftmp, dlt,
    color_ptr, color_cols, pattern,
):
    """Fill J = df/dy and ft = df/dt at (t, y). Returns the number of rhs calls.

    Finite differences perturb one group of structurally orthogonal columns per
    rhs call (``color_cols[color_ptr[g]:color_ptr[g+1]]``); ``pattern[i, j]``
    says which column a changed row belongs to.  Dense: one column per group.
    """
    n = y.size
    nrhs = 0
    if use_jac != 0:
        for i in range(n):
            for j in range(n):
                J[i, j] = 0.0
        jac(t, y, p, J)
    else:
        for k in range(n):
            ytmp[k] = y[k]
        n_groups = color_ptr.size - 1
        for g in range(n_groups):
            for q in range(color_ptr[g], color_ptr[g + 1]):
                j = color_cols[q]
                yj = y[j]
                delta = SQRT_EPS * max(abs(yj), typ[j])
                if not (delta > 0.0):
                    delta = SQRT_EPS
                ytmp[j] = yj + delta
                dlt[j] = ytmp[j] - yj
            rhs(t, ytmp, p, ftmp)
            nrhs += 1
            for q in range(color_ptr[g], color_ptr[g + 1]):
                j = color_cols[q]
                inv = 1.0 / dlt[j]
                for i in range(n):
                    if pattern[i, j]:
                        J[i, j] = (ftmp[i] - f0[i]) * inv
                    else:
                        J[i, j] = 0.0
                ytmp[j] = y[j]
    if time_mode == 1:
        for k in range(n):
            ft[k] = 0.0
    elif time_mode == 2:
        dfdt(t, y, p, ft)
    else:
        # forward difference unless that would reach the next discontinuity
        dt = SQRT_EPS * max(abs(t), dt_scale)
        tf = t + dt
        if tf < t_hi:
            dt = tf - t
            rhs(tf, y, p, ftmp)
            nrhs += 1
            inv = 1.0 / dt
            for k in range(n):
                ft[k] = (ftmp[k] - f0[k]) * inv
        else:
            tb = t - dt
            if tb >= t_lo:
                dt = t - tb
                rhs(tb, y, p, ftmp)
                nrhs += 1
                inv = 1.0 / dt
                for k in range(n):
                    ft[k] = (f0[k] - ftmp[k]) * inv
            else:
                for k in range(n):
                    ft[k] = 0.0
    return nrhs
