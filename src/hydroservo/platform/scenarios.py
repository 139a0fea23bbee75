"""The built-in scenarios of the coupled six-leg platform, and running any registered one
(``hydroservo platform simulate``).

Each scenario (hold, step, sine, heave-sine, chirp here; the fault cases of
:mod:`hydroservo.platform.faults`) registers in :mod:`hydroservo.platform.scenario_registry`,
starts from the equilibrium at the initial pose and computes its metrics from the
:class:`PlatformResult`.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from hydroservo.calcs.registry import Q, T
from hydroservo.errors import InputError
from hydroservo.platform.dynamics import PlatformModel, PlatformResult
from hydroservo.platform.geometry import Platform
from hydroservo.platform.scenario_registry import (
    COMMON_METRIC_UNITS,
    PLATFORM_SCENARIOS,
    amplitude_text,
    axis_amplitude,
    axis_index,
    check_reach,
    parse_pose_text,
    platform_scenario,
)
from hydroservo.simulation.scenario_base import Setup, find_scenario
from hydroservo.simulation.scenarios import output_grid
from hydroservo.simulation.solver import check_method

def _setup(model: PlatformModel, q0, opts, rate, tstops=None, **info) -> Setup:
    y0 = model.equilibrium(q0)
    return Setup(model, y0, opts["duration"], output_grid(opts["duration"], rate), tstops, opts["rtol"], info=info)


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


def _step_metrics(r: PlatformResult, st: Setup, a: dict) -> dict:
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
], duration=lambda a: 2.0, metrics=_step_metrics, units={"final_value": ""})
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


def _sine_metrics(r: PlatformResult, st: Setup, a: dict) -> dict:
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


def metric_units() -> dict[str, str]:
    """Display unit of every metric a platform scenario returns: those of
    ``common_metrics``, the channel's (simulation.run) and each registered scenario's
    (the fault cases' included: they register when this module is imported)."""
    from hydroservo.simulation.run import METRIC_UNITS

    out = {**METRIC_UNITS, **COMMON_METRIC_UNITS}
    for sc in PLATFORM_SCENARIOS.values():
        out.update(sc.units)
    return out


def simulate_platform(platform: Platform, name: str, params: dict[str, Any] | None = None, *,
                      duration: float | None = None, rtol: float = 1e-6,
                      model: PlatformModel | None = None, method: str = "rodas5p") -> PlatformResult:
    """Run platform scenario ``name`` with quantity-string ``params`` (``method``: the solver's)."""
    sc = find_scenario(PLATFORM_SCENARIOS, name, "platform scenario")
    args = sc.convert(params or {})
    t_end = sc.run_length(args, duration, rtol)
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


# the fault cases of seed 000 §1.3 and §7.2 register after the built-in scenarios (the order of the listings)
from hydroservo.platform import faults  # noqa: E402,F401
