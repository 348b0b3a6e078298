"""Convergence studies on the default relaxation case: in time (both solvers) and in space.

Parts (``--parts``, default all):

temporal
    The trapezoidal rule at dt = 8e-3 ... 1.25e-4 against IDA at rtol 1e-10 on
    the same grid (n = 200, t in [0, 10]): max over t of |R(1,t) - R_ref| and
    |p(1,t) - p_ref|, max over x and t of |R - R_ref|, observed orders.
ida
    IDA at rtol 1e-3 ... 1e-9 against IDA at rtol 1e-11 (checked against the
    Richardson extrapolation of the two finest trapezoid runs, when the
    temporal part ran): errors, steps, failures.
spatial
    IDA (rtol 1e-9) on n = 50 ... 800 over a shorter transient (t in [0, 0.5]
    by default), through :func:`artery_dae.studies.convergence` (also
    ``artery-dae converge``): the largest difference of R(1, .) and of R(x, T)
    between successive grids, observed orders and the Richardson error
    estimate of the finest grid.

Writes CSV tables and log-log PNGs into ``validation/out/`` and prints the
observed orders. The full study takes about half an hour on 2 cores.

Run: ``python -m validation.convergence [--parts temporal ida spatial] [--n 200]``.
"""

from __future__ import annotations

import argparse
import csv
import time
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from artery_dae import (  # noqa: E402
    GridParameters,
    IDAOptions,
    PhysicalParameters,
    RunSpec,
    SolverFailure,
    TrapezoidOptions,
    build_problem,
    solve_ida,
    solve_trapezoid,
    studies,
)

DTS = (8e-3, 4e-3, 2e-3, 1e-3, 5e-4, 2.5e-4, 1.25e-4)
RTOLS = (1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9)
GRIDS = (50, 100, 200, 400, 800)


def orders(errors) -> np.ndarray:
    """Observed orders log2(e_k / e_(k+1)) of errors on halved steps or grids."""
    e = np.asarray(errors, dtype=float)
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.log2(e[:-1] / e[1:])


def write_csv(path: Path, rows: list[dict]) -> None:
    with open(path, "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)


def loglog(path: Path, x, series: dict, xlabel: str, title: str, slope2_at=None) -> None:
    fig, ax = plt.subplots(figsize=(6, 4.5), layout="constrained")
    for label, y in series.items():
        ax.loglog(x, y, "o-", label=label)
    if slope2_at is not None:
        x = np.asarray(x, dtype=float)
        ax.loglog(x, slope2_at * (x / x[-1]) ** 2, "k:", label="slope 2")
    ax.set_xlabel(xlabel)
    ax.set_ylabel("error")
    ax.set_title(title, fontsize=10)
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=8)
    fig.savefig(path, dpi=120)
    plt.close(fig)


def temporal(problem, t_end: float, out: Path) -> dict:
    t0 = time.perf_counter()
    ref = solve_ida(problem, t_end, IDAOptions(rtol=1e-10, atol=1e-12), dt_out=0.01)
    print(f"[temporal] reference IDA rtol 1e-10: {ref.stats['steps']} steps, "
          f"{time.perf_counter() - t0:.0f} s")
    rows, sols = [], {}
    for dt in DTS:
        t0 = time.perf_counter()
        sol = solve_trapezoid(problem, t_end, TrapezoidOptions(dt=dt), dt_out=0.01)
        secs = time.perf_counter() - t0
        sols[dt] = sol
        rows.append({
            "dt": dt, "err_R_mid": np.abs(sol.R_mid - ref.R_mid).max(),
            "err_p_mid": np.abs(sol.p_mid - ref.p_mid).max(),
            "err_R_all": np.abs(sol.R - ref.R).max(), "steps": sol.stats["steps"],
            "nonlinear_iters": sol.stats["nonlinear_iters"], "wall_s": secs,
        })
        print(f"[temporal] dt {dt:g}: err R(1,.) {rows[-1]['err_R_mid']:.3e}, "
              f"err p(1,.) {rows[-1]['err_p_mid']:.3e}, err R(x,t) {rows[-1]['err_R_all']:.3e}, "
              f"{secs:.1f} s")
    for key in ("err_R_mid", "err_p_mid", "err_R_all"):
        o = orders([r[key] for r in rows])
        print(f"[temporal] observed orders of {key}: " + " ".join(f"{v:.3f}" for v in o))
        for r, v in zip(rows[1:], o, strict=True):
            r[f"order_{key}"] = v
    rows[0].update({f"order_{k}": np.nan for k in ("err_R_mid", "err_p_mid", "err_R_all")})
    write_csv(out / "convergence_trapezoid.csv", rows)
    loglog(out / "convergence_trapezoid.png", DTS,
           {"max_t |R(1,t) - ref|": [r["err_R_mid"] for r in rows],
            "max_t |p(1,t) - ref|": [r["err_p_mid"] for r in rows],
            "max_x,t |R - ref|": [r["err_R_all"] for r in rows]},
           "dt", f"trapezoid against IDA rtol 1e-10, n = {problem.grid.n}",
           slope2_at=rows[-1]["err_R_mid"])
    # Richardson extrapolation of the two finest runs: an independent reference for the IDA part.
    fine, finer = sols[DTS[-2]], sols[DTS[-1]]
    return {"richardson_R_mid": finer.R_mid + (finer.R_mid - fine.R_mid) / 3.0, "t": finer.t}


def ida_sweep(problem, t_end: float, out: Path, richardson: dict | None,
              ref_rtol: float) -> None:
    t0 = time.perf_counter()
    ref = solve_ida(problem, t_end, IDAOptions(rtol=ref_rtol, atol=ref_rtol * 1e-2), dt_out=0.01)
    print(f"[ida] reference IDA rtol {ref_rtol:g}: {ref.stats['steps']} steps, "
          f"{time.perf_counter() - t0:.0f} s")
    if richardson is not None:
        gap = np.abs(richardson["richardson_R_mid"] - ref.R_mid).max()
        print(f"[ida] reference against the Richardson-extrapolated trapezoid "
              f"(dt {DTS[-2]:g}, {DTS[-1]:g}): max |dR(1,t)| = {gap:.2e}")
    rows = []
    for rtol in RTOLS:
        t0 = time.perf_counter()
        try:
            sol = solve_ida(problem, t_end, IDAOptions(rtol=rtol, atol=rtol * 1e-2), dt_out=0.01)
            failed = ""
        except SolverFailure as exc:
            sol, failed = exc.partial, exc.reason
        secs = time.perf_counter() - t0
        k = sol.t.size
        rows.append({
            "rtol": rtol, "err_R_mid": np.abs(sol.R_mid - ref.R_mid[:k]).max(),
            "err_p_mid": np.abs(sol.p_mid - ref.p_mid[:k]).max(),
            "steps": sol.stats["steps"], "residual_evals": sol.stats["residual_evals"],
            "nonlinear_conv_failures": sol.stats["nonlinear_conv_failures"],
            "error_test_failures": sol.stats["error_test_failures"], "wall_s": secs,
            "failure": failed,
        })
        print(f"[ida] rtol {rtol:g}: err R(1,.) {rows[-1]['err_R_mid']:.3e}, err p(1,.) "
              f"{rows[-1]['err_p_mid']:.3e}, {sol.stats['steps']} steps, "
              f"{rows[-1]['error_test_failures']} error-test and "
              f"{rows[-1]['nonlinear_conv_failures']} convergence failures, {secs:.1f} s"
              + (f", FAILED: {failed}" if failed else ""))
    errs = [r["err_R_mid"] for r in rows]
    shrinking = all(a > b for a, b in zip(errs[:-1], errs[1:], strict=True))
    print(f"[ida] error shrinks monotonically with rtol down to {RTOLS[-1]:g}: {shrinking}; "
          f"failures: {sum(bool(r['failure']) for r in rows)}")
    write_csv(out / "convergence_ida.csv", rows)
    loglog(out / "convergence_ida.png", RTOLS,
           {"max_t |R(1,t) - ref|": errs, "max_t |p(1,t) - ref|": [r["err_p_mid"] for r in rows]},
           "rtol", f"IDA against IDA rtol {ref_rtol:g}, n = {problem.grid.n}")


def spatial(physics, t_end: float, grids, out: Path, layout: str = "paper") -> None:
    """A thin caller of :func:`artery_dae.studies.convergence` (IDA rtol 1e-9 on each grid)."""
    spec = RunSpec(c=physics.c, gamma=physics.gamma, n=grids[0], layout=layout, t_end=t_end,
                   dt_out=0.005)
    t0 = time.perf_counter()
    result = studies.convergence(spec, ["R_mid", "R_final"], grids=list(grids),
                                 time_rtol=1e-9)
    for run in result.runs:
        print(f"[spatial] {run['label']}: {run['steps']} IDA steps, {run['cpu_s']:.1f} s CPU")
    for q in result.quantities.values():
        print(f"[spatial] {q.name}: max |q_n - q_2n| " + " ".join(f"{v:.3e}" for v in
                                                                 q.differences)
              + "; observed orders " + " ".join(f"{v:.3f}" for v in q.orders)
              + f"; error estimate of n = {grids[-1]}: {q.error_estimate:.2e}")
    print(f"[spatial] {time.perf_counter() - t0:.0f} s")
    write_csv(out / "convergence_spatial.csv", result.rows())
    studies.plot_convergence(result, out / "convergence_spatial.png")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--parts", nargs="+", choices=("temporal", "ida", "spatial"),
                        default=["temporal", "ida", "spatial"])
    parser.add_argument("--n", type=int, default=200, help="grid of the temporal studies")
    parser.add_argument("--layout", choices=("paper", "staggered"), default="paper",
                        help="grid layout (docs/solvers.md and docs/model.md measured the "
                        "paper's)")
    parser.add_argument("--t-end", type=float, default=10.0, help="end of the temporal studies")
    parser.add_argument("--ref-rtol", type=float, default=1e-11,
                        help="tolerance of the IDA reference of the IDA part")
    parser.add_argument("--spatial-t-end", type=float, default=0.5)
    parser.add_argument("--grids", type=int, nargs="+", default=list(GRIDS))
    parser.add_argument("--out", default=str(Path(__file__).parent / "out"))
    args = parser.parse_args()
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    physics = PhysicalParameters()
    print(f"default case c = {physics.c:g}, gamma = {physics.gamma:g}; one run per point, "
          "wall times on a shared machine")
    richardson = None
    if "temporal" in args.parts or "ida" in args.parts:
        problem = build_problem(physics, GridParameters(n=args.n, layout=args.layout))
        if "temporal" in args.parts:
            richardson = temporal(problem, args.t_end, out)
        if "ida" in args.parts:
            ida_sweep(problem, args.t_end, out, richardson, args.ref_rtol)
    if "spatial" in args.parts:
        spatial(physics, args.spatial_t_end, tuple(args.grids), out, args.layout)
    print(f"wrote CSV and PNG files into {out}")


if __name__ == "__main__":
    main()
