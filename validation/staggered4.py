"""Spatial convergence of the fourth-order staggered layout (issue 23), and its cost.

R(1, t) and p(1, t) (max over the output times in [0, t_end]) of the relaxation and of
the forced run (c = 50, gamma = 2), layout ``staggered4`` at n = 50, 100, 200, 400
against n = 800 and against a Richardson extrapolation of 400 and 800 (order 4), and
the default layout (``staggered``) at n = 400 and 800 against the same reference.
n = 25 of the issue is refused by the grid (n must be even: x = L/2 a node), so the
grids start at 50.  IDA's rtol (default 1e-11, atol rtol / 100) is small enough that
the time error does not show: the script prints the difference of the n = 100 run at
rtol and at rtol * 100.

Run: ``python -m validation.staggered4 [--rtol 1e-11] [--t-end 2]``.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from artery_dae import RunSpec

GRIDS = (50, 100, 200, 400)
FINEST = 800


def run(n: int, layout: str, scenario: str, rtol: float, t_end: float):
    t0 = time.perf_counter()
    sol = RunSpec(n=n, layout=layout, scenario=scenario, c=50.0, gamma=2.0, t_end=t_end,
                  dt_out=0.01, rtol=rtol, atol=rtol / 100).build().solve()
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


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rtol", type=float, default=1e-11)
    ap.add_argument("--t-end", type=float, default=2.0)
    ap.add_argument("--scenarios", nargs="+", default=["relaxation", "forced"])
    args = ap.parse_args(argv)
    for scenario in args.scenarios:
        study(scenario, args.rtol, args.t_end)


if __name__ == "__main__":
    main()
