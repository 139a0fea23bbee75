"""Kinematics of the six-leg platform (numpy, SI).

A pose is ``q = [x, y, z, roll, pitch, yaw]``: the displacement of the platform
frame from neutral (metres) and its attitude (radians, R = Rz(yaw) Ry(pitch)
Rx(roll)); frames as in :mod:`hydroservo.platform.geometry`.  The platform origin
is at ``P = [x, y, neutral_height + z]`` in the base frame.

Relations (standard Gough-Stewart kinematics; e.g. B. Dasgupta and
T. S. Mruthyunjaya, "The Stewart platform manipulator: a review", Mechanism and
Machine Theory 35 (2000); J.-P. Merlet, *Parallel Robots*, 2nd ed., Springer
2006, ch. 4-5; the Newton-Raphson forward solution seeded with the previous
pose is the method of Dieudonne, Parrish and Bardusch, NASA TN D-7067, 1972):

* leg vector  l_i = P + R a_i - b_i,  length L_i = |l_i|,  unit n_i = l_i / L_i
  (a_i: upper joint in the platform frame, b_i: base joint in the base frame);
* leg rate    dL_i/dt = n_i . (v + w x r_i),  r_i = R a_i: rows [n_i, r_i x n_i]
  of the Jacobian J with dL/dt = J [v; w] (w: angular velocity, base frame);
* leg acceleration  d2L_i/dt2 = n_i . (a + alpha x r_i + w x (w x r_i)) + |u_i|^2 / L_i,
  u_i = v_i - (n_i . v_i) n_i the joint velocity across the leg; the centripetal
  w x (w x r_i) and the leg-rotation |u_i|^2 / L_i are the velocity-product terms;
* statics   J^T f = [F; M]: the leg forces f balancing a wrench on the platform
  (virtual work); the per-jack load of seed 000 §2.3.4 is this with the weight.

Assumptions: rigid base and upper frame, point-like spherical/universal joints,
legs are straight lines between the joint centres.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from hydroservo.errors import CalculationError, InputError
from hydroservo.platform.geometry import Platform

AXES = ("x", "y", "z", "roll", "pitch", "yaw")
AXIS_NAMES = {  # seed 000 §1 names for the six axes
    "x": "longitudinal (surge)", "y": "lateral (sway)", "z": "vertical (heave)",
    "roll": "roll", "pitch": "pitch", "yaw": "yaw",
}


def rotation(roll: float, pitch: float, yaw: float) -> np.ndarray:
    """R = Rz(yaw) Ry(pitch) Rx(roll): platform axes expressed in the base frame."""
    cr, sr = math.cos(roll), math.sin(roll)
    cp, sp = math.cos(pitch), math.sin(pitch)
    cy, sy = math.cos(yaw), math.sin(yaw)
    return np.array([
        [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
        [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
        [-sp, cp * sr, cp * cr],
    ])


def euler_rate_matrix(roll: float, pitch: float, yaw: float) -> np.ndarray:
    """E with w = E [droll, dpitch, dyaw]: columns Rz Ry e_x, Rz e_y, e_z (base frame)."""
    cp, sp = math.cos(pitch), math.sin(pitch)
    cy, sy = math.cos(yaw), math.sin(yaw)
    return np.array([[cy * cp, -sy, 0.0], [sy * cp, cy, 0.0], [-sp, 0.0, 1.0]])


def rotations(angles) -> np.ndarray:
    """:func:`rotation` of each row of ``angles`` (n, 3) [roll, pitch, yaw]: shape (n, 3, 3)."""
    a = np.asarray(angles, float)
    cr, sr, cp, sp, cy, sy = np.cos(a[:, 0]), np.sin(a[:, 0]), np.cos(a[:, 1]), np.sin(a[:, 1]), np.cos(a[:, 2]), np.sin(a[:, 2])
    return np.stack([
        np.stack([cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr], axis=-1),
        np.stack([sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr], axis=-1),
        np.stack([-sp, cp * sr, cp * cr], axis=-1),
    ], axis=-2)


def euler_rate_matrices(angles) -> np.ndarray:
    """:func:`euler_rate_matrix` of each row of ``angles`` (n, 3): shape (n, 3, 3)."""
    a = np.asarray(angles, float)
    cp, sp, cy, sy = np.cos(a[:, 1]), np.sin(a[:, 1]), np.cos(a[:, 2]), np.sin(a[:, 2])
    z, o = np.zeros_like(cp), np.ones_like(cp)
    return np.stack([np.stack([cy * cp, -sy, z], axis=-1), np.stack([sy * cp, cy, z], axis=-1),
                     np.stack([-sp, z, o], axis=-1)], axis=-2)


def _pose(q) -> np.ndarray:
    q = np.asarray(q, float)
    if q.shape != (6,) or not np.all(np.isfinite(q)):
        raise InputError("pose", q.tolist() if q.ndim else q, "must be six finite numbers [x, y, z, roll, pitch, yaw] (m, rad)")
    return q


def origin(platform: Platform, q) -> np.ndarray:
    """Platform origin in the base frame."""
    return np.array([q[0], q[1], platform.neutral_height + q[2]])


def point_position(platform: Platform, q, point) -> np.ndarray:
    """Base-frame position of a platform-frame point (pilot, accelerometer, cg)."""
    q = _pose(q)
    return origin(platform, q) + rotation(*q[3:]) @ np.asarray(point, float)


def leg_vectors(platform: Platform, q) -> np.ndarray:
    """(6, 3) leg vectors l_i = P + R a_i - b_i, base joint to upper joint."""
    q = _pose(q)
    r = platform.top @ rotation(*q[3:]).T
    return origin(platform, q) + r - platform.base


def inverse(platform: Platform, q) -> np.ndarray:
    """Closed-form inverse kinematics: the six pivot-to-pivot leg lengths of pose ``q``."""
    return np.linalg.norm(leg_vectors(platform, q), axis=1)


def jacobian(platform: Platform, q) -> np.ndarray:
    """6x6 J with dL/dt = J [v; w]; row i = [n_i, r_i x n_i] (v: origin velocity, w: angular
    velocity, both in the base frame)."""
    q = _pose(q)
    r = platform.top @ rotation(*q[3:]).T
    lv = origin(platform, q) + r - platform.base
    n = lv / np.linalg.norm(lv, axis=1)[:, None]
    return np.hstack([n, np.cross(r, n)])


def pose_jacobian(platform: Platform, q) -> np.ndarray:
    """dL/dq: the Jacobian with respect to the pose coordinates (Euler-angle rates)."""
    q = _pose(q)
    j = jacobian(platform, q)
    return np.hstack([j[:, :3], j[:, 3:] @ euler_rate_matrix(*q[3:])])


def level_pose(platform: Platform, length: float) -> np.ndarray:
    """The pure-heave pose (platform level and centred) at which the mean leg length is ``length``:
    Newton on the heave with the mean of the legs' dL/dz."""
    q = np.zeros(6)
    for _ in range(50):
        f = float(np.mean(inverse(platform, q))) - length
        q[2] -= f / float(np.mean(pose_jacobian(platform, q)[:, 2]))
        if abs(f) < 1e-12:
            break
    return q


def condition_number(platform: Platform, q) -> float:
    """Singularity measure: 2-norm condition number of J with the rotational columns divided by
    the characteristic length (mean upper-joint radius), so that it is dimensionless.  Grows
    without bound at a singular configuration (Merlet, Parallel Robots, ch. 6)."""
    j = jacobian(platform, q).copy()
    j[:, 3:] /= platform.characteristic_length
    s = np.linalg.svd(j, compute_uv=False)
    return float(s[0] / s[-1]) if s[-1] > 0 else math.inf


@dataclass
class ForwardResult:
    pose: np.ndarray
    iterations: int
    residual: float


def forward(platform: Platform, lengths, seed=None, *, tol: float = 1e-12, max_iter: int = 50) -> ForwardResult:
    """Forward kinematics by Newton-Raphson on L(q) = lengths, seeded with the previous pose
    (``seed``, default neutral) -- Dieudonne, Parrish and Bardusch, NASA TN D-7067 (1972).
    Converges quadratically near the seed; raises CalculationError if it does not converge
    (a seed too far away, lengths outside the workspace, a singular configuration, or the
    Euler-angle singularity at pitch = +/- 90 deg)."""
    target = np.asarray(lengths, float)
    if target.shape != (6,) or not np.all(np.isfinite(target)) or np.any(target <= 0):
        raise InputError("lengths", target.tolist(), "must be six positive finite leg lengths (m)")
    q = np.zeros(6) if seed is None else _pose(seed).copy()
    res = math.inf
    for it in range(1, max_iter + 1):
        f = inverse(platform, q) - target
        res = float(np.max(np.abs(f)))
        if res < tol:
            return ForwardResult(q, it - 1, res)
        jq = pose_jacobian(platform, q)
        try:
            dq = np.linalg.solve(jq, f)
        except np.linalg.LinAlgError:
            raise CalculationError(f"forward kinematics: singular Jacobian at pose {q.tolist()}") from None
        # keep steps bounded (a tenth of the neutral length, 0.3 rad) so a far seed cannot jump branches
        scale = max(np.max(np.abs(dq[:3])) / (0.1 * platform.length_neutral), np.max(np.abs(dq[3:])) / 0.3, 1.0)
        q = q - dq / scale
    f = inverse(platform, q) - target
    res = float(np.max(np.abs(f)))
    if res < max(tol, 1e-9):
        return ForwardResult(q, max_iter, res)
    raise CalculationError(f"forward kinematics did not converge in {max_iter} iterations (residual {res:.3g} m); "
                           "seed it with a nearer pose")


def angular_velocity(q, qd) -> np.ndarray:
    """w (base frame) from the Euler-angle rates."""
    return euler_rate_matrix(*q[3:]) @ np.asarray(qd, float)[3:]


def angular_acceleration(q, qd, qdd) -> np.ndarray:
    """alpha = d/dt (E qd_ang): E qdd_ang plus the rate products of the rotating axes
    e_2 = Rz e_y (turns with yaw) and e_1 = Rz Ry e_x (turns with yaw and pitch)."""
    q, qd, qdd = (np.asarray(v, float) for v in (q, qd, qdd))
    e = euler_rate_matrix(*q[3:])
    e1, e2, e3 = e[:, 0], e[:, 1], e[:, 2]
    dr, dp, dy = qd[3:]
    w_yaw = dy * e3
    return e @ qdd[3:] + dp * np.cross(w_yaw, e2) + dr * np.cross(w_yaw + dp * e2, e1)


@dataclass
class LegRates:
    lengths: np.ndarray       # (6,) m
    velocities: np.ndarray    # (6,) m/s
    accelerations: np.ndarray  # (6,) m/s^2
    velocity_product: np.ndarray  # (6,) m/s^2: the part of the acceleration due to the rates alone
    # (centripetal w x (w x r), leg rotation |u|^2 / L and, with Euler-angle rates, the rate
    # products of the rotating Euler axes in the angular acceleration)


def leg_rates(platform: Platform, q, qd, qdd=None) -> LegRates:
    """Leg lengths, velocities and accelerations for pose ``q`` with pose rates ``qd`` and
    accelerations ``qdd`` (translations in m, m/s, m/s^2; Euler angles in rad, rad/s, rad/s^2).

    dL_i = n_i . v_i with v_i = v + w x r_i;  d2L_i = n_i . (a + alpha x r_i) + n_i . (w x (w x r_i))
    + |v_i - (n_i . v_i) n_i|^2 / L_i (velocity-product terms last)."""
    q = _pose(q)
    qd = np.asarray(qd, float)
    qdd = np.zeros(6) if qdd is None else np.asarray(qdd, float)
    for name, v in (("pose_rate", qd), ("pose_acceleration", qdd)):
        if v.shape != (6,) or not np.all(np.isfinite(v)):
            raise InputError(name, v.tolist(), "must be six finite numbers")
    r = platform.top @ rotation(*q[3:]).T
    lv = origin(platform, q) + r - platform.base
    length = np.linalg.norm(lv, axis=1)
    n = lv / length[:, None]
    w = angular_velocity(q, qd)
    alpha_rates = angular_acceleration(q, qd, np.zeros(6))   # Euler-rate products in the angular acceleration
    alpha_input = euler_rate_matrix(*q[3:]) @ qdd[3:]
    vj = qd[:3] + np.cross(w, r)
    ldot = np.sum(n * vj, axis=1)
    across = vj - ldot[:, None] * n
    vp = (np.sum(n * (np.cross(w, np.cross(w, r)) + np.cross(alpha_rates, r)), axis=1)
          + np.sum(across**2, axis=1) / length)
    aj = qdd[:3] + np.cross(alpha_input, r)
    return LegRates(length, ldot, np.sum(n * aj, axis=1) + vp, vp)


def joint_angles(platform: Platform, q) -> tuple[np.ndarray, np.ndarray]:
    """(base, top) joint angles in rad: the angle of each leg from the base joint axis (base z)
    and from the upper joint axis (the platform's -z, pointing down the legs at neutral)."""
    q = _pose(q)
    lv = leg_vectors(platform, q)
    n = lv / np.linalg.norm(lv, axis=1)[:, None]
    zp = rotation(*q[3:])[:, 2]
    base = np.arccos(np.clip(n[:, 2], -1.0, 1.0))
    top = np.arccos(np.clip(n @ zp, -1.0, 1.0))
    return base, top


def static_leg_forces(platform: Platform, q, force=None, moment=None) -> np.ndarray:
    """Leg forces (N, positive = compression, i.e. the leg pushes the platform up its axis)
    balancing a force and moment applied to the platform at its origin (base frame):
    J^T f = [F; M].  Default: the payload weight acting at payload.cg -- the static
    per-jack load of seed 000 §2.3.4 (18,000 lb / (6 cos theta) = 3,720 lb at neutral)."""
    q = _pose(q)
    if force is None:
        force = np.array([0.0, 0.0, -platform.payload_mass * platform.gravity])
        if moment is None:
            rc = rotation(*q[3:]) @ platform.payload_cg
            moment = np.cross(rc, force)
    force = np.asarray(force, float)
    moment = np.zeros(3) if moment is None else np.asarray(moment, float)
    j = jacobian(platform, q)
    try:
        return -np.linalg.solve(j.T, np.concatenate([force, moment]))
    except np.linalg.LinAlgError:
        raise CalculationError(f"static leg forces: singular configuration at pose {q.tolist()}") from None


def within_limits(platform: Platform, q, kind: str = "functional") -> tuple[bool, str]:
    """Whether pose ``q`` is reachable: every leg length inside the limits and every joint
    angle inside its maximum (where given).  Returns (ok, the first limit violated)."""
    lo, hi = platform.limits(kind)
    lengths = inverse(platform, q)
    i = int(np.argmin(lengths))
    if lengths[i] < lo:
        return False, f"leg {i + 1} at minimum length"
    i = int(np.argmax(lengths))
    if lengths[i] > hi:
        return False, f"leg {i + 1} at maximum length"
    if platform.base_joint_max_angle is not None or platform.top_joint_max_angle is not None:
        b, t = joint_angles(platform, q)
        if platform.base_joint_max_angle is not None and b.max() > platform.base_joint_max_angle:
            return False, f"leg {int(np.argmax(b)) + 1} base joint angle"
        if platform.top_joint_max_angle is not None and t.max() > platform.top_joint_max_angle:
            return False, f"leg {int(np.argmax(t)) + 1} upper joint angle"
    return True, ""


def random_poses(platform: Platform, n: int, rng: np.random.Generator, kind: str = "functional",
                 box: np.ndarray | None = None) -> np.ndarray:
    """``n`` random poses inside the leg limits: drawn uniformly in ``box`` (six half-widths,
    default a quarter of the stroke in translation and 0.25 rad in rotation) and kept when
    reachable."""
    stroke = platform.length_max - platform.length_min
    if box is None:
        box = np.array([0.25 * stroke] * 3 + [0.25] * 3)
    out = []
    tries = 0
    while len(out) < n and tries < 200 * max(n, 1):
        tries += 1
        qv = rng.uniform(-1.0, 1.0, 6) * box
        if within_limits(platform, qv, kind)[0]:
            out.append(qv)
    if len(out) < n:
        raise CalculationError(f"only {len(out)} of {n} random poses were reachable; the box is too large")
    return np.array(out)


def roundtrip_error(platform: Platform, poses: np.ndarray) -> dict:
    """forward(inverse(q)) - q over ``poses``, each solved from the neutral seed (a hard test: the
    real-time use seeds with the previous pose).  Max error in translation (m) and rotation
    (rad), and the worst as one number (m, rotations times the characteristic length)."""
    dt = dr = 0.0
    iters = 0
    for qv in poses:
        res = forward(platform, inverse(platform, qv))
        e = res.pose - qv
        dt = max(dt, float(np.max(np.abs(e[:3]))))
        dr = max(dr, float(np.max(np.abs(e[3:]))))
        iters = max(iters, res.iterations)
    return {"translation_max_error": dt, "rotation_max_error": dr,
            "roundtrip_max_error": max(dt, dr * platform.characteristic_length),
            "max_iterations": iters, "poses": len(poses)}


_ALIASES = {"surge": "x", "longitudinal": "x", "sway": "y", "lateral": "y", "heave": "z", "vertical": "z"}


def parse_pose(items: dict[str, str]) -> np.ndarray:
    """A pose from ``{"x": "10 in", "pitch": "5 deg", ...}`` (axes x/surge, y/sway, z/heave,
    roll, pitch, yaw; missing ones are zero): quantity strings at the user boundary."""
    from hydroservo import units

    q = np.zeros(6)
    for k, v in items.items():
        ax = _ALIASES.get(k.strip().lower(), k.strip().lower())
        if ax not in AXES:
            raise InputError(f"--pose {k}", v, f"is not an axis; expected one of {', '.join(AXES)} (or surge, sway, heave)")
        i = AXES.index(ax)
        q[i] = units.parse(v, "m" if i < 3 else "rad", f"--pose {k}")
    return q
