"""The registry of the six-leg platform's scenarios, and what every scenario shares.

A scenario (the built-in ones in :mod:`hydroservo.platform.scenarios`, the fault cases of
:mod:`hydroservo.platform.faults`) is a :class:`~hydroservo.simulation.scenario_base.Scenario`
of the platform's family (:data:`PLATFORM`) and registers itself with
:func:`platform_scenario`: its quantity-string parameters (as the single-channel scenarios
declare theirs, simulation.scenarios), a ``prepare`` that builds the pose command of the
:class:`PlatformModel` and returns the :class:`~hydroservo.simulation.scenario_base.Setup`
of the run, a ``metrics`` of the :class:`PlatformResult` and the display unit of each
metric.  An amplitude is a length for x / y / z and an angle for roll / pitch / yaw, so it
is parsed against the axis (``"2 in"``, ``"3 deg"``).
"""

from __future__ import annotations

import numpy as np

from hydroservo import units
from hydroservo.errors import InputError
from hydroservo.platform import kinematics as K
from hydroservo.platform.dynamics import PlatformModel, PlatformResult, run_platform
from hydroservo.simulation.scenario_base import Family, Scenario, Setup, registrar

_AXIS_ALIASES = {"surge": "x", "longitudinal": "x", "sway": "y", "lateral": "y", "heave": "z", "vertical": "z"}


def axis_index(name: str) -> int:
    ax = _AXIS_ALIASES.get(name.strip().lower(), name.strip().lower())
    if ax not in K.AXES:
        raise InputError("axis", name, f"must be one of {', '.join(K.AXES)} (or surge, sway, heave)")
    return K.AXES.index(ax)


def amplitude_text(axis: int, text: str | None, linear: str, angular: str) -> str:
    """The amplitude as given, or the scenario's default for the axis' kind (a length on
    x/y/z, an angle on roll/pitch/yaw), so that ``--set axis=pitch`` alone runs."""
    return text if text is not None else (linear if axis < 3 else angular)


def axis_amplitude(axis: int, text: str, field: str = "amplitude") -> float:
    return units.parse(text, "m" if axis < 3 else "rad", field)


def check_reach(model: PlatformModel, poses, text: str, field: str = "amplitude") -> None:
    """Every pose a command visits must keep every leg within its stroke (inverse kinematics
    against the legs' length range), as the channel's scenarios keep the piston within its
    stroke: otherwise the run drives jacks into their stops and reports that as a response."""
    pl = model.platform
    for q in poses:
        lengths = K.inverse(pl, np.asarray(q, float))
        lo, hi = float(np.min(lengths)), float(np.max(lengths))
        if lo < pl.length_min - 1e-9 or hi > pl.length_max + 1e-9:
            raise InputError(field, text, f"drives the legs beyond their stroke: the pose needs leg lengths "
                                          f"{units.format_quantity(lo, 'm')} .. {units.format_quantity(hi, 'm')}, the legs "
                                          f"reach {units.format_quantity(pl.length_min, 'm')} .. "
                                          f"{units.format_quantity(pl.length_max, 'm')}")


#: SI units of the metrics of :func:`common_metrics`
COMMON_METRIC_UNITS = {"peak_leg_force": "N", "min_leg_force": "N", "peak_chamber_pressure": "Pa",
                       "min_chamber_pressure": "Pa", "max_tracking_error_translation": "m",
                       "max_tracking_error_rotation": "rad", "peak_pilot_acceleration": "m/s**2",
                       "peak_pilot_specific_force_z": "", "steps": "", "wall_time": "s"}


def common_metrics(r: PlatformResult) -> dict:
    """Leg forces, chamber pressures and the pilot's specific force over the run."""
    f = r.leg("force")
    m = {"peak_leg_force": float(np.max(f)), "min_leg_force": float(np.min(f)),
         "peak_chamber_pressure": float(max(np.max(r.leg(n)) for n in ("p1", "p2", "p1l", "p2l"))),
         "min_chamber_pressure": float(min(np.min(r.leg(n)) for n in ("p1", "p2", "p1l", "p2l"))),
         "max_tracking_error_translation": float(np.max(np.abs(r.pose()[:, :3] - r.pose_command()[:, :3]))),
         "max_tracking_error_rotation": float(np.max(np.abs(r.pose()[:, 3:] - r.pose_command()[:, 3:]))),
         "steps": float(r.stats["steps"]), "wall_time": float(r.stats["wall_time"])}
    pilot = r.model.platform.pilot
    if pilot is not None:
        fs, _ = r.point_kinematics(pilot)
        g = r.model.platform.gravity
        m["peak_pilot_acceleration"] = float(np.max(np.linalg.norm(fs - fs[0], axis=1)))  # change of specific force
        m["peak_pilot_specific_force_z"] = float(np.max(np.abs(fs[:, 2]))) / g
    return m


def _solve(st: Setup, scenario: str, opts: dict) -> PlatformResult:
    return run_platform(st.model, st.y0, st.t_end, st.t_eval, rtol=st.rtol, tstops=st.tstops, scenario=scenario,
                        method=opts.get("method", "rodas5p"))


#: how a platform scenario runs: the coupled solve, then the metrics every run reports
PLATFORM = Family(_solve, lambda r, st: common_metrics(r))

PLATFORM_SCENARIOS: dict[str, Scenario] = {}

#: ``@platform_scenario(name, doc, params, duration, metrics, units=None)`` registers the decorated
#: ``prepare(model, args, opts) -> Setup``; ``units``: the SI unit of each metric ``metrics`` adds
#: to :data:`COMMON_METRIC_UNITS` ("" for a ratio or a count)
platform_scenario = registrar(PLATFORM_SCENARIOS, PLATFORM, "platform scenario")


def parse_pose_text(text: str) -> np.ndarray:
    """'z=10 in, pitch=5 deg' -> pose vector (SI)."""
    items = {}
    for part in (text or "").split(","):
        if not part.strip():
            continue
        if "=" not in part:
            raise InputError("pose", part, "must be axis=quantity, e.g. 'z=10 in'")
        k, v = part.split("=", 1)
        items[k.strip()] = v.strip()
    return K.parse_pose(items)
