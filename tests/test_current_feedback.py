"""The servo amplifier's current feedback (seed 000 §6.7 "used in the servovalve inner loop to
provide stability") and the coil behind a voltage amplifier without it (Table 5.1: 285 ohm, 20 H),
on one jack and on the six-jack platform (§2.3.5: current feedback "stabilizes a single cylinder
but, in the six-degree-of-freedom case, one of the modes ... is unstable"; "force feedback has a
stabilizing effect on all modes")."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from hydroservo.design import load_design
from hydroservo.errors import InputError
from hydroservo.linear.linearize import linearize
from hydroservo.platform import load_platform
from hydroservo.platform.dynamics import PlatformModel
from hydroservo.platform.modes import linearised_modes
from hydroservo.simulation import channel_model as M
from hydroservo.simulation import layout as L
from hydroservo.simulation.channel import Channel
from hydroservo.simulation.run import equilibrium

from conftest import EXAMPLES, S500_PATH, assert_jacobian_columns

R_COIL, L_COIL = 285.0, 20.0     # seed 000 Table 5.1, Pegasus 1282


@pytest.fixture(scope="module")
def design():
    return load_design(S500_PATH)


def _control(d, **kw):
    return d.model_copy(update={"control": d.control.model_copy(update=kw)})


def _real_poles_hz(lm):
    return [m["frequency"] for m in lm.modes() if not m["oscillatory"]]


def test_voltage_drive_adds_the_coils_l_over_r_pole(design):
    """Without current feedback the coil current lags the amplifier voltage by L / R: a real pole at
    R / (2 pi L) = 2.27 Hz in the open-loop linearisation; a current loop of bandwidth f_c puts it at
    f_c; the ideal current source has no such state."""
    f_lr = R_COIL / (2 * math.pi * L_COIL)
    volt = _real_poles_hz(linearize(_control(design, current_feedback=False), loop="open"))
    ideal = _real_poles_hz(linearize(design, loop="open"))
    loop = _real_poles_hz(linearize(_control(design, current_loop_frequency=300.0), loop="open"))
    assert min(abs(f - f_lr) for f in volt) < 1e-3 * f_lr
    assert len(volt) == len(ideal) + 1 == len(loop)   # one state more: the coil
    assert min(abs(f - 300.0) for f in loop) < 1e-3 * 300.0
    # the coil sits in the jack's velocity response: -3 dB and -45 degrees at R / (2 pi L) from it alone
    f = np.array([1e-3, f_lr])
    hv = linearize(_control(design, current_feedback=False), loop="open").frequency_response(f, "command", "velocity")
    hi = linearize(design, loop="open").frequency_response(f, "command", "velocity")
    ratio = (hv / hv[0]) / (hi / hi[0])
    assert abs(ratio[1]) == pytest.approx(1 / math.sqrt(2), rel=2e-3)
    assert np.degrees(np.angle(ratio[1])) == pytest.approx(-45.0, abs=0.2)


def test_voltage_drive_needs_the_coil(design, tmp_path):
    sv = design.servovalve.model_copy(update={"coil_inductance": None})
    d = _control(design.model_copy(update={"servovalve": sv}), current_feedback=False)
    with pytest.raises(InputError, match="coil_inductance"):
        Channel.from_design(d)


def test_coil_state_jacobian_and_rest(design):
    ch = Channel.from_design(_control(design, current_feedback=False))
    assert L.Y_COIL in ch.active_states()
    y = equilibrium(ch, 0.3)
    d = np.empty(L.N_STATES)
    aux = np.empty(L.N_AUX)
    M.evaluate(0.0, y, ch.p, d, aux, True)
    assert y[L.Y_COIL] * ch.get("rated_current") == pytest.approx(aux[L.A_CURRENT])   # at rest: the demand
    assert abs(d[L.Y_COIL]) < 1e-9
    y2 = y.copy()
    y2[L.Y_COIL] += 0.01
    y2[L.Y_V] = 0.01
    assert_jacobian_columns(ch, y2, (L.Y_COIL, L.Y_X, L.Y_P1L, L.Y_VDEM))


def _min_damping_one_jack(d):
    return min(m["damping"] for m in linearize(d).modes() if m["oscillatory"])


def _platform_damping(pressure_feedback, current_feedback=True):
    pl = load_platform(EXAMPLES / "cae-series500-identified-platform.toml")
    acts = [_control(a, pressure_feedback_gain=pressure_feedback, current_feedback=current_feedback)
            for a in pl.actuators]
    modes, _ = linearised_modes(PlatformModel.from_platform(dataclasses.replace(pl, actuators=acts)), valves="open")
    return {m.label + f" {m.frequency:.1f} Hz": m.damping for m in modes}


def test_current_feedback_one_jack_stable_platform_not_force_feedback_damps_all(design):
    """§2.3.5 on the platform identified from the seed's own mode table, loops closed: with current
    feedback and no force feedback the single jack is stable, the coupled platform is not; the
    force (pressure) feedback of the Series 500 example makes every mode stable."""
    assert _min_damping_one_jack(_control(design, pressure_feedback_gain=0.0)) > 0.0
    bare = _platform_damping(0.0)
    assert min(bare.values()) < -0.01, bare
    unstable = [k for k, z in bare.items() if z < 0]
    assert any(k.startswith("sway-roll") for k in unstable)
    damped = _platform_damping(design.control.pressure_feedback_gain)
    assert min(damped.values()) > 0.02, damped


def test_platform_modes_command_warns_of_the_unstable_modes(tmp_path):
    """`hydroservo platform modes --valves open` names the unstable modes (JSON and a warning)."""
    import json
    import shutil
    import subprocess
    import sys

    shutil.copy(EXAMPLES / "cae-series500-identified-platform.toml", tmp_path / "p-platform.toml")
    text = S500_PATH.read_text()
    assert 'pressure_feedback_gain = "6e-6 m/s/N"' in text
    (tmp_path / "cae-series500.toml").write_text(text.replace('pressure_feedback_gain = "6e-6 m/s/N"',
                                                              'pressure_feedback_gain = "0 m/s/N"'))
    cli = [sys.executable, "-m", "hydroservo.cli.main", "platform", "modes", str(tmp_path / "p-platform.toml"),
           "--valves", "open"]
    out = subprocess.run(cli + ["--json"], capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr
    res = json.loads(out.stdout)
    assert res["unstable"] and all(m["damping"] < 0 for m in res["unstable"])
    text_out = subprocess.run(cli, capture_output=True, text=True, timeout=300)
    assert "unstable with the loops closed" in text_out.stderr and "§2.3.5" in text_out.stderr
