"""Ulrich's test method: bulk modulus and constructive length from compression data.

Seed 001 (Ulrich 1971), "Description of the test device" and Figs. 5, 7, 8.
The piston is held at an oil-column length ``l``.  The test chamber is shut off at
p_s/2 and the other chamber is raised to p_s, so the test chamber's pressure rises
by ``dp`` (p_s/2 in Ulrich's rig) and a dial gauge reads the piston travel ``dl``,
the compression of the test column.  The isothermal law of a liquid (eq. 13-14,
``dl / l = dp / beta``) holds for the *effective* length of eq. 15,

    dl = (dp / beta) (l + l_d + l_c)                                    (eqs. 13-15)

so the straight lines of constant ``dp`` versus ``l`` (Figs. 5 and 8) all cross the
axis dl = 0 at the common point A, l = -(l_d + l_c), and their slopes are dp/beta
("constant pressure drop curves give the value of beta", §"The bulk modulus").

The model is linear in a = 1/beta and b = (l_d + l_c)/beta:

    dl_i = a (dp_i l_i) + b dp_i,

so one ordinary (or, with per-row uncertainties, weighted) linear least-squares fit
over *all* rows gives a, b and their covariance; beta = 1/a and l_0 = l_d + l_c =
b/a with standard errors by first-order propagation (the Jacobian of the smooth
map (a, b) -> (beta, l_0)), which is exactly the Gauss-Newton covariance of a
nonlinear fit in (beta, l_0) (tests cross-check against scipy.optimize.curve_fit).

The data determine only the sum l_0 = l_d + l_c (they enter eq. 15 only as a sum):
the dead length l_d (dead volume / ram area, a geometric quantity) must be given to
separate the constructive length l_c = l_0 - l_d.  The volume coefficient
k_vol = 1 + (l_d + l_c)/l_s (eqs. 16-17) needs only l_0.

Assumptions: beta constant over the pressure range of the test (the tangent
modulus at the test pressure), the seal compliance linear in pressure (Ulrich's
finding that the lines of Fig. 5 are straight and meet in one point), no air, no
leakage past the piston during a reading, additive gauge error of equal variance
(or the given per-row sigma).  Derivation and the CSV format: docs/physics/ulrich-fit.md.
"""

from __future__ import annotations

import csv
import io
import math
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from hydroservo import units
from hydroservo.calcs.stiffness import effective_length, volume_coefficient
from hydroservo.errors import InputError

#: CSV columns: name -> (SI unit, description).  Header cells are "name [unit]".
COLUMNS: dict[str, tuple[str, str]] = {
    "oil_column_length": ("m", "geometric oil-column length l of the test chamber (piston to head)"),
    "pressure_drop": ("Pa", "pressure rise dp of the shut-off chamber (p_s/2 in Ulrich's rig)"),
    "compression": ("m", "measured piston travel dl (dial gauge)"),
    "compression_sigma": ("m", "optional: standard uncertainty of each dl reading"),
}
REQUIRED = ("oil_column_length", "pressure_drop", "compression")
#: metadata keys accepted as "# key = quantity" comment lines
METADATA = {"dead_length": "m"}

# --------------------------------------------------------------------------
# Model
# --------------------------------------------------------------------------


def compression(column_length: Any, pressure_drop: Any, bulk_modulus: float,
                dead_length: float = 0.0, constructive_length: float = 0.0) -> Any:
    """Compression of a trapped oil column, dl = (dp / beta) l_eff with
    l_eff = l + l_d + l_c (seed 001 eqs. 13-15; :func:`effective_length`).
    Vectorised over ``column_length`` and ``pressure_drop``; SI in, metres out."""
    l_eff = effective_length(np.asarray(column_length, dtype=float), dead_length, constructive_length)
    out = np.asarray(pressure_drop, dtype=float) / bulk_modulus * l_eff
    return float(out) if out.ndim == 0 else out


# --------------------------------------------------------------------------
# Data
# --------------------------------------------------------------------------


@dataclass(frozen=True)
class UlrichData:
    """Compression test data in SI (m, Pa, m), one entry per reading."""

    column_length: np.ndarray
    pressure_drop: np.ndarray
    compression: np.ndarray
    sigma: np.ndarray | None = None
    dead_length: float | None = None
    source: str = "<data>"


def read_ulrich_csv(path: str | Path) -> UlrichData:
    """Read a compression-test CSV (format: docs/physics/ulrich-fit.md).

    Lines starting with ``#`` are comments; ``# dead_length = 4 mm`` gives the dead
    length.  The header names the columns with their units in brackets, e.g.
    ``oil_column_length [mm],pressure_drop [bar],compression [um]``; units are any
    pint reads.  Raises :class:`InputError` naming the file, row and column of the
    first problem (rows are counted as file lines, from 1).
    """
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise InputError("data", str(p), "file not found") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError("data", str(p), f"cannot be read: {exc}") from None
    return parse_ulrich_csv(text, str(p))


def parse_ulrich_csv(text: str, source: str = "<data>") -> UlrichData:
    """Parse the text of a compression-test CSV (see :func:`read_ulrich_csv`)."""
    meta: dict[str, float] = {}
    header: list[str] | None = None
    header_line = 0
    cols: dict[str, tuple[int, str, float]] = {}
    rows: list[tuple[int, list[str]]] = []
    lines = text.splitlines()
    for lineno, line in enumerate(lines, start=1):
        stripped = line.strip()
        if not stripped:
            continue
        if stripped.startswith("#"):
            m = re.match(r"#\s*([A-Za-z_]+)\s*=\s*(.+?)\s*$", stripped)
            if m and m.group(1) in METADATA:
                meta[m.group(1)] = units.parse(m.group(2), METADATA[m.group(1)], f"{source}: line {lineno}: {m.group(1)}")
            continue
        cells = next(csv.reader(io.StringIO(line)))
        if header is None:
            header, header_line = cells, lineno
            cols = units.csv_header(cells, {k: (v[0], None) for k, v in COLUMNS.items()}, REQUIRED,
                                    f"{source}: line {lineno}")
            continue
        rows.append((lineno, cells))
    if header is None:
        raise InputError("data", source, "has no header line (and no data)")
    if len(rows) < 3:
        raise InputError("data", source, f"has {len(rows)} data row(s); the fit of beta and l_d + l_c needs at least 3")

    values: dict[str, list[float]] = {c: [] for c in cols}
    for lineno, cells in rows:
        if len(cells) != len(header):
            raise InputError(f"{source}: line {lineno}", line_text(cells),
                             f"has {len(cells)} cells; the header (line {header_line}) has {len(header)}")
        for name, (j, unit, factor) in cols.items():
            cell = cells[j].strip()
            where = f"{source}: line {lineno}: column '{name}'"
            try:
                x = float(cell)
            except ValueError:
                raise InputError(where, cell, f"is not a number (the unit, {unit}, is in the header)") from None
            if not math.isfinite(x):
                raise InputError(where, cell, "must be finite")
            si = x * factor
            if name in ("oil_column_length", "compression_sigma") and si <= 0:
                raise InputError(where, cell, "must be greater than zero")
            if name == "pressure_drop" and si == 0:
                raise InputError(where, cell, "must not be zero (a reading without a pressure change carries no information)")
            values[name].append(si)

    def arr(name: str) -> np.ndarray:
        return np.asarray(values[name], dtype=float)

    return UlrichData(arr("oil_column_length"), arr("pressure_drop"), arr("compression"),
                      arr("compression_sigma") if "compression_sigma" in cols else None,
                      meta.get("dead_length"), source)


def line_text(cells: list[str]) -> str:
    return ",".join(cells)


# --------------------------------------------------------------------------
# Fit
# --------------------------------------------------------------------------


@dataclass(frozen=True)
class Estimate:
    """A fitted value with its standard error, SI unit."""

    value: float
    stderr: float
    unit: str

    def to_json(self) -> dict:
        return {"value": float(self.value), "stderr": float(self.stderr), "unit": self.unit}


@dataclass(frozen=True)
class PressureGroup:
    """Straight line through the readings at one pressure drop (one line of Fig. 5/8)."""

    pressure_drop: float
    points: int
    bulk_modulus: float          # dp / slope
    offset_length: float         # intercept / slope = l_d + l_c (distance to point A)


@dataclass(frozen=True)
class UlrichFit:
    """Result of :func:`fit_ulrich`.  ``covariance`` is that of (beta, l_d + l_c) in SI."""

    bulk_modulus: float
    offset_length: float
    covariance: np.ndarray
    dead_length: float | None
    residuals: np.ndarray
    dof: int
    weighted: bool
    groups: list[PressureGroup] = field(default_factory=list)

    @property
    def bulk_modulus_stderr(self) -> float:
        return math.sqrt(max(self.covariance[0, 0], 0.0))

    @property
    def offset_length_stderr(self) -> float:
        return math.sqrt(max(self.covariance[1, 1], 0.0))

    @property
    def correlation(self) -> float:
        """Correlation coefficient of the beta and l_d + l_c estimates."""
        d = self.bulk_modulus_stderr * self.offset_length_stderr
        return float(self.covariance[0, 1] / d) if d > 0 else 0.0

    @property
    def residual_rms(self) -> float:
        """Root-mean-square of the compression residuals (m)."""
        return float(np.sqrt(np.mean(self.residuals**2)))

    def constructive_length(self) -> Estimate:
        """l_c = (l_d + l_c) - l_d with the given dead length (0 if none was given,
        so l_c then contains the dead length).  The dead length is taken as exact."""
        return Estimate(self.offset_length - (self.dead_length or 0.0), self.offset_length_stderr, "m")

    def volume_coefficient(self, column_length: float) -> Estimate:
        """k_vol = 1 + (l_d + l_c)/l_s at oil-column length l_s (seed 001 eqs. 16-17,
        :func:`hydroservo.calcs.stiffness.volume_coefficient`)."""
        _positive("column_length", column_length)
        return Estimate(volume_coefficient(column_length, self.offset_length, 0.0),
                        self.offset_length_stderr / column_length, "")

    def effective_length(self, column_length: float) -> Estimate:
        """l_eff = l_s + l_d + l_c (seed 001 eq. 15)."""
        _positive("column_length", column_length)
        return Estimate(effective_length(column_length, self.offset_length, 0.0), self.offset_length_stderr, "m")

    def apparent_bulk_modulus(self, column_length: float) -> Estimate:
        """beta l_s / l_eff = beta / k_vol: the modulus that the geometric column length
        alone would seem to have (the discrepancy Ulrich explains), with its standard
        error from the full covariance."""
        _positive("column_length", column_length)
        b, l0, ls = self.bulk_modulus, self.offset_length, column_length
        value = b * ls / (ls + l0)
        g = np.array([ls / (ls + l0), -b * ls / (ls + l0) ** 2])
        return Estimate(value, float(math.sqrt(max(g @ self.covariance @ g, 0.0))), "Pa")

    def to_json(self, column_length: float | None = None) -> dict:
        out = {
            "bulk_modulus": Estimate(self.bulk_modulus, self.bulk_modulus_stderr, "Pa").to_json(),
            "offset_length": Estimate(self.offset_length, self.offset_length_stderr, "m").to_json(),
            "constructive_length": self.constructive_length().to_json(),
            "dead_length": {"value": float(self.dead_length or 0.0), "stderr": 0.0, "unit": "m",
                            "given": self.dead_length is not None},
            "correlation": self.correlation,
            "residual_rms": {"value": self.residual_rms, "unit": "m"},
            "points": int(self.residuals.size),
            "dof": self.dof,
            "weighted": self.weighted,
            "groups": [{"pressure_drop": {"value": g.pressure_drop, "unit": "Pa"}, "points": g.points,
                        "bulk_modulus": {"value": g.bulk_modulus, "unit": "Pa"},
                        "offset_length": {"value": g.offset_length, "unit": "m"}} for g in self.groups],
        }
        if column_length is not None:
            out["column_length"] = {"value": float(column_length), "unit": "m"}
            out["effective_length"] = self.effective_length(column_length).to_json()
            out["volume_coefficient"] = self.volume_coefficient(column_length).to_json()
            out["apparent_bulk_modulus"] = self.apparent_bulk_modulus(column_length).to_json()
        return out


def _positive(name: str, x: float) -> None:
    if not (isinstance(x, (int, float)) and math.isfinite(x) and x > 0):
        raise InputError(name, x, "must be a positive length")


def fit_ulrich(column_length: Any, pressure_drop: Any, compression_: Any, sigma: Any = None,
               dead_length: float | None = None) -> UlrichFit:
    """Least-squares fit of dl = (dp/beta)(l + l_0), l_0 = l_d + l_c (seed 001 eqs. 13-15, Figs. 5, 8).

    Linear least squares in (1/beta, l_0/beta) over all rows (weighted by 1/sigma^2
    when ``sigma`` is given), covariance s^2 (X'X)^-1 with s^2 = RSS/(n - 2) (or
    (X'WX)^-1 with absolute sigma), propagated to (beta, l_0) with the Jacobian.
    Raises :class:`InputError` on shape problems, fewer than 3 readings, a single
    oil-column length (beta and l_0 then cannot be told apart) or a fit that gives
    a non-positive slope (no finite positive bulk modulus).
    """
    l = np.asarray(column_length, dtype=float).ravel()
    dp = np.asarray(pressure_drop, dtype=float).ravel()
    y = np.asarray(compression_, dtype=float).ravel()
    if not (l.size == dp.size == y.size):
        raise InputError("compression", f"{y.size} values", f"must have as many values as oil_column_length ({l.size}) and pressure_drop ({dp.size})")
    for name, v in (("oil_column_length", l), ("pressure_drop", dp), ("compression", y)):
        if not np.all(np.isfinite(v)):
            raise InputError(name, v.tolist(), "must be finite")
    if l.size < 3:
        raise InputError("compression", l.size, "readings: at least 3 are needed to fit beta and l_d + l_c with an uncertainty")
    if np.any(dp == 0):
        raise InputError("pressure_drop", 0.0, "must not be zero")
    if np.ptp(l) <= 1e-12 * np.max(np.abs(l)):
        raise InputError("oil_column_length", float(l[0]), "is the same in every reading; at least two different oil-column lengths are needed")
    if dead_length is not None and not (math.isfinite(dead_length) and dead_length >= 0):
        raise InputError("dead_length", dead_length, "must be a non-negative length")
    w = None
    if sigma is not None:
        s = np.asarray(sigma, dtype=float).ravel()
        if s.size != l.size or not np.all(np.isfinite(s)) or np.any(s <= 0):
            raise InputError("compression_sigma", s.tolist(), f"must hold {l.size} positive finite values")
        w = 1.0 / s

    x = np.column_stack([dp * l, dp])
    xw, yw = (x, y) if w is None else (x * w[:, None], y * w)
    scale = np.linalg.norm(xw, axis=0)          # column scaling for conditioning
    xs = xw / scale
    coef_s, _, rank, _ = np.linalg.lstsq(xs, yw, rcond=None)
    if rank < 2:
        raise InputError("oil_column_length", l.tolist(), "does not vary enough to separate beta from l_d + l_c")
    coef = coef_s / scale
    a, b = coef
    if not a > 0:
        raise InputError("compression", y.tolist(), f"does not grow with oil_column_length x pressure_drop (slope 1/beta = {a:.4g} 1/Pa); no positive bulk modulus fits these data")
    resid = y - x @ coef
    dof = l.size - 2
    inv_s = np.linalg.inv(xs.T @ xs)
    cov_ab = inv_s / np.outer(scale, scale)
    if w is None:
        s2 = float(resid @ resid) / dof if dof > 0 else 0.0
        cov_ab = cov_ab * s2
    # (a, b) -> (beta = 1/a, l0 = b/a)
    jac = np.array([[-1.0 / a**2, 0.0], [-b / a**2, 1.0 / a]])
    cov = jac @ cov_ab @ jac.T
    return UlrichFit(1.0 / a, b / a, cov, dead_length, resid, dof, w is not None, _groups(l, dp, y))


def _groups(l: np.ndarray, dp: np.ndarray, y: np.ndarray) -> list[PressureGroup]:
    """One straight line per pressure drop with two or more distinct lengths (Fig. 5)."""
    out = []
    for p in np.unique(np.round(dp, 6)):
        m = np.isclose(dp, p, rtol=1e-9, atol=1e-6)
        if np.unique(l[m]).size < 2:
            continue
        slope, icept = np.polyfit(l[m], y[m], 1)
        if slope > 0:
            out.append(PressureGroup(float(p), int(m.sum()), float(p / slope), float(icept / slope)))
    return out


def fit_ulrich_data(data: UlrichData, dead_length: float | None = None) -> UlrichFit:
    """:func:`fit_ulrich` on the rows of a CSV; ``dead_length`` overrides the file's."""
    return fit_ulrich(data.column_length, data.pressure_drop, data.compression, data.sigma,
                      data.dead_length if dead_length is None else dead_length)


# --------------------------------------------------------------------------
# Figure
# --------------------------------------------------------------------------


def plot_ulrich_fit(data: UlrichData, fit: UlrichFit, path: str | Path, title: str = "") -> str:
    """Compression versus oil-column length at each pressure drop with the fitted lines
    extended to the common point A at l = -(l_d + l_c) (seed 001 Figs. 5 and 8)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(8, 5.5))
    l_mm = data.column_length * 1e3
    x_line = np.linspace(-fit.offset_length, float(np.max(data.column_length)) * 1.05, 50)
    for p in np.unique(data.pressure_drop):
        m = np.isclose(data.pressure_drop, p)
        label = f"dp = {p / 1e5:.4g} bar"
        pts = ax.plot(l_mm[m], data.compression[m] * 1e6, "o", label=label)[0]
        ax.plot(x_line * 1e3, compression(x_line, p, fit.bulk_modulus, fit.offset_length) * 1e6, "-",
                color=pts.get_color(), lw=1)
    ax.plot([-fit.offset_length * 1e3], [0.0], "k*", ms=10, label=f"A: l = -(l_d + l_c) = {-fit.offset_length * 1e3:.3g} mm")
    ax.axhline(0, color="grey", lw=0.5)
    ax.axvline(0, color="grey", lw=0.5)
    ax.set_xlabel("oil column l [mm]")
    ax.set_ylabel("compression dl [um]")
    ax.set_title(title or f"Ulrich test: beta = {fit.bulk_modulus / 1e9:.4g} +/- {fit.bulk_modulus_stderr / 1e9:.2g} GPa, "
                 f"l_d + l_c = {fit.offset_length * 1e3:.4g} +/- {fit.offset_length_stderr * 1e3:.2g} mm")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(str(path), dpi=110)
    plt.close(fig)
    return str(path)
