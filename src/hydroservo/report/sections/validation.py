"""Validation against the seed documents: the bundled seed cases, those of the seed the
design file names first."""

from __future__ import annotations

import re

from hydroservo.design.schema import Design
from hydroservo.report.html import Raw, badge, esc, table
from hydroservo.report.sections.base import Context, Section, fmt, note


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
