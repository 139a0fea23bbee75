"""Benchmark of `hydroservo report` on the Series 500 example.

    .venv/bin/python benchmarks/bench_report.py             # first run (cold) and warm runs
    .venv/bin/python benchmarks/bench_report.py --warm-only # skip the cold run
    .venv/bin/python benchmarks/bench_report.py --json

Each run is the whole command line, ``hydroservo report DESIGN -o DIR``, in a
fresh Python process, timed from the outside (interpreter start, imports,
analysis, simulations, figures, files).  "first run" points NUMBA_CACHE_DIR at
an empty directory, so every compiled function of the simulator is compiled
again, as on a fresh checkout; the warm runs reuse that cache.  Targets (from
the report's speed targets): first run under 60 s, warm under 20 s.  Then one in-process
build reports the time of each step.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
DESIGN = ROOT / "examples" / "cae-series500.toml"
TARGETS = {"first_run_s": 60.0, "warm_s": 20.0}


def run_cli(outdir: Path, env: dict) -> float:
    t0 = time.perf_counter()
    r = subprocess.run([sys.executable, "-m", "hydroservo.cli.main", "report", str(DESIGN), "-o", str(outdir)],
                       env=env, capture_output=True, text=True)
    dt = time.perf_counter() - t0
    if r.returncode != 0:
        raise SystemExit(f"report failed ({r.returncode}):\n{r.stderr}")
    return dt


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--warm-only", action="store_true", help="skip the cold (empty numba cache) run")
    ap.add_argument("--repeats", type=int, default=3, help="warm runs (best is reported)")
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args()
    res: dict = {"design": str(DESIGN.relative_to(ROOT)), "targets": TARGETS}
    with tempfile.TemporaryDirectory(prefix="hydroservo-bench-report-") as tmp:
        tmp = Path(tmp)
        env = dict(os.environ)
        if not args.warm_only:
            env["NUMBA_CACHE_DIR"] = str(tmp / "numba-cache")
            res["first_run_s"] = run_cli(tmp / "cold", env)
        warm = [run_cli(tmp / f"warm{i}", env) for i in range(max(1, args.repeats))]
        res["warm_s"] = min(warm)
        res["warm_runs_s"] = warm
        # in-process: time of each step (imports and compiled code already loaded by now)
        sys.path.insert(0, str(ROOT / "src"))
        from hydroservo.report import build_report

        t0 = time.perf_counter()
        rep = build_report(DESIGN, tmp / "inproc", "both")
        res["in_process_s"] = time.perf_counter() - t0
        res["steps_s"] = rep.timings
        res["figures"] = len(rep.figures)
        res["index_bytes"] = rep.index.stat().st_size
    res["targets_met"] = {k: res[k] < v for k, v in TARGETS.items() if k in res}
    if args.json:
        print(json.dumps(res, indent=2))
        return
    print(f"hydroservo report {res['design']}: {res['figures']} figures, index.html {res['index_bytes'] / 1e6:.2f} MB")
    for k, target in TARGETS.items():
        if k in res:
            print(f"  {k:<12} {res[k]:7.2f} s   target < {target:.0f} s: {'ok' if res[k] < target else 'MISSED'}")
    print(f"  warm runs    {', '.join(f'{t:.2f}' for t in res['warm_runs_s'])} s")
    print(f"  in process   {res['in_process_s']:7.2f} s; by step: "
          + ", ".join(f"{k} {v:.2f}" for k, v in res["steps_s"].items()))


if __name__ == "__main__":
    main()
