"""Thread settings at n = 3200: the set-up and a short sparse IDA run, before and now.

Checks out ``--ref`` (default ad801bd, before the thread settings) into a
temporary git worktree and runs, in fresh processes with PYTHONPATH on one
tree or the other (the imported package checked), interleaved, ``--repeat``
times each:

- ``build_problem(grid=GridParameters(n=3200))`` (steady state by Newton with
  banded LU, consistent start): wall and CPU time;
- ``solve_ida`` of that problem to t = 0.02 with ``linear_solver="sparse"``
  (SuperLU_MT): wall and CPU time (CPU above wall: threads busy or spinning).

Configurations: ``before`` (the reference commit), ``now`` (the library as
imported: one BLAS thread in the set-up), ``now, passive OpenMP`` (as the CLI
and a sweep's workers run it: OMP_WAIT_POLICY=PASSIVE set before
scikit-sundae is loaded). OPENBLAS_CORETYPE and the rest of the environment
are left as they are. Prints the medians.

Run from the repository root: ``python -m validation.threads [--ref REV] [--repeat 5]``.
"""

from __future__ import annotations

import argparse
import os
import statistics
from pathlib import Path

from validation.reference_tree import ROOT, reference_tree, run_child

CHILD = """
import json, sys, time
passive = sys.argv[1] == "passive"
if passive:
    from artery_dae.threads import passive_openmp
    passive_openmp()
import sksundae  # loaded up front in both trees (now it is loaded by the first IDA run)
import artery_dae as ad
from artery_dae import GridParameters, IDAOptions
w, c = time.perf_counter(), time.process_time()
problem = ad.build_problem(grid=GridParameters(n=3200))
build = (time.perf_counter() - w, time.process_time() - c)
w, c = time.perf_counter(), time.process_time()
sol = ad.solve_ida(problem, 0.02, IDAOptions(linear_solver="sparse"), dt_out=0.01)
ida = (time.perf_counter() - w, time.process_time() - c)
print(json.dumps({"build_wall": build[0], "build_cpu": build[1], "ida_wall": ida[0],
                  "ida_cpu": ida[1], "steps": sol.stats["steps"], "file": ad.__file__}))
"""
COLUMNS = ("build_wall", "build_cpu", "ida_wall", "ida_cpu")


def _child(source: Path, mode: str) -> dict:
    env = {k: v for k, v in os.environ.items() if k != "OMP_WAIT_POLICY"}
    return run_child(source, CHILD, [mode], env=env)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--ref", default="ad801bd")
    parser.add_argument("--repeat", type=int, default=5)
    args = parser.parse_args()
    with reference_tree(args.ref) as old:
        configs = {"before": (old, "default"), "now": (ROOT, "default"),
                   "now, passive OpenMP": (ROOT, "passive")}
        runs = {name: [] for name in configs}
        for _ in range(args.repeat):
            for name, (source, mode) in configs.items():
                runs[name].append(_child(source, mode))
    print(f"n = 3200: build_problem and sparse IDA to t = 0.02 "
          f"({runs['now'][0]['steps']} steps); medians of {args.repeat} (s), interleaved")
    print(f"{'':22s}" + "".join(f"{c:>12s}" for c in COLUMNS))
    for name, rs in runs.items():
        print(f"{name:22s}" + "".join(f"{statistics.median(r[c] for r in rs):12.3f}"
                                      for c in COLUMNS))
    env = {k: os.environ[k] for k in ("OPENBLAS_CORETYPE", "OMP_NUM_THREADS") if k in os.environ}
    print(f"cores: {os.cpu_count()}; environment: {env or 'no thread settings'}")


if __name__ == "__main__":
    main()
