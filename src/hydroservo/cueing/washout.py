"""Classical wash-out: aircraft specific force and angular rate -> platform pose command.

Block diagram (docs/cueing.md has the equations):

1. specific force at the pilot reference point  f_p = f + dw/dt x r + w x (w x r)
   (r: aircraft pilot point from the aircraft cg, body axes);
2. scaling and limiting of the deviation from 1 g, f_s = g e_z + clip(k_f (f_p - g e_z), +-f_lim),
   and of the angular rate, w_s = clip(k_w w, +-w_lim);
3. tilt coordination: tilt angles pitch_t = -asin(df_x / g), roll_t = asin(df_y / g) from the
   scaled specific-force deviation (x forward, y left, z up: a positive pitch is nose down),
   capped at +-max_angle, rate-limited to +-rate_limit and smoothed by a second-order low-pass
   (damping >= 1).  Reid & Nahon low-pass f first and rate-limit last, which makes the tilt's
   angular acceleration impulsive at the limiter's corners (amplitude ~ rate / dt); with the
   low-pass last the tilt command is smooth and, the low-pass having a non-negative impulse
   response of unit area, its rate still never exceeds the limit;
4. rotational channel: Euler rates from the body rates with the Euler-rate transform at the
   simulator attitude, w_s = R^T E beta_dot (hydroservo.platform.kinematics), then a first- or
   second-order high-pass and an integration: beta_hp = (1/s) HP_rot(s) beta_dot;
   the attitude command is beta_s = beta_hp + [roll_t, pitch_t, 0];
5. gravity transform: the inertial acceleration whose specific force, resolved in the tilted
   platform, equals f_s: a = R(beta_s) f_s + g_vec, g_vec = [0, 0, -g];
6. translational high-pass, second order s^2/(s^2 + 2 zeta wn s + wn^2) or third order with an
   extra s/(s + wb), integrated twice: x = HP(s)/s^2 a;
7. the translation drives either the platform origin or the pilot point (``motion_reference``);
   with ``"pilot"`` the origin translation is corrected by R r_p - r_p so that the pilot point
   follows the filtered acceleration exactly.

Sources: Reid & Nahon, "Flight simulation motion-base drive algorithms: Part 1 - developing and
testing the equations", UTIAS Report 296 (1985), the classical algorithm (their §2: specific force
at the pilot, scaling/limiting, L_IS gravity transform, T_s Euler-rate transform, high-pass
filters, tilt coordination with rate limit); Conrad & Schmidt, NASA CR-1601 (1970), the
original linear wash-out; the cue-duration limits are seed 000 §6.6 (hydroservo.calcs.washout).

Numerics: every linear filter is a scipy.signal state-space model simulated with
``scipy.signal.lsim`` on the input grid (zero-order hold between samples by default, which is
exact for step inputs and is how a host running at the sample rate would compute).  Position,
velocity and acceleration of each filter come from its state with the Markov parameters
(y = Cx + Du, dy/dt = CAx + CBu + D du/dt, ...), so they are consistent derivatives, not
numerical differences; only the input derivative (for the rotational acceleration) and the
rate-limited tilt are differentiated numerically (numpy.gradient).  The Euler-rate transform
depends on the simulator attitude it produces; it is solved by fixed-point (Picard) iteration
of the whole rotational channel, converged to 1e-12 rad.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from scipy import signal

from hydroservo.calcs.washout import washout_limits, washout_max_velocity
from hydroservo.design.cueing import CueingConfig
from hydroservo.cueing.motion import AircraftMotion, check_motion
from hydroservo.errors import CalculationError, InputError
from hydroservo.units import G_N


# ---------------------------------------------------------------------------------------------
# Filters
# ---------------------------------------------------------------------------------------------

def translational_position_tf(order: int, wn: float, zeta: float, wb: float) -> tuple[np.ndarray, np.ndarray]:
    """Transfer function from the acceleration a to the displacement x = HP(s)/s^2 a.

    order 2: HP = s^2/(s^2 + 2 zeta wn s + wn^2)            -> x/a = 1/(s^2 + 2 zeta wn s + wn^2)
    order 3: HP = s^3/((s^2 + 2 zeta wn s + wn^2)(s + wb))  -> x/a = s/((s^2 + ...)(s + wb))
    (Reid & Nahon 1985, classical translational filter.)"""
    den2 = np.array([1.0, 2 * zeta * wn, wn * wn])
    if order == 2:
        return np.array([1.0]), den2
    if order == 3:
        return np.array([1.0, 0.0]), np.polymul(den2, [1.0, wb])
    raise InputError("translational.order", order, "must be 2 or 3")


def rotational_angle_tf(order: int, wn: float, zeta: float) -> tuple[np.ndarray, np.ndarray]:
    """Transfer function from the Euler rate to the attitude, beta = HP(s)/s beta_dot:
    order 1: HP = s/(s + wn)  -> 1/(s + wn);  order 2: HP = s^2/(s^2 + 2 zeta wn s + wn^2)
    -> s/(s^2 + 2 zeta wn s + wn^2)."""
    if order == 1:
        return np.array([1.0]), np.array([1.0, wn])
    if order == 2:
        return np.array([1.0, 0.0]), np.array([1.0, 2 * zeta * wn, wn * wn])
    raise InputError("rotational.order", order, "must be 1 or 2")


def simulate_tf(num, den, t: np.ndarray, u: np.ndarray, udot: np.ndarray | None = None,
                interp: bool = False) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Output y of the proper transfer function num/den for input u on grid t, and its first
    and second derivatives from the state (Markov parameters):
    y = Cx + Du, y' = CAx + CBu + Du', y'' = CA^2 x + CABu + CBu' + Du''.
    ``udot`` is needed only when CB or D is non-zero (relative degree < 2); u'' terms are
    dropped (D = 0 for every filter here where y'' is used).  lsim with zero-order hold
    (``interp=False``) or first-order hold."""
    a, b, c, d = signal.tf2ss(num, den)
    sys = signal.StateSpace(a, b, c, d)
    _, _, x = signal.lsim(sys, u, t, interp=interp)
    x = x.reshape(len(t), -1)
    cb = float((c @ b)[0, 0])
    dd = float(d[0, 0])
    cab = float((c @ a @ b)[0, 0])
    if (abs(cb) > 0 or abs(dd) > 0) and udot is None:
        raise CalculationError("simulate_tf: the input derivative is needed for a filter of relative degree < 2")
    ud = np.zeros_like(u) if udot is None else udot
    y = x @ c[0] + dd * u
    yd = x @ (c @ a)[0] + cb * u + dd * ud
    ydd = x @ (c @ a @ a)[0] + cab * u + cb * ud
    return y, yd, ydd


def rate_limit(x: np.ndarray, dt: float, limit: float, x0: float = 0.0) -> np.ndarray:
    """Discrete rate limiter: y_k = y_{k-1} + clip(x_k - y_{k-1}, -limit dt, +limit dt), y_0 = x0
    (moved towards x_0 within one step)."""
    out = np.empty_like(x)
    step = limit * dt
    y = x0
    for k in range(x.size):
        d = x[k] - y
        if d > step:
            d = step
        elif d < -step:
            d = -step
        y = y + d
        out[k] = y
    return out


# ---------------------------------------------------------------------------------------------
# Frames
# ---------------------------------------------------------------------------------------------

def _rotations(beta: np.ndarray) -> np.ndarray:
    from hydroservo.platform.kinematics import rotation

    return np.array([rotation(*b) for b in beta])


def _euler_matrices(beta: np.ndarray) -> np.ndarray:
    from hydroservo.platform.kinematics import euler_rate_matrix

    return np.array([euler_rate_matrix(*b) for b in beta])


def body_to_euler_rates(beta: np.ndarray, w_body: np.ndarray) -> np.ndarray:
    """Euler-angle rates from body angular rates at attitude beta (n, 3):
    w_body = R^T E beta_dot, E from hydroservo.platform.kinematics.euler_rate_matrix."""
    m = np.einsum("nji,njk->nik", _rotations(beta), _euler_matrices(beta))   # R^T E
    return np.linalg.solve(m, w_body[..., None])[..., 0]


def angular_motion(pose: np.ndarray, rate: np.ndarray, accel: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Angular velocity and acceleration (base frame, (n, 3) each) of a pose trajectory, per
    sample with hydroservo.platform.kinematics.angular_velocity / angular_acceleration."""
    from hydroservo.platform.kinematics import angular_acceleration, angular_velocity

    w = np.array([angular_velocity(q, qd) for q, qd in zip(pose, rate)])
    al = np.array([angular_acceleration(q, qd, qdd) for q, qd, qdd in zip(pose, rate, accel)])
    return w, al


def felt_motion(pose, rate=None, accel=None, point=(0.0, 0.0, 0.0), gravity: float = G_N,
                t=None) -> tuple[np.ndarray, np.ndarray]:
    """Specific force (m/s^2) and angular rate (rad/s), both in platform axes, at a point of the
    platform (platform frame, e.g. the pilot reference point) for a pose trajectory (n, 6) with
    its rates and accelerations (Euler-angle rates).  Without ``rate``/``accel`` they are
    differentiated numerically on the grid ``t``.

    p = P + R r;  a_p = a_P + alpha x (R r) + w x (w x R r);  f = R^T (a_p - g_vec), g_vec = [0, 0, -g];
    omega_body = R^T w.  Rigid-body kinematics (e.g. Reid & Nahon 1985 §2, the inverse of the
    specific-force definition)."""
    pose = np.asarray(pose, float)
    if pose.ndim != 2 or pose.shape[1] != 6:
        raise InputError("pose", f"shape {pose.shape}", "must have shape (n, 6)")
    if rate is None or accel is None:
        if t is None:
            raise InputError("t", None, "is needed to differentiate a pose without rate and accel")
        t = np.asarray(t, float)
        rate = np.gradient(pose, t, axis=0) if rate is None else rate
        accel = np.gradient(np.asarray(rate, float), t, axis=0) if accel is None else accel
    rate, accel = np.asarray(rate, float), np.asarray(accel, float)
    r_mat = _rotations(pose[:, 3:])
    w, al = angular_motion(pose, rate, accel)
    rp = r_mat @ np.asarray(point, float)
    a_p = accel[:, :3] + np.cross(al, rp) + np.cross(w, np.cross(w, rp))
    a_p[:, 2] += gravity
    f = np.einsum("nji,nj->ni", r_mat, a_p)
    wb = np.einsum("nji,nj->ni", r_mat, w)
    return f, wb


# ---------------------------------------------------------------------------------------------
# The algorithm
# ---------------------------------------------------------------------------------------------

@dataclass
class CueResult:
    """Output of :func:`washout` on the input grid ``t`` (n,).

    ``pose``, ``rate``, ``accel`` (n, 6): platform pose command [x, y, z, roll, pitch, yaw]
    (m, rad; the platform origin's displacement from neutral and its Euler angles,
    R = Rz(yaw) Ry(pitch) Rx(roll)) and its first and second time derivatives.
    ``pilot_specific_force`` / ``pilot_angular_rate`` (n, 3): what the pilot feels from that
    motion (platform axes, :func:`felt_motion`).  ``tilt`` (n, 2): the tilt-coordination
    part [roll, pitch].  ``target_specific_force`` / ``target_angular_rate``: the scaled and
    limited aircraft cues f_s, w_s that the platform should reproduce (the cueing error is
    felt minus target); ``aircraft_specific_force``: f at the aircraft pilot point (unscaled)."""

    t: np.ndarray
    pose: np.ndarray
    rate: np.ndarray
    accel: np.ndarray
    pilot_specific_force: np.ndarray
    pilot_angular_rate: np.ndarray
    tilt: np.ndarray
    target_specific_force: np.ndarray
    target_angular_rate: np.ndarray
    aircraft_specific_force: np.ndarray
    pilot_position: np.ndarray
    iterations: int = 0
    notes: list[str] = field(default_factory=list)

    @property
    def specific_force_error(self) -> np.ndarray:
        return self.pilot_specific_force - self.target_specific_force

    @property
    def angular_rate_error(self) -> np.ndarray:
        return self.pilot_angular_rate - self.target_angular_rate

    def metrics(self) -> dict:
        """Peak |pose|, |rate|, |accel| per axis and rms cueing errors per axis (SI)."""
        from hydroservo.platform.kinematics import AXES

        out: dict = {}
        for i, ax in enumerate(AXES):
            out[f"peak_{ax}"] = float(np.max(np.abs(self.pose[:, i])))
            out[f"peak_rate_{ax}"] = float(np.max(np.abs(self.rate[:, i])))
            out[f"peak_accel_{ax}"] = float(np.max(np.abs(self.accel[:, i])))
        for i, ax in enumerate("xyz"):
            out[f"rms_specific_force_error_{ax}"] = float(np.sqrt(np.mean(self.specific_force_error[:, i] ** 2)))
        for i, ax in enumerate(("roll", "pitch", "yaw")):
            out[f"rms_angular_rate_error_{ax}"] = float(np.sqrt(np.mean(self.angular_rate_error[:, i] ** 2)))
        out["peak_tilt"] = float(np.max(np.abs(self.tilt))) if self.tilt.size else 0.0
        return out

    def columns(self) -> dict[str, np.ndarray]:
        """Named columns (SI) for CSV / JSON output."""
        from hydroservo.platform.kinematics import AXES

        cols = {"time": self.t}
        for i, ax in enumerate(AXES):
            cols[ax] = self.pose[:, i]
        for i, ax in enumerate(AXES):
            cols[f"d{ax}"] = self.rate[:, i]
        for i, ax in enumerate(AXES):
            cols[f"dd{ax}"] = self.accel[:, i]
        for i, ax in enumerate("xyz"):
            cols[f"pilot_f{ax}"] = self.pilot_specific_force[:, i]
            cols[f"target_f{ax}"] = self.target_specific_force[:, i]
        for i, ax in enumerate("xyz"):
            cols[f"pilot_w{ax}"] = self.pilot_angular_rate[:, i]
            cols[f"target_w{ax}"] = self.target_angular_rate[:, i]
        cols["tilt_roll"] = self.tilt[:, 0]
        cols["tilt_pitch"] = self.tilt[:, 1]
        return cols


def _uniform_dt(t: np.ndarray) -> float:
    d = np.diff(t)
    dt = float(d.mean())
    if np.max(np.abs(d - dt)) > 1e-6 * dt:
        raise InputError("t", f"steps {d.min():.6g} .. {d.max():.6g} s",
                         "must be uniformly spaced for the wash-out filters; resample first "
                         "(AircraftMotion.resample(rate))")
    return dt


def washout(config: CueingConfig, t, specific_force, angular_rate, *, pilot_position=None,
            interp: str = "zoh", tol: float = 1e-12, max_iter: int = 100) -> CueResult:
    """Classical wash-out of an aircraft motion (module docstring; docs/cueing.md).

    ``t`` (n,) uniform grid, s; ``specific_force`` (n, 3) m/s^2 and ``angular_rate`` (n, 3)
    rad/s in aircraft body axes x forward, y left, z up, at the aircraft cg (the config's
    ``pilot_offset`` moves them to the pilot point; zero offset: given at the pilot point).
    ``pilot_position``: the pilot reference point in the platform frame (platform file
    ``[pilot]``), used for ``motion_reference = "pilot"`` and for the felt motion; default
    the platform origin.  Returns a :class:`CueResult` on the same grid.

    Assumptions: the motion starts from rest at neutral (filter states zero, tilt zero) with the
    aircraft at 1 g; limiting is a hard clip; the tilt angles use asin of each axis alone
    (small cross-coupling of roll and pitch tilt neglected)."""
    if not isinstance(config, CueingConfig):
        raise InputError("config", type(config).__name__, "must be a CueingConfig (hydroservo.design.cueing)")
    if interp not in ("zoh", "foh"):
        raise InputError("interp", interp, "must be 'zoh' or 'foh'")
    hold = interp == "foh"
    t, f, w = check_motion(t, specific_force, angular_rate)
    dt = _uniform_dt(t)
    g = config.gravity
    r_p = np.zeros(3) if pilot_position is None else np.asarray(pilot_position, float)
    if r_p.shape != (3,) or not np.all(np.isfinite(r_p)):
        raise InputError("pilot_position", r_p.tolist(), "must be three finite numbers [x, y, z] (m)")
    n = t.size
    notes: list[str] = []

    # 1. specific force at the aircraft pilot point
    r_ac = np.asarray(config.pilot_offset, float)
    if np.any(r_ac != 0):
        wdot = np.gradient(w, t, axis=0)
        f = f + np.cross(wdot, r_ac) + np.cross(w, np.cross(w, r_ac))
    f_aircraft = f.copy()

    # 2. scaling and limiting
    tr, ro, ti = config.translational, config.rotational, config.tilt
    g_e = np.array([0.0, 0.0, g])
    df = np.clip(np.asarray(tr.scale) * (f - g_e), -np.asarray(tr.limit), np.asarray(tr.limit))
    f_s = g_e + df
    w_s = np.clip(np.asarray(ro.scale) * w, -np.asarray(ro.limit), np.asarray(ro.limit))
    if np.any(np.abs(np.asarray(tr.scale) * (f - g_e)) > np.asarray(tr.limit)):
        notes.append("specific-force limit reached")
    if np.any(np.abs(np.asarray(ro.scale) * w) > np.asarray(ro.limit)):
        notes.append("angular-rate limit reached")

    # 3. tilt coordination
    tilt = np.zeros((n, 2))
    tilt_rate = np.zeros((n, 2))
    tilt_acc = np.zeros((n, 2))
    if ti.enabled:
        lp = ([ti.frequency**2], [1.0, 2 * ti.damping * ti.frequency, ti.frequency**2])
        for k, (comp, sign) in enumerate(((1, 1.0), (0, -1.0))):   # roll from f_y, pitch from -f_x
            target = sign * np.arcsin(np.clip(df[:, comp] / g, -1.0, 1.0))
            target = np.clip(target, -ti.max_angle, ti.max_angle)
            limited = rate_limit(target, dt, ti.rate_limit)
            # first-order hold: the limited signal is a ramp between samples, and a low-pass with a
            # non-negative impulse response (damping >= 1) keeps its rate within the limit
            tilt[:, k], tilt_rate[:, k], tilt_acc[:, k] = simulate_tf(*lp, t, limited, None, True)
        if np.any(np.abs(np.arcsin(np.clip(df[:, :2] / g, -1.0, 1.0))) >= ti.max_angle):
            notes.append("tilt angle cap reached")

    # 4. rotational channel, Picard iteration on the Euler-rate transform
    tilt3 = np.column_stack([tilt, np.zeros(n)])
    tilt3_rate = np.column_stack([tilt_rate, np.zeros(n)])
    tilt3_acc = np.column_stack([tilt_acc, np.zeros(n)])
    beta_hp = np.zeros((n, 3))
    tfs = [rotational_angle_tf(ro.order, ro.frequency[i], ro.damping[i]) for i in range(3)]
    it = 0
    for it in range(1, max_iter + 1):
        beta_s = beta_hp + tilt3
        # the Euler rates the aircraft body rates call for at the simulator attitude
        euler_in = body_to_euler_rates(beta_s, w_s)
        # the tilt's own Euler rates are added separately, so the high-pass sees the aircraft's
        euler_dot = np.gradient(euler_in, t, axis=0)
        new = np.empty((n, 3))
        rate_hp = np.empty((n, 3))
        acc_hp = np.empty((n, 3))
        for i in range(3):
            new[:, i], rate_hp[:, i], acc_hp[:, i] = simulate_tf(*tfs[i], t, euler_in[:, i], euler_dot[:, i], hold)
        change = float(np.max(np.abs(new - beta_hp)))
        beta_hp = new
        if change <= tol:
            break
    else:
        raise CalculationError(f"the rotational channel's Euler-rate transform did not converge in {max_iter} "
                               f"iterations (last change {change:.3g} rad); reduce the angular rates or scale")
    beta_s = beta_hp + tilt3
    beta_rate = rate_hp + tilt3_rate
    beta_acc = acc_hp + tilt3_acc

    # 5. gravity transform and 6. translational high-pass
    r_mat = _rotations(beta_s)
    a_in = np.einsum("nij,nj->ni", r_mat, f_s)
    a_in[:, 2] -= g
    x_ref = np.empty((n, 3))
    v_ref = np.empty((n, 3))
    a_ref = np.empty((n, 3))
    for i in range(3):
        num, den = translational_position_tf(tr.order, tr.frequency[i], tr.damping[i], tr.break_frequency[i])
        x_ref[:, i], v_ref[:, i], a_ref[:, i] = simulate_tf(num, den, t, a_in[:, i], None, hold)

    # 7. motion reference point
    pose = np.column_stack([x_ref, beta_s])
    rate = np.column_stack([v_ref, beta_rate])
    accel = np.column_stack([a_ref, beta_acc])
    if config.motion_reference == "pilot" and np.any(r_p != 0):
        w_i, al_i = angular_motion(pose, rate, accel)
        rp = r_mat @ r_p
        pose[:, :3] = x_ref - (rp - r_p)
        rate[:, :3] = v_ref - np.cross(w_i, rp)
        accel[:, :3] = a_ref - np.cross(al_i, rp) - np.cross(w_i, np.cross(w_i, rp))

    f_felt, w_felt = felt_motion(pose, rate, accel, r_p, g)
    return CueResult(t, pose, rate, accel, f_felt, w_felt, tilt, f_s, w_s, f_aircraft, r_p, it, notes)


def cue(config: CueingConfig, motion: AircraftMotion, pilot_position=None, **kw) -> CueResult:
    """:func:`washout` of an :class:`AircraftMotion` (resampled to a uniform grid at its mean
    rate if it is not uniform)."""
    if not motion.is_uniform():
        motion = motion.resample((motion.t.size - 1) / (motion.t[-1] - motion.t[0]))
    return washout(config, motion.t, motion.specific_force, motion.angular_rate, pilot_position=pilot_position, **kw)


# ---------------------------------------------------------------------------------------------
# Stroke check (seed 000 §6.6)
# ---------------------------------------------------------------------------------------------

@dataclass
class StrokeCheckItem:
    axis: str
    cue: float                 # step cue through the filter (the scaled limit), m/s^2 or rad/s
    peak_excursion: float      # filter response peak |x| (m) or |angle| incl. the tilt cap (rad)
    available: float           # single-axis excursion (smaller side), m or rad
    peak_velocity: float | None = None        # m/s
    velocity_limit: float | None = None       # platform-axis velocity limit, m/s
    effective_cue_duration: float | None = None   # v_peak / a, s
    cue_duration_limit: float | None = None       # seed eq. 6.32 (and 6.31), s
    washout_max_velocity: float | None = None     # seed eq. 6.30 at the available travel, m/s
    peak_washout_deceleration: float | None = None  # largest deceleration of the filter's return, m/s^2
    washout_acceleration: float | None = None
    passed: bool = True
    reasons: list[str] = field(default_factory=list)

    def to_json(self) -> dict:
        return {k: v for k, v in self.__dict__.items()}


def _step_response(num, den, amplitude: float, t_end: float, dt: float):
    t = np.arange(0.0, t_end + dt / 2, dt)
    u = np.full(t.size, amplitude)
    return t, simulate_tf(num, den, t, u, np.zeros(t.size), False)


def stroke_check(config: CueingConfig, platform=None, *, travel=None, angular_travel=None,
                 velocity_limit=None) -> list[StrokeCheckItem]:
    """Check the wash-out parameters against the available stroke (seed 000 §6.6).

    For each translational axis the largest cue the limiter passes, a step of a = limit, goes
    through the axis's high-pass; its peak displacement must not exceed the available travel
    (the smaller single-axis excursion of the platform, hydroservo.platform.envelope) and its
    peak velocity must not exceed the platform-axis velocity limit (the leg velocity limit over
    the largest leg-rate coefficient of that axis at neutral, from the Jacobian).  The seed's
    constant-wash-out relations then bound the cue: a cue of amplitude a held for t and
    braked at a_w stays within the travel y only if t <= sqrt(2 a_w y/(a^2 + a a_w)) (eq. 6.32,
    hydroservo.calcs.washout) and a t <= v_lim (eq. 6.31); the filter's effective cue duration
    v_peak / a (the time at a that gives its velocity) must not exceed it, else the filter
    needs a wash-out acceleration above the seed's a_w.  For the rotational axes the peak
    angle for a step rate at the limit plus the tilt cap (roll, pitch) must not exceed the
    angular excursion.

    ``travel`` [x, y, z] m and ``angular_travel`` [roll, pitch, yaw] rad override the
    platform's; ``velocity_limit`` [x, y, z] m/s overrides the one from the leg velocity limit.
    a_w and the leg velocity limit come from ``config.stroke`` or else the actuator design's
    ``[performance]`` (seed 000 §6.6: 0.5 m/s^2, 0.6 m/s)."""
    from hydroservo.platform.kinematics import jacobian

    if platform is None and (travel is None or angular_travel is None):
        raise InputError("platform", None, "is needed unless travel and angular_travel are both given")
    lims = None
    if platform is not None and (travel is None or angular_travel is None):
        from hydroservo.platform.envelope import single_axis_limits

        lims = single_axis_limits(platform)
    trav = list(travel) if travel is not None else [min(lims[i].positive, lims[i].negative) for i in range(3)]
    atrav = (list(angular_travel) if angular_travel is not None
             else [min(lims[i].positive, lims[i].negative) for i in range(3, 6)])
    perf = platform.actuators[0].performance if platform is not None else None
    a_w = config.stroke.washout_acceleration or (perf.washout_acceleration if perf is not None else None)
    v_leg = config.stroke.leg_velocity_limit or (perf.velocity_limit if perf is not None else None)
    if velocity_limit is not None:
        v_axis = list(velocity_limit)
    elif v_leg is not None and platform is not None:
        j = jacobian(platform, np.zeros(6))
        v_axis = [v_leg / float(np.max(np.abs(j[:, i]))) for i in range(3)]
    else:
        v_axis = [math.inf] * 3
    tr, ro, ti = config.translational, config.rotational, config.tilt
    out: list[StrokeCheckItem] = []
    for i, ax in enumerate("xyz"):
        a = tr.limit[i]
        num, den = translational_position_tf(tr.order, tr.frequency[i], tr.damping[i], tr.break_frequency[i])
        slow = min(tr.frequency[i] / max(tr.damping[i], 1.0), tr.break_frequency[i] if tr.order == 3 else math.inf)
        t_end = 40.0 / slow
        _, (x, v, acc) = _step_response(num, den, a, t_end, min(0.01, 0.02 / tr.frequency[i]))
        item = StrokeCheckItem(ax, a, float(np.max(np.abs(x))), float(trav[i]), float(np.max(np.abs(v))),
                               float(v_axis[i]))
        if item.peak_excursion > item.available:
            item.passed = False
            item.reasons.append(f"peak excursion {item.peak_excursion:.4g} m exceeds the travel {item.available:.4g} m")
        if item.peak_velocity > item.velocity_limit:
            item.passed = False
            item.reasons.append(f"peak velocity {item.peak_velocity:.4g} m/s exceeds {item.velocity_limit:.4g} m/s")
        if a_w is not None:
            res = washout_limits(a_w, item.available, a, v_axis[i])
            item.washout_acceleration = a_w
            item.effective_cue_duration = item.peak_velocity / a
            item.cue_duration_limit = res["washout.cue_duration"]
            item.washout_max_velocity = washout_max_velocity(a_w, item.available)
            k_peak = int(np.argmax(np.abs(v)))
            after = acc[k_peak:] * np.sign(v[k_peak])
            item.peak_washout_deceleration = float(max(0.0, -np.min(after)))
            if item.effective_cue_duration > item.cue_duration_limit:
                item.passed = False
                item.reasons.append(
                    f"effective cue duration {item.effective_cue_duration:.4g} s exceeds the §6.6 limit "
                    f"{item.cue_duration_limit:.4g} s (eq. 6.32 with a_w = {a_w:.4g} m/s^2, "
                    f"travel {item.available:.4g} m): the filter washes out faster than a_w")
        out.append(item)
    for i, ax in enumerate(("roll", "pitch", "yaw")):
        wlim = ro.limit[i]
        num, den = rotational_angle_tf(ro.order, ro.frequency[i], ro.damping[i])
        t_end = 40.0 / ro.frequency[i] * max(ro.damping[i], 1.0)
        _, (ang, _, _) = _step_response(num, den, wlim, t_end, min(0.01, 0.02 / ro.frequency[i]))
        peak = float(np.max(np.abs(ang))) + (ti.max_angle if (ti.enabled and i < 2) else 0.0)
        item = StrokeCheckItem(ax, wlim, peak, float(atrav[i]))
        if peak > item.available:
            item.passed = False
            item.reasons.append(f"peak angle {peak:.4g} rad (high-pass peak"
                                f"{' + tilt cap' if ti.enabled and i < 2 else ''}) exceeds {item.available:.4g} rad")
        out.append(item)
    return out


__all__ = ["CueResult", "StrokeCheckItem", "cue", "felt_motion", "rate_limit",
           "simulate_tf", "stroke_check", "washout"]
