"""Targeted runs that choose the layout (issue 23, Must show): per case and target, the
chosen layout, n, rtol, the estimate, the true error, and the CPU against the
second-order layout's cheapest pair meeting the same target, measured in one run.

For each case and target, in one process and interleaved:

1. ``solve_to(spec, target, layouts=TARGET_LAYOUTS)``: the targeted run choosing between
   staggered and staggered4 (the opt-in competition)
   (CPU: process time of the whole call, pilots and probes of both layouts included);
2. ``solve_to(spec, target, layouts=("staggered",))``: the second-order layout's pair
   (n, rtol) as its estimator chooses it; that pair alone is then rerun and timed (the
   "cheapest pair meeting the target" of the second-order layout, as its estimator finds
   it; its true error is reported so that the pair is seen to meet the target);
3. the true errors against a reference: staggered4 on ``N_REF`` cells at rtol
   ``RTOL_REF`` (the finest feasible here: four times the finest chosen n would be n =
   15 000 for the second-order layout; a cubic spline in x of the reference onto the
   run's nodes).

Also the chosen (layout, n, rtol) of 1 rerun alone and timed ("alone": what meeting the
target costs once the choice is known). Ratios: (1) / (the pair of 2 alone), (1) / (the
whole call of 2) and (1 alone) / (the pair of 2 alone). The staggered4
layout is a black box here (``GridParameters(layout=...)``): rerun this script after
changes to it to re-measure the table.

Run: python -m validation.targeted_layouts [--quick]; prints a table and one JSON line per
row, and writes validation/out/targeted_layouts.jsonl.
"""

from __future__ import annotations

import json
import sys
import time
import warnings
from pathlib import Path

import numpy as np
from scipy.interpolate import CubicSpline

from artery_dae import RunSpec
from artery_dae.run import build_run, solve_to
from artery_dae.targeted import TARGET_LAYOUTS

#: (name, spec, targets); the third is forced.
CASES = [
    ("relaxation c=100 gamma=4 t_end=5", RunSpec(c=100.0, gamma=4.0, t_end=5.0), (1e-7, 1e-8)),
    ("relaxation c=50 gamma=2 t_end=2", RunSpec(c=50.0, gamma=2.0, t_end=2.0), (1e-7,)),
    ("forced c=50 St=6 t_end=3", RunSpec(c=50.0, scenario="forced", St=6.0, t_end=3.0),
     (1e-7,)),
]
#: The reference: staggered4 on N_REF cells at RTOL_REF (atol RTOL_REF / 100).
N_REF = 2048
RTOL_REF = 1e-9
OUT = Path(__file__).parent / "out" / "targeted_layouts.jsonl"


def timed(f, *args, **kwargs):
    start = time.process_time()
    out = f(*args, **kwargs)
    return out, time.process_time() - start


def true_error(sol, spline) -> float:
    """max over nodes and output times of |R - R_ref|, the reference splined onto the nodes."""
    return float(np.abs(sol.R - spline(sol.x)).max())


def row_of(name: str, spec: RunSpec, target: float, spline) -> dict:
    row: dict = {"case": name, "target": target}
    try:
        sol, cost = timed(solve_to, spec, target, layouts=TARGET_LAYOUTS)
    except ValueError as exc:
        row["error"] = str(exc)
        return row
    c = sol.chosen
    _, alone = timed(lambda: build_run(spec.replace(
        n=c["n"], rtol=c["rtol"], atol=c["rtol"] / 100, layout=c["layout"])).solve())
    row.update(layout=c["layout"], n=c["n"], rtol=c["rtol"], chosen_alone_cpu_s=alone,
               estimate=sol.error_estimate["R_max"], true_error=true_error(sol, spline),
               cost_cpu_s=cost, trials=len(c["trials"]),
               statuses={x["layout"]: x["status"] for x in c["layouts"]},
               pilots={x["layout"]: x.get("pilots") for x in c["layouts"]},
               asymptotic=sol.error_estimate["asymptotic"],
               observed_orders={x["layout"]: x.get("observed_orders") for x in c["layouts"]})
    del sol
    try:
        two, cost2 = timed(solve_to, spec, target, layouts=("staggered",))
    except ValueError as exc:
        row["second_order"] = f"unreachable: {exc}"[:200]
        return row
    n2, r2 = two.chosen["n"], two.chosen["rtol"]
    pair, pair_cpu = timed(lambda: build_run(spec.replace(n=n2, rtol=r2, atol=r2 / 100)).solve())
    row.update(second_order={"n": n2, "rtol": r2, "estimate": two.error_estimate["R_max"],
                             "true_error": true_error(pair, spline), "pair_cpu_s": pair_cpu,
                             "targeted_cpu_s": cost2},
               ratio_to_pair=cost / pair_cpu, ratio_to_targeted=cost / cost2,
               alone_to_pair=alone / pair_cpu)
    return row


def main(argv: list[str]) -> None:
    warnings.simplefilter("ignore")
    cases = CASES[:1] if "--quick" in argv else CASES
    OUT.parent.mkdir(exist_ok=True)
    build_run(RunSpec(t_end=0.2).replace(n=16)).solve()  # warm-up: the first run pays imports
    rows = []
    with OUT.open("w") as fh:
        for name, spec, targets in cases:
            ref, ref_cpu = timed(lambda spec=spec: build_run(spec.replace(
                n=N_REF, layout="staggered4", rtol=RTOL_REF, atol=RTOL_REF / 100)).solve())
            # on the reference's own nodes (staggered4's grid is graded)
            spline = CubicSpline(ref.x, ref.R, axis=1)
            del ref
            for target in targets:
                row = {**row_of(name, spec, target, spline), "reference_cpu_s": ref_cpu}
                rows.append(row)
                fh.write(json.dumps(row) + "\n")
                fh.flush()
                print(json.dumps(row), flush=True)
    print(f"\ntargeted runs choosing the layout (reference: staggered4 n = {N_REF}, rtol "
          f"{RTOL_REF:g}; CPU: process time, one run each)")
    print(f"{'case':34s} {'target':>7s} {'layout':>10s} {'n':>5s} {'rtol':>6s} "
          f"{'estimate':>9s} {'true':>9s} {'CPU s':>6s} | {'2nd-order pair':>16s} "
          f"{'true':>9s} {'CPU s':>6s} {'ratio':>6s}")
    for r in rows:
        if "error" in r:
            print(f"{r['case']:34s} {r['target']:7.0e} refused: {r['error'][:80]}")
            continue
        two = r.get("second_order")
        if isinstance(two, dict):
            pair = (f"{two['n']:5d}, {two['rtol']:.0e} {two['true_error']:9.2e} "
                    f"{two['pair_cpu_s']:6.2f} {r['ratio_to_pair']:6.2f}")
        else:
            pair = str(two)[:60]
        print(f"{r['case']:34s} {r['target']:7.0e} {r['layout']:>10s} {r['n']:5d} "
              f"{r['rtol']:6.0e} {r['estimate']:9.2e} {r['true_error']:9.2e} "
              f"{r['cost_cpu_s']:6.2f} | {pair}")


if __name__ == "__main__":
    main(sys.argv[1:])
