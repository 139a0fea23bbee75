"""Four-way spool servovalve: flow law, lap, null gains, asymmetric porting and sizing
(seed 000 §5, eqs. 5.1-5.3 and §5.2-5.5).

Model and conventions
---------------------
Four metering edges, each a sharp-edged orifice (seed 000 eq. 5.1,
Q = Cd a sqrt(2 dp / rho), Cd = 0.611)::

    edge 1  P -> A (cap chamber)   opens for x > 0
    edge 2  A -> T                 opens for x < 0
    edge 3  P -> B (rod chamber)   opens for x < 0
    edge 4  B -> T                 opens for x > 0

``x`` is the spool displacement from null (positive extends the piston). Each
edge has its own ``lap``: positive = overlap (the edge opens only after the
spool has moved ``lap``), negative = underlap (the edge is open by ``-lap`` at
null), zero = critical (zero) lap.  The opening of an edge that opens for
positive motion is ``max(x - lap, 0)``.

An edge passes q = k o sqrt(dp), with o its opening (m) and ``k`` the land flow
coefficient k = Cd w sqrt(2/rho) (w: area gradient, slot width per unit
stroke), unit m^2/(s Pa^0.5).

Rated flow.  A rating Q_r at a drop dp_r fixes the land coefficient of the
supply-side edge, k x_max = Q_r F / sqrt(dp_r), with F set by how the rating
was measured (:data:`RATING_CONVENTIONS`, :func:`rating_edge_factor`;
docs/physics/servovalve.md, "Rated flow and its conventions"):

* ``total`` - Moog, ISO 10770-1 and seed 000 Table 5.1's Moog 79-074 "rated
  flow @ 1000 psid": full stroke, load ports shorted, dp_r across the two
  metering edges in series (500 psi per land for a symmetric valve); for an
  asymmetric valve (port area ratio m) the loop's net area is m / sqrt(1 + m^2);
* ``per_land`` - proportional-valve makers (Bosch Rexroth, Parker): dp_r per
  metering edge (35 bar per land = 70 bar total for a symmetric valve);
* ``matched_actuator`` - the flow into the larger port of the differential
  actuator the valve is matched to (r = 1/m), full stroke, at a valve drop
  dp_v = p_s - p_L - p_3 of dp_r: the rating for which seed 000's own flow law
  Q = Q_r (x / x_max) sqrt(dp_v / dp_r) (§5.1 eqs. 5.2-5.3) holds for that
  actuator, as its §6.5 uses the Pegasus 1282's 84 gpm.

For a symmetric valve (m = 1) ``total`` and ``matched_actuator`` coincide.

All kernels are functions of floats (``math`` and numpy ufuncs only): they can
be compiled with ``numba.njit`` for the simulator's right-hand side.
"""

from __future__ import annotations

import math

import numpy as np

from hydroservo.calcs.registry import N, O, Q, T, calc
from hydroservo.errors import InputError

PSI = 6894.757293168361
#: Moog's (and seed 000 Table 5.1's) rating drop: 1000 psi across the whole valve.
MOOG_RATED_DROP = 1000.0 * PSI
#: Seed 000 §5.1: discharge coefficient of the spool metering edges.
SPOOL_DISCHARGE_COEFFICIENT = 0.611

# ---------------------------------------------------------------------------
# Flow law and ratings
# ---------------------------------------------------------------------------


def signed_sqrt(x):
    """sqrt(|x|) sign(x): the flow of an orifice follows the sign of its drop."""
    return np.sign(x) * np.sqrt(np.abs(x))


def regularized_orifice_flow(coefficient: float, pressure_drop: float, transition_pressure: float) -> float:
    """Orifice flow q = c dp / (dp^2 + dp_t^2)^(1/4), the turbulent law
    q = c sign(dp) sqrt(|dp|) made smooth through dp = 0.

    Far from zero (|dp| >> dp_t) it is the sharp-edged orifice law of seed 000
    eq. 5.1 to within (dp_t/dp)^2 / 4; near zero it becomes laminar,
    q ~ c dp / sqrt(dp_t), so dq/dp stays finite (c / sqrt(dp_t) at dp = 0) and
    the simulator's Jacobian is bounded at flow reversal.  ``dp_t`` plays the
    role of the laminar-turbulent transition pressure (Ellman & Piche 1999
    give a similar two-regime form; Borutzky et al. 2002 discuss the need).
    Floats only (numba-compilable).
    """
    # the fourth root as two square roots: the same value, several times faster than pow
    return coefficient * pressure_drop / math.sqrt(math.sqrt(pressure_drop * pressure_drop + transition_pressure * transition_pressure))


def rated_valve_flow(spool_fraction, valve_pressure_drop, rated_flow: float, rated_pressure_drop: float):
    """Servovalve flow law Q = Q_r (x / x_max) sqrt(dp_v / dp_r).

    Source: seed 000 §5.1, eqs. 5.1-5.3 (flow proportional to spool stroke or
    input current and to the root of the valve drop dp_v = p_s - p_L - p_3,
    eq. 5.2).  ``rated_pressure_drop`` must be in the same convention as
    ``valve_pressure_drop`` (total valve drop for a Moog rating).  Zero lap,
    symmetric valve; numpy-vectorisable; the sign of the drop is kept.
    """
    d = valve_pressure_drop / rated_pressure_drop
    return rated_flow * spool_fraction * np.sign(d) * np.sqrt(np.abs(d))


#: How a servovalve's rated flow was measured (see the module docstring).
RATING_CONVENTIONS = ("total", "per_land", "matched_actuator")


def rating_edge_factor(convention: str, port_area_ratio: float = 1.0) -> float:
    """F in k x_max = Q_r F / sqrt(dp_r): the supply-side edge's land coefficient
    at full stroke from a rating Q_r at dp_r, by convention (seed 000 §5.1, §5.5):

    * ``total`` (load ports shorted, edges k and m k in series):
      Q_r = k x_max sqrt(dp_r) m / sqrt(1 + m^2), F = sqrt(1 + m^2) / m
      (sqrt 2 for a symmetric valve: each land takes dp_r / 2);
    * ``per_land``: Q_r = k x_max sqrt(dp_r), F = 1;
    * ``matched_actuator`` (flow into the cap of the matched actuator r = 1/m at
      p_s - p_L - p_3 = dp_r; no load, p_3 = 0): the supply edge takes
      dp_r / (1 + m) (:func:`metered_edge_pressure_drop` with r = 1/m), F = sqrt(1 + m).

    ``port_area_ratio`` m is the area of the edge in series with it (the
    return-side edge of the other chamber) over its own (seed 000 §5.5)."""
    m = port_area_ratio
    if convention == "per_land":
        return 1.0
    if convention == "total":
        return math.sqrt(1.0 + m * m) / m
    if convention == "matched_actuator":
        return math.sqrt(1.0 + m)
    raise InputError("rated_flow_convention", convention, f"is not a rating convention (one of {', '.join(RATING_CONVENTIONS)})")


def land_coefficient_from_rating(rated_flow: float, rated_pressure_drop: float, spool_stroke: float,
                                 convention: str = "total", port_area_ratio: float = 1.0) -> float:
    """Land flow coefficient k (of the supply-side edge that feeds the driven
    chamber) from a rating, so that one edge passes k x sqrt(dp):
    k = Q_r F / (x_max sqrt(dp_r)), F from :func:`rating_edge_factor`."""
    return rated_flow * rating_edge_factor(convention, port_area_ratio) / (spool_stroke * math.sqrt(rated_pressure_drop))


def rated_flow_from_land_coefficient(land_coefficient: float, spool_stroke: float, rated_pressure_drop: float,
                                     convention: str = "total", port_area_ratio: float = 1.0) -> float:
    """Inverse of :func:`land_coefficient_from_rating`."""
    return land_coefficient * spool_stroke * math.sqrt(rated_pressure_drop) / rating_edge_factor(convention, port_area_ratio)


def area_gradient(land_coefficient: float, discharge_coefficient: float, density: float) -> float:
    """Area gradient (slot width) w = k / (Cd sqrt(2 / rho)) of a land (seed 000 eq. 5.1)."""
    return land_coefficient / (discharge_coefficient * math.sqrt(2.0 / density))


def series_orifice_coefficient(c1: float, c2: float) -> float:
    """Net coefficient of two orifices in series carrying the same flow:
    q = c sqrt(dp_total), 1/c^2 = 1/c1^2 + 1/c2^2, i.e. c = c1 c2 / sqrt(c1^2 + c2^2)
    (seed 000 §5.5, "orifices 2 and 3 are in series")."""
    if c1 == 0.0 or c2 == 0.0:
        return 0.0
    return c1 * c2 / math.sqrt(c1 * c1 + c2 * c2)


# ---------------------------------------------------------------------------
# Lap: edge openings and the steady four-way valve
# ---------------------------------------------------------------------------


def edge_opening(displacement, lap):
    """Opening of a metering edge that opens for positive ``displacement``:
    max(displacement - lap, 0).  ``lap`` > 0 overlap, < 0 underlap, 0 zero lap
    (seed 000 §5.2, Fig. 5.4).  numpy-vectorisable."""
    return np.maximum(displacement - lap, 0.0)


def four_way_openings(x: float, lap1: float, lap2: float, lap3: float, lap4: float):
    """Openings (o1 P->A, o2 A->T, o3 P->B, o4 B->T) at spool displacement ``x``."""
    return (edge_opening(x, lap1), edge_opening(-x, lap2), edge_opening(-x, lap3), edge_opening(x, lap4))


def four_way_steady_flow(x: float, load_pressure: float, supply_pressure: float, return_pressure: float,
                         area_ratio: float, k_cap: float, k_rod: float,
                         lap1: float = 0.0, lap2: float = 0.0, lap3: float = 0.0, lap4: float = 0.0,
                         leak_opening: float = 0.0):
    """Steady (incompressible) flow of a four-way valve driving a piston.

    Returns (q_cap, p1, p2, q_supply): flow into the cap chamber (= A1 v), cap and
    rod chamber pressures, and the flow drawn from supply.  The piston has area
    ratio r = A1/A2 (1 for a double-rod actuator) and carries a load force
    F = A1 ``load_pressure`` (F/A1), so p1 - p2/r = F/A1 and the rod flow is
    q_cap / r.  Edges 1-2 (cap side) have coefficient ``k_cap``, edges 3-4 (rod
    side) ``k_rod`` (seed 000 §5.5: asymmetric ports).  ``leak_opening`` is added
    to every edge (an equivalent opening for clearance leakage).

    Each edge obeys seed 000 eq. 5.1 with the sign of its drop (reverse flow
    allowed; no cavitation limit).  The residual g(p1) = q_A - r q_B,out is
    monotone decreasing in p1; it is bracketed and bisected to machine precision.
    With every edge of a chamber closed the oil is trapped: flows are zero and
    the pressures indeterminate (NaN).  Scalar and self-contained (no calls to
    other Python functions): compiles with ``numba.njit`` as it is.
    """
    ps, pt, r, f = supply_pressure, return_pressure, area_ratio, load_pressure
    o1 = max(x - lap1, 0.0) + leak_opening
    o2 = max(-x - lap2, 0.0) + leak_opening
    o3 = max(-x - lap3, 0.0) + leak_opening
    o4 = max(x - lap4, 0.0) + leak_opening
    if (o1 + o2) * k_cap == 0.0 or (o3 + o4) * k_rod == 0.0:
        return 0.0, math.nan, math.nan, 0.0
    span = abs(ps - pt) + abs(f) + 1.0
    lo = min(min(pt, ps), f) - span
    hi = max(max(pt, ps), f + max(ps, pt) / r) + span
    # phase 0: move lo down until g(lo) >= 0; phase 1: move hi up until g(hi) <= 0;
    # phase 2: bisection; phase 3: final evaluation at the root.
    phase = 0
    p1 = lo
    qa = 0.0
    p2 = 0.0
    for _ in range(2000):
        p2 = r * (p1 - f)
        d = ps - p1
        s1 = math.sqrt(d) if d >= 0.0 else -math.sqrt(-d)
        d = p1 - pt
        s2 = math.sqrt(d) if d >= 0.0 else -math.sqrt(-d)
        d = p2 - pt
        s4 = math.sqrt(d) if d >= 0.0 else -math.sqrt(-d)
        d = ps - p2
        s3 = math.sqrt(d) if d >= 0.0 else -math.sqrt(-d)
        qa = k_cap * (o1 * s1 - o2 * s2)
        g = qa - r * k_rod * (o4 * s4 - o3 * s3)
        if phase == 0:
            if g >= 0.0:
                lo = p1
                phase = 1
                p1 = hi
            else:
                lo -= 4.0 * span
                p1 = lo
        elif phase == 1:
            if g <= 0.0:
                hi = p1
                phase = 2
                p1 = 0.5 * (lo + hi)
            else:
                hi += 4.0 * span
                p1 = hi
        elif phase == 2:
            if g > 0.0:
                lo = p1
            else:
                hi = p1
            mid = 0.5 * (lo + hi)
            if mid == lo or mid == hi:
                phase = 3
            p1 = mid
        else:
            q_supply = k_cap * o1 * s1 + k_rod * o3 * s3
            return qa, p1, p2, q_supply
    return math.nan, math.nan, math.nan, math.nan


def blocked_port_pressures(x: float, supply_pressure: float, return_pressure: float, k_cap: float, k_rod: float,
                           lap1: float = 0.0, lap2: float = 0.0, lap3: float = 0.0, lap4: float = 0.0,
                           leak_opening: float = 0.0):
    """Chamber pressures with the load ports blocked (closed form).

    Each chamber sits between a supply edge (a_in) and a return edge (a_out) in
    series: a_in^2 (ps - p) = a_out^2 (p - pt), so
    p = (a_in^2 ps + a_out^2 pt) / (a_in^2 + a_out^2).  NaN when both edges of a
    chamber are closed (trapped oil).  Source: the orifice law of seed 000 eq. 5.1
    (Merritt, Hydraulic Control Systems, 1967, §5.3)."""
    o1 = max(x - lap1, 0.0) + leak_opening
    o2 = max(-x - lap2, 0.0) + leak_opening
    o3 = max(-x - lap3, 0.0) + leak_opening
    o4 = max(x - lap4, 0.0) + leak_opening
    a1, a2, a3, a4 = k_cap * o1, k_cap * o2, k_rod * o3, k_rod * o4
    d1 = a1 * a1 + a2 * a2
    d2 = a3 * a3 + a4 * a4
    p1 = (a1 * a1 * supply_pressure + a2 * a2 * return_pressure) / d1 if d1 > 0.0 else math.nan
    p2 = (a3 * a3 * supply_pressure + a4 * a4 * return_pressure) / d2 if d2 > 0.0 else math.nan
    return p1, p2


def no_load_flow(x, lap: float, land_coefficient: float, valve_pressure_drop: float):
    """No-load flow of a symmetric valve (equal laps on all edges) driving a
    symmetric actuator (closed form; seed 000 §5.2, Figs. 5.2 and 5.4).

    * zero / overlap (lap >= 0): two edges open, each takes dp_v/2:
      Q = k (|x| - lap)+ sqrt(dp_v/2) sign(x)   (dead band |x| < lap);
    * underlap U = -lap: for |x| <= U all four edges are open and the chamber
      pressures stay at (ps + pt)/2: Q = 2 k x sqrt(dp_v/2) (twice the normal
      gain); for |x| > U, Q = k (|x| + U) sqrt(dp_v/2) sign(x).

    dp_v = p_s - p_3.  numpy-vectorisable."""
    c = land_coefficient * math.sqrt(0.5 * valve_pressure_drop)
    xa = np.abs(x)
    if lap >= 0.0:
        return c * np.sign(x) * np.maximum(xa - lap, 0.0)
    u = -lap
    return c * np.where(xa <= u, 2.0 * x, np.sign(x) * (xa + u))


def null_leakage(underlap: float, land_coefficient: float, valve_pressure_drop: float,
                 leak_opening: float = 0.0) -> float:
    """Supply flow at null of a symmetric underlapped valve (load ports blocked or shorted).

    Two paths (P->A->T and P->B->T), each two equal open edges k U in series:
    q_path = k U sqrt(dp_v / 2), total 2 q_path = k U sqrt(2 dp_v).  Zero for
    zero lap / overlap without clearance leakage (seed 000 §5.2 c; Merritt §5.4)."""
    u = max(underlap, 0.0) + leak_opening
    return land_coefficient * u * math.sqrt(2.0 * valve_pressure_drop)


def null_flow_gain(lap: float, land_coefficient: float, valve_pressure_drop: float) -> float:
    """dQ/dx at null, no load: 0 for overlap, k sqrt(dp_v/2) for zero lap, twice that
    for underlap (seed 000 §5.2: "null flow gain is greater than the normal")."""
    c = land_coefficient * math.sqrt(0.5 * valve_pressure_drop)
    if lap > 0.0:
        return 0.0
    if lap == 0.0:
        return c
    return 2.0 * c


def normal_flow_gain(land_coefficient: float, valve_pressure_drop: float) -> float:
    """dQ/dx away from null (two edges open), no load: k sqrt(dp_v/2)."""
    return land_coefficient * math.sqrt(0.5 * valve_pressure_drop)


def underlap_blocked_load_pressure(x, underlap: float, valve_pressure_drop: float):
    """Blocked-port load pressure p1 - p2 of a symmetric underlapped valve:
    p_L = 2 dp_v U x / (U^2 + x^2) for |x| <= U, +-dp_v beyond (closed form from
    :func:`blocked_port_pressures`).  numpy-vectorisable."""
    xc = np.clip(x, -underlap, underlap)
    return 2.0 * valve_pressure_drop * underlap * xc / (underlap * underlap + xc * xc)


def null_pressure_gain(underlap: float, valve_pressure_drop: float) -> float:
    """Blocked-port pressure gain at null, dp_L/dx = 2 dp_v / U (Merritt eq. 5-64);
    unbounded (the function returns inf) for zero lap or overlap without leakage."""
    if underlap <= 0.0:
        return math.inf
    return 2.0 * valve_pressure_drop / underlap


def null_flow_pressure_coefficient(underlap: float, land_coefficient: float, valve_pressure_drop: float) -> float:
    """-dQ/dp_L at null of an underlapped valve: K_c = k U / sqrt(2 dp_v)
    (= null leakage / (2 dp_v); Merritt eq. 5-63). Zero for zero lap / overlap."""
    if underlap <= 0.0:
        return 0.0
    return land_coefficient * underlap / math.sqrt(2.0 * valve_pressure_drop)


# ---------------------------------------------------------------------------
# Asymmetric valve (§5.5)
# ---------------------------------------------------------------------------


def matched_port_area_ratio(piston_area_ratio: float) -> float:
    """Rod-side over cap-side port area, a3/a1 = a4/a2 = A2/A1 = 1/r, that makes the
    pressure drops of the two metering edges in series equal in either direction
    (seed 000 §5.5: 1/2.04 = 0.49)."""
    return 1.0 / piston_area_ratio


def asymmetric_rated_flow_fraction(port_area_ratio: float) -> float:
    """Rated flow of an asymmetric valve over that of the symmetric valve with the
    same cap-side lands, both rated with shorted ports (cap edge and rod edge in
    series): sqrt(1 m^2/(1 + m^2)) / sqrt(1/2) = m sqrt(2 / (1 + m^2)).

    Source: seed 000 §5.5 (0.44 / 0.707 = 0.62 for m = 0.49)."""
    return series_orifice_coefficient(1.0, port_area_ratio) / series_orifice_coefficient(1.0, 1.0)


def reversal_chamber_pressures(piston_area_ratio: float, port_area_ratio: float, supply_pressure: float,
                               return_pressure: float = 0.0, load_pressure: float = 0.0):
    """Steady chamber pressures just before and after a velocity reversal of a
    zero-lap four-way valve on an asymmetric cylinder (same load on both sides of
    the reversal).  Returns (p1_extend, p2_extend, p1_retract, p2_retract).

    With cap-side edges k, rod-side m k, r = A1/A2, f = F/A1 and
    D = 1 + 1/(r^3 m^2), the flow balances and p1 - p2/r = f give
      extending:  p1 = ps - (ps - pt/r - f)/D,  p2 = pt + (ps - p1)/(r m)^2
      retracting: p1 = pt + (f + ps/r - pt)/D,  p2 = ps - (p1 - pt)/(r m)^2.
    The jump p1_r - p1_e = (ps - pt) [(1 + 1/r)/D - 1] vanishes only for m = 1/r,
    for every load and supply pressure (seed 000 §5.5: "port openings
    proportional to the corresponding piston areas").  Re-derived; the seed
    states the result only.  Independent of the spool opening: the velocity
    scales with it, the pressures do not."""
    r, m, ps, pt, f = piston_area_ratio, port_area_ratio, supply_pressure, return_pressure, load_pressure
    rm2 = (r * m) ** 2
    d = 1.0 + 1.0 / (r ** 3 * m * m)
    p1e = ps - (ps - pt / r - f) / d
    p2e = pt + (ps - p1e) / rm2
    p1r = pt + (f + ps / r - pt) / d
    p2r = ps - (p1r - pt) / rm2
    return p1e, p2e, p1r, p2r


# ---------------------------------------------------------------------------
# Sizing
# ---------------------------------------------------------------------------


def metered_edge_pressure_drop(supply_pressure: float, return_pressure: float, load_pressure: float,
                               piston_area_ratio: float = 1.0, port_area_ratio: float = 1.0) -> float:
    """Drop across the supply-side edge (feeding the driven area A1) at full opening
    in steady motion: s = (ps - pt/r - f) / (1 + 1/(r^3 m^2)), f = F/A1.

    Symmetric actuator and valve: s = (ps - pt - f)/2 (half the valve drop per land).
    From the flow balances of :func:`reversal_chamber_pressures` (extending case)."""
    r, m = piston_area_ratio, port_area_ratio
    return (supply_pressure - return_pressure / r - load_pressure) / (1.0 + 1.0 / (r ** 3 * m * m))


def required_rated_flow(piston_area: float, velocity: float, supply_pressure: float, load_pressure: float,
                        rated_pressure_drop: float, return_pressure: float = 0.0, piston_area_ratio: float = 1.0,
                        port_area_ratio: float = 1.0, convention: str = "total") -> float:
    """Rating a valve needs to move ``piston_area`` at ``velocity`` against a load
    pressure (load force / piston_area).

    Symmetric actuator and valve, total-drop rating: the textbook
    Q_r = A v sqrt(dp_r / (p_s - p_3 - p_L)) (seed 000 §5.1 eq. 5.2-5.3 solved for
    Q_r; seed 000 §6.5 uses p_L = 2/3 p_s).  In general the supply edge sees
    s = :func:`metered_edge_pressure_drop` and k = A v / (x_max sqrt(s)); the
    rating follows from :func:`rated_flow_from_land_coefficient`."""
    s = metered_edge_pressure_drop(supply_pressure, return_pressure, load_pressure, piston_area_ratio,
                                   port_area_ratio)
    if s <= 0.0:
        raise InputError("load_pressure_fraction", load_pressure,
                         "leaves no pressure drop across the valve: the load stalls the actuator")
    k = piston_area * velocity / math.sqrt(s)  # land coefficient times full stroke
    return rated_flow_from_land_coefficient(k, 1.0, rated_pressure_drop, convention, port_area_ratio)


def velocity_with_rated_flow(rated_flow: float, piston_area: float, supply_pressure: float, load_pressure: float,
                             rated_pressure_drop: float, return_pressure: float = 0.0,
                             piston_area_ratio: float = 1.0, port_area_ratio: float = 1.0,
                             convention: str = "total") -> float:
    """Full-stroke steady velocity a valve of the given rating reaches (inverse of
    :func:`required_rated_flow`): the supply edge's flow k x_max sqrt(s) over the
    piston area, s = :func:`metered_edge_pressure_drop` (incompressible steady
    state; no leakage, no port passage)."""
    s = metered_edge_pressure_drop(supply_pressure, return_pressure, load_pressure, piston_area_ratio,
                                   port_area_ratio)
    if s <= 0.0:
        return 0.0
    k = land_coefficient_from_rating(rated_flow, rated_pressure_drop, 1.0, convention, port_area_ratio)
    return k * math.sqrt(s) / piston_area


def frequency_ratio(valve_90deg_frequency: float, load_resonant_frequency: float) -> float:
    """Valve 90-degree phase frequency over load resonance; seed 000 §5.4 a asks for
    at least 2 (2-3 is the usual rule)."""
    return valve_90deg_frequency / load_resonant_frequency


# ---------------------------------------------------------------------------
# Position accuracy (§5.3)
# ---------------------------------------------------------------------------


def position_error_from_spool_offset(spool_fraction_offset: float, max_velocity: float,
                                     velocity_gain: float) -> float:
    """Steady position error of a proportional position loop caused by a spool
    offset (null bias, null shift) expressed as a fraction of rated stroke/current.

    Loop: spool fraction u = G e + b, velocity v = u v_max, velocity constant
    K_v = G v_max (1/s).  At rest u = 0, so e = b / G = b v_max / K_v.  The same
    relation turns a threshold or hysteresis band (fraction) into a position
    band, and an overlap (lap / stroke) into half the dead band (seed 000 §5.3)."""
    return spool_fraction_offset * max_velocity / velocity_gain


def position_error_from_load(load_force: float, piston_area: float, pressure_gain: float, max_velocity: float,
                             velocity_gain: float) -> float:
    """Position error needed to hold a load force: the spool must open by
    u = F / (A K_p) (K_p: blocked-port pressure gain per unit spool fraction), so
    e = F v_max / (A K_p K_v) (seed 000 §5.3 "pressure gain ... improves position
    accuracy under load fluctuations")."""
    return load_force * max_velocity / (piston_area * pressure_gain * velocity_gain)


#: Kernels that compile with ``numba.njit`` as they are (self-contained, floats only):
#: the simulator's right-hand side may use them.
NJIT_KERNELS = (
    "signed_sqrt",
    "rated_valve_flow",
    "edge_opening",
    "four_way_steady_flow",
    "blocked_port_pressures",
    "underlap_blocked_load_pressure",
    "matched_port_area_ratio",
    "reversal_chamber_pressures",
    "metered_edge_pressure_drop",
    "position_error_from_spool_offset",
    "position_error_from_load",
)


# ---------------------------------------------------------------------------
# Registered calculations
# ---------------------------------------------------------------------------

_CONVENTIONS = RATING_CONVENTIONS


@calc(
    "asymmetric_valve",
    title="Asymmetric porting of a servovalve for a differential cylinder",
    source="seed 000 §5.5",
    params=[
        N("piston_area_ratio", doc="r = A1/A2, cap area over annulus area"),
        N("valve_port_area_ratio", default=1.0,
          doc="rod-side / cap-side port area of the valve examined (1 = symmetric valve)"),
        Q("supply_pressure", "Pa", default=1500.0 * PSI, doc="p_s (default: seed 000's 1,500 psi system)"),
        Q("return_pressure", "Pa", default=0.0, doc="p_3"),
        Q("load_pressure", "Pa", default=0.0, doc="load force over cap area, F/A1"),
    ],
    outputs=[
        O("valve.port_area_ratio", "", doc="matched rod/cap port area ratio 1/r"),
        O("valve.rated_flow_fraction", "", doc="matched valve rated flow / symmetric valve rated flow"),
        O("valve.net_area_coefficient_symmetric", "", doc="1/sqrt(2)"),
        O("valve.net_area_coefficient", "", doc="net series area of the matched valve (cap land = 1)"),
        O("valve.matched_cap_pressure", "Pa", doc="p1 in either direction with the matched valve"),
        O("valve.matched_rod_pressure", "Pa"),
        O("valve.cap_pressure_extending", "Pa", doc="with valve_port_area_ratio"),
        O("valve.rod_pressure_extending", "Pa"),
        O("valve.cap_pressure_retracting", "Pa"),
        O("valve.rod_pressure_retracting", "Pa"),
        O("valve.reversal_cap_pressure_jump", "Pa", doc="p1 retracting - p1 extending"),
        O("valve.reversal_rod_pressure_jump", "Pa"),
    ],
)
def asymmetric_valve(piston_area_ratio: float, valve_port_area_ratio: float, supply_pressure: float,
                     return_pressure: float, load_pressure: float) -> dict:
    if piston_area_ratio <= 0.0 or valve_port_area_ratio <= 0.0:
        raise InputError("piston_area_ratio", piston_area_ratio, "and valve_port_area_ratio must be positive")
    m = matched_port_area_ratio(piston_area_ratio)
    p1m, p2m, _p1r, _p2r = reversal_chamber_pressures(piston_area_ratio, m, supply_pressure, return_pressure,
                                                      load_pressure)
    p1e, p2e, p1r, p2r = reversal_chamber_pressures(piston_area_ratio, valve_port_area_ratio, supply_pressure,
                                                    return_pressure, load_pressure)
    return {
        "valve.port_area_ratio": m,
        "valve.rated_flow_fraction": asymmetric_rated_flow_fraction(m),
        "valve.net_area_coefficient_symmetric": series_orifice_coefficient(1.0, 1.0),
        "valve.net_area_coefficient": series_orifice_coefficient(1.0, m),
        "valve.matched_cap_pressure": p1m,
        "valve.matched_rod_pressure": p2m,
        "valve.cap_pressure_extending": p1e,
        "valve.rod_pressure_extending": p2e,
        "valve.cap_pressure_retracting": p1r,
        "valve.rod_pressure_retracting": p2r,
        "valve.reversal_cap_pressure_jump": p1r - p1e,
        "valve.reversal_rod_pressure_jump": p2r - p2e,
    }


@calc(
    "valve_sizing",
    title="Servovalve rated flow for a required velocity; response rule",
    source="seed 000 §5.1 eqs. 5.1-5.3, §5.4 a, §5.5; §6.5 (p_L = 2/3 p_s)",
    params=[
        Q("piston_area", "m**2", doc="area driven by the metered flow (cap area when extending)"),
        Q("velocity", "m/s", doc="required velocity"),
        Q("supply_pressure", "Pa"),
        N("load_pressure_fraction", default=2.0 / 3.0, doc="load force / (p_s piston_area)"),
        Q("rated_pressure_drop", "Pa", default=MOOG_RATED_DROP, doc="drop at which the valve is rated"),
        T("rated_drop_convention", _CONVENTIONS, default="total",
          doc="'total': drop across the whole valve, load ports shorted (Moog); 'per_land': per metering edge "
              "(Rexroth); 'matched_actuator': flow into the matched actuator at p_s - p_L - p_3 = the rated drop"),
        Q("return_pressure", "Pa", default=0.0),
        Q("annulus_area", "m**2", default=0.0, doc="area on the exhausting side (0: same as piston_area)"),
        N("port_area_ratio", default=1.0, doc="exhaust-side / supply-side land area of the valve"),
        Q("rated_flow", "m**3/s", default=0.0, doc="a candidate valve's rating, for the velocity it reaches"),
        Q("valve_90deg_frequency", "Hz", default=0.0, doc="valve 90-degree phase frequency"),
        Q("load_resonant_frequency", "Hz", default=0.0, doc="hydraulic (oil spring - mass) resonance"),
        N("required_frequency_ratio", default=2.0, doc="seed 000 §5.4 a: at least 2"),
    ],
    outputs=[
        O("valve.load_flow", "m**3/s", doc="piston_area x velocity"),
        O("valve.load_pressure", "Pa"),
        O("valve.valve_pressure_drop", "Pa", doc="p_s - p_3 - p_L"),
        O("valve.metered_edge_pressure_drop", "Pa", doc="drop across the supply edge"),
        O("valve.required_rated_flow", "m**3/s", doc="in the chosen convention at rated_pressure_drop"),
        O("valve.required_rated_flow_total_1000psi", "m**3/s", doc="the same valve as a Moog rating"),
        O("valve.cap_pressure", "Pa", doc="pressure in the driven chamber at full opening"),
        O("valve.rod_pressure", "Pa", doc="pressure in the exhausting chamber"),
        O("valve.candidate_velocity", "m/s", doc="velocity reached with rated_flow (0 if none given)"),
        O("valve.frequency_ratio", "", doc="valve 90-deg frequency / load resonance (0 if not given)"),
        O("valve.frequency_ok", "", doc="1.0 if the ratio meets required_frequency_ratio, else 0.0"),
        O("valve.frequency_check", "text", doc="pass / fail / not checked"),
    ],
)
def valve_sizing(piston_area: float, velocity: float, supply_pressure: float, load_pressure_fraction: float,
                 rated_pressure_drop: float, rated_drop_convention: str, return_pressure: float,
                 annulus_area: float, port_area_ratio: float, rated_flow: float, valve_90deg_frequency: float,
                 load_resonant_frequency: float, required_frequency_ratio: float) -> dict:
    r = piston_area / annulus_area if annulus_area > 0.0 else 1.0
    m = port_area_ratio
    f = load_pressure_fraction * supply_pressure
    s = metered_edge_pressure_drop(supply_pressure, return_pressure, f, r, m)
    if s <= 0.0:
        raise InputError("load_pressure_fraction", load_pressure_fraction,
                         "leaves no pressure drop across the valve: the load stalls the actuator")
    q_r = required_rated_flow(piston_area, velocity, supply_pressure, f, rated_pressure_drop, return_pressure,
                              r, m, rated_drop_convention)
    q_moog = required_rated_flow(piston_area, velocity, supply_pressure, f, MOOG_RATED_DROP, return_pressure,
                                 r, m, "total")
    p1 = supply_pressure - s
    p2 = return_pressure + s / (r * m) ** 2
    v_c = 0.0
    if rated_flow > 0.0:
        v_c = velocity_with_rated_flow(rated_flow, piston_area, supply_pressure, f, rated_pressure_drop,
                                       return_pressure, r, m, rated_drop_convention)
    if valve_90deg_frequency > 0.0 and load_resonant_frequency > 0.0:
        ratio = frequency_ratio(valve_90deg_frequency, load_resonant_frequency)
        ok = 1.0 if ratio >= required_frequency_ratio else 0.0
        check = "pass" if ok else "fail"
    else:
        ratio, ok, check = 0.0, 0.0, "not checked"
    return {
        "valve.load_flow": piston_area * velocity,
        "valve.load_pressure": f,
        "valve.valve_pressure_drop": supply_pressure - return_pressure - f,
        "valve.metered_edge_pressure_drop": s,
        "valve.required_rated_flow": q_r,
        "valve.required_rated_flow_total_1000psi": q_moog,
        "valve.cap_pressure": p1,
        "valve.rod_pressure": p2,
        "valve.candidate_velocity": v_c,
        "valve.frequency_ratio": ratio,
        "valve.frequency_ok": ok,
        "valve.frequency_check": check,
    }


@calc(
    "valve_null",
    title="Servovalve lap: null flow gain, leakage and pressure gain",
    source="seed 000 §5.2-5.3; Merritt, Hydraulic Control Systems (1967) §5.3-5.4",
    params=[
        Q("rated_flow", "m**3/s"),
        Q("rated_pressure_drop", "Pa", default=MOOG_RATED_DROP),
        T("rated_drop_convention", _CONVENTIONS, default="total"),
        Q("spool_stroke", "m", doc="spool displacement at rated flow, x_max"),
        Q("lap", "m", default=0.0, doc="lap per edge: + overlap, - underlap, 0 zero lap"),
        Q("supply_pressure", "Pa"),
        Q("return_pressure", "Pa", default=0.0),
        N("discharge_coefficient", default=SPOOL_DISCHARGE_COEFFICIENT),
        Q("density", "kg/m**3", default=875.0, doc="oil density (0.0316 lbf/in^3 = 875 kg/m^3)"),
    ],
    outputs=[
        O("valve.land_flow_coefficient", "m**2/(s*Pa**0.5)", us="in**2/(s*psi**0.5)", doc="k = Cd w sqrt(2/rho)"),
        O("valve.area_gradient", "m", doc="w, slot width per unit spool travel"),
        O("valve.normal_flow_gain", "m**2/s", us="in**2/s", doc="dQ/dx away from null, no load"),
        O("valve.null_flow_gain", "m**2/s", us="in**2/s", doc="dQ/dx at null, no load"),
        O("valve.null_flow_gain_ratio", "", doc="null / normal flow gain: 0 overlap, 1 zero lap, 2 underlap"),
        O("valve.null_leakage", "m**3/s"),
        O("valve.null_pressure_gain", "Pa/m", us="psi/in", doc="blocked-port dp_L/dx at null; 0 means unbounded (zero/over-lap)"),
        O("valve.null_pressure_gain_per_stroke", "Pa", doc="the same per unit spool fraction (x_max dp_L/dx)"),
        O("valve.null_flow_pressure_coefficient", "m**3/(s*Pa)", us="in**3/(s*psi)", doc="K_c = -dQ/dp_L at null"),
        O("valve.dead_band", "m", doc="spool travel with no flow, 2 x overlap"),
        O("valve.dead_band_fraction", "", doc="dead band over x_max"),
    ],
)
def valve_null(rated_flow: float, rated_pressure_drop: float, rated_drop_convention: str, spool_stroke: float,
               lap: float, supply_pressure: float, return_pressure: float, discharge_coefficient: float,
               density: float) -> dict:
    k = land_coefficient_from_rating(rated_flow, rated_pressure_drop, spool_stroke, rated_drop_convention)
    dpv = supply_pressure - return_pressure
    u = max(-lap, 0.0)
    kp = 2.0 * dpv / u if u > 0.0 else 0.0
    g0 = null_flow_gain(lap, k, dpv)
    gn = normal_flow_gain(k, dpv)
    return {
        "valve.land_flow_coefficient": k,
        "valve.area_gradient": area_gradient(k, discharge_coefficient, density),
        "valve.normal_flow_gain": gn,
        "valve.null_flow_gain": g0,
        "valve.null_flow_gain_ratio": g0 / gn,
        "valve.null_leakage": null_leakage(u, k, dpv),
        "valve.null_pressure_gain": kp,
        "valve.null_pressure_gain_per_stroke": kp * spool_stroke,
        "valve.null_flow_pressure_coefficient": null_flow_pressure_coefficient(u, k, dpv),
        "valve.dead_band": 2.0 * max(lap, 0.0),
        "valve.dead_band_fraction": 2.0 * max(lap, 0.0) / spool_stroke,
    }


@calc(
    "valve_position_accuracy",
    title="Position errors of a position loop from valve null bias, threshold, hysteresis, lap and load",
    source="seed 000 §5.3 (re-derived for a proportional position loop)",
    params=[
        Q("velocity_gain", "1/s", doc="position loop velocity constant K_v (open-loop gain)"),
        Q("max_velocity", "m/s", doc="velocity at rated spool stroke / rated current"),
        N("null_bias_fraction", default=0.0, doc="null bias / shift as a fraction of rated current"),
        N("threshold_fraction", default=0.0, doc="threshold (resolution) as a fraction of rated current"),
        N("hysteresis_fraction", default=0.0, doc="hysteresis as a fraction of rated current"),
        N("overlap_fraction", default=0.0, doc="overlap per edge over spool stroke"),
        Q("load_force", "N", default=0.0),
        Q("piston_area", "m**2", default=1.0),
        Q("pressure_gain", "Pa", default=0.0, doc="blocked-port load pressure per unit spool fraction (0: ignore)"),
    ],
    outputs=[
        O("valve.position_error_null_bias", "m"),
        O("valve.position_resolution_threshold", "m"),
        O("valve.position_band_hysteresis", "m"),
        O("valve.position_dead_band_overlap", "m", doc="total width 2 o v_max / K_v"),
        O("valve.position_error_load", "m"),
        O("valve.position_error_worst_case", "m", doc="bias + half bands + load"),
    ],
)
def valve_position_accuracy(velocity_gain: float, max_velocity: float, null_bias_fraction: float,
                            threshold_fraction: float, hysteresis_fraction: float, overlap_fraction: float,
                            load_force: float, piston_area: float, pressure_gain: float) -> dict:
    e_b = abs(position_error_from_spool_offset(null_bias_fraction, max_velocity, velocity_gain))
    e_t = position_error_from_spool_offset(threshold_fraction, max_velocity, velocity_gain)
    e_h = position_error_from_spool_offset(hysteresis_fraction, max_velocity, velocity_gain)
    e_o = 2.0 * position_error_from_spool_offset(overlap_fraction, max_velocity, velocity_gain)
    e_l = 0.0
    if pressure_gain > 0.0 and load_force != 0.0:
        e_l = abs(position_error_from_load(load_force, piston_area, pressure_gain, max_velocity, velocity_gain))
    return {
        "valve.position_error_null_bias": e_b,
        "valve.position_resolution_threshold": e_t,
        "valve.position_band_hysteresis": e_h,
        "valve.position_dead_band_overlap": e_o,
        "valve.position_error_load": e_l,
        "valve.position_error_worst_case": e_b + 0.5 * (e_t + e_h + e_o) + e_l,
    }
