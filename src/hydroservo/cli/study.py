"""``hydroservo study``: design studies (hydroservo.studies, docs/studies.md)."""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import Annotated, Optional

import typer
from rich.markup import escape
from rich.table import Table

from hydroservo.cli.common import err, group, handles_errors, out, print_json
from hydroservo.cli.paths import folder_option

app = group("Design studies: sweeps, Monte Carlo and optimisation on Dask; results in Parquet.")

SchedulerOption = Annotated[Optional[str], typer.Option("--scheduler", help="address of a running Dask scheduler (default: a local cluster)")]
WorkersOption = Annotated[Optional[int], typer.Option("--workers", help="local cluster worker processes (default: one per core)")]


def _load(study: Path, workers: int | None):
    """The study file, once ``--workers`` is known to be sensible."""
    from hydroservo.errors import InputError
    from hydroservo.studies import load_study

    if workers is not None and workers < 1:
        raise InputError("--workers", workers, "must be at least 1")
    return load_study(study)


@app.command("run")
@handles_errors
def study_run(
    study: Annotated[Path, typer.Argument(help="study file (TOML)")],
    output: Annotated[Path, typer.Option("-o", "--output", callback=folder_option, help="results (a Parquet dataset folder)")],
    scheduler: SchedulerOption = None,
    workers: WorkersOption = None,
    as_json: Annotated[bool, typer.Option("--json", help="machine-readable summary")] = False,
):
    """Evaluate every point of STUDY not yet in OUTPUT (re-runs resume); failing points are recorded."""
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn, TimeRemainingColumn

    from hydroservo.studies import run_study

    s = _load(study, workers)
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
        print_json(data)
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


@app.command("optimize")
@handles_errors
def study_optimize(
    study: Annotated[Path, typer.Argument(help="study file (TOML) with [objective], [[constraints]], [optimize]")],
    output: Annotated[Optional[Path], typer.Option("-o", "--output", callback=folder_option, help="also write every evaluation (Parquet folder)")] = None,
    scheduler: SchedulerOption = None,
    workers: WorkersOption = None,
    as_json: Annotated[bool, typer.Option("--json", help="machine-readable result")] = False,
):
    """Constrained optimisation (scipy differential evolution), each generation evaluated in parallel on the cluster."""
    from hydroservo import units as u
    from hydroservo.studies import StudyClient
    from hydroservo.studies.optimize import optimize_study

    s = _load(study, workers)
    with StudyClient(scheduler, workers) as client:
        res = optimize_study(s, client, str(output) if output else None)
    if as_json:
        print_json(res)
        return
    out.print(f"{s.name}: {res['sense']} {res['objective']}; {res['evaluations']} evaluations, "
              f"{'feasible' if res['feasible'] else '[red]no feasible point found[/]'}")
    for k, v in {**res["best"], **res["best_outputs"]}.items():
        base = res["base_outputs"].get(k)
        shown = "-" if v is None else u.format_quantity(v, res["units"].get(k, ""))
        out.print(f"  {k}: {shown}" + (f"   (base design: {u.format_quantity(base, res['units'].get(k, ''))})" if base is not None else ""))


@app.command("query")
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


@app.command("plot")
@handles_errors
def study_plot(
    results: Annotated[Path, typer.Argument(help="study results (Parquet)")],
    out_dir: Annotated[Path, typer.Option("-o", "--out", callback=folder_option, help="folder for the PNG files")] = Path("study-plots"),
):
    """Tornado, scatter matrix and histograms with 5/50/95 % percentiles."""
    from hydroservo.studies.analysis import plot

    for f in plot(results, out_dir):
        out.print(f)
