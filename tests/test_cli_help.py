"""Help texts print the TOML section names they quote ("[acceptance]", "[[constraints]]") as written."""

from __future__ import annotations

import os
import subprocess
import sys

import pytest

CLI = [sys.executable, "-m", "hydroservo.cli.main"]


@pytest.mark.parametrize("args, quoted", [
    (["platform", "test", "--help"], ["[acceptance]"]),
    (["study", "optimize", "--help"], ["[objective]", "[[constraints]]", "[optimize]"]),
    (["platform", "cue", "--help"], ["[cueing]"]),
])
def test_bracketed_section_names_survive_in_help(args, quoted):
    r = subprocess.run(CLI + args, capture_output=True, text=True, timeout=120, env={**os.environ, "COLUMNS": "200"})
    assert r.returncode == 0, r.stderr
    for q in quoted:
        assert q in r.stdout
