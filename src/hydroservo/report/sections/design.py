"""Design data: every value of the design file, in both unit systems, and the fluid."""

from __future__ import annotations

from hydroservo.report.html import Raw, esc, table
from hydroservo.report.sections.base import Context, Section, fmt, items_table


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
