"""Pydantic field types for quantity strings.

A field declared ``Length = q("m")`` accepts ``"3.5 in"`` (or a pint Quantity),
checks its dimension and stores the SI float.  The SI unit travels with the
field's metadata so displays and docs can show it in either unit system.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Annotated, Any

from pydantic import BeforeValidator

from hydroservo import units
from hydroservo.errors import InputError


@dataclass(frozen=True)
class UnitMeta:
    """SI unit (``""`` dimensionless) and optional US customary display unit of a field."""

    unit: str
    us: str | None = None


def _parser(unit: str, positive: bool, nonnegative: bool):
    def parse(value: Any) -> float:
        try:
            x = units.parse(value, unit)
        except InputError as exc:
            raise ValueError(exc.expected) from None
        except Exception as exc:  # noqa: BLE001 - units.parse maps pint's errors; this is the last guard
            # pydantic only turns ValueError/AssertionError into a ValidationError: anything else
            # (a pint DimensionalityError is a TypeError) would escape the design loader.
            raise ValueError(f"cannot be read as {units.dimensionality(unit)} ({type(exc).__name__}: {exc})") from None
        if positive and x <= 0:
            raise ValueError("must be greater than zero")
        if nonnegative and x < 0:
            raise ValueError("must not be negative")
        return x

    return parse


def q(unit: str, *, positive: bool = True, nonnegative: bool = False, us: str | None = None) -> Any:
    """Annotated float field holding a quantity converted to SI ``unit``."""
    if nonnegative:
        positive = False
    return Annotated[float, BeforeValidator(_parser(unit, positive, nonnegative)), UnitMeta(unit, us)]


def q_list(unit: str, *, us: str | None = None) -> Any:
    """A list of quantities in SI ``unit``."""

    def parse(value: Any) -> list[float]:
        if not isinstance(value, (list, tuple)) or not value:
            raise ValueError(f"must be a non-empty list of quantities in {units.dimensionality(unit)}")
        out = []
        for i, v in enumerate(value):
            try:
                out.append(units.parse(v, unit))
            except InputError as exc:
                raise ValueError(f"item {i} ({v!r}) {exc.expected}") from None
            except Exception as exc:  # noqa: BLE001 - see _parser
                raise ValueError(f"item {i} ({v!r}) cannot be read as {units.dimensionality(unit)} ({type(exc).__name__}: {exc})") from None
        return out

    return Annotated[list[float], BeforeValidator(parse), UnitMeta(unit, us)]


def unit_of(field_info: Any) -> UnitMeta | None:
    """The UnitMeta of a pydantic field (also inside ``Optional[...]``)."""
    for m in getattr(field_info, "metadata", ()):
        if isinstance(m, UnitMeta):
            return m
    return _unit_in_annotation(getattr(field_info, "annotation", None))


def _unit_in_annotation(ann: Any) -> UnitMeta | None:
    for m in getattr(ann, "__metadata__", ()) or ():
        if isinstance(m, UnitMeta):
            return m
    for a in getattr(ann, "__args__", ()) or ():
        found = _unit_in_annotation(a)
        if found is not None:
            return found
    return None
