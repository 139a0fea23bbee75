"""Evaluate one study point: vary the base design, validate it, compute the outputs.

Every output comes from the existing layers (one physics): calc quantities from
``hydroservo.analysis.analyse``, simulation metrics from
``hydroservo.simulation.scenarios.simulate``, linear results from
``hydroservo.linear`` (bandwidths and margins of the closed loop at mid-stroke,
the valve-closed natural-frequency curve over the stroke).
"""

from __future__ import annotations

import copy
import math
import os
import time
from typing import Any

from hydroservo.errors import HydroservoError

# what a worker needs; small (the raw design dict is a few kB)
Payload = dict  # {"design_raw", "design_dir", "parameters": [(field, unit, integer)], "outputs", "scenarios"}


def payload(study) -> Payload:
    from pathlib import Path

    return {"design_raw": study.design_raw, "design_dir": str(Path(study.design_path).parent),
            "parameters": [(p.field, p.unit, p.integer) for p in study.parameters],
            "outputs": list(study.outputs), "scenarios": study.scenarios}


def _design_value(unit: str, integer: bool, si: float) -> Any:
    if integer:
        return int(round(si))
    return float(si) if unit == "" else f"{float(si)!r} {unit}"


def _scalar(name: str, v: Any) -> float | None:
    if v is None:
        return None
    if isinstance(v, bool):
        return float(v)
    if isinstance(v, (int, float)):
        return float(v)
    try:
        return float(v)
    except (TypeError, ValueError):
        raise HydroservoError(f"output {name} is not a scalar ({type(v).__name__})") from None


#: output groups whose section needs neither the derived state nor the other sections: a study
#: asking only for these runs that section alone (the misalignment Monte Carlo evaluates
#: thousands of points; the full analysis takes ~0.25 s a point, the section ~0.1 ms).
_STANDALONE_GROUPS = {"misalignment": "misalignment_sections"}


def _calc_quantities(design, names: list[str]) -> dict:
    """The analysis quantities that ``names`` need: one standalone section when every name
    belongs to it (the same calc and mapping as ``analyse``), else the full analysis."""
    groups = {n.split(".", 1)[0] for n in names}
    if len(groups) == 1 and next(iter(groups)) in _STANDALONE_GROUPS:
        from hydroservo.analysis import design_calc

        sections = getattr(design_calc, _STANDALONE_GROUPS[next(iter(groups))])(design, None)
        return {it.name: it for sec in sections for it in sec.items}
    from hydroservo.analysis import analyse

    return analyse(design).quantities


def compute_outputs(design, outputs: list[str], scenarios: dict[str, dict]) -> dict[str, float | None]:
    """The named outputs of a validated design (SI floats; None where the model gives none)."""
    res: dict[str, float | None] = {}
    calc_names = [n for n in outputs if not n.startswith(("sim.", "linear."))]
    if calc_names:
        q = _calc_quantities(design, calc_names)
        for n in calc_names:
            if n not in q:
                raise HydroservoError(f"calc quantity {n} is not computed for this design")
            res[n] = _scalar(n, q[n].value)
    sims: dict[str, Any] = {}
    for n in outputs:
        if n.startswith("sim."):
            _, scen, metric = n.split(".")
            if scen not in sims:
                from hydroservo.simulation.scenarios import simulate

                sims[scen] = simulate(design, scen, scenarios.get(scen) or {}).metrics
            if metric not in sims[scen]:
                raise HydroservoError(f"scenario {scen} has no metric '{metric}' (metrics: {', '.join(sims[scen])})")
            res[n] = _scalar(n, sims[scen][metric])
    lin = [n for n in outputs if n.startswith("linear.")]
    if lin:
        want = {n.split(".", 1)[1] for n in lin}
        vals: dict[str, Any] = {}
        if want & {"bandwidth_3db", "bandwidth_90deg"}:
            from hydroservo.linear import linearize
            from hydroservo.linear.linearize import bandwidths

            vals.update(bandwidths(linearize(design, None, valve="open", loop="closed")))
        if want & {"gain_margin_db", "phase_margin_deg"}:
            from hydroservo.linear.linearize import margins

            vals.update(margins(design, None))
        if want & {"min_natural_frequency", "min_natural_frequency_position"}:
            from hydroservo.linear.natural_frequency import natural_frequency_curve

            c = natural_frequency_curve(design)
            vals["min_natural_frequency"] = c["minimum_frequency"]
            vals["min_natural_frequency_position"] = c["minimum_position"]
        for n in lin:
            res[n] = _scalar(n, vals.get(n.split(".", 1)[1]))
    for n, v in res.items():
        if v is not None and not math.isfinite(v):
            res[n] = None
    return res


def evaluate_point(pl: Payload, point: dict[str, float], pid: str) -> dict:
    """One result row: inputs, outputs, status ('ok' or 'error') and the error message.

    A point that fails (invalid geometry, a solver failure, any exception) is
    returned with its error instead of raising, so one bad point never stops a study."""
    from hydroservo.design.loader import parse_design
    from hydroservo.studies.spec import set_field

    t0 = time.perf_counter()
    row: dict[str, Any] = {"point_id": pid, **{f: float(point[f]) for f, _, _ in pl["parameters"]}}
    row.update({n: None for n in pl["outputs"]})
    try:
        raw = copy.deepcopy(pl["design_raw"])
        for f, unit, integer in pl["parameters"]:
            set_field(raw, f, _design_value(unit, integer, point[f]))
        design = parse_design(raw, "<study point>", pl["design_dir"])
        row.update(compute_outputs(design, pl["outputs"], pl["scenarios"]))
        row["status"], row["error"] = "ok", None
    except HydroservoError as exc:
        row["status"], row["error"] = "error", str(exc)
    except Exception as exc:  # noqa: BLE001 - a failing point is data, not a crash
        row["status"], row["error"] = "error", f"{type(exc).__name__}: {exc}"
    row["wall_time"] = time.perf_counter() - t0
    row["worker_pid"] = os.getpid()
    return row
