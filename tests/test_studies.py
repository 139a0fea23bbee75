"""Design studies: study-file validation, sampling, point evaluation, Dask runs
(loopback LocalCluster, a worker killed mid-run), resume, Parquet + DuckDB."""

from __future__ import annotations

import math
import os
import signal
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from hydroservo.analysis import analyse
from hydroservo.cli.main import app
from hydroservo.design import load_design
from hydroservo.errors import HydroservoError
from hydroservo.studies import evaluate_point, load_study, point_id, read_table, run_study
from hydroservo.studies.analysis import query, tornado_data
from hydroservo.studies.evaluate import payload

ROOT = Path(__file__).resolve().parents[1]
BASE = ROOT / "examples" / "cae-series500.toml"
IN = 0.0254


def _study(tmp_path: Path, body: str, name: str = "s.toml") -> Path:
    p = tmp_path / name
    p.write_text(f'[study]\ndesign = "{BASE.as_posix()}"\n' + body)
    return p


RANDOM = """method = "random"
samples = {n}
seed = 3
outputs = ["performance.max_velocity", "sim.step.overshoot"]

[simulation.step]
amplitude = "0.5 in"

[[parameters]]
field = "cylinder.bore"
min = "3.2 in"
max = "3.8 in"
"""


def test_validation_errors_name_field_value_expectation(tmp_path):
    cases = [
        ('outputs = ["performance.max_velocity"]\n[[parameters]]\nfield = "cylinder.bor"\nmin = "3 in"\nmax = "4 in"\ncount = 2\n',
         "did you mean 'bore'"),
        ('outputs = ["performance.max_velocity"]\n[[parameters]]\nfield = "cylinder.bore"\nmin = "3 psi"\nmax = "4 in"\ncount = 2\n',
         "parameters.cylinder.bore.min"),
        ('outputs = ["performance.max_velocty"]\n[[parameters]]\nfield = "cylinder.bore"\nvalues = ["3 in"]\n',
         "did you mean 'performance.max_velocity'"),
        ('outputs = ["sim.nope.x"]\n[[parameters]]\nfield = "cylinder.bore"\nvalues = ["3 in"]\n', "sim.<scenario>.<metric>"),
        ('method = "lhs"\noutputs = ["performance.max_velocity"]\n[[parameters]]\nfield = "cylinder.bore"\nmin = "3 in"\nmax = "4 in"\n',
         "study.samples"),
        ('outputs = ["performance.max_velocity"]\n[[parameters]]\nfield = "bearings.piston.clearance"\ndistribution = "normal"\n',
         "tolerance"),
    ]
    for i, (body, needle) in enumerate(cases):
        with pytest.raises(HydroservoError) as e:
            load_study(_study(tmp_path, body, f"s{i}.toml"))
        assert needle in str(e.value), (needle, str(e.value))
    r = CliRunner().invoke(app, ["study", "run", str(_study(tmp_path, cases[0][0], "cli.toml")), "-o", str(tmp_path / "o.parquet")])
    assert r.exit_code == 2 and "cylinder.bor" in r.output and "Traceback" not in r.output


def test_sampling_grid_lhs_and_three_sigma(tmp_path):
    g = load_study(_study(tmp_path, 'outputs = ["performance.max_velocity"]\n[[parameters]]\nfield = "cylinder.bore"\n'
                                    'min = "3 in"\nmax = "4 in"\ncount = 5\n[[parameters]]\nfield = "tie_rods.count"\nvalues = [4, 6]\n'))
    pts = g.points()
    assert len(pts) == 10 and {p["tie_rods.count"] for p in pts} == {4.0, 6.0}
    assert sorted({round(p["cylinder.bore"] / IN, 9) for p in pts}) == [3.0, 3.25, 3.5, 3.75, 4.0]
    n = 4000
    s = load_study(_study(tmp_path, f'method = "lhs"\nsamples = {n}\nseed = 1\noutputs = ["bearing.leakage"]\n'
                                    '[[parameters]]\nfield = "bearings.piston.clearance"\ndistribution = "normal"\n'
                                    'tolerance = "0.0003 in"\n[[parameters]]\nfield = "cylinder.bore"\nmin = "3 in"\nmax = "4 in"\n', "l.toml"))
    pts = s.points()
    c = np.array([p["bearings.piston.clearance"] for p in pts])
    # nominal from the base design (0.0017 in); tolerance = 3 sigma (seed 000 §3.3 convention)
    assert abs(c.mean() - 0.0017 * IN) < 1e-3 * 0.0017 * IN
    assert c.std() == pytest.approx(0.0001 * IN, rel=0.02)
    assert np.mean(np.abs(c - 0.0017 * IN) <= 0.0003 * IN) == pytest.approx(0.9973, abs=0.003)
    b = np.array([p["cylinder.bore"] for p in pts])  # Latin hypercube: exactly one sample per 1/n stratum
    strata = np.floor((b - 3 * IN) / IN * n).astype(int)
    assert sorted(strata) == list(range(n))
    assert len({point_id(p) for p in pts}) == n and point_id(pts[0]) == point_id(dict(pts[0]))


def test_point_matches_direct_analysis_and_failure_is_recorded(tmp_path):
    s = load_study(_study(tmp_path, 'outputs = ["performance.max_velocity", "column.safety_factor", "sim.step.overshoot"]\n'
                                    '[[parameters]]\nfield = "cylinder.rod_diameter"\nvalues = ["2.5 in", "3.6 in"]\n'))
    pl = payload(s)
    ok, bad = (evaluate_point(pl, p, point_id(p)) for p in s.points())
    direct = analyse(load_design(BASE))  # the base design has rod_diameter = 2.5 in
    assert ok["status"] == "ok" and ok["error"] is None
    assert ok["performance.max_velocity"] == pytest.approx(direct.value("performance.max_velocity"), rel=1e-12)
    assert ok["column.safety_factor"] == pytest.approx(direct.value("column.safety_factor"), rel=1e-12)
    assert bad["status"] == "error" and "rod_diameter" in bad["error"] and "bore" in bad["error"]
    assert bad["performance.max_velocity"] is None


@pytest.mark.slow
def test_dask_run_kill_worker_exactly_once_resume_and_query(tmp_path):
    from distributed import Client

    from hydroservo.studies import local_cluster

    n = 40
    s = load_study(_study(tmp_path, RANDOM.format(n=n)))
    out = tmp_path / "r.parquet"
    killed: list[int] = []

    with local_cluster(2) as cluster, Client(cluster) as client:
        assert all(a.startswith("tcp://127.0.0.1:") for a in client.scheduler_info()["workers"])
        pids = list(client.run(os.getpid).values())

        def progress(done, todo, _client):
            if done == 4 and not killed:
                os.kill(pids[0], signal.SIGKILL)
                killed.append(pids[0])

        summary = run_study(s, str(out), client=client, chunk_size=7, progress=progress)
    assert killed and summary.evaluated == n and summary.failed == 0
    t = read_table(out).to_pylist()
    ids = [r["point_id"] for r in t]
    assert len(ids) == n and set(ids) == {point_id(p) for p in s.points()}  # every point exactly once
    assert all(r["status"] == "ok" for r in t)
    # the cluster's numbers are the serial evaluation's numbers
    pl = payload(s)
    for r in t[:3]:
        serial = evaluate_point(pl, {"cylinder.bore": r["cylinder.bore"]}, r["point_id"])
        assert r["performance.max_velocity"] == serial["performance.max_velocity"]
        assert r["sim.step.overshoot"] == pytest.approx(serial["sim.step.overshoot"], abs=1e-9)
    # resume: nothing to do; then drop one part file and only its rows are re-run
    again = run_study(s, str(out), workers=1)
    assert again.skipped == n and again.evaluated == 0
    parts = sorted(out.glob("part-*.parquet"))
    assert len(parts) >= 2
    import pyarrow.parquet as pq

    lost = pq.read_table(parts[0]).num_rows
    parts[0].unlink()
    third = run_study(s, str(out), workers=1)
    assert third.skipped == n - lost and third.evaluated == lost
    cols, rows = query(out, 'SELECT count(*), count(DISTINCT point_id), max("cylinder.bore") FROM results')
    assert rows[0][0] == n and rows[0][1] == n and rows[0][2] <= 3.8 * IN
    # a 1/A-type trend: smaller bore -> higher flow-limited max velocity
    cols, rows = query(out, 'SELECT corr("cylinder.bore", "performance.max_velocity") FROM results')
    assert rows[0][0] < -0.9


def test_cli_run_json_query_plot(tmp_path):
    p = _study(tmp_path, 'outputs = ["performance.max_velocity"]\n[[parameters]]\nfield = "cylinder.bore"\n'
                         'values = ["3 in", "3.5 in"]\n[[parameters]]\nfield = "cylinder.rod_diameter"\nvalues = ["2.5 in", "3.2 in"]\n')
    out = tmp_path / "c.parquet"
    r = CliRunner().invoke(app, ["study", "run", str(p), "-o", str(out), "--workers", "1", "--json"])
    assert r.exit_code == 0, r.output
    import json

    data = json.loads(r.stdout[r.stdout.index("{"):])
    assert data["total"] == 4 and data["ok"] == 3 and data["failed"] == 1  # 3.2 in rod in a 3 in bore
    r = CliRunner().invoke(app, ["study", "query", str(out), "SELECT count(*) AS n FROM results WHERE status = 'ok'", "--json"])
    assert r.exit_code == 0 and json.loads(r.stdout)[0]["n"] == 3
    r = CliRunner().invoke(app, ["study", "plot", str(out), "-o", str(tmp_path / "plots")])
    assert r.exit_code == 0, r.output
    assert all((tmp_path / "plots" / f).stat().st_size > 1000 for f in ("histograms.png", "scatter-matrix.png", "tornado.png"))
    r = CliRunner().invoke(app, ["study", "query", str(out), "SELEC 1"])
    assert r.exit_code == 2 and "DuckDB" in r.output


def test_tornado_recovers_linear_sensitivities():
    rng = np.random.default_rng(0)
    x = {"a": rng.random(200), "b": rng.random(200)}
    y = 3.0 * x["a"] - 1.0 * x["b"]
    sw = tornado_data(x, y)
    span_a = np.percentile(x["a"], 95) - np.percentile(x["a"], 5)
    span_b = np.percentile(x["b"], 95) - np.percentile(x["b"], 5)
    assert sw["a"] == pytest.approx(3.0 * span_a, rel=1e-9) and sw["b"] == pytest.approx(-1.0 * span_b, rel=1e-9)
    assert math.isfinite(sw["a"])


def test_optimizer_finds_the_active_velocity_constraint(tmp_path):
    """Maximise the Ulrich natural frequency (rises with bore) subject to max velocity
    >= 24 in/s (falls with bore): the optimum sits on the constraint, found here
    independently by root-finding on the same point evaluation."""
    from scipy.optimize import brentq

    from hydroservo.studies.optimize import optimize_study

    s = load_study(_study(tmp_path, 'outputs = ["ulrich.natural_frequency", "performance.max_velocity"]\n'
                                    '[[parameters]]\nfield = "cylinder.bore"\nmin = "3 in"\nmax = "4.2 in"\n'
                                    '[objective]\nmaximize = "ulrich.natural_frequency"\n'
                                    '[[constraints]]\noutput = "performance.max_velocity"\nmin = "24 in/s"\n'
                                    '[optimize]\nmaxiter = 25\npopsize = 8\nseed = 4\n'))
    pl = payload(s)

    def vmax(b):
        p = {"cylinder.bore": b}
        return evaluate_point(pl, p, point_id(p))["performance.max_velocity"] - 24 * IN

    b_star = brentq(vmax, 3 * IN, 4.2 * IN, xtol=1e-9)
    res = optimize_study(s, None, str(tmp_path / "opt.parquet"))
    assert res["feasible"]
    assert res["best"]["cylinder.bore"] == pytest.approx(b_star, rel=5e-3)
    assert res["best"]["cylinder.bore"] <= b_star * (1 + 1e-9)
    assert read_table(tmp_path / "opt.parquet").num_rows == res["evaluations"]


def test_monte_carlo_percentiles_map_through_monotonic_leakage():
    """A monotonic output's percentiles are the output at the input's percentiles:
    the 5/95 % leakage of the clearance Monte Carlo equals the leakage at the
    nominal -/+ 1.645 sigma clearance (sigma = tolerance / 3)."""
    from scipy.stats import norm

    s = load_study(ROOT / "examples" / "studies" / "clearance-leakage-mc.toml")
    s.samples = 200
    s.parameters = s.parameters[:1]
    s.outputs = ["bearing.leakage"]
    pl = payload(s)
    leak = np.array([evaluate_point(pl, p, point_id(p))["bearing.leakage"] for p in s.points()])
    p0 = s.parameters[0]
    for q in (0.05, 0.95):
        c = p0.nominal + norm.ppf(q) * p0.tolerance / 3
        direct = evaluate_point(pl, {p0.field: c}, "x")["bearing.leakage"]
        assert np.quantile(leak, q) == pytest.approx(direct, rel=0.01)


def test_existing_scheduler_same_code_path(tmp_path):
    from hydroservo.studies import local_cluster

    body = RANDOM.format(n=6).replace('"sim.step.overshoot"', '"column.safety_factor"').replace('[simulation.step]\namplitude = "0.5 in"\n', '')
    s = load_study(_study(tmp_path, body))
    with local_cluster(1) as cluster:
        addr = cluster.scheduler_address
        assert addr.startswith("tcp://127.0.0.1:")
        r = CliRunner().invoke(app, ["study", "run", str(tmp_path / "s.toml"), "-o", str(tmp_path / "e.parquet"),
                                     "--scheduler", addr, "--json"])
    assert r.exit_code == 0, r.output
    rows = read_table(tmp_path / "e.parquet").to_pylist()
    assert sorted(x["point_id"] for x in rows) == sorted(point_id(p) for p in s.points())


def test_two_runs_on_one_client_keep_their_tasks(tmp_path):
    """Regression: a second run_study on the same client had its tasks cancelled
    ("lost dependencies") because both runs used the same data-derived keys for the
    scattered payload and the tasks; the first run's release then removed the second's."""
    from distributed import Client

    from hydroservo.studies import evaluate_many, local_cluster

    body = RANDOM.format(n=6).replace(', "sim.step.overshoot"', '').replace('[simulation.step]\namplitude = "0.5 in"\n', '')
    s = load_study(_study(tmp_path, body))
    other = load_study(_study(tmp_path, body.replace('"performance.max_velocity"', '"performance.max_velocity", "column.safety_factor"'), "o.toml"))
    assert {point_id(p) for p in s.points()} == {point_id(p) for p in other.points()}  # same points, other outputs
    with local_cluster(2) as cluster, Client(cluster) as client:
        summaries = [run_study(s, str(tmp_path / f"r{i}.parquet"), client=client) for i in range(3)]
        mixed = run_study(other, str(tmp_path / "o.parquet"), client=client)
        rows = evaluate_many(client, s, s.points())
        after = run_study(s, str(tmp_path / "r3.parquet"), client=client)
    for summ in summaries + [mixed, after]:
        assert (summ.evaluated, summ.ok, summ.failed) == (6, 6, 0), summ.errors
    first = {r["point_id"]: r for r in read_table(tmp_path / "r0.parquet").to_pylist()}
    for i in (1, 2, 3):
        again = {r["point_id"]: r for r in read_table(tmp_path / f"r{i}.parquet").to_pylist()}
        assert again.keys() == first.keys()
        assert all(again[k]["performance.max_velocity"] == first[k]["performance.max_velocity"] for k in first)
    # the run with other outputs got its own results, not the first run's cached tasks
    o = read_table(tmp_path / "o.parquet").to_pylist()
    assert all(r["column.safety_factor"] is not None and r["column.safety_factor"] > 1 for r in o)
    assert [r["point_id"] for r in rows] == [point_id(p) for p in s.points()] and all(r["status"] == "ok" for r in rows)


def test_dask_run_survives_losing_every_worker_at_once(tmp_path):
    """Both workers killed together take the scattered payload with them: the client scatters it
    again and resubmits the lost points (never writing an infrastructure failure as a result), so
    every point is evaluated exactly once and none is recorded as an error."""
    from distributed import Client

    from hydroservo.studies import local_cluster

    n = 40
    s = load_study(_study(tmp_path, RANDOM.format(n=n)))
    out = tmp_path / "r.parquet"
    killed: list[int] = []
    with local_cluster(2) as cluster, Client(cluster) as client:
        pids = list(client.run(os.getpid).values())

        def progress(done, todo, _client):
            if done == 4 and not killed:
                for pid in pids:
                    os.kill(pid, signal.SIGKILL)
                killed.extend(pids)

        summary = run_study(s, str(out), client=client, chunk_size=7, progress=progress)
    assert len(killed) == 2
    assert summary.evaluated == n and summary.failed == 0 and summary.lost == 0 and summary.resubmitted > 0
    t = read_table(out).to_pylist()
    assert sorted(r["point_id"] for r in t) == sorted(point_id(p) for p in s.points())  # exactly once
    assert all(r["status"] == "ok" for r in t)


def test_local_cluster_scratch_folder_is_its_own_and_removed():
    from pathlib import Path

    from hydroservo.studies import local_cluster

    with local_cluster(1) as cluster:
        scratch = Path(cluster._hydroservo_scratch.name)
        assert scratch.is_dir() and scratch.name.startswith("hydroservo-dask-")
    assert not scratch.exists()


@pytest.mark.parametrize("sql", ["COPY results TO '{tmp}/leak.csv'", "SELECT * FROM read_csv('/etc/passwd')",
                                 "SET enable_external_access = true", "ATTACH '{tmp}/x.db'"])
def test_study_query_reads_only_the_results(tmp_path, sql):
    from hydroservo.errors import InputError

    p = _study(tmp_path, 'outputs = ["performance.max_velocity"]\n[[parameters]]\nfield = "cylinder.bore"\nvalues = ["3 in", "3.5 in"]\n')
    out = tmp_path / "q.parquet"
    run_study(load_study(p), str(out), workers=1)
    assert query(out, "SELECT count(*) FROM results")[1][0][0] == 2
    with pytest.raises(InputError, match="DuckDB"):
        query(out, sql.format(tmp=tmp_path))
    assert not (tmp_path / "leak.csv").exists() and not (tmp_path / "x.db").exists()


def test_study_list_index_beyond_the_base_design_is_refused_at_load(tmp_path):
    from hydroservo.errors import InputError

    base = BASE.read_text(encoding="utf-8")
    (tmp_path / "base.toml").write_text(base, encoding="utf-8")
    spec = ('[study]\ndesign = "base.toml"\nmethod = "grid"\noutputs = ["performance.max_velocity"]\n'
            '[[parameters]]\nfield = "cushions.cap.segments.{i}.length"\nvalues = ["0.2 in", "0.3 in"]\n')
    (tmp_path / "bad.toml").write_text(spec.format(i=5), encoding="utf-8")
    with pytest.raises(InputError, match=r"index 5 is beyond the 3 entries of cushions.cap.segments"):
        load_study(tmp_path / "bad.toml")
    (tmp_path / "good.toml").write_text(spec.format(i=2), encoding="utf-8")
    assert len(load_study(tmp_path / "good.toml").points()) == 2
