"""Seed 002 direct-drive servovalve model (hydroservo.simulation.ddv): the seed case
through the registry, closed forms of the orifice flow and of the spool-end damping,
the spool's natural frequency, the effect of the damping orifice, errors."""

from __future__ import annotations

import math
import time
from pathlib import Path

import numpy as np
import pytest

import hydroservo.simulation.ddv  # noqa: F401  (registers calc ddv_response)
from hydroservo import units
from hydroservo import catalogue
from hydroservo.design import load_design
from hydroservo.errors import InputError
from hydroservo.fluids.bulk_modulus import P_ATM, mixture_bulk_modulus_scalar
from hydroservo.simulation import ddv as D
from hydroservo.simulation import ddv_model as M
from hydroservo.validation import cases as C

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "direct-drive-servovalve.toml"
IN = 0.0254


def _seed_case() -> dict:
    (case,) = [c for c in C.load_cases(C.default_cases_path()) if c["id"] == "ddv.step_and_frequency_response"]
    return case


@pytest.fixture(scope="module")
def seed_params() -> D.DDVParameters:
    spec = catalogue.get("ddv_response")
    si = spec.convert_inputs(_seed_case()["inputs"])
    return D.DDVParameters.from_inputs(**{k: si[k] for k in (
        "rated_flow", "supply_pressure", "spool_force", "spool_stroke", "diametral_clearance", "underlap_per_land",
        "damping_orifice_diameter", "slot_count", "slot_width")})


@pytest.fixture(scope="module")
def seed_runs(seed_params):
    return D.step_runs(seed_params)


def test_seed_case_passes_through_the_registry():
    catalogue.run("ddv_response", _seed_case()["inputs"])  # warm the numba cache
    t0 = time.perf_counter()
    res = C.run_case(_seed_case())
    wall = time.perf_counter() - t0
    assert res.status == "pass", [(c.quantity, c.expected, c.got) for c in res.checks]
    assert {c.quantity for c in res.checks} == {
        "ddv.settling_time_0_to_25pct", "ddv.settling_time_0_to_100pct",
        "ddv.settling_time_100_to_minus100pct", "ddv.phase_90_frequency"}
    assert wall < 20.0


def test_seed_settling_times_and_ordering(seed_params, seed_runs):
    st = D.valve_steps(seed_params, runs=seed_runs)
    seed = {name: ts for name, _, _, ts in D.SEED_STEPS}
    for name, ts in seed.items():  # the seed's Fig. 3.3-2 values, including the 25 % -> 0 step the case omits
        assert st[f"settling_time_{name}"] == pytest.approx(ts, rel=0.5), name
    # the seed's observation: larger steps settle later (orifice nonlinearity)
    assert st["settling_time_0_to_25pct"] < st["settling_time_0_to_100pct"] < st["settling_time_100_to_minus100pct"]


def test_outputs_are_converged(seed_params, seed_runs):
    coarse = D.valve_steps(seed_params, runs=seed_runs)
    fine_runs = {}
    for seq in seed_runs:
        t1, hold = 0.2 * 0.06, 0.06
        imax = seed_params.max_current
        fine_runs[seq] = D.simulate(seed_params, t_end=t1 + 2 * hold, dt_out=5e-6, rtol=1e-8,
                                    steps=[(t1, seq[0] * imax), (t1 + hold, seq[1] * imax)])
    fine = D.valve_steps(seed_params, runs=fine_runs)
    for name, *_ in D.SEED_STEPS:
        assert coarse[f"settling_time_{name}"] == pytest.approx(fine[f"settling_time_{name}"], rel=5e-3)


def test_steady_flow_at_full_current_is_the_orifice_law(seed_params, seed_runs):
    """Steady load flow at 100 % = 158 Cd A sqrt(dp) of the open land at the model's own
    chamber pressure, minus what the nearly closed land 2 leaks through its clearance."""
    run = seed_runs[(1.0, -1.0)]
    k = int(np.searchsorted(run.t, 0.2 * 0.06 + 0.06)) - 1
    x, p1, p2 = run.column("x")[k], run.column("p1")[k], run.column("p2")[k]
    ps, pr = seed_params.supply_pressure, seed_params.return_pressure
    # the seed's constant, from the registered orifice_constant calc (one physics)
    k158 = catalogue.run("orifice_constant", {"fluid": "MIL-H-5606"})["fluid.orifice_constant"]
    assert k158 == pytest.approx(units.parse("158 in^2/s/lbf^0.5", "m**2/s/N**0.5"), rel=2e-3)
    W, cr, u, cd = seed_params.area_gradient, seed_params.radial_clearance, seed_params.underlap[0], 0.61
    a_open = W * math.hypot(x + u, cr)                 # eq. 11, land 1 (P -> C1)
    a_shut = W * math.hypot(max(0.0, u - x), cr)       # land 2 (C1 -> T): clearance only
    q_open = k158 * cd * a_open * math.sqrt(ps - p1)   # eq. 13
    q_leak = k158 * cd * a_shut * math.sqrt(p1 - pr)   # eq. 14
    q_load = run.column("load_flow")[k]
    assert q_load == pytest.approx(q_open - q_leak, rel=2e-3)
    # symmetric valve: each open land takes half of (p_s - p_r - p_L)
    pl = p1 - p2
    assert q_open == pytest.approx(k158 * cd * a_open * math.sqrt((ps - pr - pl) / 2.0), rel=2e-3)
    # ... which is the seed's rated flow class (15 gpm)
    assert q_load == pytest.approx(units.parse("15 gal/min", "m**3/s"), rel=0.1)
    # flow forces shorten the unloaded stroke below the dry 0.020 in
    assert 0.85 * seed_params.spool_stroke < x < seed_params.spool_stroke


def test_undamped_spool_natural_frequency(seed_params):
    """Free vibration of armature + spool with every damping and coupling removed:
    period 2 pi sqrt(m / (K_a - K_m))."""
    prm = seed_params.with_(flow_forces=False)
    x0 = 0.2 * prm.spool_stroke
    y0 = D.null_state(prm)
    y0[M.Y_X] = x0
    fn = prm.spool_natural_frequency
    run = D.simulate(prm, t_end=10.0 / fn, dt_out=1.0 / (400 * fn), y0=y0, rtol=1e-9,
                     overrides={"end_area": 0.0, "viscous_damping": 0.0, "coil_inductance": 1e12})
    x = run.column("x")
    up = np.nonzero((x[:-1] < 0) & (x[1:] >= 0))[0]
    tc = run.t[up] - x[up] * (run.t[up + 1] - run.t[up]) / (x[up + 1] - x[up])
    period = float(np.mean(np.diff(tc)))
    assert 1.0 / period == pytest.approx(math.sqrt(prm.net_stiffness / prm.moving_mass) / (2 * math.pi), rel=1e-4)
    assert np.max(np.abs(x)) == pytest.approx(x0, rel=1e-4)  # undamped: no decay


def test_damping_orifice_damps_the_spool(seed_params):
    with_orifice = D.valve_steps(seed_params)
    open_end = D.valve_steps(seed_params.with_(damping_orifice_diameter=seed_params.spool_diameter))
    assert with_orifice["overshoot_0_to_25pct"] < 0.02
    assert open_end["overshoot_0_to_25pct"] > 0.2
    assert with_orifice["overshoot_0_to_25pct"] < open_end["overshoot_0_to_25pct"]


def test_quasi_static_end_pressure_is_the_seed_closed_form(seed_params):
    """The re-derived root equals the seed's eq. 20 as printed, both flow directions,
    and satisfies the flow balance it comes from."""
    prm = seed_params
    args = (prm.supply_pressure, prm.return_pressure, prm.leak_conductance, prm.damping_orifice_coef, prm.end_area)
    for v in (-0.05, -0.01, -1e-4, 0.0, 1e-4, 0.01, 0.05):
        p = D.end_pressure_quasi_static(v, *args)
        assert D.end_pressure_seed_form(v, *args) == pytest.approx(p, rel=1e-6, abs=1.0)
        q_in = prm.leak_conductance * (prm.supply_pressure - p) + prm.end_area * v
        q_out = D.land_flow(1.0, 1.0, prm.damping_orifice_coef, p - prm.return_pressure)
        assert q_in == pytest.approx(q_out, rel=1e-9, abs=1e-15)


def test_compressible_end_chamber_rests_at_the_closed_form(seed_params):
    """With compressible end chambers, the closed-form pressure at a given spool velocity
    is the chamber's equilibrium (dp/dt = 0): the two forms are the same physics."""
    prm = seed_params.with_(damping_model="compressible")
    p = prm.vector()
    y = D.null_state(prm, p)
    d = np.zeros(M.N_STATES)
    aux = np.zeros(M.N_AUX)
    for v in (-0.01, 0.0, 0.003, 0.02):
        y[M.Y_V] = v
        y[M.Y_PE1] = D.end_pressure_quasi_static(v, prm.supply_pressure, prm.return_pressure, prm.leak_conductance,
                                                 prm.damping_orifice_coef, prm.end_area)
        y[M.Y_PE2] = D.end_pressure_quasi_static(-v, prm.supply_pressure, prm.return_pressure, prm.leak_conductance,
                                                 prm.damping_orifice_coef, prm.end_area)
        if min(y[M.Y_PE1], y[M.Y_PE2]) < -0.5e5:
            continue  # below absolute zero: no compressible equilibrium exists (cavitation)
        M.evaluate(0.0, y, p, d, aux, True)
        for k, sign in ((M.Y_PE1, -1.0), (M.Y_PE2, 1.0)):
            # net inflow = dp/dt V / beta(p); compare with the flows that balance
            beta = mixture_bulk_modulus_scalar(y[k] + P_ATM, prm.bulk_modulus, prm.air_fraction)
            net = d[k] * (prm.end_volume + sign * prm.end_area * y[M.Y_X]) / beta
            flows = prm.leak_conductance * prm.supply_pressure + prm.end_area * abs(v)
            assert abs(net) < 2e-3 * flows


def test_frequency_response_low_frequency_limit_and_phase_lag(seed_params):
    fr = D.frequency_response(seed_params, [5.0, 250.0])
    assert fr["gain_db"][0] == pytest.approx(0.0, abs=0.3)     # 0 dB re the static gain
    assert -10.0 < fr["phase_deg"][0] < 0.0
    assert fr["phase_deg"][1] < -90.0 and fr["gain_db"][1] < fr["gain_db"][0]


def test_design_file_maps_onto_the_model():
    d = load_design(EXAMPLE)
    prm = D.DDVParameters.from_design(d)
    assert prm.area_gradient == pytest.approx(4 * 0.22 * IN)
    assert prm.radial_clearance == pytest.approx(0.00025 * IN)
    assert prm.underlap == pytest.approx((0.00015 * IN,) * 4)
    assert prm.force_constant == pytest.approx(units.parse("200 lbf", "N") / 4.0)
    assert prm.net_stiffness == pytest.approx(units.parse("10000 lbf/in", "N/m"))
    assert prm.moving_mass == pytest.approx(0.7)
    st = D.valve_steps(d)
    assert all(0.0 < st[f"settling_time_{n}"] < 0.05 for n, *_ in D.SEED_STEPS)


def test_bad_inputs_name_the_field():
    inputs = dict(_seed_case()["inputs"])
    inputs["diametral_clearance"] = "-0.0005 in"
    with pytest.raises(InputError, match="diametral_clearance"):
        catalogue.run("ddv_response", inputs)
    inputs = dict(_seed_case()["inputs"], underlap_per_land="0.03 in")
    with pytest.raises(InputError, match="underlap"):
        catalogue.run("ddv_response", inputs)
    inputs = dict(_seed_case()["inputs"], fluid="MIL-H-5607x")
    with pytest.raises(InputError, match="fluid"):
        catalogue.run("ddv_response", inputs)
    with pytest.raises(InputError, match="slot_width"):
        catalogue.run("ddv_response", dict(_seed_case()["inputs"], slot_width="0.22 psi"))
    with pytest.raises(InputError, match="overrides"):
        D.simulate(D.DDVParameters.from_design(load_design(EXAMPLE)), t_end=1e-3, dt_out=1e-4, overrides={"nope": 1.0})


def test_cli_valve_steps_scenario():
    import json
    import subprocess
    import sys

    from conftest import EXAMPLES

    cli = [sys.executable, "-m", "hydroservo.cli.main", "simulate"]
    r = subprocess.run(cli + [str(EXAMPLES / "direct-drive-servovalve.toml"), "--scenario", "valve-steps", "--json"],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    m = json.loads(r.stdout)["metrics"]
    for key in ("settling_time_0_to_25pct", "settling_time_25_to_0pct", "settling_time_0_to_100pct",
                "settling_time_100_to_minus100pct", "phase_90_frequency", "amplitude_at_phase_90_db"):
        assert key in m
    assert m["settling_time_0_to_25pct"] < m["settling_time_0_to_100pct"] < m["settling_time_100_to_minus100pct"]
    r = subprocess.run(cli + [str(EXAMPLES / "cae-series500.toml"), "--scenario", "valve-steps"], capture_output=True, text=True)
    assert r.returncode == 2 and "servovalve.direct_drive" in r.stderr
