"""The dynamic benchmark cases of `hydroservo bench` in --quick mode.

No timing assertions: speed targets are benchmarks, checked by `hydroservo bench`
itself.  These tests check that the cases run, that the reported counters are
consistent with each other and with the solver, that the accuracy is within
the case's tolerance band against a converged reference, and that the batch
variants differ and all succeed.
"""

from __future__ import annotations

import itertools
import json
import math

import numpy as np
import pytest
from typer.testing import CliRunner

from hydroservo import bench
from hydroservo.cli.main import app

DYNAMIC = ("industrial-chirp", "series500-chirp", "series500-cushion")
FIELDS = ("realtime_factor", "wall_time", "steps", "rejected", "rhs_evaluations", "jacobian_evaluations",
          "lu_factorisations", "us_per_step", "max_error", "reference_change", "lsoda_wall_time", "lsoda_steps",
          "lsoda_rhs_evaluations", "speedup_vs_lsoda")


@pytest.fixture(scope="module")
def quick_results():
    return {c.name: bench.run_case(c, repeats=1, quick=True) for c in bench.CASES if c.name in DYNAMIC}


@pytest.mark.parametrize("name", DYNAMIC)
def test_dynamic_case_reports_finite_counters(quick_results, name):
    r = quick_results[name]
    for f in FIELDS:
        assert f in r, f
        assert math.isfinite(r[f]) and r[f] >= 0, (f, r[f])
    # one Jacobian per accepted step (reused after a rejection); one W inversion per attempt,
    # plus one per located event (the shortened re-integration)
    assert r["jacobian_evaluations"] == r["steps"]
    assert r["steps"] + r["rejected"] <= r["lu_factorisations"] <= r["steps"] + r["rejected"] + r["events"]
    # Rodas5P: 7 stage rhs calls per attempt plus one at each accepted point, at least
    assert r["rhs_evaluations"] >= 7 * (r["steps"] + r["rejected"]) + r["steps"]
    assert r["us_per_step"] == pytest.approx(r["wall_time"] / r["steps"] * 1e6)
    assert r["realtime_factor"] == pytest.approx(r["simulated_time"] / r["wall_time"])
    assert r["speedup_vs_lsoda"] == pytest.approx(r["lsoda_wall_time"] / r["wall_time"])
    assert r["lsoda_success"]
    # accuracy: the reference converged (tightening it changes it far less than the error)
    assert r["reference_converged"]
    assert r["reference_change"] < 0.1 * max(r["max_error"], 1e-12)
    # and the position error is within the tolerance band: a few hundred times atol = rtol * stroke
    stroke = 0.5 if name.startswith("industrial") else 52 * 0.0254
    assert r["max_error"] < 300 * r["rtol"] * stroke
    assert set(r["targets_met"]) <= set(r["targets"])


@pytest.mark.parametrize("name", DYNAMIC)
def test_dynamic_case_reports_the_bdf_alongside(quick_results, name):
    """The same case by the compiled BDF: its own counters (Jacobians reused over several
    steps, fewer rhs calls per step than a Rodas5P step), its error against the same
    converged reference within the case's tolerance band, its ratio to the same LSODA run."""
    r = quick_results[name]
    assert r["bdf_steps"] > 0 and r["bdf_jacobian_evaluations"] < r["bdf_steps"]
    assert r["bdf_lu_factorisations"] < r["bdf_steps"] + r["bdf_rejected"] + 1
    assert r["bdf_rhs_evaluations"] < 5 * (r["bdf_steps"] + r["bdf_rejected"])
    assert r["bdf_speedup_vs_lsoda"] == pytest.approx(r["lsoda_wall_time"] / r["bdf_wall_time"])
    stroke = 0.5 if name.startswith("industrial") else 52 * 0.0254
    assert r["bdf_max_error"] < 300 * r["rtol"] * stroke
    assert set(r["bdf_targets_met"]) <= set(r["targets"])


def test_chirp_case_is_the_specified_reference(quick_results):
    """industrial-chirp follows 0.15 m + 0.05 m sin(2 pi (0.5 + 0.5 t) t) (quick: the first second)."""
    case = next(c for c in bench.CASES if c.name == "industrial-chirp")
    st = bench._prepare(case, quick=True)
    from hydroservo.simulation import layout as L
    from hydroservo.simulation.channel_model import command

    t = np.linspace(0.0, st.t_end, 57)
    cmd = np.array([command(ti, st.model.p)[0] for ti in t])
    np.testing.assert_allclose(cmd, 0.15 + 0.05 * np.sin(2 * np.pi * (0.5 + 0.5 * t) * t), atol=1e-12)
    assert st.model.get("cmd_type") == L.CMD_CHIRP


def test_series500_chirp_has_acceleration_feedforward():
    case = next(c for c in bench.CASES if c.name == "series500-chirp")
    st = bench._prepare(case, quick=True)
    ch = st.model
    assert ch.get("kacc") == pytest.approx(2 * ch.get("valve_zeta") / ch.get("valve_wn"))
    assert ch.get("kacc") > 0
    assert ch.get("cmd_amplitude") == pytest.approx(0.1 * ch.get("stroke"))


def test_batch_variants_differ_and_succeed():
    r = bench.run_batch(6, quick=True)
    assert r["variants"] == 6 and r["succeeded"] == 6
    assert r["distinct_final_positions"] == 6  # the parameters really vary
    assert r["steps_min"] > 0
    for f in ("simulations_per_second", "end_to_end_per_second", "realtime_factor"):
        assert math.isfinite(r[f]) and r[f] > 0
    assert r["end_to_end_per_second"] <= r["simulations_per_second"]


def _external_case(quick):
    return {"realtime_factor": 1.0, "quick": quick}


def test_external_case_hook(monkeypatch):
    """A case provided by another module: a callable, or a lazily imported 'module:function'."""
    monkeypatch.setattr(bench, "CASES", list(bench.CASES))
    bench.register_case(bench.ExternalCase("ext-callable", lambda quick: {"steps": 3, "quick": quick}))
    monkeypatch.setitem(bench.LAZY_CASES, "ext-lazy", f"{__name__}:_external_case")
    assert "ext-callable" in bench.case_names() and "ext-lazy" in bench.case_names()
    res = bench.run_all(quick=True, names=["ext-callable", "ext-lazy"])
    assert res["cases"][0] == {"name": "ext-callable", "steps": 3, "quick": True}
    assert res["cases"][1] == {"name": "ext-lazy", "realtime_factor": 1.0, "quick": True}


def test_cli_bench_json_quick_batch():
    runner = CliRunner()
    res = runner.invoke(app, ["bench", "--quick", "--case", "batch", "--batch-size", "3", "--json"])
    assert res.exit_code == 0, res.output
    data = json.loads(res.stdout[res.stdout.index("{"):])
    (b,) = data["cases"]
    assert b["name"] == "batch" and b["variants"] == 3 and b["succeeded"] == 3


def test_cli_bench_rejects_unknown_case():
    res = CliRunner().invoke(app, ["bench", "--case", "no-such-case"])
    assert res.exit_code == 2


def test_best_of_samples_short_and_long_runs_by_the_same_rule():
    """The compiled solver and LSODA are timed by one rule: a short call is repeated until
    SHORT_RUN_BUDGET_S of calls (at most MAX_REPEATS), a long one at least `repeats` times
    unless that passes LONG_RUN_BUDGET_S; the fastest call is returned (fake wall times)."""
    class Fake:
        success = True

        def __init__(self, wall):
            self.wall_time = wall

    def sampler(walls):
        calls = []

        def once():
            w = walls[len(calls) % len(walls)]
            calls.append(w)
            return Fake(w), w

        return once, calls

    once, calls = sampler([2e-3, 1e-3, 3e-3])  # 2 ms on average: ~125 calls fill 0.25 s
    res, wall = bench.best_of(once, 5)
    assert wall == 1e-3 and res.wall_time == 1e-3
    assert sum(calls) >= bench.SHORT_RUN_BUDGET_S and sum(calls[:-1]) < bench.SHORT_RUN_BUDGET_S
    once, calls = sampler([1e-6])
    bench.best_of(once, 5)
    assert len(calls) == bench.MAX_REPEATS
    once, calls = sampler([1.2, 1.0])  # long calls: stop once the long budget is spent
    assert bench.best_of(once, 5)[1] == 1.0 and len(calls) == 3
    once, calls = sampler([0.5])
    assert bench.best_of(once, 3)[1] == 0.5 and len(calls) == 3
    # a ScipyResult-like object (wall time inside) through the same rule
    seq = iter([Fake(0.3), Fake(0.2), Fake(0.4)])
    assert bench.best_of(bench.scipy_timed(lambda: next(seq)), 3)[0].wall_time == 0.2


def test_solvers_compared_are_sampled_in_turns():
    """Solvers compared with each other take turns in rounds, so a slow phase of the machine
    falls on all of them: a fast solver's calls are spread over the rounds, not bunched."""
    order = []

    class R:
        success = True

    def solver(name, wall):
        def once():
            order.append(name)
            return R(), wall
        return once

    best = bench.best_of_interleaved({"fast": solver("fast", 1e-3), "slow": solver("slow", 0.02)}, 5)
    assert best["fast"][1] == 1e-3 and best["slow"][1] == 0.02
    assert order.count("fast") == bench.MAX_REPEATS  # 0.2 s of 1 ms calls: capped by the count
    assert order.count("slow") == 13  # 0.26 s: the first total past SHORT_RUN_BUDGET_S
    # in turns: a batch of each solver per round, not all of one then all of the other
    batches = [k for k, _ in itertools.groupby(order)]
    assert batches[:4] == ["fast", "slow", "fast", "slow"]
    assert batches.count("fast") >= 4 and batches.count("slow") >= 4  # the fast one stops at its cap
