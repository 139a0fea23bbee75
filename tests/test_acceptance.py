"""Acceptance tests (hydroservo.acceptance): the measurement methods on signals with known
answers (a pure delay, a first- and a second-order system, white noise, a backlash loop),
and the suite on the Series 500 platform (symmetry, the seed's qualitative findings, the
JSON contract of ``hydroservo platform test``)."""

import json
import math
import subprocess
import sys

import numpy as np
import pytest
from scipy import signal

from hydroservo.acceptance import signals as S
from hydroservo.acceptance.compare import compare
from hydroservo.acceptance.suite import TESTS, run_suite
from hydroservo.platform import kinematics as K
from hydroservo.errors import InputError
from hydroservo.platform.dynamics import PlatformModel
from hydroservo.platform.envelope import single_axis_limits
from hydroservo.platform.geometry import load_platform

from conftest import EXAMPLES

S500_PLATFORM = EXAMPLES / "cae-series500-platform.toml"
CLI = [sys.executable, "-m", "hydroservo.cli.main"]


# --- measurement methods on known signals -------------------------------------------------

def test_pure_delay_step_and_impulse():
    t = np.linspace(0, 1, 10001)
    tau, t0 = 0.068, 0.1
    y = np.where(t >= t0 + tau, 1.0, 0.0)
    assert S.step_delay(t, y, t0, 0.05) == pytest.approx(tau, abs=2e-4)
    pulse = np.where((t >= t0 + tau) & (t < t0 + tau + 0.02), 1.0, 0.0)
    assert S.impulse_delay(t, pulse, t0, 0.05) == pytest.approx(tau, abs=2e-4)


def test_frequency_response_of_a_delay_and_a_second_order_system():
    f, tau = 2.0, 0.03
    t = np.linspace(0, 5, 20001)
    u = np.sin(2 * math.pi * f * t)
    y = 0.5 * np.sin(2 * math.pi * f * (t - tau))
    fr = S.frequency_response(t, u, y, f, 1.0)
    assert fr["gain"] == pytest.approx(0.5, rel=1e-6)
    assert fr["phase_deg"] == pytest.approx(-360 * f * tau, abs=1e-4)
    wn, zeta = 2 * math.pi * 3.0, 0.3
    sys2 = signal.lti([wn**2], [1, 2 * zeta * wn, wn**2])
    t = np.linspace(0, 8, 80001)
    u = np.sin(2 * math.pi * f * t)
    _, y, _ = signal.lsim(sys2, u, t)
    h = wn**2 / ((1j * 2 * math.pi * f) ** 2 + 2 * zeta * wn * 1j * 2 * math.pi * f + wn**2)
    fr = S.frequency_response(t, u, y, f, 4.0)
    assert fr["gain"] == pytest.approx(abs(h), rel=1e-4)
    assert fr["phase_deg"] == pytest.approx(math.degrees(np.angle(h)), abs=0.05)


def test_time_to_63_percent_of_a_first_order_lag():
    tau = 0.05
    t = np.linspace(0, 1, 100001)
    y = np.where(t >= 0.1, 1 - np.exp(-(t - 0.1) / tau), 0.0)
    assert S.time_to_fraction(t, y, 0.1, 0.632, final=1.0) == pytest.approx(-tau * math.log(1 - 0.632), rel=1e-4)
    assert S.time_to_fraction(t, 0.5 * y, 0.1, 0.632, final=1.0) == math.inf   # never reaches 63 %


def test_noise_analysis_recovers_the_noise_rms():
    rng = np.random.default_rng(1)
    f = 0.5
    t = np.arange(0, 8, 1e-3)
    sigma = 0.05
    a = 2.0 * np.sin(2 * math.pi * f * t) + rng.normal(0, sigma, t.size)
    na = S.noise_analysis(t, a, f, 0.0)
    assert na["fundamental_amplitude"] == pytest.approx(2.0, rel=1e-3)
    assert na["noise_rms"] == pytest.approx(sigma, rel=0.03)
    assert na["noise_ratio"] == pytest.approx(sigma / (2.0 / math.sqrt(2)), rel=0.03)
    clean = S.noise_analysis(t, np.sin(2 * math.pi * f * t), f, 0.0)
    assert clean["noise_rms"] < 1e-12


def test_hysteresis_width_of_a_backlash():
    t = np.linspace(0, 20, 20001)
    u = np.sin(2 * math.pi * 0.1 * t)
    w = 0.1
    y = np.empty_like(u)
    y[0] = 0.0
    for k in range(1, len(u)):   # play operator of width w
        y[k] = min(max(y[k - 1], u[k] - w / 2), u[k] + w / 2)
    assert S.hysteresis_width(u[2000:], y[2000:]) == pytest.approx(w, rel=0.02)


def test_omct_frequencies_and_bad_input():
    w = S.omct_frequencies()
    assert len(w) == 12 and w[0] == pytest.approx(0.1) and w[-1] == pytest.approx(10 ** 1.2)
    with pytest.raises(InputError):
        S.harmonic(np.linspace(0, 1, 100), np.zeros(100), 0.5, 0.0)   # less than one period


# --- the suite on the Series 500 platform --------------------------------------------------

@pytest.fixture(scope="module")
def model():
    return PlatformModel.from_platform(load_platform(S500_PLATFORM))


def test_suite_quick_results(model):
    res = {r.name: r for r in run_suite(model, ["excursion", "envelope", "leg-balance", "latency", "threshold"],
                                        quick=True)}
    # excursions are the kinematics' single-axis limits (platform.envelope, functional legs)
    lim = single_axis_limits(model.platform, "functional")
    np.testing.assert_allclose(res["excursion"].metrics["excursion"], [min(a.positive, a.negative) for a in lim])
    # breakpoints: v / (2 pi x) and a / (2 pi v)
    m = res["excursion"].metrics
    bz = res["envelope"].metrics["breakpoints"]["z"]
    assert bz["travel_to_velocity"] == pytest.approx(m["velocity"][2] / (2 * math.pi * m["excursion"][2]))
    assert bz["velocity_to_acceleration"] == pytest.approx(m["acceleration"][2] / (2 * math.pi * m["velocity"][2]))
    # a symmetric platform in pure heave loads all six legs alike
    # the example's jacks differ (legs.scatter: valve gain 2.5 %, friction 20 %, transducer zero 0.1 mm)
    assert 1e-3 < res["leg-balance"].metrics["force_spread"] < 0.05
    # latency = command chain (host frame + hold + filter group delay) + the measured servo delay
    lat = res["latency"].metrics
    assert lat["total"] == pytest.approx(lat["servo_latency"] + lat["command_chain"]["total"])
    assert 0.0 < lat["step_delay_5pct"] < lat["step_delay_50pct"] < 0.1
    assert res["latency"].passed is (lat["total"] <= 0.150)
    # seed 000 Fig. 7.20: the impulse response's hardware delay, "approximately 68 msec", measured with
    # the 10 Hz elliptic filter in circuit; simulated with the filter, within the 15 % target
    assert lat["filtered_impulse_delay_5pct"] == pytest.approx(0.068, rel=0.15)
    # the filter delays the step by about its group delay at DC (a low-pass's delay to 50 %)
    assert lat["filtered_step_delay_50pct"] - lat["step_delay_50pct"] == pytest.approx(
        lat["command_chain"]["command_filter"], rel=0.15)
    # the acceleration servo integrates the error: the valve's play delays a small step but cannot
    # stop it; the integrator needs about (w/2) v_gain / (w0^2 e) to cross the play, so the time to 63 %
    # is longer for the smaller step and, for the 0.1 mm step, of that order
    th = res["threshold"].metrics
    assert th["leg_resolution_estimate"] is None
    small, large = th["steps"][0], th["steps"][-1]
    assert small["time_to_63"] is not None and large["time_to_63"] is not None
    assert small["time_to_63"] > 2 * large["time_to_63"]
    ch = model.channels[0]
    nz = float(np.mean(K.pose_jacobian(model.platform, np.zeros(6))[:, 2]))
    t_play = 0.5 * ch.get("threshold") * ch.get("valve_velocity_gain") / (ch.get("w0sq") * small["step"] * nz)
    assert 0.5 * t_play < small["time_to_63"] < 3 * t_play


def test_conventional_seals_give_a_larger_turnaround_bump(model):
    """Seed 000 §3: the hydrostatic jack (about 38 lbf friction) against a conventional one
    (about 300 lbf): the reversal bump grows (about twice in the quick heave run, through the drive
    chain; the acceleration servo's integral action and its pressure feedback take up part of the
    friction step)."""
    cmp = compare(model, variants=("as-designed", "conventional"), tests=("turnaround-bump",), quick=True)
    hyd = cmp["as-designed"]["summary"]["turnaround_bump_g"]
    conv = cmp["conventional"]["summary"]["turnaround_bump_g"]
    assert conv > 1.25 * hyd


def test_noise_runs_are_computer_generated_and_the_filter_removes_the_iteration_noise(model):
    """Seed 000 §7.1: the noise runs' 0.5 Hz sine comes from the host computer, and the fifth-order
    10 Hz filter is there 'to eliminate computer iteration noise'.  0.5 Hz heave, 3.8 cm, through the
    example's [cueing.drive] (30 Hz frames, 12-bit D/A): without the filter the D/A staircase leaves
    several times the noise of the exact sine; with it and a fine D/A (24 bits) the noise is the exact
    sine's; the example's 12 bits add their quantisation steps."""
    from hydroservo.acceptance import runs as R
    from hydroservo.cueing.platform_run import platform_cueing

    drive = platform_cueing(model.platform).drive
    assert (drive.frame_rate, drive.bits, drive.filter) == (30.0, 12, "elliptic")

    def noise_rms(d):
        r, t0 = R.sine_run(model, 2, 0.0381, 0.5, periods=2, rate=1000.0, drive=d)
        return S.noise_analysis(r.t[:r.n_valid], R.axis_acceleration(r, 2), 0.5, t0)["noise_rms"]

    exact = noise_rms(None)
    assert noise_rms(drive.model_copy(update={"filter": "none"})) > 4 * exact
    assert noise_rms(drive.model_copy(update={"bits": 24})) == pytest.approx(exact, rel=0.05)
    assert noise_rms(drive) > 1.2 * exact


def test_cli_platform_test_json_contract(tmp_path):
    out = subprocess.run(CLI + ["platform", "test", str(S500_PLATFORM), "--tests", "leg-balance,latency", "--quick",
                                "--json", "--out", str(tmp_path)], capture_output=True, text=True)
    assert out.returncode in (0, 1), out.stderr
    res = json.loads(out.stdout)
    assert [t["name"] for t in res["tests"]] == ["leg-balance", "latency"]
    for t in res["tests"]:
        assert set(t) >= {"name", "passed", "metrics", "limits"}
        assert t["passed"] in (True, False, None)
    assert (tmp_path / "results.json").exists()
    bad = subprocess.run(CLI + ["platform", "test", str(S500_PLATFORM), "--tests", "lattency"], capture_output=True, text=True)
    assert bad.returncode == 2 and "latency" in bad.stdout + bad.stderr


def test_every_documented_test_is_registered():
    assert set(TESTS) == {"excursion", "describing-function", "noise", "turnaround-bump", "hysteresis", "threshold",
                          "latency", "leg-balance", "omct", "envelope", "requirements"}


def test_command_filter_response_is_the_closed_form():
    """acceptance.runs.filtered_command on a first-order lag 1 / (1 + tau s): a unit step at 0.1 s
    gives 1 - exp(-(t - 0.1) / tau), a ramp t - tau (1 - exp(-t / tau))."""
    from hydroservo.acceptance.runs import filtered_command

    tau = 0.02
    t = np.union1d(np.linspace(0.0, 0.3, 301), [0.1 - 1e-9, 0.1])
    step = np.where(t >= 0.1, 1.0, 0.0)
    y = filtered_command(t, step, ([1.0], [tau, 1.0]))
    exact = np.where(t >= 0.1, 1.0 - np.exp(-(t - 0.1) / tau), 0.0)
    assert np.max(np.abs(y - exact)) < 1e-3
    ramp = filtered_command(t, t, ([1.0], [tau, 1.0]))
    assert np.max(np.abs(ramp - (t - tau * (1.0 - np.exp(-t / tau))))) < 1e-6

