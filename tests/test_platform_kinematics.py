"""Platform file, kinematics and envelope (hydroservo.platform).

Independent references: the seed 000 §2.3.4 per-jack loads (18,000 lb over six jacks at
neutral, all extended and all retracted), closed-form heave limits, finite differences of
the closed-form inverse kinematics, and the forward/inverse round trip."""

import copy
import json
import math
import subprocess
import sys
import tomllib

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from hydroservo.errors import DesignFileError, InputError
from hydroservo.platform import envelope as E
from hydroservo.platform import kinematics as K
from hydroservo.platform.geometry import load_platform, parse_platform

from conftest import EXAMPLES

INCH, LBF = 0.0254, 4.4482216152605
S500_PLATFORM = EXAMPLES / "cae-series500-platform.toml"
GENHEX_PLATFORM = EXAMPLES / "linuxcnc-genhex-platform.toml"
CLI = [sys.executable, "-m", "hydroservo.cli.main"]


@pytest.fixture(scope="module")
def p500():
    return load_platform(S500_PLATFORM)


@pytest.fixture(scope="module")
def genhex():
    return load_platform(GENHEX_PLATFORM)


@pytest.fixture
def raw500():
    with open(S500_PLATFORM, "rb") as f:
        return tomllib.load(f)


def _problems(raw):
    with pytest.raises(DesignFileError) as e:
        parse_platform(raw, "bad.toml", str(EXAMPLES))
    return e.value.problems


# --- platform file -------------------------------------------------------------------------

def test_series500_neutral_lengths_and_actuators(p500):
    # §2.1 table: 92 / 119 / 146 in pivot to pivot, taken from the actuator design
    assert K.inverse(p500, np.zeros(6)) == pytest.approx([119 * INCH] * 6, rel=1e-12)
    assert (p500.length_min, p500.length_max) == pytest.approx((92 * INCH, 146 * INCH))
    assert len(p500.actuators) == 6 and all(a is p500.actuators[0] for a in p500.actuators)
    assert p500.actuators[0].cylinder.bore == pytest.approx(3.5 * INCH)
    # functional limits: 50.25 in effective stroke (§2.1 table)
    lo, hi = p500.limits("functional")
    assert (hi - lo) == pytest.approx(50.25 * INCH)


def test_genhex_published_coordinates(genhex):
    # genhexkins.h: base joints pairwise coincident on a 26.5 in circle, platform joints on 11.54 in
    assert np.linalg.norm(genhex.base[:, :2], axis=1) == pytest.approx([26.5 * INCH] * 6, rel=1e-4)
    assert np.linalg.norm(genhex.top[:, :2], axis=1) == pytest.approx([math.hypot(1, 11.5) * INCH] * 6, rel=1e-3)
    assert np.mean(K.inverse(genhex, np.zeros(6))) == pytest.approx(41.84 * INCH, rel=1e-12)


@pytest.mark.parametrize("length_in, seed_lbf", [(119, 3720), (146, 3424), (92, 4659)])
def test_seed_per_jack_load(p500, length_in, seed_lbf):
    """seed 000 §2.3.4: 18,000 lb supported; per jack 3,720 lb at neutral, 3,424 lb all jacks
    extended, 4,659 lb all retracted.  The joint circles were fitted to the neutral value only,
    so the extended and retracted loads are independent checks of the geometry."""
    span = np.linalg.norm((p500.top - p500.base)[:, :2], axis=1)[0]
    z = math.sqrt((length_in * INCH) ** 2 - span**2) - p500.neutral_height
    q = np.array([0, 0, z, 0, 0, 0])
    assert K.inverse(p500, q) == pytest.approx([length_in * INCH] * 6, rel=1e-12)
    f = K.static_leg_forces(p500, q) / LBF
    assert f == pytest.approx([seed_lbf] * 6, rel=1e-3)


def test_unknown_key_suggests(raw500):
    raw500["geometry"]["top"]["radus"] = "70 in"
    (p,) = _problems(raw500)
    assert "geometry.top.radus is not a known field" in p and "did you mean 'radius'" in p


def test_wrong_dimension_and_bad_half_angle(raw500):
    raw500["geometry"]["base"]["radius"] = "3 psi"
    raw500["geometry"]["top"]["half_angle"] = "75 deg"
    probs = _problems(raw500)
    assert any(p.startswith("geometry.base.radius = 3 psi") and "[length]" in p for p in probs)
    assert any(p.startswith("geometry.top.half_angle") and "between 0 and 60 deg" in p for p in probs)


def test_pilot_and_accelerometer_points_need_three_coordinates(raw500):
    raw500["pilot"]["position"] = ["40 in", "14 in"]
    raw500["accelerometers"][0]["position"] = ["1 in", "2 in", "3 in", "4 in"]
    probs = _problems(raw500)
    assert any(p.startswith("pilot.position") and "three coordinates [x, y, z], got 2" in p for p in probs)
    assert any(p.startswith("accelerometers[0].position") and "got 4" in p for p in probs)


def test_missing_actuator_file(raw500):
    raw500["legs"]["actuator"] = "no-such-actuator.toml"
    (p,) = _problems(raw500)
    assert "legs.actuator = 'no-such-actuator.toml' is not a file" in p


def test_both_circle_and_joints(raw500):
    raw500["geometry"]["base_joints"] = [["0 m", "0 m", "0 m"]] * 6
    (p,) = _problems(raw500)
    assert "give exactly one of geometry.base" in p


def test_neutral_unreachable(raw500):
    raw500["legs"]["length_neutral"] = "60 in"   # shorter than the 70.4 in horizontal span
    raw500["legs"]["length_min"] = "50 in"
    (p,) = _problems(raw500)
    assert "neutral_height" in p and "horizontal span" in p


def test_payload_mass_or_weight(raw500):
    raw500["payload"]["mass"] = "8000 kg"
    (p,) = _problems(raw500)
    assert p.startswith("payload.weight") and "cannot be given together" in p


def test_bad_pose_input(p500):
    with pytest.raises(InputError):
        K.inverse(p500, [0, 0, float("nan"), 0, 0, 0])
    with pytest.raises(InputError) as e:
        K.parse_pose({"twist": "3 deg"})
    assert "is not an axis" in str(e.value)
    with pytest.raises(InputError):
        K.parse_pose({"pitch": "3 in"})


# --- kinematics properties -------------------------------------------------------------------

def _pose_strategy(scale_t, scale_r):
    return st.tuples(*([st.floats(-scale_t, scale_t)] * 3 + [st.floats(-scale_r, scale_r)] * 3)).map(np.array)


POSES = _pose_strategy(0.6, 0.35)
RATES = _pose_strategy(0.6, 0.5)


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(q=POSES)
def test_roundtrip_from_neutral(p500, q):
    if not K.within_limits(p500, q, "stop")[0]:
        return
    res = K.forward(p500, K.inverse(p500, q))
    assert res.pose == pytest.approx(q, abs=1e-9)


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(q=POSES, dq=_pose_strategy(0.02, 0.01))
def test_roundtrip_seeded_with_previous_pose(p500, genhex, q, dq):
    for p, s in ((p500, 1.0), (genhex, 0.35)):
        q1 = q * s
        if not (K.within_limits(p, q1, "stop")[0] and K.within_limits(p, q1 + dq * s, "stop")[0]):
            continue
        res = K.forward(p, K.inverse(p, q1 + dq * s), seed=q1)
        assert res.pose == pytest.approx(q1 + dq * s, abs=1e-9)
        assert res.iterations <= 4   # quadratic convergence from a nearby seed


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(q=POSES)
def test_pose_jacobian_against_finite_differences(p500, q):
    h = 1e-6
    fd = np.column_stack([(K.inverse(p500, q + h * e) - K.inverse(p500, q - h * e)) / (2 * h) for e in np.eye(6)])
    assert K.pose_jacobian(p500, q) == pytest.approx(fd, abs=1e-6)


def _skew(w):
    return np.array([[0, -w[2], w[1]], [w[2], 0, -w[0]], [-w[1], w[0], 0]])


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(q=POSES, w=st.tuples(st.floats(-1, 1), st.floats(-1, 1), st.floats(-1, 1)).map(np.array))
def test_twist_jacobian_against_finite_differences(p500, q, w):
    """J [v; w]: the leg rates for an origin velocity v and a spatial angular velocity w,
    against lengths computed directly from the moved joint positions (no Euler angles)."""
    v = np.array([0.3, -0.2, 0.1])
    R = K.rotation(*q[3:])
    P = K.origin(p500, q)

    def lengths(t):
        Rt = _rodrigues(w * t) @ R
        return np.linalg.norm(P + v * t + p500.top @ Rt.T - p500.base, axis=1)

    h = 1e-6
    fd = (lengths(h) - lengths(-h)) / (2 * h)
    assert K.jacobian(p500, q) @ np.concatenate([v, w]) == pytest.approx(fd, abs=1e-7)


def _rodrigues(phi):
    a = np.linalg.norm(phi)
    if a == 0:
        return np.eye(3)
    k = _skew(phi / a)
    return np.eye(3) + math.sin(a) * k + (1 - math.cos(a)) * k @ k


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(q=POSES, qd=RATES, qdd=RATES)
def test_leg_rates_against_finite_differences(p500, q, qd, qdd):
    """Leg velocities and accelerations (with the velocity-product terms) against central
    differences of the closed-form lengths along q(t) = q + qd t + qdd t^2 / 2."""
    def lengths(t):
        return K.inverse(p500, q + qd * t + 0.5 * qdd * t * t)

    h = 1e-4
    l0, lp, lm = lengths(0.0), lengths(h), lengths(-h)
    r = K.leg_rates(p500, q, qd, qdd)
    assert r.lengths == pytest.approx(l0, abs=1e-12)
    assert r.velocities == pytest.approx((lp - lm) / (2 * h), abs=1e-6)
    assert r.accelerations == pytest.approx((lp - 2 * l0 + lm) / h**2, abs=2e-4)
    # no acceleration input: only the velocity-product terms remain
    r0 = K.leg_rates(p500, q, qd)
    assert r0.accelerations == pytest.approx(r0.velocity_product)


@settings(max_examples=30, deadline=None)
@given(q=POSES, qd=RATES)
def test_angular_velocity_matches_rotation_derivative(q, qd):
    h = 1e-6
    Rd = (K.rotation(*(q[3:] + h * qd[3:])) - K.rotation(*(q[3:] - h * qd[3:]))) / (2 * h)
    W = Rd @ K.rotation(*q[3:]).T
    w = K.angular_velocity(q, qd)
    assert np.array([W[2, 1], W[0, 2], W[1, 0]]) == pytest.approx(w, abs=1e-7)
    assert K.rotation(*q[3:]) @ K.rotation(*q[3:]).T == pytest.approx(np.eye(3), abs=1e-12)


def test_joint_angles_at_neutral(p500):
    # at neutral each leg is 36.25 deg from vertical (seed 000 §2.3.4, cos = 18000 / (6 x 3720))
    span = np.linalg.norm((p500.top - p500.base)[:, :2], axis=1)
    b, t = K.joint_angles(p500, np.zeros(6))
    assert np.degrees(b) == pytest.approx([math.degrees(math.acos(18000 / (6 * 3720)))] * 6, abs=0.01)
    assert b == pytest.approx(t)   # both frames level
    assert np.degrees(np.arcsin(span / (119 * INCH))) == pytest.approx(np.degrees(b))


def test_condition_number_singular(raw500):
    p = parse_platform(raw500, "x.toml", str(EXAMPLES))
    assert 1.0 <= K.condition_number(p, np.zeros(6)) < 5
    raw = copy.deepcopy(raw500)
    raw["geometry"]["neutral_height"] = "1e-6 in"   # legs in the base plane: no heave stiffness
    raw["legs"]["length_neutral"] = "71 in"
    raw["legs"]["length_min"] = "60 in"
    flat = parse_platform(raw, "x.toml", str(EXAMPLES))
    assert K.condition_number(flat, np.zeros(6)) > 1e6


# --- envelope --------------------------------------------------------------------------------

def test_heave_limits_closed_form(p500):
    span = np.linalg.norm((p500.top - p500.base)[:, :2], axis=1)[0]
    for kind in ("stop", "functional"):
        lo, hi = p500.limits(kind)
        up, why_up = E.excursion(p500, 2, +1.0, kind)
        down, why_down = E.excursion(p500, 2, -1.0, kind)
        assert up == pytest.approx(math.sqrt(hi**2 - span**2) - p500.neutral_height, abs=1e-8)
        assert down == pytest.approx(p500.neutral_height - math.sqrt(lo**2 - span**2), abs=1e-8)
        assert "maximum length" in why_up and "minimum length" in why_down
    # stop to stop: +31.96 / -36.70 in follows from the seed's lengths and loads alone
    assert E.excursion(p500, 2, +1.0, "stop")[0] / INCH == pytest.approx(31.96, abs=0.01)
    assert E.excursion(p500, 2, -1.0, "stop")[0] / INCH == pytest.approx(36.70, abs=0.01)


def test_series500_envelope(p500):
    env = E.envelope(p500, "functional", samples=300, seed=1)
    lim = {a.axis: a for a in env.axes}
    # 3-fold symmetric 6-6 platform: lateral, roll and yaw are symmetric about neutral
    for ax in ("y", "roll", "yaw"):
        assert lim[ax].positive == pytest.approx(lim[ax].negative, rel=1e-6)
    # every excursion lies on the limiting leg's length limit
    lo, hi = p500.limits("functional")
    for i, a in enumerate(env.axes):
        q = np.zeros(6)
        q[i] = a.positive
        assert min(abs(K.inverse(p500, q).max() - hi), abs(K.inverse(p500, q).min() - lo)) < 1e-6
    stop = {a.axis: a for a in env.stop_axes}
    assert all(stop[k].positive > lim[k].positive for k in lim)
    # seed 000 §1.2: "any combination of 20 % of the maximum excursions" (Series 400 statement)
    assert env.combined_fraction >= 0.20
    assert all(K.within_limits(p500, q, "functional")[0] for q in _corners(env, 0.999 * env.combined_fraction))
    assert not all(K.within_limits(p500, q, "functional")[0] for q in _corners(env, env.combined_fraction + 2e-3))
    assert 0.0 < env.sampled_fraction < 1.0


def _corners(env, c):
    for k in range(64):
        yield np.array([(a.positive if (k >> i) & 1 else -a.negative) * c for i, a in enumerate(env.axes)])


# --- CLI -------------------------------------------------------------------------------------

def test_cli_kinematics_json():
    r = subprocess.run(CLI + ["platform", "kinematics", str(S500_PLATFORM), "--json", "--samples", "40",
                              "--pose", "pitch=10 deg"], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    d = json.loads(r.stdout)
    assert d["roundtrip_max_error"] < 1e-9
    assert d["neutral"]["leg_lengths"] == pytest.approx([119 * INCH] * 6)
    assert d["at_pose"]["pose"][4] == pytest.approx(math.radians(10))
    assert d["pose_reachable"] is True


def test_cli_envelope_json_and_bad_input(tmp_path):
    r = subprocess.run(CLI + ["platform", "envelope", str(GENHEX_PLATFORM), "--json", "--samples", "50",
                              "--plot", str(tmp_path / "env.png")], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    d = json.loads(r.stdout)
    assert [a["axis"] for a in d["single_axis"]] == list(K.AXES)
    assert (tmp_path / "env.png").stat().st_size > 0
    bad = subprocess.run(CLI + ["platform", "kinematics", str(S500_PLATFORM), "--pose", "twist=3 deg"],
                         capture_output=True, text=True, timeout=120)
    assert bad.returncode == 2 and "is not an axis" in bad.stderr and "Traceback" not in bad.stderr


def test_joint_angle_limit_binds(genhex):
    """genhex: 50 deg joint cones (assumed); the pitch excursion ends where an upper joint
    reaches 50 deg, not at a leg-length limit."""
    x, why = E.excursion(genhex, 4, +1.0, "functional")
    assert "upper joint angle" in why
    q = np.zeros(6)
    q[4] = x
    b, t = K.joint_angles(genhex, q)
    assert math.degrees(t.max()) == pytest.approx(50.0, abs=1e-5)
    lo, hi = genhex.limits("functional")
    assert lo < K.inverse(genhex, q).min() and K.inverse(genhex, q).max() < hi


def test_batched_rotations_are_the_single_ones():
    rng = np.random.default_rng(2)
    a = rng.normal(0.0, 0.6, (40, 3))
    R, E = K.rotations(a), K.euler_rate_matrices(a)
    for i in range(40):
        np.testing.assert_allclose(R[i], K.rotation(*a[i]), atol=1e-15)
        np.testing.assert_allclose(E[i], K.euler_rate_matrix(*a[i]), atol=1e-15)
