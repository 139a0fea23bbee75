"""Cushions (seed 000 §4): orifice area versus travel and the simulated cushion drop of each end."""

from __future__ import annotations

import numpy as np

from hydroservo.analysis.result import SectionResult
from hydroservo.errors import HydroservoError
from hydroservo.report import figures as F
from hydroservo.report.html import Raw, table
from hydroservo.report.sections.base import Context, Section, _legend, _pt, _series, fmt, h3, items_table, note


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
            r = simulate(d, "cushion-drop", params, derived=ctx.derived)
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
