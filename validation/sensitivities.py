"""Forward sensitivities against central differences of whole runs, and their cost.

The case is the default run (c = 50, gamma = 2, n = 200, relaxation from dp = 1, t in
[0, T], outputs every 0.01; ``--t-end`` sets T, default 10). For each solver it prints

- the check table: for theta = c, gamma, dp, the relative error
  max_t |s - s_fd| / max_t |s_fd| of s = dR(1, t)/dtheta from one run with
  ``sensitivities=("c", "gamma", "dp")``, s_fd the central difference
  (R_mid(theta + h) - R_mid(theta - h)) / 2h of two whole runs, for h = 1e-3 |theta| and
  1e-4 |theta| (the difference's own error: O(h^2) and the solver's error over h). IDA's
  sensitivities come from a run at its default rtol 1e-6 (atol 1e-8), the differences
  from runs at rtol 1e-10 (atol 1e-12); the trapezoid's (dt = 1e-3) are the derivatives
  of its own discrete map, so its differences use the same dt.
- the cost ratios: CPU time (``time.process_time``) of a run with p = 1, 2, 3
  sensitivities (c; c, gamma; c, gamma, dp) over a plain run of the same case, medians of
  ``--repeats`` interleaved repeats (default 3), both for the time stepping alone
  (``stats["cpu_s"]``) and for the whole ``simulate()`` call (set-up included: the
  steady state, the consistent start and the initial sensitivities), with the steps.

The check table also gives the relative error against a tight reference, IDA's own
sensitivities at rtol 1e-9, atol 1e-11, max_order 4 (smooth in theta, unlike differences of
adaptive runs, whose step sequences change with theta: it agrees with the same at rtol 1e-8
to 3e-6 and with the h = 1e-3 differences within their O(h^2) error), the same error of
the sensitivities of p(1, t) (an algebraic unknown), and the state's error
max_t |R(1, t) - R_ref(1, t)| against a plain run at rtol 1e-10, atol 1e-12.

``--methods`` also takes "ida-noerrcon": IDA with ``sensitivity_error_control=False``
(the sensitivities out of the error test, as IDAS's ``IDASetSensErrCon(FALSE)``), and
"ida-order4" (IDA with ``max_order=4``) and "ida-order4-rtol1e-7" (``max_order=4``,
rtol 1e-7), and "ida-atol10", "ida-atol100" (``sensitivity_atol_factor`` 10, 100: the
sensitivities' atol that many times IDAS's estimated one), whose cost ratios are taken
against the default plain run (max_order 5, rtol 1e-6), the run they replace.

The machine is shared (2 cores): CPU medians of interleaved runs are what to quote.
Writes ``validation/out/sensitivities.csv``.

Run: ``python -m validation.sensitivities [--t-end 10] [--repeats 3] [--methods ida trapezoid]``.
"""

from __future__ import annotations

import argparse
import csv
import dataclasses
import statistics
import time
from pathlib import Path

import numpy as np

import artery_dae as ad

OUT = Path(__file__).parent / "out"
PARAMS = ("c", "gamma", "dp")
PHYSICS = ad.PhysicalParameters(c=50.0, gamma=2.0)
GRID = ad.GridParameters(n=200)
SCENARIO = ad.Scenario("relaxation", dp=1.0)
OPTIONS = {"ida": ad.IDAOptions(rtol=1e-6, atol=1e-8), "trapezoid": ad.TrapezoidOptions(dt=1e-3),
           "ida-noerrcon": ad.IDAOptions(rtol=1e-6, atol=1e-8,
                                         sensitivity_error_control=False),
           "ida-order4": ad.IDAOptions(rtol=1e-6, atol=1e-8, max_order=4),
           "ida-order4-rtol1e-7": ad.IDAOptions(rtol=1e-7, atol=1e-8, max_order=4),
           "ida-atol10": ad.IDAOptions(rtol=1e-6, atol=1e-8, sensitivity_atol_factor=10.0),
           "ida-atol100": ad.IDAOptions(rtol=1e-6, atol=1e-8, sensitivity_atol_factor=100.0)}
#: The plain run each method's cost is measured against: the default one for IDA's variants.
PLAIN_OPTIONS = {"trapezoid": OPTIONS["trapezoid"]}
FD_IDA = ad.IDAOptions(rtol=1e-10, atol=1e-12)
FD_OPTIONS = {"trapezoid": ad.TrapezoidOptions(dt=1e-3)}
REFERENCE = ad.IDAOptions(rtol=1e-9, atol=1e-11, max_order=4)
_CACHE: dict = {}


def cached(key, make):
    if key not in _CACHE:
        _CACHE[key] = make()
    return _CACHE[key]


def simulate(method, t_end, options, physics=PHYSICS, scenario=SCENARIO, sensitivities=()):
    method = method.split("-")[0]
    return ad.simulate(physics, GRID, scenario, t_end=t_end, method=method, options=options,
                       dt_out=0.01, sensitivities=sensitivities)


def varied(name, value):
    if name == "dp":
        return PHYSICS, dataclasses.replace(SCENARIO, dp=value)
    return PHYSICS.replace(**{name: value}), SCENARIO


def central_difference(method, t_end, name, rel):
    """(R_mid(theta + h) - R_mid(theta - h)) / 2h of two whole runs, h = rel |theta|."""
    family = method.split("-")[0]
    options = FD_OPTIONS.get(family, FD_IDA)
    value = getattr(SCENARIO if name == "dp" else PHYSICS, name)
    h = rel * abs(value)

    def make():
        up = simulate(family, t_end, options, *varied(name, value + h))
        down = simulate(family, t_end, options, *varied(name, value - h))
        return (up.R_mid - down.R_mid) / (2 * h)

    return cached((family, t_end, name, rel), make)


def check_table(method, t_end):
    sol = simulate(method, t_end, OPTIONS[method], sensitivities=PARAMS)
    ref = cached(("reference", t_end), lambda: simulate("ida", t_end, REFERENCE,
                                                        sensitivities=PARAMS))
    state = cached(("state", t_end), lambda: simulate("ida", t_end, FD_IDA).R_mid)
    state_err = float(np.abs(sol.R_mid - state).max())
    rows = []
    for name in PARAMS:
        s = sol.sensitivity(name, "R_mid")
        row = {"method": method, "param": name, "max_abs_s": float(np.abs(s).max()),
               "steps": sol.stats["steps"], "state_R_mid_err": state_err}
        for rel in (1e-3, 1e-4):
            fd = central_difference(method, t_end, name, rel)
            row[f"rel_err_h{rel:g}"] = float(np.abs(s - fd).max() / np.abs(fd).max())
        s_ref = ref.sensitivity(name, "R_mid")
        row["rel_err_ref"] = float(np.abs(s - s_ref).max() / np.abs(s_ref).max())
        p_ref = ref.sensitivity(name, "p_mid")
        row["p_rel_err_ref"] = float(np.abs(sol.sensitivity(name, "p_mid") - p_ref).max()
                                     / np.abs(p_ref).max())
        rows.append(row)
        print(f"  {method:20s} {name:6s} max|s| {row['max_abs_s']:.3e}  rel. error "
              f"(h = 1e-3) {row['rel_err_h0.001']:.2e}  (h = 1e-4) {row['rel_err_h0.0001']:.2e}"
              f"  (tight IDA) {row['rel_err_ref']:.2e}, of dp(1,t) {row['p_rel_err_ref']:.2e}"
              f"  | steps {sol.stats['steps']}, "
              f"state's max|R(1,t) error| {state_err:.1e}", flush=True)
    return rows


def cost_ratios(method, t_end, repeats):
    sets = {0: (), 1: ("c",), 2: ("c", "gamma"), 3: PARAMS}
    cpu = {p: [] for p in sets}
    total = {p: [] for p in sets}
    steps = {}
    plain = PLAIN_OPTIONS.get(method, OPTIONS["ida"])
    simulate(method, t_end, OPTIONS[method], sensitivities=PARAMS)  # warm-up
    for _ in range(repeats):
        for p, names in sets.items():
            t0 = time.process_time()
            sol = simulate(method, t_end, OPTIONS[method] if p else plain, sensitivities=names)
            total[p].append(time.process_time() - t0)
            cpu[p].append(sol.stats["cpu_s"])
            steps[p] = sol.stats["steps"]
    rows = []
    base_cpu, base_total = statistics.median(cpu[0]), statistics.median(total[0])
    for p in sets:
        rc = statistics.median(cpu[p]) / base_cpu
        rt = statistics.median(total[p]) / base_total
        rows.append({"method": method, "p": p, "steps": steps[p],
                     "cpu_s": statistics.median(cpu[p]), "total_s": statistics.median(total[p]),
                     "ratio_stepping": rc, "ratio_total": rt, "goal": 1 + 0.6 * p})
        print(f"  {method:20s} p = {p}: steps {steps[p]:6d}  stepping "
              f"{statistics.median(cpu[p]):7.3f} s (ratio {rc:5.2f})  whole call "
              f"{statistics.median(total[p]):7.3f} s (ratio "
              f"{rt:5.2f})  goal <= {1 + 0.6 * p:.1f}", flush=True)
    return rows


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--t-end", type=float, default=10.0)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--methods", nargs="+", default=["ida", "trapezoid"])
    args = parser.parse_args(argv)
    print(f"case: c = 50, gamma = 2, n = 200, relaxation dp = 1, t in [0, {args.t_end:g}]")
    print("sensitivities of R(1, t) against central differences of whole runs:")
    checks = [row for m in args.methods for row in check_table(m, args.t_end)]
    print(f"cost ratios (CPU, medians of {args.repeats} interleaved repeats):")
    costs = [row for m in args.methods for row in cost_ratios(m, args.t_end, args.repeats)]
    OUT.mkdir(exist_ok=True)
    with open(OUT / "sensitivities.csv", "w", newline="") as fh:
        keys = sorted({k for row in checks + costs for k in row})
        writer = csv.DictWriter(fh, keys)
        writer.writeheader()
        writer.writerows(checks + costs)


if __name__ == "__main__":
    main()
