"""IDA called once per output time against once per internal step: the solve time of the
default run, both in this one run.

The default run is ``artery_dae.simulate(dt_out=0.01)``: c = 50, gamma = 2, n = 200, the
staggered layout, relaxation, t in [0, 10], outputs every 0.01 (the CLI's default). It runs
with ``IDAOptions(output_mode="normal")`` (the default: ``step(t_out, "normal")`` once per
output time, steps and limits observed from the residual callback) and
``output_mode="onestep"`` (the previous driver: ``step(t_end, "onestep")`` once per internal
step plus one interpolating call per output), interleaved, ``--repeats`` times each after
one untimed warm-up run of each. It prints

- the CPU medians of the time stepping (``stats["cpu_s"]``, ``time.process_time``) and of
  the whole ``simulate()`` call (problem set-up included), and their ratios;
- the number of scikit-sundae ``step()`` calls of each mode (counted in one more, untimed
  run of each through a wrapper, so the count costs the timed runs nothing);
- whether the two modes give bit-identical outputs (``np.array_equal`` on t, u, R, S, p)
  and the same statistics (timings aside).

The machine may be shared: medians of interleaved runs, and their ratio, are what to quote.
Writes ``validation/out/driver_speed.csv`` (one row per timed run).

Run: ``python -m validation.driver_speed [--repeats 5]``.
"""

from __future__ import annotations

import argparse
import csv
import statistics
import time
from pathlib import Path

import numpy as np

import artery_dae.solvers.ida as ida_module  # noqa: E402
from artery_dae import IDAOptions, simulate  # noqa: E402
from validation import bench_ida

OUT = Path(__file__).parent / "out"
MODES = ("normal", "onestep")
FIELDS = ("t", "u", "R", "S", "p")


def run(mode: str):
    """(Solution, CPU seconds of the whole simulate() call)."""
    t0 = time.process_time()
    sol = simulate(dt_out=0.01, options=IDAOptions(output_mode=mode))
    return sol, time.process_time() - t0


class CountingIDA:
    """scikit-sundae's IDA with its step() calls counted."""

    made: list[CountingIDA] = []

    def __init__(self, *args, **kwargs) -> None:
        self.real = REAL_IDA(*args, **kwargs)
        self.calls = 0
        CountingIDA.made.append(self)

    def init_step(self, *args):
        return self.real.init_step(*args)

    def step(self, t, method, tstop=None):
        self.calls += 1
        return self.real.step(t, method=method, tstop=tstop)


REAL_IDA = ida_module.sun.ida.IDA


def step_calls(mode: str) -> int:
    ida_module.sun.ida.IDA = CountingIDA
    try:
        run(mode)
    finally:
        ida_module.sun.ida.IDA = REAL_IDA
    return CountingIDA.made[-1].calls


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args()
    OUT.mkdir(parents=True, exist_ok=True)
    print(f"driver_speed.py on {bench_ida.platform.node()}, load average "
          f"{bench_ida.load_average()}")
    print(bench_ida.versions())
    sols = {mode: run(mode)[0] for mode in MODES}  # warm-up, and the runs compared
    rows = []
    for k in range(args.repeats):
        for mode in MODES if k % 2 == 0 else MODES[::-1]:
            sol, total = run(mode)
            rows.append({"mode": mode, "repeat": k, "solve_cpu_s": sol.stats["cpu_s"],
                         "simulate_cpu_s": total, "steps": sol.stats["steps"]})
            print(f"  {mode:8s} repeat {k}: solve {sol.stats['cpu_s']:.3f} s CPU, simulate "
                  f"{total:.3f} s CPU", flush=True)
    med = {(mode, key): statistics.median(r[key] for r in rows if r["mode"] == mode)
           for mode in MODES for key in ("solve_cpu_s", "simulate_cpu_s")}
    calls = {mode: step_calls(mode) for mode in MODES}
    normal, onestep = sols["normal"], sols["onestep"]
    identical = all(np.array_equal(getattr(normal, f), getattr(onestep, f)) for f in FIELDS)
    counts = [{k: v for k, v in s.stats.items() if k not in ("cpu_s", "wall_s")}
              for s in (normal, onestep)]
    print(f"\ndefault run (c = 50, gamma = 2, n = 200, t in [0, 10], dt_out = 0.01), CPU "
          f"medians of {args.repeats} interleaved runs each:")
    for mode in MODES:
        print(f"  {mode:8s}: solve {med[mode, 'solve_cpu_s']:.3f} s, simulate "
              f"{med[mode, 'simulate_cpu_s']:.3f} s, {calls[mode]} step() calls, "
              f"{sols[mode].stats['steps']} steps")
    for key, what in (("solve_cpu_s", "solve"), ("simulate_cpu_s", "simulate")):
        ratio = med["normal", key] / med["onestep", key]
        print(f"  {what}: normal / onestep = {ratio:.3f} ({100 * (1 - ratio):.1f} % less time)")
    print(f"  step() calls: onestep / normal = {calls['onestep'] / calls['normal']:.2f}")
    print(f"  outputs bit-identical: {identical}; statistics identical: "
          f"{counts[0] == counts[1]} ({counts[0]})")
    with open(OUT / "driver_speed.csv", "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
        for mode in MODES:
            fh.write(f"# {mode}: median solve {med[mode, 'solve_cpu_s']:.4g} s, median "
                     f"simulate {med[mode, 'simulate_cpu_s']:.4g} s, {calls[mode]} step() "
                     "calls\n")
    print(f"wrote {OUT / 'driver_speed.csv'}")


if __name__ == "__main__":
    main()
