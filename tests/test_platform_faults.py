"""Safety and fault scenarios of the coupled platform (hydroservo.platform.faults; seed 000 §1.3, §7.2).

Known answers: the quasi-static power-failure retraction velocity through the metering orifice
(calcs.safety with the leg's share of the weight from kinematics.static_leg_forces), the
metering orifice's own sizing velocity (the design's [safety] retraction_velocity), the
structural limits as the foundation calcs compute them, and the geometry of the faults
(bottomed leg at its stroke end, runaway leg at its extend stop, current at the amplifier limit).
"""

from __future__ import annotations

import numpy as np
import pytest

import hydroservo.platform.faults as FL  # registers the scenarios
from hydroservo.analysis import analyse
from hydroservo.errors import InputError
from hydroservo.platform import dynamics_layout as D
from hydroservo.platform import kinematics as K
from hydroservo.platform.geometry import load_platform
from hydroservo.platform.scenarios import PLATFORM_SCENARIOS, simulate_platform
from hydroservo.simulation.channel import Channel

from conftest import EXAMPLES

S500_PLATFORM = EXAMPLES / "cae-series500-platform.toml"


@pytest.fixture(scope="module")
def p500():
    return load_platform(S500_PLATFORM)


@pytest.fixture(scope="module")
def power_failure(p500):
    return simulate_platform(p500, "power-failure", {})


def test_scenarios_registered():
    for name in ("power-failure", "jack-bottomed", "runaway"):
        assert name in PLATFORM_SCENARIOS


def test_quasi_static_velocity_reproduces_the_orifice_sizing(p500):
    """The channel's metering orifice is sized (calc metering_orifice) for the design's 2 in/s at
    the design's own load per jack; the closed form must give that velocity back at that load."""
    d = p500.actuators[0]
    ch = Channel.from_design(d)
    from hydroservo.analysis.derived import derive

    x = derive(d)
    w = x.load_mass * x.gravity - d.load.external_force
    assert FL.quasi_static_retraction_velocity(ch, w) == pytest.approx(d.safety.retraction_velocity, rel=2e-3)
    # a heavier leg retracts faster (more cap pressure across the orifice)
    assert FL.quasi_static_retraction_velocity(ch, 1.3 * w) > FL.quasi_static_retraction_velocity(ch, w)


def test_power_failure_descent_matches_the_quasi_static_retraction(p500, power_failure):
    r = power_failure
    t = r.t[:r.n_valid]
    q = r.pose()
    v = r.leg("velocity")
    x = r.leg("length") - r.model.p[D.PP_LMIN:D.PP_LMIN + 6]
    tf = 0.2
    cush = r.model.channels[0].get("cushion_len_cap")
    # steady part: after the first-second transient, above the cap cushion with margin
    sel = np.nonzero((t > tf + 1.5) & (x.min(axis=1) > cush + 0.05))[0][::20]
    assert len(sel) > 10
    worst = 0.0
    ps = r.leg("ps")  # the accumulators carry the descent once the pumps have stopped
    assert ps[sel[-1], 0] < ps[0, 0]
    for j in sel:
        w = K.static_leg_forces(p500, q[j])  # the leg's share of the weight at this pose
        for i in range(6):
            vq = FL.quasi_static_retraction_velocity(r.model.channels[i], float(w[i]), float(ps[j, i]))
            worst = max(worst, abs(-v[j, i] / vq - 1.0))
    assert worst < 0.02
    m = r.metrics
    assert m["retraction_velocity"] == pytest.approx(m["retraction_velocity_quasi_static"], rel=0.01)
    # the design's 2 in/s at its supply pressure (the leg share at neutral is the design's 3,720 lb),
    # lowered as the accumulators discharge: between the closed form at the lowest supply pressure
    # of the steady descent and at the design's
    w0 = float(K.static_leg_forces(p500, np.zeros(6))[0])
    ch = r.model.channels[0]
    v_hi = FL.quasi_static_retraction_velocity(ch, w0)
    v_lo = FL.quasi_static_retraction_velocity(ch, w0, float(ps[sel, 0].min()))
    assert v_hi == pytest.approx(2 * 0.0254, rel=0.05)
    assert v_lo * 0.98 < m["retraction_velocity"] < v_hi


def test_power_failure_settles_on_the_bottom(power_failure):
    r = power_failure
    m = r.metrics
    x_end = r.leg("length")[-1] - r.model.p[D.PP_LMIN:D.PP_LMIN + 6]
    assert np.all(np.abs(x_end) < 2e-3)          # every jack at its stroke end (on the stop)
    assert np.max(np.abs(r.leg("velocity")[-1])) < 1e-4
    assert m["settling_time"] is not None and 5.0 < m["settling_time"] < 20.0
    # travel / velocity: the descent time is the leg travel over the retraction velocity
    travel = (r.leg("length")[0] - r.model.p[D.PP_LMIN:D.PP_LMIN + 6]).mean()
    assert m["settling_time"] == pytest.approx(travel / m["retraction_velocity"], rel=0.1)
    assert m["peak_pilot_acceleration_g"] == pytest.approx(m["peak_pilot_acceleration"] / r.model.platform.gravity)
    assert m["peak_chamber_pressure"] >= m["peak_cap_pressure"] > 0


def test_structural_limits_are_the_foundation_calcs(p500):
    d = p500.actuators[0]
    q = analyse(d).quantities
    lim = FL.structural_limits(d)
    n = d.requirements.min_safety_factor
    assert lim["rod_allowable_load"]["value"] == pytest.approx(q["rod.allowable_load"].value)
    assert lim["column_allowable_load"]["value"] == pytest.approx(q["column.critical_load"].value / n)
    assert lim["tie_rod_separation_pressure"]["value"] == pytest.approx(q["tie_rods.separation_pressure"].value)
    # the cylinder body meets exactly the required factor at the allowable pressure (stresses ~ pressure)
    p_allow = lim["cylinder_allowable_pressure"]["value"]
    assert p_allow == pytest.approx(d.supply.relief_pressure * q["cylinder.safety_factor"].value / n)


def test_jack_bottomed(p500):
    r = simulate_platform(p500, "jack-bottomed", {"leg": "2"})
    m = r.metrics
    k = 1
    lmin = r.model.p[D.PP_LMIN:D.PP_LMIN + 6]
    x = r.leg("length") - lmin
    t = r.t[:r.n_valid]
    late = t > t[-1] - 2.0
    assert np.all(np.abs(x[late, k]) < 3e-3)       # held at the bottom of its stroke
    # the other five follow their inverse-kinematics commands of the pose sine
    cmd = r.leg("command")
    others = [i for i in range(6) if i != k]
    swing = np.ptp(cmd[late][:, others], axis=0)
    assert np.all(swing > 0.02)
    # (within the lag of the 0.5 Hz position loops, seed 000 §6.7, at the 0.5 Hz drive)
    assert np.max(np.abs(r.leg("length")[late][:, others] - cmd[late][:, others])) < 0.2 * swing.max()
    # the pose is then not the commanded one: the platform turns about the bottomed jack
    assert m["peak_pose_deviation_rotation"] > 0.05
    assert m["fault_leg_travel"] == pytest.approx(-x[0, k], abs=3e-3)
    _check_structural_metrics(r)


def test_runaway_extends_into_the_stop(p500):
    r = simulate_platform(p500, "runaway", {})
    m = r.metrics
    k = 0
    ch = r.model.channels[k]
    t = r.t[:r.n_valid]
    x = r.leg("length") - r.model.p[D.PP_LMIN:D.PP_LMIN + 6]
    assert x[-1, k] == pytest.approx(ch.get("stroke"), abs=3e-3)          # at its extend stop
    cur = r.leg("current")[:, k]
    after = t > 0.25
    assert np.allclose(cur[after], ch.get("max_current"))                  # hard-over at the amplifier limit
    assert np.all(np.abs(cur[t < 0.19]) < 0.1 * ch.get("rated_current"))   # holding before the fault
    # the five holding legs keep their lengths within a few mm once it has settled
    others = [i for i in range(6) if i != k]
    assert np.max(np.abs(x[-1, others] - x[0, others])) < 5e-3
    # the relief valves vent the jack's ports (seed 000 §1.3): the oil the spear traps is not
    # limited by their 2,000 psi setting but by the spear, far above it in a full-flow runaway
    relief = p500.actuators[0].supply.relief_pressure
    assert m["peak_cushion_pressure"] > 2.0 * relief
    # full valve flow: faster than under §6.5's load (66 % of supply), slower than with no load at all
    from hydroservo.analysis import analyse

    v_65 = analyse(p500.actuators[0]).value("performance.max_velocity")
    assert v_65 < m["peak_fault_leg_velocity"] < ch.get("valve_velocity_gain")
    _check_structural_metrics(r)
    assert m["structural_pass"] == 0.0                                   # the stop impact breaks the limits


def test_runaway_reduced_current_is_slower(p500):
    r = simulate_platform(p500, "runaway", {"current": "0.3", "direction": "retract"}, duration=1.0)
    ch = r.model.channels[0]
    t = r.t[:r.n_valid]
    assert np.allclose(r.leg("current")[t > 0.25, 0], -0.3 * ch.get("rated_current"))
    assert r.leg("velocity")[t > 0.3, 0].max() < 1e-3     # retracting


def _check_structural_metrics(r):
    m = r.metrics
    f = r.leg("force")
    assert m["margin_rod_allowable_load"] == pytest.approx(m["limit_rod_allowable_load"] / f.max())
    assert m["margin_column_allowable_load"] == pytest.approx(m["limit_column_allowable_load"] / f.max())
    pmax = max(r.leg(n).max() for n in ("p1", "p2", "p1l", "p2l"))
    assert m["margin_tie_rod_separation_pressure"] == pytest.approx(m["limit_tie_rod_separation_pressure"] / pmax)
    margins = [v for kk, v in m.items() if kk.startswith("margin_") and v is not None]
    assert m["structural_pass"] == (1.0 if min(margins) >= 1.0 else 0.0)


@pytest.mark.parametrize("name, params, fragment", [
    ("runaway", {"leg": "7"}, "leg number"),
    ("runaway", {"direction": "sideways"}, "direction"),
    ("runaway", {"current": "5"}, "amplifier limit"),
    ("jack-bottomed", {"depth": "3 in"}, "cushion length"),
    ("jack-bottomed", {"frequency": "0 Hz"}, "positive"),
    ("power-failure", {"fail_time": "100 s"}, "within the simulated time"),
])
def test_bad_parameters(p500, name, params, fragment):
    with pytest.raises(InputError, match=fragment):
        simulate_platform(p500, name, params)


def test_plot(power_failure, tmp_path):
    out = FL.plot_fault_result(power_failure, str(tmp_path / "pf.png"))
    assert (tmp_path / "pf.png").stat().st_size > 10_000 and out.endswith("pf.png")
