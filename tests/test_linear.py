"""Linearisation of the simulator's channel against closed forms, the design calcs and the
simulated (describing-function) response."""

import json
import math
import subprocess
import sys

import numpy as np
import pytest

from hydroservo.calcs import lookup
from hydroservo.linear import linearize, natural_frequency_curve
from hydroservo.linear.describing import simulated_response
from hydroservo.linear.linearize import bandwidths, margins

from conftest import INDUSTRIAL_STEP_PATH, S500_PATH

S500 = S500_PATH
IND = INDUSTRIAL_STEP_PATH
CLI = [sys.executable, "-m", "hydroservo.cli.main"]


def test_blocked_port_mode_is_the_oil_column_frequency(s500):
    """Valve closed at neutral: the oscillatory mode equals the seed 000 §2.3 blocked-port resonance
    of the same volumes (14.02 Hz for the Series 500, the seed's formula with its inputs)."""
    lm = linearize(s500, valve="closed", loop="open")
    osc = [m for m in lm.modes() if m["oscillatory"]]
    d = s500.cylinder
    floor = 2e-6  # the simulator's chamber and port node volume floors on each side
    out = lookup.get("oil_column").run_si(
        bulk_modulus=150000 * 6894.757293168, cap_area=math.pi / 4 * 3.5**2 * 0.0254**2,
        rod_end_area=math.pi / 4 * (3.5**2 - 2.5**2) * 0.0254**2, stroke=d.stroke,
        cap_end_line_volume=floor, rod_end_line_volume=50 * 0.0254**3 + floor,
        jack_weight_neutral=3720 * 4.4482216152605, gravity=386 * 0.0254)
    wn = osc[0]["frequency"]
    zeta = osc[0]["damping"]
    # the linear model is lightly damped (bearing film, leakage): compare undamped frequencies
    assert wn == pytest.approx(out["resonance.blocked_port_neutral"], rel=2e-3)
    assert 0 < zeta < 0.1


def test_closed_loop_bandwidth_is_the_loop_gain(ind):
    """With a fast valve the position loop is first order: -3 dB at K_v / 2 pi (seed 000 eq. 6.12)."""
    from hydroservo.simulation.channel import Channel

    kv = Channel.from_design(ind).get("kv")
    bw = bandwidths(linearize(ind))
    assert bw["bandwidth_3db"] == pytest.approx(kv / (2 * math.pi), rel=0.08)


def test_series500_position_servo_about_half_hertz(s500):
    # seed 000 §6.7: position servo of about 0.5 Hz bandwidth
    assert bandwidths(linearize(s500))["bandwidth_3db"] == pytest.approx(0.5, rel=0.1)


def test_linearised_mode_matches_analytic_linear_model(ind):
    """Seed 000 eqs. 6.8 and 6.13 (calcs.performance servo_linear_model) at mid-stroke, blocked valve."""
    d = ind
    from hydroservo.simulation.channel import Channel

    ch = Channel.from_design(d)
    out = lookup.get("servo_linear_model").run_si(
        load_mass=500.0, cap_area=ch.get("area_cap"), rod_end_area=ch.get("area_rod"), stroke=0.5,
        bulk_modulus=1e9, supply_pressure=210e5, rated_flow=d.servovalve.rated_flow,
        rated_pressure_drop=d.servovalve.rated_pressure_drop, port_area_ratio=1.0,
        dead_volume_cap=ch.get("vol_cap") + ch.get("vol_line_cap"), dead_volume_rod=ch.get("vol_rod") + ch.get("vol_line_rod"),
        external_force=2000.0, viscous_friction=20e3)
    lm = linearize(d, 0.25, valve="closed", loop="open")
    osc = [m for m in lm.modes() if m["oscillatory"]][0]
    assert osc["frequency"] == pytest.approx(out["model.natural_frequency"], rel=5e-3)
    assert osc["damping"] == pytest.approx(out["model.damping_ratio_viscous"], rel=0.1)


def test_simulated_sines_agree_with_linearised_bode(ind):
    """Small amplitude, no Coulomb friction: the describing function follows the linear response.
    The zero-lap valve has a kink at null (the linearisation sees the edge pair open at the
    equilibrium offset; a sine drives both pairs in turn), hence a fraction of a dB at 8 Hz."""
    lm = linearize(ind)
    fs = np.array([0.5, 2.0, 8.0])
    sim = simulated_response(ind, fs, amplitude=0.5e-3)
    h = lm.frequency_response(fs)
    assert np.allclose(20 * np.log10(sim["gain"]), 20 * np.log10(np.abs(h)), atol=1.0)
    assert np.allclose(sim["phase_deg"], np.degrees(np.unwrap(np.angle(h))), atol=4.0)
    assert abs(20 * np.log10(sim["gain"][0] / abs(h[0]))) < 0.05  # well inside the bandwidth they coincide
    assert np.all(sim["distortion"] < 0.1) and sim["distortion"][0] < 0.01


def test_minimum_natural_frequency_near_30_in_without_lines(s500):
    """Series 500 areas, no line volumes: minimum at L / (1 + sqrt(A2/A1)) = 30.6 in of 52 in."""
    raw = s500.model_dump()
    d = s500.model_copy(deep=True)
    d.cylinder.line_volume_rod = 0.0
    c = natural_frequency_curve(d, n=105)
    a1, a2 = 3.5**2, 3.5**2 - 2.5**2
    x_star = 52 / (1 + math.sqrt(a2 / a1))
    # the curve is flat there: within two points of the 0.48 in grid
    assert c["minimum_position"] / 0.0254 == pytest.approx(x_star, abs=1.0)
    assert c["minimum_position_formula"] / 0.0254 == pytest.approx(x_star, abs=0.6)
    assert raw  # the original design is untouched
    assert s500.cylinder.line_volume_rod > 0


def test_natural_frequency_curves_agree(s500):
    c = natural_frequency_curve(s500, n=15)
    # the linearised model and the formula share the volumes; they agree except where the stop/cushion
    # passages matter near the ends
    mid = slice(3, 12)
    assert np.allclose(c["linearized"][mid], c["blocked_port"][mid], rtol=0.03)


def test_margins_positive_for_stable_loop(s500):
    m = margins(s500)
    assert m["gain_margin_db"] > 6 and m["phase_margin_deg"] > 45


def test_cli_linearize_json():
    r = subprocess.run(CLI + ["linearize", str(S500), "--json"], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    data = json.loads(r.stdout)
    for key in ("operating_point", "poles", "modes", "bandwidth_3db", "bandwidth_90deg", "gain_margin_db", "phase_margin_deg"):
        assert key in data
    assert all(len(p) == 2 for p in data["poles"])


def test_cli_linearize_bad_position_exit_2():
    r = subprocess.run(CLI + ["linearize", str(S500), "--position", "80 in"], capture_output=True, text=True)
    assert r.returncode == 2 and "position" in r.stderr and "Traceback" not in r.stderr


def test_cli_natural_frequency_and_bode_plots(tmp_path):
    nf, bd = tmp_path / "nf.png", tmp_path / "bode.png"
    r = subprocess.run(CLI + ["natural-frequency", str(S500), "--points", "9", "--plot", str(nf), "--json"], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert len(json.loads(r.stdout)["linearized"]) == 9 and nf.stat().st_size > 10_000
    r = subprocess.run(CLI + ["bode", str(S500), "--output", "acceleration", "--plot", str(bd), "--json"], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert bd.stat().st_size > 10_000


def test_linear_step_metrics_of_a_first_order_loop(ind):
    """A first-order loop 1/(1 + s/K_v): 10-90 % rise time ln(9)/K_v (small valve lag added)."""
    from hydroservo.linear.linearize import step_metrics
    from hydroservo.simulation.channel import Channel

    kv = Channel.from_design(ind).get("kv")
    m = step_metrics(linearize(ind))
    assert m["rise_time"] == pytest.approx(math.log(9) / kv, rel=0.12)
    assert m["overshoot"] < 0.02


def test_simulated_phase_continues_through_resonance(ind):
    sim = simulated_response(ind, np.array([10.0, 30.0]), amplitude=0.5e-3)
    lm = linearize(ind)
    fd = np.logspace(-2, np.log10(30.0), 400)
    lin_dense = np.degrees(np.unwrap(np.angle(lm.frequency_response(fd))))
    lin = np.interp([10.0, 30.0], fd, lin_dense)
    assert np.all(np.diff(sim["phase_deg"]) < 0)
    assert np.allclose(sim["phase_deg"], lin, atol=15.0)


def test_unstable_loop_reports_no_margins_or_bandwidth(tmp_path):
    """A velocity-path gain far above the hydraulic resonance's allowance (2 zeta w0 = 480 1/s on the
    Series 500's acceleration servo) makes the closed loop unstable: its own poles say so, and neither
    margins nor bandwidths are given for it (the open loop's crossovers would still print
    healthy-looking numbers)."""
    from hydroservo.design import load_design
    from hydroservo.linear.linearize import bandwidths, linearize, margins, stability

    from conftest import S500_PATH

    p = tmp_path / "fast.toml"
    text = S500_PATH.read_text(encoding="utf-8")
    assert "position_loop_damping = 1.15" in text
    p.write_text(text.replace("position_loop_damping = 1.15", "position_loop_damping = 40"), encoding="utf-8")
    d = load_design(p)
    lm = linearize(d)
    st = stability(lm)
    assert not st["stable"] and st["unstable_poles"] >= 1 and st["max_real_part"] > 0
    assert max(np.linalg.eigvals(lm.A).real) == pytest.approx(st["max_real_part"])
    mg = margins(d)
    assert mg["closed_loop_stable"] is False and mg["gain_margin_db"] is None and mg["phase_margin_deg"] is None
    assert bandwidths(lm) == {"bandwidth_3db": None, "bandwidth_90deg": None}
    good = linearize(load_design(S500_PATH))
    assert stability(good)["stable"] and margins(load_design(S500_PATH))["closed_loop_stable"] is True


def test_bandwidth_not_found_is_none_not_the_sweep_end():
    """A response that is zero, or one already below -3 dB at the sweep's start, has no bandwidth
    inside the sweep: None, not the sweep's first frequency."""
    from hydroservo.linear.linearize import LinearModel, bandwidths

    A = np.array([[-1.0]])
    zero = LinearModel(A, np.zeros((1, 2)), np.zeros((3, 1)), np.zeros((3, 2)), ["x"], ["command", "force"],
                       ["position", "velocity", "acceleration"], {})
    assert bandwidths(zero) == {"bandwidth_3db": None, "bandwidth_90deg": None}
    # a first-order lag at 1 Hz: -3 dB at 1 Hz inside the sweep; a sweep that ends at 0.5 Hz does not reach it
    lag = LinearModel(np.array([[-2 * np.pi]]), np.array([[2 * np.pi, 0.0]]), np.array([[1.0], [0.0], [0.0]]),
                      np.zeros((3, 2)), ["x"], ["command", "force"], ["position", "velocity", "acceleration"], {})
    # within the sweep spacing (4000 points over 5 decades: 0.29 % apart, interpolated linearly)
    assert bandwidths(lag)["bandwidth_3db"] == pytest.approx(1.0, rel=3e-3)
    assert bandwidths(lag, f_lo=0.01, f_hi=0.5)["bandwidth_3db"] is None


def test_flatness_band_of_a_first_order_lag():
    """flatness_db: the lowest and highest gain up to 10 Hz of 1 / (1 + j f / f_c), closed form
    -10 log10(1 + (f / f_c)^2) at the band's ends."""
    from hydroservo.linear.linearize import flatness_db

    f = np.unique(np.r_[np.logspace(-1, 2, 301), 0.1, 10.0])
    h = 1.0 / (1.0 + 1j * f / 50.0)
    lo, hi = flatness_db(f, h)
    assert lo == pytest.approx(-10 * np.log10(1 + (10.0 / 50.0) ** 2), rel=1e-9)
    assert hi == pytest.approx(-10 * np.log10(1 + (0.1 / 50.0) ** 2), rel=1e-9)
    assert flatness_db(f[f > 20], h[f > 20]) is None
