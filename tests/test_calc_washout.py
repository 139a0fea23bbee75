"""Wash-out limits against seed 000 §6.6 and the closed-form kinematics."""

import math

import pytest

from hydroservo.calcs import run
from hydroservo.calcs.washout import cue_duration_travel_limited


def test_seed_example():
    # seed 000 §6.6: a_w = 19.7 in/s^2, y = 23.6 in, a = 236 in/s^2, v_lim = 23.6 in/s
    r = run("washout_limits", {"washout_acceleration": "19.7 in/s^2", "travel": "23.6 in",
                                "cue_acceleration": "236 in/s^2", "velocity_limit": "23.6 in/s"})
    assert r["washout.max_velocity"] == pytest.approx(30.49 * 0.0254, rel=1e-3)
    assert r["washout.cue_duration"] == pytest.approx(0.100, rel=1e-6)
    # seed: displacement during the cue 1.56 in (Fig. 6.8 read-off: a t^2/2 = 1.18 in at 0.1 s)
    assert r["washout.cue_travel"] == pytest.approx(0.5 * 236 * 0.1**2 * 0.0254, rel=1e-9)


def test_travel_limited_duration_uses_the_whole_travel():
    a, aw, y = 3.0, 0.5, 0.6
    t = cue_duration_travel_limited(a, aw, y)
    v = a * t
    assert 0.5 * a * t * t + v * v / (2 * aw) == pytest.approx(y, rel=1e-12)


def test_metric_inputs_match_us_inputs():
    si = run("washout_limits", {"washout_acceleration": "0.5 m/s^2", "travel": "0.6 m", "cue_acceleration": "6 m/s^2"})
    assert si["washout.cue_duration"] == si["washout.cue_duration_travel_limited"]
    assert si["washout.max_velocity"] == pytest.approx(math.sqrt(0.6), rel=1e-12)


def test_design_analysis_uses_the_design_stroke_for_the_washout_travel():
    """Without performance.washout_travel the wash-out works in half the design stroke less
    the longer cushion (seed 000 §6.6); the analysis states the travel it used, and the report's
    design point reads it from there."""
    import tomllib

    from conftest import S500_PATH
    from hydroservo import units
    from hydroservo.analysis import analyse
    from hydroservo.design import parse_design

    raw = tomllib.loads(S500_PATH.read_text())
    raw["performance"].pop("washout_travel", None)
    raw["performance"]["design_stroke"] = "40 in"
    d = parse_design(raw)
    q = analyse(d).quantities
    c = d.cylinder
    assert q["washout.travel"].value == pytest.approx(0.5 * units.parse("40 in", "m") - max(c.cushion_length_cap, c.cushion_length_rod))
    assert q["washout.max_velocity"].value == pytest.approx(math.sqrt(2 * d.performance.washout_acceleration
                                                                      * q["washout.travel"].value))
