"""Motion cueing (hydroservo.cueing): classical wash-out and the command side of the drive
circuit, against closed forms and scipy's filter design."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from scipy import signal

from hydroservo.calcs.washout import cue_duration_travel_limited
from hydroservo.cueing import (
    AircraftMotion,
    CueingConfig,
    command_chain,
    cue,
    felt_motion,
    manoeuvre,
    parse_flight_csv,
    read_flight_csv,
    stroke_check,
    washout,
    write_flight_csv,
)
from hydroservo.cueing import drive
from hydroservo.errors import DesignFileError, InputError

ROOT = Path(__file__).resolve().parents[1]
G = 9.80665


def config(**sections) -> CueingConfig:
    """A config with unit scale, no limiting, origin reference; sections override."""
    raw = {"motion_reference": "origin",
           "translational": {"scale": [1, 1, 1], "limit": ["100 m/s**2"] * 3},
           "rotational": {"scale": [1, 1, 1], "limit": ["10 rad/s"] * 3}}
    for k, v in sections.items():
        if isinstance(v, dict) and isinstance(raw.get(k), dict):
            raw[k] = {**raw[k], **v}
        else:
            raw[k] = v
    return CueingConfig.model_validate(raw)


# ---------------------------------------------------------------------------------------------
# translational high-pass
# ---------------------------------------------------------------------------------------------

def test_second_order_highpass_step_equals_closed_form():
    wn, a, t0 = 2.0, 1.5, 0.5
    cfg = config(translational={"order": 2, "frequency": [f"{wn} rad/s"] * 3}, tilt={"enabled": False})
    m = manoeuvre("step", 8.0, 200.0, axis="x", amplitude=a, start=t0)
    r = washout(cfg, m.t, m.specific_force, m.angular_rate)
    tau = np.clip(m.t - t0, 0, None)
    e = np.exp(-wn * tau) * (m.t >= t0)
    # HP(s) = s^2/(s + wn)^2: a_out = a (1 - wn t) e^{-wn t};  v = a t e^{-wn t};  x = a/wn^2 (1 - (1 + wn t) e^{-wn t})
    np.testing.assert_allclose(r.accel[:, 0], a * (1 - wn * tau) * e, atol=1e-9)
    np.testing.assert_allclose(r.rate[:, 0], a * tau * e, atol=1e-9)
    np.testing.assert_allclose(r.pose[:, 0], a / wn**2 * ((m.t >= t0) - (1 + wn * tau) * e), atol=1e-9)
    assert np.max(np.abs(r.pose[:, 1:])) < 1e-12   # nothing else moves


def test_second_order_underdamped_step_and_sustained_offset():
    wn, zeta, a = 3.0, 0.4, 1.0
    cfg = config(translational={"order": 2, "frequency": [f"{wn} rad/s"] * 3, "damping": [zeta] * 3},
                 tilt={"enabled": False})
    m = manoeuvre("step", 15.0, 400.0, axis="y", amplitude=a, start=0.0)
    r = washout(cfg, m.t, m.specific_force, m.angular_rate)
    wd = wn * math.sqrt(1 - zeta**2)
    ref = a * np.exp(-zeta * wn * m.t) * (np.cos(wd * m.t) - zeta / math.sqrt(1 - zeta**2) * np.sin(wd * m.t))
    np.testing.assert_allclose(r.accel[:, 1], ref, atol=1e-9)
    # a second-order filter leaves the displacement a / wn^2 for a sustained cue
    assert r.pose[-1, 1] == pytest.approx(a / wn**2, rel=1e-6)


def test_third_order_sustained_cue_washes_out_to_zero_displacement():
    cfg = config(translational={"order": 3}, tilt={"enabled": False})
    m = manoeuvre("step", 80.0, 50.0, axis="x", amplitude=2.0, start=1.0)
    r = washout(cfg, m.t, m.specific_force, m.angular_rate)
    peak = np.max(np.abs(r.pose[:, 0]))
    assert peak > 0.1
    assert abs(r.pose[-1, 0]) < 1e-3 * peak
    assert abs(r.rate[-1, 0]) < 1e-3 * np.max(np.abs(r.rate[:, 0]))
    # the derivatives from the filter states agree with numerical differentiation of the pose
    k = m.t > 1.5   # away from the acceleration step (a kink in the velocity)
    vmax = np.max(np.abs(r.rate[:, 0]))
    np.testing.assert_allclose(r.rate[k, 0][:-1], np.gradient(r.pose[:, 0], m.t)[k][:-1], atol=1e-3 * vmax)
    np.testing.assert_allclose(r.accel[k, 0][:-1], np.gradient(r.rate[:, 0], m.t)[k][:-1], atol=1e-3 * 2.0)


# ---------------------------------------------------------------------------------------------
# tilt coordination
# ---------------------------------------------------------------------------------------------

def _ramp_lp(tau: np.ndarray, wn: float) -> np.ndarray:
    """Unit-ramp response of wn^2/(s + wn)^2: tau - 2/wn + (2/wn + tau) e^{-wn tau}, 0 before."""
    tau = np.clip(tau, 0, None)
    return tau - 2 / wn + (2 / wn + tau) * np.exp(-wn * tau)


def test_tilt_reaches_asin_a_over_g_within_rate_limit_at_expected_time():
    a, t0, dt, wn = 1.0, 1.0, 0.005, 5.0
    rate = math.radians(3.0)
    cfg = config(tilt={"rate_limit": "3 deg/s", "frequency": f"{wn} rad/s", "max_angle": "20 deg"})
    m = manoeuvre("step", 12.0, 1 / dt, axis="x", amplitude=a, start=t0)
    r = washout(cfg, m.t, m.specific_force, m.angular_rate)
    theta = math.asin(a / G)
    t_ramp = theta / rate                       # 1.952 s at 3 deg/s
    start = t0 - dt                             # the discrete limiter's first step lands at t0
    expected = -rate * (_ramp_lp(m.t - start, wn) - _ramp_lp(m.t - start - t_ramp, wn))
    pitch = r.tilt[:, 1]
    assert np.max(np.abs(pitch - expected)) < 2 * rate * dt
    assert np.max(np.abs(r.rate[:, 4])) <= rate * (1 + 1e-9)          # never above the rate limit
    assert pitch[-1] == pytest.approx(-theta, abs=1e-6)                # nose up (positive pitch = nose down)
    # 99 % of the tilt at the time of the closed form (ramp of theta / rate, then the low-pass lag)
    k99 = np.argmax(np.abs(pitch) >= 0.99 * theta)
    ref99 = m.t[np.argmax(np.abs(expected) >= 0.99 * theta)]
    assert m.t[k99] == pytest.approx(ref99, abs=2 * dt)
    assert start + t_ramp < m.t[k99] < start + t_ramp + 6.0 / wn
    assert r.tilt[:, 0] == pytest.approx(0.0, abs=1e-15)
    # once tilted the pilot feels the sustained cue through gravity
    assert r.pilot_specific_force[-1, 0] == pytest.approx(a, abs=2e-3)


def test_tilt_angle_cap():
    cfg = config(tilt={"max_angle": "10 deg", "rate_limit": "5 deg/s"})
    m = manoeuvre("step", 10.0, 100.0, axis="y", amplitude=4.0, start=0.5)
    r = washout(cfg, m.t, m.specific_force, m.angular_rate)
    assert r.tilt[-1, 0] == pytest.approx(math.radians(10.0), abs=1e-6)   # roll towards the left cue: positive
    assert "tilt angle cap reached" in r.notes


def test_rotational_highpass_and_euler_transform():
    # a sustained roll rate through s^2/(s+wn)^2 on the Euler rate: the roll angle is
    # w t e^{-wn t} (the integral of the high-passed rate) and returns to zero
    w, wn = 0.1, 1.0
    cfg = config(rotational={"frequency": [f"{wn} rad/s"] * 3}, tilt={"enabled": False})
    t = np.arange(0, 20 + 1e-9, 0.01)
    f = np.tile([0, 0, G], (t.size, 1))
    rates = np.zeros((t.size, 3))
    rates[:, 0] = w
    r = washout(cfg, t, f, rates)
    np.testing.assert_allclose(r.pose[:, 3], w * t * np.exp(-wn * t), atol=1e-9)
    # combined pitch and yaw: the felt body rate equals the commanded one while the platform is
    # displaced, so the Euler-rate transform is inverted consistently (fixed point converged)
    rates = np.zeros((t.size, 3))
    rates[:, 1], rates[:, 2] = 0.2 * np.sin(t), 0.3 * np.cos(0.7 * t)
    cfg = config(rotational={"frequency": ["0.01 rad/s"] * 3, "order": 1}, tilt={"enabled": False})
    r = washout(cfg, t, f, rates)
    assert r.iterations > 2
    # order 1 with a very low break: body rate felt = input minus the tiny high-pass loss
    err = np.max(np.abs(r.pilot_angular_rate - rates)[100:])
    assert err < 0.02 * 0.3


def test_pilot_reference_and_felt_motion():
    # static tilt: the felt specific force is gravity resolved in the platform
    phi = 0.2
    pose = np.tile([0, 0, 0, phi, 0, 0], (3, 1)).astype(float)
    f, w = felt_motion(pose, np.zeros((3, 6)), np.zeros((3, 6)), point=[1.0, 0.5, 1.5])
    np.testing.assert_allclose(f[0], [0, G * math.sin(phi), G * math.cos(phi)], atol=1e-12)
    np.testing.assert_allclose(w, 0, atol=1e-15)
    # with motion_reference = "pilot" the pilot point follows the translational channel alone
    rp = np.array([1.0, 0.35, 1.5])
    m = manoeuvre("sine", 6.0, 200.0, axis="pitch", amplitude=0.2, frequency=0.5)
    base = dict(translational={"order": 3}, tilt={"enabled": False})
    r_o = washout(config(**base), m.t, m.specific_force, m.angular_rate, pilot_position=rp)
    r_p = washout(config(motion_reference="pilot", **base), m.t, m.specific_force, m.angular_rate, pilot_position=rp)
    from hydroservo.platform.kinematics import rotation

    pilot_p = np.array([q[:3] + rotation(*q[3:]) @ rp - rp for q in r_p.pose])
    np.testing.assert_allclose(pilot_p, r_o.pose[:, :3], atol=1e-12)
    # felt specific force from the analytic derivatives equals the one from differentiating the pose
    f_num, _ = felt_motion(r_p.pose, point=rp, t=m.t)
    np.testing.assert_allclose(f_num[5:-5], r_p.pilot_specific_force[5:-5], atol=5e-3)


# ---------------------------------------------------------------------------------------------
# stroke check (seed 000 §6.6)
# ---------------------------------------------------------------------------------------------

def test_stroke_check_closed_forms_and_seed_relation():
    wn, a = 2.0, 3.0
    cfg = config(translational={"order": 2, "frequency": [f"{wn} rad/s"] * 3, "limit": [f"{a} m/s**2"] * 3},
                 stroke={"washout_acceleration": "0.5 m/s**2"}, rotational={"limit": ["0.3 rad/s"] * 3})
    items = stroke_check(cfg, travel=[0.6, 0.6, 0.6], angular_travel=[0.5, 0.5, 0.5],
                         velocity_limit=[0.6, math.inf, math.inf])
    x = items[0]
    assert x.peak_excursion == pytest.approx(a / wn**2, rel=1e-6)         # 0.75 m > 0.6 m
    assert x.peak_velocity == pytest.approx(a / (wn * math.e), rel=1e-4)    # critically damped peak
    assert x.cue_duration_limit == pytest.approx(
        min(cue_duration_travel_limited(a, 0.5, 0.6), 0.6 / a), rel=1e-12)   # eq. 6.32 / 6.31
    assert x.cue_duration_limit == pytest.approx(0.6 / a, rel=1e-12)             # velocity-limited: 0.2 s
    # travel-limited (no velocity limit): seed eq. 6.32, t = sqrt(2 a_w y / (a^2 + a a_w)) = 0.239 s
    assert items[1].cue_duration_limit == pytest.approx(math.sqrt(2 * 0.5 * 0.6 / (a * a + a * 0.5)), rel=1e-12)
    assert not x.passed and any("exceeds the travel" in s for s in x.reasons)
    roll = items[3]   # 0.3 t e^{-t} peaks at 0.3/e, plus the 15 deg tilt cap
    assert roll.peak_excursion == pytest.approx(0.3 / math.e + math.radians(15), rel=1e-4)


def test_stroke_check_series500_platform():
    from hydroservo.platform import load_platform

    p = load_platform(ROOT / "examples" / "cae-series500-platform.toml")
    assert p.spec.cueing is not None
    assert p.spec.cueing.tilt.rate_limit == pytest.approx(math.radians(3))
    assert p.spec.cueing.stroke.washout_acceleration == pytest.approx(0.5, rel=1e-3)   # 19.7 in/s^2
    items = {i.axis: i for i in stroke_check(p.spec.cueing, p)}
    assert all(i.passed for i in items.values()), [i.reasons for i in items.values()]
    x = items["x"]
    assert x.cue_duration_limit == pytest.approx(
        cue_duration_travel_limited(4.0, p.spec.cueing.stroke.washout_acceleration, x.available), rel=1e-12)


# ---------------------------------------------------------------------------------------------
# inputs
# ---------------------------------------------------------------------------------------------

def test_csv_wrong_columns_name_the_column(tmp_path):
    good = "time [s],fx [m/s**2],fy,fz,wx [deg/s],wy,wz\n0,0,0,9.8,0,0,0\n0.1,1,0,9.8,10,0,0\n"
    m = parse_flight_csv(good)
    assert m.angular_rate[1, 0] == pytest.approx(math.radians(10))
    with pytest.raises(InputError) as e:
        parse_flight_csv(good.replace("fx [m/s**2]", "fxx [m/s**2]"))
    assert e.value.value == "fxx" and "did you mean 'fx'" in str(e.value)
    with pytest.raises(InputError) as e:
        parse_flight_csv("time,fx,fy,fz,wx,wy\n0,0,0,9.8,0,0\n1,0,0,9.8,0,0\n")
    assert "wz" in str(e.value)
    with pytest.raises(InputError) as e:
        parse_flight_csv(good.replace("fx [m/s**2]", "fx [m/s]"))
    assert "column 'fx'" in e.value.field
    with pytest.raises(InputError) as e:
        parse_flight_csv(good.replace("0.1,1", "0.0,1"))
    assert "column 'time'" in e.value.field
    with pytest.raises(InputError) as e:
        parse_flight_csv(good.replace("0.1,1,", "0.1,abc,"))
    assert "column 'fx'" in e.value.field
    path = tmp_path / "flight-x.csv"
    write_flight_csv(path, m, "round trip")
    m2 = read_flight_csv(path)
    np.testing.assert_allclose(m2.angular_rate, m.angular_rate, rtol=1e-8)


def test_example_flight_csv_frd_axes():
    m = read_flight_csv(ROOT / "examples" / "data" / "flight-takeoff.csv")
    assert m.specific_force[0] == pytest.approx([0, 0, G])          # frd -> flu: 1 g up
    k = np.searchsorted(m.t, 27.0)
    assert m.angular_rate[k, 1] == pytest.approx(-math.radians(3))  # nose-up rotation is -wy in flu
    r = cue(CueingConfig(), m, pilot_position=[1.016, 0.356, 1.524])
    assert np.all(np.isfinite(r.pose)) and r.metrics()["peak_x"] < 1.0


def test_manoeuvres():
    m = manoeuvre("sine", 4.0, 100.0, axis="z", amplitude="0.1 m/s**2", frequency="1 Hz")
    assert m.specific_force[25, 2] == pytest.approx(G + 0.1)
    t1 = manoeuvre("turbulence", 20.0, 100.0, rms=0.4, seed=3)
    t2 = manoeuvre("turbulence", 20.0, 100.0, rms=0.4, seed=3)
    t3 = manoeuvre("turbulence", 20.0, 100.0, rms=0.4, seed=4)
    np.testing.assert_array_equal(t1.specific_force, t2.specific_force)
    assert not np.allclose(t1.specific_force, t3.specific_force)
    assert np.sqrt(np.mean(t1.specific_force[:, 0] ** 2)) == pytest.approx(0.4, rel=1e-12)
    lb = manoeuvre("landing-bump", 3.0, 1000.0, width=0.2, start=1.0)
    assert lb.specific_force[1100, 2] == pytest.approx(G + 0.5 * G, rel=1e-9)   # half-sine peak
    ev = manoeuvre("engine-vibration", 1.0, 2000.0, harmonic=0.0, frequency="8 Hz")
    assert np.max(ev.specific_force[:, 2] - G) == pytest.approx(0.05 * G, rel=1e-3)
    with pytest.raises(InputError, match="landing-bump"):
        manoeuvre("landing_bump")
    with pytest.raises(InputError) as e:
        manoeuvre("step", amplitude=1.0, freq=2)
    assert e.value.value == "freq"
    with pytest.raises(InputError):
        AircraftMotion(np.array([0.0, 0.0]), np.zeros((2, 3)), np.zeros((2, 3)))


def test_config_units_and_errors():
    c = CueingConfig.model_validate({"translational": {"frequency": ["0.5 Hz", "2 rad/s", "4 rad/s"]}})
    assert c.translational.frequency[0] == pytest.approx(math.pi)
    assert c.translational.frequency[1] == pytest.approx(2.0)
    from hydroservo.cueing import cueing_config

    with pytest.raises(DesignFileError) as e:
        cueing_config({"tilt": {"rate_limt": "3 deg/s"}, "translational": {"scale": [1, 1]}})
    text = str(e.value)
    assert "rate_limt" in text and "translational.scale" in text
    m = manoeuvre("step", 2.0, 100.0)
    with pytest.raises(InputError, match="uniformly spaced"):
        t = m.t.copy()
        t[5] += 0.003
        washout(CueingConfig(), t, m.specific_force, m.angular_rate)


# ---------------------------------------------------------------------------------------------
# command side: elliptic filter, D/A, hold, latency
# ---------------------------------------------------------------------------------------------

@pytest.mark.parametrize("cutoff", [10.0, 20.0])
def test_elliptic_filter_meets_scipy_design(cutoff):
    d = CueingConfig.model_validate({"drive": {"cutoff": f"{cutoff} Hz"}}).drive
    b, a = drive.command_filter(d)
    rp, rs = d.passband_ripple, d.stopband_attenuation
    spec = drive.filter_spec(d)
    fp = np.linspace(0, cutoff, 20001)
    _, h = signal.freqs(b, a, worN=2 * np.pi * fp)
    g = 20 * np.log10(np.abs(h))
    assert g.max() == pytest.approx(0.0, abs=1e-6)         # odd order: 0 dB at DC and at the ripple peaks
    assert g.max() - g.min() == pytest.approx(rp, abs=1e-3)  # pass-band ripple
    fs = np.linspace(spec["stopband_edge"], 50 * cutoff, 40001)
    _, hs = signal.freqs(b, a, worN=2 * np.pi * fs)
    gs = 20 * np.log10(np.abs(hs))
    assert gs.max() <= -rs + 1e-6 and gs.max() == pytest.approx(-rs, abs=0.01)   # equiripple stop band
    # group delay: closed form vs the numerical phase slope near DC
    w = np.array([1e-3, 2e-3])
    _, hw = signal.freqs(b, a, worN=w)
    ph = np.unwrap(np.angle(hw))
    assert spec["group_delay_dc"] == pytest.approx(-(ph[1] - ph[0]) / (w[1] - w[0]), rel=1e-5)
    # measured in the time domain: a sine through the chain (fine frames, fine D/A) has the gain |H|
    for f0 in (0.4 * cutoff, 3 * cutoff):
        cfg = {"frame_rate": "20000 Hz", "compute_delay_frames": 0, "bits": 30, "cutoff": f"{cutoff} Hz"}
        dcfg = CueingConfig.model_validate({"drive": cfg}).drive
        t = np.arange(0, 2.0, 1e-4)
        x = np.sin(2 * np.pi * f0 * t)
        out = command_chain(t, x, np.zeros_like(x), dcfg, t_out=t, full_scale=[2.0], accel_full_scale=[1.0])
        k = t > 1.0
        basis = np.column_stack([np.sin(2 * np.pi * f0 * t[k]), np.cos(2 * np.pi * f0 * t[k])])
        amp = np.hypot(*np.linalg.lstsq(basis, out.pose[k, 0], rcond=None)[0])
        _, h0 = signal.freqs(b, a, worN=[2 * np.pi * f0])
        assert amp == pytest.approx(abs(h0[0]), rel=2e-3, abs=2e-5)
        if f0 > cutoff:
            assert 20 * np.log10(amp) < -rs + 0.5


def test_quantisation_error_bounded_by_half_lsb():
    rng = np.random.default_rng(7)
    fs = np.array([1.0, 0.5])
    bits = 10
    q = drive.lsb(bits, fs)
    x = rng.uniform(-fs, fs - q, size=(20000, 2))
    y, sat = drive.quantise(x, bits, fs)
    assert not sat.any()
    assert np.max(np.abs(y - x) / q) <= 0.5 + 1e-12
    assert np.max(np.abs(y - x) / q) > 0.49
    np.testing.assert_allclose(np.round(y / q), y / q, atol=1e-9)   # on the LSB grid
    y2, sat2 = drive.quantise(np.array([[1.5, -0.9]]), bits, fs)
    assert sat2.all() and y2[0, 0] == pytest.approx(fs[0] - q[0]) and y2[0, 1] == pytest.approx(-fs[1])
    # through the chain
    m = manoeuvre("sine", 3.0, 200.0, axis="x", amplitude=1.0, frequency=0.5)
    r = washout(config(tilt={"enabled": False}), m.t, m.specific_force, m.angular_rate)
    c = command_chain(r.t, r.pose, r.accel, CueingConfig.model_validate({"drive": {"bits": 8}}))
    lsb6 = drive.lsb(8, [1, 1, 1, 0.6, 0.6, 0.6])
    assert np.all(c.quantisation_error <= lsb6 / 2 + 1e-15)
    assert c.quantisation_error[0] > 0.3 * lsb6[0]


def test_chain_latency_matches_prediction_and_budget():
    cfg = CueingConfig.model_validate({"drive": {"bits": 30, "frame_rate": "30 Hz", "cutoff": "10 Hz"}})
    f0 = 0.2
    t = np.arange(0, 20.0 + 1e-9, 0.005)
    x = 0.1 * np.sin(2 * np.pi * f0 * t)
    pose = np.zeros((t.size, 6))
    pose[:, 0] = x
    c = command_chain(t, pose, None, cfg, t_out=t)
    k = t > 5
    basis = np.column_stack([np.sin(2 * np.pi * f0 * t[k]), np.cos(2 * np.pi * f0 * t[k])])
    s, co = np.linalg.lstsq(basis, c.pose[k, 0], rcond=None)[0]
    delay = -math.atan2(co, s) / (2 * np.pi * f0)
    lat = c.latency
    assert lat["zero_order_hold"] == pytest.approx(1 / 60)
    assert lat["host_compute"] == pytest.approx(1 / 30)
    assert delay == pytest.approx(lat["total"], abs=5e-4)   # 99.6 ms for 30 Hz frames and a 10 Hz filter
    ok = c.latency_budget(servo_delay=0.018)
    assert ok["passed"] and ok["total"] == pytest.approx(lat["total"] + 0.018)
    bad = drive.latency_budget(cfg, servo_delay=0.068)   # the seed's hardware delay counted on top of the filter
    assert not bad["passed"] and bad["margin"] < 0
    with pytest.raises(InputError):
        drive.latency_budget(cfg, servo_delay=-1.0)


def test_filter_removes_frame_rate_images():
    # a 1 Hz sine held at 30 Hz frames has images at 29 and 31 Hz; the filter passes them with |H|
    cfg = CueingConfig.model_validate({"drive": {"bits": 30, "compute_delay_frames": 0}})
    dt = 1 / 3000
    t = np.arange(0, 10.0, dt)
    pose = np.zeros((t.size, 6))
    acc = np.zeros((t.size, 6))
    acc[:, 2] = np.sin(2 * np.pi * t)
    c = command_chain(t, pose, acc, cfg, t_out=t)
    k = t >= 2.0   # eight whole periods after the start transient
    spec_h = np.abs(np.fft.rfft(c.held_accel[k, 2]))
    spec_f = np.abs(np.fft.rfft(c.accel[k, 2]))
    fr = np.fft.rfftfreq(int(k.sum()), dt)
    k = np.argmin(np.abs(fr - 29.0))
    b, a = drive.command_filter(cfg)
    _, h = signal.freqs(b, a, worN=[2 * np.pi * 29.0])
    assert spec_f[k] / spec_h[k] == pytest.approx(abs(h[0]), rel=0.02)
    assert 20 * np.log10(spec_f[k] / spec_h[k]) < -cfg.drive.stopband_attenuation + 0.1
    # without the filter the staircase reaches the output
    none = command_chain(t, pose, acc, CueingConfig.model_validate({"drive": {"bits": 30, "filter": "none",
                                                                              "compute_delay_frames": 0}}), t_out=t)
    np.testing.assert_array_equal(none.accel, none.held_accel)
