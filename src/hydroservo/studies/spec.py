"""Study files: a base design, varied parameters, outputs, constraints, objective.

A study file (TOML) names a base design file and the fields to vary.  Fields are
dotted paths into the design file (``cylinder.bore``, ``bearings.piston.clearance``)
and every value is a quantity string in any unit of the field's dimension.

Sampling: ``grid`` (Cartesian product of each parameter's ``values`` or
``min``/``max``/``count``), ``random`` (independent draws) and ``lhs`` (Latin
hypercube, scipy.stats.qmc).  A parameter is either a range (``min``/``max``,
drawn uniformly) or a tolerance around a nominal value: ``distribution =
"normal"`` with ``tolerance`` = 3 sigma (the +/-3 sigma convention of seed 000
§3.3, where the probable worst case is stated "in terms of 3-sigma values"), or
``distribution = "uniform"`` over nominal +/- tolerance.

Errors name the field, the value and what was expected (InputError /
DesignFileError, CLI exit 2).
"""

from __future__ import annotations

import hashlib
import json
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from hydroservo import units
from hydroservo.design.loader import parse_design
from hydroservo.design.quantity import unit_of
from hydroservo.design.schema import Design
from hydroservo.errors import InputError, did_you_mean

METHODS = ("grid", "random", "lhs")
LINEAR_OUTPUTS = {
    "linear.bandwidth_3db": "Hz", "linear.bandwidth_90deg": "Hz",
    "linear.gain_margin_db": "", "linear.phase_margin_deg": "",
    "linear.min_natural_frequency": "Hz", "linear.min_natural_frequency_position": "m",
}


def _field_info(path: str):
    """Walk the Design schema along ``path``; return (pydantic FieldInfo, annotation)."""
    from pydantic import BaseModel

    from hydroservo.design.loader import _unwrap_model

    import typing

    model: Any = Design
    info = None
    mapping = False
    parts = path.split(".")
    for i, part in enumerate(parts):
        if part.isdigit() or mapping:  # a list index or a key of a table of tables (bearings.piston)
            mapping = False
            continue
        if model is None or not (isinstance(model, type) and issubclass(model, BaseModel)):
            raise InputError("parameter", path, f"is not a design-file field ('{'.'.join(parts[:i])}' has no sub-fields)")
        fields = model.model_fields
        if part not in fields:
            hint = did_you_mean(part, fields, listing="expected one of")
            raise InputError("parameter", path, f"is not a design-file field ('{part}' unknown{hint})")
        info = fields[part]
        model = _unwrap_model(info.annotation)
        ann = info.annotation
        args = [ann] + list(typing.get_args(ann))
        mapping = any(typing.get_origin(a) is dict for a in args)
    if model is not None and info is not None and unit_of(info) is None:
        raise InputError("parameter", path, "is a table of the design file, not a single value")
    return info


@dataclass
class Parameter:
    """One varied design-file field; values held in SI (``unit``)."""

    field: str
    unit: str  # SI unit of the field; "" dimensionless
    integer: bool = False
    values: list[float] | None = None  # explicit grid values
    low: float | None = None
    high: float | None = None
    count: int | None = None
    distribution: str | None = None  # "normal" | "uniform" (tolerance around nominal)
    nominal: float | None = None
    tolerance: float | None = None

    def grid(self) -> list[float]:
        if self.values is not None:
            return list(self.values)
        if self.low is not None and self.count:
            return list(np.linspace(self.low, self.high, self.count))
        raise InputError(f"parameters.{self.field}", "<no values>",
                         "needs 'values' or 'min', 'max' and 'count' for a grid study")

    def ppf(self, u: np.ndarray) -> np.ndarray:
        """Map uniform [0, 1) samples to this parameter's distribution (inverse CDF)."""
        if self.distribution == "normal":
            from scipy.stats import norm

            return norm.ppf(u, loc=self.nominal, scale=self.tolerance / 3.0)
        if self.distribution == "uniform":
            return self.nominal - self.tolerance + 2.0 * self.tolerance * u
        if self.low is not None:
            return self.low + (self.high - self.low) * u
        if self.values is not None:
            idx = np.minimum((u * len(self.values)).astype(int), len(self.values) - 1)
            return np.asarray(self.values)[idx]
        raise InputError(f"parameters.{self.field}", "<no range>", "needs 'min'/'max', 'values' or a distribution")


@dataclass
class Constraint:
    output: str
    min: float | None = None
    max: float | None = None

    def violation(self, value: float | None) -> float:
        """Relative amount by which ``value`` misses the limit (0 when satisfied)."""
        if value is None or not math.isfinite(value):
            return 1.0
        v = 0.0
        if self.min is not None and value < self.min:
            v += (self.min - value) / max(abs(self.min), 1e-300)
        if self.max is not None and value > self.max:
            v += (value - self.max) / max(abs(self.max), 1e-300)
        return v


@dataclass
class Study:
    name: str
    path: str
    design_path: str
    design_raw: dict
    method: str
    parameters: list[Parameter]
    outputs: list[str]
    output_units: dict[str, str]
    samples: int = 0
    seed: int = 0
    scenarios: dict[str, dict] = field(default_factory=dict)  # scenario -> quantity-string params
    constraints: list[Constraint] = field(default_factory=list)
    objective: str | None = None
    sense: str = "maximize"
    optimize: dict = field(default_factory=dict)

    def points(self) -> list[dict[str, float]]:
        """The study's points (SI values by field), deterministic for a given seed."""
        if self.method == "grid":
            import itertools

            axes = [p.grid() for p in self.parameters]
            pts = [dict(zip((p.field for p in self.parameters), combo)) for combo in itertools.product(*axes)]
        else:
            n, d = self.samples, len(self.parameters)
            if self.method == "lhs":
                from scipy.stats import qmc

                u = qmc.LatinHypercube(d=d, seed=self.seed).random(n)
            else:
                u = np.random.default_rng(self.seed).random((n, d))
            cols = [p.ppf(u[:, j]) for j, p in enumerate(self.parameters)]
            pts = [{p.field: float(cols[j][i]) for j, p in enumerate(self.parameters)} for i in range(n)]
        for pt in pts:
            for p in self.parameters:
                if p.integer:
                    pt[p.field] = float(round(pt[p.field]))
        seen, out = set(), []
        for pt in pts:
            pid = point_id(pt)
            if pid not in seen:
                seen.add(pid)
                out.append(pt)
        return out

    def metadata(self) -> dict:
        return {"name": self.name, "study": self.path, "design": self.design_path, "method": self.method,
                "inputs": {p.field: p.unit for p in self.parameters}, "outputs": self.output_units,
                "objective": self.objective, "sense": self.sense,
                "constraints": [{"output": c.output, "min": c.min, "max": c.max} for c in self.constraints]}


def point_id(point: dict[str, float]) -> str:
    """Stable id of a point: a hash of its inputs (field names and exact SI values)."""
    text = json.dumps({k: float(v).hex() for k, v in sorted(point.items())}, sort_keys=True)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def set_field(raw: dict, path: str, value: Any) -> None:
    """Set a dotted ``path`` in a design dictionary (creating tables as needed)."""
    cur: Any = raw
    parts = path.split(".")
    for part in parts[:-1]:
        if isinstance(cur, list):
            cur = cur[int(part)]
        else:
            cur = cur.setdefault(part, {})
    last = parts[-1]
    if isinstance(cur, list):
        cur[int(last)] = value
    else:
        cur[last] = value


def _check_indices(raw: dict, path: str, where: str) -> None:
    """Every list index in ``path`` ('cushions.cap.segments.2.length') must name an entry the base
    design has: an index beyond the list would raise in the middle of the study, at every point."""
    cur: Any = raw
    done: list[str] = []
    for part in path.split("."):
        if isinstance(cur, list):
            if not part.lstrip("-").isdigit() or not 0 <= int(part) < len(cur):
                raise InputError(where, path, f"index {part} is beyond the {len(cur)} entries of {'.'.join(done)} in the "
                                              f"base design (0 .. {len(cur) - 1})")
            cur = cur[int(part)]
        elif isinstance(cur, dict):
            cur = cur.get(part)
        else:
            return
        done.append(part)


def _get_field(raw: dict, path: str) -> Any:
    cur: Any = raw
    for part in path.split("."):
        try:
            cur = cur[int(part)] if isinstance(cur, list) else cur[part]
        except (KeyError, IndexError, ValueError, TypeError):
            return None
    return cur


def _q(value: Any, unit: str, where: str) -> float:
    return units.parse(value, unit, where)


def _parameter(i: int, tbl: Any, raw_design: dict) -> Parameter:
    where = f"parameters[{i}]"
    if not isinstance(tbl, dict):
        raise InputError(where, tbl, "must be a table with 'field' and values")
    known = {"field", "values", "min", "max", "count", "distribution", "nominal", "tolerance"}
    extra = set(tbl) - known
    if extra:
        raise InputError(f"{where}.{sorted(extra)[0]}", tbl[sorted(extra)[0]], f"is not a known key; expected one of: {', '.join(sorted(known))}")
    path = tbl.get("field")
    if not isinstance(path, str) or not path:
        raise InputError(f"{where}.field", path, "must name a design-file field, e.g. 'cylinder.bore'")
    info = _field_info(path)
    _check_indices(raw_design, path, f"{where}.field")
    meta = unit_of(info)
    ann = getattr(info, "annotation", None)
    integer = meta is None and (ann is int or int in (getattr(ann, "__args__", ()) or ()))
    unit = meta.unit if meta is not None else ""
    if meta is None and not integer and ann not in (float,) and float not in (getattr(ann, "__args__", ()) or ()):
        raise InputError(f"{where}.field", path, "is not a numeric field (only quantities and numbers can be varied)")
    p = Parameter(field=path, unit=unit, integer=integer)
    w = f"parameters.{path}"
    if "values" in tbl:
        vals = tbl["values"]
        if not isinstance(vals, list) or not vals:
            raise InputError(f"{w}.values", vals, "must be a non-empty list of quantities")
        p.values = [_q(v, unit, f"{w}.values[{k}]") for k, v in enumerate(vals)]
    if "min" in tbl or "max" in tbl:
        if "min" not in tbl or "max" not in tbl:
            raise InputError(w, "<incomplete range>", "needs both 'min' and 'max'")
        p.low, p.high = _q(tbl["min"], unit, f"{w}.min"), _q(tbl["max"], unit, f"{w}.max")
        if not p.high > p.low:
            raise InputError(f"{w}.max", tbl["max"], f"must be greater than min ({tbl['min']})")
        if "count" in tbl:
            c = tbl["count"]
            if not isinstance(c, int) or isinstance(c, bool) or c < 1:
                raise InputError(f"{w}.count", c, "must be a whole number >= 1")
            p.count = c
    if "distribution" in tbl:
        dist = tbl["distribution"]
        if dist not in ("normal", "uniform"):
            raise InputError(f"{w}.distribution", dist, "must be 'normal' (tolerance = 3 sigma) or 'uniform' (nominal +/- tolerance)")
        p.distribution = dist
        nom = tbl.get("nominal", _get_field(raw_design, path))
        if nom is None:
            raise InputError(f"{w}.nominal", "<missing>", "is required (the base design does not set this field)")
        p.nominal = _q(nom, unit, f"{w}.nominal")
        if "tolerance" not in tbl:
            raise InputError(f"{w}.tolerance", "<missing>", "is required with a distribution")
        p.tolerance = _q(tbl["tolerance"], unit, f"{w}.tolerance")
        if not p.tolerance > 0:
            raise InputError(f"{w}.tolerance", tbl["tolerance"], "must be greater than zero")
    if p.values is None and p.low is None and p.distribution is None:
        raise InputError(w, "<no values>", "needs 'values', 'min'/'max' (with 'count' for a grid) or 'distribution'")
    return p


def _output_unit(name: str, quantities: dict, scenarios: set[str]) -> str:
    if name in LINEAR_OUTPUTS:
        return LINEAR_OUTPUTS[name]
    if name.startswith("sim."):
        from hydroservo.simulation.scenarios import SCENARIOS

        parts = name.split(".")
        if len(parts) != 3 or parts[1] not in SCENARIOS:
            raise InputError("outputs", name, f"must look like sim.<scenario>.<metric> with a scenario of: {', '.join(SCENARIOS)}")
        scenarios.add(parts[1])
        from hydroservo.simulation.run import METRIC_UNITS

        return METRIC_UNITS.get(parts[2], "")  # SI, as the scenario returns it
    if name.startswith("linear."):
        raise InputError("outputs", name, f"is not a linear result; expected one of: {', '.join(LINEAR_OUTPUTS)}")
    if name not in quantities:
        raise InputError("outputs", name, "is not a calc quantity, 'sim.<scenario>.<metric>' or linear result"
                         + (did_you_mean(name, quantities) or " (see `hydroservo calc DESIGN --json`)"))
    it = quantities[name]
    if it.unit == "text" or not isinstance(it.value, (int, float)):
        raise InputError("outputs", name, "is not a scalar quantity (lists and text cannot be study outputs)")
    return it.unit


def load_study(path: str | Path) -> Study:
    """Read and validate a study file.  Raises DesignFileError / InputError naming the problem."""
    from hydroservo.design.toml_file import read_toml

    p = Path(path)
    data = read_toml(p)
    known = {"study", "parameters", "outputs", "simulation", "constraints", "objective", "optimize"}
    for k in data:
        if k not in known:
            raise InputError(k, data[k] if not isinstance(data[k], dict) else "{...}",
                             f"is not a study-file table{did_you_mean(k, sorted(known))} (expected: {', '.join(sorted(known))})")
    st = data.get("study")
    if not isinstance(st, dict):
        raise InputError("study", "<missing>", "table [study] with 'design' (the base design file) is required")
    dpath = st.get("design")
    if not isinstance(dpath, str):
        raise InputError("study.design", dpath, "must be the path of the base design file (relative to the study file)")
    design_file = (p.parent / dpath).resolve()
    if not design_file.exists():
        raise InputError("study.design", dpath, f"names a file that does not exist ({design_file})")
    raw = read_toml(design_file)
    base = parse_design(raw, str(design_file), str(design_file.parent))
    method = st.get("method", "grid")
    if method not in METHODS:
        raise InputError("study.method", method, f"must be one of: {', '.join(METHODS)}")
    samples = st.get("samples", 0)
    if method != "grid" and (not isinstance(samples, int) or isinstance(samples, bool) or samples < 1):
        raise InputError("study.samples", samples, f"must be a whole number >= 1 for method '{method}'")
    seed = st.get("seed", 0)
    if not isinstance(seed, int) or isinstance(seed, bool) or seed < 0:
        raise InputError("study.seed", seed, "must be a non-negative whole number")
    plist = data.get("parameters")
    if not isinstance(plist, list) or not plist:
        raise InputError("parameters", "<missing>", "at least one [[parameters]] table is required")
    params = [_parameter(i, t, raw) for i, t in enumerate(plist)]
    fields = [q.field for q in params]
    if len(set(fields)) != len(fields):
        dup = next(f for f in fields if fields.count(f) > 1)
        raise InputError("parameters", dup, "is varied twice")
    # base design with every parameter at a representative value must still be a design
    outputs = st.get("outputs", data.get("outputs", []))
    if not isinstance(outputs, list) or not outputs or not all(isinstance(o, str) for o in outputs):
        raise InputError("study.outputs", outputs, "must be a non-empty list of output names")
    from hydroservo.analysis import analyse

    quantities = analyse(base).quantities
    scen: set[str] = set()
    constraints = []
    for i, c in enumerate(data.get("constraints", []) or []):
        if not isinstance(c, dict) or not isinstance(c.get("output"), str) or not ({"min", "max"} & set(c)):
            raise InputError(f"constraints[{i}]", c, "must be a table with 'output' and 'min' and/or 'max'")
        constraints.append(c)
    obj = data.get("objective") or {}
    objective, sense = None, "maximize"
    if obj:
        keys = [k for k in ("maximize", "minimize") if k in obj]
        if len(keys) != 1 or not isinstance(obj[keys[0]], str) or set(obj) - {"maximize", "minimize"}:
            raise InputError("objective", obj, "must hold exactly one of maximize = \"name\" or minimize = \"name\"")
        sense, objective = keys[0], obj[keys[0]]
    names = list(dict.fromkeys(list(outputs) + [c["output"] for c in constraints] + ([objective] if objective else [])))
    out_units = {n: _output_unit(n, quantities, scen) for n in names}
    cons = [Constraint(c["output"], _q(c["min"], out_units[c["output"]], f"constraints[{i}].min") if "min" in c else None,
                       _q(c["max"], out_units[c["output"]], f"constraints[{i}].max") if "max" in c else None)
            for i, c in enumerate(constraints)]
    sims = data.get("simulation", {}) or {}
    if not isinstance(sims, dict):
        raise InputError("simulation", sims, "must be tables [simulation.<scenario>] of scenario parameters")
    for k, v in sims.items():
        if k not in scen:
            raise InputError(f"simulation.{k}", "{...}", f"configures a scenario no output uses (outputs use: {', '.join(sorted(scen)) or 'none'})")
        if not isinstance(v, dict):
            raise InputError(f"simulation.{k}", v, "must be a table of scenario parameters")
        from hydroservo.simulation.scenarios import SCENARIOS

        SCENARIOS[k].convert(v)  # validates names and units now (raises InputError)
    opt = data.get("optimize", {}) or {}
    if opt and objective is None:
        raise InputError("optimize", "{...}", "needs an [objective]")
    return Study(name=st.get("name", p.stem), path=str(p), design_path=str(design_file), design_raw=raw,
                 method=method, parameters=params, outputs=names, output_units=out_units, samples=samples, seed=seed,
                 scenarios={s: dict(sims.get(s, {})) for s in scen}, constraints=cons, objective=objective,
                 sense=sense, optimize=dict(opt))
