"""Servovalve catalogue: seed 000 Table 5.1 presets, datasheet files, design-file use."""

import json
import tomllib

import pytest
from typer.testing import CliRunner

from hydroservo.cli.main import app
from hydroservo.design.loader import load_design, parse_design
from hydroservo.errors import DesignFileError, InputError
from hydroservo.design.valves import builtin_presets, fill_servovalve, get_valve, load_datasheet, valve_names

from conftest import EXAMPLES

GPM = 3.785411784e-3 / 60.0
PSI = 6894.757293168361
SERIES500 = EXAMPLES / "cae-series500.toml"


def _raw():
    with open(SERIES500, "rb") as f:
        return tomllib.load(f)


# seed 000 Table 5.1, as read from the OCR (see the notes in the data file)
TABLE_5_1 = {
    "Moog 79-074": dict(rated_flow=63 * GPM, rated_pressure_drop=1000 * PSI, rated_current=0.050, coil_resistance=320.0,
                        coil_inductance=20.0, hysteresis=0.03, threshold=0.01, port_area_ratio=0.49),
    "Pegasus 1282": dict(rated_flow=84 * GPM, rated_pressure_drop=1000 * PSI, rated_current=0.040, coil_resistance=285.0,
                         coil_inductance=20.0, threshold=0.005, port_area_ratio=0.49),
}


def test_presets_hold_the_table_5_1_values():
    assert valve_names() == ["Moog 79-074", "Pegasus 1282"]
    for name, expected in TABLE_5_1.items():
        si = get_valve(name).si_values()
        for k, v in expected.items():
            assert si[k] == pytest.approx(v, rel=1e-9), (name, k)
    # the matched port ratio is the jack's 2.04:1 area ratio inverted (§5.5)
    for p in builtin_presets():
        assert p.si_values()["port_area_ratio"] == pytest.approx(1 / p.datasheet["actuator_area_ratio"], abs=5e-4)


def test_every_value_has_a_source_and_unknowns_are_not_filled():
    for p in builtin_presets():
        assert p.source.startswith("seed 000")
        assert set(p.values) <= set(p.notes), p.name
        assert not set(p.values) & set(p.unknown)
        for k in ("natural_frequency", "damping_ratio", "spool_stroke", "lap", "null_leakage"):
            assert k in p.unknown and k not in p.values
    assert "hysteresis" in get_valve("Pegasus 1282").unknown  # Table 5.1 prints '*'
    assert get_valve("Pegasus 1282").datasheet["underlap_min"] == 0.001


def test_names_are_forgiving_and_unknown_names_get_did_you_mean():
    assert get_valve("moog 79074").name == "Moog 79-074"
    assert get_valve("PEGASUS-1282").name == "Pegasus 1282"
    assert get_valve("Pegasus 80 GPM").name == "Pegasus 1282"
    with pytest.raises(InputError, match="did you mean 'Moog 79-074'"):
        get_valve("Moog 79-07")


def test_design_preset_fills_missing_fields_and_explicit_values_win():
    raw = _raw()
    raw["servovalve"] = {"preset": "Moog 79-074", "rated_current": "45 mA", "natural_frequency": "60 Hz",
                         "lap": {"p_a": "0.001 in"}}
    sv = parse_design(raw).servovalve
    assert sv.preset == "Moog 79-074" and sv.model == "Moog 79-074"
    assert sv.rated_flow == pytest.approx(63 * GPM)
    assert sv.rated_pressure_drop == pytest.approx(1000 * PSI)
    assert sv.rated_current == pytest.approx(0.045)          # the file wins
    assert sv.natural_frequency == pytest.approx(60.0)       # not in the preset, from the file
    assert sv.hysteresis == pytest.approx(0.03) and sv.threshold == pytest.approx(0.01)
    assert sv.lap.p_a == pytest.approx(0.001 * 0.0254)
    assert sv.spool_stroke is None and sv.damping_ratio is None  # unknown stays unknown


def test_preset_reproduces_the_series500_valve():
    """The example file writes the Pegasus 1282 out by hand; the preset gives the same fields."""
    d = load_design(SERIES500)
    raw = _raw()
    keep = {k: v for k, v in raw["servovalve"].items() if k not in TABLE_5_1["Pegasus 1282"] and k != "model"}
    raw["servovalve"] = {"preset": "pegasus 1282", **keep}
    sv = parse_design(raw).servovalve
    for k in TABLE_5_1["Pegasus 1282"]:
        assert getattr(sv, k) == pytest.approx(getattr(d.servovalve, k), rel=1e-6), k


def test_unknown_preset_is_a_design_error_with_did_you_mean():
    raw = _raw()
    raw["servovalve"] = {"preset": "Pegasus 1283"}
    with pytest.raises(DesignFileError) as exc:
        parse_design(raw, "x.toml")
    assert exc.value.problems == [
        "servovalve.preset = Pegasus 1283 is not a known servovalve; did you mean 'Pegasus 1282'?; known valves: Moog 79-074, Pegasus 1282"]


def test_preset_still_needs_what_it_cannot_give():
    raw = _raw()
    raw["servovalve"] = {"preset": "Pegasus 1282", "hysteresis": "3 mA"}
    with pytest.raises(DesignFileError, match="servovalve.hysteresis"):
        parse_design(raw)


DATASHEET = """
[[valve]]
name = "Acme SV-10"
maker = "Acme"
source = "Acme datasheet SV-10 rev. B"
[valve.values]
rated_flow = "40 l/min"
rated_pressure_drop = "70 bar"
rated_current = "10 mA"
natural_frequency = "120 Hz"
damping_ratio = 0.7
[valve.notes]
rated_flow = "p. 2"
[valve.unknown]
hysteresis = "not on the datasheet"
"""


def test_datasheet_file_in_design(tmp_path):
    (tmp_path / "sv10.toml").write_text(DATASHEET)
    raw = _raw()
    raw["servovalve"] = {"datasheet": str(tmp_path / "sv10.toml"), "rated_current": "12 mA"}
    sv = parse_design(raw).servovalve
    assert sv.preset == "Acme SV-10"
    assert sv.rated_flow == pytest.approx(40e-3 / 60) and sv.rated_pressure_drop == pytest.approx(70e5)
    assert sv.rated_current == pytest.approx(0.012) and sv.natural_frequency == pytest.approx(120.0)
    # relative to the folder the caller names as the design file's
    raw["servovalve"] = {"datasheet": "sv10.toml"}
    sv2 = parse_design(raw, design_dir=str(tmp_path)).servovalve
    assert sv2.damping_ratio == pytest.approx(0.7)


@pytest.mark.parametrize("text, message", [
    (DATASHEET.replace('rated_current = "10 mA"', 'rated_curent = "10 mA"'), "did you mean 'rated_current'"),
    (DATASHEET.replace('"70 bar"', '"70 mm"'), "values.rated_pressure_drop"),
    (DATASHEET.replace('hysteresis = "not', 'rated_flow = "not'), "either known or unknown"),
    ("[valve]\nmaker = 'x'\n", "name"),
    ("x = 1\n", "not catalogue keys"),
    ("[[valve\n", "not valid TOML"),
])
def test_bad_datasheets_are_named(tmp_path, text, message):
    p = tmp_path / "v.toml"
    p.write_text(text)
    with pytest.raises(InputError) as exc:
        load_datasheet(p)
    assert message in str(exc.value)
    with pytest.raises(InputError) as exc2:
        fill_servovalve({"datasheet": str(p)})
    assert exc2.value.field == "datasheet" and message in str(exc2.value)


def test_datasheet_with_several_valves_needs_a_preset(tmp_path):
    two = DATASHEET + DATASHEET.replace("Acme SV-10", "Acme SV-20").replace('"40 l/min"', '"80 l/min"')
    (tmp_path / "two.toml").write_text(two)
    with pytest.raises(InputError, match="holds 2 valves"):
        fill_servovalve({"datasheet": str(tmp_path / "two.toml")})
    out = fill_servovalve({"datasheet": str(tmp_path / "two.toml"), "preset": "acme sv20"})
    assert out["rated_flow"] == "80 l/min"
    with pytest.raises(InputError, match="file not found"):
        fill_servovalve({"datasheet": str(tmp_path / "none.toml")})


def test_cli_list_and_show():
    r = CliRunner().invoke(app, ["valves", "list", "--units", "us"])
    assert r.exit_code == 0, r.output
    assert "Moog 79-074" in r.stdout and "Pegasus 1282" in r.stdout and "63.000 gpm" in r.stdout and "unknown" in r.stdout
    r = CliRunner().invoke(app, ["valves", "show", "moog 79-074", "--json"])
    assert r.exit_code == 0, r.output
    res = json.loads(r.stdout)
    assert res["name"] == "Moog 79-074"
    assert res["values"]["rated_flow"]["value"] == pytest.approx(63 * GPM) and res["values"]["rated_flow"]["unit"] == "m**3/s"
    assert "Table 5.1" in res["values"]["coil_resistance"]["source"]
    assert "natural_frequency" in res["unknown"]
    r = CliRunner().invoke(app, ["valves", "show", "Pegasus 1282"])
    assert r.exit_code == 0 and "[servovalve] values" in r.stdout and "hysteresis" in r.stdout
    r = CliRunner().invoke(app, ["valves", "show", "Pegassus"])
    assert r.exit_code == 2 and "did you mean 'Pegasus 1282'" in " ".join(r.stderr.split())


def test_cli_datasheet(tmp_path):
    (tmp_path / "sv10.toml").write_text(DATASHEET)
    r = CliRunner().invoke(app, ["valves", "show", "Acme SV-10", "--datasheet", str(tmp_path / "sv10.toml"), "--json"])
    assert r.exit_code == 0, r.output
    assert json.loads(r.stdout)["values"]["rated_pressure_drop"]["value"] == pytest.approx(70e5)
