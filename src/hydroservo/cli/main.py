"""``hydroservo`` command line.

Every command calls the same Python API that the report, the tests and the
studies use; this module only parses arguments and formats output.  Errors the
user can fix (a bad design file, a wrong unit) print one clear message and exit
with status 2, without a traceback.
"""

from __future__ import annotations

import functools
import gc
import json
import os
import sys
import threading
from enum import Enum
from pathlib import Path
from typing import Annotated, Optional

import typer
from rich.console import Console
from rich.markup import escape
from rich.table import Table

from hydroservo import __version__
from hydroservo.cli.paths import figure_option, folder_option, table_option, toml_option, writing
from hydroservo.errors import HydroservoError

app = typer.Typer(
    name="hydroservo",
    help="Design, simulate and verify electrohydraulic servo-actuators.",
    no_args_is_help=True,
    pretty_exceptions_enable=False,
    add_completion=False,
    rich_markup_mode=None,   # help texts quote TOML sections ("[acceptance]"): no console markup in them
)
out = Console(soft_wrap=False, width=200 if not sys.stdout.isatty() else None)
err = Console(stderr=True)


class UnitSystem(str, Enum):
    si = "si"
    us = "us"
    both = "both"


def handles_errors(func):
    """Turn HydroservoError into a clear message and exit status 2."""

    @functools.wraps(func)
    def wrapper(*args, **kwargs):
        try:
            return func(*args, **kwargs)
        except HydroservoError as exc:
            err.print(f"[bold red]error:[/] {escape(str(exc))}", highlight=False, markup=True)
            raise typer.Exit(2) from None

    return wrapper


def _print_json(data: dict) -> None:
    sys.stdout.write(json.dumps(data, indent=2, allow_nan=False) + "\n")


@app.command()
@handles_errors
def calc(
    design: Annotated[Path, typer.Argument(help="design file (TOML)")],
    units: Annotated[UnitSystem, typer.Option("--units", help="unit system for display")] = UnitSystem.both,
    as_json: Annotated[bool, typer.Option("--json", help="machine-readable SI output")] = False,
    check: Annotated[bool, typer.Option("--check", help="exit 1 if a requirement fails")] = False,
):
    """Run every closed-form design calculation on DESIGN and print the analysis."""
    from hydroservo.analysis import analyse
    from hydroservo.design import load_design
    from hydroservo.simulation.requirements import add_cushion_requirements

    d = load_design(design)
    result = analyse(d)
    with err.status("simulating the cushion runaways ...", spinner="dots"):
        add_cushion_requirements(d, result)
    if as_json:
        _print_json(result.to_json())
        if check and result.failed_requirements():
            raise typer.Exit(1)
        return
    from hydroservo.cli.render import render_analysis

    render_analysis(out, result, units.value)
    if check and result.failed_requirements():
        raise typer.Exit(1)


@app.command()
@handles_errors
def validate(
    cases: Annotated[Optional[list[Path]], typer.Argument(help="reference-cases files (default: the bundled seed cases)")] = None,
    as_json: Annotated[bool, typer.Option("--json", help="machine-readable output")] = False,
):
    """Reproduce the seeds' published numbers; exit 1 if any case fails."""
    from hydroservo.validation.cases import run_cases, summary, to_json

    results = run_cases(cases or None)
    if as_json:
        _print_json(to_json(results))
    else:
        from hydroservo.cli.render import render_validation

        render_validation(out, results)
    if summary(results)["fail"]:
        raise typer.Exit(1)


# options shared by the simulation commands (channel and platform)
SetsOption = Annotated[Optional[list[str]], typer.Option("--set", help="scenario parameter, name=value with units (repeatable)")]
DurationOption = Annotated[Optional[str], typer.Option("--duration", help="simulated time, e.g. '2 s' (default: the scenario's)")]
RtolOption = Annotated[float, typer.Option("--rtol", help="relative tolerance of the solver")]
MethodOption = Annotated[str, typer.Option("--method", help="solver: rodas5p (Rosenbrock, default), rodas4 or bdf (variable-order NDF, reuses its Jacobian)")]
OutOption = Annotated[Optional[Path], typer.Option("--out", callback=table_option, help="write the time histories (.parquet or .csv)")]
PlotOption = Annotated[Optional[Path], typer.Option("--plot", callback=figure_option, help="write a figure (.png or .svg)")]
MetricsJsonOption = Annotated[bool, typer.Option("--json", help="machine-readable metrics (SI)")]


def _write_result(r, out_path) -> str | None:
    """``r.write(out_path)`` when ``--out`` was given; the path written, else None."""
    if out_path is None:
        return None
    with writing("--out", out_path):
        return r.write(str(out_path))


def _simulation_failed(exc, out_path) -> None:
    """A failed integration: keep what was computed (``--out``), say when, where and why, exit 3."""
    partial = exc.result
    if partial is not None and out_path is not None and partial.n_valid:
        with writing("--out", out_path):
            partial.write(str(out_path))
        err.print(f"partial result ({partial.n_valid} rows) written to {out_path}")
    err.print(f"[bold red]simulation failed:[/] {escape(str(exc))}")
    raise typer.Exit(3) from None


def _print_metrics(title: str, metrics: dict, units_of: dict) -> None:
    from hydroservo import units as u

    t = Table(title=title, title_justify="left")
    t.add_column("metric")
    t.add_column("value", justify="right")
    for k, v in metrics.items():
        unit = units_of.get(k, "")
        t.add_row(k, "-" if v is None else u.format_quantity(float(v), unit) if unit else f"{v:.6g}")
    out.print(t)


def _parse_sets(items: list[str] | None) -> dict[str, str]:
    out: dict[str, str] = {}
    for item in items or []:
        if "=" not in item:
            from hydroservo.errors import InputError

            raise InputError("--set", item, "must look like name=value, e.g. --set amplitude='2 in'")
        k, v = item.split("=", 1)
        k = k.strip()
        if k in out:
            from hydroservo.errors import InputError

            raise InputError("--set", item, f"sets {k} a second time (first {k}={out[k]}); give each parameter once")
        out[k] = v.strip()
    return out


def _valve_steps(d, sets: dict, as_json: bool) -> None:
    """Scenario valve-steps: seed 002 §3.3 step settling times and the -90 degree frequency at 1 A."""
    from hydroservo import units as u
    from hydroservo.errors import InputError
    from hydroservo.simulation import ddv

    if d.servovalve.direct_drive is None:
        raise InputError("servovalve.direct_drive", None, "is needed by scenario valve-steps (the direct-drive valve model)")
    if sets:
        raise InputError(f"valve-steps.{next(iter(sets))}", next(iter(sets.values())), "is not a parameter: valve-steps takes none")
    with err.status("simulating valve-steps ...", spinner="dots"):
        f90 = ddv.phase_90(d)
        metrics = dict(ddv.valve_steps(d)) | {"phase_90_frequency": f90["frequency"],
                                              "amplitude_at_phase_90_db": f90["gain_db"]}
    if as_json:
        _print_json({"scenario": "valve-steps", "metrics": metrics, "output": None})
        return
    t = Table(title=f"{d.title}: scenario valve-steps", title_justify="left")
    t.add_column("metric")
    t.add_column("value", justify="right")
    for k, v in metrics.items():
        unit = "s" if k.startswith("settling_time") else ("Hz" if k == "phase_90_frequency" else "")
        t.add_row(k, u.format_quantity(float(v), unit) if unit else f"{v:.6g}")
    out.print(t)


@app.command()
@handles_errors
def simulate(
    design: Annotated[Path, typer.Argument(help="design file (TOML)")],
    scenario: Annotated[str, typer.Option("--scenario", "-s", help="step, sine, chirp, reversal, runaway, cushion-drop, valve-steps")] = "step",
    sets: SetsOption = None,
    duration: DurationOption = None,
    rtol: RtolOption = 1e-6,
    method: MethodOption = "rodas5p",
    out_path: OutOption = None,
    plot: PlotOption = None,
    as_json: MetricsJsonOption = False,
):
    """Simulate one servo-actuator channel of DESIGN in a scenario."""
    from hydroservo import units as u
    from hydroservo.design import load_design
    from hydroservo.simulation.run import SimulationError
    from hydroservo.simulation.scenarios import simulate as run_scenario

    d = load_design(design)
    dur = u.parse(duration, "s", "--duration") if duration is not None else None
    if scenario == "valve-steps":  # the seed 002 direct-drive servovalve model, not the channel
        _valve_steps(d, _parse_sets(sets), as_json)
        return
    try:
        with err.status(f"simulating {scenario} ...", spinner="dots"):
            r = run_scenario(d, scenario, _parse_sets(sets), duration=dur, rtol=rtol, method=method)
    except SimulationError as exc:
        _simulation_failed(exc, out_path)
    written = _write_result(r, out_path)
    if plot is not None:
        from hydroservo.simulation.plots import plot_result

        with writing("--plot", plot):
            plot_result(r, str(plot))
    if as_json:
        _print_json({"scenario": scenario, "metrics": r.metrics, "warnings": r.warnings, "output": written})
        return
    from hydroservo.simulation.run import METRIC_UNITS

    _print_metrics(f"{d.title}: scenario {scenario}", r.metrics, METRIC_UNITS)
    for note in r.notes:
        out.print(f"[dim]note: {escape(note)}[/]")
    for w in r.warnings:
        err.print(f"[yellow]warning:[/] {escape(w)}", highlight=False)
    if written:
        out.print(f"time histories: {written}")
    if plot is not None:
        out.print(f"figure: {plot}")


@app.command()
@handles_errors
def bench(
    quick: Annotated[bool, typer.Option("--quick", help="shorter cases, fewer repeats and batch variants, no start-up measurement")] = False,
    case: Annotated[Optional[list[str]], typer.Option("--case", help="run only these cases (repeatable); 'batch' runs the batch throughput")] = None,
    batch_size: Annotated[Optional[int], typer.Option("--batch-size", help="variants in --case batch (default 1000, --quick 20)")] = None,
    as_json: Annotated[bool, typer.Option("--json", help="machine-readable output")] = False,
):
    """Benchmark the compiled simulator against scipy LSODA on the same model."""
    from hydroservo.bench import case_names, run_all

    known = set(case_names()) | {"study-throughput"}
    for c in case or []:
        if c not in known:
            from hydroservo.errors import InputError

            raise InputError("--case", c, f"is not a benchmark case ({', '.join(sorted(known))})")
    if batch_size is not None and batch_size < 1:
        from hydroservo.errors import InputError

        raise InputError("--batch-size", batch_size, "must be at least 1")
    if case and "study-throughput" in case:  # the design-studies throughput (Dask workers), reported on its own
        from hydroservo.studies.bench import study_throughput

        with err.status("benchmark study-throughput ...", spinner="dots"):
            st = study_throughput(100 if quick else 200)
        if as_json:
            _print_json({"cases": [st]})
        else:
            for k, v in st.items():
                out.print(f"{k}: {v:.3g}" if isinstance(v, float) else f"{k}: {v}")
        case = [c for c in case if c != "study-throughput"]
        if not case:
            return
    from rich.progress import Progress

    with Progress(console=err, transient=True) as prog:
        task = prog.add_task("benchmark", total=len(case or [n for n in case_names() if n != "batch"]))

        def step(name):
            prog.update(task, description=f"benchmark {name}", advance=0)

        res = run_all(quick=quick, names=case, progress=lambda n: (step(n), prog.advance(task)), batch_size=batch_size)
    if as_json:
        _print_json(res)
        return
    nan = float("nan")
    t = Table(title="hydroservo bench (same process, same right-hand side)", title_justify="left")
    for col in ("case", "realtime x", "steps", "rejected", "rhs", "jac", "LU", "us/step", "max error [m]",
                "ref. change [m]", "LSODA steps", "LSODA wall [s]", "speed-up vs LSODA", "at equal accuracy",
                "BDF realtime x", "BDF error [m]", "BDF vs LSODA", "targets"):
        t.add_column(col, justify="right" if col != "case" else "left")
    batches = []
    for r in res["cases"]:
        if "simulations_per_second" in r:
            batches.append(r)
            continue
        met = r.get("targets_met", {})
        tg = ", ".join(f"{k} {r['targets'][k]}: {'ok' if v else 'MISSED'}" for k, v in met.items())
        t.add_row(r["name"], f"{r.get('realtime_factor', nan):.0f}", str(r.get("steps", "")), str(r.get("rejected", "")),
                  str(r.get("rhs_evaluations", "")), str(r.get("jacobian_evaluations", "")),
                  str(r.get("lu_factorisations", "")), f"{r.get('us_per_step', nan):.2f}",
                  f"{r.get('max_error', nan):.2e}", f"{r.get('reference_change', nan):.1e}",
                  str(r.get("lsoda_steps", "")), f"{r.get('lsoda_wall_time', nan):.3f}",
                  f"{r.get('speedup_vs_lsoda', nan):.1f}", f"{r.get('speedup_vs_lsoda_equal_accuracy', nan):.0f}",
                  f"{r.get('bdf_realtime_factor', nan):.0f}", f"{r.get('bdf_max_error') or nan:.1e}",
                  f"{r.get('bdf_speedup_vs_lsoda') or nan:.1f}", tg)
    if t.row_count:
        out.print(t)
    for b in batches:
        out.print(f"batch: {b['variants']} variants of {b['base_case']} ({', '.join(f'{k} {v}' for k, v in b['varied'].items())}), "
                  f"{b['succeeded']} succeeded: {b['simulations_per_second']:.1f} simulations/s (integration), "
                  f"{b['end_to_end_per_second']:.1f}/s with preparation; {b['realtime_factor']:.0f}x real time; "
                  f"steps {b['steps_min']}-{b['steps_max']}")
    if "second_run_startup_s" in res:
        out.print(f"second CLI run (compiled code from the cache): {res['second_run_startup_s']:.2f} s "
                  f"({'ok' if res['startup_target_met'] else 'MISSED'}: target < 2 s)")


class Valve(str, Enum):
    open = "open"
    closed = "closed"


class Loop(str, Enum):
    open = "open"
    closed = "closed"


@app.command()
@handles_errors
def linearize(
    design: Annotated[Path, typer.Argument(help="design file (TOML)")],
    position: Annotated[Optional[str], typer.Option("--position", help="piston position, e.g. '26 in' (default mid-stroke)")] = None,
    valve: Annotated[Valve, typer.Option("--valve", help="closed: blocked ports; open: with the spool dynamics")] = Valve.open,
    loop: Annotated[Loop, typer.Option("--loop", help="closed: position loop on; open: current input")] = Loop.closed,
    as_json: Annotated[bool, typer.Option("--json", help="machine-readable output (SI, Hz)")] = False,
):
    """Linearise the simulator's channel at rest: poles, modes, bandwidths, margins."""
    from hydroservo import units as u
    from hydroservo.design import load_design
    from hydroservo.linear import linearize as lin
    from hydroservo.linear.linearize import bandwidths, margins, stability, step_metrics

    d = load_design(design)
    x0 = u.parse(position, "m", "--position") if position else None
    lm = lin(d, x0, valve=valve.value, loop=loop.value)
    steps = step_metrics(lm) if loop.value == "closed" and valve.value == "open" else {}
    bw = bandwidths(lm) if not (valve.value == "closed") else {"bandwidth_3db": None, "bandwidth_90deg": None}
    if loop.value == "closed" and valve.value == "open":
        # the drive circuit's full command (position, velocity and acceleration demand together)
        bwa = bandwidths(lm, "trajectory", "acceleration")
        bw |= {"acceleration_bandwidth_3db": bwa["bandwidth_3db"], "acceleration_bandwidth_90deg": bwa["bandwidth_90deg"]}
    mg = margins(d, x0) if loop.value == "closed" and valve.value == "open" else {"gain_margin_db": None, "phase_margin_deg": None}
    st = stability(lm)
    data = {"operating_point": lm.operating_point, "states": lm.states, "stable": st["stable"],
            "unstable_poles": st["unstable_poles"], "max_real_part": st["max_real_part"],
            "poles": [[float(p.real), float(p.imag)] for p in lm.poles()],
            "modes": [{"frequency": m["frequency"], "damping": m["damping"]} for m in lm.modes()],
            **bw, "gain_margin_db": mg.get("gain_margin_db"), "phase_margin_deg": mg.get("phase_margin_deg"),
            "min_phase_margin_deg": mg.get("min_phase_margin_deg"), "gain_crossover_hz": mg.get("gain_crossover_hz"),
            "step": steps}
    if as_json:
        _print_json(data)
        return
    t = Table(title=f"{d.title}: linearised at {u.format_quantity(lm.operating_point['position'], 'm')}, valve {valve.value}, loop {loop.value}",
              title_justify="left")
    t.add_column("mode")
    t.add_column("frequency", justify="right")
    t.add_column("damping", justify="right")
    for i, m in enumerate(lm.modes()):
        t.add_row(str(i + 1), f"{m['frequency']:.4g} Hz", f"{m['damping']:.3g}")
    out.print(t)
    for k, what in (("bandwidth_3db", "position loop alone (position command only)"),
                    ("bandwidth_90deg", "position loop alone (position command only)"),
                    ("acceleration_bandwidth_3db", "acceleration over acceleration command (full drive command)"),
                    ("acceleration_bandwidth_90deg", "acceleration over acceleration command (full drive command)")):
        if data.get(k) is not None:
            out.print(f"{k}: {data[k]:.4g} Hz, {what}")
    for k in ("gain_margin_db", "phase_margin_deg", "min_phase_margin_deg", "gain_crossover_hz"):
        if data.get(k) is not None:
            out.print(f"{k}: {data[k]:.4g}")
    for k, v in steps.items():
        if v is not None:
            out.print(f"step {k}: {v:.4g}{'' if k == 'overshoot' else ' s'}")
    if not st["stable"]:
        mr = st["max_real_part"]
        err.print(f"[yellow]warning:[/] the linear model is unstable: {st['unstable_poles']} pole(s) in the right "
                  f"half-plane{f' (largest real part {mr:.4g} 1/s)' if mr is not None else ''}; no bandwidth, "
                  "margin or step metric is reported", highlight=False)
    ign = {k: v for k, v in lm.operating_point.items() if k.endswith("_ignored") and v}
    if ign:
        out.print(f"[dim]not in the linear model (non-smooth at rest): {', '.join(ign)}[/]")


class BodeInput(str, Enum):
    command = "command"
    trajectory = "trajectory"
    force = "force"


class BodeOutput(str, Enum):
    position = "position"
    velocity = "velocity"
    acceleration = "acceleration"


@app.command()
@handles_errors
def bode(
    design: Annotated[Path, typer.Argument(help="design file (TOML)")],
    input: Annotated[BodeInput, typer.Option("--input", help="command: a position command alone; trajectory: position, "
                                                               "velocity and acceleration demand together as the wash-out "
                                                               "sends them (output over the same derivative of the command: "
                                                               "acceleration over acceleration); force: external force")] = BodeInput.command,
    output: Annotated[BodeOutput, typer.Option("--output")] = BodeOutput.position,
    position: Annotated[Optional[str], typer.Option("--position")] = None,
    velocity_feedforward: Annotated[Optional[float], typer.Option("--velocity-feedforward", help="K3 in place of the design's "
                                                                  "control.velocity_feedforward (0: the seed's Fig. 6.10 notch)")] = None,
    command_filter: Annotated[Optional[str], typer.Option("--command-filter", help="cut-off of the elliptic command "
                                                          "filter in place of the design's control.command_filter_cutoff "
                                                          "(the seed's 10 Hz: Figs. 7.10-7.11)")] = None,
    f_min: Annotated[str, typer.Option("--f-min")] = "0.05 Hz",
    f_max: Annotated[str, typer.Option("--f-max")] = "100 Hz",
    simulated: Annotated[bool, typer.Option("--simulated", help="also stepped sines of the nonlinear channel")] = False,
    amplitude: Annotated[Optional[list[str]], typer.Option("--amplitude", help="sine amplitude for --simulated (repeatable: one sweep per amplitude)")] = None,
    plot: Annotated[Optional[Path], typer.Option("--plot", callback=figure_option, help="write the Bode diagram (.png/.svg)")] = None,
    as_json: Annotated[bool, typer.Option("--json")] = False,
):
    """Bode diagram of the closed position loop (linearised; optionally simulated)."""
    import numpy as np

    from hydroservo import units as u
    from hydroservo.design import load_design
    from hydroservo.linear import linearize as lin
    from hydroservo.linear.linearize import bandwidths

    d = load_design(design)
    if velocity_feedforward is not None:
        if not velocity_feedforward >= 0:
            from hydroservo.errors import InputError

            raise InputError("--velocity-feedforward", velocity_feedforward, "must be a number >= 0 (1 = full feed-forward)")
        d = d.model_copy(update={"control": d.control.model_copy(update={"velocity_feedforward": velocity_feedforward})})
    if command_filter is not None:
        fc = u.parse(command_filter, "Hz", "--command-filter")
        if not fc > 0:
            from hydroservo.errors import InputError

            raise InputError("--command-filter", command_filter, "must be a positive frequency")
        d = d.model_copy(update={"control": d.control.model_copy(update={"command_filter_cutoff": fc})})
    x0 = u.parse(position, "m", "--position") if position else None
    f0, f1 = u.parse(f_min, "Hz", "--f-min"), u.parse(f_max, "Hz", "--f-max")
    if not 0 < f0 < f1:
        from hydroservo.errors import InputError

        raise InputError("--f-min", f_min, f"must be positive and below --f-max = {f_max}")
    lm = lin(d, x0)
    f = np.logspace(np.log10(f0), np.log10(f1), 200)
    h = lm.frequency_response(f, input.value, output.value)
    res = {"input": input.value, "output": output.value, "frequency": f.tolist(),
           "gain_db": (20 * np.log10(np.abs(h))).tolist(), "phase_deg": np.degrees(np.unwrap(np.angle(h))).tolist(),
           "real": h.real.tolist(), "imag": h.imag.tolist()}  # the Nyquist locus
    if input.value == "command" and output.value == "position":
        res |= bandwidths(lm)
    if input.value == "trajectory":
        mag = 20 * np.log10(np.abs(h))
        band = f <= 10.0
        res["flatness_db_to_10hz"] = [float(mag[band].min()), float(mag[band].max())] if band.any() else None
    if simulated:
        if input.value != "trajectory":
            from hydroservo.errors import InputError

            raise InputError("--simulated", input.value, "simulated sweeps drive the channel with a sine trajectory "
                             "(position, velocity and acceleration demand together): give --input trajectory")
        from rich.progress import Progress

        from hydroservo.linear.describing import simulated_response

        fs = np.logspace(np.log10(f0), np.log10(min(f1, 40.0)), 10)
        amps = [u.parse(a, "m", "--amplitude") for a in amplitude] if amplitude else [None]
        sweeps = []
        with Progress(console=err, transient=True) as prog:
            task = prog.add_task("stepped sines", total=len(fs) * len(amps))
            for amp in amps:
                sim = simulated_response(d, fs, amp, x0, output.value, progress=lambda: prog.advance(task), matched=True)
                sweeps.append({"amplitude": amp, "frequency": sim["frequency"].tolist(),
                               "gain_db": (20 * np.log10(sim["gain"])).tolist(), "phase_deg": sim["phase_deg"].tolist(),
                               "distortion": sim["distortion"].tolist()})
        res["simulated"] = sweeps[0]
        res["simulated_sweeps"] = sweeps
    if plot is not None:
        from hydroservo.linear.plots import plot_bode

        plot_bode(res, str(plot), d.title)
    if as_json:
        _print_json(res)
        return
    t = Table(title=f"{d.title}: {output.value} / {input.value}", title_justify="left")
    for col in ("frequency [Hz]", "gain [dB]", "phase [deg]"):
        t.add_column(col, justify="right")
    for k in range(0, len(f), 20):
        t.add_row(f"{f[k]:.3g}", f"{res['gain_db'][k]:.2f}", f"{res['phase_deg'][k]:.1f}")
    out.print(t)
    for k in ("bandwidth_3db", "bandwidth_90deg"):
        if res.get(k) is not None:
            out.print(f"{k}: {res[k]:.4g} Hz")
    if res.get("flatness_db_to_10hz"):
        lo, hi = res["flatness_db_to_10hz"]
        out.print(f"{output.value} over {output.value} command from {f0:.3g} to 10 Hz: {lo:+.2f} to {hi:+.2f} dB "
                  "(seed 000 Figs. 6.11, 7.4-7.9: flat)")
    if plot is not None:
        out.print(f"figure: {plot}")


@app.command("natural-frequency")
@handles_errors
def natural_frequency(
    design: Annotated[Path, typer.Argument(help="design file (TOML)")],
    points: Annotated[int, typer.Option("--points", min=3, max=401)] = 41,
    plot: Annotated[Optional[Path], typer.Option("--plot", callback=figure_option)] = None,
    as_json: Annotated[bool, typer.Option("--json")] = False,
):
    """Natural frequency versus stroke, valve closed: linearised, blocked-port formula, Ulrich."""
    from hydroservo import units as u
    from hydroservo.design import load_design
    from hydroservo.linear import natural_frequency_curve

    d = load_design(design)
    c = natural_frequency_curve(d, n=points)
    res = {k: (v.tolist() if hasattr(v, "tolist") else v) for k, v in c.items()}
    if plot is not None:
        from hydroservo.linear.plots import plot_natural_frequency

        plot_natural_frequency(c, str(plot), d.title)
    if as_json:
        _print_json(res)
        return
    t = Table(title=f"{d.title}: natural frequency versus stroke (valve closed)", title_justify="left")
    for col in ("position", "linearised [Hz]", "blocked-port formula [Hz]", "Ulrich effective [Hz]"):
        t.add_column(col, justify="right")
    step = max(1, points // 12)
    for k in range(0, points, step):
        t.add_row(u.format_quantity(c["position"][k], "m"), f"{c['linearized'][k]:.3f}", f"{c['blocked_port'][k]:.3f}",
                  f"{c['ulrich'][k]:.3f}")
    out.print(t)
    out.print(f"minimum {c['minimum_frequency']:.3f} Hz at {u.format_quantity(c['minimum_position'], 'm')}")
    if plot is not None:
        out.print(f"figure: {plot}")


@app.command()
@handles_errors
def report(
    design: Annotated[Path, typer.Argument(help="design file (TOML)")],
    outdir: Annotated[Path, typer.Option("-o", "--out", callback=folder_option, help="output directory (index.html, figures/, data/, results.json)")],
    units: Annotated[UnitSystem, typer.Option("--units", help="unit system of tables and figures")] = UnitSystem.both,
    check: Annotated[bool, typer.Option("--check", help="exit 1 if a requirement fails")] = False,
):
    """Write the engineering report of DESIGN: one self-contained, printable HTML page."""
    from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn

    from hydroservo.design import load_design
    from hydroservo.report import STEPS, build_report

    d = load_design(design)
    with Progress(TextColumn("[bold]report[/] {task.description:<28}"), BarColumn(), TextColumn("{task.completed}/{task.total}"),
                  TimeElapsedColumn(), console=err, transient=False) as prog:
        task = prog.add_task("design calculation", total=len(STEPS))
        labels = [label for _, label in STEPS]

        def step(name: str, label: str) -> None:
            i = labels.index(label)
            prog.update(task, advance=1, description=labels[i + 1] if i + 1 < len(labels) else "done")

        res = build_report(d, outdir, units.value, design_path=design, progress=step)
    for w in res.warnings:
        err.print(f"[yellow]warning:[/] {escape(w)}", highlight=False)
    out.print(f"report: {res.index}  ({len(res.figures)} figures; data in {res.outdir / 'data'}; results {res.results_json})",
              highlight=False)
    if check and res.failed_requirements:
        raise typer.Exit(1)


# --- fit and valves command groups (hydroservo.calcs.ulrich_fit, hydroservo.valves) ---
fit_app = typer.Typer(rich_markup_mode=None, help="Fit model parameters to measured data.", no_args_is_help=True)
valves_app = typer.Typer(rich_markup_mode=None, help="Servovalve catalogue: seed 000 Table 5.1 presets and datasheet files.", no_args_is_help=True)
app.add_typer(fit_app, name="fit")
app.add_typer(valves_app, name="valves")


@fit_app.command("ulrich")
@handles_errors
def fit_ulrich_command(
    data: Annotated[Path, typer.Argument(help="compression-test CSV (docs/physics/ulrich-fit.md)")],
    dead_length: Annotated[Optional[str], typer.Option("--dead-length", help="dead length l_d (dead volume / ram area), e.g. '4 mm'; overrides the file's")] = None,
    column_length: Annotated[Optional[str], typer.Option("--column-length", help="oil-column length l_s for k_vol and l_eff, e.g. '40 mm'")] = None,
    stroke: Annotated[Optional[str], typer.Option("--stroke", help="full piston stroke; k_vol at mid-stroke, l_s = stroke / 2")] = None,
    units: Annotated[UnitSystem, typer.Option("--units", help="unit system for display")] = UnitSystem.both,
    plot: Annotated[Optional[Path], typer.Option("--plot", callback=figure_option, help="write the compression-versus-length figure (PNG)")] = None,
    as_json: Annotated[bool, typer.Option("--json", help="machine-readable SI output")] = False,
):
    """Ulrich's test (seed 001, Figs. 5, 7, 8): bulk modulus and constructive length from compression data."""
    from hydroservo import units as u
    from hydroservo.calcs.ulrich_fit import fit_ulrich_data, plot_ulrich_fit, read_ulrich_csv
    from hydroservo.errors import InputError

    if column_length is not None and stroke is not None:
        raise InputError("--stroke", stroke, "cannot be given together with --column-length; give one")
    ld = None if dead_length is None else u.parse(dead_length, "m", "--dead-length")
    ls = u.parse(column_length, "m", "--column-length") if column_length is not None else (
        0.5 * u.parse(stroke, "m", "--stroke") if stroke is not None else None)
    d = read_ulrich_csv(data)
    f = fit_ulrich_data(d, ld)
    res = f.to_json(ls)
    if plot is not None:
        plot_ulrich_fit(d, f, plot)
    if as_json:
        _print_json(res)
        return
    sysu = units.value

    def show(e: dict) -> str:
        if not e["unit"]:
            return f"{e['value']:.5g} +/- {e['stderr']:.2g}"
        return f"{u.format_quantity(e['value'], e['unit'], sysu)} +/- {u.format_quantity(e['stderr'], e['unit'], sysu)}"

    t = Table(title=escape(f"Ulrich test fit: {data} ({res['points']} readings, dl = (dp/beta)(l + l_d + l_c))"), title_justify="left")
    t.add_column("quantity")
    t.add_column("value +/- standard error", justify="right")
    t.add_row("bulk modulus beta", show(res["bulk_modulus"]))
    t.add_row("l_d + l_c (point A at l = -(l_d + l_c))", show(res["offset_length"]))
    given = res["dead_length"]["given"]
    t.add_row("dead length l_d" + ("" if given else " (not given: 0 assumed)"), u.format_quantity(res["dead_length"]["value"], "m", sysu))
    t.add_row("constructive length l_c" + ("" if given else " (includes l_d)"), show(res["constructive_length"]))
    if ls is not None:
        t.add_row("oil-column length l_s", u.format_quantity(ls, "m", sysu))
        t.add_row("effective length l_eff (eq. 15)", show(res["effective_length"]))
        t.add_row("volume coefficient k_vol (eq. 17)", show(res["volume_coefficient"]))
        t.add_row("apparent modulus beta l_s / l_eff", show(res["apparent_bulk_modulus"]))
    t.add_row("correlation(beta, l_d + l_c)", f"{res['correlation']:.3f}")
    t.add_row("residual rms", u.format_quantity(res["residual_rms"]["value"], "m", sysu))
    out.print(t)
    if res["groups"]:
        g = Table(title="One line per pressure drop (Fig. 5): they should meet in point A", title_justify="left")
        for col in ("pressure drop", "readings", "beta from the slope", "l_d + l_c from the intercept"):
            g.add_column(col, justify="right")
        for grp in res["groups"]:
            g.add_row(u.format_quantity(grp["pressure_drop"]["value"], "Pa", sysu), str(grp["points"]),
                      u.format_quantity(grp["bulk_modulus"]["value"], "Pa", sysu), u.format_quantity(grp["offset_length"]["value"], "m", sysu))
        out.print(g)
    if res["constructive_length"]["value"] < -2.0 * res["constructive_length"]["stderr"]:
        err.print("[yellow]warning:[/] the fitted l_d + l_c is shorter than the dead length: check --dead-length", highlight=False)
    if plot is not None:
        out.print(f"figure: {plot}")


def _valve_pool(datasheet: Optional[Path]):
    from hydroservo.valves import builtin_presets, load_datasheet

    return builtin_presets() if datasheet is None else load_datasheet(datasheet)


@valves_app.command("list")
@handles_errors
def valves_list(
    datasheet: Annotated[Optional[Path], typer.Option("--datasheet", help="list the valves of this datasheet file instead")] = None,
    units: Annotated[UnitSystem, typer.Option("--units", help="unit system for display")] = UnitSystem.both,
    as_json: Annotated[bool, typer.Option("--json", help="machine-readable SI output")] = False,
):
    """List the catalogued servovalves (seed 000 Table 5.1) with their main data."""
    from hydroservo.valves.catalogue import describe_value

    pool = _valve_pool(datasheet)
    if as_json:
        _print_json({"valves": [p.to_json() for p in pool]})
        return
    cols = ("rated_flow", "rated_pressure_drop", "rated_current", "coil_resistance", "coil_inductance", "hysteresis",
            "threshold", "port_area_ratio")
    t = Table(title=escape("Servovalve presets" + (f" in {datasheet}" if datasheet else " (use: [servovalve] preset = \"NAME\")")),
              title_justify="left", show_lines=True)
    t.add_column("name")
    for c in cols:
        t.add_column(c.replace("_", " "), justify="right")
    t.add_column("source")
    for p in pool:
        si = p.si_values()
        t.add_row(escape(p.name), *[describe_value(c, si[c], units.value) if c in si else ("unknown" if c in p.unknown else "-") for c in cols],
                  escape(p.source))
    out.print(t)


@valves_app.command("show")
@handles_errors
def valves_show(
    name: Annotated[str, typer.Argument(help="valve name or alias, e.g. 'Moog 79-074'")],
    datasheet: Annotated[Optional[Path], typer.Option("--datasheet", help="look the valve up in this datasheet file")] = None,
    units: Annotated[UnitSystem, typer.Option("--units", help="unit system for display")] = UnitSystem.both,
    as_json: Annotated[bool, typer.Option("--json", help="machine-readable SI output")] = False,
):
    """Every value of one catalogued servovalve, with its source; the fields the source does not give."""
    from hydroservo.valves import get_valve
    from hydroservo.valves.catalogue import describe_value

    p = get_valve(name, _valve_pool(datasheet), field_name="name")
    if as_json:
        _print_json(p.to_json())
        return
    out.print(f"[bold]{escape(p.name)}[/]  ({escape(p.maker)}); {escape(p.source)}", highlight=False)
    if p.aliases:
        out.print(f"aliases: {escape(', '.join(p.aliases))}", highlight=False)
    t = Table(title=escape("[servovalve] values"), title_justify="left")
    t.add_column("field")
    t.add_column("value", justify="right")
    t.add_column("source")
    for k, v in p.si_values().items():
        t.add_row(k, escape(describe_value(k, v, units.value)), escape(p.notes.get(k, "")))
    out.print(t)
    if p.datasheet:
        x = Table(title="other datasheet entries", title_justify="left")
        x.add_column("entry")
        x.add_column("value")
        for k, v in p.datasheet.items():
            x.add_row(k, escape(str(v)))
        out.print(x)
    if p.unknown:
        x = Table(title="not given by the source (left to the design file / defaults)", title_justify="left")
        x.add_column("field")
        x.add_column("why")
        for k, v in p.unknown.items():
            x.add_row(k, escape(v))
        out.print(x)


# ---- design studies (hydroservo.studies, docs/studies.md) ----
study_app = typer.Typer(rich_markup_mode=None, help="Design studies: sweeps, Monte Carlo and optimisation on Dask; results in Parquet.",
                        no_args_is_help=True)
app.add_typer(study_app, name="study")


@study_app.command("run")
@handles_errors
def study_run(
    study: Annotated[Path, typer.Argument(help="study file (TOML)")],
    output: Annotated[Path, typer.Option("-o", "--output", callback=folder_option, help="results (a Parquet dataset folder)")],
    scheduler: Annotated[Optional[str], typer.Option("--scheduler", help="address of a running Dask scheduler (default: a local cluster)")] = None,
    workers: Annotated[Optional[int], typer.Option("--workers", help="local cluster worker processes (default: one per core)")] = None,
    as_json: Annotated[bool, typer.Option("--json", help="machine-readable summary")] = False,
):
    """Evaluate every point of STUDY not yet in OUTPUT (re-runs resume); failing points are recorded."""
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn, TimeRemainingColumn

    from hydroservo.errors import InputError
    from hydroservo.studies import load_study, run_study

    if workers is not None and workers < 1:
        raise InputError("--workers", workers, "must be at least 1")
    s = load_study(study)
    with Progress(TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(),
                  TextColumn("{task.fields[rate]:.2f} points/s"), TimeElapsedColumn(), TextColumn("left"),
                  TimeRemainingColumn(), console=err, transient=as_json) as bar:
        task = bar.add_task(s.name, total=None, rate=0.0)
        t0 = [None]

        def progress(done, todo, _client):
            import time as _t

            t0[0] = t0[0] or _t.perf_counter()
            el = _t.perf_counter() - t0[0]
            bar.update(task, completed=done, total=todo, rate=done / el if el > 0 else 0.0)

        summary = run_study(s, str(output), scheduler=scheduler, workers=workers, progress=progress)
    data = summary.to_json()
    if as_json:
        _print_json(data)
        if data["lost"]:
            raise typer.Exit(1)  # the study is incomplete: a rerun evaluates the rest
        return
    out.print(f"{s.name}: {data['total']} points, {data['skipped']} already done, {data['evaluated']} evaluated "
              f"({data['ok']} ok, {data['failed']} failed) in {data['wall_time']:.1f} s on {data['workers']} workers -> {output}")
    for pid, msg in data["errors"].items():
        out.print(f"  [red]{pid}[/]: {escape(msg.splitlines()[-1])}", highlight=False)
    if data["lost"]:
        err.print(f"[yellow]warning:[/] {data['lost']} point(s) not evaluated: the workers were lost "
                  f"repeatedly; run the same command again to evaluate them", highlight=False)
        raise typer.Exit(1)


@study_app.command("optimize")
@handles_errors
def study_optimize(
    study: Annotated[Path, typer.Argument(help="study file (TOML) with [objective], [[constraints]], [optimize]")],
    output: Annotated[Optional[Path], typer.Option("-o", "--output", callback=folder_option, help="also write every evaluation (Parquet folder)")] = None,
    scheduler: Annotated[Optional[str], typer.Option("--scheduler", help="address of a running Dask scheduler (default: a local cluster)")] = None,
    workers: Annotated[Optional[int], typer.Option("--workers", help="local cluster worker processes (default: one per core)")] = None,
    as_json: Annotated[bool, typer.Option("--json", help="machine-readable result")] = False,
):
    """Constrained optimisation (scipy differential evolution), each generation evaluated in parallel on the cluster."""
    from hydroservo import units as u
    from hydroservo.errors import InputError
    from hydroservo.studies import StudyClient, load_study
    from hydroservo.studies.optimize import optimize_study

    if workers is not None and workers < 1:
        raise InputError("--workers", workers, "must be at least 1")
    s = load_study(study)
    with StudyClient(scheduler, workers) as client:
        res = optimize_study(s, client, str(output) if output else None)
    if as_json:
        _print_json(res)
        return
    out.print(f"{s.name}: {res['sense']} {res['objective']}; {res['evaluations']} evaluations, "
              f"{'feasible' if res['feasible'] else '[red]no feasible point found[/]'}")
    for k, v in {**res["best"], **res["best_outputs"]}.items():
        base = res["base_outputs"].get(k)
        shown = "-" if v is None else u.format_quantity(v, res["units"].get(k, ""))
        out.print(f"  {k}: {shown}" + (f"   (base design: {u.format_quantity(base, res['units'].get(k, ''))})" if base is not None else ""))


@study_app.command("query")
@handles_errors
def study_query(
    results: Annotated[Path, typer.Argument(help="study results (Parquet)")],
    sql: Annotated[str, typer.Argument(help="SQL over the table 'results', e.g. 'SELECT count(*) FROM results'")],
    as_json: Annotated[bool, typer.Option("--json", help="rows as JSON objects")] = False,
):
    """Run DuckDB SQL over study results (the table is called 'results'; quote dotted names)."""
    from hydroservo.studies.analysis import query

    cols, rows = query(results, sql)
    if as_json:
        sys.stdout.write(json.dumps([dict(zip(cols, r)) for r in rows], indent=2, default=str) + "\n")
        return
    t = Table()
    for c in cols:
        t.add_column(c)
    for r in rows:
        t.add_row(*[f"{v:.6g}" if isinstance(v, float) else str(v) for v in r])
    out.print(t)


@study_app.command("plot")
@handles_errors
def study_plot(
    results: Annotated[Path, typer.Argument(help="study results (Parquet)")],
    out_dir: Annotated[Path, typer.Option("-o", "--out", callback=folder_option, help="folder for the PNG files")] = Path("study-plots"),
):
    """Tornado, scatter matrix and histograms with 5/50/95 % percentiles."""
    from hydroservo.studies.analysis import plot

    for f in plot(results, out_dir):
        out.print(f)


platform_app = typer.Typer(rich_markup_mode=None, help="Six-degree-of-freedom motion platform: kinematics, envelope, hydraulic modes, coupled simulation.",
                           no_args_is_help=True)
app.add_typer(platform_app, name="platform")


class PlatformLimits(str, Enum):
    functional = "functional"
    stop = "stop"


def _platform_axis_text(axis: str, value: float) -> str:
    from hydroservo import units as u

    return u.format_quantity(value, "m", "us") if axis in ("x", "y", "z") else f"{value * 180 / 3.141592653589793:.2f} deg"


@platform_app.command("kinematics")
@handles_errors
def platform_kinematics(
    platform_file: Annotated[Path, typer.Argument(metavar="PLATFORM", help="platform file (TOML)")],
    pose: Annotated[Optional[list[str]], typer.Option("--pose", help="axis=quantity, e.g. --pose pitch='10 deg' --pose x='5 in'")] = None,
    samples: Annotated[int, typer.Option("--samples", min=1, max=100000, help="random poses for the round-trip check")] = 200,
    seed: Annotated[int, typer.Option("--seed")] = 0,
    limits: Annotated[PlatformLimits, typer.Option("--limits")] = PlatformLimits.functional,
    plot: Annotated[Optional[Path], typer.Option("--plot", callback=figure_option, help="3-D view of the legs at neutral and at the pose (PNG/SVG)")] = None,
    as_json: Annotated[bool, typer.Option("--json", help="machine-readable SI output")] = False,
):
    """Leg lengths, joint angles, Jacobian, conditioning and static loads at neutral and at a pose;
    forward(inverse(pose)) round trip over random poses."""
    import numpy as np

    from hydroservo import units as u
    from hydroservo.platform import kinematics as K
    from hydroservo.platform.geometry import load_platform

    p = load_platform(platform_file)
    q = K.parse_pose(_parse_sets(pose))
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
        _print_json(res)
        return
    out.print(f"[bold]{escape(p.title)}[/]: neutral height {u.format_quantity(p.neutral_height, 'm')}, "
              f"{limits.value} leg lengths {u.format_quantity(lo, 'm')} .. {u.format_quantity(hi, 'm')}")
    t = Table(title="legs", title_justify="left")
    for col in ("leg", "length at neutral", "length at pose", "base joint angle [deg]", "upper joint angle [deg]", "static load at neutral"):
        t.add_column(col, justify="right")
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


@platform_app.command("envelope")
@handles_errors
def platform_envelope(
    platform_file: Annotated[Path, typer.Argument(metavar="PLATFORM", help="platform file (TOML)")],
    limits: Annotated[PlatformLimits, typer.Option("--limits", help="functional (less the cushion margin) or stop to stop")] = PlatformLimits.functional,
    samples: Annotated[int, typer.Option("--samples", min=0, max=1000000, help="random poses for the combined workspace")] = 2000,
    seed: Annotated[int, typer.Option("--seed")] = 0,
    plot: Annotated[Optional[Path], typer.Option("--plot", callback=figure_option, help="excursions and translation slices (PNG/SVG)")] = None,
    as_json: Annotated[bool, typer.Option("--json", help="machine-readable SI output")] = False,
):
    """Excursion of each axis alone from neutral (seed 000 Table 1.1 convention) and the combined workspace."""
    from hydroservo.platform.envelope import envelope
    from hydroservo.platform.geometry import load_platform

    p = load_platform(platform_file)
    env = envelope(p, limits.value, samples=samples, seed=seed, slices=plot is not None)
    if plot is not None:
        from hydroservo.platform.plots import plot_envelope

        plot_envelope(env, p.title, str(plot))
    if as_json:
        _print_json({"title": p.title, **env.to_json()})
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
    out.print(f"every combination of {100 * env.combined_fraction:.1f} % of the single-axis excursions is reachable "
              "(seed 000 §1.2: 20 % for the Series 400)")
    if env.sampled_fraction is not None:
        out.print(f"random poses in the single-axis box: {100 * env.sampled_fraction:.1f} % reachable ({env.samples} samples, seed {env.seed})")
    if plot is not None:
        out.print(f"figure: {plot}")


@platform_app.command("modes")
@handles_errors
def platform_modes(
    platform_file: Annotated[Path, typer.Argument(metavar="PLATFORM", help="platform file (TOML)")],
    pose: Annotated[Optional[list[str]], typer.Option("--pose", help="operating point, axis=quantity (default neutral)")] = None,
    valves: Annotated[str, typer.Option("--valves", help="closed (spools held at null) or open (position loops closed)")] = "closed",
    table: Annotated[bool, typer.Option("--table", help="also the modes at the seed's S = 30 in and S = 15 / 45 in, by all methods")] = False,
    plot: Annotated[Optional[Path], typer.Option("--plot", callback=figure_option, help="modes versus piston position with the seed's table (PNG/SVG)")] = None,
    as_json: Annotated[bool, typer.Option("--json", help="machine-readable SI output")] = False,
):
    """Hydraulic modes of the coupled platform (seed 000 §2.3.1): six natural frequencies, damping
    and labelled mode shapes of the linearised nonlinear model, with eq. 2.26 as a cross-check."""
    from hydroservo.platform import kinematics as K
    from hydroservo.platform.dynamics import PlatformModel
    from hydroservo.platform.geometry import load_platform
    from hydroservo.platform.modes import SEED_MODES, linearised_modes, mode_table, stiffness_modes

    p = load_platform(platform_file)
    q = K.parse_pose(_parse_sets(pose))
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
        _print_json(res)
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
                  + "; seed 000 §2.3.5: force (pressure) feedback damps all modes", highlight=False)
    seed = SEED_MODES
    out.print("seed 000 §2.3.1 (S = 30 in): " + ", ".join(f"{lab} {f:g} Hz" for lab, f in zip(seed["labels"], seed["S=30in"])))
    out.print("seed 000 §2.3.1 (S = 15 / 45 in): " + ", ".join(f"{lab} {f:g} Hz" for lab, f in zip(seed["labels"], seed["S=15/45in"])))
    if tab is not None:
        t2 = Table(title="modes versus heave (linearised, valves closed / loops closed / eq. 2.26) [Hz]", title_justify="left")
        for col in ("heave", "S", "valves closed", "loops closed", "eq. 2.26"):
            t2.add_column(col, justify="right")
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
        out.print("seed's way: its S = 15 / 45 in row keeps the S = 30 in geometry and raises the eq. 2.17 factor from "
                  "0.43 to 0.68 (every mode x 1.2575). The six platform modes are oil-column (hydraulic) modes of the "
                  "rigid payload; SAP IV's 14-48 Hz lateral cylinder modes and the measured 50 Hz are structural "
                  "(beam modes of the jacks: `hydroservo calc`, beam.*; docs/platform.md).")
    if plot is not None:
        out.print(f"figure: {plot}")


@platform_app.command("identify")
@handles_errors
def platform_identify(
    platform_file: Annotated[Path, typer.Argument(metavar="PLATFORM", help="starting platform file (TOML, joint circles)")],
    data: Annotated[Path, typer.Option("--data", help="modes and leg loads to fit (TOML; examples/data/series500-modes.toml has the seed's)")],
    output: Annotated[Optional[Path], typer.Option("-o", "--output", callback=toml_option, help="write the identified platform file here (.toml)")] = None,
    fit: Annotated[Optional[str], typer.Option("--fit", help="comma-separated parameters to fit (default: bulk_modulus, cg_height, "
                                                              "inertia_x, inertia_y, inertia_z, base_radius, top_radius; also mass, "
                                                              "base_half_angle, top_half_angle)")] = None,
    as_json: Annotated[bool, typer.Option("--json", help="machine-readable SI output")] = False,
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
        _print_json(res)
        return
    render_identification(out, ident, f"{escape(p.title)}: identified from {escape(md.title or str(data))}")
    if output is not None:
        out.print(f"identified platform: {output}  (check: hydroservo platform modes {output} --table)")


@platform_app.command("loads")
@handles_errors
def platform_loads(
    platform_file: Annotated[Path, typer.Argument(metavar="PLATFORM", help="platform file (TOML)")],
    pose: Annotated[Optional[list[str]], typer.Option("--pose", help="axis=quantity, e.g. --pose z='27 in' (default neutral)")] = None,
    accel: Annotated[Optional[list[str]], typer.Option("--accel", help="pose acceleration, axis=quantity, e.g. --accel z='0.25 g_0' (standard gravity) --accel pitch='2 rad/s**2'")] = None,
    rate: Annotated[Optional[list[str]], typer.Option("--rate", help="pose rate, axis=quantity, e.g. --rate yaw='10 deg/s'")] = None,
    as_json: Annotated[bool, typer.Option("--json", help="machine-readable SI output")] = False,
):
    """Leg loads of a manoeuvre by inverse dynamics of the rigid payload (seed 000 §2.2, §2.3.4)."""
    import numpy as np

    from hydroservo import units as u
    from hydroservo.platform import kinematics as K
    from hydroservo.platform.dynamics import PlatformModel, leg_loads
    from hydroservo.platform.dynamics_layout import PP_MASS
    from hydroservo.platform.geometry import load_platform
    from hydroservo.platform.scenarios import axis_index

    p = load_platform(platform_file)
    q = K.parse_pose(_parse_sets(pose))

    def vec(items, lin, ang, name):
        v = np.zeros(6)
        for k, val in _parse_sets(items).items():
            i = axis_index(k)
            v[i] = u.parse(val, lin if i < 3 else ang, f"--{name} {k}")
        return v

    qd = vec(rate, "m/s", "rad/s", "rate")
    qdd = vec(accel, "m/s**2", "rad/s**2", "accel")
    model = PlatformModel.from_platform(p)
    f = leg_loads(model, q, qd, qdd)
    res = {"pose": q.tolist(), "pose_rate": qd.tolist(), "pose_acceleration": qdd.tolist(), "leg_forces": f.tolist(),
           "leg_lengths": K.inverse(p, q).tolist(), "max_leg_force": float(np.max(f)), "min_leg_force": float(np.min(f)),
           "moving_mass": float(model.p[PP_MASS])}
    if as_json:
        _print_json(res)
        return
    t = Table(title=f"{escape(p.title)}: leg loads (+ = compression of the jack)", title_justify="left")
    for col in ("leg", "length", "load"):
        t.add_column(col, justify="right")
    for i in range(6):
        t.add_row(str(i + 1), u.format_quantity(res["leg_lengths"][i], "m"), u.format_quantity(float(f[i]), "N"))
    out.print(t)
    out.print(f"largest load {u.format_quantity(res['max_leg_force'], 'N')} (seed 000 §2.2: 6,400 lbf, all jacks extended, "
              "1.25 g pitch-up; §2.3.4: 3,720 lbf per jack at neutral)")


@platform_app.command("simulate")
@handles_errors
def platform_simulate(
    platform_file: Annotated[Path, typer.Argument(metavar="PLATFORM", help="platform file (TOML)")],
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
    from hydroservo import units as u
    from hydroservo.platform.dynamics import PlatformSimulationError
    from hydroservo.platform.geometry import load_platform
    from hydroservo.platform.scenarios import simulate_platform

    p = load_platform(platform_file)
    dur = u.parse(duration, "s", "--duration") if duration is not None else None
    try:
        with err.status(f"simulating {scenario} ...", spinner="dots"):
            r = simulate_platform(p, scenario, _parse_sets(sets), duration=dur, rtol=rtol, method=method)
    except PlatformSimulationError as exc:
        _simulation_failed(exc, out_path)
    written = _write_result(r, out_path)
    if plot is not None:
        from hydroservo.platform.faults import FAULT_SCENARIOS, plot_fault_result
        from hydroservo.platform.plots import plot_platform_result

        with writing("--plot", plot):
            (plot_fault_result if scenario in FAULT_SCENARIOS else plot_platform_result)(r, str(plot))
    if as_json:
        _print_json({"scenario": scenario, "metrics": r.metrics, "stats": r.stats, "output": written, "notes": r.notes})
        return
    from hydroservo.simulation.run import METRIC_UNITS

    from hydroservo.platform.faults import FAULT_METRIC_UNITS

    units_of = {**METRIC_UNITS, "peak_leg_force": "N", "min_leg_force": "N", "max_tracking_error_translation": "m",
                "max_tracking_error_rotation": "rad", "peak_pilot_acceleration": "m/s**2", "final_value": "",
                **FAULT_METRIC_UNITS}
    _print_metrics(f"{escape(p.title)}: scenario {scenario}", r.metrics, units_of)
    out.print(f"{r.stats['steps']} steps, {r.stats['states']} states, {r.stats['wall_time'] * 1e3:.1f} ms in the solver "
              f"({r.t[r.n_valid - 1] / r.stats['wall_time']:.0f}x real time)")
    for note in r.notes:
        out.print(f"[dim]note: {escape(note)}[/]")
    if written:
        out.print(f"time histories: {written}")
    if plot is not None:
        out.print(f"figure: {plot}")


@platform_app.command("cue")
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
    as_json: Annotated[bool, typer.Option("--json", help="machine-readable SI output")] = False,
):
    """Motion cueing: aircraft motion -> classical wash-out -> host frames, D/A, hold and elliptic
    filter -> the coupled platform; the stroke check (seed 000 §6.6) and the latency of each stage."""
    import numpy as np

    from hydroservo import units as u
    from hydroservo.platform.cue import aircraft_motion, check_stroke, run_cue
    from hydroservo.platform.dynamics import PlatformSimulationError
    from hydroservo.platform.geometry import load_platform

    p = load_platform(platform_file)
    dur = u.parse(duration, "s", "--duration")
    motion = aircraft_motion(manoeuvre_name, str(input_csv) if input_csv else None, duration=dur, **_parse_sets(sets))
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
        _print_json(res)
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


@platform_app.command("test")
@handles_errors
def platform_test(
    platform_file: Annotated[Path, typer.Argument(metavar="PLATFORM", help="platform file (TOML)")],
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
        _print_json(res)
    else:
        t = Table(title=f"{escape(p.title)}: acceptance tests ({wall:.0f} s)", title_justify="left")
        for col in ("test", "result", "headline", "time [s]"):
            t.add_column(col)
        for r in results:
            verdict = {True: "[green]pass[/]", False: "[bold red]FAIL[/]", None: "measured"}[r.passed]
            t.add_row(r.name, verdict, escape(_headline(r)), f"{r.wall_time:.1f}")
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


def _headline(r) -> str:
    m = r.metrics
    if not m:
        return "; ".join(r.notes)
    if r.name == "requirements":
        c = m["checks"]
        bad = [k for k, ok in c.items() if not ok]
        ar = m["acceleration_response"]
        f3 = _fmt(ar['minus_3db_frequency']) if ar["minus_3db_frequency"] is not None else f"> {max(ar['frequency']):g}"
        return (f"response {1e3 * m['response_time']:.1f} ms, -3 dB {f3} Hz, "
                f"-90 deg {_fmt(ar['phase_90_frequency'])} Hz, spurious {m['spurious_acceleration']['peak'] / 9.80665:.4f} g, "
                f"latency {1e3 * m['latency']['total']:.0f} ms" + (f"; failed: {', '.join(bad)}" if bad else ""))
    if r.name == "latency":
        imp = m.get("filtered_impulse_delay_5pct")
        hw = (f"impulse delay through the filter {1e3 * imp:.1f} ms" if imp is not None
              else f"filter + servo {1e3 * m['filter_plus_servo']:.1f} ms")
        return f"servo {1e3 * m['servo_latency']:.1f} ms, {hw} (seed hardware 68 ms), total {1e3 * m['total']:.0f} ms"
    if r.name == "turnaround-bump":
        return ", ".join(f"{k} {v:.4f} g" for k, v in m["bump_g"].items())
    if r.name == "noise":
        return f"worst noise ratio {m['worst_noise_ratio']:.3f}"
    if r.name == "threshold":
        return "63 % of " + ", ".join(f"{1e3 * row['step']:.2f} mm in " + (f"{1e3 * row['time_to_63']:.0f} ms" if row["time_to_63"] is not None
                                      else "never") for row in m["steps"]) + (
            f" (resolution about {1e3 * m['leg_resolution_estimate']:.2f} mm)" if m["leg_resolution_estimate"] is not None
            else " (integral action: no static resolution)")
    if r.name == "hysteresis":
        return f"loop width {1e3 * m['loop_width']:.2f} mm (phase lag alone {1e3 * m['phase_lag_width']:.2f} mm)"
    if r.name == "leg-balance":
        return f"leg force spread {100 * m['force_spread']:.2g} %"
    if r.name == "excursion":
        return "excursion x,y,z " + ", ".join(f"{v:.3f}" for v in m["excursion"][:3]) + " m"
    if r.name == "envelope":
        b = m["breakpoints"]["z"]
        return f"heave: travel->velocity {b['travel_to_velocity']:.2f} Hz, velocity->acceleration {b['velocity_to_acceleration']:.2f} Hz (seed 0.08 / 1.2 Hz)"
    if r.name == "describing-function":
        return "gain spread across amplitudes " + ", ".join(f"{k} {v:.2f} dB" for k, v in m["gain_spread_db"].items())
    if r.name == "omct":
        return f"{len(m['tests'])} responses at {len(m['frequencies_rad_s'])} frequencies"
    return ""


@app.command("calcs")
def list_calcs():
    """List the registered calculations with their inputs and outputs."""
    from hydroservo.calcs import all_calcs

    t = Table(title="Registered calculations", show_lines=True)
    t.add_column("calc")
    t.add_column("source")
    t.add_column("inputs")
    t.add_column("outputs")
    for name, spec in sorted(all_calcs().items()):
        ins = ", ".join(p.name + ("" if p.required else "?") for p in spec.params)
        outs = ", ".join(o.name for o in spec.outputs)
        t.add_row(name, spec.source, ins, outs)
    out.print(t)


@app.command()
def version():
    """Print the hydroservo version."""
    out.print(f"hydroservo {__version__}")


#: how long the garbage collector stays paused at the start of a ``hydroservo`` process
GC_PAUSE_S = 1.0


def _other_threads(*own) -> list:
    return [t for t in threading.enumerate() if t is not threading.main_thread() and t not in own and t.is_alive()]


def main(argv: list[str] | None = None) -> None:
    """The ``hydroservo`` console command: :data:`app` with a quicker start and end.

    A second ``hydroservo simulate`` spends most of its time importing and, before this,
    ~0.25 s more tearing the interpreter down (docs/performance.md, 2026-12-15 later):

    - The garbage collector is paused for the first :data:`GC_PAUSE_S` seconds.  Importing
      numba, pint, pydantic and typer allocates hundreds of thousands of long-lived objects,
      and each full collection on the way walks all of them again (~0.08 s); nothing
      collectable is made that early, and a long command gets its collector back after a
      second.
    - After the command, the ``atexit`` handlers run (logging, matplotlib, llvmlite, numba;
      ~0.2 ms), the standard streams are flushed, and the process ends with ``os._exit``
      instead of deallocating every module and compiled library one by one.  That is done
      only when no other thread is alive (a Dask cluster, a progress display): otherwise the
      interpreter exits normally.  Every file this package writes is closed before the
      command returns.

    The exit status is the command's (click: 0, 1 for a failed check, 2 for bad input).
    """
    gc.disable()
    timer = threading.Timer(GC_PAUSE_S, gc.enable)
    timer.daemon = True
    timer.start()
    try:
        app(argv)
        code = 0
    except SystemExit as exc:
        code = exc.code
    timer.cancel()
    gc.enable()
    if not isinstance(code, int):
        if code is not None:
            print(code, file=sys.stderr)
        code = 0 if code is None else 1
    if _other_threads(timer):
        sys.exit(code)
    import atexit

    atexit._run_exitfuncs()
    for stream in (sys.stdout, sys.stderr):
        try:
            stream.flush()
        except (OSError, ValueError):  # a closed pipe (| head) or stream: nothing more to say
            pass
    os._exit(code)


if __name__ == "__main__":  # pragma: no cover
    main()
