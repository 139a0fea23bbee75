"""``hydroservo platform kinematics``, ``envelope``, ``modes``, ``identify`` and ``loads``: the
six-leg platform's geometry, workspace, hydraulic modes, identification and leg loads."""

from __future__ import annotations

from enum import Enum
from pathlib import Path
from typing import Annotated, Optional

import typer
from rich.markup import escape
from rich.table import Table

from hydroservo.cli.common import PlatformArg, SIJsonOption, err, handles_errors, out, parse_sets, print_json, titled_table
from hydroservo.cli.paths import figure_option, toml_option, writing


class PlatformLimits(str, Enum):
    functional = "functional"
    stop = "stop"


def _platform_axis_text(axis: str, value: float) -> str:
    from hydroservo import units as u

    return u.format_quantity(value, "m", "us") if axis in ("x", "y", "z") else f"{value * 180 / 3.141592653589793:.2f} deg"


@handles_errors
def platform_kinematics(
    platform_file: PlatformArg,
    pose: Annotated[Optional[list[str]], typer.Option("--pose", help="axis=quantity, e.g. --pose pitch='10 deg' --pose x='5 in'")] = None,
    samples: Annotated[int, typer.Option("--samples", min=1, max=100000, help="random poses for the round-trip check")] = 200,
    seed: Annotated[int, typer.Option("--seed")] = 0,
    limits: Annotated[PlatformLimits, typer.Option("--limits")] = PlatformLimits.functional,
    plot: Annotated[Optional[Path], typer.Option("--plot", callback=figure_option, help="3-D view of the legs at neutral and at the pose (PNG/SVG)")] = None,
    as_json: SIJsonOption = False,
):
    """Leg lengths, joint angles, Jacobian, conditioning and static loads at neutral and at a pose;
    forward(inverse(pose)) round trip over random poses."""
    import numpy as np

    from hydroservo import units as u
    from hydroservo.platform import kinematics as K
    from hydroservo.platform.geometry import load_platform

    p = load_platform(platform_file)
    q = K.parse_pose(parse_sets(pose))
    ok, why = K.within_limits(p, q, limits.value)
    rt = K.roundtrip_error(p, K.random_poses(p, samples, np.random.default_rng(seed), limits.value))

    def at(qv):
        b, t = K.joint_angles(p, qv)
        return {"pose": qv.tolist(), "leg_lengths": K.inverse(p, qv).tolist(), "base_joint_angles": b.tolist(),
                "top_joint_angles": t.tolist(), "condition_number": K.condition_number(p, qv),
                "static_leg_forces": K.static_leg_forces(p, qv).tolist(), "jacobian": K.jacobian(p, qv).tolist()}

    lo, hi = p.limits(limits.value)
    res = {"title": p.title, "neutral_height": p.neutral_height, "leg_length_limits": [lo, hi], "limits": limits.value,
           "stop_limits": [p.length_min, p.length_max], "payload_mass": p.payload_mass,
           "neutral": at(np.zeros(6)), "at_pose": at(q), "pose_reachable": ok, "pose_limited_by": why,
           "roundtrip_max_error": rt["roundtrip_max_error"], "roundtrip": rt, "notes": p.notes}
    if plot is not None:
        from hydroservo.platform.plots import plot_platform

        plot_platform(p, str(plot), {"pose": q} if np.any(q) else None)
    if as_json:
        print_json(res)
        return
    out.print(f"[bold]{escape(p.title)}[/]: neutral height {u.format_quantity(p.neutral_height, 'm')}, "
              f"{limits.value} leg lengths {u.format_quantity(lo, 'm')} .. {u.format_quantity(hi, 'm')}")
    t = titled_table("legs", ("leg", "length at neutral", "length at pose", "base joint angle [deg]", "upper joint angle [deg]",
                       "static load at neutral"))
    for i in range(6):
        t.add_row(str(i + 1), u.format_quantity(res["neutral"]["leg_lengths"][i], "m"),
                  u.format_quantity(res["at_pose"]["leg_lengths"][i], "m"),
                  f"{np.degrees(res['at_pose']['base_joint_angles'][i]):.2f}",
                  f"{np.degrees(res['at_pose']['top_joint_angles'][i]):.2f}",
                  u.format_quantity(res["neutral"]["static_leg_forces"][i], "N"))
    out.print(t)
    out.print(f"pose {', '.join(f'{a}={_platform_axis_text(a, v)}' for a, v in zip(K.AXES, q))}: "
              + ("reachable" if ok else f"[red]not reachable[/] ({why})"))
    out.print(f"Jacobian condition number: neutral {res['neutral']['condition_number']:.3f}, pose {res['at_pose']['condition_number']:.3f}")
    out.print(f"round trip forward(inverse(q)) over {rt['poses']} random poses: max error {rt['roundtrip_max_error']:.2e} m "
              f"(translation {rt['translation_max_error']:.2e} m, rotation {rt['rotation_max_error']:.2e} rad, "
              f"<= {rt['max_iterations']} Newton iterations from neutral)")
    if plot is not None:
        out.print(f"figure: {plot}")


@handles_errors
def platform_envelope(
    platform_file: PlatformArg,
    limits: Annotated[PlatformLimits, typer.Option("--limits", help="functional (less the cushion margin) or stop to stop")] = PlatformLimits.functional,
    samples: Annotated[int, typer.Option("--samples", min=0, max=1000000, help="random poses for the combined workspace")] = 2000,
    seed: Annotated[int, typer.Option("--seed")] = 0,
    plot: Annotated[Optional[Path], typer.Option("--plot", callback=figure_option, help="excursions and translation slices (PNG/SVG)")] = None,
    as_json: SIJsonOption = False,
):
    """Excursion of each axis alone from neutral (seed 000 Table 1.1 convention) and the combined workspace."""
    from hydroservo.platform.envelope import combined_fraction_text, envelope
    from hydroservo.platform.geometry import load_platform

    p = load_platform(platform_file)
    env = envelope(p, limits.value, samples=samples, seed=seed, slices=plot is not None)
    if plot is not None:
        from hydroservo.platform.plots import plot_envelope

        plot_envelope(env, p.title, str(plot))
    if as_json:
        print_json({"title": p.title, **env.to_json()})
        return
    t = Table(title=f"{escape(p.title)}: single-axis excursions from neutral ({limits.value}; stop to stop in brackets)",
              title_justify="left")
    for col in ("axis", "positive", "", "negative", "", "limited by (+ / -)"):
        t.add_column(col, justify="right" if col in ("positive", "negative") else "left")
    for a, s in zip(env.axes, env.stop_axes):
        d = a.to_json()
        t.add_row(d["name"], f"{_platform_axis_text(a.axis, a.positive)} ({_platform_axis_text(a.axis, s.positive)})",
                  d["positive_direction"], f"{_platform_axis_text(a.axis, a.negative)} ({_platform_axis_text(a.axis, s.negative)})",
                  d["negative_direction"], f"{a.positive_limit} / {a.negative_limit}")
    out.print(t)
    out.print(combined_fraction_text(env.combined_fraction))
    if env.sampled_fraction is not None:
        out.print(f"random poses in the single-axis box: {100 * env.sampled_fraction:.1f} % reachable ({env.samples} samples, seed {env.seed})")
    if plot is not None:
        out.print(f"figure: {plot}")


@handles_errors
def platform_modes(
    platform_file: PlatformArg,
    pose: Annotated[Optional[list[str]], typer.Option("--pose", help="operating point, axis=quantity (default neutral)")] = None,
    valves: Annotated[str, typer.Option("--valves", help="closed (spools held at null) or open (position loops closed)")] = "closed",
    table: Annotated[bool, typer.Option("--table", help="also the modes at the seed's S = 30 in and S = 15 / 45 in, by all methods")] = False,
    plot: Annotated[Optional[Path], typer.Option("--plot", callback=figure_option, help="modes versus piston position with the seed's table (PNG/SVG)")] = None,
    as_json: SIJsonOption = False,
):
    """Hydraulic modes of the coupled platform (seed 000 §2.3.1): six natural frequencies, damping
    and labelled mode shapes of the linearised nonlinear model, with eq. 2.26 as a cross-check."""
    from hydroservo.platform import kinematics as K
    from hydroservo.platform.dynamics import PlatformModel
    from hydroservo.platform.geometry import load_platform
    from hydroservo.platform.modes import (FORCE_FEEDBACK_FINDING, SEED_CONVENTION_NOTE, SEED_MODES, linearised_modes,
                                           mode_table, seed_mode_lines, stiffness_modes)

    p = load_platform(platform_file)
    q = K.parse_pose(parse_sets(pose))
    model = PlatformModel.from_platform(p)
    with err.status("linearising the coupled platform ...", spinner="dots"):
        modes, info = linearised_modes(model, q, valves)
        eq226, info226 = stiffness_modes(model, q)
        tab = mode_table(model) if (table or plot is not None) else None
    unstable = [m for m in modes if m.damping < 0.0]
    res = {"modes": [m.as_dict() for m in modes], "operating_point": info,
           "unstable": [m.as_dict() for m in unstable],
           "eq_2_26": {"modes": [m.as_dict() for m in eq226], "leg_stiffness": info226["leg_stiffness"]},
           "seed": {k: list(v) for k, v in SEED_MODES.items()}}
    if tab is not None:
        res["table"] = tab
    if plot is not None:
        from hydroservo.platform.plots import plot_modes

        plot_modes(tab, str(plot))
    if as_json:
        print_json(res)
        return
    t = Table(title=f"{escape(p.title)}: hydraulic modes, valves {valves} "
                    f"(legs at S = {info['leg_positions'][0] / 0.0254:.2f} in from the cap end)", title_justify="left")
    for col in ("mode", "frequency [Hz]", "damping ratio", "eq. 2.26 [Hz]", "shape x, y, z, roll, pitch, yaw (rot. x char. length)"):
        t.add_column(col, justify="right" if "Hz" in col or "damping" in col else "left")
    by_label = {}
    for m in eq226:
        by_label.setdefault(m.label, []).append(m.frequency)
    used: dict[str, int] = {}
    for m in modes:
        k = used.get(m.label, 0)
        used[m.label] = k + 1
        f226 = by_label.get(m.label, [])
        t.add_row(m.label, f"{m.frequency:.2f}", f"{m.damping:.3f}", f"{f226[k]:.2f}" if k < len(f226) else "-",
                  " ".join(f"{v:+.2f}" for v in m.shape))
    out.print(t)
    if unstable:
        err.print("[yellow]warning:[/] unstable with the loops closed (negative damping): "
                  + ", ".join(f"{m.label} {m.frequency:.2f} Hz ({m.damping:.3f})" for m in unstable)
                  + "; " + FORCE_FEEDBACK_FINDING, highlight=False)
    for line in seed_mode_lines():
        out.print(line)
    if tab is not None:
        t2 = titled_table("modes versus heave (linearised, valves closed / loops closed / eq. 2.26) [Hz]",
                   ("heave", "S", "valves closed", "loops closed", "eq. 2.26"))
        for row in tab["operating_points"]:
            t2.add_row(f"{row['heave'] / 0.0254:+.2f} in", f"{row['leg_position'] / 0.0254:.2f} in",
                       " ".join(f"{m['frequency']:.2f}" for m in row["closed"]),
                       " ".join(f"{m['frequency']:.2f}" for m in row["open"]),
                       " ".join(f"{m['frequency']:.2f}" for m in row["eq_2_26"]))
        out.print(t2)
        from hydroservo.platform.modes import seed_comparison

        t3 = Table(title="seed 000 §2.3.1 table beside ours (eq. 2.26) and the SAP IV model of §2.3.2 [Hz]",
                   title_justify="left")
        for col in ("mode", "seed S=30", "ours S=30", "seed S=15/45", "ours, seed's way", "ours S=15", "ours S=45", "SAP IV"):
            t3.add_column(col, justify="left" if col == "mode" else "right")

        def f2(v):
            return "-" if v is None else f"{v:.2f}"

        for r in seed_comparison(tab):
            t3.add_row(r["label"], f2(r["seed_30"]), f2(r["ours_30"]), f2(r["seed_15_45"]), f2(r["ours_seed_convention"]),
                       f2(r["ours_15"]), f2(r["ours_45"]), f2(r["sap_iv"]))
        out.print(t3)
        out.print(SEED_CONVENTION_NOTE)
    if plot is not None:
        out.print(f"figure: {plot}")


@handles_errors
def platform_identify(
    platform_file: Annotated[Path, typer.Argument(metavar="PLATFORM", help="starting platform file (TOML, joint circles)")],
    data: Annotated[Path, typer.Option("--data", help="modes and leg loads to fit (TOML; examples/data/series500-modes.toml has the seed's)")],
    output: Annotated[Optional[Path], typer.Option("-o", "--output", callback=toml_option, help="write the identified platform file here (.toml)")] = None,
    fit: Annotated[Optional[str], typer.Option("--fit", help="comma-separated parameters to fit (default: bulk_modulus, cg_height, "
                                                              "inertia_x, inertia_y, inertia_z, base_radius, top_radius; also mass, "
                                                              "base_half_angle, top_half_angle)")] = None,
    as_json: SIJsonOption = False,
):
    """Fit payload inertia, cg height, joint circles and the oil's effective bulk modulus to measured
    or published modes and leg loads (seed 000 §2.3.1 eq. 2.26, §2.3.4) by weighted least squares,
    with each parameter's uncertainty and the residual of each datum."""
    from hydroservo.cli.render import render_identification
    from hydroservo.design.toml_file import read_toml
    from hydroservo.platform.geometry import load_platform
    from hydroservo.platform.identify import DEFAULT_FIT, identify, load_mode_data, write_identified_platform

    p = load_platform(platform_file)
    md = load_mode_data(data)
    names = DEFAULT_FIT if fit is None else tuple(f.strip() for f in fit.split(",") if f.strip())
    with err.status("fitting the platform to the modes and loads ...", spinner="dots"):
        ident = identify(p, md, names)
    if output is not None:
        with writing("--output", output):
            write_identified_platform(ident, read_toml(platform_file), platform_file, output)
    if as_json:
        res = ident.as_dict()
        res["output"] = str(output) if output is not None else None
        print_json(res)
        return
    render_identification(out, ident, f"{escape(p.title)}: identified from {escape(md.title or str(data))}")
    if output is not None:
        out.print(f"identified platform: {output}  (check: hydroservo platform modes {output} --table)")


@handles_errors
def platform_loads(
    platform_file: PlatformArg,
    pose: Annotated[Optional[list[str]], typer.Option("--pose", help="axis=quantity, e.g. --pose z='27 in' (default neutral)")] = None,
    accel: Annotated[Optional[list[str]], typer.Option("--accel", help="pose acceleration, axis=quantity, e.g. --accel z='0.25 g_0' (standard gravity) --accel pitch='2 rad/s**2'")] = None,
    rate: Annotated[Optional[list[str]], typer.Option("--rate", help="pose rate, axis=quantity, e.g. --rate yaw='10 deg/s'")] = None,
    as_json: SIJsonOption = False,
):
    """Leg loads of a manoeuvre by inverse dynamics of the rigid payload (seed 000 §2.2, §2.3.4)."""
    import numpy as np

    from hydroservo import units as u
    from hydroservo.platform import kinematics as K
    from hydroservo.platform.dynamics import SEED_LEG_LOADS_TEXT, PlatformModel, leg_load_case
    from hydroservo.platform.geometry import load_platform
    from hydroservo.platform.scenarios import axis_index

    p = load_platform(platform_file)
    q = K.parse_pose(parse_sets(pose))

    def vec(items, lin, ang, name):
        v = np.zeros(6)
        for k, val in parse_sets(items).items():
            i = axis_index(k)
            v[i] = u.parse(val, lin if i < 3 else ang, f"--{name} {k}")
        return v

    qd = vec(rate, "m/s", "rad/s", "rate")
    qdd = vec(accel, "m/s**2", "rad/s**2", "accel")
    res = leg_load_case(PlatformModel.from_platform(p), q, qd, qdd)
    if as_json:
        print_json(res)
        return
    t = titled_table(f"{escape(p.title)}: leg loads (+ = compression of the jack)", ("leg", "length", "load"))
    for i in range(6):
        t.add_row(str(i + 1), u.format_quantity(res["leg_lengths"][i], "m"), u.format_quantity(res["leg_forces"][i], "N"))
    out.print(t)
    out.print(f"largest load {u.format_quantity(res['max_leg_force'], 'N')} ({SEED_LEG_LOADS_TEXT})")
