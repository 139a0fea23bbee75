"""What every command module of the ``hydroservo`` command line shares.

The two consoles (``out`` for results, ``err`` for messages and progress), the error
handling of :func:`handles_errors`, JSON output, the options of the simulation
commands and the helpers that write and print their results.  The command modules
import from here; :mod:`hydroservo.cli.main` imports them (never the other way).
"""

from __future__ import annotations

import functools
import json
import sys
from enum import Enum
from pathlib import Path
from typing import Annotated, Optional

import typer
from rich.console import Console
from rich.markup import escape
from rich.table import Table

from hydroservo.cli.paths import figure_option, table_option, writing
from hydroservo.errors import HydroservoError

out = Console(soft_wrap=False, width=200 if not sys.stdout.isatty() else None)
err = Console(stderr=True)


def group(help: str) -> typer.Typer:
    """A command group (``hydroservo fit``, ``hydroservo platform``, ...).

    Help texts quote TOML sections ("[acceptance]", "[cueing]"): no console markup in them.
    """
    return typer.Typer(rich_markup_mode=None, help=help, no_args_is_help=True)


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


def print_json(data: dict) -> None:
    sys.stdout.write(json.dumps(data, indent=2, allow_nan=False) + "\n")


# arguments and options many commands share
DesignArg = Annotated[Path, typer.Argument(help="design file (TOML)")]
PlatformArg = Annotated[Path, typer.Argument(metavar="PLATFORM", help="platform file (TOML)")]
SIJsonOption = Annotated[bool, typer.Option("--json", help="machine-readable SI output")]
UnitsOption = Annotated[UnitSystem, typer.Option("--units", help="unit system for display")]

# options shared by the simulation commands (channel and platform)
SetsOption = Annotated[Optional[list[str]], typer.Option("--set", help="scenario parameter, name=value with units (repeatable)")]
DurationOption = Annotated[Optional[str], typer.Option("--duration", help="simulated time, e.g. '2 s' (default: the scenario's)")]
RtolOption = Annotated[float, typer.Option("--rtol", help="relative tolerance of the solver")]
MethodOption = Annotated[str, typer.Option("--method", help="solver: rodas5p (Rosenbrock, default), rodas4 or bdf (variable-order NDF, reuses its Jacobian)")]
OutOption = Annotated[Optional[Path], typer.Option("--out", callback=table_option, help="write the time histories (.parquet or .csv)")]
PlotOption = Annotated[Optional[Path], typer.Option("--plot", callback=figure_option, help="write a figure (.png or .svg)")]
MetricsJsonOption = Annotated[bool, typer.Option("--json", help="machine-readable metrics (SI)")]


def parse_duration(duration: str | None) -> float | None:
    """``--duration`` in seconds; None (the scenario's own) when not given."""
    from hydroservo import units as u

    return u.parse(duration, "s", "--duration") if duration is not None else None


def run_scenario(scenario: str, out_path, simulate, *args, **kwargs):
    """``simulate(*args, **kwargs)`` under a status line; an integration that failed (a
    :class:`~hydroservo.simulation.result.RunError`, of a channel or a platform run) ends the
    command, keeping what was computed (:func:`simulation_failed`)."""
    from hydroservo.simulation.result import RunError

    try:
        with err.status(f"simulating {scenario} ...", spinner="dots"):
            return simulate(*args, **kwargs)
    except RunError as exc:
        simulation_failed(exc, out_path)


def write_result(r, out_path) -> str | None:
    """``r.write(out_path)`` (a :class:`~hydroservo.simulation.result.RunResult`) when ``--out``
    was given; the path written, else None."""
    if out_path is None:
        return None
    with writing("--out", out_path):
        return r.write(str(out_path))


def simulation_failed(exc, out_path) -> None:
    """A failed integration: keep what was computed (``--out``), say when, where and why, exit 3."""
    partial = exc.result
    if partial is not None and out_path is not None and partial.n_valid:
        with writing("--out", out_path):
            partial.write(str(out_path))
        err.print(f"partial result ({partial.n_valid} rows) written to {out_path}")
    err.print(f"[bold red]simulation failed:[/] {escape(str(exc))}")
    raise typer.Exit(3) from None


def titled_table(title: str, columns, justify: str = "right") -> Table:
    """A table titled ``title`` (left) with ``columns``, each justified ``justify``."""
    t = Table(title=title, title_justify="left")
    for col in columns:
        t.add_column(col, justify=justify)
    return t


def print_metrics(title: str, metrics: dict, units_of: dict) -> None:
    """A table of ``metrics``, each in its SI unit from ``units_of`` (a plain number without one)."""
    from hydroservo import units as u

    t = Table(title=title, title_justify="left")
    t.add_column("metric")
    t.add_column("value", justify="right")
    for k, v in metrics.items():
        unit = units_of.get(k, "")
        t.add_row(k, "-" if v is None else u.format_quantity(float(v), unit) if unit else f"{v:.6g}")
    out.print(t)


def print_run(title: str, r, units_of: dict, written: str | None, plot: Path | None, solver_line: bool = False) -> None:
    """A run's result (:class:`~hydroservo.simulation.result.RunResult`): the table of its
    metrics (:func:`print_metrics`), with ``solver_line`` the solver's steps, states, wall time
    and real-time factor, then its notes and warnings and where its time histories and its
    figure went."""
    print_metrics(title, r.metrics, units_of)
    if solver_line:
        out.print(f"{r.stats['steps']} steps, {r.stats['states']} states, {r.wall_time * 1e3:.1f} ms in the solver "
                  f"({r.simulated_time / r.wall_time:.0f}x real time)")
    for note in r.notes:
        out.print(f"[dim]note: {escape(note)}[/]")
    for w in r.warnings:
        err.print(f"[yellow]warning:[/] {escape(w)}", highlight=False)
    if written:
        out.print(f"time histories: {written}")
    if plot is not None:
        out.print(f"figure: {plot}")


def parse_sets(items: list[str] | None) -> dict[str, str]:
    """``["name=value", ...]`` (``--set``, ``--pose``) -> ``{name: value}``; each name once."""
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
