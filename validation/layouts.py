"""The two grid layouts side by side: cost, spectrum and physical results.

For each layout and n = 100, 200, 400 (``--grids``): the default relaxation
run (c = 50, gamma = 2, t in [0, 10], IDA at rtol 1e-6) with its IDA steps
and CPU seconds (median of ``--repeat`` runs), the largest frequency with
decay rate below 1 in the linear spectrum (dense, ``spectrum.py``), St* and
decay rate fitted to R(1, t) of the run and from the linear modes, and
R(1, inf) (the run's final R(1, t)).

Then the trapezoidal rule (dt = 1e-3, n = 200) against IDA (rtol 1e-9) on
t in [0, 0.2]: the two-cell content of p near the ends at t = 0.2 (largest
|p_(i-1) - 2 p_i + p_(i+1)| / 4 over the ten inner nodes next to each end: an
alternating pattern of amplitude a gives a, a smooth profile dx^2 |p_xx| / 4)
and the largest error of p at t = 0.2, for dt = 1e-3 and 5e-4.

Writes ``validation/out/layouts.md`` (the tables) and ``layouts.json``.

Run: ``python -m validation.layouts [--grids 100 200 400] [--repeat 3]``.
"""

from __future__ import annotations

import argparse
import json
import statistics
import time
from pathlib import Path

import numpy as np

from artery_dae import (  # noqa: E402
    GridParameters,
    IDAOptions,
    PhysicalParameters,
    TrapezoidOptions,
    analysis,
    build_problem,
    solve_ida,
    solve_trapezoid,
)
from artery_dae.analysis import two_cell_content  # noqa: E402
from artery_dae.modes import linear_modes, lowest_oscillatory_mode  # noqa: E402
from validation.layout_variants import VARIANTS
from validation.spectrum import describe, spectrum

OUT = Path(__file__).parent / "out"
LAYOUTS = ("paper", "staggered")


def run_row(layout: str, n: int, repeat: int) -> dict:
    physics = PhysicalParameters(c=50.0, gamma=2.0)
    grid = GridParameters(n=n, layout=layout)
    cpu, sol = [], None
    for _ in range(repeat):
        problem = build_problem(physics, grid)
        t0 = time.process_time()
        sol = solve_ida(problem, 10.0, IDAOptions(rtol=1e-6), dt_out=0.01)
        cpu.append(time.process_time() - t0)
    s = analysis.summary(sol)
    # The fit at rtol 1e-8 separates the time-integration error of the fit
    # from the layout's (cheap for the staggered layout only).
    fine = None
    if layout == "staggered":
        fine = analysis.summary(solve_ida(build_problem(physics, grid), 10.0,
                                          IDAOptions(rtol=1e-8, atol=1e-10), dt_out=0.01))
    low = lowest_oscillatory_mode(linear_modes(physics, grid))
    spec = describe(spectrum(VARIANTS[layout], physics, n))
    return {
        "layout": layout, "n": n, "steps": sol.stats["steps"], "cpu_s": statistics.median(cpu),
        "cpu_runs": cpu, "largest_St_decay_below_1": spec["largest_St_decay_below_1"],
        "min_decay_rate": spec["min_decay_rate"], "St_star": s["St_star"],
        "decay_rate": s["decay_rate"],
        "St_star_fine": None if fine is None else fine["St_star"],
        "decay_rate_fine": None if fine is None else fine["decay_rate"],
        "St_star_modes": low.St, "decay_modes": low.decay_rate,
        "R_inf": s["R_mid_final"], "Q_left": s["Q_left_final"], "Q_right": s["Q_right_final"],
    }


def two_cell_rows(n: int = 200) -> list[dict]:
    physics = PhysicalParameters(c=50.0, gamma=2.0)
    rows = []
    for layout in LAYOUTS:
        problem = build_problem(physics, GridParameters(n=n, layout=layout))
        ref = solve_ida(problem, 0.2, IDAOptions(rtol=1e-9, atol=1e-11), t_eval=[0.0, 0.2])
        for dt in (1e-3, 5e-4):
            trap = solve_trapezoid(problem, 0.2, TrapezoidOptions(dt=dt), t_eval=[0.0, 0.2])
            rows.append({
                "layout": layout, "n": n, "dt": dt,
                "two_cell_trapezoid": two_cell_content(trap.p[-1]),
                "two_cell_ida": two_cell_content(ref.p[-1]),
                "p_error": float(np.max(np.abs(trap.p[-1] - ref.p[-1]))),
            })
    return rows


def _fmt(v, spec: str) -> str:
    return "none" if v is None else format(v, spec)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--grids", type=int, nargs="+", default=[100, 200, 400])
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    OUT.mkdir(parents=True, exist_ok=True)
    rows = []
    for n in args.grids:
        for layout in LAYOUTS:
            # The paper's layout costs minutes per run at n = 400: one run there.
            repeat = 1 if (layout == "paper" and n >= 400) else args.repeat
            rows.append(run_row(layout, n, repeat))
            r = rows[-1]
            print(f"{layout:9s} n = {n}: {r['steps']} steps, {r['cpu_s']:.2f} s CPU, "
                  f"St* {r['St_star']:.5f}, decay {r['decay_rate']:.5f}, "
                  f"R_inf {r['R_inf']:.8f}", flush=True)
    cells = two_cell_rows()
    lines = [
        "| layout | n | IDA steps | CPU s (median) | largest St with decay < 1 | "
        "smallest decay rate | St* (fit) | decay (fit) | St*, decay (fit, rtol 1e-8) | "
        "St* (modes) | decay (modes) | R(1, inf) | Q(0) - Q(L) |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        lines.append(
            f"| {r['layout']} | {r['n']} | {r['steps']} | {r['cpu_s']:.2f} | "
            f"{_fmt(r['largest_St_decay_below_1'], '.1f')} | {r['min_decay_rate']:.3g} | "
            f"{r['St_star']:.5f} | {r['decay_rate']:.5f} | "
            + ("-" if r["St_star_fine"] is None else
               f"{r['St_star_fine']:.5f}, {r['decay_rate_fine']:.5f}") +
            f" | {r['St_star_modes']:.5f} | "
            f"{r['decay_modes']:.5f} | {r['R_inf']:.8f} | {r['Q_left'] - r['Q_right']:.1e} |")
    by = {(r["layout"], r["n"]): r for r in rows}
    for n in args.grids:
        if ("paper", n) in by and ("staggered", n) in by:
            ratio = by[("paper", n)]["steps"] / by[("staggered", n)]["steps"]
            cpu = by[("paper", n)]["cpu_s"] / by[("staggered", n)]["cpu_s"]
            lines.append(f"\nn = {n}: the staggered layout needs {ratio:.0f} times fewer IDA "
                         f"steps and {cpu:.0f} times less CPU time.")
    lines += ["", "| layout | dt | two-cell content of p, trapezoid | same, IDA rtol 1e-9 | "
              "max error of p at t = 0.2 |", "|---|---|---|---|---|"]
    for c in cells:
        lines.append(f"| {c['layout']} | {c['dt']:g} | {c['two_cell_trapezoid']:.2e} | "
                     f"{c['two_cell_ida']:.2e} | {c['p_error']:.2e} |")
    text = "\n".join(lines) + "\n"
    (OUT / "layouts.md").write_text(text)
    (OUT / "layouts.json").write_text(json.dumps({"runs": rows, "two_cell": cells}, indent=2))
    print(text)


if __name__ == "__main__":
    main()
