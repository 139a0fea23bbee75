"""Rich tables for the terminal (formatting only; no physics here)."""

from __future__ import annotations

import math

from rich.console import Console
from rich.markup import escape
from rich.table import Table

from hydroservo import units
from hydroservo.validation.cases import CaseResult, summary


def _fmt(value, unit: str, us: str | None, system: str) -> str:
    if isinstance(value, str) or unit == "text":
        return str(value)
    if isinstance(value, (list, tuple)):
        return ", ".join(_fmt(v, unit, us, system) for v in value)
    if value is None:
        return "-"
    return units.format_quantity(float(value), unit, system, us)


def render_validation(console: Console, results: list[CaseResult]) -> None:
    t = Table(title="Validation against the seed documents", show_lines=False)
    for col in ("case", "quantity"):
        t.add_column(col, no_wrap=True)
    for col in ("expected", "got"):
        t.add_column(col, overflow="fold", justify="right")
    for col in ("error", "tol", "pass"):
        t.add_column(col, no_wrap=True)
    t.add_column("seed printed", overflow="fold")
    for r in results:
        if r.status == "unavailable":
            t.add_row(r.id, "-", "-", "-", "-", "-", "[yellow]n/a[/]", r.message)
            continue
        if not r.checks:
            t.add_row(r.id, "-", "-", "-", "-", "-", "[red]FAIL[/]", escape(r.message))
        for c in r.checks:
            err = f"{c.rel_error:.2%}" if c.rel_error is not None else (f"{c.abs_error:.3g}" if c.abs_error is not None else "")
            ok = "[green]pass[/]" if c.passed else "[red]FAIL[/]"
            seed = _fmt(c.seed_value, c.unit, None, "us") if c.seed_value is not None else ""
            t.add_row(r.id, c.quantity, _fmt(c.expected, c.unit, None, "us"), _fmt(c.got, c.unit, None, "us"), err, c.tolerance, ok, seed)
        if r.message and r.status == "fail":
            t.add_row(r.id, "", "", "", "", "", "[red]FAIL[/]", escape(r.message))
    console.print(t)
    s = summary(results)
    console.print(f"cases: [green]{s['pass']} pass[/], [red]{s['fail']} fail[/], [yellow]{s['unavailable']} unavailable[/]")


def render_analysis(console: Console, result, system: str) -> None:
    console.print(f"[bold]{escape(result.title)}[/]")
    if result.source:
        console.print(f"source: {escape(result.source)}")
    warnings = result.warnings
    from hydroservo.analysis.calc_errors import si_text_in_units

    for w in warnings:
        console.print(f"[yellow]warning:[/] {escape(si_text_in_units(w, system))}")
    for section in result.sections:
        t = Table(title=escape(f"{section.title}  ({section.source})"), title_justify="left", show_header=True)
        t.add_column("quantity", overflow="fold")
        t.add_column("value", justify="right")
        t.add_column("name", style="dim")
        for item in section.items:
            if item.curve:  # a curve versus another list: in --json and the report's figures
                continue
            t.add_row(escape(item.label), escape(_fmt(item.value, item.unit, item.us, system)), item.name)
        console.print(t)
    if result.requirements:
        t = Table(title="Requirements", title_justify="left")
        for col in ("requirement", "value", "limit", "result"):
            t.add_column(col)
        for r in result.requirements:
            t.add_row(r.label, _fmt(r.value, r.unit, None, system), f"{r.relation} {_fmt(r.limit, r.unit, None, system)}",
                      "[green]pass[/]" if r.passed else "[red]FAIL[/]")
        console.print(t)


def render_identification(console: Console, ident, title: str) -> None:
    """Fitted parameters (start, fitted +- 1 sigma, what fixed them) and each datum's residual."""
    t = Table(title=title, title_justify="left")
    for col in ("parameter", "start", "fitted", "1 sigma", "fixed by"):
        t.add_column(col, justify="left" if col in ("parameter", "fixed by") else "right")
    for prm in ident.fitted:
        def show(v, prm=prm):
            return f"{units.to_unit(v, prm.unit, prm.display):.5g} {prm.display}"
        spread = (f"x/÷ {math.exp(prm.log_sigma):.3g}" if prm.log_sigma is not None and prm.log_sigma > 0.1
                  else show(prm.sigma))
        t.add_row(prm.name, show(prm.prior), show(prm.value), spread, prm.determined_by)
    console.print(t)
    t2 = Table(title="data against the identified platform", title_justify="left")
    for col in ("datum", "at", "given", "identified", "residual", "residual / sigma"):
        t2.add_column(col, justify="left" if col == "datum" else "right")
    for d in ident.data:
        if d.kind == "mode":
            at, given, got = f"S = {d.at / 0.0254:.4g} in", f"{d.target:.4g} Hz", f"{d.model:.4g} Hz"
            name = d.label.replace("_", "-")
        else:
            at = f"L = {d.at / 0.0254:.4g} in"
            given, got = units.format_quantity(d.target, "N", "us"), units.format_quantity(d.model, "N", "us")
            name = d.label
        t2.add_row(name, at, given, got, f"{100 * d.residual:+.2f} %", f"{d.residual / d.sigma:+.2f}")
    console.print(t2)
    console.print(f"chi-square {ident.chi2:.4g} for {ident.dof} degrees of freedom")
    for n in ident.notes:
        console.print(f"note: {escape(n)}")
