"""Misalignment stack-up (seed 000 §3.3): worst case, 3 sigma, allowable; the OCR
correction of the component list; the Monte Carlo study against the closed forms."""

from __future__ import annotations

import json
import math
import tomllib
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from hydroservo.analysis import analyse
from hydroservo.calcs import get, run
from hydroservo.calcs.misalignment import root_sum_square, stack_sigma, worst_case_angle
from hydroservo.design import load_design, parse_design
from hydroservo.errors import DesignFileError, InputError

ROOT = Path(__file__).resolve().parents[1]
S500 = ROOT / "examples" / "cae-series500.toml"
STUDY = ROOT / "examples" / "studies" / "series500-misalignment.toml"
STUDY_U = ROOT / "examples" / "studies" / "series500-misalignment-uniform.toml"
ARCMIN = math.pi / 180 / 60

# seed 000 §3.3 as OCR'd, in the seed's order (arc-minutes)
AS_PRINTED = [0.027, 0.074, 0.027, 0.27, 0.40, 0.26, 0.27, 0.76, 0.49]
SEED_WORST, SEED_3SIGMA, SEED_ALLOWABLE = 3.08, 1.30, 1.76


def _stack(tol_arcmin, **kw):
    return run("misalignment_stackup", {"tolerances": [f"{t} arcmin" for t in tol_arcmin],
                                        "allowable": f"{SEED_ALLOWABLE} arcmin", **kw})


def test_as_printed_list_does_not_add_up_to_the_seed_totals():
    r = _stack(AS_PRINTED)
    # closed forms by hand: 0.027+0.074+0.027+0.27+0.40+0.26+0.27+0.76+0.49 and the RSS of the same
    assert r["misalignment.worst_case"] / ARCMIN == pytest.approx(2.578, abs=1e-12)
    assert r["misalignment.three_sigma"] / ARCMIN == pytest.approx(math.sqrt(1.198034), rel=1e-12)
    assert abs(r["misalignment.worst_case"] / ARCMIN - SEED_WORST) > 0.5  # the 0.502' gap documented


def test_corrected_list_reproduces_the_seed_worst_case_three_sigma_and_allowable():
    d = load_design(S500)
    names = list(d.misalignment.components)
    tol = [d.misalignment.components[n] / ARCMIN for n in names]
    diff = [i for i, (a, b) in enumerate(zip(tol, AS_PRINTED)) if abs(a - b) > 1e-9]
    assert [names[i] for i in diff] == ["cylinder_end_squareness"] and tol[diff[0]] == pytest.approx(0.76)
    q = analyse(d).quantities
    worst = q["misalignment.worst_case"].value / ARCMIN
    three = q["misalignment.three_sigma"].value / ARCMIN
    assert worst == pytest.approx(SEED_WORST, abs=0.005)  # 3.078 prints as 3.08
    assert three == pytest.approx(SEED_3SIGMA, abs=0.01)  # 1.307: the seed writes 1.30
    assert q["misalignment.allowable"].value / ARCMIN == pytest.approx(SEED_ALLOWABLE)
    # the seed's conclusion: the worst case exceeds the allowable, the 3-sigma value does not
    assert q["misalignment.worst_case_ratio"].value > 1 > q["misalignment.three_sigma_ratio"].value
    assert not any("misalignment" in w for w in analyse(d).warnings)
    shares = [q[f"misalignment.share.{n}"].value for n in names]
    assert sum(shares) == pytest.approx(1.0)


def test_only_a_digit_error_on_a_quarter_minute_line_fits_both_totals():
    """Single OCR digit slips (tenths digit of one value changed) that reproduce the seed's
    3.08' (rounded) and 1.30/1.31' (truncated or rounded): all move a ~0.25' line by +0.5';
    the closest to 1.30' is the cylinder end squareness (index 5).  A missing line cannot fit both."""
    fits = []
    for i, v in enumerate(AS_PRINTED):
        for d in range(-9, 10):
            nv = round(v + d / 10, 3)
            if d == 0 or nv < 0:
                continue
            vals = AS_PRINTED[:i] + [nv] + AS_PRINTED[i + 1:]
            if round(worst_case_angle(vals), 2) == SEED_WORST and 1.30 <= root_sum_square(vals) < 1.315:
                fits.append((abs(root_sum_square(vals) - 1.30), i, nv))
    assert {(i, nv) for _, i, nv in fits} == {(3, 0.77), (5, 0.76), (6, 0.77)}
    assert min(fits)[1:] == (5, 0.76)
    missing_for_sum = SEED_WORST - sum(AS_PRINTED)
    assert root_sum_square(AS_PRINTED + [missing_for_sum]) == pytest.approx(math.sqrt(1.198034 + 0.502**2), rel=1e-9)  # not 1.30


def test_distribution_conventions_closed_form():
    tol = [1.0, 2.0, 2.0]  # RSS 3
    assert stack_sigma(tol, "normal") == pytest.approx(1.0)
    assert stack_sigma(tol, "uniform") == pytest.approx(3 / math.sqrt(3))
    r = run("misalignment_stackup", {"tolerances": ["1 deg", "2 deg", "2 deg"], "allowable": "4 deg",
                                     "distribution": "uniform", "errors": ["0.5 deg", "-1 deg", "2 deg"]})
    deg = math.pi / 180
    assert r["misalignment.worst_case"] == pytest.approx(5 * deg)
    assert r["misalignment.three_sigma"] == pytest.approx(3 * math.sqrt(3) * deg)
    assert r["misalignment.assembly_error"] == pytest.approx(1.5 * deg)
    assert r["misalignment.assembly_ratio"] == pytest.approx(1.5 / 4)
    assert r["misalignment.worst_case_margin"] == pytest.approx(-1 * deg)


@pytest.mark.parametrize("inputs, field", [
    ({"tolerances": ["-0.1 arcmin"], "allowable": "1 arcmin"}, "tolerances[0]"),
    ({"tolerances": ["0.1 arcmin"], "allowable": "0 arcmin"}, "allowable"),
    ({"tolerances": ["0.1 arcmin"], "allowable": "1 arcmin", "errors": ["0 arcmin", "0 arcmin"]}, "errors"),
    ({"tolerances": ["0.1 mm"], "allowable": "1 arcmin"}, "tolerances[0]"),
    ({"tolerances": ["0.1 arcmin"], "allowable": "1 arcmin", "distribution": "beta"}, "distribution"),
])
def test_bad_inputs_name_the_field(inputs, field):
    with pytest.raises(InputError) as e:
        run("misalignment_stackup", inputs)
    assert e.value.field == field


def test_design_section_errors_must_name_components():
    with open(S500, "rb") as f:
        raw = tomllib.load(f)
    raw["misalignment"]["errors"] = {"cylinder_straightnes": "0.1 arcmin"}
    with pytest.raises(DesignFileError) as e:
        parse_design(raw, "bad.toml")
    assert any(p.startswith("misalignment.errors = {...} names 'cylinder_straightnes'") and "did you mean 'cylinder_straightness'" in p
               for p in e.value.problems), e.value.problems
    raw["misalignment"]["errors"] = {}
    raw["misalignment"]["components"]["cylinder_straightness"] = "0.4 in"
    with pytest.raises(DesignFileError) as e:
        parse_design(raw, "bad.toml")
    assert any("misalignment.components.cylinder_straightness" in p and "0.4 in" in p for p in e.value.problems)


@pytest.mark.parametrize("path", [STUDY, STUDY_U], ids=lambda p: p.name)
def test_study_tolerances_are_the_design_components(path):
    from hydroservo.studies import load_study

    s = load_study(path)
    comp = load_design(S500).misalignment.components
    assert {p.field.rsplit(".", 1)[1]: p.tolerance for p in s.parameters} == pytest.approx(comp, rel=1e-12)
    assert all(p.nominal == 0.0 for p in s.parameters)


def _monte_carlo(path, n):
    """The study's own draws (its sampling code), summed through the calc."""
    from hydroservo.studies import load_study

    s = load_study(path)
    s.samples = n
    pts = s.points()
    d = load_design(S500).misalignment
    names = list(d.components)
    spec = get("misalignment_stackup")
    tol = [d.components[k] for k in names]
    errs = np.array([[p[f"misalignment.errors.{k}"] for k in names] for p in pts])
    S = np.array([spec.run_si(tolerances=tol, allowable=d.allowable, errors=list(e))["misalignment.assembly_error"]
                  for e in errs[:500]])
    assert S == pytest.approx(errs[:500].sum(axis=1), rel=1e-12, abs=1e-18)  # the calc sums the draws
    return errs.sum(axis=1), tol


def test_monte_carlo_sigma_and_quantile_match_rss_for_normal_components():
    n = 20000
    S, tol = _monte_carlo(STUDY, n)
    sigma = root_sum_square(tol) / 3
    se_sigma = 1 / math.sqrt(2 * (n - 1))  # relative standard error of a sample standard deviation
    assert S.std(ddof=1) / sigma == pytest.approx(1.0, abs=4 * se_sigma)
    assert abs(S.mean()) < 4 * sigma / math.sqrt(n)
    # 99.73 % quantile of |S| is 3 sigma; its standard error sqrt(p(1-p)/n) / (2 phi(3) / sigma)
    se_q = math.sqrt(0.0027 * 0.9973 / n) / (2 * math.exp(-4.5) / math.sqrt(2 * math.pi) / sigma)
    assert np.quantile(np.abs(S), 0.9973) == pytest.approx(3 * sigma, abs=4 * se_q)
    assert 3 * sigma / ARCMIN == pytest.approx(SEED_3SIGMA, abs=0.01)


def test_monte_carlo_uniform_components():
    n = 20000
    S, tol = _monte_carlo(STUDY_U, n)
    sigma = root_sum_square(tol) / math.sqrt(3)
    assert S.std(ddof=1) / sigma == pytest.approx(1.0, abs=4 / math.sqrt(2 * (n - 1)) * 1.1)
    assert np.abs(S).max() <= worst_case_angle(tol)  # bounded by the worst case
    q = np.quantile(np.abs(S), 0.9973)
    assert SEED_ALLOWABLE * ARCMIN < q < 3 * sigma  # lighter tails than a normal, still above the allowable


def test_study_cli_runs_the_example(tmp_path):
    from hydroservo.cli.main import app
    from hydroservo.studies import read_table

    text = STUDY.read_text().replace("samples = 4000", "samples = 40").replace('design = "../cae-series500.toml"',
                                                                            f'design = "{S500.as_posix()}"')
    p = tmp_path / "mis.toml"
    p.write_text(text)
    out = tmp_path / "mis.parquet"
    r = CliRunner().invoke(app, ["study", "run", str(p), "-o", str(out), "--workers", "1", "--json"])
    assert r.exit_code == 0, r.output
    assert json.loads(r.output[r.output.index("{"):])["ok"] == 40
    rows = read_table(out).to_pylist()
    assert len(rows) == 40 and all(x["status"] == "ok" for x in rows)
    for x in rows:
        s = sum(v for k, v in x.items() if k.startswith("misalignment.errors."))
        assert x["misalignment.assembly_error"] == pytest.approx(s, rel=1e-9, abs=1e-15)
        assert x["misalignment.worst_case"] / ARCMIN == pytest.approx(3.078)
