"""Identification of a platform from its modes and leg loads (hydroservo.platform.identify), and the
seed's mode table (seed 000 §2.3.1, eq. 2.17 and eq. 2.26)."""

from __future__ import annotations

import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from hydroservo.calcs.stiffness import areas_from_spring_factor, oil_column_stiffness, spring_factor
from hydroservo.platform import identify as ID
from hydroservo.platform.dynamics import PlatformModel
from hydroservo.platform.geometry import load_platform
from hydroservo.platform.modes import SEED_MODES, SEED_SPRING_FACTOR_RATIO, heave_for_leg_position, stiffness_modes

ROOT = Path(__file__).resolve().parents[1]
PLATFORM = ROOT / "examples" / "cae-series500-platform.toml"
SEED_DATA = ROOT / "examples" / "data" / "series500-modes.toml"
CLI = [sys.executable, "-m", "hydroservo.cli.main"]
INCH = 0.0254
LBF = 4.4482216152605
PSI = 6894.757293168


@pytest.fixture(scope="module")
def platform():
    return load_platform(PLATFORM)


@pytest.fixture(scope="module")
def seed_fit(platform):
    return ID.identify(platform, ID.load_mode_data(SEED_DATA))


# --- eq. 2.17 and the seed's table ---------------------------------------------------------------

def test_spring_factor_of_the_series500_areas_and_the_seeds_own_values():
    a1 = math.pi / 4 * 3.5**2          # in^2, bore 3.5 in (§2.1)
    a2 = a1 - math.pi / 4 * 2.5**2     # rod 2.5 in
    f = spring_factor([30.0, 15.0, 45.0, 26.0], a1, a2, 52.0)
    # closed form A1/S + A2/(52 - S) by hand: 9.6211/30 + 4.7124/22 = 0.53490
    assert f[0] == pytest.approx(9.62113 / 30 + 4.71239 / 22, rel=1e-5)
    # §2.3.5's 82,670 lb/in at neutral (S = 26 in) is beta = 150,000 psi times this factor
    assert 150_000 * f[3] == pytest.approx(82_670, rel=2e-3)
    # the same relation in SI agrees with the blocked-port stiffness used by the modes
    k_si = oil_column_stiffness(26 * INCH, 150_000 * PSI, a1 * INCH**2, a2 * INCH**2, 52 * INCH)
    assert k_si / (LBF / INCH) == pytest.approx(150_000 * f[3], rel=1e-6)
    # the seed's 0.43 / 0.68 / 0.68 belong to areas of about 8.7 and 3.4 in^2, not to the Series 500's
    A1, A2 = areas_from_spring_factor([30, 15, 45], [0.43, 0.68, 0.68], 52.0)
    assert A1 == pytest.approx(8.74, abs=0.05) and A2 == pytest.approx(3.38, abs=0.05)
    assert spring_factor(30.0, A1, A2, 52.0) == pytest.approx(0.448, abs=0.005)


def test_seeds_second_row_is_its_first_with_the_stiffness_raised():
    """Five legible modes of the 'S = 45 or 15 in' row are the S = 30 in row times sqrt(0.68/0.43)
    within 1.5 %, which is why the unreadable '14.%' is read as 18.1 / 1.2575."""
    r = math.sqrt(SEED_SPRING_FACTOR_RATIO)
    for f30, f2 in zip(SEED_MODES["S=30in"], SEED_MODES["S=15/45in"]):
        assert f2 / f30 == pytest.approx(r, rel=0.015)


def test_seed_table_exceeds_the_rayleigh_bound_of_its_own_loads(platform):
    """The lowest surge-pitch mode cannot exceed pure surge, sqrt(Kxx / m), so f_low / f_heave <=
    sqrt(Kxx / Kzz) = sqrt(3 (1 - nz^2) / (6 nz^2)) for six equal legs, whatever the mass, inertia or
    bulk modulus.  With the leg inclination of the §2.3.4 loads the bound is below the seed's 4.5 / 8.27."""
    w = 18_000.0
    nz_neutral = w / (6 * 3720.0)                       # §2.3.4: 18,000 / (6 cos theta) = 3,720 lb
    span = 119.0 * math.sqrt(1 - nz_neutral**2)         # constant in pure heave
    length30 = 119.0 + 4.0                              # S = 30 in is 4 in above mid-stroke
    nz = math.sqrt(length30**2 - span**2) / length30
    bound = math.sqrt(3 * (1 - nz**2) / (6 * nz**2))
    seed_ratio = 4.5 / 8.27
    assert bound == pytest.approx(0.490, abs=0.005)
    assert seed_ratio > bound * 1.10
    # the identified platform honours the bound; its misfit sits on those three modes
    cand = ID.Candidate.start(platform)
    m = cand.modes(30 * INCH)
    assert m["surge_pitch"][0] / m["heave"][0] <= bound * 1.001


# --- the forward model against the compiled platform ----------------------------------------------

def test_forward_model_agrees_with_the_compiled_eq_2_26(platform):
    """The identification's block eigenproblem against platform.modes.stiffness_modes (the compiled
    body equations, with the geometric stiffness of the leg forces) on the same platform."""
    cand = ID.Candidate.start(platform)
    ours = cand.modes(30 * INCH)
    model = PlatformModel.from_platform(platform)
    q = np.array([0.0, 0.0, heave_for_leg_position(model, 30 * INCH), 0, 0, 0])
    compiled, _ = stiffness_modes(model, q)
    got = sorted(m.frequency for m in compiled)
    want = sorted(float(f) for v in ours.values() for f in v)
    assert np.allclose(got, want, rtol=3e-3)
    # leg loads: the statics the seed quotes (§2.3.4)
    assert cand.leg_load(119 * INCH) / LBF == pytest.approx(3720, rel=2e-3)
    assert cand.leg_load(146 * INCH) / LBF == pytest.approx(3424, rel=2e-3)
    assert cand.leg_load(92 * INCH) / LBF == pytest.approx(4659, rel=2e-3)


def test_recovers_a_known_platform_from_its_own_modes(platform):
    """Closed loop: modes at three leg positions and the loads of a known platform, fitted from a start
    30 % off, give back the platform within a fraction of a percent."""
    truth = ID.Candidate.start(platform).with_values({
        "bulk_modulus": 120_000 * PSI, "inertia_x": 12_000.0, "inertia_y": 16_000.0, "inertia_z": 20_000.0,
        "cg_height": 0.6, "top_radius": 1.9})
    modes = []
    for s in (15.0, 30.0, 45.0):
        m = truth.modes(s * INCH)
        # SI floats straight in (model_construct): the data a measurement would give, without the unit strings
        modes.append(ID.ModeSet.model_construct(leg_position=s * INCH, surge_pitch=list(m["surge_pitch"]),
                                                heave=list(m["heave"]), sway_roll=list(m["sway_roll"]),
                                                yaw=list(m["yaw"]), uncertainty=0.001))
    loads = [ID.LegLoad.model_construct(leg_length=L * INCH, load=truth.leg_load(L * INCH), uncertainty=0.001)
             for L in (92, 119, 146)]
    data = ID.ModeData.model_construct(modes=modes, leg_loads=loads)
    fit = ("bulk_modulus", "cg_height", "inertia_x", "inertia_y", "inertia_z", "top_radius")
    ident = ID.identify(platform, data, fit)
    assert ident.chi2 < 1e-2          # the priors pull by a few thousandths of a sigma
    for p in ident.fitted:
        assert p.value == pytest.approx(truth.values[p.name], rel=5e-3, abs=1e-3), p.name
        assert p.determined_by == "data", p.name


def test_seed_fit_and_the_written_platform(seed_fit, platform, tmp_path):
    ident = seed_fit
    res = {(d.label, round(d.at / INCH)): d.residual for d in ident.data if d.kind == "mode"}
    # the fit splits the Rayleigh-bound conflict: heave high, the two low modes low, the rest close
    assert res[("heave", 30)] > 0.03
    assert res[("surge_pitch", 30)] < 0 and res[("sway_roll", 30)] < 0
    for d in ident.data:
        if d.kind == "load":
            assert abs(d.residual) < 0.02
    beta = {p.name: p for p in ident.fitted}["bulk_modulus"]
    assert beta.determined_by == "data"
    assert 50_000 * PSI < beta.value < 110_000 * PSI     # far below the 150,000 psi the seed assumes elsewhere
    out = tmp_path / "identified.toml"
    from hydroservo.design.toml_file import read_toml

    ID.write_identified_platform(ident, read_toml(PLATFORM), PLATFORM, out)
    p2 = load_platform(out)
    assert p2.bulk_modulus == pytest.approx(beta.value, rel=1e-5)
    model = PlatformModel.from_platform(p2)
    q = np.array([0.0, 0.0, heave_for_leg_position(model, 30 * INCH), 0, 0, 0])
    compiled = sorted(m.frequency for m in stiffness_modes(model, q)[0])
    fitted = sorted(d.model for d in ident.data if d.kind == "mode")
    assert np.allclose(compiled, fitted, rtol=3e-3)
    # the shipped example is this fit
    shipped = load_platform(ROOT / "examples" / "cae-series500-identified-platform.toml")
    assert shipped.bulk_modulus == pytest.approx(beta.value, rel=1e-4)
    assert np.allclose(np.diag(shipped.payload_inertia), np.diag(p2.payload_inertia), rtol=1e-4)


# --- the command line --------------------------------------------------------------------------------

def test_cli_identify_writes_a_platform_and_refuses_bad_input(tmp_path):
    out = tmp_path / "p.toml"
    r = subprocess.run(CLI + ["platform", "identify", str(PLATFORM), "--data", str(SEED_DATA), "-o", str(out), "--json",
                              "--fit", "bulk_modulus,inertia_z"], capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    res = json.loads(r.stdout)
    assert [p["name"] for p in res["parameters"]] == ["bulk_modulus", "inertia_z"]
    assert out.is_file() and "bulk_modulus" in out.read_text()
    bad = subprocess.run(CLI + ["platform", "identify", str(PLATFORM), "--data", str(SEED_DATA), "--fit", "inertia_q"],
                         capture_output=True, text=True, timeout=300)
    assert bad.returncode == 2 and "inertia_q" in bad.stderr and "Traceback" not in bad.stderr
    data = tmp_path / "bad.toml"
    data.write_text('[[modes]]\nleg_position = "30 in"\nheave = ["8 kg"]\n')
    bad2 = subprocess.run(CLI + ["platform", "identify", str(PLATFORM), "--data", str(data)],
                          capture_output=True, text=True, timeout=300)
    assert bad2.returncode == 2 and "heave" in bad2.stderr and "Traceback" not in bad2.stderr
