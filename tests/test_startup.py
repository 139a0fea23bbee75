"""hydroservo._startup: the start-up shortcuts change no result, and
HYDROSERVO_PLAIN_STARTUP=1 leaves the libraries as they ship."""

import json
import os
import subprocess
import sys
import textwrap

from hydroservo import _startup
from conftest import S500_PATH

ARGV = ["simulate", str(S500_PATH), "--scenario", "step", "--duration", "0.2 s", "--json"]


def _run(plain: bool) -> tuple[dict, list[str]]:
    code = textwrap.dedent(f"""
        import atexit, sys

        def report():
            from numba.core import caching
            patched = getattr(caching.Cache.load_overload, "_hydroservo", False)
            print("STATE", sorted(m for m in ("dask", "numba.np.npyimpl") if m in sys.modules), patched)

        atexit.register(report)
        from hydroservo.cli.main import main
        main({ARGV!r})
    """)
    env = dict(os.environ)
    env.pop(_startup.PLAIN_ENV, None)
    if plain:
        env[_startup.PLAIN_ENV] = "1"
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env)
    assert r.returncode == 0, r.stderr[-2000:]
    out, state = r.stdout.rsplit("STATE", 1)
    return json.loads(out), state.split()


def test_plain_startup_gives_the_same_result_with_the_libraries_untouched():
    subprocess.run([sys.executable, "-m", "hydroservo.cli.main", *ARGV], capture_output=True, check=True)  # fill the cache
    fast, fast_state = _run(plain=False)
    plain, plain_state = _run(plain=True)
    for r in (fast, plain):
        r["metrics"].pop("wall_time")
    assert fast["metrics"] == plain["metrics"]
    assert fast_state[-1] == "True" and plain_state[-1] == "False"
    # pint probed for dask, numba refreshed its CPU target before loading the cached kernels
    assert "'dask'," in " ".join(plain_state) and "'numba.np.npyimpl']" in " ".join(plain_state)
    assert "[]" in fast_state


def test_the_numba_shortcut_is_tied_to_the_version_it_was_written_for():
    assert _startup._version_ok("0.68.1", ("0.68",)) and not _startup._version_ok("0.69.0", ("0.68",))
    assert not _startup._version_ok("0.6", ("0.68",)) and _startup._version_ok("0.68", ("0.68",))
