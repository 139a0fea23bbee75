"""Sections of the engineering report, in the order of seed 000's design report.

Each builder takes the :class:`Context` (design, its analysis, the unit system)
and returns a :class:`Section` of HTML blocks and :class:`~.figures.Figure`
objects.  The numbers come from the project's own API and nowhere else:
``analysis.analyse`` for every closed-form result and design point, the
vectorised relations of ``hydroservo.calcs`` for the curves through those
points, ``linear`` for modes, Bode diagrams and margins, ``simulation`` for the
time histories and ``validation`` for the seed comparison.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from hydroservo import units
from hydroservo.analysis.calc_errors import si_text_in_units
from hydroservo.analysis.derived import Derived
from hydroservo.analysis.result import Analysis, SectionResult
from hydroservo.design.schema import Design
from hydroservo.errors import HydroservoError
from hydroservo.report import figures as F
from hydroservo.report.html import Raw, badge, esc, join, table, tag

# --- context and containers --------------------------------------------------------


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
    derived: Derived
    system: str  # si | us | both
    design_path: Path | None = None
    results: dict = field(default_factory=dict)  # extra machine-readable results (SI)
    warnings: list[str] = field(default_factory=list)  # report-level warnings (a failed simulation, ...)
    used_sections: set = field(default_factory=set)
    _channel: Any = None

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
        if self._channel is None:
            from hydroservo.simulation.channel import Channel

            self._channel = Channel.from_design(self.design)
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
    rows = [(it.label, fmt(it.value, it.unit, it.us, ctx.system), Raw(f"<code>{esc(it.name)}</code>")) for it in sec.items]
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


# --- 1. summary -------------------------------------------------------------------


def summary_section(ctx: Context) -> Section:
    a, s = ctx.analysis, Section("summary", "Summary")
    reqs = sorted(a.requirements, key=lambda r: r.passed)  # failures first
    failed = [r for r in reqs if not r.passed]

    def val(r, v):
        return fmt(v, r.unit, None, ctx.system)

    if failed:
        items = join(tag("li", f"{r.label}: {val(r, r.value)} (required {r.relation} {val(r, r.limit)})") for r in failed)
        s.blocks.append(Raw(f'<div class="banner fail" id="requirements-failed"><h3>{len(failed)} of {len(reqs)} '
                            f'requirements NOT met</h3><ul>{items}</ul></div>'))
    elif reqs:
        s.blocks.append(Raw(f'<div class="banner pass" id="requirements-passed"><h3>All {len(reqs)} requirements met</h3></div>'))
    else:
        s.blocks.append(note("The design file states no requirements ([requirements] section)."))
    warnings = list(dict.fromkeys([*a.warnings, *ctx.warnings]))
    if warnings:
        s.blocks.append(h3("Warnings"))
        s.blocks.append(Raw('<ul class="warnings" id="warnings">' + "".join(f"<li>{esc(si_text_in_units(w, ctx.system))}</li>" for w in warnings) + "</ul>"))
    if reqs:
        rows = [(r.label, Raw(f"<code>{esc(r.name)}</code>"), val(r, r.value), f"{r.relation} {val(r, r.limit)}", badge(r.passed))
                for r in reqs]
        s.blocks.append(table(["requirement", "name", "value", "limit", "result"], rows, caption="Requirements (failures first)",
                              row_classes=["failed" if not r.passed else None for r in reqs], numeric=(2, 3)))
    head = ctx.results.get("headline", [])
    if head:
        rows = [(label, fmt(v, u, None, ctx.system), src) for label, v, u, src in head]
        s.blocks.append(table(["result", "value", "from"], rows, caption="Key results", numeric=(1,)))
    return s


def headline(ctx: Context) -> list:
    """Key results for the summary (filled after the other sections ran)."""
    out = []

    def add(label, name, unit, src):
        v = ctx.v(name)
        if v is not None:
            out.append((label, v, unit, src))

    add("maximum velocity", "performance.max_velocity", "m/s", "seed 000 §6.5")
    add("maximum acceleration", "performance.max_acceleration", "m/s**2", "seed 000 §6.5")
    add("lowest blocked-port resonance (formula)", "resonance.blocked_port_minimum", "Hz", "seed 000 §2.3")
    lin = ctx.results.get("linear", {})
    for key, label, unit in (("natural_frequency_minimum", "lowest natural frequency over the stroke (linearised simulator)", "Hz"),
                             ("bandwidth_3db", "position loop alone (position command only), -3 dB (linearised)", "Hz"),
                             ("acceleration_bandwidth_3db", "acceleration response (position, velocity and acceleration "
                              "demand together, seed 000 §6.7), -3 dB (linearised)", "Hz"),
                             ("acceleration_bandwidth_90deg", "acceleration response, -90 degrees (linearised)", "Hz"),
                             ("gain_margin_db", "position-loop gain margin [dB]", ""),
                             ("phase_margin_deg", "position-loop phase margin [deg]", "")):
        if lin.get(key) is not None:
            out.append((label, lin[key], unit, "hydroservo.linear"))
    for end, m in ctx.results.get("simulation", {}).get("cushion_drop", {}).items():
        if "peak_cushion_pressure" in m:
            out.append((f"{end}-end cushion drop: peak cushion pressure (simulated)", m["peak_cushion_pressure"], "Pa",
                        "hydroservo.simulation"))
    return out


# --- 2. design data -----------------------------------------------------------------


def design_section(ctx: Context) -> Section:
    s = Section("design", "Design data")
    d = ctx.design
    meta = [("title", d.title), ("source", d.source or "–")]
    if ctx.design_path is not None:
        meta.append(("design file", str(ctx.design_path)))
    s.blocks.append(table(["", ""], meta, caption="Design file"))
    sec = ctx.sec("design")
    if sec is not None:
        ctx.used_sections.add(sec.key)
        rows = []
        for it in sec.items:
            name = Raw(f"<code>{esc(it.name.removeprefix('design.'))}</code>")
            if it.unit == "text" or isinstance(it.value, str):
                rows.append((it.label, name, str(it.value), str(it.value)))
            else:
                rows.append((it.label, name, fmt(it.value, it.unit, it.us, "us"), fmt(it.value, it.unit, it.us, "si")))
        s.blocks.append(table(["quantity", "field", "US customary", "SI"], rows, caption="Every value of the design file",
                              numeric=(2, 3)))
    fl = ctx.sec("fluid")
    if fl is not None:
        s.blocks.append(items_table(ctx, fl, "Fluid at the operating temperature"))
    return s


# --- 3. structure -------------------------------------------------------------------


def structure_section(ctx: Context) -> Section:
    s = Section("structure", "Structure (seed 000 §2.2)")
    if ctx.sec("tie_rods") is not None:
        s.blocks.append(h3("Tie rods"))
        s.blocks.append(items_table(ctx, ctx.sec("tie_rods")))
        s.blocks.append(fig_tie_rod_load(ctx))
        if ctx.v("tie_rods.stress_average") is not None:
            s.blocks.append(fig_soderberg(ctx))
    else:
        s.blocks.append(note("No [tie_rods] section in the design file: the tie-rod analysis is omitted."))
    if ctx.sec("cylinder") is not None:
        s.blocks.append(h3("Cylinder body: hoop and bending stress"))
        s.blocks.append(items_table(ctx, ctx.sec("cylinder")))
        s.blocks.append(fig_cylinder_stress(ctx))
    if ctx.sec("rod") is not None:
        s.blocks.append(h3("Piston rod buckling"))
        s.blocks.append(items_table(ctx, ctx.sec("rod")))
        s.blocks.append(fig_buckling(ctx))
    if ctx.sec("thread") is not None:
        s.blocks.append(h3("Piston rod thread"))
        s.blocks.append(items_table(ctx, ctx.sec("thread")))
        s.blocks.append(fig_thread(ctx))
    return s


def fig_tie_rod_load(ctx: Context) -> F.Figure:
    from hydroservo.calcs.structure import tie_rod_load_lines

    x, v = ctx.derived, ctx.v
    pt, area = v("tie_rods.preload_total"), x.bore_area
    n_max, n_min, n_pr = v("tie_rods.pressure_coefficient_max"), v("tie_rods.pressure_coefficient_min"), v("tie_rods.pressure_coefficient_prime")
    p_des = x.design_pressure
    p_sep, p_sep_r = v("tie_rods.separation_pressure"), v("tie_rods.separation_pressure_restrained")
    p = np.linspace(0.0, 1.25 * max(p_sep, p_sep_r, p_des), 241)
    lines = tie_rod_load_lines(p, pt, area, n_max, n_min, n_pr)
    P, Fd = ctx.disp("Pa"), ctx.disp("N")
    fig, ax = F.new()
    ax = ax[0, 0]
    ax.plot(P(p), Fd(lines["pressure_load"]), "k-", lw=1.0, label="pressure load F = pA")
    ax.plot(P(p), Fd(lines["max"]), label="maximum: P_t + n_max pA (rod restrained)")
    ax.plot(P(p), Fd(lines["normal"]), label="normal: P_t + n_min pA (after the stroke)")
    ax.plot(P(p), Fd(lines["min"]), label="minimum: P_t - n' pA")
    for ps, lab in ((p_sep, "separation (n_min)"), (p_sep_r, "separation (n_max)")):
        ax.plot(P(ps), Fd(ps * area), "kx", ms=7, label=lab if ps == p_sep else None)
    ax.axvline(P(ctx.design.supply.pressure), color="grey", ls=":", lw=1, label="supply pressure")
    F.mark(ax, P(p_des), Fd(v("tie_rods.load_max")), label="design point: maximum load at the design pressure")
    F.mark(ax, P(p_des), Fd(v("tie_rods.load_min")), label="design point: minimum load", mfc="#ff9896")
    ax.set_xlabel(P.label("internal pressure p"))
    ax.set_ylabel(Fd.label("total tie-rod load"))
    ax.set_xlim(0, P(p[-1]))
    ax.set_ylim(0, None)
    P.secondary(ax, "x")
    Fd.secondary(ax, "y")
    _legend(ax, fontsize=7)
    ser = [_series("tie-rod load", "pressure", "Pa", p, pressure_load=("N", lines["pressure_load"]),
                   maximum=("N", lines["max"]), normal=("N", lines["normal"]), minimum=("N", lines["min"]))]
    pts = [_pt("design: maximum load", pressure=(p_des, "Pa"), load=(v("tie_rods.load_max"), "N")),
           _pt("design: minimum load", pressure=(p_des, "Pa"), load=(v("tie_rods.load_min"), "N")),
           _pt("separation pressure (n_min)", pressure=(p_sep, "Pa")),
           _pt("separation pressure (n_max)", pressure=(p_sep_r, "Pa"))]
    cap = (f"Tie-rod load versus internal pressure (cf. seed 000 Fig. 2.1). Preload P_t = "
           f"{fmt(pt, 'N', None, ctx.system)}; the load lines switch to F = pA beyond separation "
           f"({fmt(p_sep, 'Pa', None, ctx.system)} on the normal line). Design pressure "
           f"{fmt(p_des, 'Pa', None, ctx.system)} (relief setting, else supply).")
    return F.finish(fig, "fig-tie-rod-load", cap, ser, pts)


def fig_soderberg(ctx: Context) -> F.Figure:
    d, v = ctx.design, ctx.v
    mat = d.materials.tie_rod or d.materials.body
    sy, se = mat.yield_strength, mat.endurance_limit
    sm, sa, n = v("tie_rods.stress_average"), v("tie_rods.stress_range"), v("tie_rods.safety_factor_soderberg")
    n_req = d.requirements.min_safety_factor
    S = ctx.disp("Pa")
    fig, ax = F.new(size=(6.4, 4.4))
    ax = ax[0, 0]
    ax.plot(S([0, sy]), S([se, 0]), "k-", label="Soderberg line: σm/Sy + σa/Se = 1")
    if n_req:
        ax.plot(S([0, sy / n_req]), S([se / n_req, 0]), "--", color="#d62728", label=f"required safety factor {n_req:g}")
    ax.plot(S([0, n * sm]), S([0, n * sa]), ":", color="grey", label=f"load line (safety factor {n:.3g})")
    F.mark(ax, S(sm), S(sa), label="design point (mean, alternating thread stress)")
    ax.set_xlim(0, S(sy) * 1.05)
    ax.set_ylim(0, S(se) * 1.05)
    ax.set_xlabel(S.label("mean stress σm"))
    ax.set_ylabel(S.label("alternating stress σa (with K)"))
    S.secondary(ax, "y")
    _legend(ax, loc="upper right")
    ser = [_series("Soderberg line", "mean stress", "Pa", [0, sy], alternating_stress=("Pa", [se, 0]))]
    pts = [_pt("design", mean_stress=(sm, "Pa"), alternating_stress=(sa, "Pa"), safety_factor=(n, ""))]
    cap = (f"Soderberg diagram of the tie-rod thread (cf. seed 000 Fig. 2.2): yield strength "
           f"{fmt(sy, 'Pa', None, ctx.system)}, endurance limit {fmt(se, 'Pa', None, ctx.system)}; the alternating stress "
           f"includes the stress-concentration factor {d.tie_rods.stress_concentration:g}. Safety factor {n:.3g}"
           + (f" against the required {n_req:g}." if n_req else "."))
    return F.finish(fig, "fig-soderberg", cap, ser, pts)


def fig_cylinder_stress(ctx: Context) -> F.Figure:
    from hydroservo.calcs import registry

    d, x, v = ctx.design, ctx.derived, ctx.v
    c, m = d.cylinder, d.materials.body
    spec = registry.get("cylinder_body")
    p_des = x.design_pressure
    ps = np.linspace(0.02, 1.5, 40) * p_des
    keys = ("hoop_stress", "barlow_stress", "bending_stress", "combined_stress", "von_mises_stress")
    curves = {k: [] for k in keys}
    for p in ps:  # the registered calc itself, at each pressure, with the analysis' inputs
        out = spec.run_si(pressure=float(p), outside_diameter=c.outside_diameter, bore=c.bore,
                          initial_deflection=c.initial_deflection, yield_strength=m.yield_strength,
                          axial_load=float(p) * x.bore_area)
        for k in keys:
            curves[k].append(out[f"cylinder.{k}"])
    P, S = ctx.disp("Pa"), ctx.disp("Pa")
    fig, ax = F.new()
    ax = ax[0, 0]
    labels = {"hoop_stress": "hoop (Lamé, at the bore)", "barlow_stress": "hoop (Barlow)", "bending_stress": "bending (crookedness)",
              "combined_stress": "hoop + bending (seed's total)", "von_mises_stress": "von Mises"}
    for k in keys:
        ax.plot(P(ps), S(curves[k]), label=labels[k], ls="--" if k == "barlow_stress" else "-")
    n_req = d.requirements.min_safety_factor
    if n_req:
        ax.axhline(S(m.yield_strength / n_req), color="#d62728", ls=":", label=f"yield / required safety factor {n_req:g}")
    F.mark(ax, P(p_des), S(v("cylinder.combined_stress")), label="design point: total stress at the design pressure")
    ax.set_xlabel(P.label("internal pressure p"))
    ax.set_ylabel(S.label("stress"))
    S.secondary(ax, "y")
    _legend(ax, fontsize=7)
    ser = [_series("cylinder body", "pressure", "Pa", ps, **{k: ("Pa", curves[k]) for k in keys})]
    pts = [_pt("design", pressure=(p_des, "Pa"), combined_stress=(v("cylinder.combined_stress"), "Pa"),
               safety_factor=(v("cylinder.safety_factor"), ""))]
    cap = (f"Cylinder-body stresses versus internal pressure (seed 000 §2.2.2): bore {fmt(c.bore, 'm', None, ctx.system)}, "
           f"outside diameter {fmt(c.outside_diameter, 'm', None, ctx.system)}, initial crookedness "
           f"{fmt(c.initial_deflection, 'm', None, ctx.system)}; safety factor {v('cylinder.safety_factor'):.3g} at the design pressure.")
    return F.finish(fig, "fig-cylinder-stress", cap, ser, pts)


def fig_buckling(ctx: Context) -> F.Figure:
    from hydroservo.calcs.structure import column_critical_stress, euler_critical_stress

    d, v = ctx.design, ctx.v
    mat, cc = d.materials.rod, d.cylinder.end_condition_constant
    sl, s1 = v("rod.slenderness"), v("rod.transition_slenderness")
    s_hi = max(1.5 * sl, 1.6 * s1)
    lr = np.linspace(1.0, s_hi, 300)
    crit = column_critical_stress(lr, mat.modulus, mat.yield_strength, cc)
    eul = euler_critical_stress(lr, mat.modulus, cc)
    S = ctx.disp("Pa")
    fig, ax = F.new()
    ax = ax[0, 0]
    ax.plot(lr, S(crit), "k-", label="critical stress (Johnson below, Euler above the transition)")
    sel = lr < s1
    ax.plot(lr[sel], S(np.minimum(eul[sel], 1.6 * mat.yield_strength)), ":", color="grey", label="Euler curve (not valid here)")
    ax.axhline(S(mat.yield_strength), color="grey", lw=0.8, ls="--", label="yield strength")
    ax.axvline(s1, color="#1f77b4", lw=0.8, ls="--", label=f"transition slenderness {s1:.4g}")
    F.mark(ax, sl, S(v("rod.critical_stress")), label=f"design: critical stress at L/r = {sl:.4g}")
    F.mark(ax, sl, S(v("rod.equivalent_stress")), label="design: equivalent stress Sy F/F_cr", marker="s", mfc="#ff7f0e")
    ax.set_ylim(0, S(mat.yield_strength) * 1.25)
    ax.set_xlim(0, s_hi)
    ax.set_xlabel("slenderness ratio L/r [-]")
    ax.set_ylabel(S.label("critical stress"))
    S.secondary(ax, "y")
    _legend(ax, fontsize=7)
    ser = [_series("column curve", "slenderness", "", lr, critical_stress=("Pa", crit), euler_stress=("Pa", eul))]
    pts = [_pt("design", slenderness=(sl, ""), critical_stress=(v("rod.critical_stress"), "Pa"),
               equivalent_stress=(v("rod.equivalent_stress"), "Pa"))]
    cap = (f"Rod buckling: critical stress versus slenderness (cf. seed 000 Fig. 2.4), E = {fmt(mat.modulus, 'Pa', None, ctx.system)}, "
           f"Sy = {fmt(mat.yield_strength, 'Pa', None, ctx.system)}, end-condition constant C = {cc:g}. The rod "
           f"(L/r = {sl:.4g}, {v('rod.method')}) has safety factors {v('rod.safety_factor_load'):.3g} on load and "
           f"{v('rod.safety_factor_stress'):.3g} on stress.")
    return F.finish(fig, "fig-buckling", cap, ser, pts)


def fig_thread(ctx: Context) -> F.Figure:
    d, v = ctx.design, ctx.v
    keys = [("bending_stress", "bending\n(rod load)"), ("shear_stress", "shear\n(rod load)"),
            ("fallout_bending_stress", "bending\n(fall-out)"), ("fallout_shear_stress", "shear\n(fall-out)"),
            ("equivalent_stress", "equivalent\n(larger case)")]
    vals = [abs(v(f"thread.{k}")) for k, _ in keys]
    S = ctx.disp("Pa")
    fig, ax = F.new(size=(6.4, 3.8))
    ax = ax[0, 0]
    xs = np.arange(len(keys))
    ax.bar(xs, S(vals), color=["#1f77b4", "#aec7e8", "#1f77b4", "#aec7e8", "#2ca02c"])
    ax.set_xticks(xs, [lab for _, lab in keys])
    sy = d.materials.rod.yield_strength
    n_req = d.requirements.min_safety_factor
    if n_req:
        ax.axhline(S(sy / n_req), color="#d62728", ls=":", label=f"yield / required safety factor {n_req:g}")
    F.mark(ax, xs[-1], S(vals[-1]), label="design point: equivalent stress")
    ax.set_ylabel(S.label("thread stress"))
    S.secondary(ax, "y")
    ax.grid(True, axis="y")
    ax.grid(False, axis="x")
    _legend(ax, fontsize=7)
    ser = [_series("thread stresses", "case", "", xs, stress=("Pa", vals))]
    pts = [_pt("design", equivalent_stress=(vals[-1], "Pa"), safety_factor=(v("thread.safety_factor"), ""))]
    cap = (f"Piston-rod thread stresses (seed 000 §2.2.2, eqs. 2.6-2.7) under the maximum rod load and under fall-out "
           f"tension ({fmt(v('thread.fallout_tension_load'), 'N', None, ctx.system)}); safety factor "
           f"{v('thread.safety_factor'):.3g} on the equivalent stress.")
    return F.finish(fig, "fig-thread", cap, ser, pts)


# --- 4. vibration ------------------------------------------------------------------


def vibration_section(ctx: Context) -> Section:
    from hydroservo.linear import linearize, natural_frequency_curve

    s = Section("vibration", "Vibration: oil stiffness and natural frequency (seed 000 §2.3, seed 001)")
    for key in ("oil_column", "ulrich"):
        if ctx.sec(key) is not None:
            s.blocks.append(items_table(ctx, ctx.sec(key)))
    if ctx.v("oil_column.min_stiffness") is not None:
        s.blocks.append(fig_oil_stiffness(ctx))
    try:
        curve = natural_frequency_curve(ctx.design, n=41)
    except HydroservoError as exc:
        s.warnings.append(f"natural frequency versus stroke not computed: {exc}")
        curve = None
    if curve is not None:
        ctx.results.setdefault("linear", {})["natural_frequency_minimum"] = curve["minimum_frequency"]
        ctx.results["linear"]["natural_frequency_minimum_position"] = curve["minimum_position"]
        s.blocks.append(fig_natural_frequency(ctx, curve))
    rows, modes_json = [], {}
    stroke = ctx.design.cylinder.stroke
    cases = [("valve closed (blocked ports), mid-stroke", stroke / 2, "closed", "open"),
             ("valve open, position loop closed, mid-stroke", stroke / 2, "open", "closed")]
    if curve is not None:
        cases.insert(1, ("valve closed, at the lowest natural frequency", curve["minimum_position"], "closed", "open"))
    for label, pos, valve, loop in cases:
        try:
            lm = linearize(ctx.design, pos, valve=valve, loop=loop)
        except HydroservoError as exc:
            s.warnings.append(f"linearisation ({label}) failed: {exc}")
            continue
        ms = lm.modes()
        modes_json[label] = [{"frequency": float(m["frequency"]), "damping": float(m["damping"]),
                              "oscillatory": bool(m["oscillatory"])} for m in ms]
        for i, m in enumerate(ms):
            rows.append((label if i == 0 else "", fmt(pos, "m", None, ctx.system) if i == 0 else "", str(i + 1),
                         f"{float(m['frequency']):.4g} Hz", f"{float(m['damping']):.3g}",
                         "oscillatory" if m["oscillatory"] else "real"))
    ctx.results.setdefault("linear", {})["modes"] = modes_json
    if ctx.sec("beam") is not None and ctx.v("beam.first_lateral_frequency_curve") is not None:
        s.blocks.append(h3("Mechanical modes: the actuator as a stepped beam (seed 000 §2.3.2)"))
        s.blocks.append(items_table(ctx, ctx.sec("beam")))
        s.blocks.append(fig_lateral_modes(ctx))
        if ctx.v("column.elastic_critical_load") is not None:
            try:
                s.blocks.append(fig_stepped_column(ctx))
            except HydroservoError as exc:
                s.warnings.append(f"stepped-column amplification curve not computed: {exc}")
    if rows:
        s.blocks.append(h3("Linearised modes"))
        s.blocks.append(table(["operating point", "position", "mode", "natural frequency", "damping ratio", "kind"], rows,
                              caption="Modes of the simulator's channel model linearised at rest (hydroservo.linear)",
                              numeric=(1, 3, 4)))
        s.blocks.append(note("Coulomb friction and the valve threshold have no linearisation at rest and are left out "
                             "of the linear model; the simulated traces include them."))
    return s


def fig_lateral_modes(ctx: Context) -> F.Figure:
    """First lateral (beam) frequency of the actuator over its extension (calcs.beam lateral_modes)."""
    v, d = ctx.v, ctx.design
    X = ctx.disp("m")
    lengths = np.asarray(v("beam.pin_length_curve"), float)
    f1 = np.asarray(v("beam.first_lateral_frequency_curve"), float)
    fig, ax = F.new()
    ax = ax[0, 0]
    ax.axhspan(14.0, 48.0, color="0.9", label="seed 000 §2.3.2: lateral cylinder modes 14-48 Hz (platform)")
    ax.plot(X(lengths), f1, label="first lateral mode, pinned tube and rod (FE)")
    neutral = d.cylinder.pivot_length_neutral
    if neutral is not None:
        F.mark(ax, X(neutral), v("beam.first_lateral_frequency_neutral"), label="design: neutral length")
    f2 = [v("beam.second_lateral_frequency_retracted"), v("beam.second_lateral_frequency_extended")]
    if None not in f2:
        ax.plot(X(np.array([lengths[0], lengths[-1]])), f2, "s--", color="#ff7f0e", lw=0.8, ms=5,
                label="second lateral mode, retracted and extended (FE)")
    ax.set_xlabel(X.label("pin-to-pin length"))
    ax.set_ylabel("natural frequency [Hz]")
    X.secondary(ax, "x")
    _legend(ax)
    ser = [_series("first lateral mode", "pin length", "m", lengths, frequency=("Hz", f1))]
    if None not in f2:
        ser.append(_series("second lateral mode", "pin length", "m", np.array([lengths[0], lengths[-1]]),
                           frequency=("Hz", np.asarray(f2, float))))
    pts = [_pt("neutral", pin_length=(neutral or float("nan"), "m"), frequency=(v("beam.first_lateral_frequency_neutral"), "Hz"))]
    cap = ("Lateral natural frequencies (Hz) of the actuator as a stepped beam between its pins (tube and rod as "
           "Euler-Bernoulli beams tied at the piston and rod-end bearings, hydroservo.calcs.beam) versus the pin-to-pin "
           f"length ({F.unit_label(X.unit)}): the first mode over the extension, "
           f"{v('beam.lateral_frequency_max'):.3g} Hz retracted to {v('beam.lateral_frequency_min'):.3g} Hz extended, "
           "and the second mode at the two ends; the seed's band is for the whole platform, which this "
           "single-actuator model does not include.")
    return F.finish(fig, "fig-lateral-modes", cap, ser, pts)


def fig_stepped_column(ctx: Context) -> F.Figure:
    """Crookedness amplification of the stepped column (tube + rod between the pins, fully
    extended) versus the compressive load: the FE response of calcs.beam ``stepped_column`` (seed
    000 §2.2.2: kinked initial shape, its differential equations solved by finite elements) and
    the half-sine value 1 / (1 - P / P_cr), with the design's rod load marked."""
    from hydroservo.analysis.derived import actuator_masses
    from hydroservo.calcs import registry

    d, v = ctx.design, ctx.v
    c, m = d.cylinder, d.materials
    tube_len, _, _ = actuator_masses(d)
    p_cr = v("column.elastic_critical_load")
    # the load the column check uses (analysis.design_calc.beam_sections)
    rod_load = d.load.max_rod_load if d.load.max_rod_load is not None else ctx.derived.cap_area * d.supply.pressure
    e0 = c.initial_deflection or 0.0
    spec = registry.get("stepped_column")
    loads = p_cr * np.linspace(0.02, 0.9, 30)
    amp, amp_sine = [], []
    for P in loads:
        out = spec.run_si(pin_length=c.pivot_length_max, tube_length=tube_len, rod_length=c.rod_length,
                          tube_outside_diameter=c.outside_diameter, bore=c.bore, rod_outside_diameter=c.rod_diameter,
                          rod_inside_diameter=c.rod_inside_diameter, tube_modulus=m.body.modulus,
                          rod_modulus=m.rod.modulus, rod_yield_strength=m.rod.yield_strength, load=float(P),
                          initial_deflection=e0)
        amp.append(out["column.amplification"])
        amp_sine.append(out["column.amplification_sine"])
    amp, amp_sine = np.array(amp), np.array(amp_sine)
    Fd = ctx.disp("N")
    fig, ax = F.new()
    ax = ax[0, 0]
    ax.plot(Fd(loads), amp, "k-", label="FE, kinked initial shape (calcs.beam stepped_column)")
    ax.plot(Fd(loads), amp_sine, ":", color="#1f77b4", label="half-sine imperfection 1 / (1 - P/P_cr)")
    ax.axvline(Fd(p_cr), color="grey", ls="--", lw=0.8, label="elastic critical load P_cr (FE)")
    crit = v("column.critical_load")
    n_req = d.requirements.min_safety_factor
    if crit is not None and n_req:
        ax.axvline(Fd(crit / n_req), color="#d62728", ls=":", lw=0.9,
                   label=f"critical load / required safety factor {n_req:g}")
    a_design = v("column.amplification")  # None: the rod load is at or above P_cr, the column buckles
    if a_design is not None:
        F.mark(ax, Fd(rod_load), a_design, label="design: maximum rod load")
    else:
        ax.axvline(Fd(rod_load), color="#d62728", lw=1.2, label="design: maximum rod load (column buckles)")
    ax.set_ylim(1.0, min(12.0, float(np.max(amp)) * 1.05))
    ax.set_xlabel(Fd.label("compressive load between the pins"))
    ax.set_ylabel("deflection amplification w_max / e0 [-]")
    Fd.secondary(ax, "x")
    _legend(ax, fontsize=7)
    ser = [_series("stepped-column amplification", "load", "N", loads, amplification=("", amp),
                   amplification_sine=("", amp_sine))]
    pts = [_pt("design", load=(rod_load, "N"), amplification=(a_design, ""))] if a_design is not None else []
    cap = (f"Stepped-column buckling with initial crookedness (seed 000 §2.2.2), fully extended "
           f"({fmt(c.pivot_length_max, 'm', None, ctx.system)} between the pins, initial offset e0 = "
           f"{fmt(e0, 'm', None, ctx.system)}): largest lateral deflection over e0 versus the compressive load "
           f"({F.unit_label(Fd.unit)}); elastic critical load {fmt(p_cr, 'N', None, ctx.system)}, "
           + (f"amplification {a_design:.3g} at the design's rod load" if a_design is not None
              else "the design's rod load is at or above it: the column buckles")
           + f", safety factor {v('column.safety_factor'):.3g}.")
    return F.finish(fig, "fig-stepped-column", cap, ser, pts)


def fig_oil_stiffness(ctx: Context) -> F.Figure:
    from hydroservo.calcs.stiffness import oil_column_stiffness

    d, x, v = ctx.design, ctx.derived, ctx.v
    c = d.cylinder
    v1, v2 = c.line_volume_cap + c.dead_volume_cap, c.line_volume_rod + c.dead_volume_rod
    lo = 0.0 if v1 > 0 else 0.02 * c.stroke
    hi = c.stroke if v2 > 0 else 0.98 * c.stroke
    xs = np.linspace(lo, hi, 241)
    k = oil_column_stiffness(xs, x.fluid.effective_bulk_modulus, x.cap_area, x.rod_end_area, c.stroke, v1, v2)
    X, K = ctx.disp("m"), ctx.disp("N/m")
    fig, ax = F.new()
    ax = ax[0, 0]
    ax.plot(X(xs), K(k), label="both oil columns, blocked ports, with line volumes")
    F.mark(ax, X(v("oil_column.min_stiffness_position")), K(v("oil_column.min_stiffness")), label="design: least stiffness")
    ax.plot(X(c.stroke / 2), K(v("oil_column.stiffness_neutral")), "ks", ms=5, label="neutral (mid-stroke)")
    ax.set_ylim(0, float(K(min(float(np.max(k)), 6 * v("oil_column.min_stiffness")) * 1.05)))
    ax.set_xlabel(X.label("piston position from full retraction"))
    ax.set_ylabel(K.label("oil-column stiffness"))
    X.secondary(ax, "x")
    K.secondary(ax, "y")
    _legend(ax)
    ser = [_series("oil stiffness", "position", "m", xs, stiffness=("N/m", k))]
    pts = [_pt("least stiffness", position=(v("oil_column.min_stiffness_position"), "m"), stiffness=(v("oil_column.min_stiffness"), "N/m"))]
    cap = (f"Oil-column stiffness k = β(A1²/V1 + A2²/V2) versus stroke (seed 000 eqs. 2.27-2.29) with the effective bulk "
           f"modulus {fmt(x.fluid.effective_bulk_modulus, 'Pa', None, ctx.system)} and the line volumes of the design "
           f"file; least stiffness {fmt(v('oil_column.min_stiffness'), 'N/m', None, ctx.system)} at "
           f"{fmt(v('oil_column.min_stiffness_position'), 'm', None, ctx.system)}.")
    return F.finish(fig, "fig-oil-stiffness", cap, ser, pts)


def fig_natural_frequency(ctx: Context, c: dict) -> F.Figure:
    X = ctx.disp("m")
    fig, ax = F.new()
    ax = ax[0, 0]
    xs = np.asarray(c["position"])
    ax.plot(X(xs), c["linearized"], label="linearised simulator (lowest oscillatory mode)")
    ax.plot(X(xs), c["blocked_port"], "--", label="blocked-port formula (seed 000 §2.3)")
    ax.plot(X(xs), c["ulrich"], ":", label="Ulrich effective (seed 001)")
    req = ctx.design.requirements.min_natural_frequency
    if req:
        ax.axhline(req, color="#d62728", ls="-.", lw=1, label=f"required minimum {req:g} Hz")
    F.mark(ax, X(c["minimum_position"]), c["minimum_frequency"], label="design: lowest natural frequency")
    top = min(float(np.nanmax(c["linearized"])), 5 * c["minimum_frequency"]) * 1.1
    ax.set_ylim(0, max(top, (req or 0) * 1.2))
    ax.set_xlabel(X.label("piston position from full retraction"))
    ax.set_ylabel("natural frequency [Hz]")
    X.secondary(ax, "x")
    _legend(ax)
    ser = [_series("natural frequency", "position", "m", xs, linearized=("Hz", c["linearized"]),
                   blocked_port=("Hz", c["blocked_port"]), ulrich=("Hz", c["ulrich"]), damping=("", c["damping"]))]
    pts = [_pt("minimum", position=(c["minimum_position"], "m"), frequency=(c["minimum_frequency"], "Hz"))]
    cap = (f"Natural frequency versus stroke with the valve closed: the simulator linearised at each position, the "
           f"blocked-port formula and Ulrich's effective natural frequency. Lowest {c['minimum_frequency']:.4g} Hz at "
           f"{fmt(c['minimum_position'], 'm', None, ctx.system)}" + (f"; requirement {req:g} Hz." if req else "."))
    return F.finish(fig, "fig-natural-frequency", cap, ser, pts)


# --- 5. hydrostatic bearings ---------------------------------------------------------


def _bearing_values(sec: SectionResult) -> dict:
    return {it.name.split(".", 1)[1]: it.value for it in sec.items}


def bearings_section(ctx: Context) -> Section:
    s = Section("bearings", "Hydrostatic bearings (seed 000 §3) and oil viscosity")
    d = ctx.design
    if not d.bearings:
        s.blocks.append(note("The design file has no [bearings] sections."))
    for name, b in d.bearings.items():
        sec = ctx.sec(f"bearing:{name}")
        if sec is None:
            continue
        s.blocks.append(h3(f"Bearing '{name}' ({b.arrangement})"))
        s.blocks.append(items_table(ctx, sec))
        vals = _bearing_values(sec)
        s.blocks.append(fig_bearing_leakage(ctx, name, b, vals))
        s.blocks.append(fig_bearing_force(ctx, name, b, vals))
    s.blocks.append(h3("Viscosity versus temperature"))
    fig = fig_viscosity(ctx)
    s.blocks.append(fig if fig is not None else note("The fluid has no viscosity-temperature law (a single viscosity was given)."))
    return s


def _drops(ctx: Context, b) -> tuple[float, float | None]:
    drop = ctx.design.supply.pressure - ctx.design.supply.return_pressure
    dp1 = b.pressure_drop_1 if b.pressure_drop_1 is not None else drop
    dp2 = (b.pressure_drop_2 if b.pressure_drop_2 is not None else drop) if b.arrangement == "double" else None
    return dp1, dp2


def fig_bearing_leakage(ctx: Context, name: str, b, vals: dict) -> F.Figure:
    from hydroservo.calcs.bearings import leakage_curves

    mu = vals["viscosity"]
    dp1, dp2 = _drops(ctx, b)
    full = ctx.design.supply.pressure - ctx.design.supply.return_pressure
    family = sorted({*(float(f) * full for f in (0.25, 0.5, 0.75, 1.0)), dp1, *([dp2] if dp2 else [])})
    E = np.linspace(0.0, 0.95, 96)
    q = leakage_curves(E, family, b.diameter, b.clearance, b.taper, b.length, mu)
    Q = ctx.disp("m**3/s")
    fig, ax = F.new()
    ax = ax[0, 0]
    for dp, row in zip(family, q):
        design = dp in (dp1, dp2)
        ax.plot(E, Q(row), lw=2.2 if design else 1.0, label=f"Δp = {fmt(dp, 'Pa', None, ctx.system)}" + (" (design)" if design else ""))
    F.mark(ax, b.eccentricity_ratio, Q(vals["leakage_1"]), label="design point" + (" (land I)" if dp2 else ""))
    pts = [_pt("design land I", eccentricity_ratio=(b.eccentricity_ratio, ""), pressure_drop=(dp1, "Pa"), leakage=(vals["leakage_1"], "m**3/s"))]
    if dp2:
        F.mark(ax, b.eccentricity_ratio, Q(vals["leakage_2"]), label="design point (land II)", mfc="#ff9896")
        pts.append(_pt("design land II", eccentricity_ratio=(b.eccentricity_ratio, ""), pressure_drop=(dp2, "Pa"),
                       leakage=(vals["leakage_2"], "m**3/s")))
    ax.set_xlabel("eccentricity ratio E = e/c [-]")
    ax.set_ylabel(Q.label("leakage of one land"))
    ax.set_xlim(0, 1)
    ax.set_ylim(0, None)
    Q.secondary(ax, "y")
    _legend(ax, fontsize=7)
    ser = [_series(f"dp {dp:.6g} Pa", "eccentricity ratio", "", E, leakage=("m**3/s", row)) for dp, row in zip(family, q)]
    cap = (f"Bearing '{name}': pressure-driven leakage of one conical land versus eccentricity for several pressure "
           f"drops (cf. seed 000 Figs. 3.5-3.7, eq. 3.5): diameter {fmt(b.diameter, 'm', None, ctx.system)}, clearance "
           f"{fmt(b.clearance, 'm', None, ctx.system)}, taper {fmt(b.taper, 'm', None, ctx.system)}, land length "
           f"{fmt(b.length, 'm', None, ctx.system)}, film viscosity {fmt(mu, 'Pa*s', None, ctx.system)}. Total leakage of "
           f"the bearing at the design point {fmt(vals['leakage'], 'm**3/s', None, ctx.system)}.")
    return F.finish(fig, f"fig-bearing-{slug(name)}-leakage", cap, ser, pts)


def fig_bearing_force(ctx: Context, name: str, b, vals: dict) -> F.Figure:
    from hydroservo.calcs.bearings import force_curves, max_force_locus

    Tt, Ll, vd = vals["taper_ratio"], vals["length_ratio"], vals["speed_parameter"]
    E = np.linspace(0.0, 0.99, 100)
    fig, ax = F.new()
    ax = ax[0, 0]
    ser, pts = [], []
    if b.arrangement == "double":
        f = force_curves(E, [0.0], Tt, Ll, "double")[0]
        ax.plot(E, f, label="double bearing (independent of speed)")
        ser.append(_series("double", "eccentricity ratio", "", E, dimensionless_force=("", f)))
        speeds_txt = "The two opposed tapers cancel the speed effect (seed 000 §3.2.3)."
    else:
        vs = sorted({0.0, float(vd), *(float(k) * max(vd, 0.02) for k in (2.0, 4.0, 8.0))})
        fam = force_curves(E, vs, Tt, Ll, "single")
        for vv, f in zip(vs, fam):
            design = vv == vd
            ax.plot(E, f, lw=2.2 if design else 1.0, label=f"V* = {vv:.3g}" + (" (design speed)" if design else ""))
            ser.append(_series(f"V* {vv:.6g}", "eccentricity ratio", "", E, dimensionless_force=("", f)))
        loc = [max_force_locus(vv, Tt, Ll) for vv in np.linspace(0.0, max(vs), 25)]
        le, lf = np.array([p[0] for p in loc]), np.array([p[1] for p in loc])
        ok = le > 0
        ax.plot(le[ok], lf[ok], "k:", lw=1, label="locus of the maxima (dF/dE = 0)")
        ser.append(_series("maximum locus", "eccentricity ratio", "", le, dimensionless_force=("", lf)))
        speeds_txt = "Beyond the maximum of each curve the stiffness is negative and the single bearing unstable."
    F.mark(ax, b.eccentricity_ratio, vals["dimensionless_force"], label="design point")
    pts.append(_pt("design", eccentricity_ratio=(b.eccentricity_ratio, ""), dimensionless_force=(vals["dimensionless_force"], ""),
                   force=(vals["force"], "N"), speed_parameter=(vd, "")))
    ax.set_xlabel("eccentricity ratio E = e/c [-]")
    ax.set_ylabel("dimensionless centering force F [-]")
    ax.set_xlim(0, 1)
    ax.set_ylim(0, None)
    _legend(ax, fontsize=7)
    cap = (f"Bearing '{name}': dimensionless centering force versus eccentricity (cf. seed 000 Figs. 3.8-3.10), taper ratio "
           f"T = {Tt:.3g}, length ratio L = {Ll:.3g}, speed parameter V* = μdV/(c²Δp) = {vd:.3g} at the design speed. "
           f"{speeds_txt} Design force {fmt(vals['force'], 'N', None, ctx.system)}.")
    return F.finish(fig, f"fig-bearing-{slug(name)}-force", cap, ser, pts)


def fig_viscosity(ctx: Context) -> F.Figure | None:
    from hydroservo.fluids import get_fluid, walther_kinematic_viscosity

    d, fl = ctx.design, ctx.derived.fluid
    if fl.walther_a is None:
        return None
    if d.fluid.viscosity_table is not None:
        tt, nn = list(d.fluid.viscosity_table.temperature), list(d.fluid.viscosity_table.kinematic_viscosity)
        src = "design-file table"
    else:
        try:
            tab = get_fluid(d.fluid.name).viscosity_table
            tt, nn = [r[0] for r in tab], [r[1] for r in tab]
            src = f"table of the preset '{get_fluid(d.fluid.name).name}'"
        except HydroservoError:
            tt, nn, src = [], [], ""
    temps = [fl.temperature, *tt, *(b.temperature for b in d.bearings.values() if b.temperature is not None)]
    T = np.linspace(min(temps) - 15.0, max(temps) + 15.0, 200)
    nu = walther_kinematic_viscosity(T, fl.walther_a, fl.walther_b)
    Td, N = ctx.disp("K", "degF"), ctx.disp("m**2/s")
    fig, ax = F.new()
    ax = ax[0, 0]
    ax.semilogy(Td(T), N(nu), label="ASTM D341 (Walther) law")
    if tt:
        ax.semilogy(Td(tt), N(nn), "k^", ms=5, label=src)
    F.mark(ax, Td(fl.temperature), N(fl.kinematic_viscosity), label="design: operating temperature")
    pts = [_pt("operating", temperature=(fl.temperature, "K"), kinematic_viscosity=(fl.kinematic_viscosity, "m**2/s"))]
    for name, b in d.bearings.items():
        if b.temperature is not None:
            nub = float(walther_kinematic_viscosity(b.temperature, fl.walther_a, fl.walther_b))
            ax.semilogy(Td(b.temperature), N(nub), "D", ms=6, mfc="#ff9896", mec="black", label=f"bearing '{name}' film")
            pts.append(_pt(f"bearing {name}", temperature=(b.temperature, "K"), kinematic_viscosity=(nub, "m**2/s")))
    F.plain_log(ax, "y")
    ax.set_xlabel(Td.label("temperature"))
    ax.set_ylabel(N.label("kinematic viscosity"))
    Td.secondary(ax, "x")
    _legend(ax, loc="upper right")
    ser = [_series("Walther law", "temperature", "K", T, kinematic_viscosity=("m**2/s", nu))]
    if tt:
        ser.append(_series("table", "temperature", "K", tt, kinematic_viscosity=("m**2/s", nn)))
    cap = (f"Kinematic viscosity of {d.fluid.name} versus temperature (cf. seed 000 Table 3.2): ASTM D341 law "
           f"A = {fl.walther_a:.4g}, B = {fl.walther_b:.4g}; operating point {fmt(fl.temperature, 'K', 'degF', ctx.system)}, "
           f"{fmt(fl.kinematic_viscosity, 'm**2/s', None, ctx.system)}.")
    return F.finish(fig, "fig-viscosity", cap, ser, pts)


# --- 6. cushions ----------------------------------------------------------------------


def cushions_section(ctx: Context) -> Section:
    from hydroservo.simulation.scenarios import simulate

    s = Section("cushions", "Cushions (seed 000 §4)")
    d = ctx.design
    ctx.results.setdefault("simulation", {}).setdefault("cushion_drop", {})
    any_cushion = False
    for end in ("cap", "rod"):
        cu = getattr(d.cushions, end)
        sec = ctx.sec(f"cushion:{end}")
        if cu is None or sec is None:
            continue
        any_cushion = True
        s.blocks.append(h3(f"{end.capitalize()}-end cushion"))
        s.blocks.append(items_table(ctx, sec))
        for w in sec.warnings:
            s.blocks.append(note(w))
        f = fig_cushion_area(ctx, end, cu, sec)
        if f is not None:
            s.blocks.append(f)
        if not (cu.segments or cu.orifice_table_travel is not None):
            continue
        params = {"end": end, "rate": "20000 Hz"}
        if cu.moving_weight is not None:
            params["load"] = f"{cu.moving_weight / ctx.derived.gravity!r} kg"  # the analysis' mass W/g
        try:
            r = simulate(d, "cushion-drop", params)
        except HydroservoError as exc:
            msg = f"{end}-end cushion-drop simulation failed: {exc}"
            s.blocks.append(note(msg))
            ctx.warnings.append(msg)
            continue
        ctx.results["simulation"]["cushion_drop"][end] = {k: v for k, v in r.metrics.items()}
        s.blocks.append(fig_cushion_drop(ctx, end, cu, r))
        s.blocks.append(_metrics_table(ctx, r.metrics, f"{end}-end cushion drop: simulated metrics (scenario cushion-drop)"))
    if not any_cushion:
        s.blocks.append(note("The design file has no [cushions] sections."))
    return s


def _metrics_table(ctx: Context, metrics: dict, caption: str) -> Raw:
    from hydroservo.simulation.run import METRIC_UNITS

    rows = []
    for k, v in metrics.items():
        unit = METRIC_UNITS.get(k, "")
        rows.append((k.replace("_", " "), "–" if v is None else fmt(v, unit, None, ctx.system)))
    return table(["metric", "value"], rows, caption=caption, numeric=(1,))


def fig_cushion_area(ctx: Context, end: str, cu, sec: SectionResult) -> F.Figure | None:
    from hydroservo.analysis.design_calc import cushion_orifice_area

    grp = "cushion" if end == "cap" else "cushion_rod"
    X = np.linspace(0.0, cu.length, 301)
    actual = cushion_orifice_area(cu, list(X))
    c0, c1 = ctx.v(f"{grp}.area_squared_intercept"), ctx.v(f"{grp}.area_squared_slope")
    if actual is None and c0 is None:
        return None
    L, A = ctx.disp("m"), ctx.disp("m**2")
    fig, ax = F.new()
    ax = ax[0, 0]
    ser, pts = [], []
    cols = {}
    if actual is not None:
        ax.semilogy(L(X), A(np.maximum(actual, 1e-12)), label="actual spear profile (design file)")
        cols["actual_area"] = ("m**2", actual)
    if c0 is not None:
        # the calc's constant-deceleration profile, in the form it reports: A0^2 = c0 - c1 X (seed 000 eq. 4.18)
        theo = np.sqrt(np.maximum(c0 - c1 * X, 0.0))
        ok = theo > 0
        ax.semilogy(L(X[ok]), A(theo[ok]), "--", label="theoretical, constant deceleration (eq. 4.18)")
        cols["theoretical_area"] = ("m**2", theo)
        q = ctx.v(f"{grp}.constant_deceleration_area_at_quarters")
        if q:
            xq = [cu.length * k / 4 for k in range(len(q))]
            ax.semilogy(L(xq), A(q), "k|", ms=10, mew=1.5, label="theoretical at 0, ¼, ½, ¾ travel")
    prof_q = ctx.v(f"{grp}.profile_area_at_quarters")
    if prof_q:
        xq = [cu.length * k / 4 for k in range(len(prof_q))]
        F.mark(ax, L(xq), A(prof_q), label="design: profile at 0, ¼, ½, ¾ travel", marker="D", mfc="#ff7f0e", ms=5)
        pts.append(_pt("design profile at quarters", **{f"area_at_{k}_4": (vq, "m**2") for k, vq in enumerate(prof_q)}))
    entry = ctx.v(f"{grp}.entry_orifice_area")
    if entry is not None:
        F.mark(ax, 0.0, A(entry), label="design: orifice area at the start of cushioning")
        pts.append(_pt("design entry", travel=(0.0, "m"), orifice_area=(entry, "m**2")))
    ser.append(_series(f"{end} cushion", "travel", "m", X, **cols))
    F.plain_log(ax, "y")
    ax.set_xlabel(L.label("travel into the cushion X"))
    ax.set_ylabel(A.label("orifice area"))
    L.secondary(ax, "x")
    _legend(ax, fontsize=7)
    v1 = cu.entry_velocity
    cap = (f"{end.capitalize()}-end cushion: orifice area versus travel, actual spear profile and the theoretical "
           f"constant-deceleration area (cf. seed 000 Fig. 4.5); effective area {fmt(cu.effective_area, 'm**2', None, ctx.system)}, "
           f"travel {fmt(cu.length, 'm', None, ctx.system)}, discharge coefficient {cu.discharge_coefficient:g}"
           + (f", entry velocity {fmt(v1, 'm/s', None, ctx.system)}." if v1 is not None else "."))
    return F.finish(fig, f"fig-cushion-{end}-area", cap, ser, pts)


def fig_cushion_drop(ctx: Context, end: str, cu, r) -> F.Figure:
    from hydroservo.calcs.cushions import velocity_at_travel

    grp = "cushion" if end == "cap" else "cushion_rod"
    t, x, v, acc = r.column("t"), r.column("x"), r.column("v"), r.column("acceleration")
    stroke = ctx.design.cylinder.stroke
    sign = -1.0 if end == "cap" else 1.0
    x_entry = x[0]
    pen = sign * (x - x_entry)
    pc = r.column("p1" if end == "cap" else "p2")
    pl = r.column("p1l" if end == "cap" else "p2l")
    m = r.metrics
    stop = np.nonzero(sign * v <= 0.01 * abs(v[0]))[0]
    t_end = min(t[-1], 1.6 * t[stop[0]]) if stop.size else t[-1]
    sel = t <= t_end
    k = F.thin(int(sel.sum()), 1200)
    T, L, V, Acc, P = ctx.disp("s"), ctx.disp("m"), ctx.disp("m/s"), ctx.disp("m/s**2"), ctx.disp("Pa")
    fig, axs = F.new(2, 2, size=(8.0, 6.0))
    a0, a1, a2, a3 = axs[0, 0], axs[0, 1], axs[1, 0], axs[1, 1]
    ts = t[sel][k]
    a0.plot(T(ts), L(pen[sel][k]), label="simulated")
    a0.axhline(L(cu.length), color="grey", ls=":", label="cushion length")
    a0.set_ylabel(L.label("travel into the cushion"))
    a0.set_xlabel(T.label("time"))
    F.mark(a0, 0.0, 0.0, label="design: entry")
    _legend(a0, fontsize=7)
    v1 = abs(v[0])
    decel = cu.design_deceleration if cu.design_deceleration is not None else ctx.v(f"{grp}.deceleration")
    a1.plot(L(pen[sel][k]), V(sign * v[sel][k]), label="simulated")
    if decel:
        xx = np.linspace(0.0, cu.length, 200)
        a1.plot(L(xx), V(velocity_at_travel(v1, decel, xx)), "--", label="constant deceleration (design)")
    F.mark(a1, 0.0, V(v1), label="design: entry velocity")
    a1.set_xlabel(L.label("travel into the cushion"))
    a1.set_ylabel(V.label("velocity"))
    _legend(a1, fontsize=7)
    a2.plot(T(ts), Acc(-sign * acc[sel][k]), label="simulated")
    if decel:
        a2.axhline(Acc(decel), color="#d62728", ls="--", label="design deceleration")
        F.mark(a2, 0.0, Acc(decel), label="design point")
    a2.set_xlabel(T.label("time"))
    a2.set_ylabel(Acc.label("deceleration"))
    _legend(a2, fontsize=7)
    a3.plot(T(ts), P(pc[sel][k]), label="cushion chamber")
    a3.plot(T(ts), P(pl[sel][k]), label="valve port", lw=1)
    pk = ctx.v(f"{grp}.peak_pressure")
    if pk is not None:
        a3.axhline(P(pk), color="#d62728", ls="--", label="cushion pressure (seed 000 §4.2)")
        F.mark(a3, 0.0, P(pk), label="design point")
    a3.set_xlabel(T.label("time"))
    a3.set_ylabel(P.label("pressure"))
    _legend(a3, fontsize=7)
    ser = [_series("cushion drop", "time", "s", t[sel][k], travel=("m", pen[sel][k]), velocity=("m/s", sign * v[sel][k]),
                   deceleration=("m/s**2", -sign * acc[sel][k]), cushion_pressure=("Pa", pc[sel][k]), port_pressure=("Pa", pl[sel][k]))]
    pts = [_pt("design", entry_velocity=(v1, "m/s"), deceleration=(decel or float("nan"), "m/s**2"),
               cushion_pressure=(pk if pk is not None else float("nan"), "Pa")),
           _pt("simulated", peak_deceleration=(m.get("peak_deceleration", float("nan")), "m/s**2"),
               peak_cushion_pressure=(m.get("peak_cushion_pressure", float("nan")), "Pa"),
               cushioning_time=(m.get("cushioning_time", float("nan")), "s"))]
    mass = r.channel.get("mass") if r.channel is not None else None
    cap = (f"{end.capitalize()}-end cushion drop (simulated, scenario cushion-drop, valve hard over): the piston enters the "
           f"cushion at {fmt(v1, 'm/s', None, ctx.system)}" + (f" with {fmt(mass, 'kg', None, ctx.system)} moving" if mass else "")
           + f"; peak deceleration {fmt(m.get('peak_deceleration'), 'm/s**2', None, ctx.system)}, peak cushion pressure "
           f"{fmt(m.get('peak_cushion_pressure'), 'Pa', None, ctx.system)}, energy balance error "
           f"{m.get('energy_balance_error', float('nan')):.2%}. Stroke {fmt(stroke, 'm', None, ctx.system)}.")
    return F.finish(fig, f"fig-cushion-{end}-drop", cap, ser, pts)


# --- 7. servovalve ----------------------------------------------------------------------


def valve_section(ctx: Context) -> Section:
    s = Section("servovalve", "Servovalve (seed 000 §5)")
    sec = ctx.sec("valve")
    if sec is not None:
        s.blocks.append(items_table(ctx, sec))
    sv = ctx.design.servovalve
    laps = [("P→A", sv.lap.p_a), ("A→T", sv.lap.a_t), ("P→B", sv.lap.p_b), ("B→T", sv.lap.b_t)]
    rows = [(edge, fmt(lap, "m", None, ctx.system), "overlap" if lap > 0 else "underlap" if lap < 0 else "zero lap") for edge, lap in laps]
    s.blocks.append(table(["metering edge", "lap", "kind"], rows, caption="Lap of the metering edges (positive = overlap)",
                          numeric=(1,)))
    s.blocks.append(fig_valve_flow(ctx))
    return s


def fig_valve_flow(ctx: Context) -> F.Figure:
    from hydroservo.calcs.valve import four_way_steady_flow

    d, x, ch = ctx.design, ctx.derived, ctx.channel
    sv, ps, pr = d.servovalve, d.supply.pressure, d.supply.return_pressure
    k, m = ch.get("k_land"), ch.get("port_ratio")
    laps = [ch.get(n) for n in ("lap_pa", "lap_at", "lap_pb", "lap_bt")]
    frac = d.performance.dynamic_pressure_fraction
    loads = sorted({-frac / 2 * ps, 0.0, frac / 2 * ps, frac * ps})
    i = np.linspace(-1.0, 1.0, 241)
    Q = ctx.disp("m**3/s")
    fig, ax = F.new()
    ax = ax[0, 0]
    ser = []
    q_design = None
    for pl in loads:
        q = np.array([four_way_steady_flow(float(xi), pl, ps, pr, x.area_ratio, k, m * k, *laps)[0] for xi in i])
        lab = f"load pressure F/A1 = {fmt(pl, 'Pa', None, ctx.system)}" + (" (design: dynamic share of supply)" if pl == frac * ps else "")
        ax.plot(100 * i, Q(q), lw=2.2 if pl == frac * ps else 1.0, label=lab)
        ser.append(_series(f"load pressure {pl:.6g} Pa", "current fraction of rated", "", i, cap_port_flow=("m**3/s", q)))
        if pl == frac * ps:
            q_design = q[-1]
    lap_band = max(abs(v) for v in laps)
    if lap_band > 0:
        ax.axvspan(-100 * lap_band, 100 * lap_band, color="grey", alpha=0.2, label="lap band")
    F.mark(ax, 100.0, Q(q_design), label="design point: rated current at the design load")
    q_perf = ctx.v("performance.valve_flow")
    if q_perf is not None:
        F.mark(ax, 100.0, Q(q_perf), label="valve flow of the performance estimate (§6.5)", marker="s", mfc="#ff7f0e")
    ax.axhline(0, color="black", lw=0.6)
    ax.axvline(0, color="black", lw=0.6)
    ax.set_xlabel(f"valve current [% of rated, {sv.rated_current * 1e3:.4g} mA]")
    ax.set_ylabel(Q.label("flow into the cap port (= A1 v)"))
    Q.secondary(ax, "y")
    _legend(ax, fontsize=7)
    pts = [_pt("design", current_fraction=(1.0, ""), load_pressure=(frac * ps, "Pa"), cap_port_flow=(q_design, "m**3/s"))]
    if q_perf is not None:
        pts.append(_pt("performance estimate", current_fraction=(1.0, ""), valve_flow=(q_perf, "m**3/s")))
    cap = (f"Servovalve {sv.model}: steady flow versus current for several load pressures (seed 000 §5.1-5.5, the four-way "
           f"valve of hydroservo.calcs.valve on the {x.area_ratio:.3g}:1 cylinder). Port area ratio m = {m:.3g} "
           f"(rod side / cap side), rated {fmt(sv.rated_flow, 'm**3/s', None, ctx.system)} at "
           f"{fmt(sv.rated_pressure_drop, 'Pa', None, ctx.system)}; negative current retracts. "
           + ("Zero-lapped edges." if lap_band == 0 else f"Largest lap {lap_band:.3g} of the spool stroke (shaded)."))
    return F.finish(fig, "fig-valve-flow", cap, ser, pts)


# --- 8. control ---------------------------------------------------------------------------


def control_section(ctx: Context) -> Section:
    from hydroservo.linear import linearize
    from hydroservo.linear.linearize import bandwidths, margins

    s = Section("control", "Control: position loop (seed 000 §6.1-6.4, §6.7)")
    sec = ctx.sec("model")
    if sec is not None:
        s.blocks.append(items_table(ctx, sec))
    lin = ctx.results.setdefault("linear", {})
    try:
        lm = linearize(ctx.design)
        bw = bandwidths(lm)
        mg = margins(ctx.design)
    except HydroservoError as exc:
        msg = f"linear analysis of the position loop failed: {exc}"
        s.blocks.append(note(msg))
        ctx.warnings.append(msg)
        return s
    lin.update(bw)
    bwa = bandwidths(lm, "trajectory", "acceleration")
    lin.update({"acceleration_bandwidth_3db": bwa["bandwidth_3db"], "acceleration_bandwidth_90deg": bwa["bandwidth_90deg"]})
    lin.update({k: mg.get(k) for k in ("gain_margin_db", "phase_margin_deg", "gain_crossover_hz", "phase_crossover_hz")})
    rows = [("position loop alone, position command only (-3 dB)", bw["bandwidth_3db"], "Hz"),
            ("position loop alone, 90-degree frequency", bw["bandwidth_90deg"], "Hz"),
            ("acceleration response, the drive circuit's full command (-3 dB)", bwa["bandwidth_3db"], "Hz"),
            ("acceleration response, 90-degree frequency", bwa["bandwidth_90deg"], "Hz"),
            ("gain margin", mg.get("gain_margin_db"), "dB"), ("phase margin", mg.get("phase_margin_deg"), "deg"),
            ("gain crossover", mg.get("gain_crossover_hz"), "Hz"), ("phase crossover", mg.get("phase_crossover_hz"), "Hz")]
    s.blocks.append(table(["quantity", "value"], [(a, "–" if b is None else f"{b:.4g} {u}") for a, b, u in rows],
                          caption="Bandwidths and stability margins (linearised at mid-stroke)", numeric=(1,)))
    s.blocks.append(fig_bode(ctx, lm, bw))
    f = fig_loop(ctx, mg)
    if f is not None:
        s.blocks.append(f)
    s.blocks.append(fig_step(ctx, lm, bw))
    return s


def fig_bode(ctx: Context, lm, bw: dict) -> F.Figure:
    f = np.logspace(-2, math.log10(200.0), 300)
    hp = lm.frequency_response(f, "command", "position")
    ha = lm.frequency_response(f, "command", "acceleration")
    gp, ga = 20 * np.log10(np.abs(hp)), 20 * np.log10(np.abs(ha))
    php = np.degrees(np.unwrap(np.angle(hp)))
    pha = np.degrees(np.unwrap(np.angle(ha)))
    ht = lm.frequency_response(f, "trajectory", "acceleration")
    gt, pht = 20 * np.log10(np.abs(ht)), np.degrees(np.unwrap(np.angle(ht)))
    fig, axs = F.new(3, 1, size=(7.0, 7.2), sharex=True)
    a0, a1, a2 = axs[0, 0], axs[1, 0], axs[2, 0]
    a0.semilogx(f, gp, label="position / position command")
    a0.semilogx(f, gt, color="#2ca02c", label="acceleration / acceleration command (position, velocity and "
                                              "acceleration demand together)")
    a0.axhline(-3, color="grey", lw=0.6)
    a1.semilogx(f, ga, color="#ff7f0e", label="acceleration / position command")
    a2.semilogx(f, php, label="position / command")
    a2.semilogx(f, pha, color="#ff7f0e", label="acceleration / command")
    a2.semilogx(f, pht, color="#2ca02c", label="acceleration / acceleration command")
    a2.axhline(-90, color="grey", lw=0.6)
    if bw.get("bandwidth_3db"):
        F.mark(a0, bw["bandwidth_3db"], -3.0, label=f"design: -3 dB at {bw['bandwidth_3db']:.3g} Hz")
    if bw.get("bandwidth_90deg"):
        F.mark(a2, bw["bandwidth_90deg"], -90.0 + php[0], label=f"design: -90° at {bw['bandwidth_90deg']:.3g} Hz")
    a0.set_ylabel("gain [dB]")
    a1.set_ylabel("gain [dB re 1 s⁻²]")
    a2.set_ylabel("phase [deg]")
    a2.set_xlabel("frequency [Hz]")
    for a in (a0, a1, a2):
        _legend(a, fontsize=7)
        a.grid(True, which="both", alpha=0.3)
        F.plain_log(a, "x")
    ser = [_series("closed loop", "frequency", "Hz", f, position_gain_db=("dB", gp), position_phase=("deg", php),
                   acceleration_gain_db=("dB re 1/s^2", ga), acceleration_phase=("deg", pha),
                   trajectory_acceleration_gain_db=("dB", gt), trajectory_acceleration_phase=("deg", pht))]
    pts = [_pt("bandwidth", bandwidth_3db=(bw.get("bandwidth_3db") or float("nan"), "Hz"),
               bandwidth_90deg=(bw.get("bandwidth_90deg") or float("nan"), "Hz"))]
    cap = ("Bode diagram of the closed loop, linearised at mid-stroke from the simulator's own right-hand side "
           "(hydroservo.linear): position and acceleration over a position command alone (the position loop's own "
           "bandwidth), and acceleration over the acceleration command when the position, velocity and acceleration "
           "demand of one trajectory arrive together, as the wash-out sends them (seed 000 §6.7, Figs. 6.10-6.11). "
           "Acceleration over position command in dB of (m/s²)/m, the same in both unit systems.")
    return F.finish(fig, "fig-bode", cap, ser, pts)


def fig_loop(ctx: Context, mg: dict) -> F.Figure | None:
    from hydroservo.linear.linearize import loop_transfer

    try:
        sys_l, _ = loop_transfer(ctx.design)
    except HydroservoError:
        return None
    f = np.logspace(-2, math.log10(200.0), 300)
    A, B, C, D = (np.asarray(getattr(sys_l, n)) for n in ("A", "B", "C", "D"))
    n = A.shape[0]
    h = np.array([(C @ np.linalg.solve(2j * math.pi * fk * np.eye(n) - A, B) + D)[0, 0] for fk in f])
    g, ph = 20 * np.log10(np.abs(h)), np.degrees(np.unwrap(np.angle(h)))
    # place the phase so that the -180 degree line is the stability reference
    ph = ph - 360.0 * np.round((ph[0] + 90.0) / 360.0)
    fig, axs = F.new(2, 1, size=(7.0, 5.6), sharex=True)
    a0, a1 = axs[0, 0], axs[1, 0]
    a0.semilogx(f, g, label="loop gain L(jω)")
    a0.axhline(0, color="grey", lw=0.6)
    a1.semilogx(f, ph, label="loop phase")
    a1.axhline(-180, color="grey", lw=0.6)
    pts = []
    if mg.get("gain_crossover_hz"):
        fc = mg["gain_crossover_hz"]
        F.mark(a0, fc, 0.0, label=f"design: gain crossover {fc:.3g} Hz")
        if mg.get("phase_margin_deg") is not None:
            F.mark(a1, fc, -180.0 + mg["phase_margin_deg"], label=f"design: phase margin {mg['phase_margin_deg']:.3g}°")
        pts.append(_pt("gain crossover", frequency=(fc, "Hz"), phase_margin=(mg.get("phase_margin_deg") or float("nan"), "deg")))
    if mg.get("phase_crossover_hz"):
        fp = mg["phase_crossover_hz"]
        if mg.get("gain_margin_db") is not None:
            F.mark(a0, fp, -mg["gain_margin_db"], label=f"design: gain margin {mg['gain_margin_db']:.3g} dB", marker="s", mfc="#ff7f0e")
        F.mark(a1, fp, -180.0, label=f"design: phase crossover {fp:.3g} Hz", marker="s", mfc="#ff7f0e")
        pts.append(_pt("phase crossover", frequency=(fp, "Hz"), gain_margin=(mg.get("gain_margin_db") or float("nan"), "dB")))
    a0.set_ylabel("gain [dB]")
    a1.set_ylabel("phase [deg]")
    a1.set_xlabel("frequency [Hz]")
    for a in (a0, a1):
        _legend(a, fontsize=7)
        a.grid(True, which="both", alpha=0.3)
        F.plain_log(a, "x")
    ser = [_series("loop transfer", "frequency", "Hz", f, gain_db=("dB", g), phase=("deg", ph))]
    cap = ("Open-loop transfer function of the position loop broken at the valve current (plant linearised from the "
           "simulator, drive circuit with its compensator): stability margins.")
    return F.finish(fig, "fig-loop", cap, ser, pts)


def fig_step(ctx: Context, lm, bw: dict) -> F.Figure:
    import control

    from hydroservo.simulation.scenarios import simulate

    d = ctx.design
    fb = bw.get("bandwidth_3db") or 1.0
    dur = float(np.clip(0.05 + 12.0 / (2 * math.pi * fb), 0.2, 10.0))
    r = None
    try:
        r = simulate(d, "step", {"rate": f"{max(200.0, 1000.0 / dur):.0f} Hz"}, duration=dur)
    except HydroservoError as exc:
        msg = f"step-response simulation failed: {exc}"
        ctx.warnings.append(msg)
    t_step = 0.05  # the step scenario's default start
    if r is not None:  # the scenario's own step: command before and after
        cmd = r.column("command")
        x0, amp = float(cmd[0]), float(cmd[-1] - cmd[0])
    else:
        x0, amp = d.cylinder.stroke / 2, 0.05 * d.cylinder.stroke
    tl = np.linspace(0.0, dur - t_step, 600)
    resp = control.step_response(lm.ss("command", "position"), T=tl)
    yl = np.asarray(resp.outputs).ravel()
    X, T = ctx.disp("m"), ctx.disp("s")
    fig, axs = F.new(2, 1, size=(7.0, 5.6), sharex=True)
    a0, a1 = axs[0, 0], axs[1, 0]
    a0.plot(tl + t_step, yl, "--", label="linearised model")
    ser = [_series("linear step", "time", "s", tl + t_step, normalised_position=("", yl))]
    pts = []
    if r is not None:
        t, xx = r.column("t"), r.column("x")
        k = F.thin(len(t), 1500)
        rel = (xx - x0) / amp
        a0.plot(t[k], rel[k], label="simulated (nonlinear channel)")
        a1.plot(T(t[k]), X(xx[k] - x0), label="piston")
        a1.plot(T(t[k]), X(r.column("command")[k] - x0), ":", color="grey", label="command")
        ctx.results.setdefault("simulation", {})["step"] = dict(r.metrics)
        ser.append(_series("simulated step", "time", "s", t[k], position=("m", xx[k]), command=("m", r.column("command")[k])))
        t63 = r.metrics.get("response_time_63")
        if t63 is not None:
            F.mark(a0, t_step + t63, 0.63, label=f"design: 63 % after {t63:.3g} s")
            pts.append(_pt("63 % response", time=(t_step + t63, "s"), response_time_63=(t63, "s")))
    a0.axhline(1.0, color="grey", lw=0.6)
    a0.set_ylabel("position / step size [-]")
    a1.set_ylabel(X.label("position change"))
    a1.set_xlabel(T.label("time"))
    _legend(a0, fontsize=7)
    _legend(a1, fontsize=7)
    cap = (f"Step response of the closed position loop at mid-stroke, step {fmt(amp, 'm', None, ctx.system)} "
           f"(5 % of the stroke): the simulated nonlinear channel (scenario step) and the linearised model.")
    return F.finish(fig, "fig-step", cap, ser, pts)


# --- 9. performance and wash-out -------------------------------------------------------


def performance_section(ctx: Context) -> Section:
    s = Section("performance", "Performance diagram and wash-out (seed 000 §6.5-6.6)")
    sec = ctx.sec("performance")
    if sec is not None:
        s.blocks.append(items_table(ctx, sec))
        s.blocks.append(fig_performance(ctx))
    ws = ctx.sec("washout")
    if ws is not None:
        s.blocks.append(h3("Cue generation and wash-out"))
        s.blocks.append(items_table(ctx, ws))
        s.blocks.extend(washout_figures(ctx))
    else:
        s.blocks.append(note("No wash-out or cue acceleration in [performance]: the wash-out charts are omitted."))
    return s


def fig_performance(ctx: Context) -> F.Figure:
    from hydroservo.calcs.performance import performance_diagram

    v = ctx.v
    ym, vm, am, f0 = v("performance.max_displacement"), v("performance.max_velocity"), v("performance.max_acceleration"), v("performance.bandwidth")
    f1, f2 = v("performance.velocity_corner_frequency"), v("performance.acceleration_corner_frequency")
    f = np.logspace(math.log10(min(f1, f2, f0) / 20), math.log10(max(f1, f2, f0) * 3), 300)
    pd = performance_diagram(f, ym, vm, am, f0)
    Y, V, A = ctx.disp("m"), ctx.disp("m/s"), ctx.disp("m/s**2")
    fig, axs = F.new(3, 1, size=(7.0, 7.6), sharex=True)
    a0, a1, a2 = axs[0, 0], axs[1, 0], axs[2, 0]
    inside = pd.within_bandwidth
    for ax, arr, D, lab in ((a0, pd.displacement, Y, "displacement amplitude"), (a1, pd.velocity, V, "peak velocity"),
                            (a2, pd.acceleration, A, "peak acceleration")):
        ax.loglog(f[inside], D(arr[inside]), label="envelope within the bandwidth")
        ax.loglog(f[~inside], D(arr[~inside]), ":", color="#1f77b4", label="beyond the bandwidth")
        for fc, ls, name in ((f1, "--", "f1 velocity corner"), (f2, "-.", "f2 acceleration corner"), (f0, ":", "f0 bandwidth")):
            ax.axvline(fc, color="grey", ls=ls, lw=0.8, label=name if ax is a0 else None)
        ax.set_ylabel(D.label(lab))
        ax.grid(True, which="both", alpha=0.3)
        F.plain_log(ax, "both")
    F.mark(a1, f1, V(vm), label="design: maximum velocity")
    F.mark(a2, f2, A(am), label="design: maximum acceleration")
    req = ctx.design.requirements
    if req.velocity:
        a1.axhline(V(req.velocity), color="#d62728", ls="--", lw=0.8, label="required velocity")
    if req.acceleration:
        a2.axhline(A(req.acceleration), color="#d62728", ls="--", lw=0.8, label="required acceleration")
    a2.set_xlabel("frequency [Hz]")
    for a in (a0, a1, a2):
        _legend(a, fontsize=6.5)
    ser = [_series("performance", "frequency", "Hz", f, displacement=("m", pd.displacement), velocity=("m/s", pd.velocity),
                   acceleration=("m/s**2", pd.acceleration))]
    pts = [_pt("design", max_displacement=(ym, "m"), max_velocity=(vm, "m/s"), max_acceleration=(am, "m/s**2"),
               velocity_corner=(f1, "Hz"), acceleration_corner=(f2, "Hz"), bandwidth=(f0, "Hz"))]
    cap = (f"Performance diagram (cf. seed 000 Fig. 6.4): the largest sinusoid the actuator follows, limited by the stroke "
           f"(±{fmt(ym, 'm', None, ctx.system)}), the velocity ({fmt(vm, 'm/s', None, ctx.system)}) and the acceleration "
           f"({fmt(am, 'm/s**2', None, ctx.system)}); corners f1 = {f1:.3g} Hz, f2 = {f2:.3g} Hz, bandwidth f0 = {f0:.3g} Hz.")
    return F.finish(fig, "fig-performance", cap, ser, pts)


def washout_figures(ctx: Context) -> list[F.Figure]:
    from hydroservo.calcs import registry
    from hydroservo.calcs.washout import cue_duration_velocity_limited, washout_max_velocity

    d, v = ctx.design, ctx.v
    pf, c = d.performance, d.cylinder
    aw, a_cue = pf.washout_acceleration, pf.cue_acceleration
    travel = pf.washout_travel or d.cylinder.stroke / 2 - max(c.cushion_length_cap, c.cushion_length_rod)
    v_lim = pf.velocity_limit
    spec = registry.get("washout_limits")
    aws = _family(float(aw), (0.2, 0.5))
    Y, V, A, T = ctx.disp("m"), ctx.disp("m/s"), ctx.disp("m/s**2"), ctx.disp("s")
    out = []

    # Fig. 6.5: largest velocity a constant wash-out can stop within the travel
    ys = np.linspace(0.0, 1.2 * travel, 200)
    fig, ax = F.new()
    ax = ax[0, 0]
    ser = []
    for a in aws:
        vv = np.array([washout_max_velocity(a, y) for y in ys])
        ax.plot(Y(ys), V(vv), lw=2.2 if a == aw else 1.0, label=f"a_w = {fmt(a, 'm/s**2', None, ctx.system)}" + (" (design)" if a == aw else ""))
        ser.append(_series(f"a_w {a:.6g}", "travel", "m", ys, max_velocity=("m/s", vv)))
    F.mark(ax, Y(travel), V(v("washout.max_velocity")), label="design point")
    ax.set_xlabel(Y.label("travel to the end y"))
    ax.set_ylabel(V.label("largest velocity stopped by wash-out"))
    Y.secondary(ax, "x")
    V.secondary(ax, "y")
    _legend(ax)
    out.append(F.finish(fig, "fig-washout-velocity", "Largest velocity a constant wash-out deceleration brings to rest within "
                        "the travel, v = √(2 a_w y) (cf. seed 000 Fig. 6.5, eq. 6.30).",
                        ser, [_pt("design", travel=(travel, "m"), max_velocity=(v("washout.max_velocity"), "m/s"))]))

    # Fig. 6.6: cue duration until the actuator reaches a velocity
    acc = np.linspace(0.05 * a_cue, 2.0 * a_cue, 200)
    vels = _family(float(v_lim), (0.3, 0.6, 0.9)) if v_lim and math.isfinite(v_lim) else [0.3, 0.6, 0.9]
    fig, ax = F.new()
    ax = ax[0, 0]
    ser = []
    for vv in vels:
        tt = np.array([cue_duration_velocity_limited(a, vv) for a in acc])
        ax.plot(A(acc), T(tt), lw=2.2 if vv == v_lim else 1.0, label=f"v = {fmt(vv, 'm/s', None, ctx.system)}" + (" (limit)" if vv == v_lim else ""))
        ser.append(_series(f"v {vv:.6g}", "cue acceleration", "m/s**2", acc, duration=("s", tt)))
    v_ref = v_lim if v_lim and math.isfinite(v_lim) else vels[-1]
    t_ref = cue_duration_velocity_limited(a_cue, v_ref)
    F.mark(ax, A(a_cue), T(t_ref), label="design cue")
    ax.set_ylim(0, T(min(3.0, 4 * t_ref)))
    ax.set_xlabel(A.label("step acceleration cue a"))
    ax.set_ylabel(T.label("duration to reach the velocity"))
    A.secondary(ax, "x")
    _legend(ax)
    out.append(F.finish(fig, "fig-washout-duration-velocity", "Duration of a step acceleration cue until the actuator reaches "
                        "a given velocity, t = v/a (cf. seed 000 Fig. 6.6, eq. 6.31).",
                        ser, [_pt("design", cue_acceleration=(a_cue, "m/s**2"), duration=(t_ref, "s"))]))

    # Figs. 6.7 and 6.8: cue duration and travel during the cue (the registered calc on each cue)
    res = {a: [spec.run_si(washout_acceleration=a, travel=travel, cue_acceleration=float(ac),
                           velocity_limit=v_lim if v_lim is not None else math.inf) for ac in acc] for a in aws}
    fig7, ax7 = F.new()
    fig8, ax8 = F.new()
    ax7, ax8 = ax7[0, 0], ax8[0, 0]
    ser7, ser8 = [], []
    for a in aws:
        td = np.array([r["washout.cue_duration_travel_limited"] for r in res[a]])
        tc = np.array([r["washout.cue_duration"] for r in res[a]])
        yc = np.array([r["washout.cue_travel"] for r in res[a]])
        lab = f"a_w = {fmt(a, 'm/s**2', None, ctx.system)}" + (" (design)" if a == aw else "")
        lw = 2.2 if a == aw else 1.0
        line, = ax7.plot(A(acc), T(td), ":", lw=lw)
        ax7.plot(A(acc), T(tc), color=line.get_color(), lw=lw, label=lab)
        ax8.plot(A(acc), Y(yc), lw=lw, label=lab)
        ser7.append(_series(f"a_w {a:.6g}", "cue acceleration", "m/s**2", acc, travel_limited=("s", td), duration=("s", tc)))
        ser8.append(_series(f"a_w {a:.6g}", "cue acceleration", "m/s**2", acc, cue_travel=("m", yc)))
    F.mark(ax7, A(a_cue), T(v("washout.cue_duration")), label="design cue")
    F.mark(ax8, A(a_cue), Y(v("washout.cue_travel")), label="design cue")
    ax7.set_xlabel(A.label("step acceleration cue a"))
    ax7.set_ylabel(T.label("longest cue duration"))
    ax8.set_xlabel(A.label("step acceleration cue a"))
    ax8.set_ylabel(Y.label("travel during the cue"))
    A.secondary(ax7, "x")
    A.secondary(ax8, "x")
    Y.secondary(ax8, "y")
    ax7.set_ylim(0, None)
    ax8.set_ylim(0, None)
    _legend(ax7)
    _legend(ax8)
    vtxt = f", velocity limit {fmt(v_lim, 'm/s', None, ctx.system)}" if v_lim else ""
    out.append(F.finish(fig7, "fig-washout-cue-duration",
                        f"Longest step acceleration cue from mid-stroke (cf. seed 000 Fig. 6.7, eq. 6.32): dotted travel-limited "
                        f"(the wash-out still stops within {fmt(travel, 'm', None, ctx.system)}), solid with the velocity limit{vtxt}. "
                        f"Design cue {fmt(a_cue, 'm/s**2', None, ctx.system)}: {v('washout.cue_duration'):.3g} s.",
                        ser7, [_pt("design", cue_acceleration=(a_cue, "m/s**2"), cue_duration=(v("washout.cue_duration"), "s"))]))
    out.append(F.finish(fig8, "fig-washout-cue-travel",
                        f"Travel during the longest cue, a t²/2 (cf. seed 000 Fig. 6.8); design cue: "
                        f"{fmt(v('washout.cue_travel'), 'm', None, ctx.system)}.",
                        ser8, [_pt("design", cue_acceleration=(a_cue, "m/s**2"), cue_travel=(v("washout.cue_travel"), "m"))]))
    return out


# --- 10. validation ---------------------------------------------------------------------


_SEED_RE = re.compile(r"\bseeds?\s*0*(\d{1,3})\b", re.IGNORECASE)


def design_seeds(design: Design) -> list[str]:
    """Seed numbers ('000', '002') the design's ``source`` (or title) names."""
    text = f"{design.source} {design.title}"
    return sorted({m.group(1).zfill(3) for m in _SEED_RE.finditer(text)})


def validation_section(ctx: Context) -> Section:
    from hydroservo.validation.cases import run_cases, summary

    s = Section("validation", "Validation against the seed documents")
    results = run_cases(None)
    seeds = design_seeds(ctx.design)
    mine = [r for r in results if any(r.seed.startswith(sd) for sd in seeds)] if seeds else []
    shown = mine or results
    if mine:
        s.blocks.append(note(f"The design file names seed {', '.join(seeds)}: its published numbers, each next to ours. "
                             "'expected' is the correct value of the seed's formula (it differs from the printed number "
                             "where the seed rounded or slipped, and for a measured case the hardware's record); 'ours' is "
                             "hydroservo's calculation on the seed's inputs, or its simulation of the seed's test rig; "
                             "'this design' is the same quantity from this design file's analysis, where it has one."))
    else:
        s.blocks.append(note("This design is not one of the seed designs: the table checks the calculations against "
                             "every bundled seed case (the seed's inputs, not this design's)."))
    rows, classes = [], []
    for r in shown:
        if not r.checks:
            rows.append((r.id, r.section or "–", "–", "–", "–", "–", "–", "–", "–", badge(None if r.status == "unavailable" else False)))
            classes.append(None if r.status == "unavailable" else "failed")
            continue
        for c in r.checks:
            err = f"{c.rel_error:.2%}" if c.rel_error is not None else (f"{c.abs_error:.3g}" if c.abs_error is not None else "")
            here = ctx.q.get(c.quantity)
            this = fmt(here.value, here.unit, here.us, ctx.system) if here is not None and mine else "–"
            rows.append((r.id, r.section or "–", Raw(f"<code>{esc(c.quantity)}</code>"),
                         fmt(c.seed_value, c.unit, None, ctx.system) if c.seed_value is not None else "–",
                         fmt(c.expected, c.unit, None, ctx.system), fmt(c.got, c.unit, None, ctx.system), err, c.tolerance,
                         this, badge(c.passed)))
            classes.append(None if c.passed else "failed")
    sm = summary(shown)
    s.blocks.append(table(["case", "seed section", "quantity", "seed printed", "expected", "ours", "error", "tolerance",
                           "this design", "result"], rows, caption=f"Seed cases: {sm['pass']} pass, {sm['fail']} fail, "
                           f"{sm['unavailable']} unavailable", row_classes=classes, numeric=(3, 4, 5, 6, 8)))
    ctx.results["validation"] = {"seeds": seeds, "summary": sm, "cases": [r.id for r in shown]}
    if sm["fail"]:
        ctx.warnings.append(f"{sm['fail']} seed validation case(s) fail")
    return s


# --- remaining analysis sections -------------------------------------------------------


def other_section(ctx: Context) -> Section | None:
    left = [sec for sec in ctx.analysis.sections if sec.key not in ctx.used_sections]
    if not left:
        return None
    s = Section("other", "Other results")
    for sec in left:
        s.blocks.append(items_table(ctx, sec))
    return s
