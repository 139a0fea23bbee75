"""Benchmark cases of the coupled platform (``hydroservo bench --case platform-heave-sine``,
``--case platform-turbulence``), registered in hydroservo.bench.LAZY_CASES.

Both run the full nonlinear six-leg platform of examples/cae-series500-platform.toml at
rtol 1e-6 and report the fields of the single-channel cases (hydroservo.bench): real-time
factor, steps, rhs / Jacobian / factorisation counts, microseconds per step, the heave
error against a converged reference (rtol 1e-9, checked against rtol 1e-10), and the same
equations through scipy LSODA in the same run.
"""

from __future__ import annotations

import time

import numpy as np

from hydroservo.platform import dynamics_layout as D
from hydroservo.platform import dynamics_model as DM
from hydroservo.platform.dynamics import CONTROLLER, PlatformModel
from hydroservo.platform.geometry import load_platform
from hydroservo.simulation.solver import solve
from hydroservo.simulation.solver_types import continue_at_event

PLATFORM = "examples/cae-series500-platform.toml"
TARGETS = {"realtime_factor": (">=", 100.0)}


def _prepare(case: str, quick: bool):
    from hydroservo.bench import case_file

    pl = load_platform(case_file(PLATFORM))
    model = PlatformModel.from_platform(pl)
    if case == "platform-heave-sine":
        t_end = 2.0 if quick else 10.0
        model.sine(np.zeros(6), [0.0, 0.0, 0.0508, 0.0, 0.0, 0.0], 1.0, fade=1.0)  # 2 in at 1 Hz, faded in
    else:
        from hydroservo.cueing.platform_run import aircraft_motion, drive_command

        t_end = 2.0 if quick else 20.0
        motion = aircraft_motion("turbulence", duration=t_end, rate=200.0)
        _, dc = drive_command(pl, motion)
        model.table(dc.t, dc.pose, dc.rate, dc.accel)
    y0 = model.equilibrium()
    t_eval = np.linspace(0.0, t_end, int(round(t_end * 500)) + 1)
    return model, y0, t_end, t_eval


def _solve(model, y0, t_end, t_eval, rtol, method="rodas5p"):
    p = model.p.copy()
    p[D.PP_EVENTS_ON] = 1.0
    return solve(DM.rhs, DM.jac, 0.0, t_end, y0, p, t_eval=t_eval, rtol=rtol, atol=model.tolerances(rtol),
                 events=DM.events, n_events=D.EVENTS_PER_LEG * D.N_LEGS, handler=continue_at_event,
                 max_steps=10_000_000, arrow=(model.nhead, model.nh), controller=CONTROLLER,
                 dfdt=DM.dfdt if int(p[D.PP_CMD_KIND]) not in (D.PCMD_CONST, D.PCMD_STEP) else None,
                 autonomous=int(p[D.PP_CMD_KIND]) in (D.PCMD_CONST, D.PCMD_STEP), method=method)


def run_platform_case(case: str, quick: bool = False) -> dict:
    from hydroservo.bench import (
        bdf_metrics,
        best_of_interleaved,
        check_targets,
        lsoda_metrics,
        scipy_timed,
        solver_metrics,
    )
    from hydroservo.simulation.solver_reference import solve_scipy

    model, y0, t_end, t_eval = _prepare(case, quick)
    rtol = 1e-6
    repeats = 2 if quick else 3

    def timed(method):
        t0 = time.perf_counter()
        r = _solve(model, y0, t_end, t_eval, rtol, method)
        return r, time.perf_counter() - t0

    for method in ("rodas5p", "bdf"):  # load (or compile) each kernel before timing
        _solve(model, y0, min(t_end, 1e-3), np.array([0.0, min(t_end, 1e-3)]), rtol, method)
    runs = {"rodas5p": lambda: timed("rodas5p"), "bdf": lambda: timed("bdf")}
    if not quick:
        p = model.p.copy()
        p[D.PP_EVENTS_ON] = 0.0
        runs["lsoda"] = scipy_timed(lambda: solve_scipy(DM.rhs, 0.0, t_end, y0, p, t_eval=t_eval, method="LSODA",
                                                        rtol=rtol, atol=model.tolerances(rtol)))
    best = best_of_interleaved(runs, repeats)  # the solvers take turns (bench.ROUNDS)
    (res, wall), (res_b, wall_b) = best["rodas5p"], best["bdf"]
    out = {"platform": PLATFORM, "scenario": case, "rtol": rtol, "states": model.n_states,
           **solver_metrics(res, wall, t_end)}
    ref = _solve(model, y0, t_end, t_eval, 1e-9)
    ref2 = _solve(model, y0, t_end, t_eval, 1e-10)
    z = res.y[:, 2]
    out["max_error"] = float(np.max(np.abs(z - ref.y[:, 2])))
    out["reference_change"] = float(np.max(np.abs(ref.y[:, 2] - ref2.y[:, 2])))
    out["reference_converged"] = bool(out["reference_change"] < 0.1 * max(out["max_error"], 1e-12))
    lsoda_wall = None
    if not quick:
        ls = best["lsoda"][0]
        out |= lsoda_metrics(ls, wall, t_end)
        out["lsoda_max_error"] = float(np.max(np.abs(ls.y[:, 2] - ref.y[:, 2])))
        lsoda_wall = ls.wall_time
    out |= bdf_metrics(res_b, wall_b, t_end, float(np.max(np.abs(res_b.y[:, 2] - ref.y[:, 2]))), lsoda_wall)
    return check_targets(out, TARGETS)


def heave_sine_case(quick: bool = False) -> dict:
    """Full nonlinear coupled platform, 2 in heave at 1 Hz (faded in) for 10 s, rtol 1e-6."""
    return run_platform_case("platform-heave-sine", quick)


def turbulence_case(quick: bool = False) -> dict:
    """The platform driven by 20 s of the turbulence manoeuvre through the wash-out and the
    command chain (host frames, D/A, elliptic filter), rtol 1e-6."""
    return run_platform_case("platform-turbulence", quick)
