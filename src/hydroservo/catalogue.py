"""Every calculation a user can run by name: the closed-form calcs of
:mod:`hydroservo.calcs` and the ones backed by a simulation.

A simulation-backed calc (the direct-drive valve's step and frequency response
of seed 002 §3.3) registers itself in the same registry when its module is
imported; that module loads numba, so it is imported only when its calc is
asked for and ``hydroservo calc`` / ``validate`` of closed-form cases start fast.
"""

from __future__ import annotations

import importlib
from typing import Any

from hydroservo.calcs import lookup
from hydroservo.calcs.registry import REGISTRY, CalcSpec

#: Calc name -> the module that registers it (imported on first use).
SIMULATED: dict[str, str] = {"ddv_response": "hydroservo.simulation.ddv"}


def get(name: str) -> CalcSpec:
    """The calc ``name``, closed-form or simulation-backed."""
    if name not in REGISTRY and name in SIMULATED:
        importlib.import_module(SIMULATED[name])
    return lookup.get(name)


def run(name: str, inputs: dict[str, Any], where: str = "") -> dict[str, Any]:
    """Run calc ``name`` on user inputs (quantity strings); returns SI outputs."""
    spec = get(name)
    return spec(**spec.convert_inputs(inputs, where))


def all_calcs() -> dict[str, CalcSpec]:
    """Every calc a user can name (name -> spec)."""
    lookup.load_all()
    for module in sorted(set(SIMULATED.values())):
        importlib.import_module(module)
    return dict(REGISTRY)
