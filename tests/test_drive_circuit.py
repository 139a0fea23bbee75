"""The Series 500 drive circuit as the simulator runs it: the acceleration servo of seed 000 §6.7
(Fig. 6.9, eqs. 6.33-6.34), checked against the closed forms the seed derives and against the
simulated channel."""

from __future__ import annotations

import math

import numpy as np
import pytest

from hydroservo.design import load_design
from hydroservo.errors import DesignFileError
from hydroservo.linear.describing import simulated_response
from hydroservo.linear.linearize import bandwidths, linearize
from hydroservo.simulation import layout as L
from hydroservo.simulation.channel import Channel
from hydroservo.simulation.run import equilibrium

from conftest import S500_PATH, assert_jacobian_columns

W0 = 2 * math.pi * 0.95     # §6.7: the notch of Fig. 6.10 at the position loop's w0
ZETA = 1.15                 # the example's damping (0.5 Hz position bandwidth)


@pytest.fixture(scope="module")
def design():
    return load_design(S500_PATH)


def _with_k3(d, k3):
    return d.model_copy(update={"control": d.control.model_copy(update={"velocity_feedforward": k3})})


def _db(h):
    return 20 * np.log10(np.abs(h))


def _no_pressure_feedback(d):
    return d.model_copy(update={"control": d.control.model_copy(update={"pressure_feedback_gain": 0.0})})


def _plant(d, f):
    """P(j w): the jack's velocity per unit velocity demand, from the open-loop linearisation (coil
    current in, velocity out) over the no-load gain the demand is scaled by (current = demand / gain)."""
    ol = linearize(d, loop="open")
    return ol.frequency_response(f, "command", "velocity") / Channel.from_design(d).get("valve_velocity_gain")


def test_example_runs_the_acceleration_servo(design):
    ch = Channel.from_design(design)
    assert int(ch.get("control_mode")) == L.CTRL_ACCEL
    assert ch.get("w0sq") == pytest.approx(W0**2)            # the seed's 10 K2
    assert ch.get("k1d") == pytest.approx(2 * ZETA * W0)     # the seed's 10 K1
    assert L.Y_VDEM in ch.active_states()
    # integral action: held exactly where commanded, the velocity demand feeding the leakage
    x0 = 0.3
    y = equilibrium(ch, x0)
    assert y[L.Y_X] == pytest.approx(x0, abs=1e-12)
    assert y[L.Y_VDEM] > 0


def test_closed_loop_is_fig_6_9_around_the_jack(design):
    """Fig. 6.9 with the jack as P(s) (velocity per demand; the seed's 'pure integrator' is P = 1):
    s vdem = a_c + w0^2 (x_c - x) + 2 zeta w0 (K3 v_c - v), s x = P vdem, so for one trajectory
    x / x_c = (s^2 + 2 zeta w0 K3 s + w0^2) / (s^2 / P + 2 zeta w0 s + w0^2) and for a position command
    alone w0^2 / (s^2 / P + 2 zeta w0 s + w0^2).  The closed-loop linearisation against this formula
    on the open-loop one: two linearisations of the same compiled model."""
    d = _no_pressure_feedback(design)
    f = np.array([0.1, 0.3, 0.5, 0.8, 1.5, 3.0, 6.0])
    s = 2j * np.pi * f
    P = _plant(d, f)
    k1d = 2 * ZETA * W0
    for k3 in (1.0, 0.0):
        lm = linearize(_with_k3(d, k3))
        want = (s**2 + k1d * k3 * s + W0**2) / (s**2 / P + k1d * s + W0**2)
        np.testing.assert_allclose(lm.frequency_response(f, "trajectory", "acceleration"), want, rtol=1e-3, atol=1e-5)
        want_pos = W0**2 / (s**2 / P + k1d * s + W0**2)
        np.testing.assert_allclose(lm.frequency_response(f, "command", "position"), want_pos, rtol=1e-3, atol=1e-5)


def test_notch_without_k3_and_flat_with_it(design):
    """Fig. 6.10: without K3 the numerator s^2 + w0^2 puts a notch at 0.95 Hz whatever the jack;
    Fig. 6.11: with K3 = K1 the acceleration response is flat; the position loop alone has the
    seed's 0.5 Hz bandwidth."""
    no_k3 = linearize(_with_k3(design, 0.0))
    assert _db(no_k3.frequency_response(np.array([0.95]), "trajectory", "acceleration"))[0] < -40
    assert _db(no_k3.frequency_response(np.array([0.5, 2.0]), "trajectory", "acceleration")).max() < -3
    full = linearize(design)
    flat = _db(full.frequency_response(np.logspace(-1, 1, 40), "trajectory", "acceleration"))
    assert np.max(np.abs(flat)) < 1.5     # to 10 Hz, with the oil column and the valve in the loop
    assert np.max(np.abs(flat[:20])) < 0.8     # to 1 Hz: "almost a straight line" (Fig. 6.11)
    assert bandwidths(full)["bandwidth_3db"] == pytest.approx(0.5, rel=0.1)


def test_simulated_stepped_sines_agree_with_the_linearisation(design):
    """The nonlinear channel driven by 1 mm sine trajectories (acceleration over commanded
    acceleration) against the linearised model at the same frequencies."""
    f = np.array([2.0, 5.0, 10.0])
    lin = _db(linearize(design).frequency_response(f, "trajectory", "acceleration"))
    sim = simulated_response(design, f, 0.001, None, "acceleration", matched=True)
    np.testing.assert_allclose(20 * np.log10(sim["gain"]), lin, atol=1.5)
    no_k3 = _with_k3(design, 0.0)
    sim0 = simulated_response(no_k3, np.array([0.95, 3.0]), 0.005, None, "acceleration", matched=True)
    lin0 = _db(linearize(no_k3).frequency_response(np.array([3.0]), "trajectory", "acceleration"))
    assert 20 * np.log10(sim0["gain"][0]) < -12      # the notch, filled a little by friction and the valve's play
    assert 20 * np.log10(sim0["gain"][1]) == pytest.approx(lin0[0], abs=1.5)


def test_acceleration_loop_needs_its_frequency_and_damping(tmp_path):
    text = S500_PATH.read_text(encoding="utf-8")
    bad = tmp_path / "bad.toml"
    bad.write_text(text.replace("position_loop_damping = 1.15", ""), encoding="utf-8")
    with pytest.raises(DesignFileError) as exc:
        load_design(bad)
    assert "position_loop_damping" in str(exc.value)
    bad.write_text(text.replace('loop = "acceleration"', 'loop = "position"'), encoding="utf-8")
    with pytest.raises(DesignFileError) as exc:
        load_design(bad)
    assert "applies only with control.loop" in str(exc.value)


def _feedback(d, static=0.0, dynamic=0.0, corner=1.0):
    c = d.control.model_copy(update={"pressure_feedback_gain": static, "dynamic_pressure_feedback_gain": dynamic,
                                     "dynamic_pressure_feedback_frequency": corner if dynamic else None})
    return d.model_copy(update={"control": c})


def test_dynamic_pressure_feedback_damps_without_the_static_load_sensitivity(design):
    """Seed 000 §6.2, eq. 6.23: pressure feedback damps the oil-column mode 'but has the disadvantage of
    increased load sensitivity'; through tau s / (1 + tau s) 'at low frequencies H = 0 and the load
    stiffness is not affected'.  Compliance to an external force at 0.01 Hz and the mode's damping."""
    def mode_and_compliance(d):
        lm = linearize(d)
        mode = min((m for m in lm.modes() if m["oscillatory"] and m["frequency"] > 5), key=lambda m: m["frequency"])
        return mode["damping"], abs(lm.frequency_response(np.array([0.01]), "force", "position")[0])

    z0, c0 = mode_and_compliance(_feedback(design))
    zs, cs = mode_and_compliance(_feedback(design, static=6e-6))
    zd, cd = mode_and_compliance(_feedback(design, dynamic=6e-6))
    assert z0 < 0.02 and zs > 0.2 and zd > 0.2           # both damp the 13-19 Hz oil-column mode
    assert cs > 5 * c0                                  # the static path makes the jack soft to load changes
    assert cd == pytest.approx(c0, rel=0.05)            # the dynamic one leaves it as without feedback


def test_dynamic_pressure_feedback_jacobian_and_run(design):
    d = _feedback(design, dynamic=6e-6)
    ch = Channel.from_design(d)
    assert L.Y_DPF in ch.active_states()
    y = equilibrium(ch, 0.3)
    a1, a2 = ch.get("area_cap"), ch.get("area_rod")
    assert y[L.Y_DPF] == pytest.approx(y[L.Y_P1L] * a1 - y[L.Y_P2L] * a2)   # the low-pass holds the static force
    y2 = y.copy()
    y2[L.Y_DPF] *= 0.9
    y2[L.Y_V] = 0.01
    assert_jacobian_columns(ch, y2, (L.Y_DPF, L.Y_P1L, L.Y_P2L))
    from hydroservo.simulation.scenarios import simulate

    r = simulate(d, "step", {"amplitude": "5 mm"})
    assert abs(r.column("x")[-1] - (r.column("command")[-1])) < 1e-4
