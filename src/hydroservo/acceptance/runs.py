"""Runs of the coupled platform that the acceptance tests measure (no pass/fail here).

Every run is the full nonlinear coupled simulation (hydroservo.platform.dynamics): the six
channels with valve, chambers, friction and cushions, and the rigid payload.  The
virtual accelerometers are exact: the platform's acceleration comes from the model's
own right-hand side at each output sample (PlatformResult.origin_acceleration and
point_kinematics), not from differentiating positions.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from hydroservo.platform import dynamics_model as DM
from hydroservo.platform import kinematics as K
from hydroservo.platform.dynamics import PlatformModel, PlatformResult, leg_loads, run_platform
from hydroservo.platform.envelope import single_axis_limits


def command_history(model: PlatformModel, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Pose command, rate and acceleration at the times t (the model's own command function)."""
    n = len(t)
    qc, qd, qdd = np.empty((n, 6)), np.empty((n, 6)), np.empty((n, 6))
    for k in range(n):
        DM.pose_command(float(t[k]), model.p, qc[k], qd[k], qdd[k])
    return qc, qd, qdd


def axis_acceleration(r: PlatformResult, axis: int) -> np.ndarray:
    """Measured acceleration of one axis: the platform origin (the upper-bearing centroid) for
    x / y / z, the angular acceleration for roll / pitch / yaw (base frame)."""
    return r.origin_acceleration()[:, axis] if axis < 3 else r.angular_acceleration()[:, axis - 3]


@dataclass
class AxisLimits:
    """Single-axis capability from neutral: excursion (kinematics, functional leg limits),
    velocity (the legs' hard-over speed, or what the power unit's pumps sustain over a sine) and
    acceleration (the legs' force on the dynamic share of supply, by inverse dynamics).
    Quasi-static estimates (seed 000 §6.5, eqs. 6.25-6.30, for six legs)."""

    excursion: np.ndarray     # (6,) smaller of + / - excursion, m or rad
    velocity: np.ndarray      # (6,) m/s or rad/s
    acceleration: np.ndarray  # (6,) m/s^2 or rad/s^2

    def amplitude(self, axis: int, frequency: float) -> float:
        """Largest sine amplitude at ``frequency``: travel-, velocity- or acceleration-limited."""
        w = 2 * math.pi * frequency
        return float(min(self.excursion[axis], self.velocity[axis] / w, self.acceleration[axis] / w**2))

    def breakpoints(self, axis: int) -> tuple[float, float]:
        """Frequencies where the limit changes from travel to velocity and velocity to acceleration."""
        return (float(self.velocity[axis] / (2 * math.pi * self.excursion[axis])),
                float(self.acceleration[axis] / (2 * math.pi * self.velocity[axis])))


def axis_limits(model: PlatformModel) -> AxisLimits:
    pl = model.platform
    lim = single_axis_limits(pl, "functional")
    exc = np.array([min(a.positive, a.negative) for a in lim])
    ch = model.channels[0]
    design = pl.actuators[0]
    ps, pr = ch.get("supply_pressure"), ch.get("return_pressure")
    a1, a2 = ch.get("area_cap"), ch.get("area_rod")
    f0 = leg_loads(model, np.zeros(6))
    # the force a leg can add to its static load while its valve still meters the flow: the dynamic
    # share of supply (seed 000 §6.5 eq. 6.30, "to avoid cavitation P_L < 0.66 P_s")
    dyn = design.performance.dynamic_pressure_fraction
    f_push, f_pull = dyn * ps * a1 - pr * a2, -(dyn * ps * a2 - pr * a1)
    # leg speed: the hard-over velocity of the design calcs (§6.5 with the 100 psi return, leakage,
    # friction and the pumps' droop), and at most what the shared pumps sustain over a sine: each leg
    # draws A1 v extending and A2 v retracting, (A1 + A2) V / pi on average for a peak speed V (the
    # accumulators carry the peaks, not the mean)
    from hydroservo.analysis import analyse

    v_leg = float(analyse(design).value("performance.max_velocity"))
    q_pump = design.supply.flow
    if q_pump:
        v_leg = min(v_leg, math.pi * q_pump / (6 * (a1 + a2)))
    G = K.pose_jacobian(pl, np.zeros(6))
    vel = np.array([v_leg / max(np.max(np.abs(G[:, k])), 1e-12) for k in range(6)])
    acc = np.empty(6)
    for k in range(6):
        e = np.zeros(6)
        e[k] = 1.0
        df = leg_loads(model, np.zeros(6), qdd=e) - f0  # leg forces per unit axis acceleration
        amax = math.inf
        for sgn in (1.0, -1.0):
            for i in range(6):
                d = sgn * df[i]
                if d > 0:
                    amax = min(amax, (f_push - f0[i]) / d)
                elif d < 0:
                    amax = min(amax, (f_pull - f0[i]) / d)
        acc[k] = amax
    return AxisLimits(exc, vel, acc)


def sine_run(model: PlatformModel, axis: int, amplitude: float, frequency: float, periods: int = 3,
             rate: float | None = None, rtol: float = 1e-6, scenario: str = "sine",
             drive=None) -> tuple[PlatformResult, float]:
    """Faded sine of one axis about neutral (cosine fade over one period, then ``periods``
    whole periods).  Returns the result and the time the analysis window starts.  ``drive``
    (a :class:`hydroservo.design.cueing.Drive`): the sine computer-generated, as the seed's
    tests drove the hardware (§7.1) -- sampled at the host's frames, quantised by the D/A, held
    and passed through the command filter (:func:`hydroservo.cueing.drive.command_chain`) -- on a
    table of the output rate; None: the exact sine."""
    m = model.copy()
    amp = np.zeros(6)
    amp[axis] = amplitude
    t_end = (1 + periods) / frequency
    rate = rate or max(200.0, 40.0 * frequency)
    t = np.linspace(0.0, t_end, int(round(t_end * rate)) + 1)
    if drive is None:
        m.sine(np.zeros(6), amp, frequency, fade=1.0 / frequency)
    else:
        from hydroservo.cueing.drive import command_chain
        from hydroservo.simulation.channel_model import waveform
        from hydroservo.simulation.layout import CMD_SINE

        # the same faded sine as the exact run (the channel kernel's waveform), then the chain
        w = np.array([waveform(tk, CMD_SINE, 0.0, 1.0, 0.0, frequency, 0.0, 0.0, 1.0 / frequency) for tk in t])
        pose, acc = np.zeros((len(t), 6)), np.zeros((len(t), 6))
        pose[:, axis], acc[:, axis] = amplitude * w[:, 0], amplitude * w[:, 2]
        dc = command_chain(t, pose, acc, drive, t_out=t)
        m.table(t, dc.pose, dc.rate, dc.accel)
    y0 = m.equilibrium()
    return run_platform(m, y0, t_end, t, rtol=rtol, scenario=scenario), 1.0 / frequency


def step_run(model: PlatformModel, axis: int, amplitude: float, duration: float, t0: float = 0.05,
             rate: float = 2000.0, rtol: float = 1e-7) -> PlatformResult:
    m = model.copy()
    amp = np.zeros(6)
    amp[axis] = amplitude
    m.step(np.zeros(6), amp, t0)
    t = np.linspace(0.0, duration, int(round(duration * rate)) + 1)
    y0 = m.equilibrium()
    return run_platform(m, y0, duration, t, rtol=rtol, tstops=[t0], scenario="step")


def acceleration_profile_run(model: PlatformModel, axis: int, edges, levels, duration: float, rate: float = 2000.0,
                             rtol: float = 1e-7, command_filter=None) -> PlatformResult:
    """A piecewise-constant commanded acceleration of one axis: ``levels[k]`` from ``edges[k]``
    (zero before the first edge), with the velocity and position integrated exactly; the
    edges are solver stops.  Steps (response time, transport delay) and pulses / doublets
    (impulse response) are special cases.  ``command_filter`` (b, a), an analog filter in
    descending powers of s: the position, velocity and acceleration commands each pass it, as
    the seed's analog computer outputs pass their elliptic filters (seed 000 §6.7); the filter
    is linear, so the three stay each other's derivatives."""
    edges = np.asarray(edges, float)
    levels = np.asarray(levels, float)
    m = model.copy()
    t = np.linspace(0.0, duration, int(round(duration * rate)) + 1)
    t = np.union1d(t, np.concatenate([edges - 1e-9, edges]))   # the table jumps sharply at each edge
    acc = np.zeros(len(t))
    vel = np.zeros(len(t))
    pos = np.zeros(len(t))
    for k, e in enumerate(edges):
        prev = levels[k - 1] if k else 0.0
        da = levels[k] - prev
        tau = np.clip(t - e, 0.0, None)
        acc += np.where(t >= e, da, 0.0)
        vel += da * tau
        pos += 0.5 * da * tau**2
    stops = [float(e) for e in edges if 0.0 < e < duration]
    if command_filter is not None:
        pos, vel, acc = (filtered_command(t, c, command_filter) for c in (pos, vel, acc))
        stops = []   # the filtered command is smooth
    pose, rate6, acc6 = np.zeros((len(t), 6)), np.zeros((len(t), 6)), np.zeros((len(t), 6))
    pose[:, axis], rate6[:, axis], acc6[:, axis] = pos, vel, acc
    m.table(t, pose, rate6, acc6)
    y0 = m.equilibrium()
    t_out = np.linspace(0.0, duration, int(round(duration * rate)) + 1)
    return run_platform(m, y0, duration, t_out, rtol=rtol, tstops=stops, scenario="acceleration-profile")


def filtered_command(t: np.ndarray, u: np.ndarray, command_filter) -> np.ndarray:
    """Response of the analog filter (b, a), at rest before t[0], to the signal u sampled at the
    non-decreasing times t (a repeated time is a jump): scipy.signal.lsim on a uniform 20 us grid
    (exact for an input linear between its samples, so a jump is spread over 20 us), read back at t."""
    from scipy import signal

    b, a = command_filter
    n = int(math.ceil((t[-1] - t[0]) / 2e-5)) + 1
    tu = np.linspace(t[0], t[-1], n)
    y = signal.lsim(signal.lti(b, a), np.interp(tu, t, u), tu - t[0])[1]
    return np.interp(t, tu, y)


def acceleration_step_run(model: PlatformModel, axis: int, acceleration: float, duration: float, t0: float = 0.05,
                          rate: float = 2000.0, rtol: float = 1e-7) -> PlatformResult:
    """A step of the commanded acceleration of one axis at t0 (position 0.5 a (t - t0)^2): the
    response-time and transport-delay input (seed 000 §2.1, §7.1)."""
    return acceleration_profile_run(model, axis, [t0], [acceleration], duration, rate, rtol)


def leg_sine_run(model: PlatformModel, leg: int, amplitude: float, frequency: float, periods: int = 3,
                 rate: float = 200.0, rtol: float = 1e-6) -> tuple[PlatformResult, float]:
    """One jack driven with a sine of its length, the other five held (seed 000 §2.1: the
    spurious-acceleration requirement).  The pose command follows by forward kinematics,
    with its rate G^-1 dL/dt and acceleration G^-1 (d2L/dt2 - velocity products)."""
    pl = model.platform
    m = model.copy()
    t_end = (1 + periods) / frequency
    tt = np.linspace(0.0, t_end, int(round(t_end * rate)) + 1)
    w = 2 * math.pi * frequency
    fade_t = 1.0 / frequency
    env = np.where(tt < fade_t, 0.5 * (1 - np.cos(math.pi * tt / fade_t)), 1.0)
    denv = np.where(tt < fade_t, 0.5 * math.pi / fade_t * np.sin(math.pi * tt / fade_t), 0.0)
    ddenv = np.where(tt < fade_t, 0.5 * (math.pi / fade_t) ** 2 * np.cos(math.pi * tt / fade_t), 0.0)
    s, c = np.sin(w * tt), np.cos(w * tt)
    dl = amplitude * env * s
    dld = amplitude * (denv * s + env * w * c)
    dldd = amplitude * (ddenv * s + 2 * denv * w * c - env * w * w * s)
    l0 = K.inverse(pl, np.zeros(6))
    pose, vel, acc = np.zeros((len(tt), 6)), np.zeros((len(tt), 6)), np.zeros((len(tt), 6))
    q = np.zeros(6)
    for k in range(len(tt)):
        lengths = l0.copy()
        lengths[leg] += dl[k]
        q = K.forward(pl, lengths, seed=q).pose
        G = K.pose_jacobian(pl, q)
        ld = np.zeros(6)
        ld[leg] = dld[k]
        qd = np.linalg.solve(G, ld)
        vp = K.leg_rates(pl, q, qd).velocity_product
        ldd = np.zeros(6)
        ldd[leg] = dldd[k]
        pose[k], vel[k], acc[k] = q, qd, np.linalg.solve(G, ldd - vp)
    m.table(tt, pose, vel, acc)
    y0 = m.equilibrium()
    t = np.linspace(0.0, t_end, int(round(t_end * 400)) + 1)
    return run_platform(m, y0, t_end, t, rtol=rtol, scenario="leg-sine"), fade_t


def leg_force_spread(r: PlatformResult, t_from: float = 0.0) -> float:
    """Largest spread of the six leg forces about their mean, over the mean (a pure-axis motion
    of a symmetric platform loads every leg alike: leg balance)."""
    sel = r.t[:r.n_valid] >= t_from
    f = r.leg("force")[sel]
    mean = np.mean(f, axis=1)
    return float(np.max((np.max(f, axis=1) - np.min(f, axis=1)) / np.abs(mean)))


__all__ = ["AxisLimits", "axis_acceleration", "axis_limits", "command_history", "leg_force_spread",
           "leg_sine_run", "sine_run", "step_run", "acceleration_step_run", "acceleration_profile_run"]
