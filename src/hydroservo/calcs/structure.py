"""Structural calculations of the servo-cylinder (seed 000 §2.2).

Four parts, following seed 000 §2.2.1-2.2.3 (Series 500 hydrostatic servojack):

* tie rods: preload from tightening torque, tie-rod / body stiffnesses, the
  pressure-load coefficients ``n`` (joint-diagram load sharing with the Poisson
  shortening of the pressurised body), tie-rod and body loads, separation
  pressure, and the fatigue of the tie-rod thread (Soderberg);
* cylinder body: Lame hoop stress at the bore, Barlow comparison, bending from
  the initial crookedness, combined stress and safety factor;
* piston rod as a column: Euler / J.B. Johnson critical load chosen by the
  transition slenderness, the seed's "equivalent column stress" and both of
  its safety factors, plus the rod-section stress check and an eccentric
  (secant-formula) critical stress;
* piston-rod thread: root bending and mean shear of the loaded threads and the
  fall-out (rod-end pressurised) tension load.

All functions take and return SI floats (numpy arrays where a curve is useful).
The derivations and the places where the seed rounds or slips are in
docs/physics/structure.md.
"""

from __future__ import annotations

import math

import numpy as np

from hydroservo.calcs.registry import I, N, O, Q, calc
from hydroservo.errors import CalculationError, InputError

_SEED = "seed 000 (Series 500 hydrostatic servojack)"

# ---------------------------------------------------------------------------
# Tie rods (seed 000 §2.2.1)
# ---------------------------------------------------------------------------


def bolt_preload_from_torque(torque: float, nut_factor: float, diameter: float):
    """Axial preload of one bolt / tie rod from its tightening torque, P = T / (k d).

    Source: seed 000 §2.2.1 "Tie rod preload" (P_t = N * 12 T / (0.2 d), T in
    ft*lbf); the short-form torque relation T = k d P of bolted-joint practice
    (Shigley, Mechanical Engineering Design, eq. 8-27).  ``nut_factor`` k lumps
    thread and nut-face friction (0.2 for dry steel, as the seed uses).
    """
    return torque / (nut_factor * diameter)


def axial_stiffness(area, modulus, length):
    """Axial stiffness of a uniform bar, k = A E / L (Hooke's law).

    Source: seed 000 §2.2.1 (k_t = A_t E_t / L_t for all tie rods together,
    k_c = A_c E_c / L_c for the cylinder body).
    """
    return area * modulus / length


def pressure_load_coefficient_max(stiffness_ratio):
    """Share of the pressure load pA taken by the tie rods when the body is not
    pressurised along its length (piston at the beginning of stroke, no Poisson
    shortening): n_max = 1 / (1 + k_c/k_t).

    Source: seed 000 §2.2.1 b).  Derivation (joint diagram): with the head
    load pA shared between tie-rod stretch dF_t/k_t and body relaxation
    dF_c/k_c, equilibrium dF_t + dF_c = pA and compatibility dF_t/k_t = dF_c/k_c
    give dF_t = pA / (1 + k_c/k_t).
    """
    return 1.0 / (1.0 + stiffness_ratio)


def pressure_load_coefficient_min(stiffness_ratio, poisson_ratio):
    """Share of pA taken by the tie rods with the body pressurised over its full
    length (piston at full stroke): n_min = (1 - 2 nu) / (1 + k_c/k_t).

    Source: seed 000 §2.2.1 a).  Derivation: at the bore-to-OD section of an
    open-ended Lame cylinder sigma_theta + sigma_r = 2 p a^2 / (b^2 - a^2) is
    uniform, so the body shortens axially by nu (sigma_theta + sigma_r) L_c / E_c
    = 2 nu pA / k_c (pA = p pi a^2, k_c = pi (b^2 - a^2) E_c / L_c).  Adding this
    to the compatibility of ``pressure_load_coefficient_max`` gives
    dF_t (1 + k_c/k_t) = (1 - 2 nu) pA.  Assumes the body carries no axial
    pressure stress (the heads are held by the tie rods).
    """
    return (1.0 - 2.0 * poisson_ratio) / (1.0 + stiffness_ratio)


def pressure_load_coefficient_prime(stiffness_ratio, poisson_ratio):
    """Coefficient n' of the tie-rod load *decrease* when the body is pressurised
    but the head load pA does not pass through the tie rods (it is carried out
    through the piston rod and the cap mounting): n' = 2 nu / (1 + k_c/k_t).

    Source: seed 000 §2.2.1 c) (minimum tie-rod load F_t3 = P_t - n' pA).  Same
    derivation as ``pressure_load_coefficient_min`` with only the Poisson
    shortening 2 nu pA / k_c acting.
    """
    return 2.0 * poisson_ratio / (1.0 + stiffness_ratio)


def tie_rod_load(preload, coefficient, pressure_load):
    """Total tie-rod load F_t = P_t + n pA (use n = -n' for the minimum load).

    Source: seed 000 §2.2.1 "Tie rod load with internal pressure" b)-d).
    Valid while the body stays in contact with the heads (p below the
    separation pressure).  Vectorises over ``pressure_load``.
    """
    return preload + coefficient * pressure_load


def body_axial_load(preload, coefficient, pressure_load):
    """Compressive axial load of the cylinder body, F_c = P_t - (1 - n) pA
    (equilibrium of a head: F_t = F_c + pA).

    Source: seed 000 §2.2.1 "Cylinder axial load".  Vectorises.
    """
    return preload - (1.0 - coefficient) * pressure_load


def separation_pressure(preload, coefficient, piston_area):
    """Pressure at which the body loses contact with the heads (F_c = 0):
    p_s = P_t / ((1 - n) A).

    Source: seed 000 §2.2.1 "Separation pressure".
    """
    return preload / ((1.0 - coefficient) * piston_area)


def tie_rod_load_vs_pressure(pressure, preload, piston_area, coefficient):
    """Tie-rod load versus pressure for one of the seed's Fig. 2.1 lines, with
    the separation cut-off: F_t = max(P_t + n pA, pA).

    Beyond the separation pressure the body carries nothing and the tie rods
    carry the whole pressure load (seed 000 §2.2.1, Fig. 2.1 notes 5-6).
    ``pressure`` may be an array; returns an array of the same shape.
    Use ``coefficient`` = n_max (rod restrained, maximum load) or n_min
    (normal load).
    """
    p = np.asarray(pressure, dtype=float)
    pa = p * piston_area
    return np.maximum(preload + coefficient * pa, pa)


def tie_rod_load_lines(pressure, preload, piston_area, n_max, n_min, n_prime):
    """All lines of seed 000 Fig. 2.1 for plotting, as arrays over ``pressure``:

    ``pressure_load`` (F = pA), ``max`` (P_t + n_max pA, rod restrained),
    ``normal`` (P_t + n_min pA, after the stroke), both switching to pA past
    their separation point, and ``min`` (P_t - n' pA, head load carried out
    through the rod; clipped at zero, where the nuts would unload).
    """
    p = np.asarray(pressure, dtype=float)
    pa = p * piston_area
    return {
        "pressure_load": pa,
        "max": tie_rod_load_vs_pressure(p, preload, piston_area, n_max),
        "normal": tie_rod_load_vs_pressure(p, preload, piston_area, n_min),
        "min": np.maximum(preload - n_prime * pa, 0.0),
    }


def fatigue_mean_and_alternating(load_max, load_min):
    """Mean and alternating (the seed's "range": half the peak-to-peak) load of a
    load cycling between ``load_min`` and ``load_max``: ((max+min)/2, (max-min)/2).

    Source: seed 000 §2.2.1 "Fatigue analysis" (F_tav, F_tr).
    """
    return 0.5 * (load_max + load_min), 0.5 * (load_max - load_min)


def soderberg_safety_factor(mean_stress, alternating_stress, yield_strength, endurance_strength):
    """Soderberg safety factor, 1/n = sigma_m / S_y + sigma_a / S_e.

    ``alternating_stress`` must already include the fatigue stress-concentration
    factor (the seed multiplies only the range stress by K = 2.5).
    Source: seed 000 §2.2.1, Fig. 2.2 (Soderberg diagram); Shigley eq. 6-45.
    Returns inf for a zero-stress state.
    """
    inv = mean_stress / yield_strength + alternating_stress / endurance_strength
    return math.inf if inv <= 0 else 1.0 / inv


_TIE_ROD_PARAMS = [
    I("tie_rod_count", doc="number of tie rods N"),
    Q("tie_rod_diameter", "m", doc="nominal (major) tie-rod thread diameter d, for the torque relation"),
    Q("tie_rod_length", "m", doc="tie-rod length between nut faces L_t"),
    Q("tie_rod_modulus", "Pa", doc="tie-rod Young's modulus E_t"),
    Q("tightening_torque", "N*m", doc="tightening torque per tie rod T"),
    N("nut_factor", doc="nut (torque) factor k of T = k d P (0.2 dry steel)"),
    Q("body_length", "m", doc="cylinder body length between heads L_c"),
    Q("body_area", "m**2", doc="cylinder body wall cross-section A_c = pi (D_o^2 - D_i^2)/4"),
    Q("body_modulus", "Pa", doc="body Young's modulus E_c"),
    N("poisson_ratio", doc="Poisson's ratio of the body nu"),
    Q("pressure", "Pa", doc="internal pressure p (the seed uses 2000 psi rated pressure)"),
    Q("piston_area", "m**2", doc="area on which p loads the heads (bore area) A"),
    Q("tie_rod_area_total", "m**2", default=None,
      doc="total shank cross-section of all tie rods A_t (default N pi d^2 / 4)"),
]

_TIE_ROD_OUTPUTS = [
    O("tie_rods.preload_per_rod", "N"),
    O("tie_rods.preload_total", "N", doc="P_t, sum over all tie rods"),
    O("tie_rods.stiffness", "N/m", doc="k_t of all tie rods together"),
    O("tie_rods.body_stiffness", "N/m", doc="k_c of the cylinder body"),
    O("tie_rods.stiffness_ratio", "", doc="k_c / k_t"),
    O("tie_rods.preload_stretch", "m", doc="tie-rod elongation under preload, P_t / k_t"),
    O("tie_rods.body_preload_compression", "m", doc="body shortening under preload, P_t / k_c"),
    O("tie_rods.pressure_load", "N", doc="pA"),
    O("tie_rods.pressure_coefficient_min", "", doc="n_min = (1-2nu)/(1+k_c/k_t), full stroke"),
    O("tie_rods.pressure_coefficient_max", "", doc="n_max = 1/(1+k_c/k_t), beginning of stroke"),
    O("tie_rods.pressure_coefficient_prime", "", doc="n' = 2nu/(1+k_c/k_t), for the minimum load"),
    O("tie_rods.load_max", "N", doc="P_t + n_max pA (rod restrained)"),
    O("tie_rods.load_normal", "N", doc="P_t + n_min pA (after the stroke)"),
    O("tie_rods.load_min", "N", doc="P_t - n' pA"),
    O("tie_rods.body_axial_load", "N", doc="P_t - (1 - n_min) pA"),
    O("tie_rods.body_axial_load_restrained", "N", doc="P_t - (1 - n_max) pA"),
    O("tie_rods.separation_pressure", "Pa", doc="lowest separation pressure, with n_min"),
    O("tie_rods.separation_pressure_restrained", "Pa", doc="separation pressure on the n_max line"),
    O("tie_rods.load_average", "N", doc="(load_max + load_min)/2, all rods"),
    O("tie_rods.load_range", "N", doc="(load_max - load_min)/2, all rods"),
    O("tie_rods.load_average_per_rod", "N"),
    O("tie_rods.load_range_per_rod", "N"),
]


def _tie_rod_loads(tie_rod_count, tie_rod_diameter, tie_rod_length, tie_rod_modulus, tightening_torque,
                   nut_factor, body_length, body_area, body_modulus, poisson_ratio, pressure, piston_area,
                   tie_rod_area_total) -> dict:
    if tie_rod_count < 1:
        raise InputError("tie_rod_count", tie_rod_count, "must be at least 1")
    if not 0.0 <= poisson_ratio < 0.5:
        raise InputError("poisson_ratio", poisson_ratio, "must be in [0, 0.5)")
    if tie_rod_area_total is None:
        tie_rod_area_total = tie_rod_count * math.pi * tie_rod_diameter**2 / 4.0
    per_rod = bolt_preload_from_torque(tightening_torque, nut_factor, tie_rod_diameter)
    pt = tie_rod_count * per_rod
    kt = axial_stiffness(tie_rod_area_total, tie_rod_modulus, tie_rod_length)
    kc = axial_stiffness(body_area, body_modulus, body_length)
    ratio = kc / kt
    n_min = pressure_load_coefficient_min(ratio, poisson_ratio)
    n_max = pressure_load_coefficient_max(ratio)
    n_pr = pressure_load_coefficient_prime(ratio, poisson_ratio)
    pa = pressure * piston_area
    f_max = tie_rod_load(pt, n_max, pa)
    f_min = tie_rod_load(pt, -n_pr, pa)
    avg, rng = fatigue_mean_and_alternating(f_max, f_min)
    return {
        "tie_rods.preload_per_rod": per_rod,
        "tie_rods.preload_total": pt,
        "tie_rods.stiffness": kt,
        "tie_rods.body_stiffness": kc,
        "tie_rods.stiffness_ratio": ratio,
        "tie_rods.preload_stretch": pt / kt,
        "tie_rods.body_preload_compression": pt / kc,
        "tie_rods.pressure_load": pa,
        "tie_rods.pressure_coefficient_min": n_min,
        "tie_rods.pressure_coefficient_max": n_max,
        "tie_rods.pressure_coefficient_prime": n_pr,
        "tie_rods.load_max": f_max,
        "tie_rods.load_normal": tie_rod_load(pt, n_min, pa),
        "tie_rods.load_min": f_min,
        "tie_rods.body_axial_load": body_axial_load(pt, n_min, pa),
        "tie_rods.body_axial_load_restrained": body_axial_load(pt, n_max, pa),
        "tie_rods.separation_pressure": separation_pressure(pt, n_min, piston_area),
        "tie_rods.separation_pressure_restrained": separation_pressure(pt, n_max, piston_area),
        "tie_rods.load_average": avg,
        "tie_rods.load_range": rng,
        "tie_rods.load_average_per_rod": avg / tie_rod_count,
        "tie_rods.load_range_per_rod": rng / tie_rod_count,
    }


@calc(
    "tie_rods",
    title="Tie-rod preload, pressure-load coefficients, loads and separation pressure",
    source=f"{_SEED} §2.2.1",
    params=_TIE_ROD_PARAMS,
    outputs=_TIE_ROD_OUTPUTS,
)
def tie_rods(**kw) -> dict:
    return _tie_rod_loads(**kw)


@calc(
    "tie_rod_fatigue",
    title="Tie-rod loads plus thread stresses, static and Soderberg safety factors",
    source=f"{_SEED} §2.2.1 (fatigue analysis, Fig. 2.2)",
    params=[
        *_TIE_ROD_PARAMS,
        Q("thread_stress_area", "m**2", doc="stress area of ONE tie-rod thread A_thd (seed: 0.242 in^2 for .625-18 UNF)"),
        Q("yield_strength", "Pa", doc="tie-rod yield strength S_y"),
        Q("endurance_strength", "Pa", doc="tie-rod endurance limit S_e used in the Soderberg line"),
        N("stress_concentration_factor", default=2.5,
          doc="fatigue stress-concentration factor of the thread on the range stress (seed assumes 2.5)"),
    ],
    outputs=[
        *_TIE_ROD_OUTPUTS,
        O("tie_rods.preload_stress", "Pa", doc="P_t / (N A_thd)"),
        O("tie_rods.stress_max", "Pa", doc="load_max / (N A_thd)"),
        O("tie_rods.stress_average", "Pa", doc="load_average / (N A_thd)"),
        O("tie_rods.stress_range", "Pa", doc="K load_range / (N A_thd)"),
        O("tie_rods.safety_factor", "", doc="S_y / stress_average (the seed's tie-rod safety factor)"),
        O("tie_rods.safety_factor_max_load", "", doc="S_y / stress_max"),
        O("tie_rods.safety_factor_soderberg", "", doc="1/(stress_average/S_y + stress_range/S_e)"),
    ],
)
def tie_rod_fatigue(thread_stress_area, yield_strength, endurance_strength, stress_concentration_factor, **kw) -> dict:
    out = _tie_rod_loads(**kw)
    area = kw["tie_rod_count"] * thread_stress_area
    s_av = out["tie_rods.load_average"] / area
    s_r = stress_concentration_factor * out["tie_rods.load_range"] / area
    s_max = out["tie_rods.load_max"] / area
    out.update({
        "tie_rods.preload_stress": out["tie_rods.preload_total"] / area,
        "tie_rods.stress_max": s_max,
        "tie_rods.stress_average": s_av,
        "tie_rods.stress_range": s_r,
        "tie_rods.safety_factor": yield_strength / s_av,
        "tie_rods.safety_factor_max_load": yield_strength / s_max,
        "tie_rods.safety_factor_soderberg": soderberg_safety_factor(s_av, s_r, yield_strength, endurance_strength),
    })
    return out


# ---------------------------------------------------------------------------
# Cylinder body (seed 000 §2.2.2)
# ---------------------------------------------------------------------------


def lame_hoop_stress_at_bore(pressure, outside_diameter, bore):
    """Thick-wall (Lame) hoop stress at the bore of a tube under internal
    pressure p, no external pressure: sigma_theta = p (D_o^2 + D_i^2) / (D_o^2 - D_i^2).

    Source: seed 000 §2.2.2 "The hoop stress in the cylinder"; Timoshenko,
    Strength of Materials II, thick-walled cylinders.  Radial stress there is -p.
    """
    do2, di2 = outside_diameter**2, bore**2
    return pressure * (do2 + di2) / (do2 - di2)


def barlow_stress(pressure, outside_diameter, bore):
    """Thin-wall (Barlow) hoop stress written as the seed does, on the bore:
    sigma = p D_i / (2 t), t = (D_o - D_i)/2.

    Source: seed 000 §2.2.2 "Using Barlow's formula".  (Barlow's formula on
    the outside diameter, p D_o / (2 t), is the usual conservative form; the
    seed's inside-diameter form underestimates the Lame bore stress.)
    """
    return pressure * bore / (outside_diameter - bore)


def tube_section_modulus(outside_diameter, inside_diameter):
    """Elastic section modulus of a circular tube, Z = pi (D_o^4 - D_i^4) / (32 D_o).

    Checks the seed's Z_c = 5.67 in^3 (4.5 x 3.5 in body) and Z_r = 1.52 in^3
    (2.5 x 0.78 in rod).
    """
    return math.pi * (outside_diameter**4 - inside_diameter**4) / (32.0 * outside_diameter)


def crookedness_bending_stress(axial_load, deflection, section_modulus):
    """Bending stress from an axial load acting on an initial lateral deflection
    (crookedness), sigma_b = P y / Z (moment M = P y).

    Source: seed 000 §2.2.2 (S_cb = P y_c / Z_c).  First-order: the
    amplification of y by the axial load is neglected, as the seed argues for
    the pressure-centred hydrostatic bearings.
    """
    return axial_load * deflection / section_modulus


def von_mises(s1, s2, s3):
    """Von Mises equivalent stress of three principal stresses."""
    return math.sqrt(0.5 * ((s1 - s2) ** 2 + (s2 - s3) ** 2 + (s3 - s1) ** 2))


@calc(
    "cylinder_body",
    title="Cylinder body stresses (Lame hoop, Barlow, crookedness bending) and safety factor",
    source=f"{_SEED} §2.2.2 'Stress analysis of cylinder'",
    params=[
        Q("pressure", "Pa", doc="internal pressure p"),
        Q("outside_diameter", "m", doc="body outside diameter D_o"),
        Q("bore", "m", doc="bore (inside diameter) D_i"),
        Q("initial_deflection", "m", doc="initial lateral deflection y_c at full extension"),
        Q("yield_strength", "Pa", doc="body material yield strength S_y"),
        Q("axial_load", "N", default=None, doc="axial load acting on the crookedness (default p pi D_i^2/4)"),
        Q("section_modulus", "m**3", default=None,
          doc="body section modulus Z_c (default pi (D_o^4 - D_i^4)/(32 D_o))"),
    ],
    outputs=[
        O("cylinder.wall_thickness", "m"),
        O("cylinder.section_modulus", "m**3"),
        O("cylinder.axial_load", "N"),
        O("cylinder.hoop_stress", "Pa", doc="Lame, at the bore"),
        O("cylinder.radial_stress", "Pa", doc="-p at the bore"),
        O("cylinder.barlow_stress", "Pa", doc="p D_i / (2 t), the seed's comparison"),
        O("cylinder.bending_moment", "N*m"),
        O("cylinder.bending_stress", "Pa"),
        O("cylinder.combined_stress", "Pa", doc="hoop + bending (the seed's total cylinder stress)"),
        O("cylinder.safety_factor", "", doc="S_y / combined_stress (seed definition)"),
        O("cylinder.von_mises_stress", "Pa", doc="at the bore: hoop, -p radial, +/- bending axial"),
        O("cylinder.safety_factor_von_mises", "", doc="S_y / von_mises_stress"),
    ],
)
def cylinder_body(pressure, outside_diameter, bore, initial_deflection, yield_strength, axial_load, section_modulus) -> dict:
    if not 0.0 < bore < outside_diameter:
        raise InputError("bore", bore, f"must be positive and below outside_diameter ({outside_diameter} m)")
    z = tube_section_modulus(outside_diameter, bore) if section_modulus is None else section_modulus
    p_ax = pressure * math.pi * bore**2 / 4.0 if axial_load is None else axial_load
    hoop = lame_hoop_stress_at_bore(pressure, outside_diameter, bore)
    sb = crookedness_bending_stress(p_ax, initial_deflection, z)
    total = hoop + abs(sb)
    vm = max(von_mises(hoop, sb, -pressure), von_mises(hoop, -sb, -pressure))
    return {
        "cylinder.wall_thickness": 0.5 * (outside_diameter - bore),
        "cylinder.section_modulus": z,
        "cylinder.axial_load": p_ax,
        "cylinder.hoop_stress": hoop,
        "cylinder.radial_stress": -pressure,
        "cylinder.barlow_stress": barlow_stress(pressure, outside_diameter, bore),
        "cylinder.bending_moment": p_ax * initial_deflection,
        "cylinder.bending_stress": sb,
        "cylinder.combined_stress": total,
        "cylinder.safety_factor": yield_strength / total,
        "cylinder.von_mises_stress": vm,
        "cylinder.safety_factor_von_mises": yield_strength / vm,
    }


# ---------------------------------------------------------------------------
# Piston rod as a column (seed 000 §2.2.2 "Critical load of piston rod")
# ---------------------------------------------------------------------------


def tube_area(outside_diameter, inside_diameter):
    """Cross-section of a circular tube, A = pi (D_o^2 - D_i^2) / 4."""
    return math.pi * (outside_diameter**2 - inside_diameter**2) / 4.0


def tube_moment_of_inertia(outside_diameter, inside_diameter):
    """Second moment of area of a circular tube, I = pi (D_o^4 - D_i^4) / 64."""
    return math.pi * (outside_diameter**4 - inside_diameter**4) / 64.0


def tube_radius_of_gyration(outside_diameter, inside_diameter):
    """Radius of gyration of a circular tube, r = sqrt(I/A) = sqrt(D_o^2 + D_i^2) / 4.

    Seed 000 §2.2.2 note 3: 2.5 in OD x 0.78 in ID gives r = 0.655 in.
    """
    return math.sqrt(outside_diameter**2 + inside_diameter**2) / 4.0


def transition_slenderness(modulus, yield_strength, end_condition_constant=1.0):
    """Slenderness (L/r) at which the Euler and J.B. Johnson critical loads meet:
    (L/r)_1 = sqrt(2 pi^2 C E / S_y).  There both give sigma_cr = S_y / 2.

    Source: seed 000 §2.2.2 eq. 2.3 (equating eqs. 2.1 and 2.2); Shigley eq. 4-45.
    """
    return math.sqrt(2.0 * math.pi**2 * end_condition_constant * modulus / yield_strength)


def euler_critical_stress(slenderness, modulus, end_condition_constant=1.0):
    """Euler critical stress of a long column, sigma_cr = C pi^2 E / (L/r)^2.

    Source: seed 000 §2.2.2 eq. 2.1 / 2.4.  ``slenderness`` may be an array
    (the seed's Fig. 2.4 curve).  Valid for L/r above the transition slenderness.
    """
    sl = np.asarray(slenderness, dtype=float)
    return end_condition_constant * math.pi**2 * modulus / sl**2


def johnson_critical_stress(slenderness, modulus, yield_strength, end_condition_constant=1.0):
    """J.B. Johnson (parabolic) critical stress of an intermediate column,
    sigma_cr = S_y [1 - S_y (L/r)^2 / (4 C pi^2 E)].

    Source: seed 000 §2.2.2 eq. 2.2; Shigley eq. 4-48.  Valid for L/r below the
    transition slenderness.  Vectorises over ``slenderness``.
    """
    sl = np.asarray(slenderness, dtype=float)
    return yield_strength * (1.0 - yield_strength * sl**2 / (4.0 * end_condition_constant * math.pi**2 * modulus))


def column_critical_stress(slenderness, modulus, yield_strength, end_condition_constant=1.0):
    """Critical stress, Euler above the transition slenderness and Johnson at
    or below it (seed 000 §2.2.2: Euler when (L/r) > (L/r)_1).  Vectorises;
    this is the seed's Fig. 2.4 curve with the Johnson parabola below the
    tangency point."""
    sl = np.asarray(slenderness, dtype=float)
    s1 = transition_slenderness(modulus, yield_strength, end_condition_constant)
    return np.where(sl > s1, euler_critical_stress(sl, modulus, end_condition_constant),
                    johnson_critical_stress(sl, modulus, yield_strength, end_condition_constant))


def equivalent_column_stress(load, critical_load, yield_strength):
    """The seed's "equivalent column stress": a fictitious stress that is to
    S_y what the load is to the critical load, S_eq = S_y F / F_cr.

    Source: seed 000 §2.2.2 eq. 2.5 (written there for Euler columns as
    S_eq = (F/A) S_y (L/r)^2 / (C pi^2 E), which is the same thing).
    """
    return yield_strength * load / critical_load


def secant_critical_stress(eccentricity, outer_fibre, radius_of_gyration, effective_length, modulus, yield_strength):
    """Average stress P/A at which an eccentrically loaded pinned column first
    yields, from the secant formula
    S_y = (P/A) [1 + (e c / r^2) sec((L_e / (2 r)) sqrt(P / (A E)))].

    Source: seed 000 §2.2.3 (eccentricity 0.030 in reduces the critical
    stress to "approximately 22,000 psi"); Shigley eq. 4-51.  With e = 0
    it returns min(S_y, Euler stress).  Solved with Brent's method.
    """
    s_euler = math.pi**2 * modulus / (effective_length / radius_of_gyration) ** 2
    top = min(yield_strength, s_euler)
    k = eccentricity * outer_fibre / radius_of_gyration**2
    if k <= 0.0:
        return top

    def f(s):
        arg = 0.5 * effective_length / radius_of_gyration * math.sqrt(s / modulus)
        return s * (1.0 + k / math.cos(arg)) - yield_strength

    hi = top * (1.0 - 1e-12)
    if f(hi) < 0.0:  # cannot happen (sec -> inf at Euler; s -> S_y with sec >= 1)
        return hi
    from scipy.optimize import brentq  # lazily: keeps the CLI start light

    return brentq(f, 0.0, hi, xtol=1e-9 * top, rtol=1e-12)


@calc(
    "rod_buckling",
    title="Piston-rod critical load (Euler / J.B. Johnson), equivalent stress and safety factors",
    source=f"{_SEED} §2.2.2 'Critical load of piston rod', eqs. 2.1-2.5; §2.2.3",
    params=[
        Q("rod_outside_diameter", "m", doc="rod outside diameter D_ro"),
        Q("length", "m", doc="rod (column) length L, fully extended"),
        Q("modulus", "Pa", doc="Young's modulus E"),
        Q("yield_strength", "Pa", doc="rod yield strength S_y (stands in for the proportional limit)"),
        Q("load", "N", doc="maximum applied compressive load F"),
        Q("rod_inside_diameter", "m", default=0.0, doc="rod bore D_ri (0 for a solid rod)"),
        N("end_condition_constant", default=1.0, doc="end-condition constant C (1: both ends pinned)"),
        Q("initial_deflection", "m", default=0.0,
          doc="initial deflection / load eccentricity e for the rod-section and secant checks"),
        N("required_safety_factor", default=4.0,
          doc="safety factor for rod.allowable_load (seed 000 Table 2.1: 4:1 minimum)"),
    ],
    outputs=[
        O("rod.area", "m**2"),
        O("rod.moment_of_inertia", "m**4", us="in**4"),
        O("rod.section_modulus", "m**3"),
        O("rod.radius_of_gyration", "m"),
        O("rod.slenderness", "", doc="L / r"),
        O("rod.transition_slenderness", "", doc="sqrt(2 pi^2 C E / S_y)"),
        O("rod.method", "text", doc="'euler' or 'johnson'"),
        O("rod.critical_stress", "Pa"),
        O("rod.critical_load", "N"),
        O("rod.equivalent_stress", "Pa", doc="S_y F / F_cr"),
        O("rod.safety_factor_load", "", doc="F_cr / F"),
        O("rod.safety_factor_stress", "", doc="sigma_cr / S_eq (seed definition)"),
        O("rod.allowable_load", "N", doc="largest F meeting required_safety_factor on both seed factors"),
        O("rod.direct_stress", "Pa", doc="F / A"),
        O("rod.bending_stress", "Pa", doc="F e / Z"),
        O("rod.combined_stress", "Pa", doc="F/A + F e / Z"),
        O("rod.safety_factor_yield", "", doc="S_y / combined_stress"),
        O("rod.critical_stress_eccentric", "Pa", doc="secant formula with e = initial_deflection"),
    ],
)
def rod_buckling(rod_outside_diameter, length, modulus, yield_strength, load, rod_inside_diameter,
                 end_condition_constant, initial_deflection, required_safety_factor) -> dict:
    do, di = rod_outside_diameter, rod_inside_diameter
    if not 0.0 <= di < do:
        raise InputError("rod_inside_diameter", di, f"must be in [0, rod_outside_diameter = {do} m)")
    if end_condition_constant <= 0.0:
        raise InputError("end_condition_constant", end_condition_constant, "must be positive")
    if load <= 0.0:
        raise InputError("load", load, "must be a positive compressive load")
    c = end_condition_constant
    a = tube_area(do, di)
    r = tube_radius_of_gyration(do, di)
    z = tube_section_modulus(do, di)
    sl = length / r
    s1 = transition_slenderness(modulus, yield_strength, c)
    method = "euler" if sl > s1 else "johnson"
    if method == "euler":
        s_cr = float(euler_critical_stress(sl, modulus, c))
    else:
        s_cr = float(johnson_critical_stress(sl, modulus, yield_strength, c))
    if s_cr <= 0.0:
        raise CalculationError(f"rod_buckling: non-positive critical stress {s_cr} Pa")
    f_cr = s_cr * a
    s_eq = equivalent_column_stress(load, f_cr, yield_strength)
    sf = required_safety_factor
    allow = min(f_cr / sf, s_cr * f_cr / (yield_strength * sf))
    direct = load / a
    bend = load * initial_deflection / z
    return {
        "rod.area": a,
        "rod.moment_of_inertia": tube_moment_of_inertia(do, di),
        "rod.section_modulus": z,
        "rod.radius_of_gyration": r,
        "rod.slenderness": sl,
        "rod.transition_slenderness": s1,
        "rod.method": method,
        "rod.critical_stress": s_cr,
        "rod.critical_load": f_cr,
        "rod.equivalent_stress": s_eq,
        "rod.safety_factor_load": f_cr / load,
        "rod.safety_factor_stress": s_cr / s_eq,
        "rod.allowable_load": allow,
        "rod.direct_stress": direct,
        "rod.bending_stress": bend,
        "rod.combined_stress": direct + bend,
        "rod.safety_factor_yield": yield_strength / (direct + bend),
        "rod.critical_stress_eccentric": secant_critical_stress(
            initial_deflection, 0.5 * do, r, length / math.sqrt(c), modulus, yield_strength),
    }


# ---------------------------------------------------------------------------
# Piston-rod thread (seed 000 §2.2.2 "Piston rod thread stress")
# ---------------------------------------------------------------------------


def thread_root_bending_stress(load, thread_height, threads_loaded, mean_radius, pitch):
    """Bending stress at the root of the loaded threads,
    S_b = 3 F h / (2 pi r_m n p^2).

    Source: seed 000 §2.2.2 eq. 2.6.  Derivation: each of the n threads is a
    cantilever of length h, width 2 pi r_m and root thickness p, loaded by F/n
    at mid-height: M = (F/n)(h/2), Z = 2 pi r_m p^2 / 6.  Assumes the load is
    shared equally by the n threads.
    """
    return 3.0 * load * thread_height / (2.0 * math.pi * mean_radius * threads_loaded * pitch**2)


def thread_mean_shear_stress(load, threads_loaded, mean_radius, pitch):
    """Mean transverse shear stress at the thread root, tau = F / (2 pi r_m n p).

    Source: seed 000 §2.2.2 eq. 2.7 (shear area 2 pi r_m p per thread).
    """
    return load / (2.0 * math.pi * mean_radius * threads_loaded * pitch)


def fallout_tension_load(pressure, rod_end_area):
    """Tension on the rod thread when full system pressure acts on the rod-end
    annulus (motion-system fall-out), F = p A_rod_end (seed 000 §2.2.2)."""
    return pressure * rod_end_area


_THREAD_PARAMS = [
    Q("load", "N", doc="compressive rod load carried by the thread F"),
    Q("thread_pitch", "m", doc="thread pitch p"),
    Q("thread_height", "m", doc="thread height h"),
    I("threads_loaded", doc="number of threads carrying the load n"),
    Q("mean_radius", "m", doc="mean thread radius r_m"),
    Q("fallout_pressure", "Pa", doc="system pressure on the rod-end annulus at fall-out"),
    Q("rod_end_area", "m**2", doc="rod-end (annulus) piston area"),
]

_THREAD_OUTPUTS = [
    O("thread.bending_stress", "Pa", doc="under `load`"),
    O("thread.shear_stress", "Pa", doc="under `load`"),
    O("thread.fallout_tension_load", "N", doc="fallout_pressure x rod_end_area"),
    O("thread.fallout_bending_stress", "Pa"),
    O("thread.fallout_shear_stress", "Pa"),
    O("thread.max_bending_stress", "Pa", doc="larger of the two load cases"),
    O("thread.max_shear_stress", "Pa"),
    O("thread.equivalent_stress", "Pa", doc="sqrt(sigma_b^2 + 3 tau^2) of the larger case (conservative)"),
]


def _thread(load, thread_pitch, thread_height, threads_loaded, mean_radius, fallout_pressure, rod_end_area) -> dict:
    if threads_loaded < 1:
        raise InputError("threads_loaded", threads_loaded, "must be at least 1")
    f_fall = fallout_tension_load(fallout_pressure, rod_end_area)
    sb = thread_root_bending_stress(load, thread_height, threads_loaded, mean_radius, thread_pitch)
    tau = thread_mean_shear_stress(load, threads_loaded, mean_radius, thread_pitch)
    sbf = thread_root_bending_stress(f_fall, thread_height, threads_loaded, mean_radius, thread_pitch)
    tauf = thread_mean_shear_stress(f_fall, threads_loaded, mean_radius, thread_pitch)
    sbm, taum = max(abs(sb), abs(sbf)), max(abs(tau), abs(tauf))
    return {
        "thread.bending_stress": sb,
        "thread.shear_stress": tau,
        "thread.fallout_tension_load": f_fall,
        "thread.fallout_bending_stress": sbf,
        "thread.fallout_shear_stress": tauf,
        "thread.max_bending_stress": sbm,
        "thread.max_shear_stress": taum,
        "thread.equivalent_stress": math.sqrt(sbm**2 + 3.0 * taum**2),
    }


@calc(
    "rod_thread",
    title="Piston-rod thread bending and shear; fall-out tension load",
    source=f"{_SEED} §2.2.2 'Piston rod thread stress', eqs. 2.6-2.7",
    params=_THREAD_PARAMS,
    outputs=_THREAD_OUTPUTS,
)
def rod_thread(**kw) -> dict:
    return _thread(**kw)


@calc(
    "rod_thread_strength",
    title="Piston-rod thread stresses with the safety factor against yield",
    source=f"{_SEED} §2.2.2 eqs. 2.6-2.7; distortion-energy combination",
    params=[*_THREAD_PARAMS, Q("yield_strength", "Pa", doc="rod (thread) material yield strength S_y")],
    outputs=[*_THREAD_OUTPUTS, O("thread.safety_factor", "", doc="S_y / equivalent_stress")],
)
def rod_thread_strength(yield_strength, **kw) -> dict:
    out = _thread(**kw)
    out["thread.safety_factor"] = yield_strength / out["thread.equivalent_stress"]
    return out
