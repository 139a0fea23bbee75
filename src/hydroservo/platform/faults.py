"""Safety and fault scenarios of the coupled six-leg platform (seed 000 §1.3, §7.2).

* ``power-failure`` -- seed 000 §1.3: "in the case of electrical power failure, the rod end of
  every servojack is connected to system pressure [by a solenoid valve] ... the cap end is
  connected to return through a metering orifice preset to control the rate of retraction";
  the servovalves lose their current and sit at their small mechanical bias, the pumps stop
  and the accumulators carry the supply.  All six jacks retract together and the platform
  settles on its bottom cushions and stops.  Every component equation is the single-channel
  model's (simulation.channel_model, parameters ``pf_time`` ...); this module only switches
  it on for every leg and measures the descent.
* ``jack-bottomed`` -- seed 000 §7.2: "a twisting load, which occurs if one actuator is
  bottomed while another moves".  One leg's position command goes to the bottom of its
  stroke (and a little beyond, so that the loop holds it on its stop) while the other five
  follow a pose command; the platform then moves on the five-leg manifold about the bottomed
  jack.
* ``runaway`` -- seed 000 §1.3 ("in the event of servovalve runaway"): one leg's servovalve
  driven hard-over at full current while the other five hold their pose; the jack crosses
  its stroke at full valve flow into its cushion and stop, and the five holding jacks resist.

The two fault cases are judged against the actuator design's structural limits from the
foundation calculations (:func:`structural_limits`: the rod's allowable load at the
required safety factor, the stepped column's critical load over that factor, the cylinder
body's allowable pressure and the tie-rod joint's separation pressure).

Per-leg overrides use the channel model's own command types, not a change of the platform
equations: the platform right-hand side writes the inverse-kinematics command of every leg
into ``cmd_ext`` / ``cmd_ext_vel`` / ``cmd_ext_acc`` (its work area) each call, and a leg whose
``cmd_type`` is a table (``CMD_TABLE``) reads its command from its own ``cmd_table_t`` /
``cmd_table_x`` instead, which the platform leaves alone.  The runaway leg's table steps its
position command by ten strokes, so its loop error saturates the current amplifier (the
valve's current is then the amplifier limit ``max_current``, or the ``current`` parameter)
for as long as the run lasts: the hard-over of a failed feedback or command, with the rest of
the channel (valve dynamics, threshold, cushions, relief valves) unchanged.
"""

from __future__ import annotations

import math

import numpy as np

from hydroservo import units
from hydroservo.calcs.registry import N, Q, T
from hydroservo.calcs.safety import retraction_cap_pressure
from hydroservo.calcs.safety import retraction_velocity as orifice_retraction_velocity
from hydroservo.calcs.valve import edge_opening
from hydroservo.analysis.limits import structural_limits
from hydroservo.errors import InputError
from hydroservo.platform import dynamics_layout as D
from hydroservo.platform import kinematics as K
from hydroservo.platform.dynamics import PlatformModel, PlatformResult
from hydroservo.platform.scenario_registry import (
    amplitude_text,
    axis_amplitude,
    axis_index,
    parse_pose_text,
    platform_scenario,
)
from hydroservo.simulation import layout as CL
from hydroservo.simulation.channel import Channel
from hydroservo.simulation.scenario_base import Setup
from hydroservo.simulation.scenarios import output_grid

#: display units of the metrics these scenarios add (for the CLI's table)
FAULT_METRIC_UNITS = {
    "retraction_velocity": "m/s", "retraction_velocity_min": "m/s", "retraction_velocity_max": "m/s",
    "retraction_velocity_quasi_static": "m/s", "settling_time": "s", "descent": "m", "final_height": "m",
    "peak_pilot_acceleration_g": "", "peak_compressive_leg_force": "N", "peak_tensile_leg_force": "N",
    "peak_fault_leg_force": "N", "peak_cushion_pressure": "Pa", "peak_cap_pressure": "Pa",
    "limit_rod_allowable_load": "N", "limit_column_allowable_load": "N", "limit_cylinder_allowable_pressure": "Pa",
    "limit_tie_rod_separation_pressure": "Pa", "limit_rod_tensile_allowable_load": "N",
    "margin_rod_tensile_allowable_load": "", "margin_rod_allowable_load": "", "margin_column_allowable_load": "",
    "margin_cylinder_allowable_pressure": "", "margin_tie_rod_separation_pressure": "", "structural_pass": "",
    "fault_leg_travel": "m", "peak_fault_leg_velocity": "m/s", "peak_pose_deviation_rotation": "rad",
    "peak_pose_deviation_translation": "m",
}


# --- closed forms --------------------------------------------------------------------------


def quasi_static_retraction_velocity(channel: Channel, leg_force: float, supply_pressure: float | None = None) -> float:
    """Steady power-failure retraction velocity of one jack carrying the axial load
    ``leg_force`` (N, + compression, the platform's weight share: kinematics.static_leg_forces)
    at ``supply_pressure`` (default the channel's setting; with accumulators after the pumps
    stop, the pressure they hold at that moment).

    Source: seed 000 §1.3 with the force balance and orifice law of ``calcs.safety``
    (``metering_orifice``): p1 A1 + F_f = p2 A2 + W with the rod end at supply (p2 = p_s,
    the solenoid valve's drop neglected) and the cap flow A1 v leaving through the metering
    orifice, Cd A0 sqrt(2 (p1 - p_r) / rho), and the other cap-end paths of the channel model:
    the bearing drain and piston leakage, the servovalve's laminar null leakage (A->T out, P->A
    in) and its A->T edge opened by the mechanical bias (the terms ``Channel.from_design``
    counts when it sizes the orifice).  Friction F_f = Coulomb + viscous v (the Stribeck
    excess has decayed at the retraction speed; assumption), solved by fixed-point iteration.
    Assumptions: quasi-static (no acceleration of the payload, the supply pressure steady over
    the time the payload takes to follow it)."""
    g = channel.get
    a1, a2 = g("area_cap"), g("area_rod")
    ps = g("supply_pressure") if supply_pressure is None else supply_pressure
    pr, rho = g("return_pressure"), g("density")
    sf = channel.design.safety
    cd = sf.discharge_coefficient if sf is not None else 1.0
    area = g("meter_coef") / (cd * math.sqrt(2.0 / rho))
    bias_open = float(edge_opening(-g("pf_bias"), g("lap_at")))
    v = 0.0
    for _ in range(50):
        fric = g("coulomb") + g("viscous") * v
        p1 = retraction_cap_pressure(ps, a2, a1, leg_force, fric)
        dp = max(p1 - pr, 0.0)
        other = (g("leak_ext_cap") * dp + g("leak_int") * (p1 - ps) + g("leak_coef") * (dp - (ps - p1))
                 + g("k_land") * bias_open * math.sqrt(dp))
        v_new = orifice_retraction_velocity(area, a1, p1, pr, cd, rho) + other / a1
        if abs(v_new - v) < 1e-12:
            break
        v = v_new
    return v_new


def structural_checks(r: PlatformResult) -> dict:
    """Peak leg loads and chamber pressures of a run against :func:`structural_limits` of each
    leg's actuator: per limit ``limit_<name>`` and ``margin_<name>`` (limit / peak; the check
    passes at margin >= 1), and ``structural_pass`` (1 when every check passes, else 0)."""
    f = r.leg("force")
    comp = np.max(f, axis=0)                          # + compression (pushes the platform away)
    tens = np.max(-f, axis=0)
    pres = np.max(np.stack([r.leg(n) for n in ("p1", "p2", "p1l", "p2l")]), axis=(0, 1))
    m: dict = {}
    ok = True
    limits = [structural_limits(d) for d in _unique_designs(r.model)]
    for name, peak_kind in (("rod_allowable_load", "force"), ("column_allowable_load", "force"),
                            ("rod_tensile_allowable_load", "tension"),
                            ("cylinder_allowable_pressure", "pressure"), ("tie_rod_separation_pressure", "pressure")):
        vals = [lim[name]["value"] for lim in limits if name in lim]
        if not vals:
            continue
        limit = min(vals)
        peak = float(np.max(comp) if peak_kind == "force" else np.max(tens) if peak_kind == "tension" else np.max(pres))
        margin = limit / peak if peak > 0 else None  # no load of that kind
        m[f"limit_{name}"] = limit
        m[f"margin_{name}"] = margin
        ok &= margin is None or margin >= 1.0
    m["structural_pass"] = 1.0 if ok else 0.0
    return m


def _unique_designs(model: PlatformModel):
    seen, out = set(), []
    for d in model.platform.actuators:
        if id(d) not in seen:
            seen.add(id(d))
            out.append(d)
    return out


# --- helpers ---------------------------------------------------------------------------------


def _leg_index(value: float, field: str = "leg") -> int:
    if not (float(value).is_integer() and 1 <= value <= D.N_LEGS):
        raise InputError(field, value, f"must be a leg number 1 .. {D.N_LEGS}")
    return int(value) - 1


def _leg_position(model: PlatformModel, q, leg: int) -> float:
    """The leg's piston position (from full retraction) at pose q: what the platform's inverse
    kinematics commands it (dynamics_model._leg_commands)."""
    return float(K.inverse(model.platform, q)[leg] - model.p[D.PP_LMIN + leg])


def leg_command_table(model: PlatformModel, leg: int, t, x) -> None:
    """Give one leg its own position command (time series ``t``, positions ``x`` from full
    retraction, linearly interpolated, held beyond its ends) instead of the pose command's
    inverse kinematics: the channel's table command (layout.CMD_TABLE), which the platform's
    right-hand side does not overwrite."""
    t = np.asarray(t, float)
    x = np.asarray(x, float)
    if len(t) < 2 or np.any(np.diff(t) <= 0) or len(x) != len(t) or len(t) > CL.MAX_TABLE:
        raise InputError("leg command table", f"{len(t)} rows", "needs 2 .. MAX_TABLE rows with increasing time")
    n = len(t)
    blk_t = np.zeros(CL.MAX_TABLE)
    blk_x = np.zeros(CL.MAX_TABLE)
    blk_t[:n], blk_x[:n] = t, x
    model.set_channel("cmd_table_t", blk_t, legs=[leg])
    model.set_channel("cmd_table_x", blk_x, legs=[leg])
    model.set_channel("n_cmd_table", n, legs=[leg])
    model.set_channel("cmd_type", CL.CMD_TABLE, legs=[leg])


def _check_time(name: str, value: float, t_end: float) -> None:
    if not 0.0 <= value < t_end:
        raise InputError(name, value, f"must lie within the simulated time 0 .. {t_end:g} s")


def _pilot_metrics(r: PlatformResult) -> dict:
    pilot = r.model.platform.pilot
    if pilot is None:
        return {}
    fs, _ = r.point_kinematics(pilot)
    peak = float(np.max(np.linalg.norm(fs - fs[0], axis=1)))  # change of specific force from the initial rest
    return {"peak_pilot_acceleration": peak, "peak_pilot_acceleration_g": peak / r.model.platform.gravity}


# --- power failure -----------------------------------------------------------------------


def _power_failure_metrics(r: PlatformResult, st: Setup, a: dict) -> dict:
    """Descent velocities (median over the middle half of each leg's travel to its cap cushion,
    after the transient of the first second), the quasi-static closed form at the same samples,
    settling (every leg below 1 mm/s for good), descent and the pilot's acceleration."""
    t = r.t[:r.n_valid]
    tf = st.info["fail_time"]
    after = t >= tf
    v = r.leg("velocity")
    L = r.leg("length")
    lmin = r.model.p[D.PP_LMIN:D.PP_LMIN + 6]
    x = L - lmin
    x0 = x[0]
    # steady descent: the middle half of each leg's travel from its start to the cap cushion
    q = r.pose()
    ps = r.leg("ps")  # the supply the rod ends see (the accumulators' pressure once the pumps stop)
    vel, vq = [], []
    steady = t >= tf + 1.0
    for i in range(D.N_LEGS):
        xe = r.model.channels[i].get("cushion_len_cap")
        lo, hi = xe + 0.25 * (x0[i] - xe), x0[i] - 0.25 * (x0[i] - xe)
        sel = steady & (x[:, i] >= lo) & (x[:, i] <= hi)
        vel.append(float(np.median(-v[sel, i])) if sel.any() else math.nan)
        rows = np.nonzero(sel)[0]
        w = [K.static_leg_forces(r.model.platform, q[j])[i] for j in rows]
        vq.append(float(np.median([quasi_static_retraction_velocity(r.model.channels[i], float(wj), float(ps[j, i]))
                                   for wj, j in zip(w, rows)])) if w else math.nan)
    vel, vq = np.array(vel), np.array(vq)
    moving = np.nonzero(after & (np.max(np.abs(v), axis=1) > 1e-3))[0]
    settled = float(t[moving[-1]] - tf) if moving.size and moving[-1] < len(t) - 1 else None
    m = {"retraction_velocity": float(np.nanmean(vel)) if np.isfinite(vel).any() else None,
         "retraction_velocity_min": float(np.nanmin(vel)) if np.isfinite(vel).any() else None,
         "retraction_velocity_max": float(np.nanmax(vel)) if np.isfinite(vel).any() else None,
         "retraction_velocity_quasi_static": float(np.nanmean(vq)) if np.isfinite(vq).any() else None,
         "settling_time": settled, "descent": float(q[0, 2] - q[-1, 2]), "final_height": float(q[-1, 2]),
         "peak_cap_pressure": float(np.max(r.leg("p1")))}
    return m | _pilot_metrics(r)


@platform_scenario("power-failure", "seed 000 §1.3: loss of power, all six jacks retract through their metering "
                   "orifices and the platform settles on its cushions", [
                       T("pose", default="", doc="pose held before the failure, e.g. 'z=10 in' (default neutral)"),
                       Q("fail_time", "s", default=0.2, ge=0.0),
                       Q("rate", "Hz", default=100.0, gt=0.0),
                   ], duration=lambda a: 25.0, metrics=_power_failure_metrics, units=FAULT_METRIC_UNITS)
def _power_failure(model: PlatformModel, a: dict, opts: dict) -> Setup:
    t_end = opts["duration"]
    _check_time("power-failure.fail_time", a["fail_time"], t_end)
    q0 = parse_pose_text(a["pose"])
    model.hold(q0)
    y0 = model.equilibrium(q0)
    model.set_channel("pf_time", a["fail_time"])
    return Setup(model, y0, t_end, output_grid(t_end, a["rate"]), [a["fail_time"]] if a["fail_time"] > 0 else None,
                 opts["rtol"], info={"fail_time": a["fail_time"]})


# --- fault cases ------------------------------------------------------------------------------


def _fault_metrics(r: PlatformResult, st: Setup, a: dict) -> dict:
    k = st.info["leg"]
    t = r.t[:r.n_valid]
    f = r.leg("force")
    x = r.leg("length")[:, k]
    q = r.pose()
    dev = q - r.pose_command()
    cush = []
    for i in range(D.N_LEGS):  # the trapped chamber's pressure while its spear is in
        for name, area in (("p1", "cushion_area_cap"), ("p2", "cushion_area_rod")):
            inside = r.leg(area)[:, i] < r.model.channels[i].get("port_coef") / max(
                r.model.channels[i].get("cushion_cd_coef"), 1e-300) * (1 - 1e-9)
            if inside.any():
                cush.append(float(np.max(r.leg(name)[inside, i])))
    after = t >= st.info["fault_time"]
    m = {"peak_compressive_leg_force": float(np.max(f)), "peak_tensile_leg_force": float(max(-np.min(f), 0.0)),
         "peak_fault_leg_force": float(np.max(np.abs(f[:, k]))),
         "peak_cushion_pressure": max(cush) if cush else None,
         "peak_cap_pressure": float(np.max(r.leg("p1"))),
         "fault_leg_travel": float(x[-1] - x[0]),
         "peak_fault_leg_velocity": float(np.max(np.abs(r.leg("velocity")[after, k]))) if after.any() else 0.0,
         "peak_pose_deviation_translation": float(np.max(np.linalg.norm(dev[:, :3], axis=1))),
         "peak_pose_deviation_rotation": float(np.max(np.abs(dev[:, 3:])))}
    return m | _pilot_metrics(r) | structural_checks(r)


@platform_scenario("jack-bottomed", "seed 000 §7.2: one jack driven to the bottom of its stroke and held on its stop "
                   "while the other five follow a pose sine (the twisting-load case)", [
                       N("leg", default=1, doc="the bottomed leg, 1 .. 6"),
                       Q("start", "s", default=0.2, ge=0.0, doc="when the leg's command starts for the bottom"),
                       Q("approach_velocity", "m/s", default=units.parse("6 in/s", "m/s", "approach_velocity"), gt=0.0,
                         doc="rate of the leg's command ramp to the bottom"),
                       Q("depth", "m", default=0.0,
                         doc="command this far beyond the stroke end (> 0 presses the jack onto its stop)"),
                       T("axis", default="pitch", doc="axis of the pose sine the other legs follow"),
                       T("amplitude", default=None, doc="amplitude of that sine (default 3 deg, or 3 in on x/y/z)"),
                       Q("frequency", "Hz", default=0.5, gt=0.0),
                       Q("rate", "Hz", default=200.0, gt=0.0),
                   ], duration=lambda a: a["start"] + 0.7 / max(a["approach_velocity"], 1e-6) + 1.0 + 2.0 / a["frequency"]
                   if a["frequency"] > 0 else 1.0, metrics=_fault_metrics,
                   units=FAULT_METRIC_UNITS)
def _jack_bottomed(model: PlatformModel, a: dict, opts: dict) -> Setup:
    t_end = opts["duration"]
    k = _leg_index(a["leg"], "jack-bottomed.leg")
    _check_time("jack-bottomed.start", a["start"], t_end)
    if not a["approach_velocity"] > 0:
        raise InputError("jack-bottomed.approach_velocity", a["approach_velocity"], "must be a positive velocity")
    if not a["frequency"] > 0:
        raise InputError("jack-bottomed.frequency", a["frequency"], "must be positive")
    if not 0.0 <= a["depth"] < model.channels[k].get("cushion_len_cap"):
        raise InputError("jack-bottomed.depth", a["depth"], "must lie between 0 and the cap cushion length")
    ax = axis_index(a["axis"])
    amp = np.zeros(6)
    amp[ax] = axis_amplitude(ax, amplitude_text(ax, a["amplitude"], "3 in", "3 deg"), "jack-bottomed.amplitude")
    q0 = np.zeros(6)
    x_hold = _leg_position(model, q0, k)
    x_bot = -a["depth"]
    t_bot = a["start"] + (x_hold - x_bot) / a["approach_velocity"]
    t_sine = t_bot + 0.5
    if t_sine >= t_end:
        raise InputError("duration", t_end, f"must exceed {t_sine:.3g} s: the leg reaches the bottom at {t_bot:.3g} s")
    leg_command_table(model, k, [0.0, a["start"], t_bot, t_end + 1.0], [x_hold, x_hold, x_bot, x_bot])
    model.sine(q0, amp, a["frequency"], t0=t_sine, fade=1.0 / a["frequency"])
    y0 = model.equilibrium(q0)
    return Setup(model, y0, t_end, output_grid(t_end, a["rate"]), [a["start"], t_bot, t_sine], opts["rtol"],
                 info={"leg": k, "fault_time": a["start"], "bottom_time": t_bot, "sine_start": t_sine})


@platform_scenario("runaway", "seed 000 §1.3: one jack's servovalve hard-over at full current while the other five "
                   "hold; cushion, stop and structural loads", [
                       N("leg", default=1, doc="the runaway leg, 1 .. 6"),
                       T("direction", choices=("extend", "retract"), default="extend"),
                       N("current", default=None, doc="valve current as a fraction of rated (default: the "
                                                      "amplifier limit, max_current / rated_current)"),
                       T("pose", default="", doc="pose held, e.g. 'z=5 in' (default neutral)"),
                       Q("start", "s", default=0.2, ge=0.0),
                       Q("rate", "Hz", default=1000.0, gt=0.0),
                   ], duration=lambda a: 3.0, metrics=_fault_metrics, units=FAULT_METRIC_UNITS)
def _runaway(model: PlatformModel, a: dict, opts: dict) -> Setup:
    t_end = opts["duration"]
    k = _leg_index(a["leg"], "runaway.leg")
    _check_time("runaway.start", a["start"], t_end)
    if a["direction"] not in ("extend", "retract"):
        raise InputError("runaway.direction", a["direction"], "must be 'extend' or 'retract'")
    ch = model.channels[k]
    if a["current"] is not None:
        if not 0.0 < a["current"] <= ch.get("max_current") / ch.get("rated_current") + 1e-12:
            raise InputError("runaway.current", a["current"],
                             f"must be a fraction of rated current in (0, {ch.get('max_current') / ch.get('rated_current'):g}] "
                             "(the amplifier limit)")
        model.set_channel("max_current", a["current"] * ch.get("rated_current"), legs=[k])
    q0 = parse_pose_text(a["pose"])
    model.hold(q0)
    x_hold = _leg_position(model, q0, k)
    sign = 1.0 if a["direction"] == "extend" else -1.0
    ts = a["start"]
    jump = 10.0 * ch.get("stroke")  # loop error far beyond the stroke: the amplifier saturates throughout
    leg_command_table(model, k, [0.0, ts, ts + 1e-6, t_end + 1.0], [x_hold, x_hold, x_hold + sign * jump,
                                                                    x_hold + sign * jump])
    y0 = model.equilibrium(q0)
    return Setup(model, y0, t_end, output_grid(t_end, a["rate"]), [ts, ts + 1e-6], opts["rtol"],
                 info={"leg": k, "fault_time": ts})


# --- figure ----------------------------------------------------------------------------------


def plot_fault_result(r: PlatformResult, path: str) -> str:
    """Leg strokes and velocities, leg forces with the structural limits, chamber pressures
    and the pilot's specific force of a power-failure or fault run (matplotlib, as
    platform.plots.plot_platform_result)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t = r.t[:r.n_valid]
    lmin = r.model.p[D.PP_LMIN:D.PP_LMIN + 6]
    x = r.leg("length") - lmin
    v = r.leg("velocity")
    fig, axs = plt.subplots(5, 1, figsize=(9, 12), sharex=True)
    for i in range(D.N_LEGS):
        axs[0].plot(t, x[:, i] / 0.0254, color=f"C{i}", label=f"leg {i + 1}")
        axs[1].plot(t, v[:, i] / 0.0254, color=f"C{i}")
    axs[0].set_ylabel("piston position [in]\n(from full retraction)")
    axs[0].legend(ncol=6, fontsize=7)
    axs[1].set_ylabel("leg velocity [in/s]")
    f = r.leg("force")
    for i in range(D.N_LEGS):
        axs[2].plot(t, f[:, i] / 4.4482216152605, color=f"C{i}")
    lims = structural_limits(r.model.platform.actuators[0])
    for name, style, sgn in (("rod_allowable_load", "--", 1), ("column_allowable_load", ":", 1),
                             ("rod_tensile_allowable_load", "-.", -1)):
        if name in lims and (sgn > 0 or np.min(f) < -0.5 * lims[name]["value"]):
            axs[2].axhline(sgn * lims[name]["value"] / 4.4482216152605, color="#d62728", ls=style, lw=0.9,
                           label=lims[name]["label"])
    axs[2].set_ylabel("leg force [lbf]\n(+ compression)")
    axs[2].legend(fontsize=7, loc="best")
    for name, style in (("p1", "-"), ("p2", "--")):
        pv = r.leg(name)
        for i in range(D.N_LEGS):
            axs[3].plot(t, pv[:, i] / 6894.757293168, style, color=f"C{i}", lw=0.8)
    for name, style in (("cylinder_allowable_pressure", "-."), ("tie_rod_separation_pressure", ":")):
        if name in lims:
            axs[3].axhline(lims[name]["value"] / 6894.757293168, color="#d62728", ls=style, lw=0.9,
                           label=lims[name]["label"])
    axs[3].set_ylabel("chamber pressure [psi]\n(cap -, rod --)")
    axs[3].legend(fontsize=7, loc="best")
    if r.model.platform.pilot is not None:
        fs, _ = r.point_kinematics(r.model.platform.pilot)
        g = r.model.platform.gravity
        d = fs - fs[0]
        for kk, name in enumerate(("fx", "fy", "fz")):
            axs[4].plot(t, d[:, kk] / g, label=f"{name} change")
        axs[4].plot(t, np.linalg.norm(d, axis=1) / g, "k", lw=0.8, label="magnitude")
        axs[4].set_ylabel("pilot specific force\nchange [g]")
        axs[4].legend(ncol=4, fontsize=7)
    axs[4].set_xlabel("time [s]")
    axs[0].set_title(f"{r.title}: {r.scenario}")
    for ax in axs:
        ax.grid(True, alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path

#: the scenarios of this module (plotted with plot_fault_result by the CLI)
FAULT_SCENARIOS = ("power-failure", "jack-bottomed", "runaway")
