"""Convergence studies on the default relaxation case: in time (both solvers) and in space.

Parts (``--parts``, default all):

temporal
    The trapezoidal rule at dt = 8e-3 ... 1.25e-4 against IDA at rtol 1e-10 on
    the same grid (n = 200, t in [0, 10]): max over t of |R(1,t) - R_ref| and
    |p(1,t) - p_ref|, max over x and t of |R - R_ref|, observed orders.
ida
    IDA at rtol 1e-3 ... 1e-9 against IDA at rtol 1e-11 (and the two
    references against each other, when the temporal part ran): errors, steps,
    error-test and convergence failures.

The temporal and ida parts are thin callers of
:func:`artery_dae.studies.work_precision` (``artery-dae compare``) with a
given reference.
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

from artery_dae import PhysicalParameters, RunSpec, studies  # noqa: E402
from artery_dae.run import build_run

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


def _case(n: int, layout: str, t_end: float) -> RunSpec:
    return RunSpec(n=n, layout=layout, t_end=t_end, dt_out=0.01)


def _reference(spec: RunSpec, rtol: float, label: str):
    t0 = time.perf_counter()
    ref = build_run(studies.reference_spec(spec, rtol)).solve()
    print(f"[{label}] reference IDA rtol {rtol:g}: {ref.stats['steps']} steps, "
          f"{time.perf_counter() - t0:.0f} s")
    return ref


def _study(spec: RunSpec, methods, reference, label: str) -> list[dict]:
    """A thin caller of :func:`artery_dae.studies.work_precision` (errors of R and p
    against ``reference``), printing each point as it is measured."""

    def shown(p: dict) -> None:
        if p["status"] != "ok":
            print(f"[{label}] {p['setting_name']} {p['setting']:g}: {p['status']}: "
                  f"{p['reason']}")
            return
        print(f"[{label}] {p['setting_name']} {p['setting']:g}: err R(1,.) "
              f"{p['mid_error']:.3e}, err p(1,.) {p['mid_p_error']:.3e}, err R(x,t) "
              f"{p['max_error']:.3e}, {p['steps']} steps, {p['cpu_s']:.1f} s CPU")

    return studies.work_precision(spec, methods, reference=reference, max_wall_s=3600.0,
                                  progress=shown).points


def temporal(spec: RunSpec, out: Path):
    """The trapezoid at each of DTS against IDA at rtol 1e-10; returns that reference."""
    ref = _reference(spec, 1e-10, "temporal")
    rows = _study(spec, [studies.Method("trapezoid", dt) for dt in DTS], ref, "temporal")
    for key in ("mid_error", "mid_p_error", "max_error"):
        o = orders([r[key] for r in rows])
        print(f"[temporal] observed orders of {key}: " + " ".join(f"{v:.3f}" for v in o))
        for r, v in zip(rows, [np.nan, *o], strict=True):
            r[f"order_{key}"] = v
    write_csv(out / "convergence_trapezoid.csv", rows)
    loglog(out / "convergence_trapezoid.png", DTS,
           {"max_t |R(1,t) - ref|": [r["mid_error"] for r in rows],
            "max_t |p(1,t) - ref|": [r["mid_p_error"] for r in rows],
            "max_x,t |R - ref|": [r["max_error"] for r in rows]},
           "dt", f"trapezoid against IDA rtol 1e-10, n = {spec.n}",
           slope2_at=rows[-1]["mid_error"])
    return ref


def ida_sweep(spec: RunSpec, out: Path, ref_rtol: float, other_reference=None) -> None:
    """IDA at each of RTOLS against IDA at ``ref_rtol``."""
    ref = _reference(spec, ref_rtol, "ida")
    if other_reference is not None:
        gap = np.abs(other_reference.R_mid - ref.R_mid).max()
        print(f"[ida] the two references (rtol 1e-10 and {ref_rtol:g}) differ by "
              f"max |dR(1,t)| = {gap:.2e}")
    rows = _study(spec, [studies.Method("ida", r) for r in RTOLS], ref, "ida")
    errs = [r["mid_error"] for r in rows]
    ok = all(e is not None for e in errs)
    shrinking = ok and all(a > b for a, b in zip(errs[:-1], errs[1:], strict=True))
    print(f"[ida] error shrinks monotonically with rtol down to {RTOLS[-1]:g}: {shrinking}; "
          f"failures: {sum(r['status'] != 'ok' for r in rows)}")
    write_csv(out / "convergence_ida.csv", rows)
    loglog(out / "convergence_ida.png", RTOLS,
           {"max_t |R(1,t) - ref|": errs, "max_t |p(1,t) - ref|": [r["mid_p_error"]
                                                                  for r in rows]},
           "rtol", f"IDA against IDA rtol {ref_rtol:g}, n = {spec.n}")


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
          "CPU times on a shared machine")
    spec = _case(args.n, args.layout, args.t_end)
    reference = temporal(spec, out) if "temporal" in args.parts else None
    if "ida" in args.parts:
        ida_sweep(spec, out, args.ref_rtol, reference)
    if "spatial" in args.parts:
        spatial(physics, args.spatial_t_end, tuple(args.grids), out, args.layout)
    print(f"wrote CSV and PNG files into {out}")


if __name__ == "__main__":
    main()
