"""Constrained design optimisation over a study file with scipy.optimize.

scipy's differential evolution (Storn & Price 1997; ``scipy.optimize.
differential_evolution``) searches the parameters' ``min``/``max`` box.  Each
generation is evaluated in parallel on the Dask cluster: the optimiser's
``workers`` map sends the whole population as study points (the same
``evaluate_point`` as ``study run``).  Constraints enter as a penalty: the
objective is scaled by its value on the base design and an infeasible point scores
worse than every feasible one (feasibility first, Deb 2000: an infeasible point
scores ``penalty`` plus its violation, a feasible one its scaled objective, about
-1 for maximisation).  Every evaluation can be
streamed to a Parquet results folder like a study run.
"""

from __future__ import annotations

import math

import numpy as np

from hydroservo.errors import InputError
from hydroservo.studies.evaluate import evaluate_point, payload
from hydroservo.studies.spec import Study, point_id
from hydroservo.studies.store import ResultWriter


class _Problem:
    def __init__(self, study: Study, client, writer: ResultWriter | None, penalty: float):
        self.study, self.client, self.writer, self.penalty = study, client, writer, penalty
        self.pl = payload(study)
        self.fields = [p.field for p in study.parameters]
        self.rows: list[dict] = []
        self.scale = 1.0
        # one future of this run only (hash=False): a data-derived key shared with another run on
        # the same client can be released under it (see hydroservo.studies.runner)
        self.pl_future = client.scatter([self.pl], broadcast=True, hash=False)[0] if client is not None else None

    def point(self, x) -> dict[str, float]:
        return {f: float(v) for f, v in zip(self.fields, x)}

    def score(self, row: dict) -> float:
        if row["status"] != "ok" or row.get(self.study.objective) is None:
            return 1e6 * self.penalty
        f = row[self.study.objective] / self.scale
        f = -f if self.study.sense == "maximize" else f
        viol = sum(c.violation(row.get(c.output)) for c in self.study.constraints)
        return float(f if viol == 0 else self.penalty + viol)

    def evaluate(self, xs) -> list[dict]:
        pts = [self.point(x) for x in xs]
        if self.client is None:
            rows = [evaluate_point(self.pl, p, point_id(p)) for p in pts]
        else:
            futs = [self.client.submit(evaluate_point, self.pl_future, p, point_id(p), pure=False) for p in pts]
            rows = self.client.gather(futs)
        self.rows.extend(rows)
        if self.writer is not None:
            self.writer.write(rows)
        return rows

    def __call__(self, x) -> float:  # serial evaluation (scipy may call it directly)
        return self.score(self.evaluate([x])[0])

    def map(self, func, xs):  # scipy's ``workers``: one generation, in parallel on the cluster
        return [self.score(r) for r in self.evaluate(list(xs))]


def optimize_study(study: Study, client=None, output: str | None = None, *, maxiter: int | None = None,
                   popsize: int | None = None, seed: int | None = None, penalty: float = 10.0) -> dict:
    """Optimise ``study.objective`` subject to ``study.constraints`` over the parameters' bounds."""
    from scipy.optimize import differential_evolution

    if study.objective is None:
        raise InputError("objective", "<missing>", "an [objective] table (maximize = \"name\") is required to optimise")
    for p in study.parameters:
        if p.low is None:
            raise InputError(f"parameters.{p.field}", "<no bounds>", "needs 'min' and 'max' (the optimisation bounds)")
    opt = study.optimize
    maxiter = int(opt.get("maxiter", 10) if maxiter is None else maxiter)
    popsize = int(opt.get("popsize", 6) if popsize is None else popsize)
    seed = int(opt.get("seed", study.seed) if seed is None else seed)
    writer = ResultWriter(output, study.metadata()) if output else None
    prob = _Problem(study, client, writer, penalty)
    base = prob.evaluate([[float(np.clip(_base_value(study, p), p.low, p.high)) for p in study.parameters]])[0]
    if base["status"] == "ok" and base.get(study.objective) and math.isfinite(base[study.objective]):
        prob.scale = abs(base[study.objective]) or 1.0
    res = differential_evolution(prob, [(p.low, p.high) for p in study.parameters], maxiter=maxiter, popsize=popsize,
                                 seed=seed, polish=False, updating="deferred", workers=prob.map, tol=1e-3)
    best_row = min((r for r in prob.rows), key=prob.score)
    feasible = best_row["status"] == "ok" and all(c.violation(best_row.get(c.output)) == 0 for c in study.constraints)
    return {"objective": study.objective, "sense": study.sense, "best": {f: best_row[f] for f in prob.fields},
            "best_outputs": {n: best_row.get(n) for n in study.outputs}, "feasible": feasible,
            "base_outputs": {n: base.get(n) for n in study.outputs}, "evaluations": len(prob.rows),
            "generations": int(res.nit), "message": str(res.message), "units": {**study.metadata()["inputs"], **study.output_units}}


def _base_value(study: Study, p) -> float:
    from hydroservo import units
    from hydroservo.studies.spec import _get_field

    v = _get_field(study.design_raw, p.field)
    if v is None:
        return 0.5 * (p.low + p.high)
    return units.parse(v, p.unit, p.field) if p.unit or isinstance(v, str) else float(v)
