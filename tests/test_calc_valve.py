"""Servovalve relations against seed 000 §5 and independent results.

Independent checks: the four-edge steady solver (bisection on the chamber flow
balance) against closed forms written out in each test — zero-lap linear flow,
overlap dead band, underlap null leakage as two orifices in series, Merritt's
null coefficients — the asymmetric reversal pressures, a metric sizing example
worked by hand, and the Moog rating of seed 000 Table 5.1.
"""

import math

import numpy as np
import pytest

from hydroservo.calcs import run
from hydroservo.calcs import valve as v
from hydroservo.errors import InputError

from conftest import assert_case_passes, seed_cases_for

PSI = 6894.757293168361
BAR = 1e5
LPM = 1e-3 / 60
GPM = 3.785411784e-3 / 60

# A generic valve: Cd 0.611, slot width w = 5 mm per mm of stroke... (area gradient 5 mm), oil 870 kg/m^3
CD, W, RHO = 0.611, 5e-3, 870.0
K = CD * W * math.sqrt(2 / RHO)  # land flow coefficient: q = K * opening * sqrt(dp)
PS, PT = 210 * BAR, 0.0


@pytest.mark.parametrize("case", seed_cases_for("asymmetric_valve", "valve_sizing"), ids=lambda c: c["id"])
def test_seed_cases(case):
    assert_case_passes(case)


def test_seed_asymmetric_intermediate_numbers():
    # seed 000 §5.5: a3 = 1/2.04 = 0.49, net area 0.707 (symmetric) and 0.44 (asymmetric), 0.44/0.707 = 0.62
    r = run("asymmetric_valve", {"piston_area_ratio": 2.04})
    assert r["valve.net_area_coefficient_symmetric"] == pytest.approx(0.707, abs=5e-4)
    assert r["valve.net_area_coefficient"] == pytest.approx(0.44, abs=5e-3)
    assert r["valve.rated_flow_fraction"] == pytest.approx(0.44 / 0.707, rel=0.01)
    # closed form m sqrt(2/(1+m^2))
    m = 1 / 2.04
    assert r["valve.rated_flow_fraction"] == pytest.approx(m * math.sqrt(2 / (1 + m * m)), rel=1e-12)


def test_moog_rating_of_table_5_1():
    # Table 5.1: the "100 GPM" Moog 79-074 matched to 2.04:1 is rated 63 gpm +- 10 % at 1000 psid.
    r = run("asymmetric_valve", {"piston_area_ratio": 2.04})
    assert 100 * r["valve.rated_flow_fraction"] == pytest.approx(63, rel=0.10)


def _steady(x, load=0.0, r=1.0, k_cap=K, k_rod=K, laps=(0.0, 0.0, 0.0, 0.0), ps=PS, pt=PT):
    return v.four_way_steady_flow(x, load, ps, pt, r, k_cap, k_rod, *laps)


def test_zero_lap_flow_is_linear_in_spool_position():
    # Zero lap, symmetric actuator, no load: two edges open, each drops ps/2:
    # Q = Cd (w x) sqrt(2 (ps/2) / rho) = Cd w x sqrt(ps / rho).
    xs = np.linspace(-0.5e-3, 0.5e-3, 11)
    q = np.array([_steady(x)[0] for x in xs])
    assert np.allclose(q, CD * W * xs * math.sqrt(PS / RHO), rtol=1e-9, atol=1e-15)
    # the same from the rated-flow law: rating at 1000 psi total with x_max = 0.5 mm
    q_r = CD * W * 0.5e-3 * math.sqrt(1000 * PSI / RHO)
    assert np.allclose(v.rated_valve_flow(xs / 0.5e-3, PS, q_r, 1000 * PSI), q, rtol=1e-9, atol=1e-15)
    assert np.allclose(v.no_load_flow(xs, 0.0, K, PS), q, rtol=1e-9, atol=1e-15)


def test_zero_lap_flow_under_load():
    # With a load pressure p_L, each open edge drops (ps - p_L)/2 for x > 0.
    pl = 0.4 * PS
    q, p1, p2, qs = _steady(0.3e-3, load=pl)
    assert q == pytest.approx(CD * W * 0.3e-3 * math.sqrt((PS - pl) / RHO), rel=1e-9)
    assert p1 - p2 == pytest.approx(pl, rel=1e-9)
    assert p1 == pytest.approx((PS + pl) / 2, rel=1e-9)
    assert qs == pytest.approx(q, rel=1e-9)  # no leakage


def test_overlap_dead_band_and_shifted_flow():
    o = 0.05e-3
    laps = (o, o, o, o)
    for x in np.linspace(-o, o, 7):
        assert _steady(x, laps=laps)[0] == 0.0
        assert v.no_load_flow(x, o, K, PS) == 0.0
    for x in (0.08e-3, 0.3e-3, -0.2e-3):
        for pl in (0.0, 0.3 * PS):
            shifted = _steady(x - math.copysign(o, x), load=pl)[0]
            assert _steady(x, load=pl, laps=laps)[0] == pytest.approx(shifted, rel=1e-9)
    r = run("valve_null", {"rated_flow": "40 L/min", "rated_pressure_drop": "70 bar", "spool_stroke": "0.5 mm",
                           "lap": "0.05 mm", "supply_pressure": "210 bar"})
    assert r["valve.null_flow_gain"] == 0.0
    assert r["valve.dead_band"] == pytest.approx(0.1e-3)
    assert r["valve.dead_band_fraction"] == pytest.approx(0.2)


def test_underlap_null_leakage_is_two_open_orifices_in_series():
    u = 0.02e-3
    laps = (-u, -u, -u, -u)
    q, p1, p2, qs = _steady(0.0, laps=laps)
    # each path P->A->T: two orifices of area w U in series, equal areas so each drops ps/2:
    # q_path = Cd (w U) sqrt(2 (ps/2) / rho); two paths.
    q_path = CD * W * u * math.sqrt(2 * (PS / 2) / RHO)
    assert q == pytest.approx(0.0, abs=1e-15)
    assert p1 == pytest.approx(PS / 2, rel=1e-9) and p2 == pytest.approx(PS / 2, rel=1e-9)
    assert qs == pytest.approx(2 * q_path, rel=1e-9)
    assert v.null_leakage(u, K, PS) == pytest.approx(2 * q_path, rel=1e-12)
    # the series-orifice helper: 1/c^2 = 1/c1^2 + 1/c2^2
    c = v.series_orifice_coefficient(K * u, K * u)
    assert 2 * c * math.sqrt(PS) == pytest.approx(2 * q_path, rel=1e-12)


def test_underlap_null_gains_match_merritt():
    # Merritt (1967) eqs. 5-62..5-64 for an underlapped valve at null (pt = 0):
    # K_q0 = 2 Cd w sqrt(ps/rho), K_c0 = Cd w U sqrt(ps/rho) / ps, K_p0 = 2 ps / U.
    u = 0.02e-3
    laps = (-u,) * 4
    h = 1e-9
    kq = (_steady(h, laps=laps)[0] - _steady(-h, laps=laps)[0]) / (2 * h)
    assert kq == pytest.approx(2 * CD * W * math.sqrt(PS / RHO), rel=1e-6)
    dpl = 1e3
    kc = -(_steady(0.0, load=dpl, laps=laps)[0] - _steady(0.0, load=-dpl, laps=laps)[0]) / (2 * dpl)
    assert kc == pytest.approx(CD * W * u * math.sqrt(PS / RHO) / PS, rel=1e-6)
    p1a, p2a = v.blocked_port_pressures(h, PS, PT, K, K, *laps)
    p1b, p2b = v.blocked_port_pressures(-h, PS, PT, K, K, *laps)
    kp = ((p1a - p2a) - (p1b - p2b)) / (2 * h)
    assert kp == pytest.approx(2 * PS / u, rel=1e-6)
    assert v.underlap_blocked_load_pressure(0.5 * u, u, PS) == pytest.approx(p1_minus_p2(0.5 * u, laps), rel=1e-12)
    # the calc: same numbers from a rating (k from the rating, not from Cd w)
    stroke = 0.5e-3
    q_r = K * stroke * math.sqrt(1000 * PSI / 2)  # total-drop rating at 1000 psi
    r = run("valve_null", {"rated_flow": f"{q_r} m^3/s", "spool_stroke": f"{stroke} m", "lap": f"{-u} m",
                           "supply_pressure": f"{PS} Pa", "density": f"{RHO} kg/m^3"})
    assert r["valve.land_flow_coefficient"] == pytest.approx(K, rel=1e-12)
    assert r["valve.area_gradient"] == pytest.approx(W, rel=1e-12)
    assert r["valve.null_flow_gain"] == pytest.approx(kq, rel=1e-6)
    assert r["valve.null_flow_gain_ratio"] == 2.0
    assert r["valve.null_flow_pressure_coefficient"] == pytest.approx(kc, rel=1e-6)
    assert r["valve.null_pressure_gain"] == pytest.approx(2 * PS / u, rel=1e-12)
    assert r["valve.null_leakage"] == pytest.approx(_steady(0.0, laps=laps)[3], rel=1e-9)


def p1_minus_p2(x, laps):
    p1, p2 = v.blocked_port_pressures(x, PS, PT, K, K, *laps)
    return p1 - p2


def test_underlap_no_load_flow_closed_form():
    u = 0.02e-3
    for x in (0.005e-3, 0.015e-3, 0.04e-3, -0.1e-3):
        assert v.no_load_flow(x, -u, K, PS) == pytest.approx(_steady(x, laps=(-u,) * 4)[0], rel=1e-9)


@pytest.mark.parametrize("load", [0.0, 0.25 * PS])
def test_reversal_pressures_match_the_steady_solver(load):
    r = 2.04
    for m in (1.0, 1 / r, 0.7):
        p1e, p2e, p1r, p2r = v.reversal_chamber_pressures(r, m, PS, 3 * BAR, load)
        _q, s1e, s2e, _ = _steady(0.2e-3, load=load, r=r, k_rod=m * K, pt=3 * BAR)
        _q, s1r, s2r, _ = _steady(-0.2e-3, load=load, r=r, k_rod=m * K, pt=3 * BAR)
        assert (p1e, p2e, p1r, p2r) == pytest.approx((s1e, s2e, s1r, s2r), rel=1e-9)
    # the matched valve has no jump; the symmetric valve at no load: p1 = ps/(1+r^3) -> ps r^2/(1+r^3)
    p1e, _, p1r, _ = v.reversal_chamber_pressures(r, 1 / r, PS, 3 * BAR, load)
    assert p1r - p1e == pytest.approx(0.0, abs=1e-6 * PS)
    if load == 0.0:
        p1e, _, p1r, _ = v.reversal_chamber_pressures(r, 1.0, PS)
        assert p1e == pytest.approx(PS / (1 + r**3), rel=1e-12)
        assert p1r == pytest.approx(PS * r * r / (1 + r**3), rel=1e-12)


def test_asymmetric_calc_pressures():
    r = run("asymmetric_valve", {"piston_area_ratio": 2.04, "supply_pressure": "1500 psi"})
    # matched valve, no load: p1 + p2 = ps and p1 A1 = p2 A2 -> p1 = ps/(1 + r)
    assert r["valve.matched_cap_pressure"] == pytest.approx(1500 * PSI / 3.04, rel=1e-12)
    assert r["valve.matched_rod_pressure"] == pytest.approx(1500 * PSI * 2.04 / 3.04, rel=1e-12)
    assert r["valve.reversal_rod_pressure_jump"] == pytest.approx(2.04 * r["valve.reversal_cap_pressure_jump"])
    assert r["valve.reversal_cap_pressure_jump"] > 0.3 * 1500 * PSI  # the symmetric valve's bump
    with pytest.raises(InputError):
        run("asymmetric_valve", {"piston_area_ratio": -1})


def test_sizing_symmetric_textbook_formula():
    # Q_r = A v sqrt(dp_r / (ps - pL)) with pL = 2/3 ps (seed 000 §6.5), Moog 1000 psi rating:
    # 9.62 in^2 * 24 in/s = 230.9 in^3/s = 59.95 gpm; sqrt(1000 / 500) = 1.414 -> 84.8 gpm.
    r = run("valve_sizing", {"piston_area": "9.62 in^2", "velocity": "24 in/s", "supply_pressure": "1500 psi"})
    q = 9.62 * 24 * 0.0254**3
    assert r["valve.required_rated_flow"] == pytest.approx(q * math.sqrt(1000 / 500), rel=1e-9)
    assert r["valve.required_rated_flow"] / GPM == pytest.approx(84.8, rel=1e-3)
    assert r["valve.valve_pressure_drop"] == pytest.approx(500 * PSI, rel=1e-9)
    assert r["valve.frequency_check"] == "not checked"


def test_sizing_metric_per_land_example_by_hand():
    # 63/45 mm cylinder extending at 0.3 m/s, 210 bar supply, load = 2/3 ps on the cap area,
    # valve rated per land at 35 bar (Rexroth convention), symmetric spool.
    a1 = math.pi / 4 * 0.063**2  # 3.1172e-3 m^2
    a2 = a1 - math.pi / 4 * 0.045**2  # 1.5268e-3 m^2
    r_a = a1 / a2  # 2.0417
    q1 = a1 * 0.3  # 9.3518e-4 m^3/s = 56.11 L/min
    # Flow balances at full opening (k per edge): ps - p1 = (q1/k)^2, p2 = (q1/(r k))^2, p1 - p2/r = 140 bar
    # -> (q1/k)^2 (1 + 1/r^3) = 210 - 140 = 70 bar -> s = (q1/k)^2 = 70/1.11750 = 62.64 bar
    s = 70 * BAR / (1 + 1 / r_a**3)
    q_r = q1 * math.sqrt(35 * BAR / s)  # rating per land at 35 bar: 41.94 L/min
    inputs = {"piston_area": f"{a1} m^2", "annulus_area": f"{a2} m^2", "velocity": "0.3 m/s",
              "supply_pressure": "210 bar", "rated_pressure_drop": "35 bar", "rated_drop_convention": "per_land"}
    r = run("valve_sizing", inputs)
    assert r["valve.load_flow"] / LPM == pytest.approx(56.11, rel=1e-3)
    assert r["valve.metered_edge_pressure_drop"] == pytest.approx(s, rel=1e-12)
    assert r["valve.required_rated_flow"] == pytest.approx(q_r, rel=1e-12)
    assert r["valve.required_rated_flow"] / LPM == pytest.approx(41.94, rel=1e-3)
    assert r["valve.cap_pressure"] - r["valve.rod_pressure"] / r_a == pytest.approx(140 * BAR, rel=1e-12)
    # a 40 L/min @ 35 bar/land valve falls short: v = 0.3 * 40/41.94 = 0.286 m/s
    r40 = run("valve_sizing", {**inputs, "rated_flow": "40 L/min"})
    assert r40["valve.candidate_velocity"] == pytest.approx(0.3 * 40 * LPM / q_r, rel=1e-12)
    # the same valve as a total-drop rating at 70 bar gives the same land coefficient (symmetric spool)
    r70 = run("valve_sizing", {**inputs, "rated_pressure_drop": "70 bar", "rated_drop_convention": "total"})
    assert r70["valve.required_rated_flow"] == pytest.approx(q_r, rel=1e-12)
    # and the steady solver at full opening reaches 0.3 m/s with that valve
    k = v.land_coefficient_from_rating(q_r, 35 * BAR, 1.0, "per_land")
    assert v.four_way_steady_flow(1.0, 140 * BAR, 210 * BAR, 0.0, r_a, k, k)[0] == pytest.approx(q1, rel=1e-9)


def test_sizing_matched_asymmetric_valve_round_trip():
    inputs = {"piston_area": "9.62 in^2", "annulus_area": "4.71 in^2", "velocity": "24 in/s",
              "supply_pressure": "1500 psi", "port_area_ratio": 4.71 / 9.62, "return_pressure": "50 psi"}
    r = run("valve_sizing", inputs)
    back = run("valve_sizing", {**inputs, "rated_flow": f"{r['valve.required_rated_flow']} m^3/s"})
    assert back["valve.candidate_velocity"] == pytest.approx(24 * 0.0254, rel=1e-12)
    # matched ports: both edges drop the same, p1 + p2 = ps + pt
    assert r["valve.cap_pressure"] + r["valve.rod_pressure"] == pytest.approx(1550 * PSI, rel=1e-12)
    with pytest.raises(InputError):
        run("valve_sizing", {**inputs, "load_pressure_fraction": 1.2})


def test_frequency_rule():
    # seed 000 §5.4 a: valve 90-deg frequency at least twice the load resonance (9 Hz on the hydrostatic jack)
    base = {"piston_area": "9.62 in^2", "velocity": "24 in/s", "supply_pressure": "1500 psi",
            "load_resonant_frequency": "9 Hz"}
    ok = run("valve_sizing", {**base, "valve_90deg_frequency": "30 Hz"})
    assert ok["valve.frequency_ratio"] == pytest.approx(30 / 9)
    assert (ok["valve.frequency_ok"], ok["valve.frequency_check"]) == (1.0, "pass")
    bad = run("valve_sizing", {**base, "valve_90deg_frequency": "15 Hz"})
    assert (bad["valve.frequency_ok"], bad["valve.frequency_check"]) == (0.0, "fail")
    strict = run("valve_sizing", {**base, "valve_90deg_frequency": "25 Hz", "required_frequency_ratio": 3})
    assert strict["valve.frequency_check"] == "fail"


def test_position_accuracy_by_hand():
    # K_v = 20 1/s, v_max = 0.6 m/s: one percent of rated current is 0.01 * 0.6 / 20 = 0.3 mm of error.
    r = run("valve_position_accuracy", {"velocity_gain": "20 1/s", "max_velocity": "0.6 m/s",
                                        "null_bias_fraction": 0.02, "threshold_fraction": 0.01,
                                        "hysteresis_fraction": 0.03, "overlap_fraction": 0.005,
                                        "load_force": "5 kN", "piston_area": "20 cm^2",
                                        "pressure_gain": "5000 bar"})
    assert r["valve.position_error_null_bias"] == pytest.approx(0.6e-3, rel=1e-12)
    assert r["valve.position_resolution_threshold"] == pytest.approx(0.3e-3, rel=1e-12)
    assert r["valve.position_band_hysteresis"] == pytest.approx(0.9e-3, rel=1e-12)
    assert r["valve.position_dead_band_overlap"] == pytest.approx(2 * 0.005 * 0.6 / 20, rel=1e-12)
    # load: p_L = 5000/20e-4 = 25 bar needs u = 25/5000 = 0.005 of stroke -> e = 0.005 * 0.6/20 = 0.15 mm
    assert r["valve.position_error_load"] == pytest.approx(0.15e-3, rel=1e-12)
    assert r["valve.position_error_worst_case"] == pytest.approx(0.6e-3 + 0.5 * (0.3e-3 + 0.9e-3 + 0.3e-3) + 0.15e-3)


def test_rating_conversions_invert():
    for convention in v.RATING_CONVENTIONS:
        for m in (1.0, 0.49):
            k = v.land_coefficient_from_rating(63 * GPM, 1000 * PSI, 0.6e-3, convention, m)
            assert v.rated_flow_from_land_coefficient(k, 0.6e-3, 1000 * PSI, convention, m) == pytest.approx(63 * GPM)


def test_matched_actuator_rating_is_the_seeds_flow_law_on_the_matched_jack():
    """A rating in the matched-actuator convention makes seed 000 eqs. 5.2-5.3 hold for the jack the
    ports are matched to: Q = Q_r sqrt(dp_v / dp_r), dp_v = ps - p_L - p_3, into the cap at full
    opening (no return pressure).  The seed's §6.5: 84 gpm at 34 % of 1,500 psi gives 60 gpm,
    24 in/s on 9.62 in^2."""
    r, m = 2.04, 1 / 2.04
    a1 = 9.62 * 0.0254**2
    ps, f = 1500 * PSI, 0.66 * 1500 * PSI
    vel = v.velocity_with_rated_flow(84 * GPM, a1, ps, f, 1000 * PSI, 0.0, r, m, "matched_actuator")
    assert vel * a1 == pytest.approx(84 * GPM * math.sqrt((ps - f) / (1000 * PSI)), rel=1e-12)
    assert vel * a1 / GPM == pytest.approx(60.0, rel=0.01)
    assert vel / 0.0254 == pytest.approx(24.0, rel=0.01)
    # a symmetric valve: the matched-actuator and shorted-port ratings are one
    assert v.rating_edge_factor("matched_actuator", 1.0) == pytest.approx(v.rating_edge_factor("total", 1.0))
    # read as a shorted-port rating the same 84 gpm is a larger spool: 2.273 / 1.221 times the edge
    assert v.rating_edge_factor("total", 0.49) / v.rating_edge_factor("matched_actuator", 0.49) == pytest.approx(
        math.sqrt(1 + 0.49**2) / 0.49 / math.sqrt(1.49), rel=1e-12)


def test_kernels_compile_with_numba():
    numba = pytest.importorskip("numba")
    args = {
        "four_way_steady_flow": (0.2e-3, 30 * BAR, PS, 3 * BAR, 2.04, K, 0.49 * K, 0.0, 0.0, -1e-6, 1e-6, 0.0),
        "blocked_port_pressures": (1e-6, PS, PT, K, K, -2e-5, -2e-5, -2e-5, -2e-5, 0.0),
        "rated_valve_flow": (0.5, 50 * BAR, 40 * LPM, 70 * BAR),
        "reversal_chamber_pressures": (2.04, 1.0, PS, 0.0, 10 * BAR),
        "metered_edge_pressure_drop": (PS, 0.0, 140 * BAR, 2.04, 1.0),
    }
    assert set(args) <= set(v.NJIT_KERNELS)
    for name, a in args.items():
        f = getattr(v, name)
        got, want = numba.njit(f)(*a), f(*a)
        assert np.allclose(got, want, rtol=1e-12), name
