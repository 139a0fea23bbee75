"""Simulated frequency response (describing function) of the nonlinear channel.

Stepped sines of the position command at each frequency: gain and phase of the
fundamental by a DFT over whole periods after the start-up periods, and the
harmonic distortion (rms of harmonics 2..10 over the fundamental), for
comparison with the linearised Bode diagram (seed 000 Fig. 7.4-7.9 style).
"""

from __future__ import annotations

import math

import numpy as np

from hydroservo.design.schema import Design
from hydroservo.simulation.channel import Channel
from hydroservo.simulation.run import run_channel
from hydroservo.simulation.scenarios import SCENARIOS


def fundamental(t: np.ndarray, u: np.ndarray, f: float, n_periods: int) -> tuple[complex, float]:
    """Complex amplitude at f and total harmonic distortion over the last n_periods whole periods."""
    T = n_periods / f
    sel = t >= t[-1] - T - 1e-12
    ts, us = t[sel], u[sel] - np.mean(u[sel])
    def coef(k):
        return 2.0 / T * np.trapezoid(us * np.exp(-2j * math.pi * k * f * ts), ts)
    c1 = coef(1)
    harm = math.sqrt(sum(abs(coef(k)) ** 2 for k in range(2, 11)))
    return c1, (harm / abs(c1) if abs(c1) > 0 else float("nan"))


def simulated_response(design: Design, frequencies, amplitude: float | None = None, position: float | None = None,
                       output: str = "position", periods: int = 3, settle: int = 2, rtol: float = 1e-6,
                       progress=None, matched: bool = False) -> dict:
    """Gain (output / command amplitude) and phase in degrees at each frequency.  The sine command
    carries its velocity and acceleration demand (the drive circuit's inputs); ``matched``: the
    output over the same derivative of the command (acceleration over commanded acceleration), the
    simulated counterpart of the linearised ``trajectory`` input."""
    sc = SCENARIOS["sine"]
    gains, phases, thd = [], [], []
    for f in frequencies:
        ch = Channel.from_design(design)
        args = sc.convert({"frequency": f"{f} Hz", "cycles": str(periods + settle)})
        if amplitude is not None:
            args["amplitude"] = amplitude
        if position is not None:
            args["position"] = position
        st = sc.prepare(ch, args, {"duration": (periods + settle) / f, "rtol": rtol})
        rate = 400.0 * f
        t_eval = np.linspace(0.0, st.t_end, int(st.t_end * rate) + 1)
        r = run_channel(st.model, st.y0, st.t_end, t_eval, rtol=rtol)
        t = r.column("t")
        y = {"position": r.column("x"), "velocity": r.column("v"), "acceleration": r.column("acceleration")}[output]
        cy, dist = fundamental(t, y, f, periods)
        ref = {"position": "command", "velocity": "command_velocity", "acceleration": "command_acceleration"}[output]
        cc, _ = fundamental(t, r.column(ref if matched else "command"), f, periods)
        h = cy / cc
        gains.append(abs(h))
        phases.append(math.degrees(np.angle(h)))
        thd.append(dist)
        if progress:
            progress()
    # a servo lags: take each phase in (-360, 0] and continue it downward through the sweep
    # (the steps between sweep points can exceed 180 degrees near a resonance, which np.unwrap misreads)
    ph = [-((-p) % 360.0) for p in phases]
    for i in range(1, len(ph)):
        while ph[i] > ph[i - 1] + 180.0:
            ph[i] -= 360.0
    return {"frequency": np.asarray(frequencies, float), "gain": np.array(gains),
            "phase_deg": np.array(ph), "distortion": np.array(thd)}
