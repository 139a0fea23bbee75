"""Design files: every example loads; bad input gives the documented error, never a crash."""

import copy
import math
import subprocess
import sys
import tomllib

import pytest
from pydantic import BaseModel
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from hydroservo.design import parse_design
from hydroservo.design.schema import Design
from hydroservo.errors import DesignFileError

from conftest import EXAMPLES, actuator_examples


def _examples():
    return actuator_examples()


@pytest.mark.parametrize("path", _examples(), ids=lambda p: p.name)
def test_examples_load(path):
    with open(path, "rb") as f:
        d = parse_design(tomllib.load(f), str(path))
    assert isinstance(d, Design) and d.load_mass > 0


def _problems(raw):
    with pytest.raises(DesignFileError) as e:
        parse_design(raw, "bad.toml")
    return e.value.problems


def test_rod_larger_than_bore(industrial_raw):
    industrial_raw["cylinder"].update(bore="3.5 in", rod_diameter="3.6 in", outside_diameter="4.5 in")
    assert _problems(industrial_raw) == ["cylinder.rod_diameter = 3.6 in must be smaller than cylinder.bore = 3.5 in (88.9 mm)"]


def test_bore_in_psi(industrial_raw):
    industrial_raw["cylinder"]["bore"] = "3 psi"
    (p,) = _problems(industrial_raw)
    assert p.startswith("cylinder.bore = 3 psi") and "expected [length]" in p


def test_unknown_key_suggests(industrial_raw):
    industrial_raw["servovalve"]["rated_flw"] = "60 gpm"
    (p,) = _problems(industrial_raw)
    assert "servovalve.rated_flw is not a known field" in p and "did you mean 'rated_flow'" in p


def test_all_problems_reported_at_once(industrial_raw):
    industrial_raw["cylinder"]["bore"] = "3 psi"
    industrial_raw["supply"]["pressure"] = "10 m"
    del industrial_raw["load"]["mass"]
    probs = _problems(industrial_raw)
    assert any(p.startswith("cylinder.bore") for p in probs)
    assert any(p.startswith("supply.pressure") for p in probs)
    assert any("load.mass" in p for p in probs)


def test_negative_and_zero_rejected(industrial_raw):
    industrial_raw["cylinder"]["stroke"] = "-500 mm"
    (p,) = _problems(industrial_raw)
    assert p == "cylinder.stroke = -500 mm must be greater than zero"


# --- property tests: random corruption never crashes -------------------------

_VALUES = st.one_of(
    st.none(),
    st.booleans(),
    st.integers(-10**6, 10**6),
    st.floats(allow_nan=True, allow_infinity=True),
    st.text(max_size=12),
    st.sampled_from(["3.5 in", "210 bar", "-1 m", "0 Pa", "1e400 m", "nan psi", "inf in", "3 kg", "1/0 m", "60 gpm", "degC", "%"]),
    st.lists(st.sampled_from(["1 m", "x", 3, "40 degC"]), max_size=3),
    st.dictionaries(st.sampled_from(["a", "bore", "name"]), st.sampled_from(["1 m", 2]), max_size=2),
)


def _leaf_paths(node, prefix=()):
    if isinstance(node, dict):
        for k, v in node.items():
            yield prefix + (k,)
            yield from _leaf_paths(v, prefix + (k,))


def _set(raw, path, value, delete=False):
    cur = raw
    for k in path[:-1]:
        cur = cur[k]
    if delete:
        cur.pop(path[-1], None)
    else:
        cur[path[-1]] = value


def _all_finite(model) -> bool:
    for name in type(model).model_fields:
        v = getattr(model, name)
        if isinstance(v, float) and not math.isfinite(v):
            return False
        if isinstance(v, BaseModel) and not _all_finite(v):
            return False
        if isinstance(v, dict):
            if not all(_all_finite(x) for x in v.values() if isinstance(x, BaseModel)):
                return False
    return True


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(data=st.data())
def test_random_corruption_gives_design_error(industrial_raw, data):
    raw = copy.deepcopy(industrial_raw)
    paths = list(_leaf_paths(raw))
    for _ in range(data.draw(st.integers(1, 3))):
        path = data.draw(st.sampled_from(paths))
        try:
            if data.draw(st.booleans()):
                _set(raw, path, data.draw(_VALUES))
            else:
                _set(raw, path, None, delete=True)
        except (KeyError, TypeError, AttributeError):
            pass  # parent already replaced by a non-table
    raw = {k: v for k, v in raw.items() if v is not None}
    try:
        d = parse_design(_strip_none(raw), "fuzz.toml")
    except DesignFileError as e:
        assert e.problems and all(isinstance(p, str) and p for p in e.problems)
        return
    assert _all_finite(d)


def _strip_none(node):
    if isinstance(node, dict):
        return {k: _strip_none(v) for k, v in node.items() if v is not None}
    if isinstance(node, list):
        return [_strip_none(v) for v in node if v is not None]
    return node


@settings(max_examples=50, deadline=None)
@given(st.text(max_size=200))
def test_garbage_toml_never_crashes(tmp_path_factory, text):
    from hydroservo.design import load_design

    p = tmp_path_factory.mktemp("g") / "d.toml"
    p.write_text(text, encoding="utf-8")
    with pytest.raises(DesignFileError):
        load_design(p)


def test_cli_bad_design_exit_2_no_traceback(tmp_path, industrial_raw):
    bad = (EXAMPLES / "industrial-100-70.toml").read_text().replace('bore = "100 mm"', 'bore = "100 psi"')
    f = tmp_path / "bad.toml"
    f.write_text(bad)
    r = subprocess.run([sys.executable, "-m", "hydroservo.cli.main", "calc", str(f)], capture_output=True, text=True)
    assert r.returncode == 2
    assert "cylinder.bore = 100 psi" in r.stderr
    assert "Traceback" not in r.stderr + r.stdout


def test_field_reference_is_current():
    from hydroservo.design.docs import update_doc

    from conftest import ROOT

    text = (ROOT / "docs" / "design-file.md").read_text(encoding="utf-8")
    assert update_doc(text) == text, "docs/design-file.md is stale: run hydroservo.design.docs.write_doc()"


@pytest.mark.parametrize("old, new, field", [
    ('relief_pressure = "2000 psi"', 'relief_pressure = "1000 psi"', "supply.relief_pressure"),
    ('return_pressure = "100 psi"', 'return_pressure = "1500 psi"', "supply.return_pressure"),
])
@pytest.mark.parametrize("command", [["calc"], ["simulate", "--scenario", "step"], ["linearize"]])
def test_supply_pressures_checked_by_every_command(tmp_path, old, new, field, command):
    """A relief setting below the supply would become the structural design pressure (the hoop
    stress halved, every requirement passing); a return at or above supply leaves no valve drop.
    One validation path: every command refuses both, naming the field, with exit 2."""
    import subprocess
    import sys

    from conftest import S500_PATH

    p = tmp_path / "bad.toml"
    p.write_text(S500_PATH.read_text(encoding="utf-8").replace(old, new), encoding="utf-8")
    argv = [sys.executable, "-m", "hydroservo.cli.main", command[0], str(p), *command[1:]]
    r = subprocess.run(argv, capture_output=True, text=True)
    assert r.returncode == 2
    assert field in r.stderr and "Traceback" not in r.stderr


@pytest.mark.parametrize("kind", ["deep", "binary", "folder", "bom"])
@pytest.mark.parametrize("command", ["calc", "validate", "platform kinematics", "study run"])
def test_unreadable_input_files_are_clean_errors(tmp_path, kind, command):
    """Every loader reads through one helper (design.toml_file.read_toml): a file nested beyond
    the TOML parser's recursion, a binary file, a folder: exit 2 naming the file, no traceback;
    a UTF-8 byte-order mark is accepted."""
    from conftest import S500_PATH

    p = tmp_path / "input.toml"
    if kind == "deep":
        p.write_text("a = " + "[" * 5000 + "]" * 5000, encoding="utf-8")
    elif kind == "binary":
        p.write_bytes(bytes(range(128, 256)) * 3)
    elif kind == "folder":
        p.mkdir()
    else:
        p.write_bytes(b"\xef\xbb\xbf" + S500_PATH.read_bytes())
    argv = [sys.executable, "-m", "hydroservo.cli.main", *command.split(), str(p)]
    if command == "study run":
        argv += ["-o", str(tmp_path / "out.parquet")]
    r = subprocess.run(argv, capture_output=True, text=True, timeout=120)
    assert "Traceback" not in r.stderr
    if kind == "bom" and command == "calc":
        assert r.returncode == 0
    elif kind != "bom":
        assert r.returncode == 2 and str(p) in r.stderr.replace("\n", "")


@pytest.mark.parametrize("kind", ["binary", "folder"])
def test_study_with_an_unreadable_design_is_a_clean_error(tmp_path, kind):
    d = tmp_path / "base.toml"
    if kind == "binary":
        d.write_bytes(bytes(range(128, 256)))
    else:
        d.mkdir()
    s = tmp_path / "study.toml"
    s.write_text('[study]\ndesign = "base.toml"\n[[parameters]]\nfield = "cylinder.bore"\nvalues = ["3 in"]\n'
                 'outputs = ["rod.critical_load"]\n', encoding="utf-8")
    r = subprocess.run([sys.executable, "-m", "hydroservo.cli.main", "study", "run", str(s), "-o", str(tmp_path / "o.parquet")],
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 2 and "Traceback" not in r.stderr
    assert "base.toml" in r.stderr.replace("\n", "")  # the console wraps long paths
    assert not (tmp_path / "o.parquet").exists()


@pytest.mark.parametrize("old, new, field", [
    ("poisson_ratio = 0.25           # §2.2.1: Poisson ratio 0.25", "poisson_ratio = 0.6", "materials.body.poisson_ratio"),
    ("air_fraction = 0.0 ", "air_fraction = 1.5 ", "fluid.air_fraction"),
])
@pytest.mark.parametrize("command", [["calc"], ["simulate", "--scenario", "step"], ["linearize"]])
def test_physical_ranges_checked_by_every_command(tmp_path, old, new, field, command):
    """One validation path: a Poisson ratio at or above 0.5 or an air fraction of 1 or more is
    refused by the schema, so simulate and linearize refuse it as calc does (they had run on it)."""
    from conftest import S500_PATH

    p = tmp_path / "bad.toml"
    text = S500_PATH.read_text(encoding="utf-8")
    assert old in text
    p.write_text(text.replace(old, new), encoding="utf-8")
    r = subprocess.run([sys.executable, "-m", "hydroservo.cli.main", command[0], str(p), *command[1:]],
                       capture_output=True, text=True)
    assert r.returncode == 2 and field in r.stderr and "Traceback" not in r.stderr


def test_fluid_properties_outside_any_hydraulic_liquid_are_refused_in_units(industrial_raw):
    """A bulk modulus of 1e-20 psi (a unit slip) used to give a platform mode table of empty and
    zero frequencies; it is refused, the bound stated in both unit systems."""
    industrial_raw["fluid"]["bulk_modulus"] = "1e-20 psi"
    industrial_raw["fluid"]["density"] = "870 g/m^3"
    probs = _problems(industrial_raw)
    assert "fluid.bulk_modulus = 1e-20 psi must be at least 1,450.4 psi [10.000 MPa]" in probs
    assert any(p.startswith("fluid.density = 870 g/m^3 must be at least") for p in probs)


def test_former_field_name_air_content_still_reads_as_air_fraction():
    """Files written before the field took the name the kernels use (air_fraction) keep working."""
    import tomllib

    from conftest import S500_PATH
    from hydroservo.design import parse_design

    raw = tomllib.loads(S500_PATH.read_text())
    raw["fluid"].pop("air_fraction")
    raw["fluid"]["air_content"] = 0.004
    assert parse_design(raw).fluid.air_fraction == pytest.approx(0.004)
