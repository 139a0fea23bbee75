"""The actuator's structural limits from the foundation calculations (seed 000 §2.2), in
one place for every check that compares a simulated load or pressure with what the
structure allows: the platform's fault scenarios and the channel's end-stop contacts."""

from __future__ import annotations

import copy

#: limits of the designs seen last, by their content: a `calc --check` or a report judges two
#: simulated runaways and the requirements on one design, each needing the same limits
#: (~0.4 s each: the stepped-column eigenproblem)
_CACHE: dict[str, dict[str, dict]] = {}
_CACHE_SIZE = 8


def structural_limits(design, derived=None) -> dict[str, dict]:
    """:func:`compute_structural_limits`, remembered for the last few designs (a copy each call)."""
    key = design.model_dump_json()
    if key not in _CACHE:
        if len(_CACHE) >= _CACHE_SIZE:
            _CACHE.pop(next(iter(_CACHE)))
        _CACHE[key] = compute_structural_limits(design, derived)
    return copy.deepcopy(_CACHE[key])


def compute_structural_limits(design, derived=None) -> dict[str, dict]:
    """The actuator's structural limits from the foundation calculations (seed 000 §2.2),
    each ``{"value", "unit", "label", "source"}`` (``derived``: the design's
    :class:`~hydroservo.analysis.derived.Derived` where the caller holds it, else derived here):

    * ``rod_allowable_load``: ``rod.allowable_load`` of the ``rod_buckling`` calc, the
      largest compressive rod load meeting the required safety factor (Table 2.1: 4:1) on
      both of the seed's buckling factors (Euler / Johnson, eqs. 2.1-2.3);
    * ``column_allowable_load``: ``column.critical_load`` of the ``stepped_column`` calc
      (tube + rod between the pins, fully extended) over the required safety factor;
    * ``rod_tensile_allowable_load``: the rod section's direct stress at yield over the
      required factor, ``rod.area`` S_y / n (§2.2.2: the leg in tension, e.g. on its extend stop);
    * ``cylinder_allowable_pressure``: the design pressure times the cylinder body's safety
      factor over the required one (``cylinder_body``: every stress there is proportional to
      the pressure, so this is the pressure at which the body just meets the factor);
    * ``tie_rod_separation_pressure``: the pressure that opens the tie-rod joint
      (``tie_rods.separation_pressure``, §2.2.1), where the design has tie rods.
    """
    from hydroservo.analysis.derived import derive
    from hydroservo.analysis.design_calc import beam_sections, structure_sections

    x = derived if derived is not None else derive(design)
    q = {}
    for sec in structure_sections(design, x) + beam_sections(design, x):
        for it in sec.items:
            q[it.name] = it.value
    n_req = design.requirements.min_safety_factor or 1.0
    out = {}
    if "rod.allowable_load" in q:
        out["rod_allowable_load"] = {"value": float(q["rod.allowable_load"]), "unit": "N",
                                     "label": f"rod buckling, allowable load at safety factor {n_req:g}",
                                     "source": "seed 000 §2.2.2 eqs. 2.1-2.3 (calc rod_buckling)"}
    if "rod.area" in q:
        out["rod_tensile_allowable_load"] = {"value": float(q["rod.area"]) * design.materials.rod.yield_strength / n_req,
                                             "unit": "N", "label": f"rod section tension at yield / {n_req:g}",
                                             "source": "seed 000 §2.2.2 (rod section of calc rod_buckling)"}
    if "column.critical_load" in q:
        out["column_allowable_load"] = {"value": float(q["column.critical_load"]) / n_req, "unit": "N",
                                        "label": f"stepped-column critical load / {n_req:g}",
                                        "source": "seed 000 §2.2.2 (calc stepped_column, fully extended)"}
    if "cylinder.safety_factor" in q:
        out["cylinder_allowable_pressure"] = {
            "value": float(x.design_pressure * q["cylinder.safety_factor"] / n_req), "unit": "Pa",
            "label": f"cylinder body at safety factor {n_req:g}", "source": "seed 000 §2.2.1 (calc cylinder_body)"}
    if "tie_rods.separation_pressure" in q:
        out["tie_rod_separation_pressure"] = {"value": float(q["tie_rods.separation_pressure"]), "unit": "Pa",
                                              "label": "tie-rod joint separation pressure",
                                              "source": "seed 000 §2.2.1 (calc tie_rods)"}
    return out
