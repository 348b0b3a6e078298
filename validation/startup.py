"""Start-up and write time of the CLI at an earlier commit and now, in one run of one script.

Checks out ``--ref`` (a commit, default ad801bd: before the start-up work) into
a temporary git worktree and runs, in fresh interpreter processes with
PYTHONPATH pointing at one tree or the other (the imported package is
checked, as in ``validation/before_after.py``), interleaved, ``--repeat``
times each:

- ``artery-dae run --no-plots`` (the default run: c = 50, gamma = 2, n = 200,
  t in [0, 10], IDA at rtol 1e-6);
- ``artery-dae run`` (the same, with its figures);
- ``artery-dae --help``.

For the runs it prints the medians of the process wall time (measured around
the process), of the import of ``artery_dae.cli`` (measured in the child), of
the set-up (``build_s`` of run.json), of the time stepping (``wall_s`` of
summary.json: the solve), of writing the data, summary and figures
(``write_s`` of run.json), and of the rest (interpreter start and exit, the
modules imported on first use), and wall minus solve: what the user waits
for besides the computation. The goals of issue 14: wall minus solve at most
0.6 s for ``run --no-plots``, ``--help`` under 0.4 s.

Run from the repository root: ``python -m validation.startup [--ref REV] [--repeat 5]``.
The machine is shared and noisy: the two trees are measured interleaved, in
one run, and compared there.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from validation.reference_tree import ROOT, reference_tree, run_child

#: The child: times the import of the CLI, runs it, and records which package it imported.
CHILD = """
import json, sys, time
start = time.perf_counter()
import artery_dae.cli
import_s = time.perf_counter() - start
record, argv = sys.argv[1], sys.argv[2:]
with open(record, "w") as fh:
    json.dump({"import_s": import_s, "file": artery_dae.cli.__file__}, fh)
sys.exit(artery_dae.cli.main(argv))
"""

COMMANDS = {
    "run --no-plots": ["run", "--no-plots"],
    "run (plots)": ["run"],
}
GOAL_RUN_S, GOAL_HELP_S = 0.6, 0.4


def _env(source: Path) -> dict[str, str]:
    return {**os.environ, "PYTHONPATH": str(source)}


def _check_source(record: dict, source: Path) -> None:
    if not record["file"].startswith(str(source)):
        raise RuntimeError(f"imported {record['file']}, not the package under {source}")


def _run(source: Path, argv: list[str], folder: Path) -> dict[str, float]:
    """One ``artery-dae`` run in a fresh process: the times of its parts."""
    record_path = folder / "child.json"
    start = time.perf_counter()
    subprocess.run([sys.executable, "-c", CHILD, str(record_path), *argv, "--out",
                    str(folder / "out")], cwd=source, env=_env(source), check=True,
                   stdout=subprocess.DEVNULL)
    wall = time.perf_counter() - start
    record = json.loads(record_path.read_text())
    _check_source(record, source)
    timings = json.loads((folder / "out" / "run.json").read_text())["timings"]
    solve = json.loads((folder / "out" / "summary.json").read_text())["wall_s"]
    parts = {"wall": wall, "import": record["import_s"], "build": timings["build_s"],
             "solve": solve, "write": timings["write_s"]}
    parts["other"] = wall - sum(v for k, v in parts.items() if k != "wall")
    parts["wall - solve"] = wall - solve
    return parts


def _help(source: Path) -> float:
    """Process wall time of ``artery-dae --help`` (as ``python -m artery_dae``)."""
    start = time.perf_counter()
    subprocess.run([sys.executable, "-m", "artery_dae", "--help"], cwd=source,
                   env=_env(source), check=True, stdout=subprocess.DEVNULL)
    return time.perf_counter() - start


def _which(source: Path) -> None:
    run_child(source, "import json, artery_dae; print(json.dumps({'file': artery_dae.__file__}))")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--ref", default="ad801bd",
                        help="the earlier commit (default: before the start-up work)")
    parser.add_argument("--repeat", type=int, default=5)
    args = parser.parse_args()
    trees = ("before", "now")
    runs = {(tree, name): [] for tree in trees for name in COMMANDS}
    helps: dict[str, list[float]] = {tree: [] for tree in trees}
    with tempfile.TemporaryDirectory() as tmp, reference_tree(args.ref) as old:
        sources = {"before": old, "now": ROOT}
        for source in sources.values():
            _which(source)
        for k in range(args.repeat):
            for tree, source in sources.items():
                for j, (name, argv) in enumerate(COMMANDS.items()):
                    folder = Path(tmp) / f"{tree}-{k}-{j}"
                    folder.mkdir()
                    runs[tree, name].append(_run(source, argv, folder))
                helps[tree].append(_help(source))
    columns = list(runs["now", "run --no-plots"][0])
    print(f"artery-dae, default run; medians of {args.repeat} (s), before = {args.ref}, "
          "interleaved")
    print(f"{'':24s}" + "".join(f"{c:>13s}" for c in columns))
    med = {}
    for name in COMMANDS:
        for tree in trees:
            med[tree, name] = {c: statistics.median(r[c] for r in runs[tree, name])
                               for c in columns}
            print(f"{tree + ' ' + name:24s}"
                  + "".join(f"{med[tree, name][c]:13.3f}" for c in columns))
    help_med = {tree: statistics.median(helps[tree]) for tree in trees}
    for tree in trees:
        print(f"{tree + ' --help':24s}{help_med[tree]:13.3f}")
    for name in COMMANDS:
        b, n = med["before", name], med["now", name]
        print(f"ratio now / before, {name}: wall {n['wall'] / b['wall']:.3f}, wall - solve "
              f"{n['wall - solve'] / b['wall - solve']:.3f}")
    print(f"ratio now / before, --help: {help_med['now'] / help_med['before']:.3f}")
    gap = med["now", "run --no-plots"]["wall - solve"]
    print(f"goal run --no-plots wall - solve <= {GOAL_RUN_S} s: {gap:.3f} s, "
          f"{'met' if gap <= GOAL_RUN_S else 'NOT met'}")
    print(f"goal --help < {GOAL_HELP_S} s: {help_med['now']:.3f} s, "
          f"{'met' if help_med['now'] < GOAL_HELP_S else 'NOT met'}")


if __name__ == "__main__":
    main()
