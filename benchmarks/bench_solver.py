"""Benchmark of the compiled Rosenbrock solver against scipy on the same jitted rhs.

    .venv/bin/python benchmarks/bench_solver.py            # all problems
    .venv/bin/python benchmarks/bench_solver.py --quick    # skip the n = 60 problem

For each problem it prints the compiled solver's steps, wall time per step and
error against a scipy Radau reference (rtol 1e-10), and the wall time of scipy
LSODA on the same right-hand side at the same rtol/atol; "speedup" is LSODA
wall time / compiled wall time.  Times are the best of several runs after a
warm-up call, so numba compilation / cache loading is not included.
"""

from __future__ import annotations

import argparse
import math
import time

import numpy as np

from hydroservo.simulation import column_groups, rhs_function, solve, solve_scipy

# --- problems ------------------------------------------------------------------


@rhs_function(allocation_free=True)
def vdp(t, y, p, d):
    d[0] = y[1]
    d[1] = p[0] * (1.0 - y[0] * y[0]) * y[1] - y[0]


# 6-state linear servo-actuator: piston position/velocity, chamber pressures,
# 2nd-order servovalve spool; proportional position loop, step commands.
# p = [A, m, b, k_load, beta, VA, VB, Kq, Kc, wv, zv, Kp, x_ref1, t_on, t_off]
HYD_P = np.array(
    [
        2.0e-3,  # A piston area [m^2]
        200.0,  # m moving mass [kg]
        2.0e3,  # b viscous friction [N s/m]
        1.0e5,  # k_load load spring [N/m]
        1.4e9,  # beta bulk modulus [Pa]
        4.0e-4,  # VA [m^3]
        4.0e-4,  # VB [m^3]
        1.0,  # Kq flow gain [m^3/s per m of spool]
        2.0e-12,  # Kc flow-pressure coefficient [m^3/(s Pa)]
        2.0 * math.pi * 150.0,  # wv valve natural frequency [rad/s]
        0.7,  # zv valve damping
        0.02,  # Kp spool command per position error [m/m]
        0.05,  # x_ref step [m]
        0.01,  # t_on
        0.5,  # t_off
    ]
)


@rhs_function(allocation_free=True)
def hydraulic6(t, y, p, d):
    A, m, b, k, beta, VA, VB, Kq, Kc, wv, zv, Kp, xr, t_on, t_off = (
        p[0], p[1], p[2], p[3], p[4], p[5], p[6], p[7], p[8], p[9], p[10], p[11], p[12], p[13], p[14]
    )
    x, v, pa, pb, xs, vs = y[0], y[1], y[2], y[3], y[4], y[5]
    x_ref = xr if (t >= t_on and t < t_off) else 0.0
    xs_cmd = Kp * (x_ref - x)
    d[0] = v
    d[1] = (A * (pa - pb) - b * v - k * x) / m
    d[2] = beta / VA * (Kq * xs - Kc * pa - A * v)
    d[3] = beta / VB * (-Kq * xs - Kc * pb + A * v)
    d[4] = vs
    d[5] = wv * wv * (xs_cmd - xs) - 2.0 * zv * wv * vs


@rhs_function(allocation_free=True)
def hydraulic60(t, y, p, d):
    # ten 6-state channels sharing a payload-like coupling through their positions
    nc = y.size // 6
    A, m, b, k, beta, VA, VB, Kq, Kc, wv, zv, Kp, xr, t_on, t_off = (
        p[0], p[1], p[2], p[3], p[4], p[5], p[6], p[7], p[8], p[9], p[10], p[11], p[12], p[13], p[14]
    )
    mean_x = 0.0
    for c in range(nc):
        mean_x += y[6 * c]
    mean_x /= nc
    for c in range(nc):
        o = 6 * c
        x, v, pa, pb, xs, vs = y[o], y[o + 1], y[o + 2], y[o + 3], y[o + 4], y[o + 5]
        x_ref = xr * (1.0 + 0.1 * c) if (t >= t_on and t < t_off) else 0.0
        xs_cmd = Kp * (x_ref - x)
        d[o] = v
        d[o + 1] = (A * (pa - pb) - b * v - k * x - 5e4 * (x - mean_x)) / m
        d[o + 2] = beta / VA * (Kq * xs - Kc * pa - A * v)
        d[o + 3] = beta / VB * (-Kq * xs - Kc * pb + A * v)
        d[o + 4] = vs
        d[o + 5] = wv * wv * (xs_cmd - xs) - 2.0 * zv * wv * vs


def problems(quick: bool):
    yield dict(
        name="Van der Pol mu=1000",
        rhs=vdp,
        t1=2000.0,
        y0=np.array([2.0, 0.0]),
        p=np.array([1000.0]),
        rtol=1e-6,
        atol=np.array([1e-8, 1e-8]),
        tstops=None,
        autonomous=True,
    )
    y0h = np.array([0.0, 0.0, 5e6, 5e6, 0.0, 0.0])
    atol_h = np.array([1e-9, 1e-8, 1.0, 1.0, 1e-11, 1e-8])
    yield dict(
        name="hydraulic 6-state",
        rhs=hydraulic6,
        t1=1.0,
        y0=y0h,
        p=HYD_P,
        rtol=1e-6,
        atol=atol_h,
        tstops=np.array([HYD_P[13], HYD_P[14]]),
        autonomous=False,
    )
    if not quick:
        yield dict(
            name="hydraulic 60-state",
            rhs=hydraulic60,
            t1=1.0,
            y0=np.tile(y0h, 10),
            p=HYD_P,
            rtol=1e-6,
            atol=np.tile(atol_h, 10),
            tstops=np.array([HYD_P[13], HYD_P[14]]),
            autonomous=False,
            sparsity=hydraulic60_sparsity(10),
        )


def hydraulic60_sparsity(nc):
    blk = np.array(
        [
            [0, 1, 0, 0, 0, 0],
            [1, 1, 1, 1, 0, 0],
            [0, 1, 1, 0, 1, 0],
            [0, 1, 0, 1, 1, 0],
            [0, 0, 0, 0, 0, 1],
            [1, 0, 0, 0, 1, 1],
        ],
        bool,
    )
    S = np.kron(np.eye(nc, dtype=bool), blk)
    for c in range(nc):
        S[6 * c + 1, 0::6] = True  # coupling through the mean position
    return S


def best_of(fn, repeat):
    best, out = math.inf, None
    for _ in range(repeat):
        t = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t)
    return best, out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="skip the 60-state problem")
    ap.add_argument("--methods", default="rodas5p,rodas4,bdf")
    args = ap.parse_args()

    t = time.perf_counter()
    from hydroservo.simulation import solver_kernel  # noqa: F401  (loads the cached kernel)

    print(f"kernel load (from numba cache unless first run): {time.perf_counter() - t:.2f} s")
    header = f"{'problem':22s} {'solver':10s} {'steps':>7s} {'rej':>5s} {'f-evals':>8s} {'wall [ms]':>10s} {'us/step':>8s} {'max err':>9s} {'speedup':>8s}"
    for pr in problems(args.quick):
        n = pr["y0"].size
        te = np.linspace(0.0, pr["t1"], 201)
        ref = solve_scipy(pr["rhs"], 0.0, pr["t1"], pr["y0"], pr["p"], te, method="Radau", rtol=1e-10,
                          atol=pr["atol"] * 1e-3, tstops=pr["tstops"])
        scale = np.maximum(np.max(np.abs(ref.y), axis=0), pr["atol"])
        lsoda = solve_scipy(pr["rhs"], 0.0, pr["t1"], pr["y0"], pr["p"], te, method="LSODA", rtol=pr["rtol"],
                            atol=pr["atol"], tstops=pr["tstops"])
        err_ls = np.max(np.abs(lsoda.y - ref.y) / scale)
        print(f"\n{pr['name']} (n = {n}, rtol = {pr['rtol']:g}, atol per state, t1 = {pr['t1']:g} s)")
        print(header)
        variants = [(m, None) for m in args.methods.split(",")]
        if pr.get("sparsity") is not None:
            variants.append((variants[0][0], column_groups(pr["sparsity"])))
        for method, groups in variants:
            run = lambda: solve(pr["rhs"], None, 0.0, pr["t1"], pr["y0"], pr["p"], te, rtol=pr["rtol"],  # noqa: E731
                                atol=pr["atol"], tstops=pr["tstops"], autonomous=pr["autonomous"], method=method,
                                jac_sparsity=groups)
            run()  # warm-up (loads / compiles)
            wall, r = best_of(run, 5)
            assert r.status == 0, r.message
            err = np.max(np.abs(r.y - ref.y) / scale)
            label = method if groups is None else f"{method}+sp{r.n_jac_groups}"
            print(f"{'':22s} {label:10s} {r.n_steps:7d} {r.n_rejected:5d} {r.n_rhs:8d} {wall * 1e3:10.3f} "
                  f"{wall / r.n_steps * 1e6:8.2f} {err:9.1e} {lsoda.wall_time / wall:7.1f}x")
        print(f"{'':22s} {'LSODA':10s} {lsoda.n_steps:7d} {'':>5s} {lsoda.nfev:8d} {lsoda.wall_time * 1e3:10.1f} "
              f"{lsoda.wall_time / max(lsoda.n_steps, 1) * 1e6:8.1f} {err_ls:9.1e} {'1x':>8s}")
        # LSODA at a tighter tolerance, for a comparison at (roughly) equal accuracy
        tight = solve_scipy(pr["rhs"], 0.0, pr["t1"], pr["y0"], pr["p"], te, method="LSODA", rtol=pr["rtol"] * 1e-2,
                            atol=pr["atol"] * 1e-2, tstops=pr["tstops"])
        err_t = np.max(np.abs(tight.y - ref.y) / scale)
        print(f"{'':22s} {'LSODA/100':10s} {tight.n_steps:7d} {'':>5s} {tight.nfev:8d} {tight.wall_time * 1e3:10.1f} "
              f"{tight.wall_time / max(tight.n_steps, 1) * 1e6:8.1f} {err_t:9.1e}")
        print(f"{'':22s} {'Radau ref':10s} {ref.n_steps:7d} {'':>5s} {ref.nfev:8d} {ref.wall_time * 1e3:10.1f}")
    print("\nmax err: max over output times and states of |y - y_ref| / max|y_ref| (Radau, rtol 1e-10)")
    print("speedup: LSODA wall time at the same rtol/atol / compiled wall time; +spN: sparse FD Jacobian, N groups")
    print("LSODA/100: LSODA at rtol/100, atol/100 (closer to the compiled solver's accuracy)")


if __name__ == "__main__":
    main()
