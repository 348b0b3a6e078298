"""The round-off floor of IDA's tolerance against n (issue 13, item 5).

For each n (default 200, 800, 1600, 3200) on the default case (c = 50,
gamma = 2, relaxation), IDA integrates t in [0, T] (T = 0.05 unless
``--t-end``) at rtol = 1e-9, then at 3e-10, 1e-10, 3e-11, ... (atol =
rtol / 100), each with the step budget ``max_steps`` = 3 x the steps taken at
rtol 1e-9. The floor is the smallest rtol of that list that finishes within
the budget (the next one would cost more than 3 times as many steps). Both
treatments of the algebraic unknowns are run (``IDAOptions.algebraic_atol``):
"same" (atol on every component, the behaviour before) and "auto" (atol of
the algebraic p raised to 100 times its round-off). Step counts are
deterministic for a given machine's floating point; no timing is used.

Also printed: the estimate of the floor that :func:`artery_dae.solvers.ida.
tolerance_floor` uses for the warning, to compare with the measured one.

Run ``python -m validation.floor`` (about 3 minutes on 2 cores; ``--sizes 20 50``
for the small grids of the fit).
"""

from __future__ import annotations

import argparse
import warnings

from artery_dae import (
    GridParameters,
    IDAOptions,
    PhysicalParameters,
    SolverFailure,
    build_problem,
    solve_ida,
)
from artery_dae.solvers.ida import ToleranceWarning, tolerance_floor

RTOLS = (1e-9, 3e-10, 1e-10, 3e-11, 1e-11, 3e-12, 1e-12)
FACTOR = 3


def steps(problem, t_end: float, rtol: float, mode: str, budget: int) -> int | None:
    """IDA's steps over [0, t_end], or None if it exceeds ``budget``."""
    options = IDAOptions(rtol=rtol, atol=rtol / 100, max_steps=budget, algebraic_atol=mode)
    try:
        return solve_ida(problem, t_end, options, dt_out=t_end / 10).stats["steps"]
    except SolverFailure:
        return None


def floor(problem, t_end: float, mode: str) -> tuple[float, list[tuple[float, int | None]]]:
    """The smallest rtol of RTOLS within FACTOR x the steps at 1e-9, and the counts."""
    base = steps(problem, t_end, RTOLS[0], mode, 200_000)
    if base is None:
        raise RuntimeError("rtol 1e-9 exceeded 200 000 steps")
    counts = [(RTOLS[0], base)]
    best = RTOLS[0]
    for rtol in RTOLS[1:]:
        k = steps(problem, t_end, rtol, mode, FACTOR * base)
        counts.append((rtol, k))
        if k is None:
            break
        best = rtol
    return best, counts


def main(argv: list[str] | None = None) -> None:
    """Print the floor table (before / after) and the warning's estimate."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=[200, 800, 1600, 3200])
    parser.add_argument("--t-end", type=float, default=0.05)
    args = parser.parse_args(argv)
    # The runs below the floor are the point of this script: no warning for each.
    warnings.simplefilter("ignore", ToleranceWarning)
    print(f"t in [0, {args.t_end}], atol = rtol/100; floor: smallest rtol with steps <= "
          f"{FACTOR} x steps(rtol 1e-9); '-' = over that budget")
    for n in args.sizes:
        problem = build_problem(PhysicalParameters(), GridParameters(n=n))
        for mode in ("same", "auto"):
            best, counts = floor(problem, args.t_end, mode)
            shown = ", ".join(f"{r:.0e}: {'-' if k is None else k}" for r, k in counts)
            estimate = tolerance_floor(problem, IDAOptions(algebraic_atol=mode))
            print(f"n = {n:5d}  {mode:4s}  floor {best:.0e}  (estimate {estimate:.1e})  "
                  f"steps {shown}", flush=True)


if __name__ == "__main__":
    main()
