"""The linear wall law against the exponential one: R(1, inf), St* and the decay rate.

For each c (default 5, 50, 1000) and each law it runs the default scene
(gamma = 2, n = 200, relaxation from the viscous steady flow, t in [0, 10],
IDA rtol 1e-6) and reads the run summary (R_inf and St*, decay rate of the
fit to R(1, t); R_mid_final; max lambda2), and computes the lowest
oscillatory linear mode (``artery_dae.modes``) on the same grid. For the
modes alone it also sweeps c over ``--c-modes`` (cheap: no time stepping).

Differences are "linear - exponential": relative for St* and the decay
rate, relative to the deflection R - 1 of the exponential law for R.
Prints markdown tables (as in ``docs/model.md``, section "Wall laws") and
writes ``validation/out/wall_laws.csv`` (runs) and
``validation/out/wall_laws_modes.csv`` (modes sweep).

Run: ``python -m validation.wall_laws [--c 5 50 1000] [--n 200] [--t-end 10]``.
"""

from __future__ import annotations

import argparse
import csv
from pathlib import Path
from typing import Any

from artery_dae import GridParameters, IDAOptions, PhysicalParameters, simulate
from artery_dae.analysis import summary
from artery_dae.modes import linear_modes, lowest_oscillatory_mode

WALLS = ("exponential", "linear")


def measure(c: float, wall: str, gamma: float, n: int, t_end: float) -> dict[str, Any]:
    """Summary of the default relaxation run and the lowest oscillatory mode."""
    physics = PhysicalParameters(c=c, gamma=gamma, wall=wall)
    grid = GridParameters(n=n)
    s = summary(simulate(physics, grid, t_end=t_end, options=IDAOptions(rtol=1e-6)))
    mode = lowest_oscillatory_mode(linear_modes(physics, grid))
    return {"c": c, "wall": wall, "gamma": gamma, "n": n, "t_end": t_end,
            "R_inf": s["R_inf"], "R_mid_final": s["R_mid_final"], "St_star": s["St_star"],
            "St_star_fit_err": s["St_star_fit_err"], "decay_rate": s["decay_rate"],
            "decay_rate_fit_err": s["decay_rate_fit_err"], "max_lambda2": s["max_lambda2"],
            "mode_St": mode.St, "mode_decay_rate": mode.decay_rate, "steps": s["steps"]}


def rel(new: float, old: float) -> float:
    return (new - old) / old


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--c", type=float, nargs="+", default=[5.0, 50.0, 1000.0])
    parser.add_argument("--c-modes", type=float, nargs="+",
                        default=[5.0, 10.0, 20.0, 50.0, 100.0, 200.0, 500.0, 1000.0])
    parser.add_argument("--gamma", type=float, default=2.0)
    parser.add_argument("--n", type=int, default=200)
    parser.add_argument("--t-end", type=float, default=10.0)
    parser.add_argument("--out", default=str(Path(__file__).parent / "out"))
    args = parser.parse_args()
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)

    rows = [measure(c, w, args.gamma, args.n, args.t_end) for c in args.c for w in WALLS]
    with open(out / "wall_laws.csv", "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows(rows)
    print(f"Runs (gamma = {args.gamma:g}, n = {args.n}, t_end = {args.t_end:g}, rtol 1e-6): "
          "linear - exponential")
    print("| c | max lambda2 (exp.) | R_inf | R_mid_final | St* (fit) | decay rate (fit) "
          "| St* (mode) | decay rate (mode) |")
    print("|---|---|---|---|---|---|---|---|")
    for e, lin in zip(rows[0::2], rows[1::2], strict=True):
        dR = lin["R_inf"] - e["R_inf"]
        dRf = lin["R_mid_final"] - e["R_mid_final"]
        print(f"| {e['c']:g} | {e['max_lambda2']:.4f} "
              f"| {dR:+.2e} ({dR / (e['R_inf'] - 1):+.2%} of R-1) "
              f"| {dRf:+.2e} ({dRf / (e['R_mid_final'] - 1):+.2%}) "
              f"| {e['St_star']:.4f} -> {lin['St_star']:.4f} "
              f"({rel(lin['St_star'], e['St_star']):+.2e}) "
              f"| {e['decay_rate']:.4f} -> {lin['decay_rate']:.4f} "
              f"({rel(lin['decay_rate'], e['decay_rate']):+.2e}) "
              f"| {rel(lin['mode_St'], e['mode_St']):+.2e} "
              f"| {rel(lin['mode_decay_rate'], e['mode_decay_rate']):+.2e} |")
    print("Fit uncertainties (1 sigma, exponential / linear): "
          + "; ".join(f"c = {e['c']:g}: St* {e['St_star_fit_err']:.1e} / "
                      f"{lin['St_star_fit_err']:.1e}, "
                      f"decay {e['decay_rate_fit_err']:.1e} / {lin['decay_rate_fit_err']:.1e}"
                      for e, lin in zip(rows[0::2], rows[1::2], strict=True)))

    sweep = []
    grid = GridParameters(n=args.n)
    for c in args.c_modes:
        m = {}
        for w in WALLS:
            physics = PhysicalParameters(c=c, gamma=args.gamma, wall=w)
            m[w] = lowest_oscillatory_mode(linear_modes(physics, grid))
        sweep.append({"c": c, "St_exponential": m["exponential"].St, "St_linear": m["linear"].St,
                      "decay_exponential": m["exponential"].decay_rate,
                      "decay_linear": m["linear"].decay_rate})
    with open(out / "wall_laws_modes.csv", "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=list(sweep[0]))
        writer.writeheader()
        writer.writerows(sweep)
    print(f"\nLowest oscillatory mode (gamma = {args.gamma:g}, n = {args.n}): "
          "linear - exponential")
    print("| c | St* exponential | St* linear | relative | decay rate relative |")
    print("|---|---|---|---|---|")
    for r in sweep:
        print(f"| {r['c']:g} | {r['St_exponential']:.5f} | {r['St_linear']:.5f} "
              f"| {rel(r['St_linear'], r['St_exponential']):+.2e} "
              f"| {rel(r['decay_linear'], r['decay_exponential']):+.2e} |")


if __name__ == "__main__":
    main()
