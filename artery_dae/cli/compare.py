"""``artery-dae compare``: work-precision of one case, IDA against the trapezoidal rule
(:func:`artery_dae.studies.work_precision_to_folder`)."""

from __future__ import annotations

import argparse
import json
import sys
from typing import Any

from ..params import LAYOUT_NAMES
from .case import refuse_run_only, study_spec
from .console import fmt, solving
from .flags import study_parser


def add_parser(sub) -> argparse.ArgumentParser:
    """``compare``: the case options of ``run``, the methods and their settings."""
    compare = study_parser(
        sub, "compare", "work-precision: IDA against the trapezoidal rule",
        "Run one case (the flags and --config of run) with IDA at each of --rtols and "
        "--max-orders and the trapezoidal rule at each of --dts (and scipy's solve_ivp BDF "
        "and Radau at --ivp-rtols), and measure the CPU time and the errors of R against a "
        "reference run (IDA at --reference-rtol): at the final time, max over t at x = L/2, "
        "L2 over the outputs. Each run is limited to --max-wall-s seconds (default 120). "
        "Each point is appended to work_precision.csv as it is measured (the file is "
        "started afresh); writes work_precision.json and work_precision.png into --out.",
        "artery-dae-compare")
    compare.add_argument("--rtols", type=float, nargs="+",
                         default=[1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8], help="IDA tolerances")
    compare.add_argument("--max-orders", type=int, nargs="+", default=[5, 2],
                         help="IDA's largest BDF orders")
    compare.add_argument("--dts", type=float, nargs="+", default=[4e-3, 2e-3, 1e-3, 5e-4,
                                                                         2.5e-4],
                         help="trapezoid steps")
    compare.add_argument("--ivp-rtols", type=float, nargs="+", default=[],
                         help="solve_ivp BDF and Radau tolerances on the ODE form (none by "
                         "default: its dense Jacobian is slow at n = 200)")
    compare.add_argument("--reference-rtol", type=float, default=1e-10,
                         help="IDA tolerance of the reference run (atol = rtol / 100)")
    compare.add_argument("--layouts", nargs="+", default=None, choices=LAYOUT_NAMES,
                         help="run IDA and the trapezoid in each of these layouts (default: "
                         "--layout's); with two or more, the reference is on 4 n cells in "
                         "the highest-order layout given, so that the errors hold the space "
                         "error too (the layouts' error against CPU at equal tolerances)")
    compare.add_argument("--repeats", type=int, default=1,
                         help="runs of each method; the CPU time is their median (the "
                         "machine is shared and noisy)")
    return compare


def command(args: argparse.Namespace) -> int:
    refuse_run_only(args)  # before the slow imports
    # Imported for this subcommand only (start-up time); see converge.command.
    from .. import studies

    spec = study_spec(args)
    layouts = args.layouts or [None]
    methods = studies.default_methods(ida_rtols=args.rtols, max_orders=args.max_orders,
                                      dts=args.dts, ivp_rtols=args.ivp_rtols,
                                      layouts=layouts)
    refine, ref_layout = 1, None
    if len(layouts) > 1:
        refine = 4
        ref_layout = "staggered4" if "staggered4" in layouts else layouts[0]

    def shown_point(p: dict[str, Any]) -> None:
        print(_point_line(p), file=sys.stderr, flush=True)

    with solving():
        result, doc = studies.work_precision_to_folder(
            spec, args.out, methods, reference_rtol=args.reference_rtol,
            max_wall_s=args.max_wall_s, progress=shown_point, repeats=args.repeats,
            plots=not args.no_plots, reference_refine=refine, reference_layout=ref_layout)
    ok = [p for p in result.points if p["status"] == "ok"]
    if args.json:
        print(json.dumps(doc))
    else:
        print(f"work-precision of {spec.label()} against IDA rtol {args.reference_rtol:g} "
              f"({result.reference['cpu_s']:.2f} s CPU), {doc['wall_s']:.1f} s")
        print("method         setting   status   cpu_s     max_t R(L/2) err  L2 error     "
              "final error")
        for p in result.points:
            print(f"{p['family']:<14} {p['setting']:<9g} {p['status']:<8} "
                  f"{fmt(p['cpu_s']):<9} {fmt(p['mid_error']):<17} "
                  f"{fmt(p['l2_error']):<12} {fmt(p['final_error'])}")
        print(f"Wrote {', '.join(doc['files'].values())}")
    return 0 if ok else 1


def _point_line(p: dict[str, Any]) -> str:
    """``compare``'s progress line of a point: the max over t and the L2 errors first (a
    settled run's final error is flat, about 1e-9 from rtol 1e-3 to 1e-5), final last."""
    return (f"{p['family']} {p['setting_name']} {p['setting']:g}: {p['status']}, cpu "
            f"{fmt(p['cpu_s'])} s, max_t R(L/2) error {fmt(p['mid_error'])}, L2 error "
            f"{fmt(p['l2_error'])}, final error {fmt(p['final_error'])}"
            + (f" ({p['reason']})" if p["reason"] else ""))
