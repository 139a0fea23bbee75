"""Summary: the requirements (failures first), the warnings and the key results."""

from __future__ import annotations

from hydroservo.analysis.calc_errors import si_text_in_units
from hydroservo.report.html import Raw, badge, esc, join, table, tag
from hydroservo.report.sections.base import Context, Section, fmt, h3, note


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
