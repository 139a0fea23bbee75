"""Other results: the analysis sections no other section of the report has shown."""

from __future__ import annotations

from hydroservo.report.sections.base import Context, Section, items_table


def other_section(ctx: Context) -> Section | None:
    left = [sec for sec in ctx.analysis.sections if sec.key not in ctx.used_sections]
    if not left:
        return None
    s = Section("other", "Other results")
    for sec in left:
        s.blocks.append(items_table(ctx, sec))
    return s
