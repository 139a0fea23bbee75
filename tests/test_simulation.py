"""The servo-actuator channel simulator: Jacobian, accuracy against scipy, conservation
laws, agreement with the closed-form calcs, scenarios, errors and the CLI."""

import json
import math
import subprocess
import sys
import textwrap

import numpy as np
import pytest

from hydroservo.calcs import lookup
from hydroservo.design import load_design
from hydroservo.errors import InputError
from hydroservo.simulation import channel_model as M
from hydroservo.simulation import layout as L
from hydroservo.simulation.channel import Channel
from hydroservo.simulation.run import SimulationError, equilibrium, run_channel, tolerances
from hydroservo.simulation.scenarios import SCENARIOS, simulate
from hydroservo.simulation.solver_reference import solve_scipy

from conftest import EXAMPLES, actuator_examples, channel_time_derivative_fd, INDUSTRIAL_STEP_PATH, S500_PATH

S500 = S500_PATH
IND = INDUSTRIAL_STEP_PATH
CLI = [sys.executable, "-m", "hydroservo.cli.main"]


def _fd_jacobian(ch, y, t=0.3):
    n = y.size
    J = np.zeros((n, n))
    for j in range(n):
        h = 1e-7 * max(abs(y[j]), 1e-4)
        yp, ym = y.copy(), y.copy()
        yp[j] += h
        ym[j] -= h
        fp, fm = np.empty(n), np.empty(n)
        M.rhs(t, yp, ch.p, fp)
        M.rhs(t, ym, ch.p, fm)
        J[:, j] = (fp - fm) / (2 * h)
    return J


def _with_power_unit(path):
    """The design with seed 000 §2.1's power unit, one jack's share: pump flow and accumulator
    (the supply node's rows of the Jacobian)."""
    d = load_design(path)
    sup = d.supply.model_copy(update={"flow": 125 * 3.785411784e-3 / 60 / 6,
                                      "accumulator_gas_volume": 3 * 15 * 3.785411784e-3 / 6,
                                      "accumulator_precharge": 0.55 * d.supply.pressure})
    return d.model_copy(update={"supply": sup})


def with_deceleration_valves(path, cap="12 in", rod="7.5 in"):
    """The design with seed 000 §1.3's cam-operated deceleration valves (the conventional jack's
    12.0 in at the cap end and 7.5 in at the rod end)."""
    import tomllib

    from hydroservo.design.loader import parse_design

    with open(path, "rb") as f:
        raw = tomllib.load(f)
    raw["cushions"]["cap"]["deceleration_valve_range"] = cap
    raw["cushions"]["rod"]["deceleration_valve_range"] = rod
    return parse_design(raw)


@pytest.mark.parametrize("failed", [False, True], ids=["powered", "power-failure"])
@pytest.mark.parametrize("path", [S500, IND, EXAMPLES / "industrial-100-70.toml", EXAMPLES / "direct-drive-servovalve.toml",
                                  "power-unit", "deceleration-valves"], ids=lambda p: p if isinstance(p, str) else p.stem)
def test_analytic_jacobian_matches_finite_differences(path, failed):
    variants = {"power-unit": lambda: _with_power_unit(S500), "deceleration-valves": lambda: with_deceleration_valves(S500)}
    ch = Channel.from_design(variants[path]() if path in variants else load_design(path))
    # switch on every optional part of the model so all rows are exercised
    ch.set("lead_tz", 0.01)
    ch.set("lead_tp", 0.002)
    ch.set("hysteresis", 0.02)
    ch.set("threshold", 0.01)
    y0 = equilibrium(ch, ch.get("stroke") / 2)  # a base state held by the loop (before any failure)
    if failed:  # solenoid valve, metering orifice and valve bias in the equations
        ch.set("pf_time", 0.0)
        if ch.get("meter_coef") == 0.0:
            ch.set("meter_coef", 1e-8)
    rng = np.random.default_rng(7)
    ps = ch.get("supply_pressure")
    for _ in range(60):
        y = y0.copy()
        y[L.Y_X] = rng.uniform(-1e-3, ch.get("stroke") + 1e-3)  # includes both cushions and both stops
        y[L.Y_V] = rng.normal(0, 0.3)
        for k in (L.Y_P1, L.Y_P2, L.Y_P1L, L.Y_P2L):
            y[k] = rng.uniform(-0.05, 1.2) * ps  # includes the relief and anti-cavitation ranges
        y[L.Y_XV] = rng.uniform(-1.2, 1.2)
        y[L.Y_VV] = rng.normal(0, 10)
        y[L.Y_LEAD] = rng.normal(0, 0.3)
        y[L.Y_HYST] = rng.normal(0, 0.3)
        if ch.get("supply_mode") > 0.5:  # the supply node inside, below and above the pump's compensator band
            y[L.Y_PS] = ps * rng.uniform(0.5, 1.05)
        Ja = np.zeros((L.N_STATES, L.N_STATES))
        M.jacobian(0.3, y, ch.p, Ja)
        Jf = _fd_jacobian(ch, y)
        scale = np.abs(Jf).max(axis=1, keepdims=True) + 1e-300
        assert np.max(np.abs(Ja - Jf) / scale) < 5e-3


def _prepared(design, name, params, duration, rtol=1e-6):
    sc = SCENARIOS[name]
    ch = Channel.from_design(design)
    return sc.prepare(ch, sc.convert(params), {"duration": duration, "rtol": rtol})


def test_compiled_solver_matches_scipy_radau(s500):
    st = _prepared(s500, "step", {"start": "0.02 s", "amplitude": "1 in"}, 0.25)
    ours = run_channel(st.model, st.y0, st.t_end, st.t_eval, rtol=1e-8, tstops=st.tstops)
    ref = solve_scipy(M.rhs, 0.0, st.t_end, st.y0, st.model.p, t_eval=st.t_eval, method="Radau", rtol=1e-10,
                      atol=tolerances(st.model, 1e-10), jac=M.jac, tstops=st.tstops)
    assert ref.success
    x_err = np.max(np.abs(ours.column("x") - ref.y[:, L.Y_X]))
    p_err = np.max(np.abs(ours.column("p1") - ref.y[:, L.Y_P1]))
    assert x_err < 1e-7 * st.model.get("stroke") * 10
    assert p_err < 1e-5 * st.model.get("supply_pressure")


def test_error_falls_with_tolerance(ind):
    st = _prepared(ind, "step", {"position": "0.1 m", "amplitude": "0.1 m", "start": "0.5 s"}, 1.5)
    ref = run_channel(st.model, st.y0, st.t_end, st.t_eval, rtol=1e-11, tstops=st.tstops)
    errs = []
    for rtol in (1e-4, 1e-6, 1e-8):
        r = run_channel(st.model, st.y0, st.t_end, st.t_eval, rtol=rtol, tstops=st.tstops)
        errs.append(np.max(np.abs(r.column("x") - ref.column("x"))))
    assert errs[0] > errs[1] > errs[2]
    assert errs[1] < 1e-5  # the benchmark's accuracy target at rtol 1e-6


def test_oil_mass_balance(s500):
    """With air-free oil every node's mass change equals rho(p) times its net volumetric inflow."""
    r = simulate(s500, "sine", {"frequency": "2 Hz", "cycles": "3", "amplitude": "3 in"}, rtol=1e-9, bookkeeping=True)
    stored = r.column("oil_mass") - r.column("oil_mass")[0]
    exchanged = r.column("m_in") - r.column("m_out")
    assert np.max(np.abs(stored - exchanged)) < 1e-6 * np.max(np.abs(r.column("m_in")) + 1e-3)


@pytest.mark.parametrize("params", [{}, {"end": "rod"}, {"drive": "none", "load": "4660 lbf"},
                                    {"orientation": "horizontal", "entry_velocity": "12 in/s"}])
def test_cushion_drop_energy_balance(s500, params):
    r = simulate(s500, "cushion-drop", params)
    m = r.metrics
    supplied = m["kinetic_energy"] + m["load_work"] + m["drive_work"] - m["friction_work"] + m["stop_work"]
    assert m["absorbed_energy"] > 0
    assert abs(m["absorbed_energy"] - supplied) <= 0.01 * abs(m["absorbed_energy"]) + 0.5 * m["kinetic_energy"] * 0 + 1e-9
    assert abs(m["energy_balance_error"]) < 0.01


def test_blocked_port_oscillation_matches_oil_column_calc(s500):
    """Valve closed, piston nudged at mid-stroke: it rings at the oil-column frequency of the design calc."""
    ch = Channel.from_design(s500)
    ch.set("coulomb", 0.0)
    ch.set("stiction", 0.0)
    ch.set("leak_coef", 0.0)
    ch.set("leak_ext_cap", 0.0)
    ch.set("leak_ext_rod", 0.0)
    x0 = ch.get("stroke") / 2
    y0 = equilibrium(ch, x0)
    ch.set("control_mode", L.CTRL_OPEN_LOOP)
    ch.set("cmd_type", L.CMD_CONST)
    ch.set("cmd_offset", 0.0)
    y0[L.Y_XV] = y0[L.Y_VV] = 0.0
    y0[L.Y_V] = 1e-3
    t = np.linspace(0, 0.5, 20001)
    r = run_channel(ch, y0, 0.5, t, rtol=1e-9)
    v = r.column("v")
    crossings = t[1:][(v[:-1] < 0) & (v[1:] >= 0)]
    f_sim = (len(crossings) - 1) / (crossings[-1] - crossings[0])
    c = s500.cylinder
    d = ch.derived
    out = lookup.get("oil_column").run_si(
        bulk_modulus=d.fluid.bulk_modulus, cap_area=d.cap_area, rod_end_area=d.rod_end_area, stroke=c.stroke,
        cap_end_line_volume=c.line_volume_cap + c.dead_volume_cap + 1e-6, rod_end_line_volume=c.line_volume_rod + c.dead_volume_rod + 1e-6,
        jack_weight_neutral=d.load_mass * d.gravity, gravity=d.gravity)
    # the chamber/port nodes' volume floors (1 cm^3 each) are added above to match the model
    assert f_sim == pytest.approx(out["resonance.blocked_port_neutral"], rel=5e-3)


def test_hardover_velocity_matches_valve_calc(ind):
    """Valve wide open with no load: the steady velocity is the valve calc's no-load velocity."""
    from hydroservo.calcs.valve import velocity_with_rated_flow

    ch = Channel.from_design(ind)
    ch.set("force_const", 0.0)
    ch.set("viscous", 0.0)
    ch.set("leak_coef", 0.0)
    ch.set("port_coef", 1e3 * ch.get("port_coef"))  # the calc has no port losses
    y0 = equilibrium(ch, 0.05)
    ch.set("control_mode", L.CTRL_OPEN_LOOP)
    ch.set("cmd_type", L.CMD_CONST)
    ch.set("cmd_offset", 1.0)
    t = np.linspace(0, 0.15, 1501)  # 0.05 m + 0.15 s x 2.1 m/s stays short of the rod end
    r = run_channel(ch, y0, 0.15, t, rtol=1e-9)
    d = ch.derived
    sv = ind.servovalve
    v_calc = velocity_with_rated_flow(sv.rated_flow, d.cap_area, ind.supply.pressure, 0.0, sv.rated_pressure_drop,
                                      ind.supply.return_pressure, d.area_ratio, sv.port_area_ratio)
    assert r.column("x")[-1] < ch.get("stroke")
    assert r.column("v")[-1] == pytest.approx(v_calc, rel=2e-3)


def test_step_settles_with_load_error_of_proportional_loop(ind):
    r = simulate(ind, "step", {"position": "0.1 m", "amplitude": "0.1 m", "start": "0.2 s"}, duration=2.0)
    m = r.metrics
    assert m["overshoot"] < 0.05
    assert m["final_position"] == pytest.approx(0.2, abs=2e-4)
    # a small step keeps the spool off its stops: a first-order loop with time constant 1/K_v
    # plus the spool's lag 2 zeta / w_v (valve-controlled integrator, seed 000 eq. 6.12)
    small = simulate(ind, "step", {"position": "0.1 m", "amplitude": "1 mm", "start": "0.2 s"}, duration=1.0)
    kv = small.channel.get("kv")
    lag = 2 * 0.7 / 600.0
    assert small.metrics["response_time_63"] == pytest.approx(1 / kv + lag, rel=0.1)


@pytest.mark.parametrize("name", sorted(SCENARIOS))
@pytest.mark.parametrize("path", actuator_examples(), ids=lambda p: p.stem)
def test_every_scenario_runs_on_every_example(name, path):
    d = load_design(path)
    params = {}
    if name == "cushion-drop" and d.cushions.cap is None and d.cushions.rod is None:
        with pytest.raises(InputError, match="no cushion profile"):
            simulate(d, name, params)
        return
    dur = {"step": 0.4, "sine": None, "chirp": 1.0, "reversal": None, "runaway": 0.5, "cushion-drop": 0.2,
           "power-failure": 1.0}[name]
    if name == "chirp":
        params = {"duration": "1 s", "f1": "5 Hz"}
    if name == "sine":
        params = {"cycles": "2", "frequency": "5 Hz"}
    r = simulate(d, name, params, duration=dur)
    assert r.success and r.n_valid == len(r.t)
    for k, v in r.metrics.items():
        assert v is None or math.isfinite(v), k


def test_failure_keeps_partial_result_and_says_when(s500):
    st = _prepared(s500, "step", {}, 1.0)
    with pytest.raises(SimulationError) as e:
        run_channel(st.model, st.y0, st.t_end, st.t_eval, rtol=1e-6, tstops=st.tstops, max_steps=40)
    msg = str(e.value)
    assert "simulation failed at t =" in msg and "Likely cause" in msg and "State there" in msg
    part = e.value.result
    assert 0 < part.n_valid < len(part.t)
    assert np.all(np.isfinite(part.y[: part.n_valid]))
    assert np.all(np.isnan(part.y[part.n_valid:]))  # the rows after the failure are marked, never silent


@pytest.mark.parametrize("params, fragment", [
    ({"amplitud": "1 in"}, "did you mean 'amplitude'"),
    ({"amplitude": "1 psi"}, "step.amplitude"),
    ({"position": "2 m"}, "within the stroke"),
    ({"amplitude": "60 in"}, "beyond its stroke"),
])
def test_bad_scenario_parameters(s500, params, fragment):
    with pytest.raises(InputError, match=fragment):
        simulate(s500, "step", params)


def test_unknown_scenario(s500):
    with pytest.raises(InputError, match="did you mean 'step'"):
        simulate(s500, "stpe")


def test_cli_simulate_json_out_and_plot(tmp_path):
    out = tmp_path / "r.parquet"
    fig = tmp_path / "r.png"
    r = subprocess.run(CLI + ["simulate", str(S500), "--scenario", "step", "--duration", "0.5 s", "--set", "amplitude=1 in",
                              "--out", str(out), "--plot", str(fig), "--json"], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    data = json.loads(r.stdout)
    assert data["scenario"] == "step" and data["output"] == str(out)
    for key in ("max_position_error", "peak_acceleration", "peak_chamber_pressure", "min_chamber_pressure", "steps", "wall_time"):
        assert key in data["metrics"]
    import pyarrow.parquet as pq

    table = pq.read_table(out)
    meta = json.loads(table.schema.metadata[b"hydroservo"])
    assert meta["units"]["p1"] == "Pa" and table.num_rows > 100
    assert fig.stat().st_size > 10_000


def test_cli_simulate_start_path_stays_light():
    """A second `hydroservo simulate` loads neither scipy.optimize (~0.3 s), scipy.linalg (~0.2 s,
    which numba probes for BLAS when it initialises its CPU target) nor dask (~0.2 s, which
    pint probes for), and never initialises numba's CPU target (~0.24 s more: the cached
    kernels load without it, hydroservo._startup.load_cached_kernels_without_refresh): the
    < 2 s second start.  The initial state comes from Newton's method on the analytic
    Jacobian (the least-squares fallback is not needed for these designs).  The command runs
    through the console entry point (``main``), which ends the process itself
    (``os._exit`` after the atexit handlers); the check runs as an atexit handler."""
    argv = ["simulate", str(S500), "--scenario", "step", "--duration", "0.2 s", "--json"]
    subprocess.run(CLI + argv, capture_output=True, check=True)  # the first run fills the numba cache if needed
    code = textwrap.dedent(f"""
        import atexit, sys

        def report():
            heavy = sorted(m for m in ("scipy.optimize", "scipy.linalg", "dask", "matplotlib", "pandas",
                                       "numba.np.npyimpl", "numba.np.linalg") if m in sys.modules)
            print("HEAVY", heavy)

        atexit.register(report)
        from hydroservo.cli.main import main
        main({argv!r})
    """)
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert '"scenario": "step"' in r.stdout
    assert "HEAVY []" in r.stdout, r.stdout[-400:]


def test_console_entry_keeps_exit_status_and_output():
    """``main`` (the console script) ends with ``os._exit``: the command's exit status and
    everything it printed must survive that, into a pipe as into a file."""
    ok = subprocess.run(CLI + ["simulate", str(S500), "--scenario", "step", "--duration", "0.1 s", "--json"],
                        capture_output=True, text=True)
    assert ok.returncode == 0, ok.stderr
    assert json.loads(ok.stdout)["scenario"] == "step"  # the whole JSON document arrived
    bad = subprocess.run(CLI + ["simulate", str(S500), "--scenario", "nope"], capture_output=True, text=True)
    assert bad.returncode == 2 and "nope" in bad.stderr and "Traceback" not in bad.stderr
    usage = subprocess.run(CLI + ["simulate"], capture_output=True, text=True)
    assert usage.returncode == 2  # click's usage error
    assert subprocess.run(CLI + ["version"], capture_output=True, text=True).stdout.startswith("hydroservo ")


def test_equilibrium_newton_matches_least_squares(monkeypatch):
    """The Newton-first initial state equals the one of the global least-squares fit and the
    same polish (forced here by an impossible acceptance threshold), held and moving."""
    import hydroservo.simulation.run as run_mod

    for path in (S500, INDUSTRIAL_STEP_PATH):
        ch = Channel.from_design(load_design(path))
        x0 = 0.3 * ch.get("stroke")
        for hold, v0 in ((True, 0.0), (False, 0.0)):
            monkeypatch.setattr(run_mod, "EQUILIBRIUM_RESIDUAL", 1e-9)
            y_newton = equilibrium(ch, x0, hold=hold, v0=v0)
            monkeypatch.setattr(run_mod, "EQUILIBRIUM_RESIDUAL", -1.0)  # always take the fallback
            y_lsq = equilibrium(ch, x0, hold=hold, v0=v0)
            scale = np.array([ch.get("stroke") if i == L.Y_X else max(abs(y_lsq[i]), 1.0) for i in range(L.N_STATES)])
            np.testing.assert_allclose(y_newton / scale, y_lsq / scale, rtol=0, atol=1e-9)


@pytest.mark.parametrize("scenario, sets, why", [
    ("sine", {"frequency": "-1 Hz"}, "sine.frequency = '-1 Hz' must be positive"),
    ("sine", {"cycles": "0"}, "sine.cycles = '0' must be positive"),
    ("chirp", {"f0": "-0.1 Hz"}, "chirp.f0 = '-0.1 Hz' must not be negative"),
    ("step", {"rate": "0 Hz"}, "step.rate = '0 Hz' must be positive"),
    ("step", {"start": "-1 ms"}, "step.start = '-1 ms' must not be negative"),
    ("cushion-drop", {"load": "-10 lbf"}, "cushion-drop.load = '-10 lbf' must be positive"),
    ("cushion-drop", {"entry_velocity": "0 m/s"}, "must be positive"),
])
def test_scenario_parameters_out_of_range_are_input_errors(scenario, sets, why):
    """A negative frequency or load used to surface as a misleading duration error or as a
    failed integration (non-finite pressure); each is now named at the boundary."""
    with pytest.raises(InputError) as exc:
        simulate(load_design(S500), scenario, sets)
    assert why in str(exc.value)


def test_cli_simulate_bad_parameter_exit_2():
    r = subprocess.run(CLI + ["simulate", str(S500), "--scenario", "cushion-drop", "--set", "end=middle"],
                       capture_output=True, text=True)
    assert r.returncode == 2
    assert "cushion-drop.end" in r.stderr and "Traceback" not in r.stderr


def test_cushion_drop_metrics_names(s500):
    r = simulate(s500, "cushion-drop", {"load": "4660 lbf", "entry_velocity": "24 in/s", "end": "cap",
                                        "orientation": "vertical", "drive": "hardover"})
    for key in ("peak_deceleration", "peak_cushion_pressure", "cushioning_time", "absorbed_energy", "final_velocity"):
        assert key in r.metrics
    assert r.channel.get("mass") == pytest.approx(4660 * 4.4482216152605 / 9.80665)


def test_power_failure_retracts_at_the_preset_rate(s500):
    """seed 000 §1.3: the metering orifice sized by the `metering_orifice` calc (with the bearing and
    valve leakage and the biased spool) gives the design's 2 in/s retraction in the simulation, at
    the supply pressure it was sized for.  With the pump stopped the accumulators carry the
    retraction and their pressure falls: the orifice law v ~ sqrt(p1), p1 = (ps A2 + W) / A1 (the
    cap pressure that drives the oil through it), scales the preset to the supply the run sees."""
    r = simulate(s500, "power-failure", {})
    ch = r.channel
    t, v, ps = r.column("t"), r.column("v"), r.column("ps")
    moving = (t > ch.get("pf_time")) & (-v > 0.5 * s500.safety.retraction_velocity)
    a1, a2, w = ch.get("area_cap"), ch.get("area_rod"), ch.get("mass") * ch.get("gravity_axial")
    ps0, ps_run = s500.supply.pressure, float(np.median(ps[moving]))
    assert ps_run < ps0  # the accumulators discharge
    scale = math.sqrt((ps_run * a2 + w) / (ps0 * a2 + w))
    assert r.metrics["retraction_velocity"] == pytest.approx(s500.safety.retraction_velocity * scale, rel=0.01)
    assert r.metrics["final_position"] < 0.01 * s500.cylinder.stroke  # retracted and settled
    assert r.metrics["settling_time"] is not None
    assert r.metrics["peak_chamber_pressure"] < s500.supply.relief_pressure * 1.05


def test_metering_orifice_closed_form():
    from hydroservo.calcs import run

    out = run("metering_orifice", {"cap_area": "10 cm^2", "rod_end_area": "5 cm^2", "supply_pressure": "100 bar",
                                   "load": "2 kN", "retraction_velocity": "0.05 m/s", "discharge_coefficient": 0.7,
                                   "density": "870 kg/m^3"})
    p1 = (100e5 * 5e-4 + 2000) / 10e-4  # 70 bar
    a0 = 10e-4 * 0.05 / (0.7 * math.sqrt(2 * p1 / 870))
    assert out["safety.cap_pressure"] == pytest.approx(p1)
    assert out["safety.metering_orifice_area"] == pytest.approx(a0)


@pytest.mark.parametrize("command", ["sine-fade", "chirp", "table", "open-loop"])
@pytest.mark.parametrize("path", [S500, IND], ids=lambda p: p.stem)
def test_analytic_dfdt_matches_finite_differences(path, command):
    """df/dt of the channel (command rate, acceleration and jerk chained through the demand,
    lead and valve play or spool; the force table's slope) equals a central difference of
    the whole right-hand side in time, in every row."""
    ch = Channel.from_design(load_design(path))
    ch.set("lead_tz", 0.01)
    ch.set("lead_tp", 0.002)
    ch.set("kacc", 0.004)
    ch.set("k3", 0.8)
    if path == S500:
        ch.set("hysteresis", 0.02)  # play operator: the command enters through the play state
    stroke = ch.get("stroke")
    if command == "table":
        ts = np.linspace(0.0, 1.0, 11)
        ch.set_table("cmd", ts, 0.5 * stroke + 0.01 * stroke * np.sin(3.0 * ts))
        ch.set("cmd_type", L.CMD_TABLE)
        ch.set_table("force", np.linspace(0.0, 1.0, 5), np.array([0.0, 500.0, -300.0, 200.0, 0.0]))
    else:
        ch.set("cmd_type", L.CMD_CHIRP if command == "chirp" else L.CMD_SINE)
        ch.set("cmd_offset", 0.0 if command == "open-loop" else 0.5 * stroke)
        ch.set("cmd_amplitude", 0.3 if command == "open-loop" else 0.05 * stroke)
        ch.set("cmd_f0", 2.0)
        ch.set("cmd_f1", 12.0)
        ch.set("cmd_duration", 1.0)
        ch.set("cmd_fade", 0.5 if command == "sine-fade" else 0.0)
        if command == "open-loop":
            ch.set("control_mode", L.CTRL_OPEN_LOOP)
    y0 = equilibrium(ch, 0.5 * stroke)
    rng = np.random.default_rng(3)
    for t in rng.uniform(0.05, 0.95, 25):
        y = y0.copy()
        y[L.Y_LEAD] = rng.normal(0, 0.05)
        y[L.Y_HYST] = rng.normal(0, 0.05)
        ft = np.empty(L.N_STATES)
        M.dfdt_full(t, y, ch.p, ft)
        fd = channel_time_derivative_fd(ch, t, y, h=1e-6)
        scale = np.abs(fd).max() + 1e-300
        assert np.max(np.abs(ft - fd)) / scale < 1e-5


def test_table_interpolation_is_numpys():
    """The allocation-free table lookup of the compiled model agrees with np.interp (held at
    the ends), including the rows themselves and times outside the table."""
    ts = np.array([0.0, 0.1, 0.25, 0.7, 1.0])
    vs = np.array([1.0, -2.0, 0.5, 3.0, 3.5])
    ch = Channel.from_design(load_design(IND))
    ch.set_table("force", ts, vs)
    p = ch.p
    for t in [-1.0, 0.0, 0.05, 0.1, 0.2, 0.25, 0.69, 0.7, 0.99, 1.0, 2.0]:
        got = M.table_lookup(t, p, L.P_N_FORCE_TABLE, L.P_FORCE_TABLE_T, L.P_FORCE_TABLE_F)
        assert got == pytest.approx(np.interp(t, ts, vs), abs=1e-15)
    p[L.P_N_FORCE_TABLE] = 0
    assert M.table_lookup(0.5, p, L.P_N_FORCE_TABLE, L.P_FORCE_TABLE_T, L.P_FORCE_TABLE_F) == 0.0


def test_bdf_method_agrees_with_rodas5p_and_bad_method_exits_2(s500):
    """`--method bdf` runs the same scenario on the BDF kernel: the same response to the
    tolerance band; an unknown method is a clear input error (exit 2, no traceback)."""
    a = simulate(s500, "sine", {"frequency": "2 Hz", "cycles": "2", "amplitude": "2 in"}, rtol=1e-7)
    b = simulate(s500, "sine", {"frequency": "2 Hz", "cycles": "2", "amplitude": "2 in"}, rtol=1e-7, method="bdf")
    assert np.max(np.abs(a.column("x") - b.column("x"))) < 2e-5 * a.channel.get("stroke")
    assert a.metrics["gain_db"] == pytest.approx(b.metrics["gain_db"], abs=0.01)
    with pytest.raises(InputError):
        simulate(s500, "step", method="euler")
    r = subprocess.run(CLI + ["simulate", str(S500), "--scenario", "step", "--method", "euler"],
                       capture_output=True, text=True)
    assert r.returncode == 2 and "method" in r.stderr and "Traceback" not in r.stderr


def test_spear_segment_boundaries_are_switching_surfaces():
    """The cushion spear's orifice area is one quadratic per segment (seed 000 §4.1): its
    switching function changes sign at every segment boundary and nowhere else, and stays
    positive outside the cushion (no spurious crossing at entry, which has its own)."""
    ch = Channel.from_design(load_design(S500))
    from hydroservo.simulation.run import solver_inputs

    _, p = solver_inputs(ch, equilibrium(ch, 0.5 * ch.get("stroke")))
    for off_n, off_seg in ((L.P_N_SEG_CAP, L.P_SEG_CAP), (L.P_N_SEG_ROD, L.P_SEG_ROD)):
        n = int(p[off_n])
        if n == 0:
            continue
        lengths = p[off_seg:off_seg + 4 * n:4]
        bounds = np.cumsum(lengths)
        pen = np.linspace(-0.1 * bounds[-1], 1.2 * bounds[-1], 20001)
        g = np.array([M._segment_switch(x, p, off_n, off_seg) for x in pen])
        assert np.all(g[pen <= 0] > 0)
        flips = pen[1:][np.sign(g[1:]) * np.sign(g[:-1]) < 0]
        # one sign change per boundary (the last: where the area stops following the spear)
        assert len(flips) == n, (flips, bounds)
        np.testing.assert_allclose(flips, bounds, atol=2 * (pen[1] - pen[0]))


def test_channel_that_cannot_hold_its_load_is_refused_not_run(tmp_path):
    """A valve a million times too large makes the position loop unable to hold the load at rest
    (the Newton start settles elsewhere): the run is refused with the reason, exit 2, instead of
    starting at a stop and reporting that as a result."""
    p = tmp_path / "huge-valve.toml"
    p.write_text(S500.read_text(encoding="utf-8").replace('rated_flow = "84 gpm"', 'rated_flow = "1e6 gpm"'),
                 encoding="utf-8")
    r = subprocess.run(CLI + ["simulate", str(p), "--scenario", "step", "--json"], capture_output=True, text=True)
    assert r.returncode == 2 and "Traceback" not in r.stderr
    assert "no equilibrium" in r.stderr and r.stdout == ""


@pytest.mark.parametrize("sets", [["frequency=1e-9 Hz"], ["cycles=1e12"], ["rate=1e12 Hz"]])
def test_output_grids_beyond_memory_are_refused_before_allocating(sets):
    argv = CLI + ["simulate", str(IND), "--scenario", "sine"]
    for s in sets:
        argv += ["--set", s]
    r = subprocess.run(argv, capture_output=True, text=True, timeout=60)
    assert r.returncode == 2 and "Traceback" not in r.stderr
    err = " ".join(r.stderr.split())  # the console wraps long lines
    assert "GiB" in err and "output samples" in err


@pytest.mark.parametrize("extra, message", [
    (["--set", "amplitude=1 mm", "--set", "amplitude=2 mm"], "a second time"),
    (["--duration", ""], "is empty"),
])
def test_repeated_set_and_empty_duration_are_errors(extra, message):
    r = subprocess.run(CLI + ["simulate", str(IND), "--scenario", "step", *extra], capture_output=True, text=True)
    assert r.returncode == 2 and "Traceback" not in r.stderr
    assert message in " ".join(r.stderr.split())


def test_results_outside_the_sampling_or_the_model_warn():
    """Too few samples per period of the command, and pressures below vacuum with the cavitation
    floor switched off, are said in the run's warnings (and in --json)."""
    d = load_design(IND)
    r = simulate(d, "sine", {"frequency": "400 Hz", "rate": "1000 Hz", "cycles": "2"})
    assert any("samples per period" in w for w in r.warnings)
    ok = simulate(d, "sine", {"frequency": "2 Hz", "cycles": "2"})
    assert not any("samples per period" in w for w in ok.warnings)
    hop = load_design(EXAMPLES.parent / "benchmarks" / "designs" / "industrial-chirp-hopsan.toml")
    hop = hop.model_copy(update={"fluid": hop.fluid.model_copy(update={"cavitation": "none"})})
    r = simulate(hop, "chirp", {"amplitude": "0.05 m", "f0": "0.5 Hz", "f1": "10.5 Hz", "position": "0.15 m"}, rtol=1e-5)
    assert r.metrics["min_chamber_pressure"] < -101325.0
    assert any("below vacuum" in w for w in r.warnings)


def test_precompile_reports_a_job_it_cannot_run(tmp_path):
    """`python -m hydroservo.precompile`: a job whose input cannot be read says so
    (its kernels then compile on first use) instead of failing the others."""
    from hydroservo.precompile import precompile

    took = precompile({"channel": str(tmp_path / "missing.toml")}, processes=1)
    assert took["channel"].startswith("not compiled") and "missing.toml" in took["channel"]
