"""The files the package reads at run time are package data: the benchmark cases' designs and
platform file resolve through importlib.resources, from a checkout as from a copy of the package
with no repository around it, and no module finds files through the repository's layout."""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
from importlib import resources
from pathlib import Path

import pytest

from hydroservo import bench
from hydroservo.bench import platform as bench_platform

ROOT = Path(__file__).resolve().parents[1]
PKG = ROOT / "src" / "hydroservo"


def _bench_files() -> list[str]:
    """Every file a benchmark case reads, relative to the package's data folder."""
    files = {c.design for c in bench.CASES if isinstance(c, bench.BenchCase)}
    return sorted(files | {bench_platform.PLATFORM, "examples/cae-series500.toml"})


@pytest.mark.parametrize("rel", _bench_files())
def test_bench_case_files_are_package_data(rel):
    shipped = resources.files("hydroservo").joinpath("data", *rel.split("/"))
    assert shipped.is_file()
    p = bench.case_file(rel)
    assert p.resolve() == Path(str(shipped)).resolve()
    assert PKG.resolve() in p.resolve().parents  # inside the package, not the checkout around it


@pytest.mark.parametrize("rel", _bench_files())
def test_the_checkout_shows_the_same_case_files(rel):
    # examples/ and benchmarks/designs/ are what a reader of the repository opens: the same files
    seen = ROOT / rel
    assert seen.is_file()
    assert seen.read_bytes() == bench.case_file(rel).read_bytes()


def test_bench_case_files_load():
    from hydroservo.design import load_design
    from hydroservo.platform.geometry import load_platform

    for case in bench.CASES:
        if isinstance(case, bench.BenchCase):
            assert load_design(bench.case_file(case.design)).title
    pl = load_platform(bench.case_file(bench_platform.PLATFORM))
    assert len(pl.actuators) == 6


def test_a_missing_case_file_is_named():
    with pytest.raises(FileNotFoundError, match="examples/no-such-design.toml"):
        bench.case_file("examples/no-such-design.toml")


def reaches_above_the_package(path: Path, text: str) -> list[str]:
    """The ``parents[n]`` and ``.parent.parent...`` of a module's source that name a folder above
    the package (the repository's layout, absent from an installed package)."""
    out = []
    for m in re.finditer(r"parents\[(\d+)\]|((?:\.parent){2,})\b", text):
        level = path.parents[int(m.group(1)) if m.group(1) else m.group(2).count(".parent") - 1]
        if level != PKG and PKG not in level.parents:
            out.append(f"{path.relative_to(PKG)}: {m.group(0)}")
    return out


def test_the_check_finds_a_reach_above_the_package():
    module = PKG / "bench" / "__init__.py"
    assert reaches_above_the_package(module, "ROOT = Path(__file__).resolve().parents[3]") != []
    assert reaches_above_the_package(module, "Path(__file__).parent.parent.parent") != []
    assert reaches_above_the_package(module, "Path(__file__).resolve().parents[1] / 'data'") == []
    assert reaches_above_the_package(module, "Path(__file__).parent.parent / 'data'") == []


def test_no_module_finds_files_through_the_repository_layout():
    wrong = [hit for p in PKG.rglob("*.py") for hit in reaches_above_the_package(p, p.read_text(encoding="utf-8"))]
    assert wrong == []


def test_the_build_ships_the_case_files():
    # pyproject's package-data globs (setuptools) take every file the cases read
    import tomllib

    globs = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))["tool"]["setuptools"]["package-data"]
    shipped = {p.relative_to(PKG).as_posix() for g in globs["hydroservo"] for p in PKG.glob(g)}
    assert {f"data/{rel}" for rel in _bench_files()} <= shipped


def test_the_case_files_load_from_a_copy_of_the_package_outside_the_checkout(tmp_path):
    """An installed package: src/hydroservo alone, elsewhere.  The cases' designs and platform
    file load from its data through importlib.resources and `hydroservo bench --help` runs."""
    shutil.copytree(PKG, tmp_path / "hydroservo", ignore=shutil.ignore_patterns("__pycache__"))
    script = (
        "import pathlib, sys\n"
        "from importlib import resources\n"
        "import hydroservo\n"
        "from hydroservo.design import load_design\n"
        "from hydroservo.platform.geometry import load_platform\n"
        f"assert pathlib.Path(hydroservo.__file__).parent == pathlib.Path({str(tmp_path / 'hydroservo')!r})\n"
        "data = pathlib.Path(str(resources.files('hydroservo') / 'data'))\n"
        "for rel in sys.argv[1:]:\n"
        "    (load_platform if rel.endswith('-platform.toml') else load_design)(data / rel)\n"
        "from typer.testing import CliRunner\n"
        "from hydroservo.cli.main import app\n"
        "r = CliRunner().invoke(app, ['bench', '--help'])\n"
        "assert r.exit_code == 0, r.output\n"
        "assert '--case' in r.output\n"
        "print('ok')\n"
    )
    env = {**os.environ, "PYTHONPATH": str(tmp_path), "NUMBA_CACHE_DIR": str(tmp_path / "numba-cache")}
    r = subprocess.run([sys.executable, "-c", script, *_bench_files()], cwd=tmp_path, env=env, capture_output=True,
                       text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    assert r.stdout.strip().endswith("ok")
