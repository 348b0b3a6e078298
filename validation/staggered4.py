"""Spatial convergence of the fourth-order staggered layout (issue 23), and its cost.

R(1, t) and p(1, t) (max over the output times, every 0.01, in [0, t_end]) of three
cases on c = 50, gamma = 2 (``--cases``): the relaxation, the forced run (right end,
eps 1, St 1) and a prescribed inflow Q = 0.5 with a Windkessel outflow (R1 0.5, R2 4,
C 0.2, p_out 10; from the steady flow of Q). Layout ``staggered4`` at n = 24, 50, 100,
200, 400 (n = 25 of the issue is refused: n must be even, x = L/2 a node) against
n = 1600 and against the Richardson extrapolation (16 R_1600 - R_800) / 15 (order 4);
observed orders log(e_n / e_m) / log(m / n) between neighbouring grids. ``--stretch``
runs the whole study on each grid map given (``Staggered4Layout.stretch``: 0.8 the
layout's graded grid, 0 the uniform one), so that both are in one run. IDA's rtol
(default 1e-10, atol rtol / 100) is small enough that the time error does not show:
the script prints the difference of the n = 100 and n = 400 runs at rtol and at
rtol * 10 and rtol * 100 (about the time error of the looser run; ``--time-check``:
that check alone; ``--after T ...``: also the errors over t >= T, with the time of each
maximum, for each T). Then the default layout
(``staggered``) at n = 400 and 800 against the same reference, and staggered4 at
n = 100 beside it.

``--cost``: error against CPU time of both layouts, in one interleaved run.  Cases
(``--cases`` with ``--cost``): ``c50`` (c = 50, gamma = 2, t in [0, 2], relaxation) and ``c100``
(c = 100, gamma = 4, t in [0, 5], relaxation).  Reference: staggered4 at n = 1600,
rtol 1e-10 (atol 1e-12).  Runs: staggered4 at n = 100, 200, 400 and staggered at
n = 400, 800, 1600, each at rtol 1e-6 ... 1e-9 (atol rtol / 100); error = max over the
output times (every 0.01) of |R(1, t) - R_ref(1, t)| (and of p(1, t)); CPU =
``stats["cpu_s"]`` (process time of the integration), the median of ``--repeat``
runs, the repeats interleaved over all runs so that a change of load hits all
alike.  Prints the table and the ratios: staggered4 at n = 100 against staggered at
n = 400 and 800 at the same rtol, and the cheapest run of each layout meeting each
error level.

Run: ``python -m validation.staggered4 [--rtol 1e-10] [--t-end 2] [--stretch 0.8 0]
[--cases relaxation forced flow-windkessel] [--time-check] [--after 0.05 0.2]``,
``python -m validation.staggered4 --cost [--cases c50 c100] [--repeat 3]``.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from artery_dae import RunSpec
from artery_dae.layouts.staggered4 import STRETCH, Staggered4Layout
from artery_dae.run import build_run

GRIDS = (24, 50, 100, 200, 400)
#: The output interval of every run.
DT_OUT = 0.01
#: The two finest grids: the reference and the Richardson extrapolation's partner.
FINE, FINEST = 800, 1600

#: case -> the RunSpec fields of the convergence study (c = 50, gamma = 2 for all).
CASES = {
    "relaxation": {"scenario": "relaxation"},
    "forced": {"scenario": "forced"},
    "flow-windkessel": {"inflow": "flow", "q_in": 0.5, "outflow": "windkessel", "r1": 0.5,
                        "r2": 4.0, "compliance": 0.2, "p_out": 10.0},
}


def run(n: int, layout: str, case: str, rtol: float, t_end: float):
    """(R(1, t), p(1, t)) at the output times of one run of a convergence case."""
    t0 = time.perf_counter()
    sol = build_run(RunSpec(n=n, layout=layout, c=50.0, gamma=2.0, t_end=t_end, dt_out=DT_OUT,
                            rtol=rtol, atol=rtol / 100, **CASES[case])).solve()
    print(f"  {layout} n = {n}: {sol.stats['steps']} steps, "
          f"{time.perf_counter() - t0:.1f} s", flush=True)
    return np.asarray(sol.R_mid), np.asarray(sol.p_mid)


def observed_orders(grids, errs) -> np.ndarray:
    """log(e_n / e_m) / log(m / n) between neighbouring grids n < m."""
    g, e = np.asarray(grids, dtype=float), np.asarray(errs)
    return np.log(e[:-1] / e[1:]) / np.log(g[1:] / g[:-1])


def richardson(fine: np.ndarray, finer: np.ndarray) -> np.ndarray:
    """The order-4 extrapolation of two runs on grids n and 2 n."""
    return (16.0 * finer - fine) / 15.0


def time_errors(case: str, rtol: float, t_end: float, runs: dict, factors=(10, 100)) -> None:
    """Print max |R(1,t) - R'(1,t)| (and p) of each run in ``runs`` (n -> (R, p) at rtol)
    against the same n at rtol * factor: about the time error of the looser run, which
    falls with rtol, so the one at rtol is below that at rtol * 10."""
    for n, (R, p) in runs.items():
        for f in factors:
            loose = run(n, "staggered4", case, rtol * f, t_end)
            print(f"  time error at n = {n} (rtol x {f} against rtol): max |dR(1,t)| = "
                  f"{np.abs(loose[0] - R).max():.2e}, max |dp(1,t)| = "
                  f"{np.abs(loose[1] - p).max():.2e}", flush=True)


def study(case: str, rtol: float, t_end: float, stretch: float,
          time_check_only: bool = False, after=()) -> None:
    """The convergence tables of one case on the grid map of alpha ``stretch``."""
    kept = Staggered4Layout.stretch
    Staggered4Layout.stretch = stretch
    try:
        if time_check_only:
            print(f"[{case}] stretch {stretch:g}: time error only", flush=True)
            time_errors(case, rtol, t_end, {n: run(n, "staggered4", case, rtol, t_end)
                                            for n in (100, 400)})
        else:
            _study(case, rtol, t_end, stretch, after)
    finally:
        Staggered4Layout.stretch = kept


def windows(name: str, case: str, runs: dict, k: int, ref: np.ndarray, after) -> None:
    """The errors against ``ref`` over t >= T for each T of ``after`` (and over all t), the
    time of each maximum, and the orders: where in time the error the table quotes sits."""
    t = DT_OUT * np.arange(ref.size)
    for start in (0.0, *after):
        w = t >= start - 1e-12
        errs = [np.abs(runs[n][k][w] - ref[w]) for n in GRIDS]
        at = [t[w][int(np.argmax(e))] for e in errs]
        peak = [float(e.max()) for e in errs]
        print(f"  | {name}, {case}, t >= {start:g} | " +
              " | ".join(f"{e:.3g} (t = {a:.2f})" for e, a in zip(peak, at, strict=True)) +
              " | " + ", ".join(f"{o:.2f}" for o in observed_orders(GRIDS, peak)) + " |")


def _study(case: str, rtol: float, t_end: float, stretch: float, after=()) -> None:
    print(f"[{case}] stretch {stretch:g}, rtol {rtol:g}, t in [0, {t_end:g}]", flush=True)
    runs = {n: run(n, "staggered4", case, rtol, t_end) for n in (*GRIDS, FINE, FINEST)}
    time_errors(case, rtol, t_end, {n: runs[n] for n in (100, 400)})
    rich = [richardson(a, b) for a, b in zip(runs[FINE], runs[FINEST], strict=True)]
    for k, name in enumerate(("R(1,t)", "p(1,t)")):
        for label, ref, grids in ((f"n = {FINEST}", runs[FINEST][k], (*GRIDS, FINE)),
                                  (f"Richardson {FINE}/{FINEST}", rich[k], GRIDS)):
            errs = [np.abs(runs[n][k] - ref).max() for n in grids]
            print(f"  | {name}, {case}, stretch {stretch:g}, against {label} | " +
                  " | ".join(f"{e:.3g}" for e in errs) + " | " +
                  ", ".join(f"{o:.2f}" for o in observed_orders(grids, errs)) + " |")
        if after:
            windows(name, case, runs, k, rich[k], after)
    default = {n: run(n, "staggered", case, rtol, t_end) for n in (400, 800)}
    for k, name in enumerate(("R(1,t)", "p(1,t)")):
        e4 = np.abs(runs[100][k] - rich[k]).max()
        e2 = {n: np.abs(default[n][k] - rich[k]).max() for n in default}
        print(f"  {name} against Richardson {FINE}/{FINEST} of staggered4: staggered4 "
              f"n = 100 {e4:.3e}; staggered n = 400 {e2[400]:.3e}, n = 800 {e2[800]:.3e}")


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
        elif best:
            (lay, a), = best.items()
            print(f"  error R(1,t) <= {level:.0e}: met by {lay} only, cheapest n = {a[1]} rtol "
                  f"{a[2]:.0e} ({med[a]:.2f} s)")
        else:
            print(f"  error R(1,t) <= {level:.0e}: met by neither")


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rtol", type=float, default=1e-10)
    ap.add_argument("--t-end", type=float, default=2.0)
    ap.add_argument("--cases", nargs="+", choices=[*CASES, *COST_CASES],
                    help=f"convergence: {', '.join(CASES)} (default all); with --cost: "
                         f"{', '.join(COST_CASES)} (default all)")
    ap.add_argument("--stretch", nargs="+", type=float, default=[STRETCH],
                    help="the grid maps' alpha (0.8 the layout's, 0 the uniform grid)")
    ap.add_argument("--time-check", action="store_true",
                    help="only the time-error check of the convergence study")
    ap.add_argument("--cost", action="store_true", help="error against CPU of both layouts")
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--after", nargs="*", type=float, default=[],
                    help="also the errors over t >= T for each T (where in time they sit)")
    args = ap.parse_args(argv)
    table = COST_CASES if args.cost else CASES
    cases = args.cases or list(table)
    wrong = [c for c in cases if c not in table]
    if wrong:
        ap.error(f"--cases {' '.join(wrong)}: admissible{' with --cost' * args.cost}: "
                 f"{', '.join(table)}")
    if args.cost:
        for case in cases:
            cost(case, args.repeat)
        return
    for stretch in args.stretch:
        for case in cases:
            study(case, args.rtol, args.t_end, stretch, args.time_check, args.after)


if __name__ == "__main__":
    main()
