"""`hydroservo calc`: the whole analysis of each example, in both unit systems, and its JSON."""

import json
import math
import subprocess
import sys

import pytest

from hydroservo.analysis import analyse
from hydroservo.design import load_design

from conftest import EXAMPLES, actuator_examples

CLI = [sys.executable, "-m", "hydroservo.cli.main"]
SERIES500 = EXAMPLES / "cae-series500.toml"


@pytest.fixture(scope="module")
def s500():
    return analyse(load_design(SERIES500))


def test_series500_reproduces_seed_sections(s500):
    q = {k: v.value for k, v in s500.quantities.items()}
    lbf, inch, psi = 4.4482216152605, 0.0254, 6894.757293168
    # same calcs as the seed cases, fed from the design file instead of the case inputs
    assert q["tie_rods.preload_total"] == pytest.approx(23808 * lbf, rel=5e-3)
    assert q["tie_rods.separation_pressure"] == pytest.approx(2684 * psi, rel=1e-2)
    assert q["cylinder.hoop_stress"] == pytest.approx(8125 * psi, rel=2e-3)
    assert q["rod.critical_load"] == pytest.approx(105624 * lbf, rel=2e-3)
    assert q["rod.method"] == "euler"
    assert q["thread.fallout_tension_load"] == pytest.approx(7065 * lbf, rel=2e-3)
    assert q["oil_column.stiffness_mid_stroke"] == pytest.approx(82673 * lbf / inch, rel=2e-3)
    assert q["bearing.force"] == pytest.approx(2641 * lbf, rel=0.012)
    assert q["cushion.peak_pressure"] == pytest.approx(1046 * psi, rel=5e-3)
    assert q["valve.port_area_ratio"] == pytest.approx(0.49, rel=5e-3)
    assert q["washout.cue_duration"] == pytest.approx(0.100, rel=1e-3)


def test_series500_max_velocity_from_its_valve_under_the_seeds_assumptions():
    """Seed 000 §6.5: Q = 60 gpm, v = 231 / 9.62 = 24.0 in/s, from the Pegasus 1282's 84 gpm at the 34 %
    of 1,500 psi the load leaves (no return pressure, no leakage, no friction, a constant supply).
    The design file's valve under those assumptions gives the seed's number; with the 100 psi return
    (§4.2) alone, the matched-edge closed form of §5.5; with the leakage, friction and the pumps'
    droop as well, less again."""
    import tomllib

    from hydroservo.calcs.valve import velocity_with_rated_flow
    from hydroservo.design.loader import parse_design

    with open(SERIES500, "rb") as f:
        raw = tomllib.load(f)
    raw["supply"]["return_pressure"] = "0 psi"
    raw["supply"].pop("accumulator_gas_volume")
    raw["servovalve"]["null_leakage"] = "0 gpm"
    raw["load"]["coulomb_friction"] = "0 lbf"
    raw.pop("bearings", None)
    seed = analyse(parse_design(raw))
    inch, gpm = 0.0254, 3.785411784e-3 / 60
    assert seed.value("performance.max_velocity") == pytest.approx(24.0 * inch, rel=3e-3)
    assert seed.value("performance.valve_flow") == pytest.approx(60 * gpm, rel=3e-3)
    raw["supply"]["return_pressure"] = "100 psi"
    d = parse_design(raw)
    a1 = math.pi / 4 * d.cylinder.bore**2
    a2 = a1 - math.pi / 4 * d.cylinder.rod_diameter**2
    sv, ps = d.servovalve, d.supply.pressure
    closed = velocity_with_rated_flow(sv.rated_flow, a1, ps, 0.66 * ps, sv.rated_pressure_drop, d.supply.return_pressure,
                                      a1 / a2, sv.port_area_ratio, sv.rated_flow_convention)
    assert analyse(d).value("performance.max_velocity") == pytest.approx(closed, rel=1e-9)
    design = analyse(load_design(SERIES500)).value("performance.max_velocity")
    assert 0.9 * closed < design < closed


def test_series500_minimum_natural_frequency_location(s500):
    # closed form with line volume V_l on the rod side: A1 x / (A2 (L - x) + V_l) = (A1/A2)^1.5
    q = s500.quantities
    a1, a2, L, vl = math.pi / 4 * 3.5**2, math.pi / 4 * (3.5**2 - 2.5**2), 52.0, 50.0
    r = (a1 / a2) ** 1.5
    x = r * (a2 * L + vl) / (a1 + r * a2)
    assert q["oil_column.min_stiffness_position"].value == pytest.approx(x * 0.0254, rel=1e-6)


def test_requirements_are_checked(s500):
    names = {r.name: r for r in s500.requirements}
    # the seed's tie-rod data give a Soderberg factor of 3.84 < 4 (docs/physics/structure.md)
    assert not names["min_safety_factor:tie_rods.safety_factor_soderberg"].passed
    # §6.5's velocity with the 100 psi return, the leakage and the pumps' droop: 21.7 in/s against
    # the 24 in/s of §2.1, and the warning says what the valve would need
    vel = names["velocity"]
    assert not vel.passed and vel.value == pytest.approx(s500.value("performance.max_velocity"))
    assert any("requirements.velocity" in w and "needs about" in w for w in s500.warnings)
    assert any("Soderberg" in w for w in s500.warnings)


@pytest.mark.parametrize("example", actuator_examples(), ids=lambda p: p.name)
def test_every_example_json(example):
    r = subprocess.run(CLI + ["calc", str(example), "--json"], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    data = json.loads(r.stdout)
    qs = data["quantities"]
    assert len(qs) > 100
    for name, entry in qs.items():
        assert "." in name and set(entry) == {"value", "unit"}
        vals = entry["value"] if isinstance(entry["value"], list) else [entry["value"]]
        for v in vals:
            assert isinstance(v, str) or math.isfinite(v), name


@pytest.mark.parametrize("units, expect, reject", [("si", "MPa", "psi"), ("us", "psi", "MPa"), ("both", "psi", None)])
def test_unit_systems(units, expect, reject):
    r = subprocess.run(CLI + ["calc", str(SERIES500), "--units", units], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert expect in r.stdout
    if reject:
        assert f" {reject}" not in r.stdout
    if units == "both":
        assert "1,500.0 psi [10.342 MPa]" in r.stdout or "[10.342 MPa]" in r.stdout


def test_check_flag_exit_code():
    r = subprocess.run(CLI + ["calc", str(SERIES500), "--check", "--json"], capture_output=True, text=True)
    assert r.returncode == 1  # the seed's own tie rods miss the 4:1 fatigue factor
    assert any(not x["passed"] for x in json.loads(r.stdout)["requirements"])


def _variant(tmp_path, old: str, new: str):
    text = SERIES500.read_text()
    assert old in text
    p = tmp_path / "variant.toml"
    p.write_text(text.replace(old, new, 1))
    return p


def test_calc_error_names_the_design_key_in_the_users_units(tmp_path):
    """A calculation's complaint about a design names the key typed in the file and shows
    the value, and the limit it broke, in US customary with SI in brackets: a 150 in rod
    between pins 146 in apart (seed 000 §2.1 table, pivot_length_max)."""
    p = _variant(tmp_path, 'rod_length = "73 in"', 'rod_length = "150 in"')
    r = subprocess.run(CLI + ["calc", str(p)], capture_output=True, text=True)
    msg = " ".join(r.stderr.split())
    assert r.returncode == 2 and "Traceback" not in r.stderr
    assert "cylinder.rod_length = 150.00 in [3,810.0 mm]" in msg
    assert "146.00 in [3,708.4 mm]" in msg  # 146 in = 3.7084 m, not rounded to 3.708 m


def test_calc_overflow_names_the_design_key(tmp_path):
    """An overflow inside a calculation points at the design field of extreme magnitude,
    not at the calculation's whole input dictionary."""
    p = _variant(tmp_path, "count = 4 ", "count = 100000000000000000000000000000 ")
    r = subprocess.run(CLI + ["calc", str(p)], capture_output=True, text=True)
    msg = " ".join(r.stderr.split())
    assert r.returncode == 2 and "Traceback" not in r.stderr
    assert "tie_rods.count = 100000000000000000000000000000" in msg
    assert "{" not in msg  # no dictionary dump


def test_si_numbers_in_a_message_shown_in_both_systems():
    from hydroservo.analysis.calc_errors import si_text_in_units

    assert si_text_in_units("below 3.7084 m and 1000 N, 3 must") == "below 146.00 in [3,708.4 mm] and 224.81 lbf [1,000.0 N], 3 must"


def test_rod_end_cushion_designed_for_the_hard_over_drive(s500):
    """Only the drive carries the load up into the rod-end cushion of a vertical jack: its design
    case is the servovalve hard over under full supply (seed 000 §4.0), push = p_s A1 - p_r A2 - W.
    Constant deceleration a then needs, from eqs. 4.16-4.18, the entry area
    A0 = A_e v1 / (C sqrt(2 dp / rho)) with dp A_e = (W/g) a + push."""
    d = load_design(SERIES500)
    q = s500.quantities
    assert not any("rod-end cushion: the push" in w for w in s500.warnings)
    cu = d.cushions.rod
    ps, pr = d.supply.pressure, d.supply.return_pressure
    a1 = math.pi / 4 * d.cylinder.bore**2
    a2 = a1 - math.pi / 4 * d.cylinder.rod_diameter**2
    w = cu.moving_weight if cu.moving_weight is not None else d.load.weight
    g = d.performance.gravity
    push = ps * a1 - pr * a2 - w
    a = q["cushion_rod.deceleration"].value
    rho = 0.0316 * 4.4482216152605 / 0.0254**3 / g  # the design's oil, seed 000 §4.2: 0.0316 lbf/in^3
    dp = (w / g * a + push) / cu.effective_area
    a0 = cu.effective_area * cu.entry_velocity / (cu.discharge_coefficient * math.sqrt(2 * dp / rho))
    # 2e-4: the design's oil density at its temperature against the seed's 0.0316 lbf/in^3
    assert q["cushion_rod.entry_orifice_area"].value == pytest.approx(a0, rel=1e-3)
