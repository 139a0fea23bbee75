"""Scenarios of the coupled six-leg platform (``hydroservo platform simulate``).

Each scenario declares quantity-string parameters (as the single-channel scenarios do,
simulation.scenarios), builds the pose command of the :class:`PlatformModel`, starts
from the equilibrium at the initial pose and computes its metrics from the
:class:`PlatformResult`.  An amplitude is a length for x / y / z and an angle for
roll / pitch / yaw, so it is parsed against the axis (``"2 in"``, ``"3 deg"``).
"""

from __future__ import annotations

import difflib
import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from hydroservo import units
from hydroservo.calcs.registry import Param, Q, T
from hydroservo.errors import InputError
from hydroservo.platform import kinematics as K
from hydroservo.platform.dynamics import PlatformModel, PlatformResult, run_platform
from hydroservo.platform.geometry import Platform
from hydroservo.simulation.scenarios import convert_params, output_grid
from hydroservo.simulation.solver import check_method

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


@dataclass
class PlatformSetup:
    model: PlatformModel
    y0: np.ndarray
    t_end: float
    t_eval: np.ndarray
    tstops: list[float] | None
    rtol: float
    info: dict


@dataclass(frozen=True)
class PlatformScenario:
    name: str
    doc: str
    params: tuple[Param, ...]
    prepare: Callable[[PlatformModel, dict, dict], PlatformSetup]
    metrics: Callable[[PlatformResult, PlatformSetup, dict], dict]
    duration: Callable[[dict], float]

    def convert(self, raw: dict[str, Any]) -> dict[str, Any]:
        return convert_params(self.name, self.params, raw)

    def run(self, model: PlatformModel, args: dict, opts: dict) -> PlatformResult:
        st = self.prepare(model, args, opts)
        r = run_platform(st.model, st.y0, st.t_end, st.t_eval, rtol=st.rtol, tstops=st.tstops, scenario=self.name,
                         method=opts.get("method", "rodas5p"))
        r.metrics = common_metrics(r) | self.metrics(r, st, args)
        return r


PLATFORM_SCENARIOS: dict[str, PlatformScenario] = {}


def platform_scenario(name: str, doc: str, params: list[Param], duration: Callable[[dict], float], metrics: Callable):
    def deco(fn):
        PLATFORM_SCENARIOS[name] = PlatformScenario(name, doc, tuple(params), fn, metrics, duration)
        return fn

    return deco


def _setup(model: PlatformModel, q0, opts, rate, tstops=None, **info) -> PlatformSetup:
    y0 = model.equilibrium(q0)
    return PlatformSetup(model, y0, opts["duration"], output_grid(opts["duration"], rate), tstops, opts["rtol"], info)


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


def _harmonic(r: PlatformResult, axis: int, frequency: float, t_from: float) -> dict:
    """Gain and phase of the response of one axis to its command at the drive frequency (least
    squares on sin/cos over whole periods after ``t_from``)."""
    t = r.t[:r.n_valid]
    sel = t >= t_from
    periods = math.floor((t[-1] - t_from) * frequency)
    if periods < 1:
        return {"gain_db": None, "phase_deg": None}
    sel &= t <= t_from + periods / frequency
    w = 2 * math.pi * frequency
    basis = np.column_stack([np.sin(w * t[sel]), np.cos(w * t[sel]), np.ones(sel.sum())])
    cy = np.linalg.lstsq(basis, r.pose()[sel, axis], rcond=None)[0]
    cc = np.linalg.lstsq(basis, r.pose_command()[sel, axis], rcond=None)[0]
    zy, zc = complex(cy[0], cy[1]), complex(cc[0], cc[1])
    h = zy / zc
    return {"gain_db": 20 * math.log10(abs(h)), "phase_deg": math.degrees(math.atan2(h.imag, h.real))}


def _none_metrics(r, st, a):
    return {}


@platform_scenario("hold", "the platform held at a pose (initial equilibrium; drift and leg loads)", [
    T("pose", default="", doc="axis=quantity pairs separated by commas, e.g. 'z=10 in,pitch=5 deg' (default neutral)"),
    Q("rate", "Hz", default=200.0, gt=0.0),
], duration=lambda a: 1.0, metrics=_none_metrics)
def _hold(model, a, opts):
    q0 = parse_pose_text(a["pose"])
    model.hold(q0)
    return _setup(model, q0, opts, a["rate"])


def _step_metrics(r: PlatformResult, st: PlatformSetup, a: dict) -> dict:
    ax, amp, t0 = st.info["axis"], st.info["amplitude"], st.info["start"]
    t = r.t[:r.n_valid]
    y = r.pose()[:, ax] - st.y0[ax]
    after = t >= t0
    frac = y[after] / amp
    i63 = int(np.argmax(frac >= 0.632)) if np.any(frac >= 0.632) else None
    return {"response_time_63": float(t[after][i63] - t0) if i63 is not None else None,
            "overshoot": float(max(np.max(frac) - 1.0, 0.0)),
            "final_value": float(r.pose()[-1, ax])}


@platform_scenario("step", "step of one axis of the pose command", [
    T("axis", default="z", doc="x, y, z, roll, pitch, yaw (or surge, sway, heave)"),
    T("amplitude", default=None, doc="step size: a length for x/y/z, an angle for roll/pitch/yaw (default 1 in or 1 deg)"),
    Q("start", "s", default=0.05, ge=0.0),
    Q("rate", "Hz", default=1000.0, gt=0.0),
], duration=lambda a: 2.0, metrics=_step_metrics)
def _step(model, a, opts):
    ax = axis_index(a["axis"])
    if not 0.0 <= a["start"] < opts["duration"]:
        raise InputError("step.start", a["start"], f"must lie within the simulated time 0 .. {opts['duration']:g} s")
    text = amplitude_text(ax, a["amplitude"], "1 in", "1 deg")
    amp = axis_amplitude(ax, text, "step.amplitude")
    q0 = np.zeros(6)
    d = np.zeros(6)
    d[ax] = amp
    check_reach(model, [q0 + d], text, "step.amplitude")
    model.step(q0, d, a["start"])
    return _setup(model, q0, opts, a["rate"], tstops=[a["start"]], axis=ax, amplitude=amp, start=a["start"])


def _sine_metrics(r: PlatformResult, st: PlatformSetup, a: dict) -> dict:
    return _harmonic(r, st.info["axis"], st.info["frequency"], st.info["settle"])


def _command_frequency_check(model, f: float, field: str) -> None:
    """A command frequency far above the jacks' dynamics asks the solver to resolve a command the
    platform cannot follow: refused beyond ten times the servovalve's natural frequency."""
    f_max = 10.0 * model.channels[0].get("valve_wn") / (2 * math.pi)
    if f > f_max:
        raise InputError(field, f, f"must not exceed {f_max:.4g} Hz, ten times the servovalve's natural frequency: "
                                   "the jacks pass nothing there")


@platform_scenario("sine", "sine of one axis of the pose command about neutral (faded in over one period)", [
    T("axis", default="z"),
    T("amplitude", default=None, doc="a length for x/y/z, an angle for roll/pitch/yaw (default 2 in or 2 deg)"),
    Q("frequency", "Hz", default=0.5, gt=0.0),
    Q("rate", "Hz", default=500.0, gt=0.0),
], duration=lambda a: max(10.0, 4.0 / a["frequency"]), metrics=_sine_metrics)
def _sine(model, a, opts):
    ax = axis_index(a["axis"])
    text = amplitude_text(ax, a["amplitude"], "2 in", "2 deg")
    amp = axis_amplitude(ax, text, "sine.amplitude")
    if not a["frequency"] > 0:
        raise InputError("sine.frequency", a["frequency"], "must be positive")
    _command_frequency_check(model, a["frequency"], "sine.frequency")
    d = np.zeros(6)
    d[ax] = amp
    check_reach(model, [d, -d], text, "sine.amplitude")
    fade = 1.0 / a["frequency"]
    model.sine(np.zeros(6), d, a["frequency"], fade=fade)
    return _setup(model, np.zeros(6), opts, a["rate"], axis=ax, frequency=a["frequency"],
                  settle=min(2 * fade, 0.5 * opts["duration"]))


@platform_scenario("heave-sine", "heave sine about neutral (the platform-heave-sine benchmark): 2 in at 1 Hz", [
    T("amplitude", default="2 in"),
    Q("frequency", "Hz", default=1.0, gt=0.0),
    Q("rate", "Hz", default=500.0, gt=0.0),
], duration=lambda a: 10.0, metrics=_sine_metrics)
def _heave_sine(model, a, opts):
    return _sine(model, {"axis": "z", **a}, opts)


@platform_scenario("chirp", "linear frequency sweep of one axis about neutral", [
    T("axis", default="z"),
    T("amplitude", default=None, doc="a length for x/y/z, an angle for roll/pitch/yaw (default 1 in or 1 deg)"),
    Q("f0", "Hz", default=0.1, ge=0.0),
    Q("f1", "Hz", default=10.0, gt=0.0),
    Q("rate", "Hz", default=1000.0, gt=0.0),
], duration=lambda a: 10.0, metrics=_none_metrics)
def _chirp(model, a, opts):
    _command_frequency_check(model, a["f1"], "chirp.f1")
    _command_frequency_check(model, a["f0"], "chirp.f0")
    ax = axis_index(a["axis"])
    text = amplitude_text(ax, a["amplitude"], "1 in", "1 deg")
    d = np.zeros(6)
    d[ax] = axis_amplitude(ax, text, "chirp.amplitude")
    check_reach(model, [d, -d], text, "chirp.amplitude")
    model.chirp(np.zeros(6), d, a["f0"], a["f1"], opts["duration"])
    return _setup(model, np.zeros(6), opts, a["rate"])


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


def simulate_platform(platform: Platform, name: str, params: dict[str, Any] | None = None, *,
                      duration: float | None = None, rtol: float = 1e-6,
                      model: PlatformModel | None = None, method: str = "rodas5p") -> PlatformResult:
    """Run platform scenario ``name`` with quantity-string ``params`` (``method``: the solver's)."""
    if name not in PLATFORM_SCENARIOS:
        hint = difflib.get_close_matches(name, PLATFORM_SCENARIOS, n=1)
        raise InputError("scenario", name, f"is not a platform scenario{'; did you mean ' + repr(hint[0]) + '?' if hint else ''} "
                                           f"(scenarios: {', '.join(PLATFORM_SCENARIOS)})")
    sc = PLATFORM_SCENARIOS[name]
    args = sc.convert(params or {})
    t_end = duration if duration is not None else sc.duration(args)
    if not (t_end > 0 and math.isfinite(t_end)):
        raise InputError("duration", t_end, "must be a positive time")
    if not 1e-12 <= rtol <= 1e-2:
        raise InputError("rtol", rtol, "must be within 1e-12 .. 1e-2")
    m = (model or PlatformModel.from_platform(platform)).copy()
    check_method(method)
    try:
        return sc.run(m, args, {"duration": t_end, "rtol": rtol, "method": method})
    except InputError as exc:
        # a text parameter (axis, amplitude, pose) read inside the scenario: name it as --set does
        head = exc.field.split(" ", 1)
        key = head[0].lstrip("-")
        if key in {p.name for p in sc.params} and not exc.field.startswith(f"{name}."):
            field = f"{name}.{key}" + (f" ({head[1]})" if len(head) > 1 else "")
            raise InputError(field, exc.value, exc.expected) from None
        raise


# the fault cases (seed 000 §1.3, §7.2: hydroservo.platform.faults) register themselves here; imported last because they use
# this module's decorator
import hydroservo.platform.faults  # noqa: E402,F401
