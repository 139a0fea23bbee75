"""Compile the simulator's kernels into numba's on-disk cache ahead of use, in parallel.

numba compiles each kernel on its first use and caches it beside the sources (``cache=True``;
:mod:`hydroservo.simulation.cache_guard` keeps that cache consistent).  On a fresh installation
that is minutes of compilation on a small machine, and parallel processes that start cold --
the test suite's workers, a Dask study's workers -- each compile the same kernels at once.
``python -m hydroservo.precompile DESIGN PLATFORM VALVE`` compiles each kernel once,
in two stages of independent jobs run side by side: first the channel model's entry points
(compiled when its module is imported, and needed by everything after) beside the direct-drive
valve of seed 002; then the channel's solver kernels (Rosenbrock and BDF, its Jacobian for
linearisation) beside the six-jack platform's (its right-hand side, solver kernel and modal
analysis).  Each job runs a few milliseconds of simulated time; what it computes is discarded.
"""

from __future__ import annotations

import argparse
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from multiprocessing import get_context


def _channel(path: str) -> None:
    from hydroservo.design import load_design
    from hydroservo.linear.linearize import linearize
    from hydroservo.simulation.scenarios import simulate

    d = load_design(path)
    for method in ("rodas5p", "bdf"):
        simulate(d, "step", {"amplitude": "1 mm", "start": "0.005 s"}, duration=0.02, method=method)
    linearize(d)


def _platform(path: str) -> None:
    import numpy as np

    from hydroservo.platform import load_platform
    from hydroservo.platform.dynamics import PlatformModel, run_platform
    from hydroservo.platform.modes import linearised_modes, stiffness_modes

    m = PlatformModel.from_platform(load_platform(path))
    m.sine(np.zeros(6), np.array([0.0, 0.0, 0.001, 0.0, 0.0, 0.0]), 1.0)
    run_platform(m, m.equilibrium(), 0.02, np.linspace(0.0, 0.02, 5))
    for valves in ("open", "closed"):   # `platform modes`: the loops' and the hydraulic modes
        linearised_modes(PlatformModel.from_platform(load_platform(path)), valves=valves)
    stiffness_modes(PlatformModel.from_platform(load_platform(path)))


def _valve(path: str) -> None:
    from hydroservo.design import load_design
    from hydroservo.simulation import ddv

    ddv.simulate(ddv.DDVParameters.from_design(load_design(path)), t_end=0.002, dt_out=1e-4, steps=[(0.0005, 0.25)])


def _channel_model(_path: str) -> None:
    import hydroservo.simulation.channel_model  # noqa: F401  (its entry points compile on import)


JOBS = {"channel-model": _channel_model, "channel": _channel, "platform": _platform, "valve": _valve}
#: jobs of one stage run side by side; a stage starts when the one before it has finished
STAGES = (("channel-model", "valve"), ("channel", "platform"))


def _run(job: str, path: str) -> tuple[str, float | str]:
    """Seconds the job took, or why it failed (as text: it crosses the process boundary)."""
    t0 = time.perf_counter()
    try:
        JOBS[job](path)
    except Exception as exc:   # a job that cannot run leaves its kernels to compile on first use
        return job, f"not compiled ({type(exc).__name__}: {exc})"
    return job, time.perf_counter() - t0


def precompile(paths: dict[str, str], processes: int = 2) -> dict[str, float | str]:
    """Run the jobs named in ``paths`` ({job: file}: channel, platform, valve), stage by stage
    (:data:`STAGES`), on ``processes`` fresh processes; the seconds each took (or why it could
    not run)."""
    from hydroservo.simulation.cache_guard import ensure_consistent_cache

    ensure_consistent_cache()   # once, before the processes read and write the cache
    paths = {"channel-model": "", **paths} if "channel" in paths or "platform" in paths else dict(paths)
    took: dict[str, float | str] = {}
    with ProcessPoolExecutor(max_workers=processes, mp_context=get_context("spawn")) as pool:
        for stage in STAGES:
            futures = [pool.submit(_run, job, paths[job]) for job in stage if job in paths]
            took.update(f.result() for f in futures)
    return took


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m hydroservo.precompile", description=__doc__.split("\n")[0])
    ap.add_argument("design", help="an actuator design file (the channel kernels)")
    ap.add_argument("platform", nargs="?", help="a platform file (the platform kernels)")
    ap.add_argument("valve", nargs="?", help="a design file with a direct-drive valve (its kernel)")
    ap.add_argument("-j", "--processes", type=int, default=2)
    a = ap.parse_args(argv)
    paths = {k: v for k, v in (("channel", a.design), ("platform", a.platform), ("valve", a.valve)) if v}
    t0 = time.perf_counter()
    took = precompile(paths, a.processes)
    print("kernels compiled: " + ", ".join(f"{k} {v:.0f} s" if isinstance(v, float) else f"{k} {v}"
                                           for k, v in took.items())
          + f" ({time.perf_counter() - t0:.0f} s on {a.processes} processes)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
