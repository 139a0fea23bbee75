"""Signal analysis of the acceptance tests (AGARD-AR-144 style), plain numpy on sampled data.

* :func:`harmonic` -- complex amplitude of one frequency over whole periods (least squares on
  sin / cos / offset; on a uniform grid spanning whole periods this is the DFT bin, the
  "faded sines on whole FFT bins" of AGARD-AR-144 §3);
* :func:`frequency_response` -- gain and phase of a response against its input at the drive
  frequency (the describing function when the amplitude is varied);
* :func:`noise_analysis` -- acceleration noise: what is left after removing the fundamental
  (rms, peak and the noise ratio rms(noise) / rms(fundamental)), AGARD-AR-144 §4;
* :func:`step_delay` / :func:`impulse_delay` -- transport delay: time from the input step
  (impulse) to the first response beyond a threshold fraction of the response's final value
  (peak) -- AGARD-AR-144 §6 and the FAA's "transport delay" test;
* :func:`time_to_fraction` -- dynamic threshold: time to 63 % of a small step;
* :func:`hysteresis_width` -- width of the response-versus-command loop of a very slow sine.

Reference: AGARD Advisory Report 144, "Dynamic characteristics of flight simulator motion
systems" (1979); the seed's acceptance tests (seed 000 §7) follow it.
"""

from __future__ import annotations

import math

import numpy as np

from hydroservo.errors import InputError


def _whole_periods(t: np.ndarray, frequency: float, t_from: float) -> np.ndarray:
    if not frequency > 0:
        raise InputError("frequency", frequency, "must be positive")
    # a record that ends a sample short of a whole period still counts it (the analysis then
    # spans the record's end)
    periods = math.floor((t[-1] - t_from) * frequency + 1e-3)
    if periods < 1:
        raise InputError("t_from", t_from, f"leaves less than one period of {frequency:g} Hz in the record")
    return (t >= t_from - 1e-12) & (t <= t_from + periods / frequency + 1e-12)


def harmonic(t, x, frequency: float, t_from: float = 0.0) -> complex:
    """Complex amplitude c of x(t) ~ Re(c e^{i w t}) + offset over whole periods from ``t_from``
    (|c| is the amplitude; angle(c) the phase of a cosine)."""
    t, x = np.asarray(t, float), np.asarray(x, float)
    sel = _whole_periods(t, frequency, t_from)
    w = 2 * math.pi * frequency
    basis = np.column_stack([np.cos(w * t[sel]), np.sin(w * t[sel]), np.ones(int(sel.sum()))])
    a, b, _ = np.linalg.lstsq(basis, x[sel], rcond=None)[0]
    return complex(a, -b)


def frequency_response(t, u, y, frequency: float, t_from: float = 0.0) -> dict:
    """Gain (ratio and dB) and phase (deg, negative = lag) of y against u at ``frequency``."""
    cu = harmonic(t, u, frequency, t_from)
    cy = harmonic(t, y, frequency, t_from)
    if abs(cu) == 0:
        raise InputError("input", 0.0, "has no component at the drive frequency")
    h = cy / cu
    return {"gain": abs(h), "gain_db": 20 * math.log10(max(abs(h), 1e-300)),
            "phase_deg": math.degrees(math.atan2(h.imag, h.real))}


def noise_analysis(t, a, frequency: float, t_from: float = 0.0) -> dict:
    """Acceleration noise of a sine run: residual after the fundamental (and the mean)."""
    t, a = np.asarray(t, float), np.asarray(a, float)
    sel = _whole_periods(t, frequency, t_from)
    c = harmonic(t, a, frequency, t_from)
    w = 2 * math.pi * frequency
    fund = (c * np.exp(1j * w * t[sel])).real
    resid = a[sel] - fund
    resid -= resid.mean()
    rms_f = abs(c) / math.sqrt(2)
    rms_n = float(np.sqrt(np.mean(resid**2)))
    return {"fundamental_amplitude": abs(c), "noise_rms": rms_n, "noise_peak": float(np.max(np.abs(resid))),
            "noise_ratio": rms_n / rms_f if rms_f > 0 else math.inf, "residual": resid, "t": t[sel]}


def step_delay(t, y, t_step: float, threshold: float = 0.05) -> float:
    """Time from the step at ``t_step`` until |y - y(t_step)| first exceeds ``threshold`` of the
    final change (linear interpolation between samples)."""
    t, y = np.asarray(t, float), np.asarray(y, float)
    i0 = int(np.searchsorted(t, t_step))
    if i0 >= len(t) - 1:
        raise InputError("t_step", t_step, "must lie before the end of the record")
    dy = y - y[i0]
    final = dy[-1]
    if final == 0:
        raise InputError("response", 0.0, "does not change after the step")
    level = threshold * abs(final)
    s = np.abs(dy[i0:])
    k = int(np.argmax(s > level))
    if s[k] <= level:
        raise InputError("response", float(final), "never passes the threshold")
    j = i0 + k
    if k == 0:
        return float(t[j] - t_step)
    f = (level - s[k - 1]) / (s[k] - s[k - 1])
    return float(t[j - 1] + f * (t[j] - t[j - 1]) - t_step)


def impulse_delay(t, y, t_pulse: float, threshold: float = 0.05) -> float:
    """Time from the pulse at ``t_pulse`` until |y - y(t_pulse)| first exceeds ``threshold`` of
    its peak."""
    t, y = np.asarray(t, float), np.asarray(y, float)
    i0 = int(np.searchsorted(t, t_pulse))
    dy = np.abs(y[i0:] - y[i0])
    peak = dy.max()
    if peak == 0:
        raise InputError("response", 0.0, "does not respond to the pulse")
    k = int(np.argmax(dy > threshold * peak))
    if k == 0:
        return float(t[i0] - t_pulse)
    f = (threshold * peak - dy[k - 1]) / (dy[k] - dy[k - 1])
    return float(t[i0 + k - 1] + f * (t[i0 + k] - t[i0 + k - 1]) - t_pulse)


def time_to_fraction(t, y, t_step: float, fraction: float = 0.632, final: float | None = None) -> float:
    """Time after ``t_step`` for y to cover ``fraction`` of its change (of ``final`` - y(t_step)
    when given, else of the change at the end of the record)."""
    t, y = np.asarray(t, float), np.asarray(y, float)
    i0 = int(np.searchsorted(t, t_step))
    y0 = y[i0]
    target = (y[-1] if final is None else final) - y0
    if target == 0:
        raise InputError("response", 0.0, "does not change after the step")
    s = (y[i0:] - y0) / target
    k = int(np.argmax(s >= fraction))
    if s[k] < fraction:
        return math.inf
    if k == 0:
        return float(t[i0] - t_step)
    f = (fraction - s[k - 1]) / (s[k] - s[k - 1])
    return float(t[i0 + k - 1] + f * (t[i0 + k] - t[i0 + k - 1]) - t_step)


def hysteresis_width(cmd, resp, n_bins: int = 40) -> float:
    """Largest difference between the rising and falling branches of resp versus cmd over the
    middle 80 % of the command range (a slow sine: the loop's width, AGARD-AR-144 §5)."""
    cmd, resp = np.asarray(cmd, float), np.asarray(resp, float)
    d = np.gradient(cmd)
    lo, hi = np.percentile(cmd, 10), np.percentile(cmd, 90)
    grid = np.linspace(lo, hi, n_bins)
    width = 0.0
    up, down = d > 0, d < 0
    if up.sum() < 3 or down.sum() < 3:
        raise InputError("command", "monotonic", "needs a rising and a falling branch (one full cycle or more)")
    for g in grid:
        ru = resp[up][np.argmin(np.abs(cmd[up] - g))]
        rd = resp[down][np.argmin(np.abs(cmd[down] - g))]
        width = max(width, abs(ru - rd))
    return float(width)


def omct_frequencies() -> np.ndarray:
    """The OMCT test frequencies 10^(k/5) rad/s, k = -5 .. 6 (0.1 to 15.85 rad/s)."""
    return 10.0 ** (np.arange(-5, 7) / 5.0)
