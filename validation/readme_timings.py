"""The README's timings: its example commands, timed as a user runs them, on this machine.

Runs each command of :data:`COMMANDS` (``artery-dae run``, the README's ``converge``
and ``compare`` examples) ``--repeat`` times in fresh processes, one after the other,
and prints per command the medians of the process wall time and of its CPU time
(user + system of the child, ``resource.getrusage``), with the machine (cores, CPU
model) and the load average before each run: the machine is shared, and wall time
grows with the load much more than CPU time does.

Run from the repository root: ``python -m validation.readme_timings [--repeat 3]
[--only run]``.
"""

from __future__ import annotations

import argparse
import os
import platform
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

#: The README's commands (name -> arguments of artery-dae).
COMMANDS = {
    "run": ["run"],
    "converge": ["converge", "--c", "20", "--gamma", "3", "--quantity", "R_mid", "--grids",
                 "50", "100", "200", "400", "--json"],
    "compare": ["compare", "--c", "100", "--gamma", "4", "--n", "200", "--t-end", "5",
                "--json"],
}


def machine() -> str:
    """Cores and CPU model, as ``nproc`` and ``lscpu | grep 'Model name'`` give them."""
    model = platform.processor() or "unknown CPU"
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                model = line.partition(":")[2].strip()
                break
    except OSError:
        pass
    return f"{os.cpu_count()} cores, {model}"


def timed(argv: list[str], folder: Path) -> dict[str, float]:
    """One command in a fresh process: wall and CPU seconds, load average before."""
    load = os.getloadavg()[0]
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.perf_counter()
    subprocess.run([sys.executable, "-m", "artery_dae", *argv, "--out", str(folder)],
                   check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    wall = time.perf_counter() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return {"wall": wall, "cpu": cpu, "load": load}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--only", nargs="+", choices=list(COMMANDS), default=list(COMMANDS))
    args = parser.parse_args()
    runs: dict[str, list[dict[str, float]]] = {name: [] for name in args.only}
    with tempfile.TemporaryDirectory() as tmp:
        for k in range(args.repeat):
            for name in args.only:
                runs[name].append(timed(COMMANDS[name], Path(tmp) / f"{name}-{k}"))
    print(f"{machine()}; medians of {args.repeat} (s)")
    print(f"{'command':10s}{'wall':>9s}{'cpu':>9s}   load averages before")
    for name, rs in runs.items():
        print(f"{name:10s}{statistics.median(r['wall'] for r in rs):9.2f}"
              f"{statistics.median(r['cpu'] for r in rs):9.2f}   "
              + " ".join(f"{r['load']:.1f}" for r in rs))


if __name__ == "__main__":
    main()
