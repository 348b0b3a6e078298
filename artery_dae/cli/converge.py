"""``artery-dae converge``: observed orders of convergence of one case under refinement
(:func:`artery_dae.studies.convergence_to_folder`)."""

from __future__ import annotations

import argparse
import json
import sys

from .case import refuse_run_only, study_spec
from .console import PROG, fmt, solving
from .flags import study_parser

#: The names of artery_dae.studies.quantities.QUANTITIES (not imported here: the studies
#: load matplotlib and scipy.integrate; tests/test_cli.py checks that the two agree).
QUANTITY_NAMES = ("R_mid", "p_mid", "R_final", "St_star", "decay_rate", "R_inf", "amp_R_mid",
                  "amp_p_mid")


def add_parser(sub) -> argparse.ArgumentParser:
    """``converge``: the case options of ``run`` and the refinements."""
    converge = study_parser(
        sub, "converge", "observed orders of convergence under refinement of one case",
        "Run one case (the flags and --config of run) on refined grids (--grids, at IDA rtol "
        "--time-rtol), IDA tolerances (--rtols) or trapezoid steps (--dts), and report per "
        "--quantity the successive differences (max over the common output times and "
        "nodes), the observed orders, the Richardson extrapolation and the error estimate "
        "of the finest level. Writes convergence.csv, convergence.json and convergence.png "
        "into --out. Exit status: 0 done, 1 a run failed, 2 bad input.",
        "artery-dae-converge")
    converge.add_argument("--quantity", nargs="+", default=["R_mid"], choices=QUANTITY_NAMES,
                          help="quantities to measure")
    converge.add_argument("--grids", type=int, nargs="+", default=None,
                          help="grids n, increasing (default 50 100 200 400 when no "
                          "--rtols or --dts is given)")
    converge.add_argument("--rtols", type=float, nargs="+", default=None,
                          help="IDA tolerances, decreasing (atol = rtol / 100)")
    converge.add_argument("--dts", type=float, nargs="+", default=None,
                          help="trapezoid steps, decreasing")
    converge.add_argument("--time-rtol", type=float, default=1e-9,
                          help="IDA rtol of a grid study (atol = rtol / 100; the spec's "
                          "--rtol if tighter): the time error must stay far below the space "
                          "error")
    return converge


def command(args: argparse.Namespace) -> int:
    refuse_run_only(args)  # before the slow imports
    # Imported for this subcommand only (start-up time: the studies load matplotlib and
    # scipy.integrate); allowed in tests/test_imports.py's START_UP_IMPORTS.
    from .. import studies

    spec = study_spec(args)
    refinements = {"grids": args.grids, "rtols": args.rtols, "dts": args.dts}
    if all(v is None for v in refinements.values()):
        refinements["grids"] = [50, 100, 200, 400]
    with solving():
        try:
            result, doc = studies.convergence_to_folder(
                spec, args.out, args.quantity, time_rtol=args.time_rtol,
                plots=not args.no_plots, **refinements)
        except RuntimeError as exc:
            print(f"{PROG}: error: {exc}", file=sys.stderr)
            return 1
    if args.json:
        print(json.dumps(doc))
        return 0
    print(f"{result.refine} refinement of {result.label()} ({result.method}), "
          f"{doc['wall_s']:.1f} s")
    print("quantity     level        difference   order   error estimate")
    for row in result.rows():
        print(f"{row['quantity']:<12} {fmt(row['level']):<12} {fmt(row['difference']):<12} "
              f"{fmt(row['order']):<7} {fmt(row['error_estimate'])}")
    print(f"Wrote {', '.join(doc['files'].values())}")
    return 0
