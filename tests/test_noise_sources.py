"""Noise sources of the servo loop (seed 000 §7.1 noise tests): transducer noise (position and port
pressures) as a random-phase multisine, and the supply's pump pulsation.  Checked against closed
forms: the multisine's rms and band, the model's explicit time derivative against a central
difference of the right-hand side, and the loop following its measured position inside its
bandwidth."""

from __future__ import annotations

import math

import numpy as np
import pytest

from hydroservo.design import load_design
from hydroservo.errors import DesignFileError
from hydroservo.simulation import channel_model as M
from hydroservo.simulation import layout as L
from hydroservo.simulation.channel import Channel
from hydroservo.simulation.run import equilibrium
from hydroservo.simulation.scenarios import simulate

from conftest import S500_PATH, channel_time_derivative_fd


@pytest.fixture(scope="module")
def design():
    return load_design(S500_PATH)


def _noisy(d, position=0.0, pressure=0.0, bandwidth=200.0, pulsation=0.0, seed=0):
    tr = d.transducers.model_copy(update={"position_noise": position, "pressure_noise": pressure,
                                          "bandwidth": bandwidth, "seed": seed})
    upd = {"transducers": tr}
    if pulsation:
        # a constant supply (the Series 500's accumulators and dampener leave no pulsation: §2.1)
        upd["supply"] = d.supply.model_copy(update={"pulsation": pulsation, "pulsation_frequency": 270.0,
                                                     "accumulator_gas_volume": None})
    return d.model_copy(update=upd)


def test_multisine_has_the_rms_and_band_asked_for(design):
    ch = Channel.from_design(_noisy(design, position=1e-5, pressure=2e4, bandwidth=150.0, seed=3))
    n = int(ch.get("noise_n"))
    assert n == L.MAX_NOISE
    t = np.arange(0.0, 40.0, 2.5e-4)
    for off, sigma in ((L.P_NOISE_X, 1e-5), (L.P_NOISE_P1, 2e4), (L.P_NOISE_P2, 2e4)):
        v = np.array([M.multisine(ti, ch.p, off, n)[0] for ti in t])
        assert np.sqrt(np.mean(v ** 2)) == pytest.approx(sigma, rel=0.03)
        w = ch.p[off + 1:off + 3 * n:3]
        assert w.max() <= 2 * math.pi * 150.0 and w.min() > 0.0
        # one component per slice of the band: flat in power
        assert np.all(np.diff(np.sort(w)) > 0) and np.histogram(w, bins=4)[0].min() >= 7
    p1 = ch.p[L.P_NOISE_P1:L.P_NOISE_P1 + 3 * n]
    p2 = ch.p[L.P_NOISE_P2:L.P_NOISE_P2 + 3 * n]
    assert not np.allclose(p1, p2)   # the two transducers are independent


@pytest.mark.parametrize("loop", ["acceleration", "position"])
def test_time_derivative_of_the_noisy_model_is_exact(design, loop):
    """df/dt at fixed state (the Rosenbrock solver's non-autonomous term) against a central difference
    of the right-hand side in time, with transducer noise and supply pulsation on."""
    d = _noisy(design, position=1e-5, pressure=2e4, pulsation=3e5)
    if loop == "position":
        d = d.model_copy(update={"control": d.control.model_copy(
            update={"loop": "position", "position_loop_frequency": None, "position_loop_damping": None,
                    "position_loop_gain": 20.0})})
    d = d.model_copy(update={"control": d.control.model_copy(
        update={"dynamic_pressure_feedback_gain": 3e-6, "dynamic_pressure_feedback_frequency": 1.0})})
    ch = Channel.from_design(d)
    y = equilibrium(ch, 0.3)
    y[L.Y_DPF] *= 0.95
    for t in (0.0123, 0.377):
        ft = np.empty(L.N_STATES)
        M.dfdt_full(t, y, ch.p, ft)
        fd = channel_time_derivative_fd(ch, t, y)
        assert np.max(np.abs(fd)) > 0
        np.testing.assert_allclose(ft, fd, rtol=1e-5, atol=1e-6 * np.max(np.abs(fd)))


def test_the_loop_follows_its_measured_position_inside_its_bandwidth(design):
    """Position noise below the 0.5 Hz position loop: the loop holds the measured position, so the
    piston moves by minus the noise (the transducer's error becomes the jack's)."""
    sigma = 1e-3
    d = _noisy(design, position=sigma, bandwidth=0.08, seed=1)
    # without the valve's play (0.5 % resolution), whose dead band the integrating servo only crosses in time
    d = d.model_copy(update={"servovalve": d.servovalve.model_copy(update={"threshold": 0.0})})
    r = simulate(d, "step", {"amplitude": "1e-6 m", "start": "0 s"}, duration=60.0)
    ch = Channel.from_design(d)
    t = r.t[:r.n_valid]
    sel = t > 10.0
    n = np.array([M.multisine(ti, ch.p, L.P_NOISE_X, int(ch.get("noise_n")))[0] for ti in t[sel]])
    dev = r.column("x")[sel] - r.column("command")[sel]
    assert np.corrcoef(dev, n)[0, 1] < -0.97
    assert np.std(dev) == pytest.approx(np.std(n), rel=0.1)


def test_pulsation_needs_its_frequency_and_a_constant_supply(design, tmp_path):
    text = S500_PATH.read_text().replace('[supply]\n', '[supply]\npulsation = "20 psi"\n', 1)
    f = tmp_path / "d.toml"
    f.write_text(text)
    with pytest.raises(DesignFileError, match="pulsation"):
        load_design(f)
