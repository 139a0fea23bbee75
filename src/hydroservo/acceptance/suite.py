"""The acceptance-test suite of a motion platform (AGARD-AR-144 style; seed 000 §2.1, §7).

Each test runs the full nonlinear coupled simulation (acceptance.runs), measures with the
signal analysis of acceptance.signals and returns a :class:`TestResult`: numbers,
limits and pass / fail where a limit exists (``passed = None`` where the test only
measures).  Each test registers with a headline: one line of its main numbers, which
``hydroservo platform test`` prints beside the verdict.  Names:

``excursion``, ``describing-function``, ``noise``, ``turnaround-bump``, ``hysteresis``,
``threshold``, ``latency``, ``leg-balance``, ``omct``, ``envelope``, ``requirements``.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from hydroservo.acceptance import runs as R
from hydroservo.acceptance import signals as S
from hydroservo.design.acceptance import AcceptanceConfig
from hydroservo.errors import InputError, did_you_mean
from hydroservo.platform import kinematics as K
from hydroservo.platform.dynamics import PlatformModel
from hydroservo.simulation import layout as CL
from hydroservo.units import G_N



@dataclass
class TestResult:
    name: str
    passed: bool | None
    metrics: dict
    limits: dict = field(default_factory=dict)
    notes: list[str] = field(default_factory=list)
    wall_time: float = 0.0
    series: dict = field(default_factory=dict, repr=False)   # data for plots (not in JSON)

    def as_dict(self) -> dict:
        return {"name": self.name, "passed": self.passed, "metrics": _clean(self.metrics), "limits": _clean(self.limits),
                "notes": self.notes, "wall_time": self.wall_time}

    def headline(self) -> str:
        """One line of the test's main numbers (its registered headline); the notes where it
        measured nothing (a test that could not run)."""
        if not self.metrics:
            return "; ".join(self.notes)
        hl = HEADLINES.get(self.name)
        return hl(self.metrics) if hl is not None else ""


def _clean(v):
    if isinstance(v, dict):
        return {k: _clean(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [_clean(x) for x in v]
    if isinstance(v, np.ndarray):
        return _clean(v.tolist())
    if isinstance(v, (np.floating, np.integer)):
        v = v.item()
    if isinstance(v, float) and not math.isfinite(v):
        return None
    return v


@dataclass
class Context:
    model: PlatformModel
    config: AcceptanceConfig
    quick: bool = False
    _limits: R.AxisLimits | None = None
    cache: dict = field(default_factory=dict)

    @property
    def limits(self) -> R.AxisLimits:
        if self._limits is None:
            self._limits = R.axis_limits(self.model)
        return self._limits

    @property
    def axes(self) -> list[int]:
        return [2, 4] if self.quick else list(range(6))


TESTS: dict[str, Callable[[Context], TestResult]] = {}
#: test name -> its headline: the result's metrics -> one line of its main numbers
HEADLINES: dict[str, Callable[[dict], str]] = {}


def acceptance_test(name: str, headline: Callable[[dict], str] | None = None):
    """Register a test under ``name`` with the ``headline`` of its metrics."""
    def deco(fn):
        TESTS[name] = fn
        if headline is not None:
            HEADLINES[name] = headline
        return fn

    return deco


def _g4(v) -> str:
    return "-" if v is None else f"{v:.4g}"


def _both(ok: list[bool | None]) -> bool | None:
    ok = [o for o in ok if o is not None]
    return all(ok) if ok else None


# --- excursion, velocity, acceleration --------------------------------------------------

def _excursion_headline(m: dict) -> str:
    return "excursion x,y,z " + ", ".join(f"{v:.3f}" for v in m["excursion"][:3]) + " m"


@acceptance_test("excursion", _excursion_headline)
def excursion(ctx: Context) -> TestResult:
    """Single-axis excursion (kinematics), velocity and acceleration (legs' valve flow and
    stall force) from neutral; pass / fail against the configured minimums."""
    lim = ctx.limits
    cfg = ctx.config
    metrics = {"excursion": lim.excursion, "velocity": lim.velocity, "acceleration": lim.acceleration,
               "axes": list(K.AXES)}
    limits, checks = {}, []
    for key, arr, vals in (("min_excursion", lim.excursion, cfg.min_excursion), ("min_velocity", lim.velocity, cfg.min_velocity),
                           ("min_acceleration", lim.acceleration, cfg.min_acceleration)):
        if vals is not None:
            limits[key] = list(vals)
            checks.append(bool(np.all(arr[:len(vals)] >= np.asarray(vals))))
    return TestResult("excursion", _both(checks), metrics, limits,
                      notes=["velocity: loaded extension speed of the open valve; acceleration: legs at their stall "
                             "forces (quasi-static, inverse dynamics)"])


def _envelope_headline(m: dict) -> str:
    b, seed = m["breakpoints"]["z"], m["seed_breakpoints"]
    return (f"heave: travel->velocity {b['travel_to_velocity']:.2f} Hz, velocity->acceleration "
            f"{b['velocity_to_acceleration']:.2f} Hz (seed {seed['travel_to_velocity']:g} / {seed['velocity_to_acceleration']:g} Hz)")


@acceptance_test("envelope", _envelope_headline)
def envelope(ctx: Context) -> TestResult:
    """Performance envelope versus frequency (seed 000 §7.1): the largest sine amplitude is set by
    the travel, then the velocity, then the acceleration; the two breakpoint frequencies per axis
    (the seed: travel to 0.08 Hz, velocity 0.08 - 1.2 Hz, acceleration above)."""
    lim = ctx.limits
    f = np.logspace(-2, 1.5, 40)
    curves = {a: [lim.amplitude(k, fi) for fi in f] for k, a in enumerate(K.AXES)}
    bps = {a: lim.breakpoints(k) for k, a in enumerate(K.AXES)}
    # a spot check on the nonlinear model: heave at the velocity-limited corner follows its command
    fz = math.sqrt(bps["z"][0] * bps["z"][1])
    amp = 0.8 * lim.amplitude(2, fz)
    r, t0 = R.sine_run(ctx.model, 2, amp, fz, periods=1 if ctx.quick else 2)
    fr = S.frequency_response(r.t[:r.n_valid], r.pose_command()[:, 2], r.pose()[:, 2], fz, t0)
    metrics = {"breakpoints": {a: {"travel_to_velocity": v[0], "velocity_to_acceleration": v[1]} for a, v in bps.items()},
               "seed_breakpoints": {"travel_to_velocity": 0.08, "velocity_to_acceleration": 1.2},
               "check_heave": {"frequency": fz, "amplitude": amp, "gain_db": fr["gain_db"], "phase_deg": fr["phase_deg"]}}
    return TestResult("envelope", None, metrics, series={"frequency": f, "curves": curves})


# --- describing function ------------------------------------------------------------------

def _describing_function_headline(m: dict) -> str:
    return "gain spread across amplitudes " + ", ".join(f"{k} {v:.2f} dB" for k, v in m["gain_spread_db"].items())


@acceptance_test("describing-function", _describing_function_headline)
def describing_function(ctx: Context) -> TestResult:
    """Gain and phase of measured versus commanded acceleration per axis at two or more
    amplitudes (fractions of the axis's largest amplitude at each frequency), faded sines
    analysed over whole periods (AGARD-AR-144 §3)."""
    cfg = ctx.config
    freqs = list(cfg.df_frequencies)[: (3 if ctx.quick else None)]
    out = {}
    for k in ctx.axes:
        rows = []
        for frac in cfg.df_amplitudes:
            for f in freqs:
                amp = frac * ctx.limits.amplitude(k, f)
                r, t0 = R.sine_run(ctx.model, k, amp, f, periods=2 if ctx.quick else 3)
                t = r.t[:r.n_valid]
                _, _, qdd = R.command_history(r.model, t)
                fr = S.frequency_response(t, qdd[:, k], R.axis_acceleration(r, k), f, t0)
                rows.append({"amplitude_fraction": frac, "amplitude": amp, "frequency": f, **fr})
        out[K.AXES[k]] = rows
    # amplitude dependence (the describing function's nonlinearity): gain spread across amplitudes
    spread = {}
    for ax, rows in out.items():
        by_f: dict[float, list[float]] = {}
        for row in rows:
            by_f.setdefault(row["frequency"], []).append(row["gain_db"])
        spread[ax] = max(max(v) - min(v) for v in by_f.values())
    return TestResult("describing-function", None, {"axes": out, "gain_spread_db": spread})


# --- noise and turn-around bump -----------------------------------------------------------

def _noise_runs(ctx: Context) -> dict:
    if "noise" in ctx.cache:
        return ctx.cache["noise"]
    cfg = ctx.config
    f = cfg.noise_frequency
    res = {}
    pilot = ctx.model.platform.pilot
    drive = None
    if cfg.noise_command == "drive":
        from hydroservo.cueing.platform_run import platform_cueing

        drive = platform_cueing(ctx.model.platform).drive
    for k in ctx.axes:
        rows = []
        for frac in cfg.noise_amplitudes[: (1 if ctx.quick else None)]:
            # a fraction of the excursion, kept inside the velocity / acceleration limits at f
            amp = min(frac * ctx.limits.excursion[k], 0.9 * ctx.limits.amplitude(k, f))
            r, t0 = R.sine_run(ctx.model, k, amp, f, periods=2, rate=1000.0, drive=drive)
            t = r.t[:r.n_valid]
            a = R.axis_acceleration(r, k)
            na = S.noise_analysis(t, a, f, t0)
            # the five non-driven axes (seed §7.1: peak noise "in both the driven axes and the five
            # non-driven axis"): m/s^2 for x, y, z, rad/s^2 for roll, pitch, yaw
            cross = {K.AXES[j]: float(np.max(np.abs(R.axis_acceleration(r, j)[t >= t0]))) for j in range(6) if j != k}
            row = {"amplitude": amp, "peak_velocity": amp * 2 * math.pi * f, "noise_rms": na["noise_rms"],
                   "noise_peak": na["noise_peak"], "noise_ratio": na["noise_ratio"],
                   "non_driven_peak_acceleration": cross}
            if pilot is not None:
                fs, _ = r.point_kinematics(pilot)
                pk = 0.0
                for j in range(3):
                    pk = max(pk, S.noise_analysis(t, fs[:, j], f, t0)["noise_peak"])
                row["pilot_noise_peak"] = pk
            # the turn-around bump: the largest residual within 5 % of a period of a velocity reversal
            v = r.pose_rate()[:, k]
            tt = na["t"]
            rev = tt[np.nonzero(np.diff(np.sign(np.interp(tt, t, v))))[0]]
            near = np.zeros(len(tt), bool)
            for tr in rev:
                near |= np.abs(tt - tr) < 0.05 / f
            row["turnaround_bump"] = float(np.max(np.abs(na["residual"][near]))) if near.any() else 0.0
            rows.append(row)
            res.setdefault("_series", {})[K.AXES[k]] = (tt, na["residual"])
        res[K.AXES[k]] = rows
    ctx.cache["noise"] = res
    return res


@acceptance_test("noise", lambda m: f"worst noise ratio {m['worst_noise_ratio']:.3f}")
def noise(ctx: Context) -> TestResult:
    """Acceleration noise versus velocity (seed 000 §7.1, Figs. 7.12-7.19): each axis driven
    with a 0.5 Hz sine at several amplitudes; rms and peak of the acceleration left after the
    fundamental, the noise ratio, and the largest acceleration of the non-driven axes."""
    res = _noise_runs(ctx)
    metrics = {k: v for k, v in res.items() if not k.startswith("_")}
    worst = max(r["noise_ratio"] for rows in metrics.values() for r in rows)
    lim = ctx.config.noise_ratio_max
    return TestResult("noise", None if lim is None else bool(worst <= lim), {"axes": metrics, "worst_noise_ratio": worst},
                      {"noise_ratio_max": lim} if lim is not None else {}, series=res.get("_series", {}))


@acceptance_test("turnaround-bump", lambda m: ", ".join(f"{k} {v:.4f} g" for k, v in m["bump_g"].items()))
def turnaround_bump(ctx: Context) -> TestResult:
    """The reversal ("turn-around") bump: the acceleration spike at each velocity reversal of
    the 0.5 Hz noise runs (friction and valve lap), in the driven axis."""
    res = _noise_runs(ctx)
    bumps = {ax: max(r["turnaround_bump"] for r in rows) for ax, rows in res.items() if not ax.startswith("_")}
    return TestResult("turnaround-bump", None, {"bump": bumps, "bump_g": {k: v / G_N for k, v in bumps.items()}})


# --- hysteresis, threshold, latency -------------------------------------------------------

def _hysteresis_headline(m: dict) -> str:
    return f"loop width {1e3 * m['loop_width']:.2f} mm (phase lag alone {1e3 * m['phase_lag_width']:.2f} mm)"


@acceptance_test("hysteresis", _hysteresis_headline)
def hysteresis(ctx: Context) -> TestResult:
    """Width of the heave-versus-command loop of a very slow sine (AGARD-AR-144 §5)."""
    cfg = ctx.config
    f = cfg.hysteresis_frequency * (4 if ctx.quick else 1)
    r, t0 = R.sine_run(ctx.model, 2, cfg.hysteresis_amplitude, f, periods=1, rate=200.0)
    t = r.t[:r.n_valid]
    sel = t >= t0
    width = S.hysteresis_width(r.pose_command()[sel, 2], r.pose()[sel, 2])
    # the part a pure lag would explain: 2 A sin(w tau) with tau from the phase at f
    fr = S.frequency_response(t, r.pose_command()[:, 2], r.pose()[:, 2], f, t0)
    lag_width = 2 * cfg.hysteresis_amplitude * abs(math.sin(math.radians(fr["phase_deg"])))
    lim = cfg.hysteresis_max
    return TestResult("hysteresis", None if lim is None else bool(width <= lim),
                      {"loop_width": width, "frequency": f, "amplitude": cfg.hysteresis_amplitude,
                       "phase_lag_width": lag_width, "phase_deg": fr["phase_deg"]},
                      {"hysteresis_max": lim} if lim is not None else {})


def _threshold_headline(m: dict) -> str:
    steps = ", ".join(f"{1e3 * row['step']:.2f} mm in "
                      + (f"{1e3 * row['time_to_63']:.0f} ms" if row["time_to_63"] is not None else "never")
                      for row in m["steps"])
    res = m["leg_resolution_estimate"]
    return f"63 % of {steps}" + (f" (resolution about {1e3 * res:.2f} mm)" if res is not None
                                 else " (integral action: no static resolution)")


@acceptance_test("threshold", _threshold_headline)
def threshold(ctx: Context) -> TestResult:
    """Dynamic threshold: time to 63 % of small heave steps (the configured step and larger
    ones, x 10 and x 50); a step below the servo's resolution (valve threshold over the loop
    gain) never gets there (reported as None) -- the smallest step that does is the threshold."""
    cfg = ctx.config
    steps = [cfg.threshold_step, 10 * cfg.threshold_step, 50 * cfg.threshold_step]
    rows = []
    for st in (steps[0], steps[2]) if ctx.quick else steps:
        r = R.step_run(ctx.model, 2, st, 1.5, rate=2000.0)
        t = r.t[:r.n_valid]
        t63 = S.time_to_fraction(t, r.pose()[:, 2], 0.05, 0.632, final=r.pose()[0, 2] + st)
        rows.append({"step": st, "time_to_63": t63 if math.isfinite(t63) else None})
    reached = [row["step"] for row in rows if row["time_to_63"] is not None]
    ch = ctx.model.channels[0]
    # the step the play (threshold / hysteresis) swallows: e = (w/2) v_gain / K_v at the leg, over n_z.
    # The acceleration servo integrates the error, so every step gets through in the end: the
    # integrator takes about (w/2) v_gain / (w0^2 e) to cross the play; no static resolution
    hw = 0.5 * max(ch.get("threshold"), ch.get("hysteresis"))
    if int(ch.get("closed_loop_mode")) == CL.CTRL_ACCEL:
        resolution = None
    else:
        resolution = hw * ch.get("valve_velocity_gain") / max(ch.get("kv"), 1e-12)
    t_main = rows[0]["time_to_63"]
    lim = cfg.threshold_time_max
    passed = None if lim is None else bool(t_main is not None and t_main <= lim)
    return TestResult("threshold", passed, {"steps": rows, "step": cfg.threshold_step, "time_to_63": t_main,
                                            "smallest_step_reached": min(reached) if reached else None,
                                            "leg_resolution_estimate": resolution},
                      {"threshold_time_max": lim} if lim else {})


def _acc_step(ctx: Context):
    if "acc_step" not in ctx.cache:
        a = 0.05 * G_N
        r = R.acceleration_step_run(ctx.model, 2, a, 0.35, t0=0.05)
        ctx.cache["acc_step"] = (r, a)
    return ctx.cache["acc_step"]


def _chain_latency(ctx: Context) -> dict:
    from hydroservo.cueing import latency as drive_latency
    from hydroservo.cueing.platform_run import platform_cueing

    return drive_latency(platform_cueing(ctx.model.platform))


def _command_filter(ctx: Context):
    """(b, a) of the platform's command filter ([cueing.drive], docs/cueing.md), None without one."""
    from hydroservo.cueing.drive import command_filter
    from hydroservo.cueing.platform_run import platform_cueing

    drive = platform_cueing(ctx.model.platform).drive
    return command_filter(drive) if drive.filter == "elliptic" else None


def _latency_headline(m: dict) -> str:
    imp = m.get("filtered_impulse_delay_5pct")
    hw = (f"impulse delay through the filter {1e3 * imp:.1f} ms" if imp is not None
          else f"filter + servo {1e3 * m['filter_plus_servo']:.1f} ms")
    return (f"servo {1e3 * m['servo_latency']:.1f} ms, {hw} (seed hardware {1e3 * m['seed_hardware_delay']:.0f} ms), "
            f"total {1e3 * m['total']:.0f} ms")


@acceptance_test("latency", _latency_headline)
def latency(ctx: Context) -> TestResult:
    """Transport delay of the servo: time from a heave acceleration-command step to 5 % and 50 %
    of the commanded acceleration, and from a pulse to 5 % of the response peak
    (AGARD-AR-144 §6; the seed's hardware: about 68 ms including its 10 Hz elliptic filter)."""
    r, a = _acc_step(ctx)
    t = r.t[:r.n_valid]
    acc = r.origin_acceleration()[:, 2]
    d5 = S.step_delay(t, acc, 0.05, 0.05)
    d50 = S.step_delay(t, acc, 0.05, 0.5)
    # impulse: a 20 ms acceleration pulse (and the opposite pulse 0.3 s later, so the platform
    # returns to rest): delay to 5 % of the response peak
    a = 0.05 * G_N
    rp = R.acceleration_profile_run(ctx.model, 2, [0.05, 0.07, 0.35, 0.37], [a, 0.0, -a, 0.0], 0.34)
    tp = rp.t[:rp.n_valid]
    d_imp = S.impulse_delay(tp, rp.origin_acceleration()[:, 2], 0.05, 0.05)
    chain = _chain_latency(ctx)
    # the same step and pulse with the command filter in circuit, as the seed measured its hardware
    # (§7.1: the 10 Hz elliptic filter on the computer outputs)
    filt = _command_filter(ctx)
    if filt is not None:
        rf = R.acceleration_profile_run(ctx.model, 2, [0.05], [0.05 * G_N], 0.35, command_filter=filt)
        d50_f = S.step_delay(rf.t[:rf.n_valid], rf.origin_acceleration()[:, 2], 0.05, 0.5)
        rfp = R.acceleration_profile_run(ctx.model, 2, [0.05, 0.07, 0.35, 0.37], [a, 0.0, -a, 0.0], 0.34,
                                         command_filter=filt)
        d_imp_f = S.impulse_delay(rfp.t[:rfp.n_valid], rfp.origin_acceleration()[:, 2], 0.05, 0.05)
    else:
        d50_f, d_imp_f = d50, d_imp
    metrics = {"step_delay_5pct": d5, "step_delay_50pct": d50, "impulse_delay_5pct": d_imp,
               "servo_latency": d50, "command_chain": chain,
               "total": d50 + chain["total"], "filter_plus_servo": d50 + chain["command_filter"],
               "filtered_step_delay_50pct": d50_f, "filtered_impulse_delay_5pct": d_imp_f,
               "seed_hardware_delay": 0.068}
    lim = ctx.config.latency_budget
    return TestResult("latency", bool(metrics["total"] <= lim), metrics, {"latency_budget": lim},
                      notes=["servo latency = time to 50 % of a heave acceleration-command step; the seed's 68 ms "
                             "hardware delay (Fig. 7.20, an impulse response) included its elliptic filter, so it "
                             "compares with filtered_impulse_delay_5pct (simulated with the filter in circuit); "
                             "filter_plus_servo, the sum of the filter's DC group delay and the servo latency, "
                             "overstates it"])


@acceptance_test("leg-balance", lambda m: f"leg force spread {100 * m['force_spread']:.2g} %")
def leg_balance(ctx: Context) -> TestResult:
    """Leg balance: spread of the six leg forces over their mean during a heave sine (a
    symmetric platform loads every leg alike)."""
    f = 0.5
    r, t0 = R.sine_run(ctx.model, 2, 0.5 * ctx.limits.amplitude(2, f), f, periods=1)
    spread = R.leg_force_spread(r, t0)
    lim = ctx.config.leg_balance_max
    return TestResult("leg-balance", None if lim is None else bool(spread <= lim), {"force_spread": spread},
                      {"leg_balance_max": lim} if lim is not None else {})


# --- OMCT through the cueing algorithm ----------------------------------------------------

#: OMCT tests: name -> (input channel, output channel); channels 0-2 specific force x, y, z,
#: 3-5 angular rate roll, pitch, yaw (aircraft input; felt at the pilot for the output)
OMCT_TESTS = {
    "surge": (0, 0), "sway": (1, 1), "heave": (2, 2), "roll": (3, 3), "pitch": (4, 4), "yaw": (5, 5),
    "pitch-to-surge": (4, 0), "roll-to-sway": (3, 1), "surge-to-pitch": (0, 4), "sway-to-roll": (1, 3),
}


def _omct_run(ctx: Context, cin: int, w: float, amplitude: float) -> dict:
    from hydroservo.cueing import AircraftMotion
    from hydroservo.cueing.platform_run import run_cue

    key = ("omct", cin, w, amplitude)
    if key in ctx.cache:
        return ctx.cache[key]
    f = w / (2 * math.pi)
    # below 1 rad/s the periods are long (up to 63 s) and the wash-out filters settle within
    # a few seconds: half a period of fade-in and one analysed period; above, a full fade and
    # two (three) periods
    slow = w < 1.0
    periods = 1 if slow else (2 if ctx.quick else 3)
    fade = (0.5 if slow else 1.0) / f
    rate = max(100.0, 20 * f)
    t_end = fade + periods / f + 2.0 / rate   # two samples past the last whole period
    t = np.arange(int(round(t_end * rate)) + 1) / rate
    env = np.where(t < fade, 0.5 * (1 - np.cos(math.pi * t / fade)), 1.0)
    sig = amplitude * env * np.sin(w * t)
    sf = np.zeros((len(t), 3))
    sf[:, 2] = G_N
    ar = np.zeros((len(t), 3))
    if cin < 3:
        sf[:, cin] += sig
    else:
        ar[:, cin - 3] = sig
    run = run_cue(ctx.model.platform, AircraftMotion(t, sf, ar, name=f"omct {w:.3g} rad/s"), model=ctx.model,
                  output_rate=max(100.0, 20 * f))
    tr = run.result.t[:run.result.n_valid]
    u = np.interp(tr, t, sig)
    felt = np.column_stack([run.felt_specific_force, run.felt_angular_rate])
    ctx.cache[key] = {"t": tr, "u": u, "felt": felt, "t0": fade, "f": f}
    return ctx.cache[key]


@acceptance_test("omct", lambda m: f"{len(m['tests'])} responses at {len(m['frequencies_rad_s'])} frequencies")
def omct(ctx: Context) -> TestResult:
    """OMCT-style frequency responses through the cueing algorithm and the simulated platform:
    the six direct axes and four cross-couplings at the frequencies 10^(k/5) rad/s, k = -5..6
    (gain and phase of the felt specific force / angular rate at the pilot against the
    aircraft input).  A direct test and the cross-coupling with the same input share one run."""
    ws_all = S.omct_frequencies()
    ws = ws_all[[0, 5, 9]] if ctx.quick else ws_all
    tests = {k: v for k, v in OMCT_TESTS.items() if not ctx.quick or k in ("heave", "pitch-to-surge")}
    out = {}
    for name, (cin, cout) in tests.items():
        amp = 1.0 if cin < 3 else 0.05   # 1 m/s^2, 0.05 rad/s (assumed small-signal amplitudes)
        rows = []
        for w in ws:
            d = _omct_run(ctx, cin, float(w), amp)
            fr = S.frequency_response(d["t"], d["u"], d["felt"][:, cout], d["f"], d["t0"])
            rows.append({"frequency_rad_s": float(w), **fr})
        out[name] = rows
    return TestResult("omct", None, {"tests": out, "frequencies_rad_s": ws.tolist()},
                      notes=["input amplitudes 1 m/s^2 (specific force) and 0.05 rad/s (angular rate), assumed"])


# --- the seed's requirements (§2.1) -------------------------------------------------------

def _crossing(f, y, level):
    """First frequency where y falls below level (log-linear interpolation), or None."""
    for i in range(1, len(f)):
        if y[i] < level <= y[i - 1]:
            x0, x1 = math.log(f[i - 1]), math.log(f[i])
            return math.exp(x0 + (level - y[i - 1]) / (y[i] - y[i - 1]) * (x1 - x0))
    return None


def _requirements_headline(m: dict) -> str:
    bad = [k for k, ok in m["checks"].items() if not ok]
    ar = m["acceleration_response"]
    f3 = _g4(ar["minus_3db_frequency"]) if ar["minus_3db_frequency"] is not None else f"> {max(ar['frequency']):g}"
    return (f"response {1e3 * m['response_time']:.1f} ms, -3 dB {f3} Hz, "
            f"-90 deg {_g4(ar['phase_90_frequency'])} Hz, spurious {m['spurious_acceleration']['peak'] / G_N:.4f} g, "
            f"latency {1e3 * m['latency']['total']:.0f} ms" + (f"; failed: {', '.join(bad)}" if bad else ""))


@acceptance_test("requirements", _requirements_headline)
def requirements(ctx: Context) -> TestResult:
    """Seed 000 §2.1: response time < 0.05 s; acceleration response at least 3 Hz at -3 dB and at
    90 deg; 0.25 g vibration up to 10 Hz; no spurious acceleration above 0.02 g at the pilot with
    one jack driven at 10 % at 0.5 Hz; total latency within 150 ms."""
    cfg = ctx.config
    checks, metrics, limits = {}, {}, {}
    # response time: measured heave acceleration to 63 % of an acceleration-command step
    r, a = _acc_step(ctx)
    t = r.t[:r.n_valid]
    t63 = S.time_to_fraction(t, r.origin_acceleration()[:, 2], 0.05, 0.632, final=r.origin_acceleration()[0, 2] + a)
    metrics["response_time"] = t63
    limits["response_time"] = cfg.response_time
    checks["response_time"] = t63 <= cfg.response_time
    # acceleration frequency response of heave
    freqs = [1.0, 2.0, 3.0, 5.0, 8.0, 12.0] if ctx.quick else [0.5, 1.0, 2.0, 3.0, 4.0, 6.0, 8.0, 10.0, 15.0, 20.0]
    gains, phases = [], []
    for f in freqs:
        amp = cfg.bandwidth_acceleration / (2 * math.pi * f) ** 2
        rr, t0 = R.sine_run(ctx.model, 2, amp, f, periods=2)
        tt = rr.t[:rr.n_valid]
        _, _, qdd = R.command_history(rr.model, tt)
        fr = S.frequency_response(tt, qdd[:, 2], rr.origin_acceleration()[:, 2], f, t0)
        gains.append(fr["gain_db"])
        phases.append(fr["phase_deg"])
    f3 = _crossing(freqs, gains, -3.0)
    f90 = _crossing(freqs, phases, -90.0)
    metrics["acceleration_response"] = {"frequency": freqs, "gain_db": gains, "phase_deg": phases,
                                        "minus_3db_frequency": f3, "phase_90_frequency": f90}
    limits["acceleration_bandwidth"] = cfg.acceleration_bandwidth
    checks["acceleration_bandwidth"] = ((f3 is None or f3 >= cfg.acceleration_bandwidth)
                                        and (f90 is None or f90 >= cfg.acceleration_bandwidth))
    # vibration: 0.25 g at the highest frequency, the command scaled by the measured gain there
    fv = cfg.vibration_frequency
    g_lin = 10 ** (float(np.interp(math.log(fv), np.log(freqs), gains)) / 20)
    amp = cfg.vibration_level / max(g_lin, 1e-3) / (2 * math.pi * fv) ** 2
    rr, t0 = R.sine_run(ctx.model, 2, amp, fv, periods=2)
    tt = rr.t[:rr.n_valid]
    got = abs(S.harmonic(tt, rr.origin_acceleration()[:, 2], fv, t0))
    cur = float(np.max(np.abs(rr.leg("current"))))
    i_max = ctx.model.channels[0].get("max_current")
    metrics["vibration"] = {"frequency": fv, "acceleration": got, "command_amplitude": amp, "peak_current": cur,
                            "current_limit": i_max}
    limits["vibration_level"] = cfg.vibration_level
    checks["vibration"] = got >= 0.98 * cfg.vibration_level and cur < i_max
    # spurious acceleration at the pilot: each jack alone at 10 % at 0.5 Hz
    ch = ctx.model.channels[0]
    amp_leg = cfg.spurious_drive_fraction * 0.5 * ch.get("stroke")
    peaks = []
    for leg in ([0] if ctx.quick else range(6)):
        rr, t0 = R.leg_sine_run(ctx.model, leg, amp_leg, cfg.spurious_drive_frequency, periods=2)
        tt = rr.t[:rr.n_valid]
        pilot = ctx.model.platform.pilot if ctx.model.platform.pilot is not None else np.zeros(3)
        fs, _ = rr.point_kinematics(pilot)
        peaks.append(max(S.noise_analysis(tt, fs[:, j], cfg.spurious_drive_frequency, t0)["noise_peak"] for j in range(3)))
    metrics["spurious_acceleration"] = {"per_leg_peak": peaks, "peak": max(peaks), "drive_amplitude": amp_leg}
    limits["spurious_acceleration"] = cfg.spurious_acceleration
    checks["spurious_acceleration"] = max(peaks) <= cfg.spurious_acceleration
    # latency budget: host frames + hold + command filter (cueing.drive) + the measured servo delay
    lat = latency(ctx).metrics["servo_latency"]
    chain = _chain_latency(ctx)["total"]
    metrics["latency"] = {"servo": lat, "command_chain": chain, "total": lat + chain}
    limits["latency_budget"] = cfg.latency_budget
    checks["latency"] = lat + chain <= cfg.latency_budget
    metrics["checks"] = checks
    return TestResult("requirements", all(checks.values()), metrics, limits)


def run_suite(model: PlatformModel, names: list[str] | None = None, config: AcceptanceConfig | None = None,
              quick: bool = False, progress: Callable[[str], None] | None = None) -> list[TestResult]:
    """Run the named tests (default all) on the platform model; a test that fails to run is
    reported as failed with the reason (the others still run)."""
    names = list(names or TESTS)
    for n in names:
        if n not in TESTS:
            raise InputError("--tests", n, f"is not a test{did_you_mean(n, TESTS)} "
                                           f"(tests: {', '.join(TESTS)})")
    if config is None:
        spec = getattr(model.platform.spec, "acceptance", None)
        config = spec if spec is not None else AcceptanceConfig()
    ctx = Context(model, config, quick)
    out = []
    for n in names:
        if progress:
            progress(n)
        t0 = time.perf_counter()
        try:
            res = TESTS[n](ctx)
        except Exception as exc:  # a test that cannot run fails loudly with the reason
            from hydroservo.errors import HydroservoError

            if not isinstance(exc, (HydroservoError, ValueError, np.linalg.LinAlgError)):
                raise
            res = TestResult(n, False, {}, notes=[f"could not run: {exc}"])
        res.wall_time = time.perf_counter() - t0
        out.append(res)
    return out
