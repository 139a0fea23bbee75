"""The one scenario type: a named experiment on a simulated model, with quantity-string
parameters.

A :class:`Scenario` declares its parameters with the calc registry's
:class:`~hydroservo.calcs.registry.Param` (so ``"2 in"`` and ``"50 mm"`` both work and a
wrong unit names the parameter), a ``prepare(model, args, opts)`` that sets the model's
command and returns the :class:`Setup` of the run, a ``metrics(result, setup, args)`` read
off the :class:`~hydroservo.simulation.result.RunResult`, its default ``duration(args)`` and
the display unit of each metric it adds.  How a prepared setup is solved, which metrics every
run of a model reports and how its result is judged belong to the model's :class:`Family`:
the channel's (:mod:`hydroservo.simulation.scenarios`: end-stop contacts, structural margins
and validity warnings) and the coupled platform's (:mod:`hydroservo.platform.scenario_registry`).
Each family keeps its scenarios in a registry of its own, filled by :func:`registrar`.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from hydroservo.calcs.registry import Param
from hydroservo.errors import InputError, did_you_mean
from hydroservo.simulation.result import RunResult


@dataclass
class Setup:
    """Everything one solve needs: the prepared model (a channel or a platform model), its
    initial state, the simulated time, the output times, the times the solver must stop at,
    the tolerance, whether a position loop follows a command (the position error is then a
    metric) and what the scenario's metrics need to know of the preparation."""

    model: Any
    y0: np.ndarray
    t_end: float
    t_eval: np.ndarray
    tstops: list[float] | None
    rtol: float
    closed_loop: bool = True
    info: dict = field(default_factory=dict)


def _no_judgement(result: RunResult, setup: Setup) -> None:
    return None


@dataclass(frozen=True)
class Family:
    """How the scenarios of one kind of model run: ``solve(setup, scenario, opts)`` integrates
    a prepared setup into a result, ``common_metrics(result, setup)`` gives the metrics every
    run of the model reports (ahead of the scenario's own) and ``judge(result, setup)`` adds the
    model's checks of the finished run (metrics and warnings) after them."""

    solve: Callable[[Setup, str, dict], RunResult]
    common_metrics: Callable[[RunResult, Setup], dict]
    judge: Callable[[RunResult, Setup], None] = _no_judgement


@dataclass(frozen=True)
class Scenario:
    name: str
    doc: str
    params: tuple[Param, ...]
    prepare: Callable[[Any, dict, dict], Setup]
    metrics: Callable[[RunResult, Setup, dict], dict]
    duration: Callable[[dict], float]
    family: Family = field(repr=False)
    units: dict[str, str] = field(default_factory=dict)  # display unit of each metric it adds (SI)

    def run(self, model: Any, args: dict, opts: dict) -> RunResult:
        """Prepare ``model`` with the converted ``args``, solve, and compute the metrics."""
        setup = self.prepare(model, args, opts)
        r = self.family.solve(setup, self.name, opts)
        r.metrics = self.family.common_metrics(r, setup) | self.metrics(r, setup, args)
        self.family.judge(r, setup)
        return r

    def convert(self, raw: dict[str, Any]) -> dict[str, Any]:
        return convert_params(self.name, self.params, raw)

    def run_length(self, args: dict, duration: float | None, rtol: float) -> float:
        """The simulated time (``duration``, default the scenario's for ``args``), checked with
        the tolerance ``rtol``."""
        t_end = duration if duration is not None else self.duration(args)
        if not (t_end > 0 and math.isfinite(t_end)):
            raise InputError("duration", t_end, "must be a positive time")
        if not 1e-12 <= rtol <= 1e-2:
            raise InputError("rtol", rtol, "must be within 1e-12 .. 1e-2")
        return t_end


def convert_params(scenario: str, params, raw: dict[str, Any]) -> dict[str, Any]:
    """Quantity-string scenario parameters to SI (defaults for the missing ones); an unknown
    name is an InputError with a suggestion."""
    known = {p.name: p for p in params}
    for k in raw:
        if k not in known:
            extra = did_you_mean(k, known, listing="parameters") if known else "; parameters: none"
            raise InputError(f"{scenario}.{k}", raw[k], f"is not a parameter of scenario '{scenario}'{extra}")
    return {p.name: (p.convert(raw[p.name], scenario) if p.name in raw else p.default) for p in params}


def find_scenario(registry: dict[str, Scenario], name: str, kind: str = "scenario") -> Scenario:
    """``registry[name]``; an unknown name is an InputError with a suggestion and the listing."""
    if name not in registry:
        raise InputError("scenario", name, f"is not a {kind}{did_you_mean(name, registry)} "
                                           f"(scenarios: {', '.join(registry)})")
    return registry[name]


def registrar(registry: dict[str, Scenario], family: Family, kind: str = "scenario"):
    """The decorator factory of one registry: ``register(name, doc, params, duration, metrics,
    units=None)`` registers the decorated ``prepare(model, args, opts) -> Setup`` as scenario
    ``name`` of ``family``; ``units``: the SI unit of each metric ``metrics`` adds ("" for a
    ratio or a count).  A name registered twice is an error."""

    def register(name: str, doc: str, params: list[Param], duration: Callable[[dict], float], metrics: Callable,
                 units: dict[str, str] | None = None):
        def deco(fn):
            if name in registry:
                raise RuntimeError(f"{kind} '{name}' registered twice")
            registry[name] = Scenario(name, doc, tuple(params), fn, metrics, duration, family, dict(units or {}))
            return fn

        return deco

    return register


__all__ = ["Family", "Scenario", "Setup", "convert_params", "find_scenario", "registrar"]
