"""``hydroservo valves``: the servovalve catalogue (hydroservo.design.valves)."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Optional

import typer
from rich.markup import escape
from rich.table import Table

from hydroservo.cli.common import SIJsonOption, UnitSystem, UnitsOption, group, handles_errors, out, print_json, titled_table

app = group("Servovalve catalogue: seed 000 Table 5.1 presets and datasheet files.")


def _valve_pool(datasheet: Optional[Path]):
    from hydroservo.design.valves import builtin_presets, load_datasheet

    return builtin_presets() if datasheet is None else load_datasheet(datasheet)


@app.command("list")
@handles_errors
def valves_list(
    datasheet: Annotated[Optional[Path], typer.Option("--datasheet", help="list the valves of this datasheet file instead")] = None,
    units: UnitsOption = UnitSystem.both,
    as_json: SIJsonOption = False,
):
    """List the catalogued servovalves (seed 000 Table 5.1) with their main data."""
    from hydroservo.design.valves import describe_value

    pool = _valve_pool(datasheet)
    if as_json:
        print_json({"valves": [p.to_json() for p in pool]})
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


@app.command("show")
@handles_errors
def valves_show(
    name: Annotated[str, typer.Argument(help="valve name or alias, e.g. 'Moog 79-074'")],
    datasheet: Annotated[Optional[Path], typer.Option("--datasheet", help="look the valve up in this datasheet file")] = None,
    units: UnitsOption = UnitSystem.both,
    as_json: SIJsonOption = False,
):
    """Every value of one catalogued servovalve, with its source; the fields the source does not give."""
    from hydroservo.design.valves import describe_value, get_valve

    p = get_valve(name, _valve_pool(datasheet), field_name="name")
    if as_json:
        print_json(p.to_json())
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
    for title, columns, entries in (("other datasheet entries", ("entry", "value"), p.datasheet),
                                    ("not given by the source (left to the design file / defaults)", ("field", "why"), p.unknown)):
        if entries:
            x = titled_table(title, columns, justify="left")
            for k, v in entries.items():
                x.add_row(k, escape(str(v)))
            out.print(x)
