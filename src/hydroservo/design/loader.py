"""Load and validate a design file; turn pydantic's errors into messages that
name the field, the value as the user wrote it, and what was expected."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from pydantic import BaseModel, ValidationError

from hydroservo.design.schema import CrossFieldError, Design
from hydroservo.errors import DesignFileError, did_you_mean


def _raw_at(raw: Any, loc: tuple) -> Any:
    cur = raw
    for part in loc:
        try:
            cur = cur[part]
        except (KeyError, IndexError, TypeError):
            return "<missing>"
    return cur


def _show(value: Any) -> str:
    if isinstance(value, str):
        return value if value and not value.strip().lstrip("-").replace(".", "").isdigit() else repr(value)
    if isinstance(value, dict):
        return "{...}"
    return repr(value)


def _model_at(model: type[BaseModel], loc: tuple) -> type[BaseModel] | None:
    cur: Any = model
    for part in loc:
        if isinstance(part, int):
            continue
        if not (isinstance(cur, type) and issubclass(cur, BaseModel)) or part not in cur.model_fields:
            return None
        ann = cur.model_fields[part].annotation
        cur = _unwrap_model(ann)
    return cur if isinstance(cur, type) and issubclass(cur, BaseModel) else None


def _unwrap_model(ann: Any) -> Any:
    if isinstance(ann, type) and issubclass(ann, BaseModel):
        return ann
    for arg in getattr(ann, "__args__", ()) or ():
        found = _unwrap_model(arg)
        if found is not None:
            return found
    return None


def format_errors(exc: ValidationError, raw: dict, model: type[BaseModel] = Design) -> list[str]:
    """One readable line per problem."""
    out: list[str] = []
    for err in exc.errors():
        loc = tuple(err["loc"])
        path = ".".join(str(p) if not isinstance(p, int) else f"[{p}]" for p in loc).replace(".[", "[")
        ctx_err = (err.get("ctx") or {}).get("error")
        if isinstance(ctx_err, CrossFieldError):
            for fld, _si, expectation in ctx_err.problems:
                full = f"{path}.{fld}" if path else fld
                val = _raw_at(raw, loc + (fld,))
                out.append(f"{full} = {_show(val)} {expectation}")
            continue
        kind = err["type"]
        msg = err["msg"].removeprefix("Value error, ")
        if kind == "extra_forbidden":
            parent = _model_at(model, loc[:-1])
            key = str(loc[-1])
            hint = ""
            if parent is not None:
                hint = did_you_mean(key, parent.model_fields, listing="expected one of")
            out.append(f"{path} is not a known field{hint}")
        elif kind == "missing":
            out.append(f"{path} is required but missing")
        elif kind == "literal_error":
            out.append(f"{path} = {_show(_raw_at(raw, loc))} {msg.replace('Input should be', 'must be')}")
        else:
            msg = msg.replace("Input should be", "must be").replace("input should be", "must be")
            msg = _bound_in_units(model, loc, kind, err.get("ctx") or {}) or msg
            val = _raw_at(raw, loc)
            out.append(f"{path}: {msg}" if isinstance(val, (dict, list)) and kind == "value_error" else f"{path} = {_show(val)} {msg}")
    return out


_BOUNDS = {"greater_than": ("gt", "greater than"), "greater_than_equal": ("ge", "at least"),
           "less_than": ("lt", "less than"), "less_than_equal": ("le", "at most")}


def _bound_in_units(model: type[BaseModel], loc: tuple, kind: str, ctx: dict) -> str | None:
    """'must be at least 10 MPa [1,450.4 psi]' for a bound on a quantity field (pydantic states the
    bound as the bare SI number), or None where the field is not a quantity."""
    from hydroservo.design.quantity import unit_of
    from hydroservo.units import format_quantity

    if kind not in _BOUNDS or not loc:
        return None
    key, words = _BOUNDS[kind]
    parent = _model_at(model, loc[:-1])
    info = parent.model_fields.get(str(loc[-1])) if parent is not None else None
    meta = unit_of(info) if info is not None else None
    if meta is None or not meta.unit or key not in ctx:
        return None
    return f"must be {words} {format_quantity(float(ctx[key]), meta.unit, 'both', meta.us)}"


def fill_presets(raw: dict, path: str = "<design>", design_dir: str | None = None) -> dict:
    """``raw`` with the catalogued servovalve (``[servovalve] preset`` / ``datasheet``) filling
    the fields the file leaves out; relative datasheet paths resolve against ``design_dir``."""
    from hydroservo.design.valves import fill_servovalve
    from hydroservo.errors import InputError

    sv = raw.get("servovalve") if isinstance(raw, dict) else None
    if not isinstance(sv, dict) or (sv.get("preset") is None and sv.get("datasheet") is None):
        return raw
    try:
        return {**raw, "servovalve": fill_servovalve(sv, design_dir)}
    except InputError as exc:
        raise DesignFileError(path, [f"servovalve.{exc.field} = {_show(sv.get(exc.field, exc.value))} {exc.expected}"]) from None


def parse_design(raw: dict, path: str = "<design>", design_dir: str | None = None) -> Design:
    """Validate a design dictionary (as read from TOML); relative datasheet paths resolve
    against ``design_dir`` (the design file's folder)."""
    raw = fill_presets(raw, path, design_dir)
    try:
        return Design.model_validate(raw)
    except ValidationError as exc:
        raise DesignFileError(path, format_errors(exc, raw)) from None


def load_design(path: str | Path) -> Design:
    """Read and validate a design file.  Raises DesignFileError with every problem found."""
    from hydroservo.design.toml_file import read_toml

    p = Path(path)
    return parse_design(read_toml(p), str(p), str(p.parent))
