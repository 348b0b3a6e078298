"""The performance table: every figure a ratio measured in this one run.

1. **Matched accuracy on the default case** (c = 50, gamma = 2, n = 200,
   relaxation, t in [0, 10], the default staggered layout). Reference: IDA at
   rtol 1e-11. Each method runs a short ladder of tolerances; its CPU time
   at a final-time error of 1e-6 (max_x |R(x, 10) - R_ref(x, 10)|) is
   interpolated log-log between the two runs that bracket 1e-6 (and the same
   for the L2 error over the outputs every 0.1, sqrt(mean (R - R_ref)^2)):
   - this project's IDA (analytic banded Jacobian), rtol 1e-5 ... 1e-8;
   - scipy.integrate.solve_ivp BDF and Radau on the ODE form
     (``artery_dae/studies/ode_form.py``, with the exact dense ODE Jacobian: the ODE Jacobian is
     not sparse, so a sparsity pattern cannot help);
   - the trapezoidal rule at dt = 1e-3 (its own error, and IDA's time at that
     error).
   CPU seconds of the solve (``time.process_time``; medians of ``--repeats``
   for runs under 10 s).
2. **scikit-sundae's default configuration** (dense matrix, SUNDIALS'
   difference-quotient Jacobian) on the same case, with a wall-clock cap:
   ``bench_ida.py`` part 1-2 (it reports where the capped run got to, a lower
   bound of the speed-up and the speed-up on the horizon it did complete).
3. **Cost per step and memory from n = 200 to n = 12800**: ``bench_ida.py``
   part 3 (fresh processes, K steps each, sparse solver).

Writes ``validation/out/bench.csv`` (parts 2-3 in bench_ida's long format go
to ``validation/out/bench_ida.csv``).

Run: ``python -m validation.bench [--repeats 3] [--dense-max-wall 300] [--skip-scaling]``.
"""

from __future__ import annotations

import argparse
import csv
import time
from pathlib import Path

import numpy as np
from scipy.integrate import solve_ivp

from artery_dae import (  # noqa: E402
    GridParameters,
    IDAOptions,
    PhysicalParameters,
    TrapezoidOptions,
    build_problem,
    solve_ida,
    solve_trapezoid,
)
from artery_dae.studies.ode_form import OdeForm
from validation import bench_ida
from validation.work_precision import timed

OUT = Path(__file__).parent / "out"
TARGET = 1e-6
T_END = 10.0


def at_target(points: list[tuple[float, float]], target: float = TARGET) -> tuple[float, str]:
    """CPU time at error ``target`` from (error, cpu) points, log-log between brackets."""
    pts = sorted(points)
    for (e1, c1), (e2, c2) in zip(pts, pts[1:], strict=False):
        if e1 <= target <= e2:
            w = np.log(target / e1) / np.log(e2 / e1)
            return float(np.exp(np.log(c1) + w * (np.log(c2) - np.log(c1)))), "interpolated"
    good = [c for e, c in pts if e <= target]
    if good:
        return min(good), "upper bound (no point above the target)"
    return float("nan"), "not reached"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--dense-max-wall", type=float, default=300.0)
    parser.add_argument("--skip-dense", action="store_true")
    parser.add_argument("--skip-scaling", action="store_true")
    parser.add_argument("--sizes", type=bench_ida.parse_sizes,
                        default=list(bench_ida.DEFAULT_SIZES))
    parser.add_argument("--steps", type=int, default=bench_ida.DEFAULT_STEPS)
    args = parser.parse_args()
    OUT.mkdir(parents=True, exist_ok=True)
    print(f"bench.py on {bench_ida.platform.node()}, load average {bench_ida.load_average()}")
    print(bench_ida.versions())
    physics = PhysicalParameters(c=50.0, gamma=2.0)
    problem = build_problem(physics, GridParameters(n=200))
    t_eval = np.linspace(0.0, T_END, 101)
    t0 = time.perf_counter()
    ref = solve_ida(problem, T_END, IDAOptions(rtol=1e-11, atol=1e-13), t_eval=t_eval).R
    print(f"reference IDA rtol 1e-11: {time.perf_counter() - t0:.1f} s")
    rows, curves, curves_l2 = [], {}, {}

    def point(method: str, setting: float, run) -> None:
        (R, steps), cpu, _ = timed(run, args.repeats)
        err, l2 = errors(R, ref)
        rows.append({"method": method, "setting": setting, "cpu_s": cpu, "steps": steps,
                     "final_error": err, "l2_error": l2})
        curves.setdefault(method, []).append((err, cpu))
        curves_l2.setdefault(method, []).append((l2, cpu))
        print(f"  {method:18s} {setting:8.1e}: {cpu:8.2f} s CPU, {steps:7d} steps/evals, "
              f"final error {err:.2e}, L2 error {l2:.2e}", flush=True)

    print("1. matched accuracy (final-time error of R)")
    for rtol in (1e-2, 1e-3, 1e-4, 1e-5, 1e-6, 1e-7):
        def ida(rtol=rtol):
            sol = solve_ida(problem, T_END, IDAOptions(rtol=rtol, atol=rtol * 1e-2),
                            t_eval=t_eval)
            return sol.R, sol.stats["steps"]
        point("IDA", rtol, ida)
    ode = OdeForm(problem)
    for method, rtols in (("BDF", (1e-2, 1e-3, 1e-4, 1e-5)), ("Radau", (1e-2, 1e-3, 1e-4))):
        for rtol in rtols:
            def ivp(method=method, rtol=rtol):
                r = solve_ivp(ode.f, (0.0, T_END), ode.x0, method=method, rtol=rtol,
                              atol=rtol * 1e-2, jac=ode.jac, t_eval=t_eval)
                if r.status != 0:
                    raise RuntimeError(f"solve_ivp {method} failed: {r.message}")
                R = ode.radius(r.t, r.y)
                return R, int(r.nfev)
            point(f"solve_ivp {method}", rtol, ivp)

    def trap():
        sol = solve_trapezoid(problem, T_END, TrapezoidOptions(dt=1e-3), t_eval=t_eval)
        return sol.R, sol.stats["steps"]
    point("trapezoid", 1e-3, trap)

    table = []
    for label, cv in (("final-time error", curves), ("L2 error over t", curves_l2)):
        ida_t, how = at_target(cv["IDA"])
        print(f"\nat {label} {TARGET:g}: IDA {ida_t:.3f} s ({how})")
        table.append((label, "IDA", ida_t, how, 1.0))
        peers = []
        for method in ("solve_ivp BDF", "solve_ivp Radau"):
            t, h = at_target(cv[method])
            peers.append((t, method))
            table.append((label, method, t, h, t / ida_t))
            print(f"  {method}: {t:.2f} s ({h}); {t / ida_t:.0f} times IDA's")
        t_best, best = min(peers)
        print(f"  the better peer, {best}, takes {t_best / ida_t:.0f} times IDA's CPU time "
              f"(goal >= 10: {'met' if t_best / ida_t >= 10 else 'NOT met'})")
        e_trap, c_trap = cv["trapezoid"][0]
        ida_at_trap, h = at_target(cv["IDA"], e_trap)
        print(f"  trapezoid dt = 1e-3: error {e_trap:.2e} in {c_trap:.2f} s; IDA at that "
              f"error {ida_at_trap:.3f} s ({h}): ratio {c_trap / ida_at_trap:.0f}")
        table.append((label, "trapezoid dt 1e-3 vs IDA at its error", c_trap, h,
                      c_trap / ida_at_trap))
    with open(OUT / "bench.csv", "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=["method", "setting", "cpu_s", "steps",
                                           "final_error", "l2_error"])
        w.writeheader()
        w.writerows(rows)
        fh.write("\n# at error 1e-6: measure, method, cpu_s, how, ratio to IDA\n")
        for label, method, t, h, ratio in table:
            fh.write(f"# {label}, {method}, {t:.4g}, {h}, {ratio:.4g}\n")

    # Parts 2 and 3: bench_ida's dense finite-difference comparison and scaling study.
    ns = argparse.Namespace(t_end=T_END, repeats=args.repeats, skip_dense=args.skip_dense,
                            dense_max_wall=args.dense_max_wall, sizes=args.sizes,
                            steps=args.steps)
    rec = bench_ida.Recorder()
    errors: list[str] = []
    bench_ida.default_case_section(ns, rec)
    if not args.skip_scaling:
        bench_ida.scaling_section(ns, rec, errors)
    for msg in errors:
        print("child: " + msg)
    rec.write(bench_ida.OUT_CSV)
    print(f"wrote {OUT / 'bench.csv'} and {bench_ida.OUT_CSV}")


if __name__ == "__main__":
    main()
