"""What every section module shares: the :class:`Context` a builder reads (design, its
analysis, the unit system), the :class:`Section` it returns, and the helpers that format
values, tables, figure series and legends."""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from hydroservo import units
from hydroservo.analysis.derived import Derived
from hydroservo.analysis.result import Analysis, SectionResult
from hydroservo.design.schema import Design
from hydroservo.report import figures as F
from hydroservo.report.html import Raw, esc, join, table, tag


@dataclass
class Section:
    id: str
    title: str
    blocks: list = field(default_factory=list)  # Raw HTML or Figure
    warnings: list[str] = field(default_factory=list)


@dataclass
class Context:
    design: Design
    analysis: Analysis
    system: str  # si | us | both
    design_path: Path | None = None
    results: dict = field(default_factory=dict)  # extra machine-readable results (SI)
    warnings: list[str] = field(default_factory=list)  # report-level warnings (a failed simulation, ...)
    used_sections: set = field(default_factory=set)
    _channel: Any = None

    @property
    def derived(self) -> Derived:
        """The areas, masses and fluid state the analysis used (derived once, with it)."""
        return self.analysis.derived

    @property
    def q(self) -> dict:
        return self.analysis.quantities

    def v(self, name: str, default=None):
        it = self.q.get(name)
        return default if it is None else it.value

    def sec(self, key: str) -> SectionResult | None:
        for s in self.analysis.sections:
            if s.key == key:
                return s
        return None

    def disp(self, unit_si: str, us: str | None = None) -> F.Disp:
        return F.Disp(unit_si, self.system, us)

    @property
    def channel(self):
        """The simulator's channel model of the design, built once a report (the linear
        analysis copies it before it changes a parameter)."""
        if self._channel is None:
            from hydroservo.simulation.channel import Channel

            self._channel = Channel.from_design(self.design, self.derived)
        return self._channel


# --- formatting helpers ---------------------------------------------------------------


def fmt(value, unit: str, us: str | None, system: str) -> str:
    if value is None:
        return "–"
    if isinstance(value, bool) or unit == "text" or isinstance(value, str):
        return str(value)
    if isinstance(value, (list, tuple)):
        return ", ".join(fmt(v, unit, us, system) for v in value)
    try:
        f = float(value)
    except (TypeError, ValueError):
        return str(value)
    if not math.isfinite(f):
        return str(f)
    return units.format_quantity(f, unit, system, us)


def items_table(ctx: Context, sec: SectionResult, caption: str | None = None) -> Raw:
    ctx.used_sections.add(sec.key)
    rows = [(it.label, fmt(it.value, it.unit, it.us, ctx.system), Raw(f"<code>{esc(it.name)}</code>"))
            for it in sec.items if not it.curve]  # a curve is drawn in its figure
    return join([table(["quantity", "value", "name"], rows, caption=caption or sec.title, numeric=(1,)),
                 tag("p", f"Source: {sec.source}", class_="source")])


def note(text: str) -> Raw:
    return tag("p", text, class_="note")


def h3(text: str, id_: str | None = None) -> Raw:
    return tag("h3", text, id=id_)


def slug(text: str) -> str:
    s = re.sub(r"[^a-z0-9]+", "-", str(text).lower()).strip("-")
    return s or "x"


def _series(name, x_name, x_unit, x, **cols) -> F.Series:
    return F.Series(name, x_name, x_unit, np.asarray(x, float), {k: (u, np.asarray(v, float)) for k, (u, v) in cols.items()})


def _pt(name: str, **vals) -> dict:
    return {"name": name, "values": vals}


def _family(design: float, others, rel: float = 0.03) -> list[float]:
    """``others`` plus the design value, without values within ``rel`` of the design value."""
    return sorted({design, *(float(o) for o in others if abs(o - design) > rel * abs(design))})


def _legend(ax, **kw):
    ax.legend(loc=kw.pop("loc", "best"), framealpha=0.85, **kw)
