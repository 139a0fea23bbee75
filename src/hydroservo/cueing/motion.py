"""Aircraft motion, the input of the motion cueing: specific force and angular rate in body axes.

Frames and signs (docs/cueing.md): body axes x forward, y left, z up, the platform's convention
(hydroservo.platform.geometry).  The specific force is f = a - g_vec with g_vec = [0, 0, -g] in
the inertial frame, resolved in body axes, so an aircraft at rest, level, reads f = [0, 0, +g];
a forward acceleration a gives f_x = +a.  The angular rate [wx, wy, wz] is the body rate about
x, y, z (right hand): with y left and z up a positive wy pitches the nose *down* and a positive
wz yaws it *left*.  Data in conventional aircraft axes (x forward, y right, z down) are read
with ``axes="frd"``: that frame is the 180-degree rotation of this one about x, so y and z
change sign in both vectors (a proper rotation, so the angular rate transforms like f).

Sources: the definitions of specific force and body rates are those of the classical wash-out
literature (Reid & Nahon, "Flight simulation motion-base drive algorithms: Part 1", UTIAS
Report 296, 1985, §2; Conrad & Schmidt, NASA CR-1601, 1970).  The built-in manoeuvres are test
signals of the kinds the seed names (seed 000 §1: "rough air turbulence, engine effects ...
ground roughness"; §2.1: vibration up to 10 Hz); their shapes are assumptions stated in each
function.
"""

from __future__ import annotations

import csv
import io
import math
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from scipy import signal

from hydroservo import units
from hydroservo.errors import InputError, did_you_mean


#: CSV columns: name -> (SI unit, default unit when the header gives none, meaning)
COLUMNS: dict[str, tuple[str, str, str]] = {
    "time": ("s", "s", "time"),
    "fx": ("m/s**2", "m/s**2", "specific force along body x (forward)"),
    "fy": ("m/s**2", "m/s**2", "specific force along body y (left; right with axes='frd')"),
    "fz": ("m/s**2", "m/s**2", "specific force along body z (up; down with axes='frd'); +g at rest"),
    "wx": ("rad/s", "rad/s", "body angular rate about x (roll rate)"),
    "wy": ("rad/s", "rad/s", "body angular rate about y (pitch rate)"),
    "wz": ("rad/s", "rad/s", "body angular rate about z (yaw rate)"),
}
REQUIRED = tuple(COLUMNS)


@dataclass
class AircraftMotion:
    """Aircraft motion on a time grid: ``t`` (n,), ``specific_force`` (n, 3) m/s^2 and
    ``angular_rate`` (n, 3) rad/s, body axes x forward, y left, z up."""

    t: np.ndarray
    specific_force: np.ndarray
    angular_rate: np.ndarray
    name: str = "motion"
    source: str = ""

    def __post_init__(self):
        self.t, self.specific_force, self.angular_rate = check_motion(self.t, self.specific_force, self.angular_rate)

    @property
    def dt(self) -> float:
        return float(self.t[1] - self.t[0])

    def is_uniform(self, rtol: float = 1e-6) -> bool:
        d = np.diff(self.t)
        return bool(np.all(np.abs(d - d.mean()) <= rtol * d.mean()))

    def resample(self, rate: float) -> "AircraftMotion":
        """Linear interpolation onto a uniform grid at ``rate`` samples per second (Hz)."""
        if not (rate > 0 and math.isfinite(rate)):
            raise InputError("rate", rate, "must be a positive sample rate in Hz")
        n = int(math.floor((self.t[-1] - self.t[0]) * rate + 1e-9)) + 1
        t = self.t[0] + np.arange(n) / rate
        f = np.column_stack([np.interp(t, self.t, self.specific_force[:, i]) for i in range(3)])
        w = np.column_stack([np.interp(t, self.t, self.angular_rate[:, i]) for i in range(3)])
        return AircraftMotion(t, f, w, self.name, self.source)


def check_motion(t, specific_force, angular_rate) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Validate the arrays of an aircraft motion (shapes, finiteness, increasing time)."""
    t = np.asarray(t, float)
    f = np.asarray(specific_force, float)
    w = np.asarray(angular_rate, float)
    if t.ndim != 1 or t.size < 2:
        raise InputError("t", f"shape {t.shape}", "must be a 1-D time grid with at least two samples")
    for name, a in (("specific_force", f), ("angular_rate", w)):
        if a.shape != (t.size, 3):
            raise InputError(name, f"shape {a.shape}", f"must have shape ({t.size}, 3): one [x, y, z] row per time")
        if not np.all(np.isfinite(a)):
            i = int(np.argwhere(~np.isfinite(a))[0, 0])
            raise InputError(f"{name}[{i}]", a[i].tolist(), "must be finite")
    if not np.all(np.isfinite(t)) or np.any(np.diff(t) <= 0):
        i = int(np.argmax(~(np.diff(t) > 0))) + 1 if np.all(np.isfinite(t)) else 0
        raise InputError(f"t[{i}]", float(t[i]), "time must be finite and strictly increasing")
    return t, f, w


# ---------------------------------------------------------------------------------------------
# CSV
# ---------------------------------------------------------------------------------------------

def read_flight_csv(path: str | Path, axes: str | None = None) -> AircraftMotion:
    """Read an aircraft-motion CSV.

    Format: lines starting with ``#`` are comments; the header names the seven columns
    ``time, fx, fy, fz, wx, wy, wz`` in any order, each optionally with its unit in brackets
    (``time [s]``, ``fx [m/s**2]``, ``wx [deg/s]``; any unit pint reads).  Without a bracket the
    default unit applies: s, m/s**2, rad/s.  Time must increase strictly.  ``axes`` is ``"flu"``
    (x forward, y left, z up, the default) or ``"frd"`` (x forward, y right, z down: y and z of
    both vectors change sign); a comment line ``# axes = frd`` in the file sets it when the
    argument is not given.  An unknown, missing or repeated column, a wrong unit or a
    non-numeric cell raises :class:`InputError` naming the file, line and column.
    """
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise InputError("input", str(p), "file not found") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError("input", str(p), f"cannot be read: {exc}") from None
    return parse_flight_csv(text, str(p), axes=axes)


def parse_flight_csv(text: str, source: str = "<csv>", axes: str | None = None) -> AircraftMotion:
    """Parse the text of an aircraft-motion CSV (see :func:`read_flight_csv`)."""
    if axes is None:
        m = re.search(r"^\s*#\s*axes\s*=\s*(\S+)\s*$", text, re.MULTILINE)
        axes = m.group(1) if m else "flu"
    if axes not in ("flu", "frd"):
        raise InputError("axes", axes, "must be 'flu' (x forward, y left, z up) or 'frd' (x forward, y right, z down)")
    header: list[str] | None = None
    header_line = 0
    cols: dict[str, tuple[int, float]] = {}
    rows: list[tuple[int, list[str]]] = []
    for lineno, line in enumerate(text.splitlines(), start=1):
        stripped = line.strip()
        if not stripped or stripped.startswith("#"):
            continue
        cells = next(csv.reader(io.StringIO(line)))
        if header is not None:
            rows.append((lineno, cells))
            continue
        header, header_line = cells, lineno
        cols = {k: (j, factor) for k, (j, _, factor) in units.csv_header(
            cells, {k: (v[0], v[1]) for k, v in COLUMNS.items()}, REQUIRED, f"{source}: line {lineno}", cutoff=0.5).items()}
    if header is None:
        raise InputError("input", source, "has no header line")
    if len(rows) < 2:
        raise InputError("input", source, f"has {len(rows)} data row(s); at least 2 are needed")
    data = np.empty((len(rows), len(REQUIRED)))
    for r, (lineno, cells) in enumerate(rows):
        if len(cells) != len(header):
            raise InputError(f"{source}: line {lineno}", ",".join(cells),
                             f"has {len(cells)} cells; the header (line {header_line}) has {len(header)}")
        for k, name in enumerate(REQUIRED):
            j, factor = cols[name]
            cell = cells[j].strip()
            try:
                x = float(cell)
            except ValueError:
                raise InputError(f"{source}: line {lineno}: column '{name}'", cell, "is not a number") from None
            if not math.isfinite(x):
                raise InputError(f"{source}: line {lineno}: column '{name}'", cell, "must be finite")
            data[r, k] = x * factor
    t = data[:, 0]
    bad = np.flatnonzero(np.diff(t) <= 0)
    if bad.size:
        lineno = rows[bad[0] + 1][0]
        raise InputError(f"{source}: line {lineno}: column 'time'", rows[bad[0] + 1][1][cols['time'][0]],
                         "must be greater than the previous time (time must increase strictly)")
    f, w = data[:, 1:4].copy(), data[:, 4:7].copy()
    if axes == "frd":
        f[:, 1:] *= -1.0
        w[:, 1:] *= -1.0
    return AircraftMotion(t, f, w, name=Path(source).stem, source=source)


def write_flight_csv(path: str | Path, motion: AircraftMotion, comment: str = "") -> None:
    """Write an aircraft motion in the CSV format of :func:`read_flight_csv` (SI units, flu axes)."""
    lines = [f"# {c}" for c in comment.splitlines()] if comment else []
    lines.append("time [s],fx [m/s**2],fy [m/s**2],fz [m/s**2],wx [rad/s],wy [rad/s],wz [rad/s]")
    for i in range(motion.t.size):
        vals = [motion.t[i], *motion.specific_force[i], *motion.angular_rate[i]]
        lines.append(",".join(f"{v:.9g}" for v in vals))
    Path(path).write_text("\n".join(lines) + "\n", encoding="utf-8")


# ---------------------------------------------------------------------------------------------
# Built-in manoeuvres
# ---------------------------------------------------------------------------------------------

_AXES = {"x": 0, "y": 1, "z": 2, "roll": 3, "pitch": 4, "yaw": 5}
MANOEUVRES = ("step", "sine", "turbulence", "landing-bump", "engine-vibration")


def _param(params: dict, name: str, unit: str, default: Any, used: set) -> float:
    used.add(name)
    v = params.get(name, default)
    if isinstance(v, (int, float)) and not isinstance(v, bool):
        if not math.isfinite(v):
            raise InputError(name, v, "must be finite")
        return float(v)   # SI number
    return units.parse(v, unit, name)


def _axis(params: dict, default: str, used: set) -> int:
    used.add("axis")
    a = params.get("axis", default)
    if a not in _AXES:
        raise InputError("axis", a, f"must be one of {', '.join(_AXES)}")
    return _AXES[a]


def manoeuvre(name: str, duration: float = 10.0, rate: float = 200.0, **params) -> AircraftMotion:
    """A built-in aircraft manoeuvre on a uniform grid of ``rate`` samples per second (Hz) over
    ``duration`` seconds.  Parameters take SI numbers or quantity strings:

    * ``step``: a step of ``amplitude`` (default 1 m/s^2; rad/s on a rotational axis) on ``axis``
      (x, y, z, roll, pitch, yaw; default x) at ``start`` (default 1 s): the step acceleration
      cue of seed 000 §6.6 (there a = 6 m/s^2 step with a_w = 0.5 m/s^2).
    * ``sine``: ``amplitude`` (default 1 m/s^2) at ``frequency`` (default 0.5 Hz) on ``axis``,
      starting at ``start`` (default 0 s).
    * ``turbulence``: Gaussian white noise (``seed``, default 0) through a second-order low-pass
      of ``bandwidth`` (default 1 Hz, damping 0.7), scaled to the rms ``rms`` (default 0.5 m/s^2)
      on each translational axis in ``axes`` (default "xyz") and ``angular_rms`` (default
      0.02 rad/s) on each rotational axis.  An assumed filtered-noise model, not a Dryden
      spectrum: the seed names "rough air turbulence" without a spectrum.
    * ``landing-bump``: a half-sine heave pulse of ``amplitude`` (default 0.5 g = 4.9 m/s^2)
      lasting ``width`` (default 0.2 s) at ``start`` (default 1 s) with a pitch-rate pulse
      ``pitch_rate`` (default 0) of the same shape (assumed touchdown shape).
    * ``engine-vibration``: a sinusoid of ``amplitude`` (default 0.05 g) at ``frequency``
      (default 8 Hz) on ``axis`` (default z) plus its second harmonic at ``harmonic`` x the
      amplitude (default 0.2); seed 000 §2.1 asks for 0.25 g vibration up to 10 Hz.

    The specific force is 1 g up ([0, 0, g]) plus the manoeuvre; ``gravity`` (default 9.80665
    m/s^2) sets g.  Unknown parameters are errors.
    """
    if name not in MANOEUVRES:
        raise InputError("manoeuvre", name, f"is not a built-in manoeuvre{did_you_mean(name, MANOEUVRES, cutoff=0.5)}; "
                                            f"expected one of {', '.join(MANOEUVRES)}")
    duration = _param({"duration": duration}, "duration", "s", None, set())
    rate = _param({"rate": rate}, "rate", "Hz", None, set())
    if duration <= 0 or rate <= 0:
        raise InputError("duration" if duration <= 0 else "rate", duration if duration <= 0 else rate,
                         "must be greater than zero")
    n = int(math.floor(duration * rate + 1e-9)) + 1
    if n < 2:
        raise InputError("duration", duration, f"gives fewer than two samples at {rate} Hz")
    t = np.arange(n) / rate
    used: set = set()
    g = _param(params, "gravity", "m/s**2", units.G_N, used)
    x = np.zeros((n, 6))   # [fx, fy, fz deviation, wx, wy, wz]

    def amp_unit(axis: int) -> str:
        return "m/s**2" if axis < 3 else "rad/s"

    if name == "step":
        ax = _axis(params, "x", used)
        a = _param(params, "amplitude", amp_unit(ax), 1.0, used)
        t0 = _param(params, "start", "s", 1.0, used)
        x[t >= t0, ax] = a
    elif name == "sine":
        ax = _axis(params, "x", used)
        a = _param(params, "amplitude", amp_unit(ax), 1.0, used)
        fr = _param(params, "frequency", "Hz", 0.5, used)
        t0 = _param(params, "start", "s", 0.0, used)
        on = t >= t0
        x[on, ax] = a * np.sin(2 * math.pi * fr * (t[on] - t0))
    elif name == "turbulence":
        seed = params.get("seed", 0)
        used.add("seed")
        if isinstance(seed, bool) or not isinstance(seed, int):
            raise InputError("seed", seed, "must be an integer")
        bw = _param(params, "bandwidth", "Hz", 1.0, used)
        rms = _param(params, "rms", "m/s**2", 0.5, used)
        arms = _param(params, "angular_rms", "rad/s", 0.02, used)
        used.add("axes")
        axes = params.get("axes", "xyz")
        if not isinstance(axes, str) or any(c not in "xyz" for c in axes):
            raise InputError("axes", axes, "must be a string of the translational axes to excite, e.g. 'xyz'")
        rng = np.random.default_rng(seed)
        wn = 2 * math.pi * bw
        lp = signal.lti([wn * wn], [1.0, 2 * 0.7 * wn, wn * wn])
        for k in range(6):
            target = (rms if "xyz"[k] in axes else 0.0) if k < 3 else arms
            if target == 0.0:
                continue
            _, y, _ = signal.lsim(lp, rng.standard_normal(n), t)
            x[:, k] = target * y / np.sqrt(np.mean(y**2))
    elif name == "landing-bump":
        a = _param(params, "amplitude", "m/s**2", 0.5 * g, used)
        width = _param(params, "width", "s", 0.2, used)
        t0 = _param(params, "start", "s", 1.0, used)
        qr = _param(params, "pitch_rate", "rad/s", 0.0, used)
        on = (t >= t0) & (t <= t0 + width)
        shape = np.zeros(n)
        shape[on] = np.sin(math.pi * (t[on] - t0) / width)
        x[:, 2] = a * shape
        x[:, 4] = qr * shape
    elif name == "engine-vibration":
        ax = _axis(params, "z", used)
        a = _param(params, "amplitude", amp_unit(ax), 0.05 * g, used)
        fr = _param(params, "frequency", "Hz", 8.0, used)
        h = _param(params, "harmonic", "", 0.2, used)
        x[:, ax] = a * (np.sin(2 * math.pi * fr * t) + h * np.sin(4 * math.pi * fr * t))
    unknown = sorted(set(params) - used)
    if unknown:
        raise InputError(f"manoeuvre {name}", unknown[0], f"is not a parameter of this manoeuvre; it takes "
                                                          f"{', '.join(sorted(used))}")
    f = x[:, :3].copy()
    f[:, 2] += g
    return AircraftMotion(t, f, x[:, 3:].copy(), name=name, source=f"manoeuvre {name}")
