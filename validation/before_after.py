"""The default run's solve time at an earlier commit and now, in one run of one script.

Checks out ``--ref`` (a commit) into a temporary git worktree and times, in
fresh interpreter processes, ``artery_dae.simulate(dt_out=0.01)`` (the CLI's
default run: c = 50, gamma = 2, n = 200, t in [0, 10], IDA at rtol 1e-6) with
the package of that commit and with the working tree's, interleaved, ``--repeat``
times each. Prints the CPU medians of the solve (``stats["cpu_s"]``) and of the
whole call, their ratio (now / before), IDA's step count of each, and whether
the outputs are the same to the last bit (R, u, S, p at every output time).

Run from the repository root: ``python -m validation.before_after [--ref REV] [--repeat 5]``.
The machine is shared and noisy: read the ratio, measured in one run, rather
than the absolute times.
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
from pathlib import Path

import numpy as np

from validation.reference_tree import ROOT, reference_tree, run_child

CHILD = """
import json, sys, time
import numpy as np
import sksundae  # up front in both trees: the package now imports it at the first IDA run
import artery_dae as ad
start = time.process_time()
sol = ad.simulate(dt_out=0.01)
total = time.process_time() - start
np.savez(sys.argv[1], R=sol.R, u=sol.u, S=sol.S, p=sol.p)
print(json.dumps({"cpu_s": sol.stats["cpu_s"], "total_s": total,
                  "steps": sol.stats["steps"], "file": ad.__file__}))
"""


def _time(source: Path, out: Path) -> dict:
    return run_child(source, CHILD, [str(out)], env={})


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--ref", default="975c3b7",
                        help="the earlier commit (default: the start of the seams work)")
    parser.add_argument("--repeat", type=int, default=5)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp, reference_tree(args.ref) as old:
        runs = {"before": [], "now": []}
        for k in range(args.repeat):
            for name, source in (("before", old), ("now", ROOT)):
                runs[name].append(_time(source, Path(tmp) / f"{name}{k}.npz"))
        same = True
        with np.load(Path(tmp) / "before0.npz") as a, np.load(Path(tmp) / "now0.npz") as b:
            for field in ("R", "u", "S", "p"):
                same &= bool(np.array_equal(a[field], b[field]))
            diff = max(float(np.abs(a[f] - b[f]).max()) for f in ("R", "u", "S", "p"))
    med = {name: {key: statistics.median(r[key] for r in rs) for key in ("cpu_s", "total_s")}
           for name, rs in runs.items()}
    print(f"default run (simulate(dt_out=0.01)), CPU medians of {args.repeat}, interleaved")
    print(f"{'':8s} {'solve s':>9s} {'simulate s':>11s} {'steps':>7s}")
    for name in ("before", "now"):
        print(f"{name:8s} {med[name]['cpu_s']:9.4f} {med[name]['total_s']:11.4f} "
              f"{runs[name][0]['steps']:7d}")
    print(f"ratio now / before: solve {med['now']['cpu_s'] / med['before']['cpu_s']:.3f}, "
          f"simulate {med['now']['total_s'] / med['before']['total_s']:.3f}")
    print(f"outputs bit-identical: {same} (largest difference {diff:.3g})")


if __name__ == "__main__":
    main()
