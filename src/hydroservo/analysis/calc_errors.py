"""A calculation's complaint, restated in the design file's terms.

The registered calculations (hydroservo.calcs) work in SI floats and name their own
inputs (``rod_length``, ``body_area``).  When ``calc`` or the report runs them on a
design, the user needs the design key they typed and the value in the units they read
(US customary first, SI in brackets, as seed 000 prints them), not the calculation's
argument name and a bare SI float.  The design key of an input is found by value: a
design field passed straight through holds exactly the float the calculation received;
an input computed from several fields (an area, a length the beam model derives) names
the fields it comes from.
"""

from __future__ import annotations

import math
import re

from pydantic import BaseModel

from hydroservo.errors import CalculationError, InputError
from hydroservo.units import format_quantity

#: Calculation inputs that the analysis computes from design fields rather than passing one through.
DERIVED_FROM: dict[str, str] = {
    "tube_length": "cylinder.tube_length, or cylinder.pivot_length_min - rod_length + body_length",
    "body_area": "cylinder.outside_diameter and cylinder.bore",
    "piston_area": "cylinder.bore",
    "cap_area": "cylinder.bore",
    "ram_area": "cylinder.bore",
    "rod_end_area": "cylinder.bore and cylinder.rod_diameter",
    "annulus_area": "cylinder.bore and cylinder.rod_diameter",
    "load_mass": "load.mass (or load.weight)",
    "pressure": "supply.relief_pressure (else supply.pressure)",
    "bulk_modulus": "fluid.bulk_modulus and fluid.air_fraction",
    "load": "load.max_rod_load (else cap area x supply.pressure)",
    "pin_length": "cylinder.pivot_length_max",
    "length": "cylinder.rod_length (else cylinder.pivot_length_max, else 2 x stroke)",
}

#: "<number> <SI unit>" as the calculations print it, longest unit first; a number already shown
#: in brackets ("12 in [0.3048 m]") or written with thousands separators is formatted text, left alone.
_SI_IN_TEXT = re.compile(
    r"(?<![\w.,\[])(-?\d+(?:\.\d+)?(?:[eE][-+]?\d+)?) "
    r"(m(?:\*\*|\^)3/s|m(?:\*\*|\^)2|m(?:\*\*|\^)3|m/s(?:\*\*|\^)2|m/s|N\*m|Pa|N|kg|m)(?![\w*/^\]])")


def si_text_in_units(text: str, system: str = "both") -> str:
    """``text`` with every "<number> <SI unit>" shown in ``system`` (``both``: US customary [SI])."""
    return _SI_IN_TEXT.sub(lambda m: format_quantity(float(m.group(1)), m.group(2).replace("^", "**"), system), text)


def design_values(design: BaseModel, prefix: str = "") -> dict[str, float]:
    """Every numeric field of ``design`` by its dotted key (SI floats as the schema holds them)."""
    out: dict[str, float] = {}
    for name in type(design).model_fields:
        v = getattr(design, name)
        key = f"{prefix}{name}"
        if isinstance(v, BaseModel):
            out.update(design_values(v, key + "."))
        elif isinstance(v, dict):
            for k, sub in v.items():
                if isinstance(sub, BaseModel):
                    out.update(design_values(sub, f"{key}.{k}."))
        elif isinstance(v, list):
            for i, sub in enumerate(v):
                if isinstance(sub, BaseModel):
                    out.update(design_values(sub, f"{key}[{i}]."))
        elif isinstance(v, (int, float)) and not isinstance(v, bool):
            out[key] = float(v)
    return out


def _keys_holding(design: BaseModel, value: float) -> list[str]:
    return [k for k, v in design_values(design).items() if v == value and math.isfinite(v)]


def _unit_of(spec, name: str) -> str:
    for p in spec.params:
        if p.name == name:
            return p.unit
    return ""


def _show(value: object, unit: str) -> str:
    if isinstance(value, (int, float)) and not isinstance(value, bool) and unit:
        return format_quantity(float(value), unit)
    return repr(value)


def restate(design: BaseModel, spec, inputs: dict, exc: InputError | CalculationError) -> InputError | CalculationError:
    """``exc`` raised by calculation ``spec`` on ``inputs``, named by the design's keys and units."""
    where = f"(calc '{spec.name}')"
    if isinstance(exc, InputError):
        name = exc.field.split("[", 1)[0]
        value = exc.value
        unit = _unit_of(spec, name)
        keys = _keys_holding(design, float(value)) if isinstance(value, (int, float)) and not isinstance(value, bool) else []
        if len(keys) == 1:
            field = keys[0]
        elif name in DERIVED_FROM:
            field = f"{name} (from {DERIVED_FROM[name]})"
        elif keys:
            field = f"{name} ({' = '.join(keys)})"
        else:
            field = f"{name} (input of the calculation)"
        shown = _show(value, unit)
        err = InputError(field, value, f"{si_text_in_units(exc.expected)} {where}")
        # show the value as the user reads it, not the SI float
        err.args = (f"{field} = {shown} {si_text_in_units(exc.expected)} {where}",)
        return err
    text = si_text_in_units(str(exc)).split("; inputs of extreme magnitude:")[0]
    odd = []
    for name, v in inputs.items():
        if isinstance(v, (int, float)) and not isinstance(v, bool) and v != 0 and not (1e-12 <= abs(v) <= 1e12):
            keys = _keys_holding(design, float(v))
            label = keys[0] if len(keys) == 1 else (f"{name} (from {DERIVED_FROM[name]})" if name in DERIVED_FROM else name)
            odd.append(f"{label} = {_show(v, _unit_of(spec, name))}")
    if odd:
        text += f"; check {', '.join(odd)}"
    return CalculationError(text if text.startswith("calc '") else f"{text} {where}")
