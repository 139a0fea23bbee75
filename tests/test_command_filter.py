"""The analog command filter in front of the drive circuit (seed 000 §6.7: fifth-order elliptic
filters on the computer outputs; §7.1, Figs. 7.10-7.11: the response without and with it), as
the channel simulator integrates it: against the filter's own transfer function and its step
response, and the kernel's slopes against finite differences."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import signal

from hydroservo.design import load_design
from hydroservo.errors import DesignFileError
from hydroservo.linear.linearize import linearize
from hydroservo.simulation import channel_model as M
from hydroservo.simulation import layout as L
from hydroservo.simulation.channel import Channel
from hydroservo.simulation.command_filter import elliptic
from hydroservo.simulation.run import equilibrium
from hydroservo.simulation.scenarios import simulate

from conftest import S500_PATH, assert_jacobian_columns, channel_time_derivative_fd

CUTOFF = 10.0   # seed 000 §7.1


@pytest.fixture(scope="module")
def design():
    return load_design(S500_PATH)


def _filtered(d, cutoff=CUTOFF):
    return d.model_copy(update={"control": d.control.model_copy(update={"command_filter_cutoff": cutoff})})


def test_linearised_response_is_the_jacks_times_the_filters(design):
    """Acceleration out over acceleration command (the trajectory input): with the filter it is the
    jack's response times the elliptic filter's H(j w), to solver precision."""
    f = np.array([0.3, 2.0, 7.0, 10.0, 14.0, 25.0])
    h0 = linearize(design).frequency_response(f, "trajectory", "acceleration")
    h1 = linearize(_filtered(design)).frequency_response(f, "trajectory", "acceleration")
    b, a = elliptic(5, 0.5, 40.0, CUTOFF)
    hf = signal.freqs(b, a, worN=2 * np.pi * f)[1]
    np.testing.assert_allclose(h1 / h0, hf, rtol=1e-6, atol=1e-9)
    # the seed's "cut-off at 10 Hz": within the 0.5 dB ripple to 10 Hz, the stop band at -40 dB
    assert np.all(np.abs(20 * np.log10(np.abs(hf[:4]))) <= 0.5 + 1e-6)
    assert 20 * np.log10(abs(hf[-1])) < -39.9
    # the filter's poles are in series with the jack, not its modes: the mode list is the jack's
    m0 = [(m["frequency"], m["damping"]) for m in linearize(design).modes()]
    m1 = [(m["frequency"], m["damping"]) for m in linearize(_filtered(design)).modes()]
    np.testing.assert_allclose(m1, m0, rtol=1e-6)


def test_the_loop_sees_the_filtered_step(design):
    """A 5 mm position step through the filter: the command the loop sees is the filter's step
    response (scipy.signal.step of the same b/a)."""
    r = simulate(_filtered(design), "step", {"amplitude": "5 mm", "start": "0.05 s"}, duration=0.4)
    t = r.t[:r.n_valid]
    cmd = r.column("command")
    x0 = cmd[0]
    b, a = elliptic(5, 0.5, 40.0, CUTOFF)
    after = t >= 0.05
    ref = 0.005 * signal.step((b, a), T=t[after] - 0.05)[1]
    assert np.max(np.abs(cmd[after] - x0 - ref)) < 1e-6 * 0.005 + 1e-9
    assert np.all(np.abs(cmd[~after] - x0) < 1e-12)                # at rest before the step


def test_filter_states_slopes_and_time_derivative(design):
    ch = Channel.from_design(_filtered(design))
    nf = int(ch.get("cf_n"))
    assert nf == 5 and all(L.Y_CF0 + j in ch.active_states() for j in range(nf))
    ch.set("control_mode", ch.get("closed_loop_mode"))
    ch.set("cmd_type", L.CMD_CONST)
    ch.set("cmd_offset", 0.3)
    y = equilibrium(ch, 0.3)
    d = np.empty(L.N_STATES)
    M.evaluate(0.0, y, ch.p, d, d, False)
    assert np.max(np.abs(d[L.Y_CF0:L.Y_CF0 + nf])) < 1e-9        # at rest under the held command
    y2 = y.copy()
    rng = np.random.default_rng(4)
    y2[L.Y_CF0:L.Y_CF0 + nf] *= 1.0 + 0.01 * rng.standard_normal(nf)
    y2[L.Y_V] = 0.01
    assert_jacobian_columns(ch, y2, [L.Y_CF0 + j for j in range(nf)] + [L.Y_X])
    # a sine command: df/dt at fixed state against the central difference in time
    ch.set("cmd_type", L.CMD_SINE)
    ch.set("cmd_offset", 0.3)
    ch.set("cmd_amplitude", 0.01)
    ch.set("cmd_f0", 3.0)
    for t in (0.11, 0.37):
        ft = np.empty(L.N_STATES)
        M.dfdt_full(t, y2, ch.p, ft)
        fd = channel_time_derivative_fd(ch, t, y2)
        np.testing.assert_allclose(ft, fd, rtol=1e-5, atol=1e-6 * np.max(np.abs(fd)))


def test_even_order_is_refused(design, tmp_path):
    text = S500_PATH.read_text().replace("[control]", '[control]\ncommand_filter_cutoff = "10 Hz"\n'
                                                      "command_filter_order = 4", 1)
    f = tmp_path / "d.toml"
    f.write_text(text)
    with pytest.raises(DesignFileError, match="command_filter_order"):
        load_design(f)
