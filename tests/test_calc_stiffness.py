"""Oil-column stiffness and natural frequency (seed 000 §2.3.3-2.3.4, seed 001
Ulrich 1971) against the seed cases, closed forms and numerical optimisation."""

import math

import numpy as np
import pytest
from scipy.optimize import minimize_scalar

from hydroservo.calcs import run
from hydroservo.calcs.stiffness import (
    blocked_port_frequency,
    min_stiffness_position,
    oil_column_stiffness,
    optimum_pipe_area,
    total_load_mass,
)
from hydroservo.errors import InputError

from conftest import assert_case_passes, seed_cases_for

MY_CALCS = {"oil_column", "pipe_oil_mass", "ulrich_natural_frequency"}
IN = 0.0254
LBF = 4.4482216152605
PSI = LBF / IN**2
G = 9.80665


def test_all_my_cases_are_present():
    assert {c["id"] for c in seed_cases_for(*MY_CALCS)} == {"s500.oil_column", "ulrich.pipe_oil_mass"}


@pytest.mark.parametrize("case", seed_cases_for(*MY_CALCS), ids=lambda c: c["id"])
def test_seed_case(case):
    assert_case_passes(case)


S500 = {
    "bulk_modulus": "150000 psi", "cap_area": "9.62 in^2", "rod_end_area": "4.71 in^2", "stroke": "52 in",
    "rod_end_line_volume": "50 in^3", "cap_end_line_volume": "0 in^3",
    "jack_weight_neutral": "3720 lbf", "jack_weight_extended": "3424 lbf", "jack_weight_retracted": "4659 lbf",
}


def test_seed_blocked_port_value_comes_from_lumping_both_chambers():
    # The seed's eq. 2.30 puts (A1 + A2) = 14.33 in^2 over ONE volume (A1 + A2) 26 + 50 in^3:
    # f = 14.33/(2 pi) sqrt(150000*386 / (3720 (14.33*26 + 50))) = 13.84 Hz (seed's print).
    seed = 14.33 / (2 * math.pi) * math.sqrt(150000 * 386 / (3720 * (14.33 * 26 + 50)))
    assert seed == pytest.approx(13.84, abs=0.005)
    # The two columns in parallel: k = beta (A1^2/V1 + A2^2/V2), V1 = 9.62*26, V2 = 4.71*26 + 50
    k = 150000 * (9.62**2 / (9.62 * 26) + 4.71**2 / (4.71 * 26 + 50))  # lbf/in
    f = math.sqrt(k * 386 / 3720) / (2 * math.pi)
    r = run("oil_column", dict(S500, gravity="386 in/s^2"))
    assert r["resonance.blocked_port_neutral"] == pytest.approx(f, rel=1e-9)
    assert r["oil_column.stiffness_neutral"] == pytest.approx(k * LBF / IN, rel=1e-9)


def test_symmetric_cylinder_mid_stroke_closed_form():
    beta, a, ls = 1.4e9, 2e-3, 0.4
    # k = beta (A^2/(A L/2) + A^2/(A L/2)) = 4 beta A^2 / (A L)
    assert oil_column_stiffness(ls / 2, beta, a, a, ls) == pytest.approx(4 * beta * a**2 / (a * ls), rel=1e-12)


def test_equal_areas_minimum_at_mid_stroke():
    assert min_stiffness_position(3e-3, 3e-3, 0.5) == pytest.approx(0.25, rel=1e-12)
    # equal line volumes keep the symmetry
    assert min_stiffness_position(3e-3, 3e-3, 0.5, 1e-4, 1e-4) == pytest.approx(0.25, rel=1e-12)


@pytest.mark.parametrize("v1l,v2l", [(0.0, 0.0), (0.0, 50 * IN**3), (30 * IN**3, 10 * IN**3)])
def test_series500_minimum_matches_numerical_minimum(v1l, v2l):
    a1, a2, ls, beta = 9.62 * IN**2, 4.71 * IN**2, 52 * IN, 150000 * PSI
    x_star = min_stiffness_position(a1, a2, ls, v1l, v2l)
    res = minimize_scalar(lambda x: oil_column_stiffness(x, beta, a1, a2, ls, v1l, v2l),
                          bounds=(1e-4 * ls, ls * (1 - 1e-4)), method="bounded", options={"xatol": 1e-10})
    assert x_star == pytest.approx(res.x, rel=1e-5)


def test_series500_minimum_near_30_inches():
    a1, a2, ls = 9.62, 4.71, 52.0
    x = min_stiffness_position(a1 * IN**2, a2 * IN**2, ls * IN) / IN
    assert x == pytest.approx(ls / (1 + math.sqrt(a2 / a1)), rel=1e-12)
    assert 30.0 < x < 31.0
    r = run("oil_column", S500)
    assert r["oil_column.min_stiffness_position_lines_neglected"] == pytest.approx(x * IN, rel=1e-12)
    # the 50 in^3 rod line softens the rod side and moves the minimum towards extension
    assert r["oil_column.min_stiffness_position"] > r["oil_column.min_stiffness_position_lines_neglected"]
    assert min(r["oil_column.stiffness_curve"]) >= r["oil_column.min_stiffness"] * (1 - 1e-12)
    assert min(r["resonance.blocked_port_curve"]) >= r["resonance.blocked_port_minimum"] * (1 - 1e-12)


def test_stiffness_curve_resolves_its_minimum_and_its_steep_end():
    # seed 000 §2.3.4, written out: no cap-end line volume, 50 in^3 on the rod side
    beta, a1, a2, ls, v2 = 150000 * PSI, 9.62 * IN**2, 4.71 * IN**2, 52 * IN, 50 * IN**3

    def k(x):
        return beta * (a1 / x + a2**2 / (v2 + a2 * (ls - x)))

    res = minimize_scalar(k, bounds=(0.1 * ls, 0.99 * ls), method="bounded", options={"xatol": 1e-12})
    k_min = k(res.x)
    r = run("oil_column", S500)
    xs, ks = np.array(r["oil_column.position_curve"]), np.array(r["oil_column.stiffness_curve"])
    assert len(xs) == 241 and xs[0] == pytest.approx(1e-3 * ls) and xs[-1] == pytest.approx(ls)
    assert ks == pytest.approx(k(xs), rel=1e-12)
    # a line through the positions reads the least stiffness at its position to 1e-5 ...
    assert np.interp(res.x, xs, ks) == pytest.approx(k_min, rel=1e-5)
    # ... and stays within 0.1 % of k below 6.3 k_min (the report's axis), where k climbs as 1/x
    fine = np.linspace(xs[0], xs[-1], 100001)
    shown = k(fine) <= 6.3 * k_min

    def line_error(xs, ks):
        return np.max(np.abs(np.interp(fine[shown], xs, ks) / k(fine[shown]) - 1))

    assert line_error(xs, ks) < 1e-3
    coarse = run("oil_column", dict(S500, curve_points=27))  # (A h / V)^2 / 4 with h = L/26: a visible kink
    xc, kc = np.array(coarse["oil_column.position_curve"]), np.array(coarse["oil_column.stiffness_curve"])
    assert line_error(xc, kc) > 0.05


def test_single_chamber_hand_calc_metric():
    # 60 mm bore, 1.5 GPa, 0.3 m column, 500 kg: f = A/(2pi) sqrt(beta/(m V))
    a = math.pi * 0.06**2 / 4
    r = run("oil_column", {"bulk_modulus": "1.5 GPa", "cap_area": f"{a} m^2", "rod_end_area": f"{a / 2} m^2",
                           "stroke": "0.6 m", "jack_weight_neutral": f"{500 * G} N"})
    v = a * 0.3
    assert r["resonance.neutral_cap_pressurized"] == pytest.approx(a / (2 * math.pi) * math.sqrt(1.5e9 / (500 * v)), rel=1e-12)
    # omitted extended/retracted weights default to the neutral weight
    assert r["resonance.extended_cap_pressurized"] == pytest.approx(
        a / (2 * math.pi) * math.sqrt(1.5e9 / (500 * a * 0.6)), rel=1e-12)


def test_blocked_port_frequency_vectorised():
    x = np.linspace(0.05, 0.95, 7)
    f = blocked_port_frequency(x, 1.5e9, 2e-3, 1e-3, 1.0, 100.0)
    assert f.shape == x.shape
    assert f[3] == pytest.approx(math.sqrt(1.5e9 * (2e-3 / 0.5 + 1e-3 / 0.5) / 100) / (2 * math.pi), rel=1e-12)


def test_oil_column_input_errors():
    with pytest.raises(InputError):
        run("oil_column", dict(S500, neutral_position="60 in"))
    with pytest.raises(InputError):
        run("oil_column", dict(S500, cap_area="0 in^2"))


# --- Ulrich 1971 -------------------------------------------------------------


def test_pipe_oil_mass_with_length_and_load():
    ar, ap = math.pi * (3 * IN) ** 2 / 4, math.pi * (0.5 * IN) ** 2 / 4
    r = run("pipe_oil_mass", {"ram_diameter": "3 in", "pipe_diameter": "0.5 in", "pipe_length": "2 m",
                              "density": "870 kg/m^3", "load_mass": "100 kg"})
    assert r["ulrich.pipe_oil_mass"] == pytest.approx(870 * 2 * ap, rel=1e-12)
    assert r["ulrich.pipe_oil_effective_mass"] == pytest.approx(870 * 2 * ap * 36**2, rel=1e-12)
    assert r["ulrich.total_mass"] == pytest.approx(100 + 2 * 870 * 2 * ar**2 / ap, rel=1e-12)


BASE = {"ram_area": "5 in^2", "stroke": "10 in", "bulk_modulus": "200000 psi", "load_mass": "300 kg"}


def test_ulrich_reduces_to_classical_eq12():
    r = run("ulrich_natural_frequency", dict(BASE, dead_length="1 in"))
    a, beta, ls, ld, m = 5 * IN**2, 200000 * PSI, 5 * IN, 1 * IN, 300.0
    w = math.sqrt(2 * a * beta / ((ls + ld) * m))
    assert r["ulrich.natural_frequency"] == pytest.approx(w / (2 * math.pi), rel=1e-12)
    assert r["ulrich.natural_frequency_classical"] == pytest.approx(w / (2 * math.pi), rel=1e-12)
    assert r["ulrich.effective_bulk_modulus"] == pytest.approx(beta, rel=1e-12)
    assert r["ulrich.volume_coefficient"] == pytest.approx(1 + 1 / 5, rel=1e-12)
    # the same as a symmetric cylinder at mid-stroke in the seed-000 model
    r0 = run("oil_column", {"bulk_modulus": "200000 psi", "cap_area": "5 in^2", "rod_end_area": "5 in^2",
                            "stroke": "10 in", "cap_end_line_volume": "5 in^3", "rod_end_line_volume": "5 in^3",
                            "jack_weight_neutral": f"{300 * G} N"})
    assert r0["resonance.blocked_port_neutral"] == pytest.approx(w / (2 * math.pi), rel=1e-12)


def test_ulrich_structural_compliance_in_series():
    a, beta, m = 5 * IN**2, 200000 * PSI, 300.0
    c_h = 2 * a * beta / (5 * IN + 0.4 * IN)
    c_m = 0.5 * c_h
    r = run("ulrich_natural_frequency", dict(BASE, constructive_length="0.4 in", structural_stiffness=f"{c_m} N/m"))
    c_tot = 1 / (1 / c_h + 1 / c_m)
    assert r["ulrich.hydraulic_stiffness"] == pytest.approx(c_h, rel=1e-12)
    assert r["ulrich.total_stiffness"] == pytest.approx(c_tot, rel=1e-12)
    assert r["ulrich.effective_bulk_modulus"] == pytest.approx(beta / 3, rel=1e-12)
    assert r["ulrich.natural_angular_frequency"] == pytest.approx(math.sqrt(c_tot / m), rel=1e-12)


def test_optimum_pipe_area_minimises_mass_times_length():
    ar, rho, ls, lc, m, lp = 5 * IN**2, 870.0, 5 * IN, 0.3 * IN, 300.0, 1.5

    def product(ap):
        return total_load_mass(m, rho, lp, ar, ap) * (ls + lc + ap * lp / ar)

    res = minimize_scalar(product, bounds=(1e-7, ar), method="bounded", options={"xatol": 1e-12})
    ap = optimum_pipe_area(ar, rho, ls, m, lc)
    assert ap == pytest.approx(res.x, rel=1e-4)
    # eq. 28: A_p/A_r = sqrt(oil mass of the full stroke (+ l_c) / load mass)
    assert ap / ar == pytest.approx(math.sqrt(rho * ar * 2 * (ls + lc) / m), rel=1e-12)


def test_optimum_pipe_area_maximises_frequency_with_structure_and_dead_volume():
    inputs = dict(BASE, constructive_length="0.3 in", dead_length="0.5 in", structural_stiffness="2e8 N/m",
                  pipe_length="1.5 m", density="870 kg/m^3")

    def neg_f(ap):
        return -run("ulrich_natural_frequency", dict(inputs, pipe_area=f"{ap} m^2"))["ulrich.natural_frequency"]

    res = minimize_scalar(neg_f, bounds=(1e-6, 3e-3), method="bounded", options={"xatol": 1e-11})
    r = run("ulrich_natural_frequency", dict(inputs, pipe_area="1e-4 m^2"))
    assert r["ulrich.optimum_pipe_area"] == pytest.approx(res.x, rel=1e-3)
    assert r["ulrich.natural_frequency_optimum_pipe"] == pytest.approx(-res.fun, rel=1e-9)
    assert r["ulrich.natural_frequency_optimum_pipe"] > r["ulrich.natural_frequency"]
    # pipe oil mass and seal compliance pull the frequency below the classical estimate
    assert r["ulrich.natural_frequency"] < r["ulrich.natural_frequency_classical"]


def test_ulrich_input_errors():
    with pytest.raises(InputError):
        run("ulrich_natural_frequency", dict(BASE, pipe_length="1 m"))
    with pytest.raises(InputError):
        run("ulrich_natural_frequency", dict(BASE, stroke="0 in"))
