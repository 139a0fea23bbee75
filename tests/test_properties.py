"""Property tests through the code users run: any generated design file, scenario parameter
or study gives finite results or a clear error naming what is wrong (HydroservoError: the
CLI's exit 2) -- never another exception, a NaN or a hang.

Designs are the industrial example with numeric values scaled over twelve decades, negated or
zeroed (the shapes of input an engineer mistypes); scenario parameters are quantities of the
parameter's dimension over the same range, of the wrong dimension, or text; every case runs
under a time limit (SIGALRM)."""

import copy
import math
import re
import signal
import tomllib
from contextlib import contextmanager

import numpy as np
import pytest
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st

from hydroservo.errors import HydroservoError

from conftest import EXAMPLES, INDUSTRIAL_STEP_PATH

IND = EXAMPLES / "industrial-100-70.toml"
_NUM = re.compile(r"^\s*([-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)(.*)$")


@contextmanager
def time_limit(seconds: int):
    def _raise(signum, frame):
        raise TimeoutError(f"case took more than {seconds} s")

    old = signal.signal(signal.SIGALRM, _raise)
    signal.alarm(seconds)
    try:
        yield
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, old)


def _quantity_leaves(node, prefix=()):
    """Paths of the leaves that are a number followed by a unit ('100 mm') or a plain number."""
    if isinstance(node, dict):
        for k, v in node.items():
            yield from _quantity_leaves(v, prefix + (k,))
    elif isinstance(node, list):
        for i, v in enumerate(node):
            yield from _quantity_leaves(v, prefix + (i,))
    elif isinstance(node, (int, float)) and not isinstance(node, bool):
        yield prefix
    elif isinstance(node, str) and _NUM.match(node):
        yield prefix


def _get(raw, path):
    for k in path:
        raw = raw[k]
    return raw


def _put(raw, path, value):
    for k in path[:-1]:
        raw = raw[k]
    raw[path[-1]] = value


def _scaled(value, factor):
    if isinstance(value, (int, float)):
        return value * factor if isinstance(value, float) or factor != int(factor) else int(value * factor)
    m = _NUM.match(value)
    return f"{float(m.group(1)) * factor:.6g}{m.group(2)}"


FACTORS = st.one_of(st.floats(-6.0, 6.0).map(lambda e: 10.0 ** e), st.sampled_from([0.0, -1.0, 1e-9, 1e9]))


def _assert_finite(obj, where=""):
    if isinstance(obj, dict):
        for k, v in obj.items():
            _assert_finite(v, f"{where}.{k}")
    elif isinstance(obj, (list, tuple)):
        for i, v in enumerate(obj):
            _assert_finite(v, f"{where}[{i}]")
    elif isinstance(obj, float):
        assert math.isfinite(obj), f"{where} = {obj}"
    elif isinstance(obj, np.ndarray) and obj.dtype.kind == "f":
        assert np.all(np.isfinite(obj)), where


def _clear_error(exc: HydroservoError):
    event(f"error: {type(exc).__name__}")
    text = str(exc)
    assert text.strip(), "an error with no message"
    assert "Traceback" not in text


@pytest.fixture(scope="module")
def ind_raw():
    with open(IND, "rb") as f:
        return tomllib.load(f)


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(data=st.data())
def test_any_scaled_design_gives_finite_results_or_a_clear_error(ind_raw, data):
    """The whole design calculation (`hydroservo calc`) on a design with one to three values
    scaled, negated or zeroed."""
    from hydroservo.analysis import analyse
    from hydroservo.design.loader import parse_design

    raw = copy.deepcopy(ind_raw)
    paths = list(_quantity_leaves(raw))
    for _ in range(data.draw(st.integers(1, 3))):
        path = data.draw(st.sampled_from(paths))
        _put(raw, path, _scaled(_get(raw, path), data.draw(FACTORS)))
    with time_limit(60):
        try:
            a = analyse(parse_design(raw, "fuzz.toml"))
        except HydroservoError as exc:
            _clear_error(exc)
            return
    event("computed")
    _assert_finite(a.to_json()["quantities"], "quantities")
    for r in a.requirements:
        assert math.isfinite(r.value) and math.isfinite(r.limit), r.name


def _scenario_values(param):
    """A value for one scenario parameter: mostly a plausible one (within a decade of its
    default, in its own unit), else a quantity over twelve decades (signed), of the wrong
    dimension, a bare number, text, or one of its choices."""
    unit = getattr(param, "unit", None) or ""
    choices = getattr(param, "choices", None) or ()
    default = getattr(param, "default", None)
    if choices:
        return st.one_of(st.sampled_from(list(choices)), st.sampled_from(list(choices)), st.sampled_from(["", "abc"]))
    wild = [st.sampled_from(["", "abc", "1,5 s", "1 m=2"]), st.floats(-1e6, 1e6).map(lambda x: f"{x:.4g} kg"),
            st.tuples(st.floats(-6.0, 6.0), st.sampled_from([1.0, -1.0])).map(
                lambda t: f"{t[1] * 10.0 ** t[0]:.4g} {unit}".strip())]
    if isinstance(default, (int, float)) and not isinstance(default, bool) and default > 0:
        near = st.floats(-1.0, 1.0).map(lambda e, d=float(default): f"{d * 10.0 ** e:.4g} {unit}".strip())
        return st.one_of(near, near, near, *wild)
    return st.one_of(*wild)


SCENARIO_NAMES = ("step", "sine", "chirp", "reversal", "runaway", "cushion-drop", "power-failure")


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(data=st.data())
def test_any_scenario_parameters_give_finite_metrics_or_a_clear_error(data):
    """`hydroservo simulate --set ...`: every scenario's parameters, one or two at a time, on the
    benchmark actuator (a short simulated time keeps each case cheap)."""
    from hydroservo.design import load_design
    from hydroservo.simulation.scenarios import SCENARIOS, simulate

    name = data.draw(st.sampled_from(SCENARIO_NAMES))
    sc = SCENARIOS[name]
    params = {}
    for p in data.draw(st.lists(st.sampled_from(sc.params), min_size=1, max_size=2, unique_by=lambda p: p.name)):
        params[p.name] = data.draw(_scenario_values(p))
    design = load_design(INDUSTRIAL_STEP_PATH if name != "cushion-drop" else EXAMPLES / "cae-series500.toml")
    with time_limit(90):
        try:
            r = simulate(design, name, params, duration=0.3 if name not in ("power-failure",) else 1.0)
        except HydroservoError as exc:
            _clear_error(exc)
            return
    event(f"simulated {name}")
    _assert_finite({k: v for k, v in r.metrics.items() if v is not None}, f"{name}.metrics")
    assert np.all(np.isfinite(r.y[:r.n_valid])) and np.all(np.isfinite(r.aux[:r.n_valid]))
    assert r.metrics["min_chamber_pressure"] >= r.channel.get("cavitation_floor") - 1e-6  # never below vacuum


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(data=st.data())
def test_any_study_spec_loads_or_gives_a_clear_error(tmp_path_factory, data):
    """A study file with generated parameter lists, ranges and outputs: it loads (and its points
    are finite) or names what is wrong."""
    from hydroservo.studies import load_study

    d = tmp_path_factory.mktemp("study")
    (d / "base.toml").write_bytes(IND.read_bytes())
    fields = {"cylinder.bore": ("mm", 100.0), "supply.pressure": ("bar", 210.0), "servovalve.rated_flow": ("L/min", 60.0),
              "cylinder.stroke": ("mm", 500.0), "load.mass": ("kg", 100.0), "no.such_field": ("mm", 1.0)}
    field = data.draw(st.sampled_from(list(fields)))
    unit, typical = fields[field]
    kind = data.draw(st.sampled_from(["values", "range", "distribution"]))
    good = st.floats(-1.0, 0.3).map(lambda e: f'"{typical * 10.0 ** e:.4g} {unit}"')
    num = st.one_of(good, good, good, st.floats(-1e6, 1e6).map(lambda x: f'"{x:.4g} {unit}"'),
                    st.sampled_from(['"3 psi"', '"x"', "7"]))
    if kind == "values":
        spec = f"values = [{', '.join(data.draw(st.lists(num, min_size=0, max_size=3)))}]"
    elif kind == "range":
        spec = f"min = {data.draw(num)}\nmax = {data.draw(num)}\ncount = {data.draw(st.integers(-2, 5))}"
    else:
        spec = (f'distribution = "{data.draw(st.sampled_from(["normal", "uniform", "beta"]))}"\n'
                f"tolerance = {data.draw(num)}" + (f"\nnominal = {data.draw(num)}" if data.draw(st.booleans()) else ""))
    samples = data.draw(st.integers(-1, 20))
    outputs = data.draw(st.sampled_from(['["performance.max_velocity"]', '["performance.max_velocity"]', '["nope.nothing"]',
                                         '[]', '"x"']))
    method = data.draw(st.sampled_from(["lhs", "random"])) if kind == "distribution" else "grid"
    text = (f'[study]\ndesign = "base.toml"\nmethod = "{method}"\n'
            + (f"samples = {samples}\n" if method != "grid" else "")
            + f"outputs = {outputs}\n[[parameters]]\nfield = \"{field}\"\n{spec}\n")
    (d / "s.toml").write_text(text, encoding="utf-8")
    with time_limit(30):
        try:
            s = load_study(d / "s.toml")
            pts = s.points()
        except HydroservoError as exc:
            _clear_error(exc)
            return
    event("loaded")
    for p in pts:
        _assert_finite({k: float(v) for k, v in p.items()}, "point")


_AXES = ("x", "y", "z", "roll", "pitch", "yaw", "heave", "surge")


def _platform_values(param):
    """A value for one platform-scenario parameter: the text ones (axis, amplitude, pose, leg,
    direction, current) drawn from their plausible forms and their mistyped ones; the quantity
    ones as for the channel."""
    name = param.name
    mag = st.tuples(st.floats(-3.0, 1.0), st.sampled_from([1.0, -1.0])).map(lambda t: t[1] * 10.0 ** t[0])
    if name == "axis":
        return st.sampled_from(_AXES + ("", "abc", "z2"))
    if name == "amplitude":
        return st.one_of(st.tuples(mag, st.sampled_from(["in", "deg", "mm", "m", "kg", ""])).map(lambda t: f"{t[0]:.4g} {t[1]}".strip()),
                         st.sampled_from(["", "abc", "1,5 in"]))
    if name == "pose":
        return st.one_of(st.tuples(st.sampled_from(_AXES + ("w",)), mag, st.sampled_from(["in", "deg", "kg"])).map(
            lambda t: f"{t[0]}={t[1]:.4g} {t[2]}"), st.sampled_from(["", "z", "z=", "=1 in", "z=1 in,z=2 in"]))
    if name == "leg":
        return st.one_of(st.integers(-2, 8).map(str), st.sampled_from(["abc", "1.5", ""]))
    if name == "current":
        return st.one_of(st.floats(-3.0, 1.0).map(lambda e: f"{10.0 ** e:.3g} A"), st.sampled_from(["", "abc", "1 m"]))
    return _scenario_values(param)


PLATFORM_NAMES = ("hold", "step", "sine", "heave-sine", "chirp", "power-failure", "runaway", "jack-bottomed")


@pytest.fixture(scope="module")
def s500_platform():
    from hydroservo.platform.dynamics import PlatformModel
    from hydroservo.platform.geometry import load_platform

    p = load_platform(EXAMPLES / "cae-series500-platform.toml")
    return p, PlatformModel.from_platform(p)


@settings(max_examples=120, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(data=st.data())
def test_any_platform_scenario_parameters_give_finite_metrics_or_a_clear_error(s500_platform, data):
    """`hydroservo platform simulate --set ...`: every platform scenario's parameters, one or two
    at a time, on the Series 500 motion system (a short simulated time keeps each case cheap)."""
    from hydroservo.platform.scenarios import PLATFORM_SCENARIOS, simulate_platform

    platform, model = s500_platform
    name = data.draw(st.sampled_from(PLATFORM_NAMES))
    sc = PLATFORM_SCENARIOS[name]
    params = {}
    for p in data.draw(st.lists(st.sampled_from(sc.params), min_size=1, max_size=2, unique_by=lambda p: p.name)):
        params[p.name] = data.draw(_platform_values(p))
    with time_limit(90):
        try:
            r = simulate_platform(platform, name, params, duration=None if name == "jack-bottomed" else 0.3, model=model)
        except HydroservoError as exc:
            _clear_error(exc)
            return
    event(f"simulated {name}")
    _assert_finite({k: v for k, v in r.metrics.items() if v is not None}, f"{name}.metrics")
    assert np.all(np.isfinite(r.y[:r.n_valid]))
