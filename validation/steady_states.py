"""Steady deformation R(1, inf): relaxation runs, the discrete static state and the continuous BVP.

For each c it prints and writes to ``validation/out/steady_states.csv``:

* R(1, t_end) and the final end flow rates of the default relaxation run
  (IDA, n = 200 unless --n, t_end = 10, gamma = 2);
* R(1) of the continuous steady membrane (scipy solve_bvp) with that flux,
  and without flow (static membrane under uniform p_ref);
* R(1) of the discrete static membrane (Newton on the residual, u = 0) on
  grids n = 50 ... 1600, the observed order from successive grids and the
  Richardson-extrapolated value.

Run: ``python -m validation.steady_states [--c 5 50 500] [--n 200] [--t-end 10]``.
"""

from __future__ import annotations

import argparse
import csv
import time
from pathlib import Path

import numpy as np

from artery_dae import GridParameters, IDAOptions, PhysicalParameters, simulate
from artery_dae.ends import EndPressures
from artery_dae.problem import steady_state
from artery_dae.reference import static_membrane

GRIDS = (50, 100, 200, 400, 800, 1600)


def static_R_mid(physics: PhysicalParameters, n: int, layout: str = "paper") -> float:
    """R(L/2) of the discrete static membrane under uniform p_ref."""
    model, y = steady_state(physics.replace(Re=1.0), GridParameters(n=n, layout=layout),
                            EndPressures(physics.p_ref, physics.p_ref))
    return float(model.fields(0.0, y)["R"][n // 2])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--c", type=float, nargs="+", default=[5.0, 50.0, 500.0])
    parser.add_argument("--gamma", type=float, default=2.0)
    parser.add_argument("--n", type=int, default=200)
    parser.add_argument("--layout", choices=("paper", "staggered"), default="paper",
                        help="grid layout (docs/solvers.md and docs/model.md measured the "
                        "paper's)")
    parser.add_argument("--t-end", type=float, default=10.0)
    parser.add_argument("--out", default=str(Path(__file__).parent / "out"))
    args = parser.parse_args()
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    rows = []
    for c in args.c:
        ph = PhysicalParameters(c=c, gamma=args.gamma)
        t0 = time.perf_counter()
        sol = simulate(ph, GridParameters(n=args.n, layout=args.layout), t_end=args.t_end,
                       options=IDAOptions(rtol=1e-8, atol=1e-10))
        run_s = time.perf_counter() - t0
        Q0, QL = sol.flow_rate[-1, 0], sol.flow_rate[-1, -1]
        bvp_flow = static_membrane(ph, Q=0.5 * (Q0 + QL)).sol(1.0)[0]
        bvp_static = static_membrane(ph).sol(1.0)[0]
        R = np.array([static_R_mid(ph, n, args.layout) for n in GRIDS])
        d = np.diff(R)
        with np.errstate(invalid="ignore"):  # differences of opposite sign: no order (nan)
            orders = np.log2(d[:-1] / d[1:])
        richardson = R[-1] + (R[-1] - R[-2]) / 3.0
        print(f"c = {c:g}: relaxation run (n = {args.n}, t_end = {args.t_end:g}, "
              f"{sol.stats['steps']} IDA steps, {run_s:.1f} s)")
        print(f"  R(1, t_end) = {sol.R_mid[-1]:.10f}   Q(0) = {Q0:.6f}, Q(L) = {QL:.6f}")
        print(f"  BVP with that flux:  R(1) = {bvp_flow:.10f}  (run - BVP = "
              f"{sol.R_mid[-1] - bvp_flow:+.2e})")
        print(f"  BVP static (Q = 0):  R(1) = {bvp_static:.10f}")
        grid_values = " ".join(f"n={n}: {r:.10f}" for n, r in zip(GRIDS, R, strict=True))
        print("  discrete static R(1):", grid_values)
        print("  observed orders     :", " ".join(f"{o:.3f}" for o in orders))
        print(f"  Richardson (n = {GRIDS[-2]}, {GRIDS[-1]}): {richardson:.10f}  "
              f"(- BVP static = {richardson - bvp_static:+.1e})")
        rows.append({
            "c": c, "gamma": args.gamma, "n_run": args.n, "t_end": args.t_end,
            "R_mid_run": sol.R_mid[-1], "Q_left": Q0, "Q_right": QL,
            "R_mid_bvp_flux": bvp_flow, "R_mid_bvp_static": bvp_static,
            **{f"R_mid_static_n{n}": r for n, r in zip(GRIDS, R, strict=True)},
            **{f"order_{GRIDS[k]}_{GRIDS[k + 2]}": o for k, o in enumerate(orders)},
            "R_mid_richardson": richardson,
        })
    path = out / "steady_states.csv"
    with open(path, "w", newline="") as fh:
        writer = csv.DictWriter(fh, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows(rows)
    print(f"wrote {path}")


if __name__ == "__main__":
    main()
