"""IDA against the paper's trapezoidal rule on the same residual, one case.

Runs a relaxation case (default: the package's, c = 50, gamma = 2, n = 200,
the staggered layout, t in [0, 10]; docs/solvers.md measured ``--layout paper``)
with IDA at a tight tolerance (rtol 1e-9, the reference) and with the
trapezoidal rule at dt and dt/2, and reports:

* the largest difference of R(1, t) and p(1, t) over the run, for each dt,
  and the ratio between the two (second order: 4);
* run times, steps and Newton statistics of every run.

Writes ``validation/out/compare_ida_trapezoid.png`` (R(1, t) and p(1, t)
overlaid, and their differences over time) and ``.csv`` (the time series).

Run: ``python -m validation.compare_ida_trapezoid [--n 200] [--t-end 10] [--dt 1e-3]``.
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

from artery_dae import RunSpec  # noqa: E402
from artery_dae.layouts import LAYOUTS  # noqa: E402
from artery_dae.run import build_run


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--c", type=float, default=50.0)
    parser.add_argument("--gamma", type=float, default=2.0)
    parser.add_argument("--n", type=int, default=200)
    parser.add_argument("--layout", choices=tuple(LAYOUTS), default=RunSpec().layout,
                        help="grid layout (docs/solvers.md measured the paper's)")
    parser.add_argument("--t-end", type=float, default=10.0)
    parser.add_argument("--dt", type=float, default=1e-3, help="trapezoid step (and dt/2)")
    parser.add_argument("--rtol", type=float, default=1e-9, help="IDA reference tolerance")
    parser.add_argument("--dt-out", type=float, default=0.01)
    parser.add_argument("--out", default=str(Path(__file__).parent / "out"))
    args = parser.parse_args()
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)

    spec = RunSpec(c=args.c, gamma=args.gamma, n=args.n, layout=args.layout,
                   t_end=args.t_end, dt_out=args.dt_out, rtol=args.rtol, atol=args.rtol * 1e-2)
    problem = build_run(spec).problem()
    t0 = time.perf_counter()
    ida = build_run(spec).integrate(problem)
    ida_s = time.perf_counter() - t0
    runs = {}
    for dt in (args.dt, args.dt / 2):
        t0 = time.perf_counter()
        trap = build_run(spec.replace(method="trapezoid", dt=dt, rtol=RunSpec().rtol,
                                      atol=RunSpec().atol))
        runs[dt] = (trap.integrate(problem), time.perf_counter() - t0)

    print(f"case {spec.label()}; one run each, wall times on a shared machine")
    print(f"IDA rtol {args.rtol:g}: {ida.stats['steps']} steps, "
          f"{ida.stats['residual_evals']} residuals, {ida.stats['jacobian_evals']} Jacobians, "
          f"{ida_s:.1f} s")
    err = {}
    for dt, (sol, secs) in runs.items():
        dR = np.abs(sol.R_mid - ida.R_mid)
        dp = np.abs(sol.p_mid - ida.p_mid)
        err[dt] = (dR.max(), dp.max(), np.abs(sol.R - ida.R).max())
        st = sol.stats
        print(f"trapezoid dt {dt:g}: {st['steps']} steps, {st['nonlinear_iters']} Newton "
              f"iterations, {st['jacobian_evals']} factorisations, {st['backtracks']} backtracks, "
              f"{st['nonlinear_conv_failures']} Newton failures, {secs:.1f} s")
        print(f"  max |R(1,t) - R_IDA(1,t)| = {dR.max():.3e} (at t = {sol.t[dR.argmax()]:.3g}); "
              f"max |p(1,t) - p_IDA(1,t)| = {dp.max():.3e}; max over x, t of |dR| = "
              f"{err[dt][2]:.3e}")
    (e1, e2) = (err[args.dt], err[args.dt / 2])
    print(f"halving dt divides max |dR(1,t)| by {e1[0] / e2[0]:.2f}, max |dp(1,t)| by "
          f"{e1[1] / e2[1]:.2f}, max over x, t |dR| by {e1[2] / e2[2]:.2f} (second order: 4)")
    print(f"speed: trapezoid dt {args.dt:g} took {runs[args.dt][1] / ida_s:.3f} of the IDA "
          f"reference run's wall time")

    trap = runs[args.dt][0]
    fig, axes = plt.subplots(3, 1, figsize=(8, 9), sharex=True, layout="constrained")
    axes[0].plot(ida.t, ida.R_mid, lw=1.6, label=f"IDA rtol {args.rtol:g}")
    axes[0].plot(trap.t, trap.R_mid, "--", lw=1.0, label=f"trapezoid dt {args.dt:g}")
    axes[0].set_ylabel("R(1, t)")
    axes[0].legend()
    axes[1].plot(ida.t, ida.p_mid, lw=1.6, label="IDA")
    axes[1].plot(trap.t, trap.p_mid, "--", lw=1.0, label="trapezoid")
    axes[1].set_ylabel("p(1, t)")
    for dt, (sol, _) in runs.items():
        axes[2].semilogy(sol.t[1:], np.abs(sol.R_mid - ida.R_mid)[1:] + 1e-16,
                         label=f"|R - R_IDA|, dt {dt:g}")
        axes[2].semilogy(sol.t[1:], np.abs(sol.p_mid - ida.p_mid)[1:] + 1e-16, alpha=0.6,
                         label=f"|p - p_IDA|, dt {dt:g}")
    axes[2].set_ylabel("difference at x = 1")
    axes[2].set_xlabel("t")
    axes[2].legend(fontsize=8, ncol=2)
    fig.suptitle(f"IDA against the trapezoidal rule, {spec.label()}", fontsize=10)
    fig.savefig(out / "compare_ida_trapezoid.png", dpi=120)
    plt.close(fig)
    with open(out / "compare_ida_trapezoid.csv", "w", newline="") as fh:
        w = csv.writer(fh)
        dts = list(runs)
        w.writerow(["t", "R_mid_ida", "p_mid_ida", *[f"R_mid_trap_dt{dt:g}" for dt in dts],
                    *[f"p_mid_trap_dt{dt:g}" for dt in dts]])
        for k, t in enumerate(ida.t):
            w.writerow([t, ida.R_mid[k], ida.p_mid[k], *[runs[dt][0].R_mid[k] for dt in dts],
                        *[runs[dt][0].p_mid[k] for dt in dts]])
    print(f"wrote {out / 'compare_ida_trapezoid.png'} and {out / 'compare_ida_trapezoid.csv'}")


if __name__ == "__main__":
    main()
