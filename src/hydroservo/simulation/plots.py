"""Figures of a simulation result (matplotlib, headless)."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def plot_result(r, path: str) -> str:
    """Position and command, velocity, acceleration, chamber pressures and spool versus time."""
    t = r.column("t")
    fig, axes = plt.subplots(5, 1, figsize=(9, 11), sharex=True)
    ax = axes[0]
    ax.plot(t, r.column("x") * 1e3, label="piston")
    if r.channel is not None and int(r.channel.get("control_mode")) != 0:
        ax.plot(t, r.column("command") * 1e3, "--", label="command")
    ax.set_ylabel("position [mm]")
    ax.legend(loc="best")
    axes[1].plot(t, r.column("v"))
    axes[1].set_ylabel("velocity [m/s]")
    axes[2].plot(t, r.column("acceleration"))
    axes[2].set_ylabel("acceleration [m/s²]")
    for name, label in (("p1", "cap chamber"), ("p2", "rod chamber"), ("p1l", "cap port"), ("p2l", "rod port")):
        axes[3].plot(t, r.column(name) / 1e5, label=label)
    axes[3].set_ylabel("pressure [bar]")
    axes[3].legend(loc="best", ncol=2, fontsize="small")
    axes[4].plot(t, r.column("spool"))
    axes[4].set_ylabel("spool [fraction]")
    axes[4].set_xlabel("time [s]")
    for a in axes:
        a.grid(True, alpha=0.3)
    fig.suptitle(f"{r.title}: {r.scenario}")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
