"""Steady motion of a differential piston with its servovalve fully open (hard over).

The seed's §6.5 maximum velocity is v = Q/A1 with Q the valve's flow at the drop the
load leaves it (seed 000 §6.5 a; eqs. 5.2-5.3).  The jack also loses flow to the
paths the simulator carries beside the valve's metering edges, and its friction adds
to the load.  :func:`steady_full_opening` solves the steady balances of exactly those
paths, the ones ``simulation/channel_model.py`` integrates:

* metering edges (seed 000 eq. 5.1), supply edge k, return edge m k (§5.5), with the
  null-leakage conductance g_l on each of the four edges (laminar, q = g_l dp);
* bearing leakage (seed 000 §3): cap and rod chambers to drain (G_1, G_2), cap to rod
  across the piston (G_i), all laminar;
* the force balance p1 A1 - p2 A2 = F + F_c + b v (Coulomb friction F_c, viscous b:
  the load's and the bearings' film damping).

Extension is solved; retraction is the same problem with the areas swapped and the
port ratio inverted (the caller swaps them).  Assumed: incompressible steady state,
no port-passage drop (a passage sized for 1 % of supply at rated flow costs about
0.4 % of the velocity), no cavitation, the spool at full opening.  With every loss
zero the result is :func:`hydroservo.calcs.valve.velocity_with_rated_flow` exactly
(tested).
"""

from __future__ import annotations

import math

from hydroservo.calcs.valve import metered_edge_pressure_drop
from hydroservo.errors import CalculationError


def _residuals(v: float, p1: float, k: float, m: float, a1: float, a2: float, ps: float, pt: float, force: float,
               coulomb: float, viscous: float, g_null: float, g_cap: float, g_rod: float, g_int: float):
    """(cap-side flow balance, rod-side flow balance, rod pressure, flow drawn from supply) at
    velocity v and cap pressure p1 (extension)."""
    p2 = (p1 * a1 - force - coulomb - viscous * v) / a2
    s1, s4 = ps - p1, p2 - pt
    q_in = k * math.copysign(math.sqrt(abs(s1)), s1) + g_null * (ps - p1) - g_null * (p1 - pt)
    q_out = m * k * math.copysign(math.sqrt(abs(s4)), s4) + g_null * (p2 - pt) - g_null * (ps - p2)
    q_int = g_int * (p1 - p2)
    r_cap = q_in - a1 * v - q_int - g_cap * (p1 - pt)
    r_rod = q_out - a2 * v - q_int + g_rod * (p2 - pt)
    # from supply: the open P->A edge and the null leakage of both supply edges
    q_supply = k * math.copysign(math.sqrt(abs(s1)), s1) + g_null * (ps - p1) + g_null * (ps - p2)
    return r_cap, r_rod, p2, q_supply


def steady_full_opening(k: float, m: float, a1: float, a2: float, ps: float, pt: float, force: float,
                        coulomb: float = 0.0, viscous: float = 0.0, g_null: float = 0.0, g_cap: float = 0.0,
                        g_rod: float = 0.0, g_int: float = 0.0) -> tuple[float, float, float, float]:
    """Steady extension velocity, chamber pressures and the flow drawn from supply
    (v, p1, p2, q_supply) at full opening.

    ``k``: supply-edge land coefficient at full opening (m^3/s/Pa^0.5,
    :func:`hydroservo.calcs.valve.land_coefficient_from_rating` with x_max = 1); ``m``:
    return-edge over supply-edge area; ``a1`` the driven area, ``a2`` the exhausting one;
    ``force`` the load opposing the motion (N); conductances in m^3/(s Pa).

    Newton's method on (v, p1) from the loss-free solution (seed 000 §5.5's matched-edge
    drop, :func:`metered_edge_pressure_drop`), with a finite-difference Jacobian; each
    balance is smooth and monotone near the solution.  A load the valve cannot move
    (no drop left across the supply edge) is a CalculationError."""
    r = a1 / a2
    s = metered_edge_pressure_drop(ps, pt, force / a1, r, m)
    if s <= 0.0:
        raise CalculationError(f"the load {force:.6g} N leaves no pressure drop across the valve: "
                               f"it stalls the actuator (supply {ps:.6g} Pa on {a1:.6g} m^2)")
    v = k * math.sqrt(s) / a1
    p1 = ps - s
    scale_q, scale_p, scale_v = max(k * math.sqrt(s), 1e-30), max(ps, 1.0), max(v, 1e-12)
    args = (k, m, a1, a2, ps, pt, force, coulomb, viscous, g_null, g_cap, g_rod, g_int)
    for _ in range(50):
        f1, f2, _p2, _q = _residuals(v, p1, *args)
        if max(abs(f1), abs(f2)) < 1e-13 * scale_q:
            break
        dv, dp = 1e-7 * scale_v, 1e-7 * scale_p
        a11, a21, _, _ = _residuals(v + dv, p1, *args)
        a12, a22, _, _ = _residuals(v, p1 + dp, *args)
        j11, j21, j12, j22 = (a11 - f1) / dv, (a21 - f2) / dv, (a12 - f1) / dp, (a22 - f2) / dp
        det = j11 * j22 - j12 * j21
        if det == 0.0 or not math.isfinite(det):
            break
        step_v = (f1 * j22 - f2 * j12) / det
        step_p = (j11 * f2 - j21 * f1) / det
        # damped: keep the supply edge's drop positive
        lam = 1.0
        while lam > 1e-6 and ps - (p1 - lam * step_p) <= 0.0:
            lam *= 0.5
        v, p1 = v - lam * step_v, p1 - lam * step_p
    f1, f2, p2, q_supply = _residuals(v, p1, *args)
    if not (math.isfinite(v) and max(abs(f1), abs(f2)) < 1e-9 * scale_q):
        raise CalculationError(f"the steady full-opening balance did not converge (v = {v:.6g} m/s, "
                               f"residuals {f1:.3g}, {f2:.3g} m^3/s)")
    return v, p1, p2, q_supply
