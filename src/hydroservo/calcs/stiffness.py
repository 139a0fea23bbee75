"""Oil-column stiffness and hydraulic natural frequency of a linear actuator.

Two models:

* seed 000 §2.3.3-2.3.4 (Series 500 servojack): the two trapped oil columns of a
  differential cylinder with their line volumes, k = beta (A1^2/V1 + A2^2/V2),
  versus piston position; the blocked-port resonance with the jack's share of
  the platform weight, and the seed's single-pressurised-chamber cases.
* seed 001 (Ulrich 1971): a symmetric actuator with the effective length of the
  oil column (dead and "constructive" lengths, eqs. 15-17), the structural
  compliance folded into an effective bulk modulus (eq. 21), the pipe oil mass
  scaled by (A_r/A_p)^2 (eqs. 22-25), the natural frequency eq. 29 and the
  optimum pipe cross-section (eqs. 26-28, re-derived).

Position ``x`` is measured from the cap end (x = 0 fully retracted, x = L fully
extended), as the seed's S.  Equations and derivations:
docs/physics/stiffness-natural-frequency.md.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from hydroservo import units
from hydroservo.calcs.registry import I, O, Q, calc
from hydroservo.errors import InputError
from hydroservo.fluids.bulk_modulus import structural_effective_bulk_modulus

TWO_PI = 2.0 * math.pi

#: Positions in the ``oil_column`` curves over the stroke.  k(x) is convex with a broad minimum
#: and rises as 1/x toward an end whose chamber has no line volume; a straight line between
#: positions h apart departs from a term beta A^2 / V by about (A h / V)^2 / 4 of it.  241
#: positions keep the plotted line within 0.1 % of k wherever k is below 6.3 times its least
#: value (the report's stiffness axis) for the Series 500 (seed 000 §2.3.4: no cap-end line
#: volume), and the line read at the least-stiffness position within 1e-5 of the closed-form
#: minimum (:func:`min_stiffness_position`); 27 positions leave 9 % and 1e-3.
OIL_COLUMN_CURVE_POINTS = 241


def _out(x: Any) -> Any:
    a = np.asarray(x, dtype=float)
    return float(a) if a.ndim == 0 else a


# --------------------------------------------------------------------------
# Seed 000 §2.3.3-2.3.4: differential cylinder, both chambers
# --------------------------------------------------------------------------


def chamber_volumes(position: Any, stroke: float, cap_area: float, rod_end_area: float,
                    cap_line_volume: float = 0.0, rod_line_volume: float = 0.0) -> tuple[Any, Any]:
    """Trapped volumes V1 = V_line1 + A1 x (cap side) and V2 = V_line2 + A2 (L - x)
    (rod side) at piston position x from the cap end (seed 000 §2.3.1, V10 = A1 S,
    V20 = A2 (52 - S), plus the line volumes of §2.3.4).  Vectorised over x."""
    x = np.asarray(position, dtype=float)
    return _out(cap_line_volume + cap_area * x), _out(rod_line_volume + rod_end_area * (stroke - x))


def chamber_stiffness(bulk_modulus: Any, area: Any, volume: Any) -> Any:
    """Stiffness of one trapped oil column, k = beta A^2 / V (seed 000 eqs. 2.27-2.29;
    dp = beta dV / V with dV = A dx, dF = A dp)."""
    return _out(np.asarray(bulk_modulus, dtype=float) * np.asarray(area, dtype=float) ** 2 / np.asarray(volume, dtype=float))


def oil_column_stiffness(position: Any, bulk_modulus: float, cap_area: float, rod_end_area: float, stroke: float,
                         cap_line_volume: float = 0.0, rod_line_volume: float = 0.0) -> Any:
    """Blocked-port stiffness of both oil columns in parallel,
    k(x) = beta (A1^2 / V1 + A2^2 / V2)  (seed 000 eqs. 2.17 and 2.29; Merritt 1967 ch. 5).

    Assumes both ports blocked (closed-centre valve at null), a uniform bulk
    modulus and rigid walls.  Vectorised over ``position``; infinite at an end
    whose chamber has no line volume.
    """
    with np.errstate(divide="ignore"):
        v1, v2 = chamber_volumes(position, stroke, cap_area, rod_end_area, cap_line_volume, rod_line_volume)
        return _out(bulk_modulus * (cap_area**2 / np.asarray(v1) + rod_end_area**2 / np.asarray(v2)))


def spring_factor(position: Any, cap_area: float, rod_end_area: float, stroke: float) -> Any:
    """The factor of seed 000 eq. 2.17, k / beta = A1 / S + A2 / (L - S) = [L A1 - (A1 - A2) S] / [S (L - S)]
    (both columns, no line volumes; a length).  The seed quotes "a broad minimum value of .43 near
    S = 30 inches" rising "to about .68 for S = 15 or 45 inches" (inches); the Series 500 areas give
    0.535, 0.769 and 0.887 in, and the seed's three values are those of areas of about 8.8 and
    3.4 in^2 (:func:`areas_from_spring_factor`; docs/platform.md)."""
    x = np.asarray(position, dtype=float)
    with np.errstate(divide="ignore"):
        return _out(cap_area / x + rod_end_area / (stroke - x))


def areas_from_spring_factor(positions, factors, stroke: float) -> tuple[float, float]:
    """The cap and rod-end areas (A1, A2) whose eq. 2.17 factor A1/S + A2/(L - S) fits the given
    factors at the given positions best (linear least squares; exact for two points)."""
    x = np.asarray(positions, dtype=float)
    a = np.column_stack([1.0 / x, 1.0 / (stroke - x)])
    (a1, a2), *_ = np.linalg.lstsq(a, np.asarray(factors, dtype=float), rcond=None)
    return float(a1), float(a2)


def min_stiffness_position(cap_area: float, rod_end_area: float, stroke: float,
                           cap_line_volume: float = 0.0, rod_line_volume: float = 0.0) -> float:
    """Position of the minimum of :func:`oil_column_stiffness` (closed form).

    dk/dx = beta (-A1^3/V1^2 + A2^3/V2^2) = 0  gives  V1 / V2 = (A1/A2)^(3/2), i.e.

        x* = [A1^1.5 (V_line2 + A2 L) - A2^1.5 V_line1] / [A1 A2 (sqrt(A1) + sqrt(A2))]

    clipped to [0, L]; k is convex in x (a sum of c/linear terms), so this is the
    only minimum.  Without line volumes x* = L / (1 + sqrt(A2/A1)): mid-stroke
    for equal areas, nearer the rod end for a differential cylinder (30.6 in of
    52 in for the Series 500 areas; seed 000 eq. 2.17 "near S = 30 inches").
    """
    a1, a2 = cap_area, rod_end_area
    x = (a1**1.5 * (rod_line_volume + a2 * stroke) - a2**1.5 * cap_line_volume) / (a1 * a2 * (math.sqrt(a1) + math.sqrt(a2)))
    return min(max(x, 0.0), stroke)


def mass_from_weight(weight: float, gravity: float = units.G_N) -> float:
    """m = W / g (seed 000 §2.3.4 writes 386 in/s^2 under the root)."""
    return weight / gravity


def natural_frequency(stiffness: Any, mass: Any) -> Any:
    """Undamped natural frequency of a spring-mass system, f = sqrt(k/m) / (2 pi), Hz."""
    return _out(np.sqrt(np.asarray(stiffness, dtype=float) / np.asarray(mass, dtype=float)) / TWO_PI)


def single_chamber_frequency(bulk_modulus: float, area: float, volume: float, mass: float) -> float:
    """Resonance with one chamber pressurised and the other open to return:
    f = (A / 2 pi) sqrt(beta / (m V))  (seed 000 §2.3.4 cases 2-6)."""
    return natural_frequency(chamber_stiffness(bulk_modulus, area, volume), mass)


def blocked_port_frequency(position: Any, bulk_modulus: float, cap_area: float, rod_end_area: float, stroke: float,
                           mass: Any, cap_line_volume: float = 0.0, rod_line_volume: float = 0.0) -> Any:
    """Blocked-port resonance f(x) = sqrt(k(x)/m) / 2 pi with both oil columns
    (seed 000 §2.3.4 case 1, eq. 2.30 in its consistent form).  Vectorised over x
    (and over ``mass`` when the load varies with position)."""
    k = oil_column_stiffness(position, bulk_modulus, cap_area, rod_end_area, stroke, cap_line_volume, rod_line_volume)
    return natural_frequency(k, mass)


@calc(
    "oil_column",
    title="Oil column stiffness and cylinder hydraulic resonance",
    source="seed 000 §2.3.3-2.3.4, eqs. 2.27-2.30",
    params=[
        Q("bulk_modulus", "Pa", doc="oil bulk modulus beta"),
        Q("cap_area", "m**2", doc="piston area on the cap side A1"),
        Q("rod_end_area", "m**2", doc="annulus area on the rod side A2"),
        Q("stroke", "m", doc="net stroke L"),
        Q("cap_end_line_volume", "m**3", default=0.0, doc="line / dead volume on the cap side"),
        Q("rod_end_line_volume", "m**3", default=0.0, doc="line / dead volume on the rod side"),
        Q("jack_weight_neutral", "N", doc="weight carried by the jack at neutral"),
        Q("jack_weight_extended", "N", default=None, doc="weight at full extension (neutral weight if omitted)"),
        Q("jack_weight_retracted", "N", default=None, doc="weight at full retraction (neutral weight if omitted)"),
        Q("neutral_position", "m", default=None, doc="neutral piston position from the cap end (mid-stroke if omitted)"),
        Q("gravity", "m/s**2", default=units.G_N, doc="g, to turn jack weights into masses"),
        I("curve_points", default=OIL_COLUMN_CURVE_POINTS, doc="number of positions in the curves versus stroke"),
    ],
    outputs=[
        O("oil_column.stiffness_mid_stroke", "N/m", doc="both chambers at mid-stroke, lines neglected (seed eq. 2.29)"),
        O("oil_column.stiffness_rod_chamber_full", "N/m", doc="beta A2 / L: rod chamber alone, full length"),
        O("oil_column.stiffness_cap_chamber_full", "N/m", doc="beta A1 / L: cap chamber alone, full length"),
        O("oil_column.stiffness_neutral", "N/m", doc="both chambers at neutral with the line volumes"),
        O("oil_column.min_stiffness_position", "m", doc="position of least stiffness, with the line volumes"),
        O("oil_column.min_stiffness", "N/m", doc="least stiffness over the stroke, with the line volumes"),
        O("oil_column.min_stiffness_position_lines_neglected", "m", doc="L / (1 + sqrt(A2/A1))"),
        O("oil_column.min_stiffness_lines_neglected", "N/m"),
        O("resonance.blocked_port_neutral", "Hz", doc="both ports blocked, neutral, lines included, neutral weight"),
        O("resonance.extended_cap_pressurized", "Hz", doc="cap chamber full length + cap line, extended weight"),
        O("resonance.retracted_rod_pressurized", "Hz", doc="rod chamber full length + rod line, retracted weight"),
        O("resonance.neutral_cap_pressurized", "Hz", doc="cap chamber at neutral + cap line, neutral weight"),
        O("resonance.neutral_rod_pressurized", "Hz", doc="rod chamber at neutral + rod line, neutral weight"),
        O("resonance.neutral_average", "Hz", doc="mean area, mean chamber volume at neutral, no line volume"),
        O("resonance.blocked_port_minimum", "Hz", doc="blocked-port resonance at the least stiffness, neutral weight"),
        O("oil_column.position_curve", "m", doc="positions from the cap end (list)"),
        O("oil_column.stiffness_curve", "N/m", doc="k(x) with the line volumes (list)"),
        O("resonance.blocked_port_curve", "Hz", doc="blocked-port f(x) with the neutral weight (list)"),
    ],
)
def oil_column(bulk_modulus: float, cap_area: float, rod_end_area: float, stroke: float,
               cap_end_line_volume: float, rod_end_line_volume: float,
               jack_weight_neutral: float, jack_weight_extended: float | None, jack_weight_retracted: float | None,
               neutral_position: float | None, gravity: float, curve_points: int) -> dict:
    beta, a1, a2, ls = bulk_modulus, cap_area, rod_end_area, stroke
    v1l, v2l = cap_end_line_volume, rod_end_line_volume
    for nm, v in (("bulk_modulus", beta), ("cap_area", a1), ("rod_end_area", a2), ("stroke", ls),
                  ("jack_weight_neutral", jack_weight_neutral)):
        if v <= 0:
            raise InputError(nm, v, "must be positive")
    if v1l < 0 or v2l < 0:
        raise InputError("cap_end_line_volume" if v1l < 0 else "rod_end_line_volume", min(v1l, v2l), "must not be negative")
    xn = 0.5 * ls if neutral_position is None else neutral_position
    if not 0.0 < xn < ls:
        raise InputError("neutral_position", xn, "must lie strictly inside the stroke")
    if curve_points < 2:
        raise InputError("curve_points", curve_points, "must be at least 2")
    m_n = mass_from_weight(jack_weight_neutral, gravity)
    m_e = mass_from_weight(jack_weight_neutral if jack_weight_extended is None else jack_weight_extended, gravity)
    m_r = mass_from_weight(jack_weight_neutral if jack_weight_retracted is None else jack_weight_retracted, gravity)

    k_mid = oil_column_stiffness(0.5 * ls, beta, a1, a2, ls)
    k_neutral = oil_column_stiffness(xn, beta, a1, a2, ls, v1l, v2l)
    x_min = min_stiffness_position(a1, a2, ls, v1l, v2l)
    x_min0 = min_stiffness_position(a1, a2, ls)
    k_min = oil_column_stiffness(x_min, beta, a1, a2, ls, v1l, v2l)
    v1n, v2n = chamber_volumes(xn, ls, a1, a2)  # geometric volumes at neutral, no lines
    a_mean, v_mean = 0.5 * (a1 + a2), 0.5 * (v1n + v2n)

    # Curves: stay inside the stroke where a chamber without line volume would be infinitely stiff.
    eps = 1e-3 * ls
    x = np.linspace(0.0 if v1l > 0 else eps, ls if v2l > 0 else ls - eps, curve_points)
    k_curve = oil_column_stiffness(x, beta, a1, a2, ls, v1l, v2l)
    return {
        "oil_column.stiffness_mid_stroke": k_mid,
        "oil_column.stiffness_rod_chamber_full": chamber_stiffness(beta, a2, a2 * ls),
        "oil_column.stiffness_cap_chamber_full": chamber_stiffness(beta, a1, a1 * ls),
        "oil_column.stiffness_neutral": k_neutral,
        "oil_column.min_stiffness_position": x_min,
        "oil_column.min_stiffness": k_min,
        "oil_column.min_stiffness_position_lines_neglected": x_min0,
        "oil_column.min_stiffness_lines_neglected": oil_column_stiffness(x_min0, beta, a1, a2, ls),
        "resonance.blocked_port_neutral": natural_frequency(k_neutral, m_n),
        "resonance.extended_cap_pressurized": single_chamber_frequency(beta, a1, a1 * ls + v1l, m_e),
        "resonance.retracted_rod_pressurized": single_chamber_frequency(beta, a2, a2 * ls + v2l, m_r),
        "resonance.neutral_cap_pressurized": single_chamber_frequency(beta, a1, v1n + v1l, m_n),
        "resonance.neutral_rod_pressurized": single_chamber_frequency(beta, a2, v2n + v2l, m_n),
        "resonance.neutral_average": single_chamber_frequency(beta, a_mean, v_mean, m_n),
        "resonance.blocked_port_minimum": natural_frequency(k_min, m_n),
        "oil_column.position_curve": [float(v) for v in x],
        "oil_column.stiffness_curve": [float(v) for v in k_curve],
        "resonance.blocked_port_curve": [float(v) for v in natural_frequency(k_curve, m_n)],
    }


# --------------------------------------------------------------------------
# Seed 001, Ulrich 1971: symmetric actuator, effective length, pipe oil mass
# --------------------------------------------------------------------------


def circle_area(diameter: float) -> float:
    return math.pi * diameter * diameter / 4.0


def effective_length(column_length: float, dead_length: float = 0.0, constructive_length: float = 0.0) -> float:
    """l_eff = l_s + l_d + l_c (seed 001 eq. 15): oil-column length plus dead length
    (dead volume / ram area) plus the measured "constructive length" of the seal
    compliance."""
    return column_length + dead_length + constructive_length


def volume_coefficient(column_length: float, dead_length: float = 0.0, constructive_length: float = 0.0) -> float:
    """k_vol = l_eff / l_s = 1 + (l_d + l_c) / l_s (seed 001 eqs. 16-17); always >= 1."""
    return 1.0 + (dead_length + constructive_length) / column_length


def symmetric_hydraulic_stiffness(ram_area: float, bulk_modulus: float, length: float) -> float:
    """c_h = 2 A_r beta / l for two equal chambers of oil length l each
    (seed 001 eqs. 9-11 with V1 = V2 = A_r l)."""
    return 2.0 * ram_area * bulk_modulus / length


def pipe_mass_amplification(ram_area: float, pipe_area: float) -> float:
    """(A_r / A_p)^2: the pipe oil moves A_r/A_p times faster than the ram, so its
    kinetic energy seen at the ram is that of this many times its mass
    (seed 001 eqs. 22-24)."""
    return (ram_area / pipe_area) ** 2


def pipe_oil_effective_mass(density: float, pipe_length: float, ram_area: float, pipe_area: float) -> float:
    """Effective mass of the oil in one pipe referred to the ram,
    M_eff = rho l_p A_p (A_r/A_p)^2 = rho l_p A_r^2 / A_p (seed 001 eq. 24)."""
    return density * pipe_length * pipe_area * pipe_mass_amplification(ram_area, pipe_area)


def total_load_mass(load_mass: float, density: float, pipe_length: float, ram_area: float, pipe_area: float) -> float:
    """M_t = M + 2 rho l_p A_r^2 / A_p (seed 001 eq. 25): load plus the two pipes'
    effective oil masses (the oil in the piston chambers is ignored, as Ulrich does)."""
    if pipe_length == 0.0:
        return load_mass
    return load_mass + 2.0 * pipe_oil_effective_mass(density, pipe_length, ram_area, pipe_area)


def ulrich_angular_frequency(ram_area: float, effective_bulk_modulus: float, total_mass: float, eff_length: float) -> float:
    """omega_n = sqrt(2 A_r beta_e / (M_t l_eff)) (seed 001 eq. 29), rad/s."""
    return math.sqrt(2.0 * ram_area * effective_bulk_modulus / (total_mass * eff_length))


def classical_angular_frequency(ram_area: float, bulk_modulus: float, column_length: float, dead_length: float, mass: float) -> float:
    """omega_n = sqrt(2 A_r beta / ((l_s + l_d) M)) (seed 001 eq. 12): V = A_r (l_s + l_d),
    l_s = half the piston stroke, piston at mid-stroke, no seal or structural
    compliance and no pipe oil mass."""
    return math.sqrt(2.0 * ram_area * bulk_modulus / ((column_length + dead_length) * mass))


def structural_length(ram_area: float, bulk_modulus: float, structural_stiffness: float) -> float:
    """l_m = 2 A_r beta / c_m: the oil length whose hydraulic spring equals the structural
    spring; with it 1/c_total = (l_eff + l_m) / (2 A_r beta).  0 for a rigid structure."""
    return 2.0 * ram_area * bulk_modulus / structural_stiffness


def optimum_pipe_area(ram_area: float, density: float, column_length: float, load_mass: float,
                      constructive_length: float = 0.0, other_dead_length: float = 0.0,
                      extra_length: float = 0.0) -> float:
    """Pipe cross-section that maximises omega_n (seed 001 eqs. 26-27, re-derived).

    With the pipe volume in the dead length, l_eff = l_s + l_d0 + l_c + A_p l_p / A_r,
    and M_t = M + 2 rho l_p A_r^2 / A_p:

        d(M_t l_eff)/dA_p = M l_p / A_r - 2 rho l_p A_r^2 (l_s + l_d0 + l_c) / A_p^2 = 0
        A_p* = A_r sqrt(2 rho A_r (l_s + l_d0 + l_c) / M)

    independent of the pipe length.  Ulrich's eq. 27 is the case l_d0 = 0 (all
    dead volume in the pipes).  ``extra_length`` adds the structural length
    2 A_r beta / c_m (:func:`structural_length`), which enters exactly like l_c
    when c_m is finite, so the result then maximises eq. 29 with eq. 21.
    """
    return ram_area * math.sqrt(2.0 * density * ram_area * (column_length + other_dead_length + constructive_length + extra_length) / load_mass)


@calc(
    "pipe_oil_mass",
    title="Effective mass of the pipe oil (Ulrich)",
    source="seed 001 (Ulrich 1971), eqs. 22-25",
    params=[
        Q("ram_diameter", "m", doc="ram (piston) diameter; A_r = pi d^2/4"),
        Q("pipe_diameter", "m", doc="connecting pipe bore; A_p = pi d^2/4"),
        Q("pipe_length", "m", default=0.0, doc="length l_p of each of the two pipes"),
        Q("density", "kg/m**3", default=870.0, doc="oil density (typical mineral oil if omitted)"),
        Q("load_mass", "kg", default=0.0, doc="load mass M for the total mass of eq. 25"),
    ],
    outputs=[
        O("ulrich.pipe_mass_amplification", "", doc="(A_r/A_p)^2"),
        O("ulrich.pipe_oil_mass", "kg", doc="real oil mass of one pipe, rho l_p A_p"),
        O("ulrich.pipe_oil_effective_mass", "kg", doc="one pipe's oil mass seen at the ram, eq. 24"),
        O("ulrich.total_mass", "kg", doc="M + 2 rho l_p A_r^2 / A_p, eq. 25"),
    ],
)
def pipe_oil_mass(ram_diameter: float, pipe_diameter: float, pipe_length: float, density: float, load_mass: float) -> dict:
    if ram_diameter <= 0 or pipe_diameter <= 0:
        raise InputError("pipe_diameter" if pipe_diameter <= 0 else "ram_diameter", min(ram_diameter, pipe_diameter), "must be positive")
    a_r, a_p = circle_area(ram_diameter), circle_area(pipe_diameter)
    return {
        "ulrich.pipe_mass_amplification": pipe_mass_amplification(a_r, a_p),
        "ulrich.pipe_oil_mass": density * pipe_length * a_p,
        "ulrich.pipe_oil_effective_mass": pipe_oil_effective_mass(density, pipe_length, a_r, a_p),
        "ulrich.total_mass": total_load_mass(load_mass, density, pipe_length, a_r, a_p),
    }


@calc(
    "ulrich_natural_frequency",
    title="Natural frequency of a symmetric linear actuator (Ulrich)",
    source="seed 001 (Ulrich 1971), eqs. 12, 15-17, 21, 25-29",
    params=[
        Q("ram_area", "m**2", doc="ram (annulus) area A_r of each chamber"),
        Q("stroke", "m", doc="total piston stroke; the oil column of each chamber at mid-stroke is l_s = stroke/2"),
        Q("bulk_modulus", "Pa", doc="oil bulk modulus beta"),
        Q("load_mass", "kg", doc="load mass M (piston and load)"),
        Q("dead_length", "m", default=0.0, doc="dead volume per chamber other than the pipes, / A_r"),
        Q("constructive_length", "m", default=0.0, doc="Ulrich's constructive length l_c (seal compliance), per chamber"),
        Q("structural_stiffness", "N/m", default=math.inf, doc="structural spring c_m in series (rigid if omitted)"),
        Q("pipe_length", "m", default=0.0, doc="length l_p of each of the two connecting pipes"),
        Q("pipe_area", "m**2", default=0.0, doc="pipe bore area A_p (needed when pipe_length > 0)"),
        Q("density", "kg/m**3", default=870.0, doc="oil density (typical mineral oil if omitted)"),
    ],
    outputs=[
        O("ulrich.column_length", "m", doc="l_s = stroke / 2"),
        O("ulrich.dead_length", "m", doc="l_d = dead_length + A_p l_p / A_r"),
        O("ulrich.effective_length", "m", doc="l_eff = l_s + l_d + l_c, eq. 15"),
        O("ulrich.volume_coefficient", "", doc="k_vol = 1 + (l_d + l_c)/l_s, eq. 17"),
        O("ulrich.hydraulic_stiffness", "N/m", doc="c_h = 2 A_r beta / l_eff"),
        O("ulrich.total_stiffness", "N/m", doc="c_h in series with c_m"),
        O("ulrich.effective_bulk_modulus", "Pa", doc="beta / (1 + c_h/c_m), eq. 21"),
        O("ulrich.pipe_mass_amplification", "", doc="(A_r/A_p)^2 (0 without pipes)"),
        O("ulrich.total_mass", "kg", doc="M_t, eq. 25"),
        O("ulrich.natural_angular_frequency", "rad/s", doc="omega_n, eq. 29"),
        O("ulrich.natural_frequency", "Hz", doc="omega_n / 2 pi, eq. 29"),
        O("ulrich.natural_frequency_classical", "Hz", doc="eq. 12: geometric volumes, no l_c, c_m or pipe oil mass"),
        O("ulrich.optimum_pipe_area", "m**2", doc="eq. 27 (with the non-pipe dead length and the structural length)"),
        O("ulrich.optimum_pipe_diameter", "m"),
        O("ulrich.optimum_pipe_area_ratio", "", doc="A_p*/A_r, eq. 28"),
        O("ulrich.natural_frequency_optimum_pipe", "Hz", doc="eq. 29 with A_p = A_p* and the same pipe length"),
    ],
)
def ulrich_natural_frequency(ram_area: float, stroke: float, bulk_modulus: float, load_mass: float, dead_length: float,
                             constructive_length: float, structural_stiffness: float, pipe_length: float,
                             pipe_area: float, density: float) -> dict:
    for nm, v in (("ram_area", ram_area), ("stroke", stroke), ("bulk_modulus", bulk_modulus),
                  ("load_mass", load_mass), ("structural_stiffness", structural_stiffness), ("density", density)):
        if v <= 0:
            raise InputError(nm, v, "must be positive")
    for nm, v in (("dead_length", dead_length), ("constructive_length", constructive_length),
                  ("pipe_length", pipe_length), ("pipe_area", pipe_area)):
        if v < 0:
            raise InputError(nm, v, "must not be negative")
    if pipe_length > 0 and pipe_area <= 0:
        raise InputError("pipe_area", pipe_area, "must be positive when pipe_length is given")
    a_r, beta = ram_area, bulk_modulus
    l_s = 0.5 * stroke
    l_m = structural_length(a_r, beta, structural_stiffness)

    def evaluate(a_p: float) -> dict:
        l_d = dead_length + (a_p * pipe_length / a_r if pipe_length > 0 else 0.0)
        l_eff = effective_length(l_s, l_d, constructive_length)
        c_h = symmetric_hydraulic_stiffness(a_r, beta, l_eff)
        beta_e = structural_effective_bulk_modulus(beta, c_h, structural_stiffness)
        m_t = total_load_mass(load_mass, density, pipe_length, a_r, a_p)
        return {"l_d": l_d, "l_eff": l_eff, "c_h": c_h, "beta_e": beta_e, "m_t": m_t,
                "w": ulrich_angular_frequency(a_r, beta_e, m_t, l_eff)}

    now = evaluate(pipe_area)
    a_opt = optimum_pipe_area(a_r, density, l_s, load_mass, constructive_length, dead_length, l_m)
    best = evaluate(a_opt)
    return {
        "ulrich.column_length": l_s,
        "ulrich.dead_length": now["l_d"],
        "ulrich.effective_length": now["l_eff"],
        "ulrich.volume_coefficient": volume_coefficient(l_s, now["l_d"], constructive_length),
        "ulrich.hydraulic_stiffness": now["c_h"],
        "ulrich.total_stiffness": 2.0 * a_r * now["beta_e"] / now["l_eff"],
        "ulrich.effective_bulk_modulus": now["beta_e"],
        "ulrich.pipe_mass_amplification": pipe_mass_amplification(a_r, pipe_area) if pipe_length > 0 else 0.0,
        "ulrich.total_mass": now["m_t"],
        "ulrich.natural_angular_frequency": now["w"],
        "ulrich.natural_frequency": now["w"] / TWO_PI,
        "ulrich.natural_frequency_classical": classical_angular_frequency(a_r, beta, l_s, now["l_d"], load_mass) / TWO_PI,
        "ulrich.optimum_pipe_area": a_opt,
        "ulrich.optimum_pipe_diameter": math.sqrt(4.0 * a_opt / math.pi),
        "ulrich.optimum_pipe_area_ratio": a_opt / a_r,
        "ulrich.natural_frequency_optimum_pipe": best["w"] / TWO_PI,
    }
