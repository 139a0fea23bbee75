"""Figures of the acceptance tests (matplotlib, headless); no physics here."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from hydroservo.units import G_N  # noqa: E402


def _bode(ax_g, ax_p, f, gain_db, phase, label, marker="o-"):
    ax_g.semilogx(f, gain_db, marker, label=label, ms=4)
    ax_p.semilogx(f, phase, marker, ms=4)


def plot_results(results, outdir: str) -> list[str]:
    """One figure per test that has curves; returns the written paths."""
    out = Path(outdir)
    out.mkdir(parents=True, exist_ok=True)
    paths = []
    by = {r.name: r for r in results}
    if "describing-function" in by and by["describing-function"].metrics:
        axes = by["describing-function"].metrics["axes"]
        fig, (a1, a2) = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
        for ax, rows in axes.items():
            for frac in sorted({r["amplitude_fraction"] for r in rows}):
                sel = [r for r in rows if r["amplitude_fraction"] == frac]
                _bode(a1, a2, [r["frequency"] for r in sel], [r["gain_db"] for r in sel], [r["phase_deg"] for r in sel],
                      f"{ax}, {100 * frac:g} %")
        a1.set_ylabel("gain [dB]")
        a2.set_ylabel("phase [deg]")
        a2.set_xlabel("frequency [Hz]")
        a1.set_title("describing function: measured / commanded acceleration (amplitude: % of the axis limit)")
        a1.legend(fontsize=7, ncol=3)
        for a in (a1, a2):
            a.grid(True, which="both", alpha=0.3)
        paths.append(_save(fig, out / "describing-function.svg"))
    if "requirements" in by and by["requirements"].metrics:
        ar = by["requirements"].metrics["acceleration_response"]
        fig, (a1, a2) = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
        _bode(a1, a2, ar["frequency"], ar["gain_db"], ar["phase_deg"], "heave")
        a1.axhline(-3, color="r", lw=0.8, ls="--")
        a2.axhline(-90, color="r", lw=0.8, ls="--")
        lim = by["requirements"].limits.get("acceleration_bandwidth")
        if lim:
            for a in (a1, a2):
                a.axvline(lim, color="r", lw=0.8, ls=":", label="seed §2.1: at least 3 Hz")
        a1.set_ylabel("gain [dB]")
        a2.set_ylabel("phase [deg]")
        a2.set_xlabel("frequency [Hz]")
        a1.set_title("actual / commanded vertical acceleration (seed 000 §2.1)")
        a1.legend(fontsize=8)
        for a in (a1, a2):
            a.grid(True, which="both", alpha=0.3)
        paths.append(_save(fig, out / "acceleration-response.svg"))
    if "noise" in by and by["noise"].series:
        fig, ax = plt.subplots(figsize=(8, 4))
        for name, (t, resid) in by["noise"].series.items():
            ax.plot(t, resid / G_N, lw=0.8, label=name)
        ax.set_xlabel("time [s]")
        ax.set_ylabel("acceleration noise [g]")
        ax.set_title("acceleration left after the fundamental (0.5 Hz drive); spikes: turn-around bumps")
        ax.legend()
        ax.grid(True, alpha=0.3)
        paths.append(_save(fig, out / "noise.svg"))
    if "envelope" in by and by["envelope"].series:
        s = by["envelope"].series
        fig, ax = plt.subplots(figsize=(8, 5))
        for name, curve in s["curves"].items():
            ax.loglog(s["frequency"], curve, label=name)
        ax.set_xlabel("frequency [Hz]")
        ax.set_ylabel("largest sine amplitude [m or rad]")
        ax.set_title("performance envelope: travel-, velocity- and acceleration-limited (seed 000 §7.1)")
        ax.legend()
        ax.grid(True, which="both", alpha=0.3)
        paths.append(_save(fig, out / "envelope.svg"))
    if "omct" in by and by["omct"].metrics:
        tests = by["omct"].metrics["tests"]
        fig, (a1, a2) = plt.subplots(2, 1, figsize=(9, 7), sharex=True)
        for name, rows in tests.items():
            _bode(a1, a2, [r["frequency_rad_s"] for r in rows], [r["gain_db"] for r in rows],
                  [r["phase_deg"] for r in rows], name)
        a1.set_ylabel("gain [dB]")
        a2.set_ylabel("phase [deg]")
        a2.set_xlabel("frequency [rad/s]")
        a1.set_title("OMCT: felt at the pilot / aircraft input, through the wash-out and the platform")
        a1.legend(fontsize=7, ncol=2)
        for a in (a1, a2):
            a.grid(True, which="both", alpha=0.3)
        paths.append(_save(fig, out / "omct.svg"))
    return paths


def _save(fig, path: Path) -> str:
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)
    return str(path)


__all__ = ["plot_results"]
