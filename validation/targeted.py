"""Accuracy-targeted runs (artery_dae.targeted): the estimate against the true error, and
the cost against the cheapest fixed (n, rtol) of a scan meeting the same target.

Three parts, each printing a table (and one JSON line per row):

``space``  The space estimator on coarse grids: for a reference grid g (a pilot) and
           n = k g, Richardson max |R_g - R_n| / (k^p - 1), with p = min(2, p_obs) from
           the pilot triple that ends at g (or at 2 g: the reference n_p / 2), against
           the true space error max |R_n - R_exact| (all at rtol 1e-9; R_exact the
           Richardson extrapolation of n = 1024 and 2048). What the safety rules of
           artery_dae.targeted rest on.
``time``   The time probe: the time error max |R(rtol) - R(1e-9)| on n = 32 ... 1024,
           against the probe's estimate 2 * 10/9 * max |R(rtol) - R(rtol / 10)| on n = 32.
``runs``   The Must-show table: per case the targeted run (CPU cost: median of 3 repeats of
           the whole solve_to, process time), its estimate and parts, the true error
           (Richardson of IDA at 2 n_f and 4 n_f, both at rtol_f / 100, on the nodes of
           n_f), the true space part (n_f at rtol_f / 100 against that) and time part
           (n_f at rtol_f against n_f at rtol_f / 100), the fraction of output times at
           which the R(1, t) estimate bounds the true error at x = 1, and the scan: n in
           a geometric set (ratio 2^(1/4)) from n_f / 2 to 1.6 n_f, rtol 1e-5, 3e-6, ...,
           3e-8 (atol = rtol / 100), each pair's error against the reference (a cubic
           spline in x of the extrapolation on 2 n_f); the cost of the cheapest passing
           pair (median of 3 repeats) is the scan cost.

Run: python -m validation.targeted [space] [time] [runs] (all three by default). About 1,
4 and 14 minutes on the shared 2-core machine, most of it the references and the scan.
"""

from __future__ import annotations

import json
import math
import sys
import time
import warnings

import numpy as np
from scipy.interpolate import CubicSpline

from artery_dae import RunSpec
from artery_dae.run import build_run, solve_to
from artery_dae.targeted import TIME_SAFETY

CASES = [
    ("relaxation c=100 gamma=4 t_end=5", RunSpec(c=100.0, gamma=4.0, t_end=5.0), 1e-7),
    ("forced c=50 St=6 t_end=3", RunSpec(c=50.0, scenario="forced", St=6.0, t_end=3.0), 1e-6),
    ("relaxation c=20 gamma=3 t_end=5", RunSpec(c=20.0, gamma=3.0, t_end=5.0), 1e-6),
]
#: The tiny case of tests/test_targeted.py (coarse, pre-asymptotic grids).
TINY = ("tiny c=100 gamma=4 t_end=0.5", RunSpec(c=100.0, gamma=4.0, t_end=0.5, dt_out=0.05))
SCAN_RTOLS = (1e-5, 3e-6, 1e-6, 3e-7, 1e-7, 3e-8)
REPEATS = 3


def solve(spec: RunSpec, n: int, rtol: float):
    """One IDA run and its CPU time (process time of build and solve)."""
    start = time.process_time()
    sol = build_run(spec.replace(n=n, rtol=rtol, atol=rtol / 100)).solve()
    return sol, time.process_time() - start


def median_cost(spec: RunSpec, n: int, rtol: float, first: float) -> float:
    """The median CPU time of REPEATS runs, ``first`` being the one already measured."""
    return float(np.median([first] + [solve(spec, n, rtol)[1] for _ in range(REPEATS - 1)]))


def emit(row: dict) -> None:
    print(json.dumps(row), flush=True)


def space_check() -> list[dict]:
    """Richardson against a coarse pilot: estimate over true space error."""
    rows = []
    grids = [32, 64, 128, 256, 512, 1024, 2048]
    for name, spec in [*((c[0], c[1]) for c in CASES), TINY]:
        R = {n: solve(spec, n, 1e-9)[0].R for n in grids}
        exact = R[2048][:, ::2] + (R[2048][:, ::2] - R[1024]) / 3.0  # on the 1024 nodes

        def diff(a: int, b: int, R: dict = R) -> float:
            return float(np.abs(R[a] - R[b][:, ::b // a]).max())

        def true(n: int, R: dict = R, exact: np.ndarray = exact) -> float:
            return float(np.abs(R[n] - exact[:, ::1024 // n]).max())

        for g in (32, 64, 128, 256):
            for end in (g, 2 * g, 4 * g):  # the pilot triple ends at n_p = g, 2 g or 4 g
                if end < 128 or end > 512:
                    continue
                p_obs = math.log2(diff(end // 4, end // 2) / diff(end // 2, end))
                p = min(2.0, p_obs)
                for k in (2, 4, 8):
                    n = k * g
                    if n > 512:
                        continue
                    est = diff(g, n) / (k**p - 1.0)
                    est2 = diff(g, n) / (k**2 - 1.0)
                    row = {"part": "space", "case": name, "ref": g, "n": n,
                           "triple_end": end, "p_obs": p_obs, "est_over_true": est / true(n),
                           "p2_est_over_true": est2 / true(n)}
                    rows.append(row)
                    emit(row)
    print("\nspace estimator: Richardson of n = k g against g, p = min(2, p_obs)")
    print(f"{'case':34s} {'g':>4s} {'n':>5s} {'triple':>6s} {'p_obs':>6s} {'est/true':>8s} "
          f"{'p=2':>6s}")
    for r in rows:
        print(f"{r['case']:34s} {r['ref']:4d} {r['n']:5d} {r['triple_end']:6d} "
              f"{r['p_obs']:6.3f} {r['est_over_true']:8.3f} {r['p2_est_over_true']:6.3f}")
    return rows


def time_check() -> list[dict]:
    """The time probe on n = 32 against the time error on finer grids."""
    rows = []
    for name, spec, _ in CASES:
        rtols = (1e-5, 1e-6, 1e-7, 1e-8)
        probe = {r: solve(spec, 32, r)[0].R for r in rtols}
        for n in (32, 128, 512, 1024):
            ref = solve(spec, n, 1e-9)[0].R
            for rtol, tighter in zip(rtols[:-1], rtols[1:], strict=True):
                err = float(np.abs(solve(spec, n, rtol)[0].R - ref).max())
                est = TIME_SAFETY * 10 / 9 * float(np.abs(probe[rtol] - probe[tighter]).max())
                row = {"part": "time", "case": name, "n": n, "rtol": rtol, "time_error": err,
                       "probe_estimate": est, "est_over_true": est / err}
                rows.append(row)
                emit(row)
    print("\ntime probe: estimate on n = 32 over the time error on n")
    print(f"{'case':34s} {'n':>5s} {'rtol':>6s} {'time err':>9s} {'probe est':>9s} "
          f"{'est/true':>8s}")
    for r in rows:
        print(f"{r['case']:34s} {r['n']:5d} {r['rtol']:6.0e} {r['time_error']:9.2e} "
              f"{r['probe_estimate']:9.2e} {r['est_over_true']:8.2f}")
    return rows


def geometric_grids(lo: float, hi: float) -> list[int]:
    """n = 256 * 2^(j/4), rounded to a multiple of 8, within [lo, hi]."""
    out = []
    for j in range(40):
        n = 8 * round(256 * 2 ** (j / 4) / 8)
        if lo <= n <= hi:
            out.append(n)
    return out


def targeted_runs() -> list[dict]:
    rows = []
    for name, spec, target in CASES:
        costs, sol = [], None
        for _ in range(REPEATS):
            start = time.process_time()
            sol = solve_to(spec, target)
            costs.append(time.process_time() - start)
        cost = float(np.median(costs))
        est = sol.error_estimate
        n_f, r_f = sol.chosen["n"], sol.chosen["rtol"]
        r_ref = r_f / 100
        a = solve(spec, 2 * n_f, r_ref)[0]
        b = solve(spec, 4 * n_f, r_ref)[0]
        exact2 = b.R[:, ::2] + (b.R[:, ::2] - a.R) / 3.0  # on the 2 n_f nodes
        del a, b
        exact = exact2[:, ::2]
        tight = solve(spec, n_f, r_ref)[0]
        true = float(np.abs(sol.R - exact).max())
        true_space = float(np.abs(tight.R - exact).max())
        true_time = float(np.abs(sol.R - tight.R).max())
        mid = n_f // 2
        mid_ok = float(np.mean(np.asarray(est["R_mid"]) >= np.abs(sol.R[:, mid] - exact[:, mid])))
        spline = CubicSpline(np.linspace(0.0, spec.L, 2 * n_f + 1), exact2, axis=1)
        del tight
        # the scan: the cheapest fixed (n, rtol) whose true error meets the target
        scan, best = [], None
        for n in geometric_grids(n_f / 2, 1.6 * n_f):
            ex = spline(np.linspace(0.0, spec.L, n + 1))
            s, c = solve(spec, n, SCAN_RTOLS[-1])
            err = float(np.abs(s.R - ex).max())
            if err > target:  # fails at the tightest rtol: fails at all
                scan.append({"n": n, "rtol": SCAN_RTOLS[-1], "error": err, "cpu_s": c})
                continue
            passed = 0
            for rtol in SCAN_RTOLS:
                if rtol != SCAN_RTOLS[-1]:  # the tightest is run already
                    s, c = solve(spec, n, rtol)
                err = float(np.abs(s.R - ex).max())
                point = {"n": n, "rtol": rtol, "error": err, "cpu_s": c}
                if err <= target:
                    point["cpu_s"] = median_cost(spec, n, rtol, c)
                    passed += 1
                    if best is None or point["cpu_s"] < best["cpu_s"]:
                        best = point
                scan.append(point)
                if passed >= 2:
                    break
            if any(p["n"] == n and p["rtol"] == SCAN_RTOLS[0] and p["error"] <= target
                   for p in scan):
                break  # larger grids at the loosest rtol only cost more
        row = {"part": "runs", "case": name, "target": target, "estimate": est["R_max"],
               "space": est["space"], "time": est["time"], "true_error": true,
               "true_space": true_space, "true_time": true_time,
               "estimate_over_true": est["R_max"] / true, "R_mid_bounded": mid_ok,
               "n": n_f, "rtol": r_f, "max_order": sol.chosen["max_order"],
               "trials": len(sol.chosen["trials"]), "cost_cpu_s": cost, "costs": costs,
               "scan_best": best, "ratio": cost / best["cpu_s"] if best else None,
               "scan": scan}
        rows.append(row)
        emit({**row, "scan": [[p["n"], p["rtol"], float(f"{p['error']:.3g}"),
                               round(p["cpu_s"], 3)] for p in scan]})
    print("\ntargeted runs (CPU s: medians of 3, process time)")
    print(f"{'case':34s} {'target':>7s} {'estimate':>9s} {'space':>9s} {'time':>9s} "
          f"{'true':>9s} {'est/true':>8s} {'n':>5s} {'rtol':>6s} {'cost':>6s} "
          f"{'scan (n, rtol, s)':>20s} {'ratio':>5s}")
    for r in rows:
        b = r["scan_best"]
        scan = f"{b['n']}, {b['rtol']:.0e}, {b['cpu_s']:.2f}" if b else "none"
        ratio = f"{r['ratio']:.2f}" if r["ratio"] else "-"
        print(f"{r['case']:34s} {r['target']:7.0e} {r['estimate']:9.3e} {r['space']:9.3e} "
              f"{r['time']:9.3e} {r['true_error']:9.3e} {r['estimate_over_true']:8.2f} "
              f"{r['n']:5d} {r['rtol']:6.0e} {r['cost_cpu_s']:6.2f} {scan:>20s} {ratio:>5s}")
    return rows


def main(argv: list[str]) -> None:
    warnings.simplefilter("ignore")
    parts = argv or ["space", "time", "runs"]
    solve(RunSpec(t_end=0.2), 16, 1e-5)  # warm-up: the first run of a process pays imports
    for part in parts:
        {"space": space_check, "time": time_check, "runs": targeted_runs}[part]()


if __name__ == "__main__":
    main(sys.argv[1:])
