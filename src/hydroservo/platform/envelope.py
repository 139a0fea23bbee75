"""Motion envelope of the platform: single-axis excursion limits and the combined workspace.

Convention of seed 000 §1.2 (Table 1.1): "The values listed are measured
independently in each axis about the neutral position except for the values for
lateral and longitudinal motions which are about the neutral heave position";
the maximum excursions are functional limits, "the values in parenthesis are
maximum possible or stop to stop values", and "the motion system can achieve any
combination of 20 % of the maximum excursions".  Here:

* each axis alone is driven from neutral (the other five coordinates held at
  zero, so lateral and longitudinal are at the neutral heave) until the first
  leg reaches a length limit (or a joint reaches its angle limit): the limit is
  bracketed by a march from neutral and refined by bisection;
* ``functional`` limits use the leg lengths less ``legs.functional_margin`` at
  each end (the cushion / deceleration region), ``stop`` the pivot lengths;
* the combined workspace is sampled at random inside the box of the single-axis
  limits (fraction reachable), and the largest fraction ``c`` of the single-axis
  limits for which every combination of +/- c x limit on all six axes (the 64
  corners of the scaled box) is reachable is found by bisection -- the seed's
  "any combination of 20 %" statement.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from hydroservo.errors import InputError
from hydroservo.platform.geometry import Platform
from hydroservo.platform.kinematics import AXES, AXIS_NAMES, within_limits

#: words for the two directions of each axis (frames of hydroservo.platform.geometry)
DIRECTION_WORDS = {
    "x": ("forward", "aft"), "y": ("left", "right"), "z": ("up", "down"),
    "roll": ("right side down", "left side down"), "pitch": ("nose down", "nose up"),
    "yaw": ("nose left", "nose right"),
}


@dataclass
class AxisLimit:
    axis: str
    positive: float
    negative: float
    positive_limit: str
    negative_limit: str

    def to_json(self) -> dict:
        unit = "m" if self.axis in ("x", "y", "z") else "rad"
        return {"axis": self.axis, "name": AXIS_NAMES[self.axis], "unit": unit,
                "positive": self.positive, "negative": self.negative,
                "positive_direction": DIRECTION_WORDS[self.axis][0], "negative_direction": DIRECTION_WORDS[self.axis][1],
                "positive_limited_by": self.positive_limit, "negative_limited_by": self.negative_limit}


def _search_span(platform: Platform, axis: int) -> float:
    return 2.0 * (platform.length_max - platform.length_min) if axis < 3 else math.pi / 2


def excursion(platform: Platform, axis: int, sign: float, kind: str = "functional", *, steps: int = 400,
              tol: float = 1e-9) -> tuple[float, str]:
    """Largest excursion of one axis alone from neutral in direction ``sign`` (m or rad) and the
    limit reached: march out in ``steps`` equal steps to bracket the first unreachable pose,
    then bisect to ``tol``."""
    span = _search_span(platform, axis)
    ok0, why0 = within_limits(platform, np.zeros(6), kind)
    if not ok0:
        raise InputError("legs", "neutral", f"is outside the {kind} limits ({why0}); check the leg lengths")
    lo, hi, why = 0.0, None, "search span"
    for k in range(1, steps + 1):
        s = span * k / steps
        q = np.zeros(6)
        q[axis] = sign * s
        ok, w = within_limits(platform, q, kind)
        if not ok:
            hi, why = s, w
            break
        lo = s
    if hi is None:
        return lo, ("not limited within the search span (2 x stroke)" if axis < 3
                    else "not limited within +/- 90 deg")
    while hi - lo > tol:
        mid = 0.5 * (lo + hi)
        q = np.zeros(6)
        q[axis] = sign * mid
        ok, w = within_limits(platform, q, kind)
        if ok:
            lo = mid
        else:
            hi, why = mid, w
    return lo, why


def single_axis_limits(platform: Platform, kind: str = "functional") -> list[AxisLimit]:
    """The excursion of each of the six axes alone, both directions (seed 000 Table 1.1 convention)."""
    out = []
    for i, ax in enumerate(AXES):
        p, pw = excursion(platform, i, +1.0, kind)
        n, nw = excursion(platform, i, -1.0, kind)
        out.append(AxisLimit(ax, p, n, pw, nw))
    return out


def _box_reachable(platform: Platform, lims: list[AxisLimit], c: float, kind: str) -> bool:
    for corner in range(64):
        q = np.array([(lims[i].positive if (corner >> i) & 1 else -lims[i].negative) * c for i in range(6)])
        if not within_limits(platform, q, kind)[0]:
            return False
    return True


def combined_fraction(platform: Platform, lims: list[AxisLimit], kind: str = "functional", tol: float = 1e-4) -> float:
    """Largest c in [0, 1] with all 64 combinations of +/- c x (single-axis limit) reachable."""
    lo, hi = 0.0, 1.0
    if _box_reachable(platform, lims, 1.0, kind):
        return 1.0
    while hi - lo > tol:
        mid = 0.5 * (lo + hi)
        if _box_reachable(platform, lims, mid, kind):
            lo = mid
        else:
            hi = mid
    return lo


#: seed 000 §1.2: the Series 400 reaches every combination of 20 % of its single-axis excursions
SERIES400_COMBINED_FRACTION = 0.20


def combined_fraction_text(fraction: float) -> str:
    """The combined-motion result in words, beside the seed's Series 400 figure (§1.2)."""
    return (f"every combination of {100 * fraction:.1f} % of the single-axis excursions is reachable "
            f"(seed 000 §1.2: {100 * SERIES400_COMBINED_FRACTION:.0f} % for the Series 400)")


@dataclass
class Envelope:
    kind: str
    axes: list[AxisLimit]
    stop_axes: list[AxisLimit]
    combined_fraction: float
    sampled_fraction: float | None
    samples: int
    seed: int
    heave_slices: dict = field(default_factory=dict)

    def to_json(self) -> dict:
        return {"limits": self.kind,
                "single_axis": [a.to_json() for a in self.axes],
                "single_axis_stop": [a.to_json() for a in self.stop_axes],
                "combined_fraction": self.combined_fraction,
                "sampled_fraction": self.sampled_fraction, "samples": self.samples, "seed": self.seed,
                "translation_slices": self.heave_slices}


def translation_slice(platform: Platform, plane: str, kind: str = "functional", n_dirs: int = 72) -> dict:
    """Boundary of the reachable translations in the ``x-z`` or ``y-z`` plane (attitude level),
    found by bisection along ``n_dirs`` rays from neutral."""
    if plane not in ("x-z", "y-z"):
        raise InputError("plane", plane, "must be 'x-z' or 'y-z'")
    a = 0 if plane == "x-z" else 1
    span = _search_span(platform, 0)
    hor, ver = [], []
    for th in np.linspace(0.0, 2 * math.pi, n_dirs, endpoint=False):
        d = np.zeros(6)
        d[a], d[2] = math.cos(th), math.sin(th)
        lo, hi = 0.0, span
        # bracket the first exit by marching, then bisect
        k_hi = None
        for k in range(1, 201):
            if not within_limits(platform, d * span * k / 200, kind)[0]:
                k_hi = k
                break
        if k_hi is None:
            r = span
        else:
            lo, hi = span * (k_hi - 1) / 200, span * k_hi / 200
            while hi - lo > 1e-6:
                mid = 0.5 * (lo + hi)
                if within_limits(platform, d * mid, kind)[0]:
                    lo = mid
                else:
                    hi = mid
            r = lo
        hor.append(r * math.cos(th))
        ver.append(r * math.sin(th))
    return {"plane": plane, "horizontal": hor, "vertical": ver}


def envelope(platform: Platform, kind: str = "functional", samples: int = 2000, seed: int = 0,
             slices: bool = False) -> Envelope:
    """Single-axis limits (``kind`` and stop-to-stop), the all-combinations fraction and the
    fraction of ``samples`` random poses in the single-axis box that are reachable."""
    if samples < 0:
        raise InputError("samples", samples, "must not be negative")
    lims = single_axis_limits(platform, kind)
    stop = lims if kind == "stop" else single_axis_limits(platform, "stop")
    frac = combined_fraction(platform, lims, kind)
    rng = np.random.default_rng(seed)
    hits = 0
    for _ in range(samples):
        u = rng.uniform(-1.0, 1.0, 6)
        q = np.array([u[i] * (lims[i].positive if u[i] > 0 else lims[i].negative) for i in range(6)])
        hits += within_limits(platform, q, kind)[0]
    sl = {}
    if slices:
        for plane in ("x-z", "y-z"):
            sl[plane] = translation_slice(platform, plane, kind)
    return Envelope(kind, lims, stop, frac, hits / samples if samples else None, samples, seed, sl)
