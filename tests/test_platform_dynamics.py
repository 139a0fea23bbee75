"""Coupled platform dynamics and hydraulic modes (hydroservo.platform.dynamics, .modes).

Independent references: the static leg forces of the numpy kinematics (seed 000 §2.3.4:
about 3,720 lb per jack at neutral), the numpy leg-rate kinematics, a Newton-Euler
residual written about the centre of gravity, finite differences of the compiled
right-hand side, a single channel carrying a sixth of the payload (vertical legs: the
coupled heave step must be that channel's step), the closed-form heave frequency
sqrt(sum k n_z^2 / m) and seed eq. 2.26."""

import json
import math
import subprocess
import sys
import tomllib

import numpy as np
import pytest

from hydroservo.platform import dynamics_layout as D
from hydroservo.platform import dynamics_model as DM
from hydroservo.platform import kinematics as K
from hydroservo.platform import modes as MO
from hydroservo.platform.dynamics import PlatformModel, run_platform
from hydroservo.platform.geometry import load_platform, parse_platform
from hydroservo.platform.scenarios import simulate_platform
from hydroservo.simulation import layout as CL
from hydroservo.simulation.run import equilibrium, run_channel

from conftest import EXAMPLES

LBF = 4.4482216152605
S500_PLATFORM = EXAMPLES / "cae-series500-platform.toml"
CLI = [sys.executable, "-m", "hydroservo.cli.main"]


@pytest.fixture(scope="module")
def p500():
    return load_platform(S500_PLATFORM)


@pytest.fixture(scope="module")
def model(p500):
    return PlatformModel.from_platform(p500)


@pytest.fixture(scope="module")
def y_eq(model):
    return model.equilibrium()


def test_equilibrium_holds_the_seed_jack_load(model, y_eq, p500):
    d = model.derivatives(y_eq)
    assert np.max(np.abs(d[:12])) < 1e-9
    ws_p = model.p.copy()
    DM.leg_forces(0.0, y_eq, ws_p, DM.workspace_array(ws_p, DM.WS_MAIN), np.empty(model.n_states), False)
    f = ws_p[D.PW_FORCE:D.PW_FORCE + 6]
    # each jack carries the static share the numpy statics give, 3,720 lb at neutral (seed §2.3.4)
    np.testing.assert_allclose(f, K.static_leg_forces(p500, y_eq[:6]), rtol=1e-6)
    assert abs(f.mean() / LBF - 3720) < 10


def test_leg_accelerations_match_numpy_kinematics(model, p500):
    rng = np.random.default_rng(3)
    p = model.p.copy()
    ws = DM.workspace_array(p, DM.WS_CMD)
    for _ in range(5):
        q = rng.uniform(-1, 1, 6) * [0.2, 0.2, 0.2, 0.15, 0.15, 0.15]
        qd = rng.uniform(-1, 1, 6) * 0.5
        qdd = rng.uniform(-1, 1, 6) * 3.0
        DM.leg_accelerations(q, qd, qdd, p, ws)
        ref = K.leg_rates(p500, q, qd, qdd)
        np.testing.assert_allclose(ws[DM._L:DM._L + 6], ref.lengths, rtol=1e-13)
        np.testing.assert_allclose(ws[DM._LD:DM._LD + 6], ref.velocities, rtol=1e-11, atol=1e-14)
        np.testing.assert_allclose(ws[DM._LDDC:DM._LDDC + 6], ref.accelerations, rtol=1e-10, atol=1e-12)


def test_body_acceleration_satisfies_newton_euler_about_the_cg(model):
    """Random pose, rates and leg forces: the compiled accelerations satisfy m a_c = F and
    I_w alpha + w x I_w w = M_c, written independently about the cg with numpy."""
    rng = np.random.default_rng(5)
    p = model.p.copy()
    ws = DM.workspace_array(p, DM.WS_MAIN)
    m = p[D.PP_MASS]
    cg = p[D.PP_CG:D.PP_CG + 3]
    ib = p[D.PP_INERTIA:D.PP_INERTIA + 9].reshape(3, 3)
    g = np.array([0, 0, -p[D.PP_GRAVITY]])
    for _ in range(5):
        q = rng.uniform(-1, 1, 6) * [0.1, 0.1, 0.1, 0.2, 0.2, 0.2]
        qd = rng.uniform(-1, 1, 6)
        F = rng.uniform(1e4, 3e4, 6)
        qdd = np.empty(6)
        DM.leg_geometry(q, qd, p, ws)
        DM.body_acceleration(q, qd, F, p, ws, qdd, np.empty(36), False)
        R = K.rotation(*q[3:])
        w = K.angular_velocity(q, qd)
        alpha = K.angular_acceleration(q, qd, qdd)
        rc = R @ cg
        a_c = qdd[:3] + np.cross(alpha, rc) + np.cross(w, np.cross(w, rc))
        lv = K.leg_vectors(p500_of(model), q)
        n = lv / np.linalg.norm(lv, axis=1)[:, None]
        r = p500_of(model).top @ R.T
        force = (F[:, None] * n).sum(axis=0)
        moment_c = sum(np.cross(r[i] - rc, F[i] * n[i]) for i in range(6))
        iw = R @ ib @ R.T
        np.testing.assert_allclose(m * a_c, force + m * g, rtol=1e-10, atol=1e-6)
        np.testing.assert_allclose(iw @ alpha + np.cross(w, iw @ w), moment_c, rtol=1e-9, atol=1e-5)


def p500_of(model):
    return model.platform


def test_jacobian_matches_finite_differences(model, y_eq):
    assert model.shared_supply  # the Series 500's power unit: its node's row and column checked too
    rng = np.random.default_rng(11)
    y = y_eq.copy()
    y[:6] += rng.uniform(-1, 1, 6) * 0.02
    y[6:12] += rng.uniform(-1, 1, 6) * 0.05
    J = model.jacobian(y, 0.3)
    Jn = np.zeros_like(J)
    for j in range(len(y)):
        h = max(abs(y[j]), 1e-3) * 1e-7
        yp, ym = y.copy(), y.copy()
        yp[j] += h
        ym[j] -= h
        Jn[:, j] = (model.derivatives(yp, 0.3) - model.derivatives(ym, 0.3)) / (2 * h)
    scale = np.abs(Jn).max(axis=1, keepdims=True) + 1e-30
    assert np.max(np.abs(J - Jn) / scale) < 1e-4


def _vertical_platform(tmp_path):
    """A platform with vertical legs: top joints straight above the base joints."""
    raw = tomllib.loads(S500_PLATFORM.read_text())
    ang = np.radians([0, 60, 120, 180, 240, 300])
    rad = 1.5
    joints = [[f"{rad * math.cos(a)} m", f"{rad * math.sin(a)} m", "0 m"] for a in ang]
    raw["geometry"] = {"base_joints": joints, "top_joints": joints}
    raw["payload"]["cg"] = ["0 m", "0 m", "0 m"]
    raw["legs"].pop("scatter", None)   # six identical jacks
    return parse_platform(raw, "vertical", str(EXAMPLES))


def _identical_jacks():
    """The Series 500 platform with six identical jacks (no legs.scatter)."""
    raw = tomllib.loads(S500_PLATFORM.read_text())
    raw["legs"].pop("scatter", None)
    return parse_platform(raw, "identical", str(EXAMPLES))


def test_vertical_legs_heave_step_equals_one_channel_with_a_sixth_of_the_payload(tmp_path):
    pl = _vertical_platform(tmp_path)
    model = PlatformModel.from_platform(pl)
    m_leg = model.p[D.PP_MASS] / 6
    # the single channel: a sixth of the payload, vertical, its own mass and gravity
    ch = model.channels[0].copy()
    ch.set("mass", m_leg)
    ch.set("gravity_axial", pl.gravity)
    ch.set("control_mode", ch.get("closed_loop_mode"))   # the design's loop (the acceleration servo)
    x0 = pl.length_neutral - model.p[D.PP_LMIN]
    amp, t0 = 0.02, 0.05
    ch.set("cmd_type", CL.CMD_STEP)
    ch.set("cmd_offset", x0)
    ch.set("cmd_amplitude", amp)
    ch.set("cmd_t0", t0)
    c_eq = ch.copy()
    c_eq.set("cmd_type", CL.CMD_CONST)
    yc = equilibrium(c_eq, x0)
    t = np.linspace(0, 0.6, 301)
    rc = run_channel(ch, yc, 0.6, t, rtol=1e-9, tstops=[t0])
    # the platform: same state in every leg, pose from the leg length; the legs share one
    # pump-and-accumulator node, each leg's block a sixth of it: in pure heave each leg draws a
    # sixth of the unit's flow, as the single channel with that sixth does
    assert model.shared_supply and ch.get("pump_flow") == pytest.approx(pl.actuators[0].supply.flow / 6)
    y0 = np.zeros(model.n_states)
    y0[2] = yc[CL.Y_X] - x0
    y0[D.Y_SUPPLY] = yc[CL.Y_PS]
    for i in range(6):
        y0[model.leg_state_index(i, 0):model.leg_state_index(i, model.nh)] = yc[model.hyd]
        model.channel_block(i)[CL.W_Y_FULL:CL.W_Y_FULL + CL.N_STATES] = yc
    model.step(np.zeros(6), [0, 0, amp, 0, 0, 0], t0)
    rp = run_platform(model, y0, 0.6, t, rtol=1e-9, tstops=[t0])
    z = rp.pose()[:, 2] + x0
    assert np.max(np.abs(z - rc.column("x"))) < 1e-6
    assert np.max(np.abs(rp.leg("p1")[:, 0] - rc.column("p1"))) < 1e-3 * ch.get("supply_pressure")
    assert np.max(np.abs(rp.pose()[:, [0, 1, 3, 4, 5]])) < 1e-9
    assert np.max(np.abs(rp.leg("ps")[:, 0] - rc.column("ps"))) < 1e-6 * ch.get("supply_pressure")


def test_heave_mode_closed_form_and_eq_2_26(model, p500):
    closed, info = MO.linearised_modes(model, None, "closed")
    eq226, info226 = MO.stiffness_modes(model, None)
    heave = [m for m in closed if m.label == "heave"]
    assert len(heave) == 1
    # closed form for pure heave of a symmetric platform: k_z = sum k_i n_zi^2
    y = model.copy()
    lv = K.leg_vectors(p500, np.zeros(6))
    nz = lv[:, 2] / np.linalg.norm(lv, axis=1)
    k = np.array(info226["leg_stiffness"])
    f_cf = math.sqrt(np.sum(k * nz**2) / y.p[D.PP_MASS]) / (2 * math.pi)
    assert heave[0].frequency == pytest.approx(f_cf, rel=0.03)
    # the linearised coupled model and eq. 2.26 agree mode by mode (the line volumes and the
    # valve's flow-pressure slope at null are the only differences)
    for a, b in zip(closed, eq226):
        assert a.label == b.label
        assert a.frequency == pytest.approx(b.frequency, rel=0.03)
    labels = sorted(m.label for m in closed)
    assert labels == sorted(["surge-pitch", "surge-pitch", "sway-roll", "sway-roll", "heave", "yaw"])
    # seed §2.3.1: the hydraulic modes lie in about 5 - 30 Hz
    assert all(4.0 < m.frequency < 35.0 for m in closed)


def test_heave_sine_momentum_balance():
    p500 = _identical_jacks()
    r = simulate_platform(p500, "heave-sine", {"amplitude": "1 in", "frequency": "0.5 Hz"}, duration=6.0)
    # symmetric motion of six identical jacks: all six legs carry the same force
    f = r.leg("force")
    assert np.max(np.abs(f - f[:, :1])) < 1e-3 * np.max(np.abs(f))
    # over whole periods the heave acceleration averages out: sum F n_z = m g on average
    t = r.t[:r.n_valid]
    sel = (t >= 2.0) & (t < 6.0)
    nz = np.array([K.leg_vectors(p500, q)[:, 2] / K.inverse(p500, q) for q in r.pose()[sel]])
    lift = np.sum(f[sel] * nz, axis=1)
    assert np.mean(lift) == pytest.approx(model_mass(r) * p500.gravity, rel=2e-3)
    # and the heave acceleration is what the lift minus the weight gives
    assert np.max(np.abs(r.origin_acceleration()[sel, 2] - (lift / model_mass(r) - p500.gravity))) < 1e-6


def model_mass(r):
    return r.model.p[D.PP_MASS]


def test_cli_modes_and_simulate_json(tmp_path):
    out = subprocess.run(CLI + ["platform", "modes", str(S500_PLATFORM), "--json"], capture_output=True, text=True,
                         check=True)
    res = json.loads(out.stdout)
    assert len(res["modes"]) == 6
    assert {"frequency", "damping", "label", "shape"} <= set(res["modes"][0])
    assert len(res["modes"][0]["shape"]) == 6
    assert "operating_point" in res
    out = subprocess.run(CLI + ["platform", "simulate", str(S500_PLATFORM), "-s", "step", "--set", "axis=pitch",
                                "--set", "amplitude=1 deg", "--duration", "1 s", "--json",
                                "--out", str(tmp_path / "r.csv")], capture_output=True, text=True, check=True)
    res = json.loads(out.stdout)
    assert res["metrics"]["response_time_63"] > 0
    assert (tmp_path / "r.csv").stat().st_size > 0
    bad = subprocess.run(CLI + ["platform", "simulate", str(S500_PLATFORM), "-s", "step", "--set", "axis=pitchh"],
                         capture_output=True, text=True)
    assert bad.returncode == 2 and "axis" in bad.stderr + bad.stdout


def test_leg_loads_inverse_dynamics(model, p500):
    from hydroservo.platform.dynamics import leg_loads

    np.testing.assert_allclose(leg_loads(model, np.zeros(6)), K.static_leg_forces(p500, np.zeros(6)), rtol=1e-10)
    # pure heave acceleration a: every leg carries m (g + a) / (6 n_z)   (closed form, symmetric layout)
    a = 0.25 * p500.gravity
    f = leg_loads(model, np.zeros(6), qdd=[0, 0, a, 0, 0, 0])
    lv = K.leg_vectors(p500, np.zeros(6))
    nz = lv[:, 2] / np.linalg.norm(lv, axis=1)
    np.testing.assert_allclose(f, model.p[D.PP_MASS] * (p500.gravity + a) / (6 * nz), rtol=1e-10)
    out = subprocess.run(CLI + ["platform", "loads", str(S500_PLATFORM), "--accel", "z=0.25 g_0", "--json"],
                         capture_output=True, text=True, check=True)
    np.testing.assert_allclose(json.loads(out.stdout)["leg_forces"], f, rtol=1e-9)


def test_waveform_leg_commands_match_the_inverse_kinematics(model, p500):
    """The Chebyshev series along a sine / chirp command gives the same leg commands as the
    closed-form inverse kinematics with the velocity-product terms."""
    m = model.copy()
    m.sine(np.zeros(6), [0.05, -0.03, 0.08, 0.05, -0.08, 0.1], 0.7, fade=0.5)
    assert m.p[D.PP_CHEB_ON] > 0
    p_series = m.p.copy()
    p_exact = m.p.copy()
    p_exact[D.PP_CHEB_ON] = 0.0
    for t in (0.1, 0.37, 0.9, 1.6, 2.25):
        DM._leg_commands(t, p_series)
        DM._leg_commands(t, p_exact)
        for i in range(6):
            blk = D.PP_CHAN0 + i * D.CHAN_SIZE
            for slot, tol in ((CL.W_CMD_EXT, 1e-11), (CL.W_CMD_EXT_VEL, 1e-9), (CL.W_CMD_EXT_ACC, 1e-7)):
                assert p_series[blk + slot] == pytest.approx(p_exact[blk + slot], abs=tol)


def test_dfdt_matches_a_time_difference_of_the_rhs(model):
    m = model.copy()
    m.sine(np.zeros(6), [0.0, 0.0, 0.05, 0.0, 0.03, 0.0], 1.3, fade=0.4)
    y = m.equilibrium()
    rng = np.random.default_rng(2)
    y[6:12] += rng.normal(0, 0.02, 6)
    for t in (0.13, 0.61, 1.7):
        ft = np.empty(m.n_states)
        p = m.p.copy()
        DM.dfdt(t, y, p, ft)
        h = 1e-6
        fd = (m.derivatives(y, t + h) - m.derivatives(y, t - h)) / (2 * h)
        scale = np.max(np.abs(fd)) + 1e-30
        assert np.max(np.abs(ft - fd)) / scale < 1e-4
        assert np.all(ft[:12] == 0.0)


@pytest.mark.parametrize("scenario, sets", [("heave-sine", ["amplitude=100 in"]),
                                            ("step", ["axis=pitch", "amplitude=80 deg"]),
                                            ("chirp", ["amplitude=60 in"])])
def test_platform_commands_beyond_the_legs_stroke_are_refused(scenario, sets):
    argv = CLI + ["platform", "simulate", str(S500_PLATFORM), "-s", scenario]
    for s in sets:
        argv += ["--set", s]
    r = subprocess.run(argv, capture_output=True, text=True, timeout=120)
    assert r.returncode == 2 and "Traceback" not in r.stderr
    assert "beyond their stroke" in " ".join(r.stderr.split())


def test_scattered_jacks_differ_as_drawn():
    """legs.scatter: one deterministic draw per seed; the valve gains, friction and transducer zeros
    of the six legs differ by the stated spread, and the loops hold each leg short by its zero error."""
    p = load_platform(S500_PLATFORM)
    sc = p.spec.legs.scatter
    m1, m2 = PlatformModel.from_platform(p), PlatformModel.from_platform(p)
    same = _identical_jacks()
    m0 = PlatformModel.from_platform(same)
    k = np.array([c.get("k_land") for c in m1.channels]) / m0.channels[0].get("k_land")
    fr = np.array([c.get("coulomb") for c in m1.channels]) / m0.channels[0].get("coulomb")
    bias = m1.p[D.PP_LEG_BIAS:D.PP_LEG_BIAS + 6]
    assert np.array_equal(k, [c.get("k_land") / m0.channels[0].get("k_land") for c in m2.channels])  # reproducible
    rng = np.random.default_rng(sc.seed)
    dg, dfr, dl = (rng.standard_normal(6) for _ in range(3))
    np.testing.assert_allclose(k, 1 + sc.valve_gain * dg, rtol=1e-12)
    np.testing.assert_allclose(fr, np.maximum(1 + sc.friction * dfr, 0.0), rtol=1e-12)
    np.testing.assert_allclose(bias, sc.length * dl, rtol=1e-12)
    # at rest each loop holds its leg at the command less its transducer's zero error (integral action)
    y = m1.equilibrium(np.zeros(6))
    held = K.inverse(p, y[:6]) - K.inverse(p, np.zeros(6))
    np.testing.assert_allclose(held, -bias, atol=2e-6)
