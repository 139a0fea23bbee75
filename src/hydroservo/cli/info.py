"""``hydroservo calcs`` and ``version``: what this installation holds."""

from __future__ import annotations

from rich.table import Table

from hydroservo import __version__
from hydroservo.cli.common import out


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


def version():
    """Print the hydroservo version."""
    out.print(f"hydroservo {__version__}")
