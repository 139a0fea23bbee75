"""Command side of the drive circuit (seed 000 §6.7, §7.1): host computer frames, D/A
quantisation, zero-order hold and the fifth-order elliptic command filter.

Seed 000 §6.7: "In order to eliminate digital noise ... 5th order elliptical filters are installed
in the analog computer outputs"; §7: "a fifth order elliptic filter tuned to 20 Hz is used to
eliminate the standard iteration rate"; §7.1: the "electronic fifth order filter used to provide
a cut-off at 10 Hz, to eliminate computer iteration noise ... is the limiting factor on the
system response"; "current simulator regulations require a maximum latency of 150 msec ...
the delay in the Series 500 motion system hardware is approximately 68 msec".

Chain, per channel (pose x, y, z, roll, pitch, yaw and the six acceleration commands):

1. the host samples the command at its frames t_k = t_0 + k / frame_rate (linear interpolation
   of the given time series) and writes it to the D/A ``compute_delay_frames`` frames later;
2. the D/A quantises to ``bits`` over +-full scale (LSB = 2 FS / 2^bits, mid-tread rounding,
   clipped to [-FS, FS - LSB]); the error is at most LSB/2 inside that range;
3. the D/A holds each value for a frame (zero-order hold): the staircase whose steps are the
   "digital acceleration noise" (the derivative of a held position is a train of impulses at the
   frame rate, the held acceleration a staircase);
4. the analog elliptic low-pass (scipy.signal.ellip, order 5, pass-band edge ``cutoff``, ripple
   ``passband_ripple`` dB, stop-band ``stopband_attenuation`` dB; normalised to unity DC gain,
   which odd orders have already).

The filter responds to the staircase exactly: the state is carried from frame edge to frame edge
with the zero-order-hold discretisation (scipy.signal.cont2discrete) and evaluated at any output
time within a frame in the filter's modal coordinates, so the output times (the simulator's
sample times) need be neither uniform nor aligned with the frames.  The rate is the exact
derivative of the filtered position, C (A x + B u).

Latency each stage adds at low frequency (:func:`latency`): the computation delay
``compute_delay_frames / frame_rate``; the zero-order hold T/2 (its phase is -w T/2 exactly);
the filter's group delay at zero frequency, tau = a_1/a_0 - b_1/b_0 for H = (b_0 + b_1 s + ...)/
(a_0 + a_1 s + ...).  The acceptance budget adds the cueing and servo delays (seed 000 §7.1:
hardware about 68 ms) and compares with 150 ms.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from scipy import signal

from hydroservo.design.cueing import CueingConfig, Drive
from hydroservo.errors import InputError
from hydroservo.simulation.command_filter import elliptic

SEED_HARDWARE_DELAY = 0.068   # s, seed 000 §7.1
LATENCY_LIMIT = 0.150         # s, seed 000 §7.1 ("current simulator regulations")


def _drive(config) -> Drive:
    if isinstance(config, CueingConfig):
        return config.drive
    if isinstance(config, Drive):
        return config
    if config is None:
        return Drive()
    raise InputError("config", type(config).__name__, "must be a CueingConfig or its Drive section")


# ---------------------------------------------------------------------------------------------
# Filter
# ---------------------------------------------------------------------------------------------

def command_filter(config=None) -> tuple[np.ndarray, np.ndarray]:
    """(b, a) of the analog elliptic command filter, descending powers of s, unity DC gain.
    scipy.signal.ellip(order, rp, rs, 2 pi f_c, analog=True): the gain first drops below -rp dB
    at the pass-band edge f_c and stays below -rs dB in the stop band."""
    d = _drive(config)
    return elliptic(d.filter_order, d.passband_ripple, d.stopband_attenuation, d.cutoff)


def group_delay_dc(b, a) -> float:
    """Group delay at zero frequency of H(s) = B(s)/A(s): -d(phase)/dw at w = 0 =
    a_1/a_0 - b_1/b_0 (coefficients of s^1 and s^0)."""
    b = np.atleast_1d(np.asarray(b, float))
    a = np.atleast_1d(np.asarray(a, float))
    b1 = b[-2] if b.size > 1 else 0.0
    a1 = a[-2] if a.size > 1 else 0.0
    return float(a1 / a[-1] - b1 / b[-1])


def stopband_edge(b, a, attenuation_db: float, f_start: float) -> float:
    """Lowest frequency (Hz) above ``f_start`` from which the gain stays at or below
    -attenuation_db (the elliptic stop-band edge), found on a fine grid and refined by bisection."""
    f = np.geomspace(f_start, f_start * 100, 20001)
    _, h = signal.freqs(b, a, worN=2 * math.pi * f)
    gdb = 20 * np.log10(np.abs(h))
    above = np.flatnonzero(gdb > -attenuation_db + 1e-9)
    if above.size == 0:
        return f_start
    lo, hi = f[above[-1]], f[min(above[-1] + 1, f.size - 1)]
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        _, hm = signal.freqs(b, a, worN=[2 * math.pi * mid])
        if 20 * math.log10(abs(hm[0])) > -attenuation_db:
            lo = mid
        else:
            hi = mid
    return hi


def filter_spec(config=None) -> dict:
    """Design data of the command filter: order, cut-off (Hz), ripple and attenuation (dB),
    stop-band edge (Hz), group delay at DC (s)."""
    d = _drive(config)
    if d.filter == "none":
        return {"filter": "none", "group_delay_dc": 0.0}
    b, a = command_filter(d)
    return {"filter": "elliptic", "order": d.filter_order, "cutoff": d.cutoff, "passband_ripple": d.passband_ripple,
            "stopband_attenuation": d.stopband_attenuation,
            "stopband_edge": stopband_edge(b, a, d.stopband_attenuation, d.cutoff),
            "group_delay_dc": group_delay_dc(b, a)}


def latency(config=None) -> dict:
    """Latency (s) of each command-side stage at low frequency and their total."""
    d = _drive(config)
    T = 1.0 / d.frame_rate
    out = {"host_compute": d.compute_delay_frames * T, "zero_order_hold": 0.5 * T,
           "command_filter": filter_spec(d)["group_delay_dc"]}
    out["total"] = sum(out.values())
    return out


def latency_budget(config=None, *, servo_delay: float, cueing_delay: float = 0.0,
                   limit: float = LATENCY_LIMIT) -> dict:
    """Total latency = cueing + command chain (host, hold, filter) + servo, against ``limit``
    (seed 000 §7.1: 150 ms).  ``servo_delay`` is the delay of the jacks alone (measured on the
    platform simulation); note that the seed's "delay in the Series 500 motion system hardware
    ... approximately 68 msec" was measured with the elliptic filter in circuit, so it compares
    with the jacks' delay through the filter (the acceptance latency test simulates it), not with
    servo alone.  Returns the stages, the total, the margin and ``passed``."""
    for name, v in (("servo_delay", servo_delay), ("cueing_delay", cueing_delay), ("limit", limit)):
        if not (math.isfinite(v) and v >= 0):
            raise InputError(name, v, "must be a finite, non-negative time in s")
    lat = latency(config)
    stages = {"cueing": cueing_delay, **{k: v for k, v in lat.items() if k != "total"}, "servo": servo_delay}
    total = sum(stages.values())
    return {"stages": stages, "total": total, "limit": limit, "margin": limit - total, "passed": total <= limit}


# ---------------------------------------------------------------------------------------------
# D/A and hold
# ---------------------------------------------------------------------------------------------

def lsb(bits: int, full_scale) -> np.ndarray:
    """D/A step: 2 FS / 2^bits (bipolar +-FS)."""
    return 2.0 * np.asarray(full_scale, float) / 2.0**bits


def quantise(x, bits: int, full_scale) -> tuple[np.ndarray, np.ndarray]:
    """D/A quantisation of ``x`` (n, m) with per-channel ``full_scale`` (m,): rounding to the
    nearest LSB, clipped to [-FS, FS - LSB] (two's-complement range).  Returns the quantised
    values and a boolean array marking saturated samples."""
    x = np.asarray(x, float)
    q = lsb(bits, full_scale)
    codes = np.round(x / q)
    lo, hi = -(2.0 ** (bits - 1)), 2.0 ** (bits - 1) - 1
    sat = (codes < lo) | (codes > hi)
    return np.clip(codes, lo, hi) * q, sat


def frame_times(t0: float, t1: float, frame_rate: float) -> np.ndarray:
    """Host frame times t0 + k / frame_rate within [t0, t1]."""
    n = int(math.floor((t1 - t0) * frame_rate + 1e-9)) + 1
    return t0 + np.arange(n) / frame_rate


def held(t_edges: np.ndarray, values: np.ndarray, t: np.ndarray) -> np.ndarray:
    """Zero-order hold: values[k] for t_edges[k] <= t < t_edges[k+1]; values[0] before t_edges[0]."""
    k = np.searchsorted(t_edges, t, side="right") - 1
    return values[np.clip(k, 0, len(values) - 1)]


def zoh_filter_response(b, a, t_edges: np.ndarray, values: np.ndarray, t: np.ndarray
                        ) -> tuple[np.ndarray, np.ndarray]:
    """Exact response (y, dy/dt) at times ``t`` of the filter b/a to the staircase that holds
    values[k] (n_frames, m) from the uniformly spaced t_edges[k]; before t_edges[0] the input is
    values[0] and the filter is at rest in its steady state.  The state is carried from edge to
    edge with scipy.signal.cont2discrete (zero-order hold) and evaluated within a frame in modal
    coordinates: x(tau) = V (e^{L tau} z_k + (e^{L tau} - 1)/L V^-1 B u_k)."""
    A, B, C, D = signal.tf2ss(b, a)
    if np.max(np.abs(D)) > 0:
        raise InputError("filter_order", "even", "gives a biproper elliptic filter; use an odd order (the seed's is 5)")
    T = float(t_edges[1] - t_edges[0]) if len(t_edges) > 1 else 1.0
    Ad, Bd, *_ = signal.cont2discrete((A, B, C, D), T, method="zoh")
    u = np.asarray(values, float)
    m = u.shape[1]
    nx = A.shape[0]
    x_ss = -np.linalg.solve(A, B)[:, 0]            # steady state per unit input
    xe = np.empty((len(t_edges), m, nx))
    xe[0] = u[0][:, None] * x_ss[None, :]
    for k in range(len(t_edges) - 1):
        xe[k + 1] = xe[k] @ Ad.T + u[k][:, None] * Bd[:, 0][None, :]
    lam, V = np.linalg.eig(A)
    Vi = np.linalg.inv(V)
    bm = Vi @ B[:, 0]                              # modal input vector
    cm = C[0] @ V                                  # modal output row
    k = np.searchsorted(t_edges, t, side="right") - 1
    before = k < 0
    kc = np.clip(k, 0, len(t_edges) - 1)
    tau = np.where(before, 0.0, t - t_edges[kc])
    z0 = np.einsum("ij,nmj->nmi", Vi, xe[kc])      # (n, m, nx) modal state at the edge
    ek = np.exp(np.outer(tau, lam))                # (n, nx)
    uk = u[kc]                                     # (n, m)
    z = ek[:, None, :] * z0 + ((ek - 1.0) / lam)[:, None, :] * bm[None, None, :] * uk[:, :, None]
    y = np.real(np.einsum("j,nmj->nm", cm, z))
    yd = np.real(np.einsum("j,nmj->nm", cm, lam[None, None, :] * z + bm[None, None, :] * uk[:, :, None]))
    if np.any(before):   # steady state of values[0]
        y[before] = u[0]
        yd[before] = 0.0
    return y, yd


# ---------------------------------------------------------------------------------------------
# The chain
# ---------------------------------------------------------------------------------------------

@dataclass
class DriveCommand:
    """The command at the analog outputs, on the output grid ``t``: ``pose``, ``rate``
    (its exact derivative), ``accel`` (the filtered acceleration command), each (n, 6);
    ``held_pose`` / ``held_accel`` the D/A staircases before the filter; ``frames`` the host
    frame times, ``frame_pose`` / ``frame_accel`` the quantised values written at them (before
    the computation delay); ``quantisation_error`` the largest |quantised - sampled| per
    channel; ``saturated`` the number of clipped frames per channel; ``latency`` the stages (s);
    ``filter`` the filter's design data."""

    t: np.ndarray
    pose: np.ndarray
    rate: np.ndarray
    accel: np.ndarray
    held_pose: np.ndarray
    held_accel: np.ndarray
    frames: np.ndarray
    frame_pose: np.ndarray
    frame_accel: np.ndarray
    quantisation_error: np.ndarray
    saturated: np.ndarray
    latency: dict
    filter: dict
    notes: list[str] = field(default_factory=list)

    def latency_budget(self, **kw) -> dict:
        """:func:`latency_budget` of this chain's stages (keywords: servo_delay, cueing_delay, limit)."""
        out = latency_budget(Drive(filter="none"), **kw)   # validation of the keywords
        stages = {"cueing": out["stages"]["cueing"], **{k: v for k, v in self.latency.items() if k != "total"},
                  "servo": out["stages"]["servo"]}
        total = sum(stages.values())
        return {"stages": stages, "total": total, "limit": out["limit"], "margin": out["limit"] - total,
                "passed": total <= out["limit"]}


def _series(name: str, x, n: int) -> np.ndarray:
    x = np.asarray(x, float)
    if x.ndim == 1:
        x = x[:, None]
    if x.ndim != 2 or x.shape[0] != n:
        raise InputError(name, f"shape {x.shape}", f"must have {n} rows (one per time)")
    if not np.all(np.isfinite(x)):
        i = int(np.argwhere(~np.isfinite(x))[0, 0])
        raise InputError(f"{name}[{i}]", x[i].tolist(), "must be finite")
    return x


def command_chain(t, pose, accel=None, config=None, t_out=None, *, full_scale=None,
                  accel_full_scale=None) -> DriveCommand:
    """Host frames -> D/A quantisation -> zero-order hold -> elliptic filter of a pose command.

    ``t`` (n,) increasing, s; ``pose`` (n, 6) [x, y, z, roll, pitch, yaw] (m, rad), or (n, m) for
    any m channels (give ``full_scale`` then); ``accel`` (n, m) the acceleration command (default:
    the second derivative of ``pose``, numpy.gradient).  ``config``: a CueingConfig, its Drive
    section or None (defaults).  ``t_out``: the simulator's sample times (default: 1 kHz over
    ``t``).  Full scales default to the config's position/angle and acceleration full scales
    (6 channels).  Returns a :class:`DriveCommand`; saturation is counted, not an error."""
    d = _drive(config)
    t = np.asarray(t, float)
    if t.ndim != 1 or t.size < 2 or not np.all(np.isfinite(t)) or np.any(np.diff(t) <= 0):
        raise InputError("t", f"shape {t.shape}", "must be a finite, strictly increasing 1-D time grid (>= 2 samples)")
    pose = _series("pose", pose, t.size)
    m = pose.shape[1]
    accel = np.gradient(np.gradient(pose, t, axis=0), t, axis=0) if accel is None else _series("accel", accel, t.size)
    if accel.shape[1] != m:
        raise InputError("accel", f"shape {accel.shape}", f"must have {m} columns like pose")
    if full_scale is None:
        if m != 6:
            raise InputError("full_scale", None, f"must be given for {m} channels (the defaults are for 6)")
        full_scale = [*d.position_full_scale, *d.angle_full_scale]
    if accel_full_scale is None:
        if m != 6:
            raise InputError("accel_full_scale", None, f"must be given for {m} channels (the defaults are for 6)")
        accel_full_scale = [*d.acceleration_full_scale, *d.angular_acceleration_full_scale]
    fs, afs = np.asarray(full_scale, float), np.asarray(accel_full_scale, float)
    for name, v in (("full_scale", fs), ("accel_full_scale", afs)):
        if v.shape != (m,) or np.any(~np.isfinite(v)) or np.any(v <= 0):
            raise InputError(name, v.tolist(), f"must be {m} positive full-scale values")
    if t_out is None:
        t_out = np.arange(t[0], t[-1] + 0.5e-3, 1e-3)
    t_out = np.asarray(t_out, float)
    if t_out.ndim != 1 or t_out.size < 1 or np.any(np.diff(t_out) < 0) or not np.all(np.isfinite(t_out)):
        raise InputError("t_out", f"shape {t_out.shape}", "must be finite, non-decreasing output times")

    T = 1.0 / d.frame_rate
    frames = frame_times(t[0], t[-1], d.frame_rate)
    sampled_p = np.column_stack([np.interp(frames, t, pose[:, j]) for j in range(m)])
    sampled_a = np.column_stack([np.interp(frames, t, accel[:, j]) for j in range(m)])
    qp, sat_p = quantise(sampled_p, d.bits, fs)
    qa, sat_a = quantise(sampled_a, d.bits, afs)
    qerr = np.max(np.abs(np.where(sat_p, 0.0, qp - sampled_p)), axis=0)
    edges = frames + d.compute_delay_frames * T    # when each frame's value reaches the D/A output
    hp = held(edges, qp, t_out)
    ha = held(edges, qa, t_out)
    notes = []
    if sat_p.any() or sat_a.any():
        notes.append("D/A full scale reached: values clipped")
    if d.filter == "elliptic":
        b, a = command_filter(d)
        yp, yd = zoh_filter_response(b, a, edges, qp, t_out)
        ya, _ = zoh_filter_response(b, a, edges, qa, t_out)
    else:
        yp, ya = hp.copy(), ha.copy()
        yd = np.gradient(hp, t_out, axis=0) if t_out.size > 1 else np.zeros_like(hp)
        notes.append("no command filter: the rate is the numerical derivative of the staircase")
    return DriveCommand(t_out, yp, yd, ya, hp, ha, frames, qp, qa, qerr,
                        np.array([sat_p.sum(axis=0), sat_a.sum(axis=0)]).T, latency(d), filter_spec(d), notes)


def command_from_cue(result, config=None, t_out=None) -> DriveCommand:
    """:func:`command_chain` of a wash-out :class:`hydroservo.cueing.washout.CueResult`
    (its pose and acceleration)."""
    return command_chain(result.t, result.pose, result.accel, config, t_out)


__all__ = ["DriveCommand", "LATENCY_LIMIT", "SEED_HARDWARE_DELAY", "command_chain", "command_filter",
           "command_from_cue", "filter_spec", "frame_times", "group_delay_dc", "held", "latency", "latency_budget",
           "lsb", "quantise", "stopband_edge", "zoh_filter_response"]
