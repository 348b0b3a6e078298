"""Benchmark of the IDA integrator of ``artery_dae``: speed, cost per step and memory.

What is measured, in one run (every printed number comes from this run):

1. **Our solver on the default case** (c = 50, gamma = 2, n = 200, relaxation,
   t in [0, t_end], t_end = 10 unless ``--t-end``; rtol = 1e-6, atol = 1e-8):
   IDA with the analytic Jacobian and the band linear solver.  Wall time, CPU
   time, steps and residual evaluations; median wall/CPU time over
   ``--repeats`` runs (each on a freshly built problem).
2. **The same case with scikit-sundae's default configuration**: dense matrix,
   SUNDIALS' difference-quotient Jacobian (``linear_solver="dense",
   jacobian="finite-difference"``), same tolerances and output times, run once
   (it is expensive).  Its residual evaluations include the N evaluations of
   every difference-quotient Jacobian.  Reported: wall/CPU time, steps,
   residual evaluations, the speed-up (dense wall time / our median wall time),
   the final R(L/2) of both runs and their difference.  The dense run has a
   wall-clock cap (``--dense-max-wall``); if the cap stops it, the script says
   so, reports where it got to, a *lower bound* on the speed-up (the time spent
   without finishing / our time for the whole run) and the speed-up on the
   interval the dense run did complete (our solver re-run to the same time).
3. **Cost per step and memory against n** (``--sizes``, default 200, 800, 3200,
   12800): every measurement runs in a fresh Python process (this script with a
   hidden ``--child`` flag) that builds the problem and takes exactly K steps
   (``--steps``, the step budget ``max_steps`` = K; the resulting
   ``SolverFailure`` carries the statistics).  The same K at every n, so the
   wall time per step is comparable; it includes IDA's own set-up (solver
   construction, sparsity pattern), so the runs are repeated with 4K steps as a
   check, and the marginal cost (T(4K) - T(K)) / 3K is reported too.  The
   sparse linear solver (SuperLU_MT) is used at every n for a like-for-like
   comparison; the band solver is also run for n <= 800 for reference.  The
   problem set-up time (``build_problem``) is reported separately.  Memory: the
   child reads ``/proc/self/status``; peak RSS growth = VmHWM after the solve
   minus VmRSS just before ``build_problem`` (after all imports); the absolute
   peak RSS (VmHWM) is reported as well.  Medians over ``--repeats`` processes;
   the repeats are interleaved over n so that slow phases of the machine hit all
   sizes alike.  Goal: for every 4x in n, cost-per-step ratio <= 4.5 and
   memory-growth ratio <= 4.5 (no worse than linear in n); for other size
   factors f the limit is 4.5 f / 4.

All numbers are also written, one per row, to ``validation/out/bench_ida.csv``.
The machine this is meant for is shared and noisy (2 cores): wall times can
vary by tens of per cent between runs; CPU times are printed alongside.

Run ``python -m validation.bench_ida --help`` for the options.
"""

from __future__ import annotations

import argparse
import csv
import json
import os
import platform
import statistics
import subprocess
import sys
import time
from collections.abc import Sequence
from datetime import datetime
from importlib import metadata
from pathlib import Path
from typing import Any

import numpy as np

from artery_dae import (
    GridParameters,
    IDAOptions,
    PhysicalParameters,
    SolverFailure,
    build_problem,
    solve_ida,
)

C = 50.0
GAMMA = 2.0
N_DEFAULT = 200
RTOL = 1e-6
ATOL = 1e-8
T_END_DEFAULT = 10.0
DT_OUT = 0.01
DEFAULT_SIZES = (200, 800, 3200, 12800)
DEFAULT_STEPS = 500
CHECK_FACTOR = 4  # the set-up check runs CHECK_FACTOR * K steps
BAND_REFERENCE_MAX_N = 800
RATIO_GOAL_PER_4X = 4.5
#: R_mid of the two default-case runs "agree to ~tolerance" if they differ by at most this
#: many rtol (global errors accumulate over ~1e5 steps; the local tolerance is rtol).
AGREEMENT_RTOLS = 100.0
DENSE_MAX_WALL_DEFAULT = 600.0
CHILD_T_END = 10.0  # far beyond what K steps reach at any n: the step budget stops the run
CHILD_TIMEOUT_S = 3600.0
CHILD_MARKER = "BENCH_IDA_CHILD_RESULT "
OUT_CSV = Path(__file__).resolve().parent / "out" / "bench_ida.csv"

CSV_FIELDS = (
    "section", "run", "n", "linear_solver", "jacobian", "t_end", "steps_requested", "repeat",
    "quantity", "value", "unit",
)


# --------------------------------------------------------------------------- helpers
def status_kib(field: str) -> int:
    """One memory field of ``/proc/self/status`` (e.g. "VmRSS", "VmHWM") in KiB.

    Parameters
    ----------
    field : str
        Field name without the colon.

    Returns
    -------
    int
        The value in KiB.
    """
    with open("/proc/self/status", encoding="ascii") as fh:
        for line in fh:
            if line.startswith(field + ":"):
                return int(line.split()[1])
    raise RuntimeError(f"{field} not found in /proc/self/status")


def median(values: Sequence[float]) -> float:
    """Median of a non-empty sequence, NaN if it is empty."""
    return float(statistics.median(values)) if values else float("nan")


def ratio(num: float, den: float) -> float:
    """num / den, NaN when either is missing or den is not positive."""
    if not (np.isfinite(num) and np.isfinite(den)) or den <= 0.0:
        return float("nan")
    return num / den


def fmt(value: float, spec: str = ".3g") -> str:
    """Format a number, "n/a" for NaN."""
    return "n/a" if not np.isfinite(value) else format(value, spec)


def verdict(ok: bool | None) -> str:
    """The goal wording of the report."""
    if ok is None:
        return "goal NOT evaluated (missing data)"
    return "goal met" if ok else "goal NOT met"


def dt_out_for(t_end: float) -> float:
    """Output spacing: 0.01 as in the default case, at most t_end / 10 for short runs."""
    return min(DT_OUT, t_end / 10.0)


def versions() -> str:
    """Versions of the interpreter and of the numerical packages."""
    parts = [f"python {platform.python_version()}"]
    for pkg in ("numpy", "scipy", "scikit-sundae", "artery_dae"):
        try:
            parts.append(f"{pkg} {metadata.version(pkg)}")
        except metadata.PackageNotFoundError:
            parts.append(f"{pkg} ?")
    return ", ".join(parts)


def load_average() -> str:
    """The 1/5/15-minute load average, as text."""
    try:
        return "/".join(f"{x:.2f}" for x in os.getloadavg())
    except OSError:
        return "n/a"


class Recorder:
    """Collects every number as one CSV row (long format)."""

    def __init__(self) -> None:
        self.rows: list[dict[str, Any]] = []

    def add(self, section: str, run: str, quantity: str, value: Any, unit: str = "",
            **keys: Any) -> None:
        """Record one number; ``keys`` fill the other columns of :data:`CSV_FIELDS`."""
        row = {field: "" for field in CSV_FIELDS}
        row.update(section=section, run=run, quantity=quantity, unit=unit)
        if isinstance(value, float):
            value = "nan" if not np.isfinite(value) else repr(value)
        row["value"] = value
        for key, val in keys.items():
            if key not in row:
                raise KeyError(key)
            row[key] = val
        self.rows.append(row)

    def write(self, path: Path) -> None:
        """Write the rows to ``path``, creating its folder."""
        path.parent.mkdir(parents=True, exist_ok=True)
        with open(path, "w", newline="", encoding="utf-8") as fh:
            writer = csv.DictWriter(fh, fieldnames=CSV_FIELDS)
            writer.writeheader()
            writer.writerows(self.rows)


def progress(message: str) -> None:
    """Progress line on stderr (the report itself goes to stdout)."""
    print(f"[bench_ida {time.strftime('%H:%M:%S')}] {message}", file=sys.stderr, flush=True)


# --------------------------------------------------------------------------- child
def run_child(n: int, linear_solver: str, steps: int) -> dict[str, Any]:
    """Build the default problem at n cells and take exactly ``steps`` IDA steps.

    Runs inside a fresh process (``--child``); all imports are done before the
    baseline memory is read.

    Parameters
    ----------
    n : int
        Number of cells.
    linear_solver : str
        "sparse" or "band" (analytic Jacobian in both cases).
    steps : int
        Step budget; the run stops with ``SolverFailure`` after this many steps.

    Returns
    -------
    dict
        Timings, solver statistics and memory figures (KiB).
    """
    rss_before = status_kib("VmRSS")
    hwm_before = status_kib("VmHWM")
    t0 = time.perf_counter()
    problem = build_problem(PhysicalParameters(c=C, gamma=GAMMA), GridParameters(n=n))
    build_s = time.perf_counter() - t0
    rss_built = status_kib("VmRSS")
    hwm_built = status_kib("VmHWM")
    options = IDAOptions(rtol=RTOL, atol=ATOL, linear_solver=linear_solver,
                         jacobian="analytic", max_steps=steps)
    try:
        sol = solve_ida(problem, CHILD_T_END, options, t_eval=[0.0, CHILD_T_END])
        stats, status, used = sol.stats, "reached t_end", sol.options["linear_solver_used"]
    except SolverFailure as exc:
        stats, status = exc.stats, exc.reason
        used = exc.partial.options.get("linear_solver_used", linear_solver)
    hwm_end = status_kib("VmHWM")
    rss_end = status_kib("VmRSS")
    return {
        "n": n,
        "size": int(problem.model.size),
        "nnz": int(problem.model.nnz),
        "linear_solver": used,
        "steps_requested": steps,
        "status": status,
        "budget_exhausted": status.startswith("step budget"),
        "build_s": build_s,
        **{key: stats[key] for key in (
            "steps", "residual_evals", "jacobian_evals", "nonlinear_iters",
            "nonlinear_conv_failures", "error_test_failures", "cpu_s", "wall_s", "t_reached",
        )},
        "rss_before_kib": rss_before,
        "hwm_before_kib": hwm_before,
        "rss_after_build_kib": rss_built,
        "hwm_after_build_kib": hwm_built,
        "hwm_end_kib": hwm_end,
        "rss_end_kib": rss_end,
        "growth_kib": hwm_end - rss_before,
    }


def spawn_child(n: int, linear_solver: str, steps: int) -> tuple[dict[str, Any] | None, str]:
    """Run :func:`run_child` in a fresh interpreter.

    Returns
    -------
    result, stderr : the child's result (None if it failed) and its stderr text.
    """
    cmd = [sys.executable, str(Path(__file__).resolve()), "--child", str(n),
           "--child-solver", linear_solver, "--child-steps", str(steps)]
    try:
        proc = subprocess.run(cmd, capture_output=True, text=True, timeout=CHILD_TIMEOUT_S,
                              check=False)
    except subprocess.TimeoutExpired as exc:
        return None, f"child timed out after {exc.timeout:g} s"
    result = None
    for line in proc.stdout.splitlines():
        if line.startswith(CHILD_MARKER):
            result = json.loads(line[len(CHILD_MARKER):])
    err = proc.stderr.strip()
    if proc.returncode != 0 or result is None:
        err = f"child exit status {proc.returncode}\n{err}"
        result = None
    return result, err


# --------------------------------------------------------------------------- default case
def solve_default(t_end: float, linear_solver: str, jacobian: str,
                  max_wall_s: float | None = None) -> dict[str, Any]:
    """Build the default problem and integrate it to ``t_end``.

    Parameters
    ----------
    t_end : float
        Final time.
    linear_solver, jacobian : str
        IDA options.
    max_wall_s : float or None
        Wall-clock cap of the time stepping.

    Returns
    -------
    dict
        ``completed``, ``stats``, ``build_s``, ``t`` and ``R_mid`` (outputs reached),
        ``linear_solver_used`` and ``message``.
    """
    t0 = time.perf_counter()
    problem = build_problem(PhysicalParameters(c=C, gamma=GAMMA), GridParameters(n=N_DEFAULT))
    build_s = time.perf_counter() - t0
    options = IDAOptions(rtol=RTOL, atol=ATOL, linear_solver=linear_solver, jacobian=jacobian,
                         max_wall_s=max_wall_s)
    try:
        sol = solve_ida(problem, t_end, options, dt_out=dt_out_for(t_end))
        completed, message = True, sol.message
    except SolverFailure as exc:
        sol, completed, message = exc.partial, False, exc.reason
    return {
        "completed": completed,
        "message": message,
        "stats": dict(sol.stats),
        "build_s": build_s,
        "t": np.asarray(sol.t),
        "R_mid": np.asarray(sol.R_mid),
        "linear_solver_used": sol.options["linear_solver_used"],
    }


def record_run(rec: Recorder, section: str, run: str, res: dict[str, Any], t_end: float,
               jacobian: str, repeat: int | str) -> None:
    """Put the numbers of one default-case run into the CSV."""
    keys = dict(n=N_DEFAULT, linear_solver=res["linear_solver_used"], jacobian=jacobian,
                t_end=t_end, repeat=repeat)
    st = res["stats"]
    rec.add(section, run, "completed", int(res["completed"]), "bool", **keys)
    rec.add(section, run, "build_s", res["build_s"], "s", **keys)
    for q in ("wall_s", "cpu_s", "t_reached"):
        rec.add(section, run, q, float(st[q]), "s" if q != "t_reached" else "", **keys)
    for q in ("steps", "residual_evals", "jacobian_evals", "nonlinear_iters"):
        if st[q] is not None:  # None: not measurable with the difference-quotient Jacobian
            rec.add(section, run, q, int(st[q]), "count", **keys)
    if res["R_mid"].size:
        rec.add(section, run, "R_mid_final", float(res["R_mid"][-1]), "", **keys)
        rec.add(section, run, "t_last_output", float(res["t"][-1]), "", **keys)


def default_case_section(args: argparse.Namespace, rec: Recorder) -> None:
    """Parts 1 and 2: our solver and the dense finite-difference IDA on the default case."""
    t_end = args.t_end
    sec = "default_case"
    print("=" * 99)
    print(f"1-2. DEFAULT CASE: c = {C:g}, gamma = {GAMMA:g}, n = {N_DEFAULT}, relaxation, "
          f"rtol = {RTOL:g}, atol = {ATOL:g}")
    print(f"     t_end used = {t_end:g}  (default {T_END_DEFAULT:g}; --t-end shortens both "
          f"runs identically), output spacing {dt_out_for(t_end):g}")
    print("=" * 99)

    ours = []
    for r in range(args.repeats):
        progress(f"default case, ours (band, analytic), repeat {r + 1}/{args.repeats}")
        res = solve_default(t_end, "band", "analytic")
        record_run(rec, sec, "ours_band_analytic", res, t_end, "analytic", r + 1)
        ours.append(res)
    ok_runs = [res for res in ours if res["completed"]]
    for res in ours:
        if not res["completed"]:
            print(f"  ours FAILED: {res['message']} (t reached {res['stats']['t_reached']:.6g})")
    ours_wall = median([res["stats"]["wall_s"] for res in ok_runs])
    ours_cpu = median([res["stats"]["cpu_s"] for res in ok_runs])
    rec.add(sec, "ours_band_analytic", "wall_s", ours_wall, "s", n=N_DEFAULT,
            linear_solver="band", jacobian="analytic", t_end=t_end, repeat="median")
    rec.add(sec, "ours_band_analytic", "cpu_s", ours_cpu, "s", n=N_DEFAULT,
            linear_solver="band", jacobian="analytic", t_end=t_end, repeat="median")
    if ok_runs:
        first = ok_runs[0]
        st = first["stats"]
        counts = {(res["stats"]["steps"], res["stats"]["residual_evals"]) for res in ok_runs}
        print(f"1. Ours (IDA, analytic Jacobian, linear solver used: "
              f"{first['linear_solver_used']}), {len(ok_runs)} run(s):")
        print(f"   wall time  {ours_wall:9.4g} s (median; runs: "
              + ", ".join(f"{res['stats']['wall_s']:.4g}" for res in ok_runs) + ")")
        print(f"   CPU time   {ours_cpu:9.4g} s (median)")
        print(f"   steps      {st['steps']:9d}    residual evals {st['residual_evals']:9d}    "
              f"Jacobian evals {st['jacobian_evals']:6d}")
        print(f"   error-test failures {st['error_test_failures']}, Newton convergence "
              f"failures {st['nonlinear_conv_failures']} (inferred by the driver)")
        if len(counts) > 1:
            print(f"   NOTE: step/residual counts differ between repeats: {sorted(counts)}")
        print(f"   set-up (build_problem) {first['build_s']:.3f} s, not included above")
        print(f"   final R_mid = R(L/2, {first['t'][-1]:g}) = {first['R_mid'][-1]:.10f}")
    print()

    if args.skip_dense:
        print("2. Dense finite-difference run skipped (--skip-dense).")
        print()
        return
    cap = args.dense_max_wall if args.dense_max_wall > 0 else None
    progress(f"default case, scikit-sundae default (dense, finite-difference), cap "
             f"{'none' if cap is None else f'{cap:g} s'}")
    dense = solve_default(t_end, "dense", "finite-difference", max_wall_s=cap)
    record_run(rec, sec, "sksundae_default_dense_fd", dense, t_end, "finite-difference", 1)
    dst = dense["stats"]
    print("2. scikit-sundae default: IDA, dense matrix, SUNDIALS difference-quotient "
          f"Jacobian (linear solver used: {dense['linear_solver_used']}), 1 run:")
    state = "completed" if dense["completed"] else f"STOPPED: {dense['message']}"
    print(f"   {state}")
    print(f"   wall time  {dst['wall_s']:9.4g} s    CPU time {dst['cpu_s']:9.4g} s")
    print(f"   steps      {dst['steps']:9d}    residual evals {dst['residual_evals']:9d} "
          "(incl. the N per difference-quotient Jacobian)")
    if dst.get("jacobian_evals") is not None:
        print(f"   Jacobian evals {dst['jacobian_evals']} (scikit-sundae's count); Newton and "
              "failure counts are not measurable with this Jacobian")
    print(f"   t reached  {dst['t_reached']:.6g} of t_end = {t_end:g}; mean step "
          f"{fmt(ratio(dst['t_reached'], dst['steps']))} (ours: "
          f"{fmt(ratio(t_end, ok_runs[0]['stats']['steps']) if ok_runs else float('nan'))})")
    if dst["steps"]:
        print(f"   residual evals per step: dense FD {dst['residual_evals'] / dst['steps']:.1f}, "
              + (f"ours {st['residual_evals'] / st['steps']:.2f}" if ok_runs else "ours n/a"))
    keys = dict(n=N_DEFAULT, t_end=t_end, repeat="derived")
    if dense["completed"] and ok_runs:
        speedup = ratio(dst["wall_s"], ours_wall)
        speedup_cpu = ratio(dst["cpu_s"], ours_cpu)
        r_ours = float(ok_runs[0]["R_mid"][-1])
        r_dense = float(dense["R_mid"][-1])
        diff = r_dense - r_ours
        agree = abs(diff) <= AGREEMENT_RTOLS * RTOL * max(1.0, abs(r_ours))
        print(f"   SPEED-UP (dense wall / our median wall) = {speedup:.1f}x   "
              f"(CPU: {speedup_cpu:.1f}x)")
        print(f"   final R_mid: ours {r_ours:.10f}, dense FD {r_dense:.10f}, "
              f"difference {diff:.3e} ({abs(diff) / RTOL:.2f} rtol)")
        print(f"   agreement check |difference| <= {AGREEMENT_RTOLS:g} rtol: "
              f"{'yes' if agree else 'NO'}")
        rec.add(sec, "comparison", "speedup_wall", speedup, "x", **keys)
        rec.add(sec, "comparison", "speedup_cpu", speedup_cpu, "x", **keys)
        rec.add(sec, "comparison", "R_mid_difference", diff, "", **keys)
        rec.add(sec, "comparison", "R_mid_agree", int(agree), "bool", **keys)
    elif ok_runs:
        t_r = float(dst["t_reached"])
        bound = ratio(dst["wall_s"], ours_wall)
        print(f"   The dense run did NOT reach t_end = {t_end:g}: no full-case speed-up can be "
              "measured.")
        print(f"   SPEED-UP LOWER BOUND (dense wall without finishing / our wall to t_end) = "
              f"{bound:.1f}x")
        rec.add(sec, "comparison", "speedup_wall_lower_bound", bound, "x", **keys)
        if t_r > 0.0:
            matched = []
            for r in range(args.repeats):
                progress(f"ours re-run to the dense run's t = {t_r:.6g}, repeat "
                         f"{r + 1}/{args.repeats}")
                res = solve_default(t_r, "band", "analytic")
                record_run(rec, sec, "ours_matched_horizon", res, t_r, "analytic", r + 1)
                if res["completed"]:
                    matched.append(res["stats"]["wall_s"])
            m_wall = median(matched)
            m_speed = ratio(dst["wall_s"], m_wall)
            print(f"   matched horizon [0, {t_r:.6g}]: ours {fmt(m_wall)} s (median of "
                  f"{len(matched)}), dense FD {dst['wall_s']:.1f} s -> speed-up "
                  f"{fmt(m_speed, '.0f')}x")
            rec.add(sec, "comparison", "matched_horizon_t", t_r, "", **keys)
            rec.add(sec, "comparison", "matched_horizon_ours_wall_s", m_wall, "s", **keys)
            rec.add(sec, "comparison", "matched_horizon_speedup_wall", m_speed, "x", **keys)
        t_common = float(dense["t"][-1]) if dense["t"].size else 0.0
        if t_common > 0.0:
            i = int(np.argmin(np.abs(ok_runs[0]["t"] - t_common)))
            r_ours = float(ok_runs[0]["R_mid"][i])
            r_dense = float(dense["R_mid"][-1])
            print(f"   R_mid at the last common output time t = {t_common:g}: ours "
                  f"{r_ours:.10f}, dense FD {r_dense:.10f}, difference {r_dense - r_ours:.3e}")
            rec.add(sec, "comparison", "R_mid_difference_at_last_common_output",
                    r_dense - r_ours, "", **keys)
        else:
            print("   no output time after t = 0 was reached by the dense run: no R_mid "
                  "comparison; rerun with a --t-end below the time it reached")
    print()


# --------------------------------------------------------------------------- scaling
def scaling_section(args: argparse.Namespace, rec: Recorder, child_errors: list[str]) -> None:
    """Part 3: cost per step and peak memory against n, each run in a fresh process."""
    sizes = args.sizes
    k = args.steps
    configs = [(n, "sparse") for n in sizes]
    configs += [(n, "band") for n in sizes if n <= BAND_REFERENCE_MAX_N]
    results: dict[tuple[int, str, int], list[dict[str, Any]]] = {}
    total = len(configs) * 2 * args.repeats
    done = 0
    for r in range(args.repeats):
        for n, ls in configs:
            for steps in (k, CHECK_FACTOR * k):
                done += 1
                progress(f"scaling run {done}/{total}: n = {n}, {ls}, {steps} steps, "
                         f"repeat {r + 1}")
                res, err = spawn_child(n, ls, steps)
                if err:
                    child_errors.append(f"n = {n}, {ls}, {steps} steps, repeat {r + 1}: {err}")
                if res is None:
                    continue
                if not res["budget_exhausted"] or res["steps"] != steps:
                    child_errors.append(
                        f"n = {n}, {ls}, {steps} steps, repeat {r + 1}: ended with "
                        f"'{res['status']}' after {res['steps']} steps (not used)")
                    continue
                results.setdefault((n, ls, steps), []).append(res)
                keys = dict(n=n, linear_solver=res["linear_solver"], jacobian="analytic",
                            steps_requested=steps, repeat=r + 1)
                for q in ("size", "nnz", "steps", "residual_evals", "jacobian_evals",
                          "nonlinear_iters"):
                    rec.add("scaling", "child", q, res[q], "count", **keys)
                for q in ("build_s", "wall_s", "cpu_s"):
                    rec.add("scaling", "child", q, res[q], "s", **keys)
                rec.add("scaling", "child", "wall_per_step_s", res["wall_s"] / steps, "s",
                        **keys)
                rec.add("scaling", "child", "t_reached", res["t_reached"], "", **keys)
                for q in ("rss_before_kib", "hwm_before_kib", "rss_after_build_kib",
                          "hwm_after_build_kib", "hwm_end_kib", "rss_end_kib", "growth_kib"):
                    rec.add("scaling", "child", q, res[q], "KiB", **keys)

    def med(n: int, ls: str, steps: int, key: str) -> float:
        runs = results.get((n, ls, steps), [])
        if key == "per_step":
            return median([res["wall_s"] / steps for res in runs])
        return median([float(res[key]) for res in runs])

    def nruns(n: int, ls: str, steps: int) -> int:
        return len(results.get((n, ls, steps), []))

    print("=" * 99)
    print(f"3. COST PER STEP AND MEMORY AGAINST n: default case, analytic Jacobian, K = {k} "
          f"and {CHECK_FACTOR}K = {CHECK_FACTOR * k} steps,")
    print(f"   each run in a fresh process, medians over {args.repeats} repeat(s) "
          "(interleaved over n)")
    print("=" * 99)
    print("   wall/step includes IDA's solver set-up; 'marginal' = (T(4K) - T(K)) / 3K removes "
          "it.")
    print("   memory: growth = VmHWM after the solve - VmRSS before build_problem; peak = VmHWM")
    head = (f"   {'n':>6} {'N':>6} {'solver':>6} {'build s':>8} {'K: ms/step':>10} "
            f"{'4K: ms/step':>11} {'marginal':>9} {'res/step':>8} {'jac(K)':>6} "
            f"{'t after K':>9} {'grow MiB':>8} {'grow 4K':>7} {'peak MiB':>8} {'runs':>4}")
    print(head)
    print("   " + "-" * (len(head) - 3))
    summary: dict[tuple[int, str], dict[str, float]] = {}
    for ls in ("sparse", "band"):
        for n in sizes:
            if (n, ls) not in configs:
                continue
            per_k = med(n, ls, k, "per_step")
            per_4k = med(n, ls, CHECK_FACTOR * k, "per_step")
            marginal = ratio(med(n, ls, CHECK_FACTOR * k, "wall_s") - med(n, ls, k, "wall_s"),
                             float((CHECK_FACTOR - 1) * k))
            res_per_step = ratio(med(n, ls, k, "residual_evals"), float(k))
            summary[(n, ls)] = s = {
                "build_s": med(n, ls, k, "build_s"),
                "per_step_K": per_k,
                "per_step_4K": per_4k,
                "marginal": marginal,
                "growth_K_kib": med(n, ls, k, "growth_kib"),
                "growth_4K_kib": med(n, ls, CHECK_FACTOR * k, "growth_kib"),
                "peak_K_kib": med(n, ls, k, "hwm_end_kib"),
                "res_per_step": res_per_step,
                "jac_K": med(n, ls, k, "jacobian_evals"),
                "t_after_K": med(n, ls, k, "t_reached"),
            }
            size = results[(n, ls, k)][0]["size"] if nruns(n, ls, k) else 4 * n - 2
            print(f"   {n:>6} {size:>6} {ls:>6} {fmt(s['build_s'], '8.3f'):>8} "
                  f"{fmt(1e3 * per_k, '10.4f'):>10} {fmt(1e3 * per_4k, '11.4f'):>11} "
                  f"{fmt(1e3 * marginal, '9.4f'):>9} {fmt(res_per_step, '8.2f'):>8} "
                  f"{fmt(s['jac_K'], '6.0f'):>6} {fmt(s['t_after_K'], '9.2e'):>9} "
                  f"{fmt(s['growth_K_kib'] / 1024, '8.1f'):>8} "
                  f"{fmt(s['growth_4K_kib'] / 1024, '7.1f'):>7} "
                  f"{fmt(s['peak_K_kib'] / 1024, '8.1f'):>8} "
                  f"{min(nruns(n, ls, k), nruns(n, ls, CHECK_FACTOR * k)):>4}")
            keys = dict(n=n, linear_solver=ls, jacobian="analytic", repeat="median")
            for q, unit in (("build_s", "s"), ("per_step_K", "s"), ("per_step_4K", "s"),
                            ("marginal", "s"), ("growth_K_kib", "KiB"), ("growth_4K_kib", "KiB"),
                            ("peak_K_kib", "KiB"), ("res_per_step", "count"),
                            ("jac_K", "count"), ("t_after_K", "")):
                name = {"marginal": "marginal_per_step_s"}.get(q, q)
                rec.add("scaling", "summary", name, s[q], unit, steps_requested=k, **keys)
    print("   (ms/step = milliseconds of wall time per IDA step; res/step and jac(K) from the "
          "K-step runs;")
    print("    't after K' = simulated time reached after K steps)")
    print()

    print(f"   RATIOS for each step in n (sparse solver). Goal: ratio <= {RATIO_GOAL_PER_4X:g} "
          "per 4x in n")
    print(f"   (limit {RATIO_GOAL_PER_4X / 4:g} x factor for other factors), i.e. cost per step "
          "and memory no worse than linear in n.")
    head = (f"   {'n -> n':>13} {'factor':>6} {'limit':>5} {'cost K':>7} {'cost 4K':>7} "
            f"{'marginal':>8} {'memory':>7} {'mem 4K':>7}  verdict (cost K / memory)")
    print(head)
    print("   " + "-" * (len(head) - 3))
    cost_ok: list[bool | None] = []
    cost4_ok: list[bool | None] = []
    mem_ok: list[bool | None] = []
    for lo, hi in zip(sizes[:-1], sizes[1:], strict=True):
        a, b = summary[(lo, "sparse")], summary[(hi, "sparse")]
        factor = hi / lo
        limit = RATIO_GOAL_PER_4X * factor / 4.0
        rc = ratio(b["per_step_K"], a["per_step_K"])
        rc4 = ratio(b["per_step_4K"], a["per_step_4K"])
        rm = ratio(b["marginal"], a["marginal"])
        rg = ratio(b["growth_K_kib"], a["growth_K_kib"])
        rg4 = ratio(b["growth_4K_kib"], a["growth_4K_kib"])

        def ok(x: float, lim: float = limit) -> bool | None:
            return None if not np.isfinite(x) else bool(x <= lim)

        cost_ok.append(ok(rc))
        cost4_ok.append(ok(rc4))
        mem_ok.append(ok(rg))
        print(f"   {f'{lo}->{hi}':>13} {factor:>6.2f} {limit:>5.2f} {fmt(rc, '7.2f'):>7} "
              f"{fmt(rc4, '7.2f'):>7} {fmt(rm, '8.2f'):>8} {fmt(rg, '7.2f'):>7} "
              f"{fmt(rg4, '7.2f'):>7}  {verdict(cost_ok[-1])} / {verdict(mem_ok[-1])}")
        keys = dict(n=f"{lo}->{hi}", linear_solver="sparse", jacobian="analytic",
                    steps_requested=k, repeat="median")
        for q, v in (("cost_per_step_ratio_K", rc), ("cost_per_step_ratio_4K", rc4),
                     ("marginal_cost_ratio", rm), ("memory_growth_ratio_K", rg),
                     ("memory_growth_ratio_4K", rg4), ("ratio_limit", limit)):
            rec.add("scaling", "ratio", q, v, "x", **keys)
        for q, v in (("goal_cost_met", cost_ok[-1]), ("goal_cost_4K_met", cost4_ok[-1]),
                     ("goal_memory_met", mem_ok[-1])):
            rec.add("scaling", "ratio", q, "" if v is None else int(v), "bool", **keys)
    print()

    def overall(flags: list[bool | None]) -> bool | None:
        if not flags or any(f is None for f in flags):
            return None
        return all(flags)

    print("   GOALS (sparse solver, every step in n):")
    print(f"   - cost per step (K-step runs) grows at most linearly:  {verdict(overall(cost_ok))}")
    print(f"   - same with the {CHECK_FACTOR}K-step runs (set-up check):       "
          f"{verdict(overall(cost4_ok))}")
    print(f"   - peak memory growth grows at most linearly:          {verdict(overall(mem_ok))}")
    for ls in ("band",):
        ref = [n for n in sizes if (n, ls) in summary]
        for n in ref:
            sp, bd = summary[(n, "sparse")], summary[(n, ls)]
            print(f"   reference n = {n}: band/sparse wall per step (K) = "
                  f"{fmt(ratio(bd['per_step_K'], sp['per_step_K']), '.2f')}, "
                  f"band/sparse memory growth = "
                  f"{fmt(ratio(bd['growth_K_kib'], sp['growth_K_kib']), '.2f')}")
    print()
    rec.add("scaling", "goal", "cost_per_step_linear_K", _flag(overall(cost_ok)), "bool")
    rec.add("scaling", "goal", "cost_per_step_linear_4K", _flag(overall(cost4_ok)), "bool")
    rec.add("scaling", "goal", "memory_growth_linear", _flag(overall(mem_ok)), "bool")


def _flag(value: bool | None) -> int | str:
    return "" if value is None else int(value)


# --------------------------------------------------------------------------- main
def parse_sizes(text: str) -> list[int]:
    """Comma-separated cell counts, e.g. "200,800,3200"."""
    try:
        sizes = [int(s) for s in text.split(",") if s.strip()]
    except ValueError as exc:
        raise argparse.ArgumentTypeError(f"--sizes {text!r}: {exc}") from None
    if not sizes or any(n < 4 or n % 2 for n in sizes) or sorted(set(sizes)) != sizes:
        raise argparse.ArgumentTypeError(
            f"--sizes {text!r}: need increasing, distinct, even integers >= 4")
    return sizes


def build_parser() -> argparse.ArgumentParser:
    """The command-line interface."""
    parser = argparse.ArgumentParser(
        description="Benchmark artery_dae's IDA integrator: default case against scikit-sundae's "
        "dense finite-difference default, cost per step and memory against n.",
        formatter_class=argparse.ArgumentDefaultsHelpFormatter,
    )
    parser.add_argument("--t-end", type=float, default=T_END_DEFAULT,
                        help="final time of both default-case runs (ours and dense FD)")
    parser.add_argument("--repeats", type=int, default=3,
                        help="repeats of the cheap measurements (medians are reported)")
    parser.add_argument("--skip-dense", action="store_true",
                        help="skip the dense finite-difference run")
    parser.add_argument("--skip-scaling", action="store_true",
                        help="skip the cost-per-step/memory study (part 3)")
    parser.add_argument("--sizes", type=parse_sizes, default=list(DEFAULT_SIZES),
                        help="cell counts n of the scaling study, comma separated "
                        f"(default {','.join(map(str, DEFAULT_SIZES))})")
    parser.add_argument("--steps", type=int, default=DEFAULT_STEPS,
                        help=f"K, IDA steps per scaling run (the check uses {CHECK_FACTOR}K)")
    parser.add_argument("--dense-max-wall", type=float, default=DENSE_MAX_WALL_DEFAULT,
                        help="wall-clock cap in s for the dense FD run (0: none)")
    parser.add_argument("--csv", type=Path, default=OUT_CSV, help="CSV output file")
    parser.add_argument("--child", type=int, help=argparse.SUPPRESS)
    parser.add_argument("--child-solver", default="sparse", help=argparse.SUPPRESS)
    parser.add_argument("--child-steps", type=int, default=DEFAULT_STEPS, help=argparse.SUPPRESS)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the benchmark; returns the exit status."""
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.child is not None:
        print(CHILD_MARKER + json.dumps(run_child(args.child, args.child_solver,
                                                  args.child_steps)), flush=True)
        return 0
    if not args.t_end > 0.0:
        parser.error("--t-end must be > 0")
    if args.repeats < 1 or args.steps < 1:
        parser.error("--repeats and --steps must be >= 1")

    start = time.perf_counter()
    rec = Recorder()
    child_errors: list[str] = []
    print("bench_ida: IDA integrator of artery_dae (validation/bench_ida.py)")
    print(f"started {datetime.now().isoformat(timespec='seconds')} on {platform.node()}, "
          f"{os.cpu_count()} CPU(s), load average {load_average()}")
    print(versions())
    print("NOTE: shared, noisy machine: wall times vary by tens of per cent between runs; "
          "medians of repeats")
    print("      are given where repeats are cheap, CPU times alongside. Every number below was "
          "measured in this run.")
    print(f"options: t_end = {args.t_end:g}, repeats = {args.repeats}, K = {args.steps} steps, "
          f"sizes = {args.sizes}, dense cap = {args.dense_max_wall:g} s"
          f"{', dense skipped' if args.skip_dense else ''}"
          f"{', scaling skipped' if args.skip_scaling else ''}")
    print()
    rec.add("meta", "options", "t_end", args.t_end)
    rec.add("meta", "options", "repeats", args.repeats)
    rec.add("meta", "options", "steps_K", args.steps)
    rec.add("meta", "options", "dense_max_wall_s", args.dense_max_wall, "s")

    default_case_section(args, rec)
    if not args.skip_scaling:
        scaling_section(args, rec, child_errors)

    if child_errors:
        print("MESSAGES FROM CHILD PROCESSES (stderr / failures):")
        for msg in child_errors:
            print("   " + msg.replace("\n", "\n   "))
        print()
    total = time.perf_counter() - start
    rec.add("meta", "run", "total_wall_s", total, "s")
    args.csv = Path(args.csv)
    rec.write(args.csv)
    print(f"total wall time {total:.0f} s; load average at the end {load_average()}")
    print(f"all numbers written to {args.csv}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
