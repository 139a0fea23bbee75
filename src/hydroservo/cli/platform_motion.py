"""``hydroservo platform simulate``, ``cue`` and ``test``: the coupled platform simulated in a
scenario, driven by motion cueing, and put through its acceptance tests."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Annotated, Optional

import typer
from rich.markup import escape
from rich.table import Table

from hydroservo.cli.common import (
    DurationOption,
    MethodOption,
    MetricsJsonOption,
    OutOption,
    PlatformArg,
    PlotOption,
    RtolOption,
    SIJsonOption,
    SetsOption,
    err,
    handles_errors,
    out,
    parse_duration,
    parse_sets,
    print_json,
    print_run,
    run_scenario,
    titled_table,
    write_result,
)
from hydroservo.cli.paths import folder_option, table_option, writing


@handles_errors
def platform_simulate(
    platform_file: PlatformArg,
    scenario: Annotated[str, typer.Option("--scenario", "-s", help="hold, step, sine, heave-sine, chirp, ... (see docs/platform.md)")] = "heave-sine",
    sets: SetsOption = None,
    duration: DurationOption = None,
    rtol: RtolOption = 1e-6,
    method: MethodOption = "rodas5p",
    out_path: OutOption = None,
    plot: PlotOption = None,
    as_json: MetricsJsonOption = False,
):
    """Simulate the coupled platform: rigid payload and six servo-actuator channels in one system."""
    from hydroservo.platform.geometry import load_platform
    from hydroservo.platform.scenarios import metric_units, simulate_platform

    p = load_platform(platform_file)
    dur = parse_duration(duration)
    r = run_scenario(scenario, out_path, simulate_platform, p, scenario, parse_sets(sets), duration=dur, rtol=rtol,
                     method=method)
    written = write_result(r, out_path)
    if plot is not None:
        from hydroservo.platform.faults import FAULT_SCENARIOS, plot_fault_result
        from hydroservo.platform.plots import plot_platform_result

        with writing("--plot", plot):
            (plot_fault_result if scenario in FAULT_SCENARIOS else plot_platform_result)(r, str(plot))
    if as_json:
        print_json({"scenario": scenario, "metrics": r.metrics, "stats": r.stats, "output": written, "notes": r.notes})
        return
    print_run(f"{escape(p.title)}: scenario {scenario}", r, metric_units(), written, plot, solver_line=True)


@handles_errors
def platform_cue(
    platform_file: Annotated[Path, typer.Argument(metavar="PLATFORM", help="platform file (TOML) with a [cueing] section")],
    input_csv: Annotated[Optional[Path], typer.Option("--input", help="flight CSV: time, fx, fy, fz, wx, wy, wz (docs/cueing.md)")] = None,
    manoeuvre_name: Annotated[Optional[str], typer.Option("--manoeuvre", help="step, sine, turbulence, landing-bump, engine-vibration")] = None,
    sets: Annotated[Optional[list[str]], typer.Option("--set", help="manoeuvre parameter, name=value with units (repeatable)")] = None,
    duration: Annotated[str, typer.Option("--duration", help="manoeuvre length")] = "10 s",
    simulate: Annotated[bool, typer.Option("--simulate/--no-simulate", help="fly the command on the coupled platform simulation")] = True,
    rtol: Annotated[float, typer.Option("--rtol")] = 1e-6,
    out_path: Annotated[Optional[Path], typer.Option("--out", callback=table_option, help="write the pose command and what the pilot feels (.csv or .parquet)")] = None,
    as_json: SIJsonOption = False,
):
    """Motion cueing: aircraft motion -> classical wash-out -> host frames, D/A, hold and elliptic
    filter -> the coupled platform; the stroke check (seed 000 §6.6) and the latency of each stage."""
    import numpy as np

    from hydroservo import units as u
    from hydroservo.cueing.platform_run import aircraft_motion, check_stroke, run_cue
    from hydroservo.platform.dynamics import PlatformSimulationError
    from hydroservo.platform.geometry import load_platform

    p = load_platform(platform_file)
    dur = u.parse(duration, "s", "--duration")
    motion = aircraft_motion(manoeuvre_name, str(input_csv) if input_csv else None, duration=dur, **parse_sets(sets))
    try:
        with err.status("cueing ...", spinner="dots"):
            run = run_cue(p, motion, simulate=simulate, rtol=rtol)
    except PlatformSimulationError as exc:
        err.print(f"[bold red]simulation failed:[/] {escape(str(exc))}")
        raise typer.Exit(3) from None
    stroke = check_stroke(p)
    metrics = run.metrics()
    res = {"motion": motion.name, "samples": int(len(motion.t)), "metrics": metrics,
           "stroke_check": [s.to_json() for s in stroke]}
    if out_path is not None:
        import pandas as pd

        cols = run.cue.columns()
        df = pd.DataFrame(cols)
        if run.result is not None:
            tr = run.result.t[:run.result.n_valid]
            for k, ax in enumerate("xyz"):
                df[f"sim_pilot_f{ax}"] = np.interp(df["time"], tr, run.felt_specific_force[:, k])
        with writing("--out", out_path):
            df.to_parquet(out_path, index=False) if str(out_path).endswith(".parquet") else df.to_csv(out_path, index=False)
        res["output"] = str(out_path)
    if as_json:
        print_json(res)
        return
    t = Table(title=f"{escape(p.title)}: cueing of {escape(motion.name)} ({motion.t[-1]:.3g} s)", title_justify="left")
    t.add_column("quantity")
    t.add_column("value", justify="right")
    cm = metrics["cue"]
    for ax in ("x", "y", "z"):
        t.add_row(f"peak {ax} command", u.format_quantity(cm[f"peak_{ax}"], "m"))
    for ax in ("roll", "pitch", "yaw"):
        t.add_row(f"peak {ax} command", f"{np.degrees(cm[f'peak_{ax}']):.3f} deg")
    t.add_row("peak tilt", f"{np.degrees(cm['peak_tilt']):.3f} deg")
    lat = metrics["drive_latency"]
    t.add_row("latency: host + hold + filter", f"{1e3 * lat['host_compute']:.1f} + {1e3 * lat['zero_order_hold']:.1f} + "
              f"{1e3 * lat['command_filter']:.1f} = {1e3 * lat['total']:.1f} ms")
    if "simulated" in metrics:
        sm = metrics["simulated"]
        t.add_row("rms specific-force error x, y, z (simulated)", ", ".join(f"{v:.3f}" for v in sm["rms_specific_force_error"]) + " m/s^2")
        t.add_row("leg force range", f"{u.format_quantity(sm['min_leg_force'], 'N')} .. {u.format_quantity(sm['peak_leg_force'], 'N')}")
        t.add_row("largest pose error", f"{u.format_quantity(sm['max_pose_error_translation'], 'm')}, "
                  f"{np.degrees(sm['max_pose_error_rotation']):.3f} deg")
        t.add_row("solver", f"{sm['steps']} steps, {sm['realtime_factor']:.0f}x real time")
    out.print(t)
    for s_ in stroke:
        d = s_.__dict__
        ok = d.get("passed")
        out.print(f"stroke check {d.get('axis')}: " + ("[green]pass[/]" if ok else "[red]FAIL[/]")
                  + (f" ({'; '.join(d.get('reasons', []))})" if d.get("reasons") else ""))
    if out_path is not None:
        out.print(f"time histories: {out_path}")


@handles_errors
def platform_test(
    platform_file: PlatformArg,
    tests: Annotated[Optional[str], typer.Option("--tests", help="comma-separated test names (default all)")] = None,
    quick: Annotated[bool, typer.Option("--quick", help="fewer axes, frequencies and amplitudes")] = False,
    compare_variants: Annotated[bool, typer.Option("--compare", help="also conventional seals (300 lbf) and a symmetric valve, side by side")] = False,
    out_dir: Annotated[Optional[Path], typer.Option("--out", callback=folder_option, help="write results.json and the figures here")] = None,
    as_json: Annotated[bool, typer.Option("--json", help="machine-readable output")] = False,
):
    """AGARD-AR-144 / OMCT-style acceptance tests on the full nonlinear platform simulation, with
    pass/fail against the [acceptance] limits (defaults: seed 000 §2.1)."""
    import time as _time

    from hydroservo.acceptance.suite import TESTS, run_suite
    from hydroservo.platform.dynamics import PlatformModel
    from hydroservo.platform.geometry import load_platform

    p = load_platform(platform_file)
    names = [n.strip() for n in tests.split(",")] if tests else list(TESTS)
    model = PlatformModel.from_platform(p)
    t0 = _time.perf_counter()
    with err.status("acceptance tests ...", spinner="dots") as st:
        def progress(n):
            st.update(f"acceptance test {n} ...")
        results = run_suite(model, names, quick=quick, progress=progress)
        comparison = None
        if compare_variants:
            from hydroservo.acceptance.compare import compare

            comparison = compare(model, quick=quick, progress=progress)
    wall = _time.perf_counter() - t0
    res = {"platform": p.title, "tests": [r.as_dict() for r in results], "wall_time": wall, "quick": quick}
    if comparison is not None:
        res["comparison"] = {v: {"summary": c["summary"], "tests": [r.as_dict() for r in c["results"]]}
                             for v, c in comparison.items()}
    if out_dir is not None:
        from hydroservo.acceptance.plots import plot_results

        out_dir.mkdir(parents=True, exist_ok=True)
        res["figures"] = plot_results(results, str(out_dir))
        (out_dir / "results.json").write_text(json.dumps(res, indent=2, default=str))
    if as_json:
        print_json(res)
    else:
        t = titled_table(f"{escape(p.title)}: acceptance tests ({wall:.0f} s)", ("test", "result", "headline", "time [s]"), justify="left")
        for r in results:
            verdict = {True: "[green]pass[/]", False: "[bold red]FAIL[/]", None: "measured"}[r.passed]
            t.add_row(r.name, verdict, escape(r.headline()), f"{r.wall_time:.1f}")
        out.print(t)
        if comparison is not None:
            keys = sorted({k for c in comparison.values() for k in c["summary"]})
            t2 = Table(title="design variants (hydrostatic against conventional)", title_justify="left")
            t2.add_column("metric")
            for v in comparison:
                t2.add_column(v, justify="right")
            for k in keys:
                t2.add_row(k, *[_fmt(comparison[v]["summary"].get(k)) for v in comparison])
            out.print(t2)
        if out_dir is not None:
            out.print(f"results and figures: {out_dir}")
    if any(r.passed is False for r in results):
        raise typer.Exit(1)


def _fmt(v) -> str:
    if v is None:
        return "-"
    if isinstance(v, bool):
        return "pass" if v else "FAIL"
    return f"{v:.4g}"
