"""Requirements only a simulation can judge, added to the closed-form analysis.

Seed 000 §4.0: "The cushion must be capable of safely absorbing the full impact of any
servojack reaching the end of its stroke at maximum velocity, driven by full system pressure."
For each end with a cushion profile the ``cushion-drop`` scenario runs that runaway (valve
hard-over into the cushion, full supply, the design's entry velocity, gravity as installed) and
its end-of-stroke results (:mod:`hydroservo.simulation.end_stops`) become requirements:

* ``cushion_runaway:<end>:rod_load`` -- the peak rod load (compression for the cap end, tension
  for the rod end) within the rod's allowable (buckling at the required safety factor, seed 000
  §2.2.2; tensile at yield over that factor);
* ``cushion_runaway:<end>:chamber_pressure`` -- the peak trapped pressure within the cylinder
  body's allowable pressure (§2.2.1).

A failed check, or a runaway that reaches the stop, comes with a warning that gives the impact
speed and force, and what the spear leaves open where its grooves end: the terminal velocity
of that area under the runaway's drive (:func:`hydroservo.calcs.cushions.fixed_orifice_terminal_velocity`,
§4.2 end), the quantity a smaller final area, a longer stop region or an end-of-stroke limit
switch that cuts the valve (§4.0) would bring down.
"""

from __future__ import annotations

from hydroservo.analysis.derived import Derived
from hydroservo.analysis.result import Analysis, RequirementCheck
from hydroservo.design.schema import Design
from hydroservo.units import format_quantity


def cushion_runaway(design: Design, end: str, derived: Derived | None = None):
    """The seed's cushion runaway into ``end``: the simulation result of ``cushion-drop`` with
    ``drive = hardover`` (None when the end has no cushion profile).  ``derived``: the design's
    areas, mass and fluid state where the caller holds them."""
    from hydroservo.simulation.scenarios import simulate

    if getattr(design.cushions, end) is None:
        return None
    return simulate(design, "cushion-drop", {"end": end, "drive": "hardover", "orientation": _orientation(design)},
                    derived=derived)


def _orientation(design: Design) -> str:
    return "vertical" if design.load.orientation == "vertical" else "horizontal"


def add_cushion_requirements(design: Design, analysis: Analysis) -> dict:
    """Append the cushion-runaway checks (and a warning per failure) to ``analysis`` (the design's,
    whose ``derived`` the runs take); returns the runaway metrics per end (for the report)."""
    from hydroservo.analysis.limits import structural_limits
    from hydroservo.simulation.channel import Channel
    from hydroservo.simulation.run import SimulationError

    results = {}
    lim = None
    x = analysis.derived
    ch = Channel.from_design(design, x)
    for end in ("cap", "rod"):
        if getattr(design.cushions, end) is None or ch.get(f"n_seg_{end}") == 0:
            continue
        try:
            r = cushion_runaway(design, end, x)
        except SimulationError as exc:
            analysis.warnings.append(f"{end}-end cushion runaway simulation failed: {exc}")
            continue
        m = r.metrics
        results[end] = dict(m)
        lim = lim or structural_limits(design, x)
        label = f"runaway into the {end}-end cushion (simulated, seed 000 §4.0)"
        key, load, kind = (("rod_allowable_load", m["peak_rod_compression"], "compression") if end == "cap"
                           else ("rod_tensile_allowable_load", m["peak_rod_tension"], "tension"))
        checks = []
        if key in lim:
            checks.append(RequirementCheck(f"cushion_runaway:{end}:rod_load", f"{label}: peak rod {kind}", load,
                                           lim[key]["value"], "<=", "N"))
        if "cylinder_allowable_pressure" in lim:
            checks.append(RequirementCheck(f"cushion_runaway:{end}:chamber_pressure", f"{label}: peak chamber pressure",
                                           m["peak_chamber_pressure"], lim["cylinder_allowable_pressure"]["value"], "<=",
                                           "Pa"))
        analysis.requirements.extend(checks)
        analysis.warnings.extend(c.failure_text for c in checks if not c.passed)
        if any(not c.passed for c in checks) or m["stop_contacts"]:
            analysis.warnings.append(_explain(design, end, r, m))
    return results


def _explain(design: Design, end: str, r, m: dict) -> str:
    """Why a runaway reaches the stop: its impact, and what the spear's grooves leave open where
    they end (point D) under the runaway's drive -- the terminal velocity of that area
    (:func:`hydroservo.calcs.cushions.fixed_orifice_terminal_velocity`, seed 000 §4.2 end)."""
    from hydroservo.analysis.design_calc import cushion_orifice_area
    from hydroservo.calcs.cushions import fixed_orifice_terminal_velocity

    ch = r.channel
    cu = getattr(design.cushions, end)
    msg = f"{end}-end cushion runaway (hard-over, full supply): "
    if m["stop_contacts"]:
        msg += (f"reaches the hard stop at {format_quantity(m['impact_velocity'], 'm/s')} with a peak stop force of "
                f"{format_quantity(m['peak_stop_force'], 'N')}")
    else:
        msg += "stops before the hard stop"
    profile_end = (sum(sg.length for sg in cu.segments) if cu.segments
                   else (cu.orifice_table_travel[-1] if cu.orifice_table_travel else cu.length))
    area = cushion_orifice_area(cu, [profile_end])
    if ch is None or area is None:
        return msg
    # the drive held against the stop: supply on the driving side and the load's own push, the
    # return pressure on the rest of the trapped side
    ps, pr = design.supply.pressure, design.supply.return_pressure
    a1, a2, ae = ch.get("area_cap"), ch.get("area_rod"), ch.get(f"area_{end}_cushion")
    weight = ch.get("mass") * ch.get("gravity_axial")
    drive = ps * a2 + weight - pr * (a1 - ae) if end == "cap" else ps * a1 - weight - pr * (a2 - ae)
    v_t = fixed_orifice_terminal_velocity(drive, ae, area[0], cu.discharge_coefficient, ch.get("density"), pr)
    return msg + (f"; where the grooves end the spear leaves {format_quantity(area[0], 'm**2')} open, through which the "
                  f"drive of {format_quantity(drive, 'N')} pushes the piston at {format_quantity(v_t, 'm/s')}: a "
                  f"smaller area there, a longer stop region, or an end-of-stroke limit switch that cuts the valve "
                  f"(seed 000 §4.0) lowers the impact")


__all__ = ["cushion_runaway", "add_cushion_requirements"]
