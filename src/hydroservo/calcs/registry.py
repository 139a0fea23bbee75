"""Registry of named closed-form calculations.

Each calculation is a plain function of SI floats (or plain numbers / strings)
that returns ``{"group.quantity": value}`` in SI.  Registering it with
:func:`calc` declares the parameter names and units (the interface of the
reference-cases files: ``calc`` + ``inputs``) and the outputs with their SI and
US customary units.  :meth:`CalcSpec.convert_inputs` converts user quantity
strings to SI once, at this boundary; calling the spec checks every output is
finite.  Looking a calc up by name is :mod:`hydroservo.calcs.lookup` (the
closed-form calcs) and :mod:`hydroservo.catalogue` (every calc a user can name,
simulation-backed ones included); this module only declares.

The same registered functions serve ``hydroservo validate``, the design-file
analysis (``hydroservo calc``), the report and the studies.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

from hydroservo import units
from hydroservo.errors import CalculationError, InputError, did_you_mean

_REQUIRED = object()


@dataclass(frozen=True)
class Param:
    """One input of a calculation.

    kind: ``quantity`` (SI float in ``unit``; ``unit=""`` for a plain number),
    ``text`` (a name such as ``"double"``), ``quantity_list`` (list of SI floats)
    or ``integer``.
    """

    name: str
    unit: str = ""
    kind: str = "quantity"
    default: Any = _REQUIRED
    doc: str = ""
    choices: tuple[str, ...] = ()
    #: a quantity must be greater than ``gt`` / at least ``ge`` (SI, in ``unit``), if given
    gt: float | None = None
    ge: float | None = None

    @property
    def required(self) -> bool:
        return self.default is _REQUIRED

    def check_bounds(self, si: float, raw: Any, fld: str) -> float:
        """``si`` if it satisfies ``gt`` / ``ge``, else an InputError naming the bound."""
        unit = f" {self.unit}" if self.unit else ""
        if self.gt is not None and not si > self.gt:
            raise InputError(fld, raw, "must be positive" if self.gt == 0 else f"must be greater than {self.gt:g}{unit}")
        if self.ge is not None and not si >= self.ge:
            raise InputError(fld, raw, "must not be negative" if self.ge == 0 else f"must be at least {self.ge:g}{unit}")
        return si

    def convert(self, value: Any, where: str) -> Any:
        fld = f"{where}.{self.name}" if where else self.name
        if self.kind == "text":
            if not isinstance(value, str):
                raise InputError(fld, value, "must be a text value")
            if self.choices and value not in self.choices:
                raise InputError(fld, value, f"must be one of {', '.join(self.choices)}")
            return value
        if self.kind == "integer":
            if isinstance(value, str):  # from the command line (--set leg=2)
                try:
                    value = float(value.strip())
                except ValueError:
                    raise InputError(fld, value, "must be a whole number") from None
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value) or value != int(value):
                raise InputError(fld, value, "must be a whole number")
            return int(value)
        if self.kind == "quantity_list":
            if not isinstance(value, (list, tuple)) or not value:
                raise InputError(fld, value, f"must be a non-empty list of quantities in {units.dimensionality(self.unit)}")
            return [units.parse(v, self.unit, f"{fld}[{i}]") for i, v in enumerate(value)]
        return self.check_bounds(units.parse(value, self.unit, fld), value, fld)


def Q(name: str, unit: str = "", default: Any = _REQUIRED, doc: str = "", *, gt: float | None = None,
      ge: float | None = None) -> Param:
    """A quantity parameter (SI unit string; ``""`` for dimensionless), optionally bounded below."""
    return Param(name, unit, "quantity", default, doc, gt=gt, ge=ge)


def N(name: str, default: Any = _REQUIRED, doc: str = "") -> Param:
    """A dimensionless number."""
    return Param(name, "", "quantity", default, doc)


def I(name: str, default: Any = _REQUIRED, doc: str = "") -> Param:  # noqa: E743
    """A whole number (a count)."""
    return Param(name, "", "integer", default, doc)


def T(name: str, choices: Sequence[str] = (), default: Any = _REQUIRED, doc: str = "") -> Param:
    """A text parameter, optionally restricted to ``choices``."""
    return Param(name, "", "text", default, doc, tuple(choices))


def L(name: str, unit: str = "", default: Any = _REQUIRED, doc: str = "") -> Param:
    """A list of quantities."""
    return Param(name, unit, "quantity_list", default, doc)


@dataclass(frozen=True)
class Output:
    """One result: ``name`` is ``group.quantity``; ``unit`` is SI (``""`` dimensionless,
    ``"text"`` for a word such as the buckling method); ``us`` overrides the US unit."""

    name: str
    unit: str = ""
    us: str | None = None
    doc: str = ""

    @property
    def us_unit(self) -> str:
        return self.us if self.us is not None else units.us_unit(self.unit)


def O(name: str, unit: str = "", us: str | None = None, doc: str = "") -> Output:  # noqa: E743
    return Output(name, unit, us, doc)


@dataclass
class CalcSpec:
    name: str
    func: Callable[..., dict[str, Any]]
    params: tuple[Param, ...]
    outputs: tuple[Output, ...]
    title: str
    source: str
    group: str = ""
    outputs_by_name: dict[str, Output] = field(init=False)

    def __post_init__(self) -> None:
        self.outputs_by_name = {o.name: o for o in self.outputs}

    def convert_inputs(self, raw: dict[str, Any], where: str = "") -> dict[str, Any]:
        known = {p.name: p for p in self.params}
        unknown = [k for k in raw if k not in known]
        if unknown:
            k = unknown[0]
            extra = did_you_mean(k, known, listing="known inputs")
            raise InputError(f"{where}.{k}" if where else k, raw[k], f"is not an input of calc '{self.name}'{extra}")
        out: dict[str, Any] = {}
        for p in self.params:  # given values first, so a wrong unit is reported before a missing input
            if p.name in raw:
                out[p.name] = p.convert(raw[p.name], where)
        for p in self.params:
            if p.name in raw:
                continue
            if p.required:
                fld = f"{where}.{p.name}" if where else p.name
                raise InputError(fld, "<missing>", f"is required by calc '{self.name}' ({units.dimensionality(p.unit) if p.kind != 'text' else 'text'})")
            else:
                out[p.name] = p.default
        return out

    def run_si(self, **si_inputs: Any) -> dict[str, Any]:
        """Run on inputs already in SI (as the design file holds them); fills defaults.

        ``None`` values count as omitted, so optional design fields map directly.
        """
        known = {p.name: p for p in self.params}
        for k in si_inputs:
            if k not in known:
                raise TypeError(f"calc '{self.name}' has no input '{k}'")
        args: dict[str, Any] = {}
        for p in self.params:
            v = si_inputs.get(p.name)
            if v is None:
                if p.required:
                    raise CalculationError(f"calc '{self.name}' needs input '{p.name}'")
                v = p.default
            args[p.name] = v
        return self(**args)

    def __call__(self, **si_inputs: Any) -> dict[str, Any]:
        """Run on SI inputs; checks that every declared output is present and finite."""
        try:
            result = self.func(**si_inputs)
        except (ZeroDivisionError, OverflowError) as exc:
            raise CalculationError(f"calc '{self.name}' cannot be evaluated for these inputs ({exc}){_extremes(si_inputs)}") from None
        except ValueError as exc:
            if isinstance(exc, InputError):
                raise
            raise CalculationError(f"calc '{self.name}' cannot be evaluated for these inputs ({exc}){_extremes(si_inputs)}") from None
        missing = [o.name for o in self.outputs if o.name not in result]
        if missing:
            raise CalculationError(f"calc '{self.name}' did not produce {', '.join(missing)}")
        for k, v in result.items():
            vals = v if isinstance(v, (list, tuple)) else [v]
            for x in vals:
                if isinstance(x, float) and not math.isfinite(x):
                    raise CalculationError(f"calc '{self.name}' produced {k} = {x}{_extremes(si_inputs)}")
        return result


def _extremes(si_inputs: dict[str, Any]) -> str:
    """The inputs far outside engineering magnitudes (the usual cause of an overflow), for the message."""
    odd = [f"{k} = {v:.3g}" for k, v in si_inputs.items()
           if isinstance(v, (int, float)) and not isinstance(v, bool) and v != 0
           and not (1e-12 <= abs(v) <= 1e12)]
    return f"; inputs of extreme magnitude: {', '.join(odd)}" if odd else ""


REGISTRY: dict[str, CalcSpec] = {}


def calc(name: str, *, params: Sequence[Param], outputs: Sequence[Output], title: str, source: str, group: str = ""):
    """Decorator: register ``func`` as calculation ``name``."""

    def deco(func: Callable[..., dict[str, Any]]):
        if name in REGISTRY:
            raise RuntimeError(f"calc '{name}' registered twice")
        REGISTRY[name] = CalcSpec(name, func, tuple(params), tuple(outputs), title, source, group or name)
        return func

    return deco
