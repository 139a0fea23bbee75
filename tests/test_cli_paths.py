"""Output paths are checked while the command line is parsed, before any work: a bad
``--out`` / ``--plot`` / output folder is a usage error (exit status 2, no traceback)."""

from __future__ import annotations

import subprocess
import sys

import pytest
from typer.testing import CliRunner

from conftest import EXAMPLES, S500_PATH
from hydroservo.cli.main import app
from hydroservo.cli.paths import TABLE_SUFFIXES, check_output_dir, check_output_file, writing
from hydroservo.errors import HydroservoError, InputError


def _invoke(*args):
    return CliRunner().invoke(app, [str(a) for a in args])


def _text(s: str) -> str:
    """The message without rich's error box and line wrapping."""
    for ch in "│╭╮╰╯─":
        s = s.replace(ch, " ")
    return " ".join(s.split())


def test_simulate_rejects_unwritable_outputs_before_simulating(tmp_path):
    folder = tmp_path / "res.parquet"
    folder.mkdir()
    cases = {
        ("--out", folder): "is a folder",
        ("--out", tmp_path / "missing" / "res.csv"): "does not exist",
        ("--out", tmp_path / "res.txt"): "must end in one of .parquet, .csv",
        ("--plot", tmp_path / "fig.parquet"): "must end in one of",
    }
    for (opt, path), why in cases.items():
        r = _invoke("simulate", S500_PATH, "--scenario", "step", opt, path, "--json")
        assert r.exit_code == 2, (opt, path, r.output)
        assert why in _text(r.output) and opt in r.output, r.output
        assert not r.stdout.lstrip().startswith("{")  # nothing was simulated


def test_folder_outputs_reject_a_file(tmp_path):
    f = tmp_path / "taken"
    f.write_text("x")
    r = _invoke("report", S500_PATH, "-o", f)
    assert r.exit_code == 2 and "is a file; give a folder" in _text(r.output), r.output
    r = _invoke("platform", "test", EXAMPLES / "cae-series500-platform.toml", "--out", f)
    assert r.exit_code == 2 and "is a file" in _text(r.output), r.output


def test_checks_accept_what_can_be_written(tmp_path):
    check_output_file(tmp_path / "a.csv", TABLE_SUFFIXES)
    check_output_file(tmp_path / "a.PARQUET", TABLE_SUFFIXES)  # suffix case does not matter
    check_output_dir(tmp_path / "new" / "deeper")  # created later, parents included
    check_output_dir(tmp_path)
    with pytest.raises(InputError, match="is a folder"):
        check_output_file(tmp_path, (".csv",))


def test_write_error_is_reported_not_raised():
    with pytest.raises(HydroservoError, match=r"--out 'x.csv': could not be written \(No space left on device\)"):
        with writing("--out", "x.csv"):
            raise OSError(28, "No space left on device")


def test_bad_output_path_from_the_shell_has_no_traceback(tmp_path):
    r = subprocess.run([sys.executable, "-m", "hydroservo.cli.main", "simulate", str(S500_PATH), "--out", str(tmp_path)],
                       capture_output=True, text=True)
    assert r.returncode == 2
    assert "Traceback" not in r.stderr and "is a folder" in _text(r.stderr)
