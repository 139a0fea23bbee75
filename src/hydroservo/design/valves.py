"""Servovalve presets and datasheet files.

The built-in presets are the two valves of seed 000 (CAE Series 500 design
report) §5.6, Table 5.1: the Moog 79-074 and the Pegasus 1282.  Their values
live in ``hydroservo/data/valves/*.toml``, written exactly as ``[servovalve]``
fields of a design file, each with the line of the table it comes from; what the
table does not give is listed under ``unknown`` with the reason and is never
filled in.

A user's own valve is a TOML file of the same format (docs/valves.md).  A design
file refers to either with ``[servovalve] preset = "Moog 79-074"`` and/or
``datasheet = "my-valve.toml"``; the preset's values fill the fields the design
file leaves out (:func:`fill_servovalve`, called by the loader before the
schema validates the file).  Explicit design-file values always win.
"""

from __future__ import annotations

import functools
import re
import tomllib
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Annotated, Any

from hydroservo import units
from hydroservo.errors import DesignFileError, InputError, did_you_mean

#: [servovalve] fields that are about the preset itself, never filled from one
_SELF_FIELDS = ("preset", "datasheet")
_FRACTION_OF_RATED = ("hysteresis", "threshold")
_ENTRY_KEYS = {"name", "maker", "aliases", "source", "values", "notes", "datasheet", "unknown"}


@dataclass(frozen=True)
class ValvePreset:
    """One catalogued valve.  ``values`` are design-file field values (quantity strings
    or numbers, as written in a design file); ``notes`` their sources; ``datasheet``
    further entries that are not design-file fields; ``unknown`` the fields the source
    does not give, with the reason."""

    name: str
    maker: str = ""
    source: str = ""
    aliases: tuple[str, ...] = ()
    values: dict[str, Any] = field(default_factory=dict)
    notes: dict[str, str] = field(default_factory=dict)
    datasheet: dict[str, Any] = field(default_factory=dict)
    unknown: dict[str, str] = field(default_factory=dict)
    origin: str = ""

    def si_values(self) -> dict[str, Any]:
        """The values validated and converted to SI as the design file would store them."""
        return {k: _validate_value(k, v, self) for k, v in self.values.items()}

    def to_json(self) -> dict:
        units_of = _field_units()
        vals = {}
        for k, v in self.si_values().items():
            entry: dict[str, Any] = {"value": v, "text": self.values[k]}
            if units_of.get(k) is not None:
                entry["unit"] = units_of[k]
            if k in self.notes:
                entry["source"] = self.notes[k]
            vals[k] = entry
        return {"name": self.name, "maker": self.maker, "source": self.source, "aliases": list(self.aliases),
                "values": vals, "datasheet": dict(self.datasheet), "unknown": dict(self.unknown), "origin": self.origin}


def _key(name: str) -> str:
    return re.sub(r"[\s_\-.]+", "", name.lower())


@functools.cache
def _servovalve_fields() -> dict[str, Any]:
    from hydroservo.design.schema import Servovalve

    return {k: f for k, f in Servovalve.model_fields.items() if k not in _SELF_FIELDS}


@functools.cache
def _field_units() -> dict[str, str | None]:
    from hydroservo.design.quantity import unit_of

    out = {}
    for k, f in _servovalve_fields().items():
        meta = unit_of(f)
        out[k] = meta.unit if meta is not None else None
    return out


def _validate_value(key: str, value: Any, preset: ValvePreset) -> Any:
    """Validate one value with the Servovalve field's own type (units, sign, literal)."""
    from pydantic import TypeAdapter, ValidationError

    fields = _servovalve_fields()
    where = f"{preset.origin or 'catalogue'}: valve '{preset.name}': values.{key}"
    if key not in fields:
        raise InputError(where, value, f"is not a [servovalve] field{did_you_mean(key, fields)}; known fields: {', '.join(fields)}")
    try:
        f = fields[key]
        ann = Annotated[(f.annotation, *f.metadata)] if f.metadata else f.annotation
        out = TypeAdapter(ann).validate_python(value)
    except ValidationError as exc:
        msg = "; ".join(e["msg"].removeprefix("Value error, ") for e in exc.errors())
        raise InputError(where, value, msg) from None
    return out.model_dump() if hasattr(out, "model_dump") else out


def _entry(raw: Any, origin: str, index: int) -> ValvePreset:
    where = f"{origin}: valve[{index}]"
    if not isinstance(raw, dict):
        raise InputError(where, raw, "must be a table ([[valve]])")
    extra = set(raw) - _ENTRY_KEYS
    if extra:
        raise InputError(where, sorted(extra), f"are not valve entry keys; expected: {', '.join(sorted(_ENTRY_KEYS))}")
    name = raw.get("name")
    if not isinstance(name, str) or not name.strip():
        raise InputError(f"{where}.name", name, "must be the valve's name (text)")
    for k in ("values", "notes", "datasheet", "unknown"):
        if not isinstance(raw.get(k, {}), dict):
            raise InputError(f"{where}.{k}", raw[k], "must be a table")
    aliases = raw.get("aliases", [])
    if not isinstance(aliases, list) or not all(isinstance(a, str) for a in aliases):
        raise InputError(f"{where}.aliases", aliases, "must be a list of names")
    p = ValvePreset(name=name.strip(), maker=str(raw.get("maker", "")), source=str(raw.get("source", "")),
                    aliases=tuple(aliases), values=dict(raw.get("values", {})), notes=dict(raw.get("notes", {})),
                    datasheet=dict(raw.get("datasheet", {})), unknown={k: str(v) for k, v in raw.get("unknown", {}).items()},
                    origin=origin)
    p.si_values()  # every value checked now, with the file and valve named
    fields = _servovalve_fields()
    for k in p.unknown:
        if k not in fields:
            raise InputError(f"{origin}: valve '{p.name}': unknown.{k}", p.unknown[k], f"is not a [servovalve] field; known fields: {', '.join(fields)}")
        if k in p.values:
            raise InputError(f"{origin}: valve '{p.name}': unknown.{k}", p.unknown[k], "is also given in values; a field is either known or unknown")
    return p


def parse_catalogue(data: dict, origin: str) -> list[ValvePreset]:
    """Valves of a parsed catalogue / datasheet TOML (``[[valve]]`` tables)."""
    extra = set(data) - {"valve"}
    if extra:
        raise InputError(origin, sorted(extra), "are not catalogue keys; a datasheet holds [[valve]] tables only")
    entries = data.get("valve")
    if isinstance(entries, dict):
        entries = [entries]
    if not isinstance(entries, list) or not entries:
        raise InputError(origin, "<no [[valve]]>", "holds no [[valve]] table")
    out = [_entry(e, origin, i) for i, e in enumerate(entries)]
    seen: dict[str, str] = {}
    for p in out:
        for n in (p.name, *p.aliases):
            k = _key(n)
            if k in seen and seen[k] != p.name:
                raise InputError(f"{origin}: valve '{p.name}'", n, f"is also a name of '{seen[k]}'")
            seen[k] = p.name
    return out


def load_datasheet(path: str | Path) -> list[ValvePreset]:
    """Read a user's valve datasheet file (same format as the built-in catalogue)."""
    from hydroservo.design.toml_file import read_toml

    p = Path(path)
    try:
        data = read_toml(p)
    except DesignFileError as exc:  # the datasheet is a field of the design file: name it
        raise InputError("datasheet", str(p), "; ".join(exc.problems)) from None
    return parse_catalogue(data, str(p))


@functools.cache
def builtin_presets() -> tuple[ValvePreset, ...]:
    """The bundled presets (seed 000 Table 5.1), in file order."""
    out: list[ValvePreset] = []
    folder = resources.files("hydroservo") / "data" / "valves"
    for res in sorted(folder.iterdir(), key=lambda r: r.name):
        if res.name.endswith(".toml"):
            out.extend(parse_catalogue(tomllib.loads(res.read_text(encoding="utf-8")), f"hydroservo/data/valves/{res.name}"))
    return tuple(out)


def valve_names(presets: list[ValvePreset] | tuple[ValvePreset, ...] | None = None) -> list[str]:
    """Canonical names of the presets (the built-in ones by default)."""
    return [p.name for p in (builtin_presets() if presets is None else presets)]


def get_valve(name: str, presets: list[ValvePreset] | tuple[ValvePreset, ...] | None = None,
              field_name: str = "preset") -> ValvePreset:
    """The preset called ``name`` (case, spaces, hyphens ignored; aliases accepted).
    Unknown names raise :class:`InputError` with a "did you mean" hint."""
    pool = builtin_presets() if presets is None else presets
    if not isinstance(name, str):
        raise InputError(field_name, name, "must be a servovalve name (text)")
    by_key = {}
    for p in pool:
        for n in (p.name, *p.aliases):
            by_key[_key(n)] = p
    hit = by_key.get(_key(name))
    if hit is not None:
        return hit
    names = [p.name for p in pool]
    aliases = {a: p.name for p in pool for a in p.aliases}
    hint = did_you_mean(name, names, key=_key, cutoff=0.5, aliases=aliases)
    raise InputError(field_name, name, f"is not a known servovalve{hint}; known valves: {', '.join(names)}")


def resolve(preset: str | None, datasheet: str | Path | None, base_dir: str | Path | None = None) -> ValvePreset:
    """The valve a [servovalve] section refers to.  ``datasheet`` (relative to
    ``base_dir`` when given) is a file of one valve, or of several with ``preset``
    choosing one; without it ``preset`` names a built-in preset."""
    if datasheet is None:
        if preset is None:
            raise InputError("preset", None, "or datasheet must be given")
        return get_valve(preset)
    if not isinstance(datasheet, (str, Path)) or not str(datasheet).strip():
        raise InputError("datasheet", datasheet, "must be the path of a valve datasheet TOML file")
    path = Path(datasheet)
    if not path.is_absolute() and base_dir is not None:
        path = Path(base_dir) / path
    try:
        pool = load_datasheet(path)
    except InputError as exc:
        if exc.field == "datasheet":
            where = f" (looked for {path})" if str(path) != str(datasheet) else ""
            raise InputError("datasheet", datasheet, f"{exc.expected}{where}") from None
        raise InputError("datasheet", datasheet, f"has a problem: {exc}") from None
    if preset is not None:
        return get_valve(preset, pool)
    if len(pool) > 1:
        raise InputError("datasheet", datasheet, f"holds {len(pool)} valves ({', '.join(p.name for p in pool)}); name one with preset = \"...\"")
    return pool[0]


def fill_servovalve(section: dict, base_dir: str | Path | None = None) -> dict:
    """Return a copy of a raw [servovalve] table with the referenced preset's values
    filling the fields it leaves out (explicit values win; a table such as ``lap`` is
    merged key by key).  ``preset`` is normalised to the valve's canonical name."""
    valve = resolve(section.get("preset"), section.get("datasheet"), base_dir)
    out = dict(section)
    for k, v in valve.values.items():
        if k not in out:
            out[k] = v
        elif isinstance(v, dict) and isinstance(out[k], dict):
            out[k] = {**v, **out[k]}
    out["preset"] = valve.name
    return out


def describe_value(key: str, value_si: Any, system: str = "both") -> str:
    """Display text of one preset value (quantities in the chosen unit system)."""
    unit = _field_units().get(key)
    if isinstance(value_si, float) and unit:
        return units.format_quantity(value_si, unit, system)
    if isinstance(value_si, float) and key in _FRACTION_OF_RATED:
        return f"{value_si * 100:g} % of rated current"
    if isinstance(value_si, float):
        return f"{value_si:g}"
    return str(value_si)
