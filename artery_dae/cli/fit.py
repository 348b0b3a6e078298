"""``artery-dae fit DATA.csv``: the wall's parameters from a measured record
(:mod:`artery_dae.fitting`; with ``--scene``, a scene's in physical units)."""

from __future__ import annotations

import argparse
import json
import sys
import time

from ..fitting import FIT_DEFAULTS, FIT_PARAMETERS, JACOBIANS, fit, read_record
from ..fitting.periodic import PERIODIC_FIT_TOLERANCE
from ..fitting.physical import read_physical_record
from ..fitting.scene_fit import fit_scene
from ..folder import output_folder
from ..scenes.scene import load_scene
from ..spec import GROUPS, field_info
from .case import refuse_run_only, study_spec
from .console import PROG, stdout_to_stderr, warnings_as_lines
from .flags import HelpFormatter, add_folder_fields, add_spec_fields


def add_parser(sub) -> argparse.ArgumentParser:
    """``fit DATA.csv``: the case options of ``run`` but the output times (the data's)."""
    parser = sub.add_parser(
        "fit", help="estimate wall parameters from a measured record",
        description="Least squares of the model against a measured record (a CSV file with "
        "a header: column t and one or both of R_mid, p_mid, or R(x=X), p(x=X)); t = 0 is "
        "the start of the run the case options define, and the run ends at the record's "
        "last time. Writes fit.json (estimates, ci95, std, correlation, residuals) and "
        "fit.png into --out. Exit status: 0 done, 1 every start failed, 2 bad input or "
        "bad data.", formatter_class=HelpFormatter)
    parser.add_argument("data", metavar="DATA.csv", help="the measured record")
    parser.add_argument("--params", nargs="+", default=["c", "gamma"], choices=FIT_PARAMETERS,
                     help="parameters to estimate")
    parser.add_argument("--noise-R", type=float, default=None, help="noise standard deviation "
                     "of R_mid (default: estimated from its residuals)")
    parser.add_argument("--noise-p", type=float, default=None, help="noise standard deviation "
                     "of p_mid (default: estimated from its residuals)")
    parser.add_argument("--starts", nargs="+", default=None, metavar="NAME=V,...",
                     help="starting points, e.g. c=20,gamma=1 c=200,gamma=4 (default: the "
                     "case's values with c matched to the record's frequency)")
    parser.add_argument("--jacobian", choices=JACOBIANS, default=None,
                     help="forward sensitivities of one run (the default), or finite "
                     "differences of whole runs (a cross-check; the only one, and the "
                     "default, for a record of a scene's periodic state)")
    parser.add_argument("--max-nfev", type=int, default=30,
                     help="most least-squares evaluations per start")
    add_spec_fields(parser, tuple(g for g in GROUPS if g != "output"))
    add_folder_fields(parser, "artery-dae-fit")
    parser.add_argument("--config", metavar="FILE.toml", default=None,
                     help="read the case options from a TOML file (as for run); flags "
                     "given here override it")
    parser.add_argument("--scene", metavar="NAME_OR_FILE", default=None,
                     help="fit a physiological scene's parameters (e.g. --params r2 "
                     "compliance) to a record in physical units: a header with units in "
                     "brackets (t [s], P_mid [mmHg], R_mid [mm]); see --state; the case flags "
                     "given override the scene's fields")
    parser.add_argument("--state", choices=("periodic", "start"), default=None,
                     help="with --scene, what the record is: 'periodic' (the default for a "
                     "periodic scene) one or a few cycles of the periodic state, t = 0 the "
                     "start of a cycle, fitted at n = 16, rtol 1e-8 unless --n, --rtol are "
                     "given; 'start' (the default otherwise) t = 0 the start of the scene's "
                     "run from its steady state")
    parser.add_argument("--cycle-tolerance", type=float, default=PERIODIC_FIT_TOLERANCE,
                     help="with a record of the periodic state: the cycle-to-cycle change "
                     "of the midpoint pressure (over its pulse pressure) at which each "
                     "evaluation's cycles stop (tighter than a scene run's 1e-3: the finite "
                     "differences take differences of periodic states)")
    parser.set_defaults(**FIT_DEFAULTS)
    return parser


def command(args: argparse.Namespace) -> int:
    # Imported for this subcommand only (matplotlib); allowed in tests/test_imports.py.
    from ..fitting import charts

    refuse_run_only(args)
    scene = None
    if args.scene is not None:
        if args.config is not None:
            raise ValueError(f"config = {args.config!r} with scene = {args.scene!r}; "
                             "admissible: --config or --scene (a scene file holds the case)")
        scene = load_scene(args.scene)
        if scene.scaling is None:
            raise ValueError(f"scene = {args.scene!r} is nondimensional; admissible: a "
                             "scene in physical units (fit its records without --scene)")
    if args.state is not None and scene is None:
        raise ValueError(f"state = {args.state!r} without --scene; admissible: --state "
                         "with --scene")
    try:
        record = (read_record(args.data) if scene is None
                  else read_physical_record(args.data, scene.scaling))
    except OSError as exc:
        raise ValueError(f"data = {args.data!r} cannot be read ({exc.strerror or exc}); "
                         "admissible: a readable CSV file") from None
    noise = {k: v for k, v in (("R_mid", args.noise_R), ("p_mid", args.noise_p))
             if v is not None}
    starts = None if args.starts is None else [_start(text) for text in args.starts]
    options = {"noise": noise, "starts": starts, "max_nfev": args.max_nfev,
               "progress": _FitProgressLines()}
    if args.jacobian is not None:
        options["jacobian"] = args.jacobian
    out = output_folder(args.out, args.command)
    with stdout_to_stderr(), warnings_as_lines():
        try:
            if scene is None:
                result, lines, extra = fit(record, args.params, study_spec(args),
                                           **options), [], {}
            else:
                fields = field_info()
                changes = {name: getattr(args, name) for name in sorted(args.given)
                           if name in fields}
                done = fit_scene(record, scene, args.params, changes=changes,
                                 state=args.state, tolerance=args.cycle_tolerance,
                                 **options)
                result = done.result
                lines = done.summary_lines()[len(result.summary_lines()):]
                extra = {"scene": scene.name, "physical": done.physical,
                         "state": done.state, "cycles": done.cycles}
        except RuntimeError as exc:
            print(f"{PROG}: error: {exc}", file=sys.stderr)
            return 1
    files = {"result": str(out / "fit.json")}
    if not args.no_plots:
        files["figure"] = str(out / "fit.png")
        charts.plot_fit(result, files["figure"])
    result.save(files["result"])
    doc = {**result.to_dict(series=False), **extra, "files": files}
    if args.json:
        print(json.dumps(doc))
        return 0
    print(f"fit of {', '.join(result.params)} to {args.data} ({record.t.size} times, "
          f"{', '.join(record.names)}): {result.runs} runs, {result.wall_s:.1f} s")
    print("\n".join(result.summary_lines() + lines))
    print(f"Wrote {', '.join(files.values())}")
    return 0


class _FitProgressLines:
    """``fit``'s progress on stderr: an evaluation's line at most every ``every_s``
    seconds of ``clock`` (a run is a second or more: a line each would flood a long fit),
    each start's end always."""

    def __init__(self, every_s: float = 5.0, clock=time.monotonic, file=None) -> None:
        self.every_s, self.clock, self.file = every_s, clock, file
        self._last: float | None = None

    def __call__(self, p) -> None:
        where = (f"start {p.start}/{p.starts}" if p.stage == "start"
                 else f"second pass from start {p.start} (reweighted)")
        cost = f"cost {p.cost:.6g} (weights: {p.weights})"
        if p.done:
            text = f"{where} done: {p.evaluation} evaluations, {cost}"
        else:
            now = self.clock()
            if self._last is not None and now - self._last < self.every_s:
                return
            self._last = now
            text = f"{where}: evaluation {p.evaluation}, {cost}"
        print(f"fit {text}", file=self.file or sys.stderr, flush=True)


def _start(text: str) -> dict[str, float]:
    """``c=20,gamma=1`` -> {"c": 20.0, "gamma": 1.0}."""
    out = {}
    for part in text.split(","):
        name, eq, value = part.partition("=")
        try:
            out[name.strip()] = float(value)
        except ValueError:
            eq = ""
        if not eq:
            raise ValueError(f"--starts {text!r} is not a start; admissible: NAME=VALUE "
                             "pairs separated by commas, e.g. c=20,gamma=1") from None
    return out
