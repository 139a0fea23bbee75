"""Figures of the platform kinematics and envelope (matplotlib, headless); no physics here."""

from __future__ import annotations

import math

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from hydroservo.platform.kinematics import origin, rotation  # noqa: E402


def plot_platform(platform, path: str, poses: dict | None = None) -> str:
    """3-D view of the legs and frames at neutral and at the named ``poses`` (dict name -> q)."""
    poses = {"neutral": np.zeros(6), **(poses or {})}
    fig = plt.figure(figsize=(8, 7))
    ax = fig.add_subplot(projection="3d")
    b = platform.base
    ax.plot(*np.vstack([b, b[:1]]).T, "k-", lw=1.5, label="base joints")
    for k, (name, q) in enumerate(poses.items()):
        q = np.asarray(q, float)
        t = origin(platform, q) + platform.top @ rotation(*q[3:]).T
        col = f"C{k}"
        ax.plot(*np.vstack([t, t[:1]]).T, "-", color=col, lw=1.5, label=f"upper joints ({name})")
        for i in range(6):
            ax.plot(*np.vstack([b[i], t[i]]).T, "-", color=col, lw=0.8)
    ax.set_xlabel("x forward [m]")
    ax.set_ylabel("y left [m]")
    ax.set_zlabel("z up [m]")
    ax.legend(loc="upper left")
    ax.set_title(platform.title)
    try:
        ax.set_box_aspect((np.ptp(b[:, 0]) or 1, np.ptp(b[:, 1]) or 1, platform.neutral_height * 1.3))
    except Exception:  # pragma: no cover - older matplotlib
        pass
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def plot_envelope(env, title: str, path: str) -> str:
    """Single-axis excursions (functional and stop-to-stop) and the translation slices."""
    slices = env.heave_slices
    fig, axs = plt.subplots(1, 1 + len(slices), figsize=(5 + 4.5 * len(slices), 4.8))
    axs = np.atleast_1d(axs)
    a0 = axs[0]
    names, pos, neg, spos, sneg = [], [], [], [], []
    for a, s in zip(env.axes, env.stop_axes):
        f = 1 / 0.0254 if a.axis in ("x", "y", "z") else 180 / math.pi
        names.append(f"{a.axis} [{'in' if a.axis in ('x', 'y', 'z') else 'deg'}]")
        pos.append(a.positive * f)
        neg.append(-a.negative * f)
        spos.append(s.positive * f)
        sneg.append(-s.negative * f)
    y = np.arange(len(names))
    a0.barh(y, spos, color="0.85", label="stop to stop")
    a0.barh(y, sneg, color="0.85")
    a0.barh(y, pos, color="C0", height=0.5, label=env.kind)
    a0.barh(y, neg, color="C0", height=0.5)
    a0.set_yticks(y, names)
    a0.axvline(0, color="k", lw=0.6)
    a0.set_title(f"single-axis excursions from neutral\nall combinations of {100 * env.combined_fraction:.0f} % reachable")
    a0.legend(loc="upper left", fontsize=8, framealpha=0.9)
    for ax, (plane, sl) in zip(axs[1:], slices.items()):
        h = np.append(sl["horizontal"], sl["horizontal"][:1]) / 0.0254
        v = np.append(sl["vertical"], sl["vertical"][:1]) / 0.0254
        ax.fill(h, v, alpha=0.3)
        ax.plot(h, v, "-")
        ax.plot([0], [0], "k+")
        ax.set_aspect("equal")
        ax.set_xlabel(("x forward" if plane == "x-z" else "y left") + " [in]")
        ax.set_ylabel("z up [in]")
        ax.set_title(f"reachable translations, {plane} plane, level")
        ax.grid(alpha=0.3)
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def plot_platform_result(r, path: str) -> str:
    """Pose and command, leg forces, chamber pressures and the pilot's specific force of one
    coupled run (hydroservo.platform.dynamics.PlatformResult)."""
    t = r.t[:r.n_valid]
    fig, axs = plt.subplots(4, 1, figsize=(9, 10), sharex=True)
    q, qc = r.pose(), r.pose_command()
    for k, name in enumerate(("x", "y", "z")):
        axs[0].plot(t, q[:, k] * 1e3, color=f"C{k}", label=name)
        axs[0].plot(t, qc[:, k] * 1e3, "--", color=f"C{k}", lw=0.8)
    ax2 = axs[0].twinx()
    for k, name in enumerate(("roll", "pitch", "yaw")):
        ax2.plot(t, np.degrees(q[:, 3 + k]), ":", color=f"C{3 + k}", label=name)
    axs[0].set_ylabel("translation [mm] (dashed: command)")
    ax2.set_ylabel("rotation [deg] (dotted)")
    axs[0].legend(loc="upper left", ncol=3)
    ax2.legend(loc="upper right", ncol=3)
    f = r.leg("force")
    for i in range(6):
        axs[1].plot(t, f[:, i] / 1e3, label=f"leg {i + 1}")
    axs[1].set_ylabel("leg force [kN]")
    axs[1].legend(ncol=6, fontsize=7)
    for name, style in (("p1", "-"), ("p2", "--")):
        pv = r.leg(name)
        for i in range(6):
            axs[2].plot(t, pv[:, i] / 1e5, style, color=f"C{i}", lw=0.8)
    axs[2].set_ylabel("chamber pressure [bar] (cap -, rod --)")
    if r.model.platform.pilot is not None:
        fs, _ = r.point_kinematics(r.model.platform.pilot)
        g = r.model.platform.gravity
        for k, name in enumerate(("fx", "fy", "fz - 1 g")):
            axs[3].plot(t, (fs[:, k] - (g if k == 2 else 0.0)) / g, label=name)
        axs[3].set_ylabel("pilot specific force [g]")
        axs[3].legend(ncol=3)
    axs[3].set_xlabel("time [s]")
    axs[0].set_title(f"{r.title}: {r.scenario}")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def plot_modes(table: dict, path: str) -> str:
    """Natural frequencies of the hydraulic modes versus heave: linearised (valves closed and
    open), seed eq. 2.26, and the seed's table at S = 30 in and S = 15 / 45 in."""
    rows = table["operating_points"]
    fig, ax = plt.subplots(figsize=(8, 5))
    markers = {"surge-pitch": "o", "heave": "s", "sway-roll": "^", "yaw": "D"}
    for key, col, lab in (("closed", "C0", "linearised, valves closed"), ("open", "C1", "linearised, loops closed"),
                          ("eq_2_26", "C2", "seed eq. 2.26 (M^-1(A - k B B^T))")):
        first = True
        for row in rows:
            for m in row[key]:
                ax.plot(row["leg_position"] / 0.0254, m["frequency"], markers.get(m["label"], "x"), color=col,
                        mfc="none" if key == "eq_2_26" else col, label=lab if first else None)
                first = False
    seed = table["seed"]
    for s_in, key in ((30.0, "S=30in"), (15.0, "S=15/45in"), (45.0, "S=15/45in")):
        for lab, f in zip(seed["labels"], seed[key]):
            ax.plot(s_in, f, markers.get(lab, "x"), color="k", mfc="none", ms=10, alpha=0.5)
    ax.plot([], [], "o", color="k", mfc="none", alpha=0.5, label="seed 000 §2.3.1 table")
    for lab, mk in markers.items():
        ax.plot([], [], mk, color="grey", label=lab)
    ax.set_xlabel("piston position S from the cap end [in]")
    ax.set_ylabel("natural frequency [Hz]")
    ax.set_title("hydraulic modes of the platform")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8, ncol=2)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
