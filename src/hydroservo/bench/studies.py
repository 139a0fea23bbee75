"""Study throughput benchmark: channel simulations per second, serial loop vs a Dask
LocalCluster with 1 and 2 worker processes (loopback TCP).

Each point is one closed-loop step simulation (``sim.step.*`` of the Series 500
design, bore varied) through the same ``evaluate_point`` that ``hydroservo study
run`` uses.  Cluster start-up is excluded; each cluster is warmed with a few
points first (numba cache load, imports), so the figure is the steady-state rate.
Used by ``hydroservo bench --case study-throughput`` and benchmarks/bench_studies.py.
"""

from __future__ import annotations

import os
import tempfile
import time
from pathlib import Path


def make_study(n: int, seed: int, tmp: Path):
    from hydroservo.bench import case_file
    from hydroservo.studies import load_study

    p = tmp / f"bench-{seed}.toml"
    p.write_text(f'[study]\ndesign = "{case_file("examples/cae-series500.toml").as_posix()}"\nmethod = "random"\n'
                 f'samples = {n}\nseed = {seed}\noutputs = ["sim.step.overshoot", "sim.step.rise_time_90"]\n'
                 '[simulation.step]\namplitude = "1 in"\n'
                 '[[parameters]]\nfield = "cylinder.bore"\nmin = "3.2 in"\nmax = "3.8 in"\n')
    return load_study(p)


def study_throughput(points: int = 200, workers=(1, 2)) -> dict:
    """Points per second: serial, and on LocalClusters of each worker count; plus the scaling."""
    from distributed import Client

    from hydroservo.studies import evaluate_point, local_cluster, point_id, run_study
    from hydroservo.studies.evaluate import payload

    res = {"name": "study-throughput", "points": points, "cpu_count": os.cpu_count()}
    with tempfile.TemporaryDirectory() as td:
        tmp = Path(td)
        s = make_study(points, 1, tmp)
        pl = payload(s)
        for p in make_study(5, 99, tmp).points():
            evaluate_point(pl, p, point_id(p))
        t0 = time.perf_counter()
        rows = [evaluate_point(pl, p, point_id(p)) for p in s.points()]
        res["serial_points_per_s"] = points / (time.perf_counter() - t0)
        if not all(r["status"] == "ok" for r in rows):
            raise RuntimeError("a benchmark point failed")
        for nw in workers:
            with local_cluster(nw) as cluster, Client(cluster) as client:
                # warm the workers (imports, numba cache) with plain tasks, then time the study
                client.run(lambda: __import__("hydroservo.simulation.scenarios"))
                summ = run_study(s, str(tmp / f"run{nw}.parquet"), client=client)
                if summ.ok != points:
                    raise RuntimeError(f"only {summ.ok} of {points} points finished")
                res[f"dask_{nw}_workers_points_per_s"] = summ.evaluated / summ.wall_time
        base = res.get("dask_1_workers_points_per_s")
        if base:
            res["scaling"] = {f"{nw}_workers": res[f"dask_{nw}_workers_points_per_s"] / base for nw in workers}
    return res
