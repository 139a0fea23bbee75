"""Closed-form calculations by name.

The calc modules declare their calcs with :func:`hydroservo.calcs.registry.calc`
when imported; this module imports them all (``calcs._all``) the first time a
name is asked for that is not loaded yet, so a command that needs one calc does
not pay for the rest.  Calcs backed by a simulation register from the
simulation layer; :mod:`hydroservo.catalogue` is the lookup that includes them.
"""

from __future__ import annotations

from typing import Any

from hydroservo.calcs.registry import REGISTRY, CalcSpec
from hydroservo.errors import InputError, did_you_mean


def load_all() -> dict[str, CalcSpec]:
    """Import every closed-form calc module; returns the registry (name -> spec)."""
    from hydroservo.calcs import _all  # noqa: F401  (importing registers)

    return REGISTRY


def get(name: str) -> CalcSpec:
    """The registered calc ``name``; an unknown name is an :class:`InputError` with a suggestion."""
    if name not in REGISTRY:  # loaded already: the other calc modules need not be (CLI start)
        load_all()
    if name not in REGISTRY:
        raise InputError("calc", name, "is not a known calculation" + did_you_mean(name, REGISTRY, "; "))
    return REGISTRY[name]


def run(name: str, inputs: dict[str, Any], where: str = "") -> dict[str, Any]:
    """Run calculation ``name`` on user inputs (quantity strings); returns SI outputs."""
    spec = get(name)
    return spec(**spec.convert_inputs(inputs, where))


def all_calcs() -> dict[str, CalcSpec]:
    """Every closed-form calc (name -> spec)."""
    return dict(load_all())
