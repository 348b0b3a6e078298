"""Spatial convergence of the fourth-order staggered layout (issue 23), and its cost.

R(1, t) and p(1, t) (max over the output times in [0, t_end]) of the relaxation and of
the forced run (c = 50, gamma = 2), layout ``staggered4`` at n = 50, 100, 200, 400
against n = 800 and against a Richardson extrapolation of 400 and 800 (order 4), and
the default layout (``staggered``) at n = 400 and 800 against the same reference.
n = 25 of the issue is refused by the grid (n must be even: x = L/2 a node), so the
grids start at 50.  IDA's rtol (default 1e-11, atol rtol / 100) is small enough that
the time error does not show: the script prints the difference of the n = 100 run at
rtol and at rtol * 100.

``--cost``: error against CPU time of both layouts, in one interleaved run.  Cases
(``--cases``): ``c50`` (c = 50, gamma = 2, t in [0, 2], relaxation) and ``c100``
(c = 100, gamma = 4, t in [0, 5], relaxation).  Reference: staggered4 at n = 1600,
rtol 1e-10 (atol 1e-12).  Runs: staggered4 at n = 100, 200, 400 and staggered at
n = 400, 800, 1600, each at rtol 1e-6 ... 1e-9 (atol rtol / 100); error = max over the
output times (every 0.01) of |R(1, t) - R_ref(1, t)| (and of p(1, t)); CPU =
``stats["cpu_s"]`` (process time of the integration), the median of ``--repeat``
runs, the repeats interleaved over all runs so that a change of load hits all
alike.  Prints the table and the ratios: staggered4 at n = 100 against staggered at
n = 400 and 800 at the same rtol, and the cheapest run of each layout meeting each
error level.

Run: ``python -m validation.staggered4 [--rtol 1e-11] [--t-end 2]``,
``python -m validation.staggered4 --cost [--cases c50 c100] [--repeat 3]``.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from artery_dae import RunSpec
from artery_dae.run import build_run

GRIDS = (50, 100, 200, 400)
FINEST = 800


def run(n: int, layout: str, scenario: str, rtol: float, t_end: float):
    t0 = time.perf_counter()
    sol = build_run(RunSpec(n=n, layout=layout, scenario=scenario, c=50.0, gamma=2.0,
                            t_end=t_end, dt_out=0.01, rtol=rtol, atol=rtol / 100)).solve()
    print(f"  {layout} n = {n}: {sol.stats['steps']} steps, "
          f"{time.perf_counter() - t0:.1f} s", flush=True)
    return np.asarray(sol.R_mid), np.asarray(sol.p_mid)


def study(scenario: str, rtol: float, t_end: float) -> None:
    print(f"[{scenario}] rtol {rtol:g}, t in [0, {t_end:g}]", flush=True)
    runs = {n: run(n, "staggered4", scenario, rtol, t_end) for n in (*GRIDS, FINEST)}
    coarse = run(100, "staggered4", scenario, rtol * 100, t_end)
    print(f"  time error at n = 100 (rtol x 100 against rtol): max |dR(1,t)| = "
          f"{np.abs(coarse[0] - runs[100][0]).max():.2e}, max |dp(1,t)| = "
          f"{np.abs(coarse[1] - runs[100][1]).max():.2e}")
    fine, finer = runs[GRIDS[-1]], runs[FINEST]
    rich = [(16.0 * b - a) / 15.0 for a, b in zip(fine, finer, strict=True)]
    for k, name in enumerate(("R(1,t)", "p(1,t)")):
        for label, ref in ((f"n = {FINEST}", finer[k]), ("Richardson 400/800", rich[k])):
            errs = np.array([np.abs(runs[n][k] - ref).max() for n in GRIDS])
            orders = np.log2(errs[:-1] / errs[1:])
            print(f"  {name} against {label}: errors " +
                  " ".join(f"n={n}: {e:.3e}" for n, e in zip(GRIDS, errs, strict=True)) +
                  "; orders " + " ".join(f"{o:.2f}" for o in orders))
    default = {n: run(n, "staggered", scenario, rtol, t_end) for n in (400, 800)}
    for k, name in enumerate(("R(1,t)", "p(1,t)")):
        e4 = np.abs(runs[100][k] - rich[k]).max()
        e2 = {n: np.abs(default[n][k] - rich[k]).max() for n in default}
        print(f"  {name} against Richardson 400/800 of staggered4: staggered4 n = 100 "
              f"{e4:.3e}; staggered n = 400 {e2[400]:.3e}, n = 800 {e2[800]:.3e}")


#: case -> (c, gamma, t_end)
COST_CASES = {"c50": (50.0, 2.0, 2.0), "c100": (100.0, 4.0, 5.0)}
COST_RUNS = [("staggered4", 100), ("staggered4", 200), ("staggered4", 400), ("staggered", 400),
             ("staggered", 800), ("staggered", 1600)]
COST_RTOLS = (1e-6, 1e-7, 1e-8, 1e-9)


def cost_run(case: str, layout: str, n: int, rtol: float, atol: float | None = None):
    """(R(1, t), p(1, t), CPU s, steps) of one run of a cost case."""
    c, gamma, t_end = COST_CASES[case]
    sol = build_run(RunSpec(n=n, layout=layout, c=c, gamma=gamma, t_end=t_end, dt_out=0.01,
                            rtol=rtol, atol=rtol / 100 if atol is None else atol)).solve()
    return np.asarray(sol.R_mid), np.asarray(sol.p_mid), sol.stats["cpu_s"], sol.stats["steps"]


def cost(case: str, repeat: int) -> None:
    print(f"[{case}] c, gamma, t_end = {COST_CASES[case]}; reference staggered4 n = 1600, "
          "rtol 1e-10", flush=True)
    R_ref, p_ref, cpu, _ = cost_run(case, "staggered4", 1600, 1e-10, 1e-12)
    print(f"  reference: {cpu:.1f} s CPU", flush=True)
    keys = [(lay, n, rtol) for lay, n in COST_RUNS for rtol in COST_RTOLS]
    cpu = {k: [] for k in keys}
    err = {}
    for _ in range(repeat):
        for k in keys:
            R, p, t, steps = cost_run(case, *k)
            cpu[k].append(t)
            err[k] = (np.abs(R - R_ref).max(), np.abs(p - p_ref).max(), steps)
    med = {k: float(np.median(v)) for k, v in cpu.items()}
    print(f"  {'layout':10s} {'n':>5s} {'rtol':>6s} {'err R(1,t)':>11s} {'err p(1,t)':>11s} "
          f"{'steps':>6s} {'CPU s':>7s}")
    for k in keys:
        eR, ep, steps = err[k]
        print(f"  {k[0]:10s} {k[1]:5d} {k[2]:6.0e} {eR:11.2e} {ep:11.2e} {steps:6d} "
              f"{med[k]:7.2f}")
    for rtol in COST_RTOLS:
        a = ("staggered4", 100, rtol)
        for n in (400, 800):
            b = ("staggered", n, rtol)
            print(f"  rtol {rtol:.0e}: staggered4 n = 100 / staggered n = {n}: error R "
                  f"{err[a][0] / err[b][0]:.2f}, p {err[a][1] / err[b][1]:.2f}, CPU "
                  f"{med[a] / med[b]:.2f}")
    for level in (1e-6, 3e-7, 1e-7, 3e-8, 1e-8, 3e-9):
        best = {}
        for k in keys:
            if err[k][0] <= level and (k[0] not in best or med[k] < med[best[k[0]]]):
                best[k[0]] = k
        if len(best) == 2:
            a, b = best["staggered4"], best["staggered"]
            print(f"  error R(1,t) <= {level:.0e}: cheapest staggered4 n = {a[1]} rtol "
                  f"{a[2]:.0e} ({med[a]:.2f} s), staggered n = {b[1]} rtol {b[2]:.0e} "
                  f"({med[b]:.2f} s): CPU ratio {med[a] / med[b]:.2f}")
        else:
            print(f"  error R(1,t) <= {level:.0e}: met by {sorted(best) or 'neither'} only")


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rtol", type=float, default=1e-11)
    ap.add_argument("--t-end", type=float, default=2.0)
    ap.add_argument("--scenarios", nargs="+", default=["relaxation", "forced"])
    ap.add_argument("--cost", action="store_true", help="error against CPU of both layouts")
    ap.add_argument("--cases", nargs="+", default=list(COST_CASES), choices=list(COST_CASES))
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args(argv)
    if args.cost:
        for case in args.cases:
            cost(case, args.repeat)
        return
    for scenario in args.scenarios:
        study(scenario, args.rtol, args.t_end)


if __name__ == "__main__":
    main()
