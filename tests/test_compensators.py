"""The drive circuit's damping and compensation options of seed 000 §6.2 and Fig. 6.3: acceleration
feedback, the oil-stiffness compensation H_c1 (eq. 6.19) and the double lead H_c3 (eq. 6.21), on
the Series 500 jack, against closed forms of the ideal-valve jack of eq. 6.24."""

from __future__ import annotations

import math

import numpy as np
import pytest

from hydroservo.design import load_design
from hydroservo.errors import DesignFileError
from hydroservo.linear.linearize import linearize, loop_transfer
from hydroservo.simulation import channel_model as M
from hydroservo.simulation import layout as L
from hydroservo.simulation.channel import Channel
from hydroservo.simulation.run import equilibrium
from hydroservo.simulation.scenarios import simulate

from conftest import S500_PATH, assert_jacobian_columns, channel_time_derivative_fd


@pytest.fixture(scope="module")
def design():
    """The Series 500 jack without its pressure feedback: the oil-column mode nearly undamped."""
    d = load_design(S500_PATH)
    return _ctl(d, pressure_feedback_gain=0.0)


def _ctl(d, **kw):
    return d.model_copy(update={"control": d.control.model_copy(update=kw)})


def _oil_mode(d, fast_valve=False):
    """The jack's oil-column mode (lowest oscillatory mode above 5 Hz), linearised at mid-stroke;
    ``fast_valve``: the spool 20 times faster, the ideal valve of eq. 6.24."""
    ch = Channel.from_design(d)
    if fast_valve:
        ch.set("valve_wn", 20 * ch.get("valve_wn"))
    lm = linearize(d, channel=ch)
    return min((m for m in lm.modes() if m["oscillatory"] and m["frequency"] > 5), key=lambda m: m["frequency"]), lm


def _flow_gain_ratio(d, lm):
    """Flow gain of the valve at the operating point over its no-load gain, sqrt((p_s - p_r - p_L) / (p_s -
    p_r)) with p_L the load pressure referred to the cap area (Merritt 1967 eq. 5-18 for matched edges)."""
    ch = Channel.from_design(d)
    ps, pr = ch.get("supply_pressure"), ch.get("return_pressure")
    op = lm.operating_point
    pl = op["cap_pressure"] - op["rod_pressure"] * ch.get("area_rod") / ch.get("area_cap")
    return math.sqrt((ps - pr - pl) / (ps - pr))


def test_acceleration_feedback_adds_the_damping_of_the_closed_form(design):
    """Seed 000 §6.2: acceleration feedback, 'a very elegant damping method'.  On the jack of eq. 6.24,
    s^2 / w0^2 + 1 = K_v x / (s y), a velocity demand less K_a s^2 y adds K_f K_a s to the oil column's
    characteristic polynomial: damping K_f K_a w0 / 2, K_f the valve's flow gain at the operating point
    over the no-load gain the demand is scaled by.  Small gains (the linear term), the ideal valve."""
    m0, lm0 = _oil_mode(design, fast_valve=True)
    w0 = 2 * math.pi * m0["frequency"]
    kf = _flow_gain_ratio(design, lm0)
    for ka in (1e-4, 3e-4):
        m1, _ = _oil_mode(_ctl(design, acceleration_feedback_gain=ka, acceleration_feedback_frequency=3000.0),
                          fast_valve=True)
        assert m1["damping"] - m0["damping"] == pytest.approx(kf * ka * w0 / 2, rel=0.05)
    # with the Series 500 valve (35 Hz) it still damps the mode, less for the valve's lag at 13 Hz
    m0v, _ = _oil_mode(design)
    m1v, _ = _oil_mode(_ctl(design, acceleration_feedback_gain=3e-3, acceleration_feedback_frequency=200.0))
    assert m0v["damping"] < 0.01 and m1v["damping"] > 0.08


def test_oil_stiffness_compensation_stiffens_the_oil_column_as_eq_6_24_says(design):
    """Eq. 6.24: s y = K_v [x - F / C_h] - s F / C_o; H_c1 = s / (K_v C_o) (eq. 6.19) adds back c s F / C_o
    in velocity demand, so the oil column acts as one of stiffness C_o / (1 - c K_f): the mode at
    w0 / sqrt(1 - c K_f).  C_o from the blocked-port mode (M w_b^2), the ideal valve."""
    m0, lm0 = _oil_mode(design, fast_valve=True)
    kf = _flow_gain_ratio(design, lm0)
    blocked = [m for m in linearize(design, valve="closed").modes() if m["oscillatory"]]
    c_o = Channel.from_design(design).get("mass") * (2 * math.pi * min(m["frequency"] for m in blocked)) ** 2
    for c in (0.25, 0.5, 0.75):
        m1, _ = _oil_mode(_ctl(design, oil_stiffness_compensation=c / c_o,
                               oil_stiffness_compensation_frequency=3000.0), fast_valve=True)
        assert m1["frequency"] == pytest.approx(m0["frequency"] / math.sqrt(1 - c * kf), rel=0.03)


def test_double_lead_is_eq_6_21(design):
    """Eq. 6.21, H_c3 = (1 + tau_v s)^2 / (1 + tau_1 s)^2: the second stage's state lags the first
    stage's output by 1 / (1 + tau_1 s), the first's by the same of the demand, so their ratio in the
    linearised loop is exactly (1 + tau_v s) / (1 + tau_1 s); the loop transfer carries both stages."""
    fz, fp = 31.8, 318.0      # tau_v = 5 ms, tau_1 = 0.5 ms
    d2 = _ctl(design, lead_zero_frequency=fz, lead_pole_frequency=fp, lead_stages=2)
    ch = Channel.from_design(d2)
    assert {L.Y_LEAD, L.Y_LEAD2} <= set(ch.active_states())
    lm = linearize(d2)
    f = np.array([1.0, 10.0, 31.8, 100.0, 318.0])
    s = 2j * np.pi * f
    i1, i2 = lm.states.index("lead"), lm.states.index("lead2")
    resp = [np.linalg.solve(si * np.eye(len(lm.states)) - lm.A, lm.B[:, 0]) for si in s]
    ratio = np.array([r[i2] / r[i1] for r in resp])
    np.testing.assert_allclose(ratio, (1 + s / (2 * np.pi * fz)) / (1 + s / (2 * np.pi * fp)), rtol=1e-6)


@pytest.mark.parametrize("loop", ["acceleration", "position"])
def test_loop_transfer_closes_on_the_simulators_poles(design, loop):
    """The loop broken at the current input (the margins' L(s)) with every option on: 1 + L(p) = 0 at
    each pole p of the closed-loop linearisation, the two built separately from the same kernel."""
    d = _ctl(design, acceleration_feedback_gain=1e-3, acceleration_feedback_frequency=150.0,
             oil_stiffness_compensation=3e-8, oil_stiffness_compensation_frequency=200.0,
             dynamic_pressure_feedback_gain=2e-6, dynamic_pressure_feedback_frequency=1.0,
             pressure_feedback_gain=3e-6, lead_zero_frequency=31.8, lead_pole_frequency=318.0, lead_stages=2)
    if loop == "position":
        d = _ctl(d, loop="position", position_loop_frequency=None, position_loop_damping=None,
                 position_loop_gain=20.0)
    sys_l, _ = loop_transfer(d)
    poles = [p for p in linearize(d).poles() if 0.5 < abs(p) < 2e4]
    assert len(poles) >= 6
    for p in poles:
        lp = complex(np.asarray(sys_l(p)).ravel()[0])
        assert abs(1 + lp) < 1e-6 * max(1.0, abs(lp))


def test_options_need_their_frequencies(design, tmp_path):
    text = S500_PATH.read_text(encoding="utf-8")
    for extra, field in (('acceleration_feedback_gain = "1e-3 s"\n', "acceleration_feedback_frequency"),
                         ('oil_stiffness_compensation = "7e-8 m/N"\n', "oil_stiffness_compensation_frequency"),
                         ("lead_stages = 2\n", "lead_stages")):
        f = tmp_path / "d.toml"
        f.write_text(text.replace('loop = "acceleration"', extra + 'loop = "acceleration"', 1), encoding="utf-8")
        with pytest.raises(DesignFileError) as exc:
            load_design(f)
        assert field in str(exc.value)


def test_slopes_and_time_derivative_with_every_option(design):
    """The analytic Jacobian columns and df/dt of the channel with acceleration feedback, the
    oil-stiffness compensation and the double lead on (transducer noise on for df/dt) against
    central differences of the right-hand side."""
    d = _ctl(design, acceleration_feedback_gain=2e-3, acceleration_feedback_frequency=150.0,
             oil_stiffness_compensation=3e-8, oil_stiffness_compensation_frequency=200.0,
             lead_zero_frequency=31.8, lead_pole_frequency=318.0, lead_stages=2)
    tr = d.transducers.model_copy(update={"position_noise": 1e-5, "pressure_noise": 2e4})
    d = d.model_copy(update={"transducers": tr})
    for loop in ("acceleration", "position"):
        dd = d if loop == "acceleration" else _ctl(d, loop="position", position_loop_frequency=None,
                                                    position_loop_damping=None, position_loop_gain=20.0)
        ch = Channel.from_design(dd)
        assert {L.Y_ACF, L.Y_OSC, L.Y_LEAD2} <= set(ch.active_states())
        y = equilibrium(ch, 0.3)
        a1, a2 = ch.get("area_cap"), ch.get("area_rod")
        assert y[L.Y_OSC] == pytest.approx(y[L.Y_P1L] * a1 - y[L.Y_P2L] * a2)   # at rest: the static force
        y[L.Y_V], y[L.Y_ACF], y[L.Y_OSC] = 0.02, 0.015, 0.97 * y[L.Y_OSC]
        y[L.Y_LEAD2] += 0.002
        assert_jacobian_columns(ch, y, (L.Y_X, L.Y_V, L.Y_P1L, L.Y_P2L, L.Y_ACF, L.Y_OSC, L.Y_LEAD, L.Y_LEAD2,
                                        L.Y_VDEM), t=0.05)
        for t in (0.0123, 0.377):
            ft = np.empty(L.N_STATES)
            M.dfdt_full(t, y, ch.p, ft)
            fd = channel_time_derivative_fd(ch, t, y)
            np.testing.assert_allclose(ft, fd, rtol=1e-5, atol=1e-6 * np.max(np.abs(fd)))


def test_a_step_with_acceleration_feedback_settles_on_the_command(design):
    d = _ctl(design, acceleration_feedback_gain=3e-3, acceleration_feedback_frequency=200.0)
    r = simulate(d, "step", {"amplitude": "5 mm"})
    assert r.column("x")[-1] == pytest.approx(r.column("command")[-1], abs=1e-4)


def test_acceleration_feedback_on_the_platform_damps_its_oil_column_modes():
    """Each leg's accelerometer on the platform identified from the seed's mode table (loops closed,
    current feedback, no pressure feedback): the oil-column modes (heave 8.6 Hz and above) gain
    damping and heave turns stable; the coupled platform's analytic Jacobian stays exact."""
    import dataclasses

    from hydroservo.platform import load_platform
    from hydroservo.platform.dynamics import PlatformModel
    from hydroservo.platform.modes import linearised_modes

    from conftest import EXAMPLES

    pl = load_platform(EXAMPLES / "cae-series500-identified-platform.toml")

    def model(**kw):
        acts = [_ctl(a, pressure_feedback_gain=0.0, **kw) for a in pl.actuators]
        return PlatformModel.from_platform(dataclasses.replace(pl, actuators=acts))

    def modes(m):
        return sorted(linearised_modes(m, valves="open")[0], key=lambda mode: mode.frequency)

    bare = modes(model())
    m = model(acceleration_feedback_gain=3e-3, acceleration_feedback_frequency=200.0)
    fed = modes(m)
    heave = [mode for mode in fed if mode.label == "heave"][0]
    assert [mode for mode in bare if mode.label == "heave"][0].damping < 0 < heave.damping
    for b, f in zip(bare, fed):
        if b.frequency > 8.0:
            assert f.damping > b.damping + 0.003, (b, f)
    y = m.equilibrium()
    y[6:12] += 0.01
    J = m.jacobian(y)
    for k in range(len(y)):
        h = 1e-6 * max(abs(y[k]), 1.0)
        yp, ym = y.copy(), y.copy()
        yp[k] += h
        ym[k] -= h
        col = (m.derivatives(yp) - m.derivatives(ym)) / (2 * h)
        np.testing.assert_allclose(J[:, k], col, rtol=1e-4, atol=1e-5 * max(np.max(np.abs(col)), 1e-30))
