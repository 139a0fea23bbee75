"""The steady hard-over velocity: the closed balances of calcs/hardover.py against closed forms,
and the design calculation's seed 000 §6.5 maximum velocity against the simulated runaway."""

import math

import pytest

from hydroservo.analysis import analyse
from hydroservo.calcs.hardover import steady_full_opening
from hydroservo.calcs.valve import land_coefficient_from_rating, velocity_with_rated_flow
from hydroservo.design.loader import load_design
from hydroservo.errors import CalculationError
from hydroservo.simulation.scenarios import simulate

from conftest import EXAMPLES, S500_PATH

PSI = 6894.757293168361
GPM = 3.785411784e-3 / 60.0
IN = 0.0254


def test_loss_free_balance_is_the_matched_edge_closed_form():
    """No leakage, no friction: seed 000 §5.5's steady full-opening velocity k sqrt(s) / A1."""
    a1, a2, ps, pt, m = 9.62 * IN**2, 4.71 * IN**2, 1500 * PSI, 100 * PSI, 0.49
    k = land_coefficient_from_rating(84 * GPM, 1000 * PSI, 1.0, "matched_actuator", m)
    f = 0.66 * ps
    v, p1, p2, q_s = steady_full_opening(k, m, a1, a2, ps, pt, f * a1)
    assert q_s == pytest.approx(a1 * v, rel=1e-10)  # no leakage: all the supply's flow moves the piston
    v_ref = velocity_with_rated_flow(84 * GPM, a1, ps, f, 1000 * PSI, pt, a1 / a2, m, "matched_actuator")
    assert v == pytest.approx(v_ref, rel=1e-10)
    assert p1 * a1 - p2 * a2 == pytest.approx(f * a1, rel=1e-10)


def test_leakage_across_a_symmetric_piston_closed_form():
    """Symmetric valve and actuator with a laminar leak g across the piston and Coulomb friction:
    each land takes s = (ps - pt - (F + Fc)/A) / 2 and v = (k sqrt(s) - g (F + Fc)/A) / A."""
    a, ps, pt, k, g = 1e-3, 20e6, 0.3e6, 2e-6, 3e-12
    force, fc = 8e3, 400.0
    v, p1, p2, q_s = steady_full_opening(k, 1.0, a, a, ps, pt, force, coulomb=fc, g_int=g)
    dp = (force + fc) / a
    s = (ps - pt - dp) / 2.0
    assert v == pytest.approx((k * math.sqrt(s) - g * dp) / a, rel=1e-10)
    assert p1 - p2 == pytest.approx(dp, rel=1e-10)
    assert q_s == pytest.approx(k * math.sqrt(s), rel=1e-10)  # the leak returns inside the jack


def test_a_load_beyond_the_supply_is_a_calculation_error():
    with pytest.raises(CalculationError, match="stalls"):
        steady_full_opening(1e-6, 1.0, 1e-3, 1e-3, 10e6, 0.0, 2e4)


@pytest.mark.parametrize("path", [S500_PATH, EXAMPLES / "industrial-100-70.toml"])
def test_design_max_velocity_is_the_simulated_steady_hardover(path):
    """For the same design file the §6.5 maximum velocity of `calc` and the steady velocity of a
    simulated hard-over (`simulate --scenario runaway`) under the same load pressure, the
    dynamic share of supply, agree within 3 % (what is left is the port passage's drop)."""
    d = load_design(path)
    v_calc = analyse(d).value("performance.max_velocity")
    p_load = d.performance.dynamic_pressure_fraction * d.supply.pressure
    r = simulate(d, "runaway", {"load_pressure": f"{p_load} Pa"})
    assert r.metrics["max_velocity"] == pytest.approx(v_calc, rel=0.03)
    assert r.metrics["max_velocity"] < v_calc  # the port passage only takes velocity away
    # and under the design's own load (weight, constant force): `calc`'s hard-over velocity
    r = simulate(d, "runaway", {})
    assert r.metrics["max_velocity"] == pytest.approx(analyse(d).value("performance.hardover_velocity"), rel=0.03)
