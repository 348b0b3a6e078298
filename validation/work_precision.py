"""Work-precision diagrams: error against CPU time for every integrator, per case and layout.

Cases (``--cases``; the names say case, layout):

- ``default-staggered``: the default relaxation run (c = 50, gamma = 2, n = 200,
  t in [0, 10]) in the default layout;
- ``stiff-staggered``: c = 1000 (stiffer wall, faster waves: St* = 27), on
  t in [0, 1];
- ``default-paper``, ``stiff-paper``: the same two in the paper's layout, on
  t in [0, 1] (the paper's layout needs ~17 000 IDA steps per unit time at
  n = 200, so its reference at rtol 1e-11 on [0, 10] would take hours).

Methods:

- IDA (this project: analytic banded Jacobian) at rtol = 1e-3 ... 1e-10
  (atol = rtol / 100; down to 10 times the reference's rtol), with
  max_order 5 and with max_order 2;
- the trapezoidal rule at dt = 8e-3 ... 1.25e-4 (halving);
- scipy.integrate.solve_ivp, BDF and Radau, on the same semi-discrete model
  written as an ODE (``artery_dae/studies/ode_form.py``) with its exact dense Jacobian (the ODE
  Jacobian is not sparse, see there), rtol = 1e-3 ... 1e-7, atol = rtol / 100;
  staggered layout only (on the paper's layout a single run would take tens of
  minutes: its stiff undamped modes force ~17 000 steps per unit time).

Reference: IDA at rtol 1e-11 (atol 1e-13) on the same grid; 1e-10 at c = 1000,
where rtol 1e-11 meets the round-off of the residual (tensions of order
c e^Q) and IDA's step collapses (5 million steps to t = 0.69). Checked against
the Richardson extrapolation (4 R_(dt/2) - R_dt) / 3 of the two finest
trapezoid runs (the difference is printed and written).

Errors, in R at all nodes, as SciML's work-precision diagrams do with two
measures: the final-time error max_x |R(x, T) - R_ref(x, T)| and the L2 error
over the output times, sqrt(mean over t and x of (R - R_ref)^2), with outputs
every 0.1 (0.01 on [0, 1]). CPU time is ``time.process_time`` of the solve
(the problem set-up excluded), the median of ``--repeat`` runs for runs below
10 s, one run above. Runs have a wall limit (``--max-wall``); a run that hits
it or fails is recorded with its reason and drawn as missing.

Writes, per case, ``validation/out/work_precision_{case}.png`` (both error
measures against CPU time, and correct digits -log10(error) against CPU
time) and ``work_precision.csv`` (every point of every case).

Run: ``python -m validation.work_precision [--cases default-staggered ...] [--repeat 3]``.
"""

from __future__ import annotations

import argparse
import csv
import statistics
import time
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from scipy.integrate import solve_ivp  # noqa: E402

from artery_dae import (  # noqa: E402
    GridParameters,
    IDAOptions,
    PhysicalParameters,
    SolverFailure,
    TrapezoidOptions,
    build_problem,
    solve_ida,
    solve_trapezoid,
)
from artery_dae.studies.ode_form import OdeForm

OUT = Path(__file__).parent / "out"
#: name -> (c, layout, t_end, rtol of the reference)
CASES = {
    "default-staggered": (50.0, "staggered", 10.0, 1e-11),
    "stiff-staggered": (1000.0, "staggered", 1.0, 1e-10),
    "default-paper": (50.0, "paper", 1.0, 1e-11),
    "stiff-paper": (1000.0, "paper", 1.0, 1e-10),
}
IDA_RTOLS = (1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10)
TRAP_DTS = (8e-3, 4e-3, 2e-3, 1e-3, 5e-4, 2.5e-4, 1.25e-4)
IVP_RTOLS = (1e-3, 1e-4, 1e-5, 1e-6, 1e-7)
FIELDS = ("case", "layout", "c", "t_end", "method", "setting", "status", "reason", "cpu_s",
          "cpu_runs", "steps", "final_error", "l2_error")


def errors(R: np.ndarray, R_ref: np.ndarray) -> tuple[float, float]:
    """Final-time max error and L2 error over the output times, of R at all nodes."""
    return float(np.max(np.abs(R[-1] - R_ref[-1]))), float(np.sqrt(np.mean((R - R_ref) ** 2)))


def timed(run, repeat: int):
    """(result, median CPU seconds, all CPU seconds): repeated only when a run is short."""
    cpu = []
    result = None
    for k in range(repeat):
        t0 = time.process_time()
        result = run()
        cpu.append(time.process_time() - t0)
        if k == 0 and cpu[0] > 10.0:
            break
    return result, statistics.median(cpu), cpu


def run_case(name: str, repeat: int, max_wall: float, rows: list[dict]) -> None:
    c, layout, t_end, ref_rtol = CASES[name]
    physics = PhysicalParameters(c=c, gamma=2.0)
    problem = build_problem(physics, GridParameters(n=200, layout=layout))
    dt_out = 0.1 if t_end >= 5 else 0.01
    t_eval = np.linspace(0.0, t_end, int(round(t_end / dt_out)) + 1)
    t0 = time.perf_counter()
    ref = solve_ida(problem, t_end, IDAOptions(rtol=ref_rtol, atol=ref_rtol * 1e-2),
                    t_eval=t_eval)
    print(f"[{name}] reference IDA rtol {ref_rtol:g}: {ref.stats['steps']} steps, "
          f"{time.perf_counter() - t0:.0f} s", flush=True)
    base = {"case": name, "layout": layout, "c": c, "t_end": t_end}

    def record(method: str, setting: float, fn) -> np.ndarray | None:
        try:
            (R, steps), cpu, runs = timed(fn, repeat)
        except SolverFailure as exc:
            rows.append({**base, "method": method, "setting": setting, "status": "failed",
                         "reason": exc.reason})
            print(f"[{name}] {method} {setting:g}: failed ({exc.reason})", flush=True)
            return None
        fe, l2 = errors(R, ref.R)
        rows.append({**base, "method": method, "setting": setting, "status": "ok", "reason": "",
                     "cpu_s": cpu, "cpu_runs": " ".join(f"{x:.3f}" for x in runs),
                     "steps": steps, "final_error": fe, "l2_error": l2})
        print(f"[{name}] {method} {setting:g}: {cpu:.2f} s, {steps} steps, final error "
              f"{fe:.2e}, L2 {l2:.2e}", flush=True)
        return R

    for order in (5, 2):
        for rtol in (r for r in IDA_RTOLS if r >= 10 * ref_rtol):
            opts = IDAOptions(rtol=rtol, atol=rtol * 1e-2, max_order=order, max_wall_s=max_wall)

            def ida_run(opts=opts):
                sol = solve_ida(problem, t_end, opts, t_eval=t_eval)
                return sol.R, sol.stats["steps"]

            record(f"IDA order {order}", rtol, ida_run)
    trap = {}
    for dt in TRAP_DTS:
        opts = TrapezoidOptions(dt=dt, max_wall_s=max_wall)

        def trap_run(opts=opts):
            sol = solve_trapezoid(problem, t_end, opts, t_eval=t_eval)
            return sol.R, sol.stats["steps"]

        trap[dt] = record("trapezoid", dt, trap_run)
    fine, finer = trap.get(TRAP_DTS[-2]), trap.get(TRAP_DTS[-1])
    if fine is not None and finer is not None:
        rich = (4.0 * finer - fine) / 3.0
        fe, l2 = errors(rich, ref.R)
        rows.append({**base, "method": "reference check: Richardson trapezoid",
                     "setting": TRAP_DTS[-1], "status": "ok", "reason": "",
                     "final_error": fe, "l2_error": l2})
        print(f"[{name}] reference against Richardson-extrapolated trapezoid "
              f"(dt = {TRAP_DTS[-2]:g}, {TRAP_DTS[-1]:g}): final {fe:.2e}, L2 {l2:.2e}",
              flush=True)
    if layout != "staggered":
        return
    ode = OdeForm(problem)
    for method in ("BDF", "Radau"):
        for rtol in IVP_RTOLS:
            def ivp_run(method=method, rtol=rtol):
                start = time.perf_counter()
                r = solve_ivp(ode.f, (0.0, t_end), ode.x0, method=method, rtol=rtol,
                              atol=rtol * 1e-2, jac=ode.jac, t_eval=t_eval)
                if r.status != 0:
                    raise SolverFailure(r.message, None, float("nan"), {})
                if time.perf_counter() - start > max_wall:
                    raise SolverFailure(f"over the wall limit {max_wall:g} s", None,
                                        float("nan"), {})
                R = ode.radius(r.t, r.y)
                return R, int(r.nfev)  # solve_ivp counts no steps: f evaluations

            record(f"solve_ivp {method}", rtol, ivp_run)


def plot_case(name: str, rows: list[dict]) -> None:
    pts = [r for r in rows if r["case"] == name and r["status"] == "ok" and r.get("cpu_s")]
    methods = sorted({r["method"] for r in pts}, key=lambda m: (not m.startswith("IDA"), m))
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.5), layout="constrained")
    for m in methods:
        sel = sorted((r for r in pts if r["method"] == m), key=lambda r: r["cpu_s"])
        cpu = [r["cpu_s"] for r in sel]
        axes[0].loglog(cpu, [r["final_error"] for r in sel], "o-", ms=4, label=m)
        axes[1].loglog(cpu, [r["l2_error"] for r in sel], "o-", ms=4, label=m)
        axes[2].semilogx(cpu, [-np.log10(r["final_error"]) for r in sel], "o-", ms=4, label=m)
    c, layout, t_end, _ = CASES[name]
    axes[0].set_ylabel("final-time error max_x |R - R_ref|")
    axes[1].set_ylabel("L2 error of R over the output times")
    axes[2].set_ylabel("correct digits (final time)")
    for ax in axes:
        ax.set_xlabel("CPU seconds")
        ax.grid(True, which="both", lw=0.3)
    axes[0].legend(fontsize=8)
    fig.suptitle(f"{name}: c = {c:g}, gamma = 2, n = 200, t in [0, {t_end:g}], "
                 f"{layout} layout")
    fig.savefig(OUT / f"work_precision_{name}.png", dpi=110)
    plt.close(fig)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cases", nargs="+", default=list(CASES), choices=list(CASES))
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--max-wall", type=float, default=400.0,
                        help="wall-clock limit of one run, s")
    parser.add_argument("--csv", type=Path, default=OUT / "work_precision.csv",
                        help="CSV of all points (rows of other cases in it are kept)")
    args = parser.parse_args()
    OUT.mkdir(parents=True, exist_ok=True)
    path = args.csv
    rows: list[dict] = []
    if path.exists():  # keep the points of the cases not rerun
        with open(path, newline="") as fh:
            for r in csv.DictReader(fh):
                if r["case"] not in args.cases:
                    for key in ("c", "t_end", "setting", "cpu_s", "final_error", "l2_error"):
                        r[key] = float(r[key]) if r.get(key) not in (None, "") else None
                    rows.append(r)
    for name in args.cases:
        run_case(name, args.repeat, args.max_wall, rows)
        plot_case(name, rows)
        with open(path, "w", newline="") as fh:
            w = csv.DictWriter(fh, fieldnames=FIELDS, extrasaction="ignore")
            w.writeheader()
            w.writerows(rows)
    print(f"wrote {path} and work_precision_*.png into {OUT}")


if __name__ == "__main__":
    main()
