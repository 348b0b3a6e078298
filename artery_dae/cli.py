"""Command line: ``artery-dae run``, ``modes``, ``converge``, ``compare``, ``fit``, ``scenes``.

``run --scene NAME_OR_FILE`` runs a physiological scene in physical units (a built-in
scene, ``artery-dae scenes`` lists them, or a scene file; ``docs/scenes.md``): the flags
given override the scene's fields (:func:`artery_dae.scenes.runner.run_scene_to_folder`).

``converge`` and ``compare`` take the case options of ``run`` (the same flags and
``--config`` files) and run the studies of :mod:`artery_dae.studies`; ``fit`` takes
them too (but the output times, which are the record's) and fits the wall
(:mod:`artery_dae.fitting`).

Exit status: 0 success, 1 solver failure (the partial solution is saved as
``partial_solution.npz``) or no initial state, 2 bad input (one line on
stderr, no traceback), 130 interrupted by Ctrl-C (the partial solution is
saved). ``run --config case.toml`` reads the run options from a TOML file
(:mod:`artery_dae.config`); flags override it. Every run folder gets
``summary.json``, ``run.json`` (resolved options, versions, timings, exit
status) and ``config.toml`` (reruns the case).

This module parses, calls the library and prints: the run is
:func:`artery_dae.runner.run_to_folder`, the checks of the options
:mod:`artery_dae.policy`, the record :mod:`artery_dae.record`, the studies'
folders :mod:`artery_dae.studies.folders`.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import os
import re
import sys
import time
import warnings
from collections.abc import Iterator, Sequence
from typing import Any

from . import policy
from .analysis import deformation_line
from .config import FOLDER_CHOICES, FOLDER_OPTIONS, load_config, run_options
from .fitting import FIT_DEFAULTS, FIT_PARAMETERS, JACOBIANS, fit, read_record
from .fitting.periodic import PERIODIC_FIT_TOLERANCE
from .fitting.physical import read_physical_record
from .fitting.scene_fit import fit_scene
from .folder import output_folder
from .params import LAYOUT_NAMES
from .problem import InitialStateError
from .runner import run_to_folder
from .scenes.runner import run_scene_to_folder
from .scenes.scene import BUILTIN, load_scene
from .solvers import METHODS
from .solvers.trapezoid import StepWarning
from .spec import GROUPS, FieldInfo, RunSpec, field_info
from .threads import passive_openmp

PROG = "artery-dae"
#: The names of artery_dae.studies.quantities.QUANTITIES (not imported here: the studies
#: load matplotlib and scipy.integrate; tests/test_cli.py checks that the two agree).
QUANTITY_NAMES = ("R_mid", "p_mid", "R_final", "St_star", "decay_rate", "R_inf", "amp_R_mid",
                  "amp_p_mid")


class _Parser(argparse.ArgumentParser):
    """argparse that reports usage errors as one line with exit status 2, and that takes
    ``-1e-8`` for a negative number, not for an option (argparse's own pattern has no
    exponent, so ``--atol -1e-8`` was "expected one argument")."""

    def __init__(self, *args, **kwargs) -> None:
        super().__init__(*args, **kwargs)
        self._negative_number_matcher = _NEGATIVE_NUMBER

    def error(self, message: str) -> None:  # noqa: D401
        raise _UsageError(message)


_NEGATIVE_NUMBER = re.compile(r"^-(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?$|^-(inf|nan)$")


class _UsageError(Exception):
    pass


def _add_field(parser: argparse.ArgumentParser, info) -> None:
    """One flag of a run-specification field (or a folder option)."""
    names = [info.flag] + ["--" + alias.replace("_", "-") for alias in info.aliases]
    if info.kind is bool:
        parser.add_argument(*names, dest=info.name, action="store_true", help=info.help)
        return
    if info.kind is tuple and getattr(info, "count", 0):  # numbers: --taper 1.0 0.8
        parser.add_argument(*names, dest=info.name, nargs=info.count, type=float,
                            default=info.default, metavar="X", help=info.help)
        return
    if info.kind is tuple:  # one or more names: --sensitivities c gamma
        parser.add_argument(*names, dest=info.name, nargs="+", default=info.default,
                            choices=info.choices, metavar="NAME", help=info.help)
        return
    parser.add_argument(*names, dest=info.name, type=info.kind, default=info.default,
                        choices=info.choices, help=info.help)


def _add_spec_fields(parser: argparse.ArgumentParser, groups: tuple[str, ...]) -> None:
    """The flags of the run specification's fields in ``groups``, as the spec defines them,
    under one heading per group in ``--help``."""
    headings = {group: parser.add_argument_group(f"{group} options") for group in groups}
    for info in field_info().values():
        if info.group in groups:
            _add_field(headings[info.group], info)


class _HelpFormatter(argparse.ArgumentDefaultsHelpFormatter):
    """Defaults in the help, except where there is none to show (None, a flag's False):
    those fields say in their own help what applies."""

    def _get_help_string(self, action: argparse.Action) -> str:
        if action.default in (None, False):
            return action.help or ""
        return super()._get_help_string(action)


def _parser() -> argparse.ArgumentParser:
    return _parsers()[0]


def _parsers() -> tuple[argparse.ArgumentParser, argparse.ArgumentParser]:
    """The command line parser and its ``run`` subparser (flags from :class:`RunSpec`)."""
    parser = _Parser(prog=PROG, description="Pulse and pressure waves in a deformable artery.")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    run = sub.add_parser(
        "run",
        help="simulate one case and write data and figures",
        description="Simulate one case (defaults: the paper's relaxation run, c = 50, "
        "gamma = 2, n = 200, t_end = 10, IDA at rtol 1e-6) and write solution.npz, "
        "R_mid.png, p_mid.png, R_spacetime.png, summary.json, run.json (options, versions, "
        "timings) and config.toml (reruns the case with --config) into --out. --method trapezoid "
        "runs the paper's fixed-step trapezoidal rule instead. Exit status: 0 done, "
        "1 solver failure (partial_solution.npz saved), 2 bad input, 130 Ctrl-C "
        "(partial_solution.npz saved).",
        formatter_class=_HelpFormatter,
    )
    _add_spec_fields(run, GROUPS)
    for name, (kind, default, help_text) in FOLDER_OPTIONS.items():
        _add_field(run, FieldInfo(name, kind, default, "folder", help_text,
                                  FOLDER_CHOICES.get(name)))
    run.add_argument("--config", metavar="FILE.toml", default=None,
                     help="read these options from a TOML file (keys as the flags, with "
                     "underscores: t_end = 5.0); flags given here override it")
    run.add_argument("--scene", metavar="NAME_OR_FILE", default=None,
                     help="run a physiological scene in physical units: a built-in scene "
                     "(artery-dae scenes lists them) or a scene file (docs/scenes.md); the "
                     "flags given here override its fields (in model units: --n 100; "
                     "--target-error is then the midpoint pressure's error in the scene's "
                     "pressure unit, 0.05 for mmHg); "
                     "writes probes.csv, summary.json, fields.nc, last_cycle.png, "
                     "inflow.csv and scene.toml into --out")
    sub.add_parser("scenes", help="list the built-in scenes, one line each",
                   description="List the built-in physiological scenes (run one with "
                   "artery-dae run --scene NAME): name and title, one line each.")
    modes = sub.add_parser(
        "modes",
        help="linear modes about the static state (no time integration)",
        description="Lowest modes of the semi-discrete model linearised about the static "
        "membrane under p_ref: frequency St and decay rate of each, and St_star, "
        "decay_rate of the lowest oscillatory mode seen at x = L/2.",
        formatter_class=_HelpFormatter,
    )
    _add_spec_fields(modes, ("physics", "grid"))
    modes.add_argument("--k", type=int, default=24, help="number of eigenvalues computed")
    modes.add_argument("--json", action="store_true", help="print one JSON object")
    converge = _study_parser(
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
    compare = _study_parser(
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
    parser.spec_commands = {"run": run, "converge": converge, "compare": compare,
                            "fit": _fit_parser(sub)}
    return parser, run


def _fit_parser(sub) -> argparse.ArgumentParser:
    """``fit DATA.csv``: the case options of ``run`` but the output times (the data's)."""
    parser = sub.add_parser(
        "fit", help="estimate wall parameters from a measured record",
        description="Least squares of the model against a measured record (a CSV file with "
        "a header: column t and one or both of R_mid, p_mid, or R(x=X), p(x=X)); t = 0 is "
        "the start of the run the case options define, and the run ends at the record's "
        "last time. Writes fit.json (estimates, ci95, std, correlation, residuals) and "
        "fit.png into --out. Exit status: 0 done, 1 every start failed, 2 bad input or "
        "bad data.", formatter_class=_HelpFormatter)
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
    _add_spec_fields(parser, tuple(g for g in GROUPS if g != "output"))
    for option, (kind, default, text) in FOLDER_OPTIONS.items():
        _add_field(parser, FieldInfo(option, kind, "artery-dae-fit" if option == "out"
                                  else default, "folder", text, FOLDER_CHOICES.get(option)))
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


def _study_parser(sub, name: str, help_text: str, description: str,
                  out: str) -> argparse.ArgumentParser:
    """A subcommand with the case options of ``run`` (spec fields, folder options, --config)."""
    study = sub.add_parser(name, help=help_text, description=description,
                           formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    _add_spec_fields(study, GROUPS)
    for option, (kind, default, text) in FOLDER_OPTIONS.items():
        _add_field(study, FieldInfo(option, kind, out if option == "out" else default,
                                    "folder", text, FOLDER_CHOICES.get(option)))
    study.add_argument("--config", metavar="FILE.toml", default=None,
                       help="read the case options from a TOML file (as for run); flags "
                       "given here override it")
    return study


def _args_spec(args: argparse.Namespace) -> RunSpec:
    """The run specification of every field the subcommand has flags for (the others at
    their defaults)."""
    return RunSpec(**{name: getattr(args, name) for name in field_info() if hasattr(args, name)})


def _modes(args: argparse.Namespace) -> int:
    # Imported for this subcommand only (start-up time: the eigensolver loads
    # scipy.sparse.linalg); allowed in tests/test_imports.py's START_UP_IMPORTS.
    from .modes import linear_modes, lowest_oscillatory_mode

    spec = _args_spec(args)  # modes has the physics and grid flags only
    physics = spec.physics()
    found = linear_modes(physics, spec.grid(), k=args.k)
    low = lowest_oscillatory_mode(found)
    result = {"c": physics.c, "gamma": physics.gamma, "n": args.n, "layout": args.layout,
              "St_star": low.St, "decay_rate": low.decay_rate,
              "modes": [m.to_dict() for m in found]}
    if args.json:
        print(json.dumps(result))
    else:
        print(f"lowest oscillatory mode seen at x = L/2: St* = {low.St:.6g}, "
              f"decay rate = {low.decay_rate:.6g}")
        print("      St   decay rate   R(L/2) weight")
        for m in found:
            print(f"{m.St:8.4f}   {m.decay_rate:10.5g}   {m.R_mid_weight:6.3f}")
    return 0


class _Progress:
    """Progress on stderr once a run has lasted more than a couple of seconds."""

    def __init__(self, delay_s: float = 2.0) -> None:
        self.start = time.perf_counter()
        self.delay = delay_s
        self.tty = sys.stderr.isatty()
        self._last_line = 0.0
        self.shown = False

    def __call__(self, t: float, t_end: float, steps: int) -> None:
        elapsed = time.perf_counter() - self.start
        if elapsed < self.delay:
            return
        text = f"t = {t:.4g} / {t_end:g} ({100 * t / t_end:.0f}%), {steps} steps, {elapsed:.0f} s"
        if self.tty:
            print("\r" + text + "   ", end="", file=sys.stderr, flush=True)
            self.shown = True
        elif not self._last_line or elapsed - self._last_line >= 10.0:
            self._last_line = elapsed
            print(text, file=sys.stderr, flush=True)

    def close(self) -> None:
        if self.shown:
            print(file=sys.stderr)


@contextlib.contextmanager
def _stdout_to_stderr() -> Iterator[None]:
    """Send file descriptor 1 to stderr: SUNDIALS prints its error messages on stdout,
    which would corrupt the --json output."""
    sys.stdout.flush()
    try:
        saved = os.dup(1)
    except OSError:  # no real stdout (captured): nothing to protect
        yield
        return
    try:
        os.dup2(2, 1)
        yield
    finally:
        sys.stdout.flush()
        os.dup2(saved, 1)
        os.close(saved)


def warn(message: str) -> None:
    """One line ``artery-dae: warning: ...`` on stderr."""
    print(f"{PROG}: warning: {message}", file=sys.stderr, flush=True)


@contextlib.contextmanager
def _warnings_as_lines() -> Iterator[None]:
    """Every warning as one line ``artery-dae: warning: ...`` on stderr, as it is issued,
    each distinct one once.

    The package's own (a step too long for the physics, a tolerance below the floor) are
    shown by their message alone; any other (numpy's overflow, say) with its category.
    Python's ``showwarning`` is replaced for the block rather than recording the warnings:
    a recorder that printed through ``showwarning`` inside its own ``catch_warnings`` would
    append each printed warning to the list it loops over, and never return.
    """
    seen: set[tuple[type, str]] = set()

    def show(message, category, filename, lineno, file=None, line=None) -> None:
        key = (category, str(message))
        if key in seen:
            return
        seen.add(key)
        text = " ".join(str(message).split())
        own = category.__module__.split(".")[0] == "artery_dae"
        warn(text if own else f"{category.__name__}: {text}")

    with warnings.catch_warnings():
        warnings.simplefilter("always", StepWarning)
        warnings.showwarning = show
        yield


@contextlib.contextmanager
def _solving() -> Iterator[None]:
    """Around the build and the time stepping of ``run``: stdout to stderr (SUNDIALS) and
    every warning as one line."""
    with _stdout_to_stderr(), _warnings_as_lines():
        yield


def _case_spec(args: argparse.Namespace) -> RunSpec:
    """The run specification of the flags (and the config file), with the options the case
    leaves unread refused (a flag) or put back to their defaults (from the file, a
    warning); not yet built: ``build_run`` checks every field and combination."""
    spec, lines = policy.unused_options(_args_spec(args), args.given, args.from_file,
                                        args.config)
    for line in lines:
        warn(line)
    return spec


def _refuse_run_only(args: argparse.Namespace) -> None:
    """``converge``, ``compare`` and ``fit`` refuse ``run``'s own options as flags and warn
    of them from a file (:func:`artery_dae.policy.refuse_run_only`)."""
    _, lines = policy.refuse_run_only(
        RunSpec(**{name: getattr(args, name) for name in policy.RUN_ONLY}), args.command,
        args.given, args.config)
    for line in lines:
        warn(line)


def _study_spec(args: argparse.Namespace) -> RunSpec:
    """The case of ``converge``, ``compare`` and ``fit``: :func:`_case_spec` without the
    options of ``run`` only (refused or warned of by :func:`_refuse_run_only`)."""
    return _case_spec(args).replace(**dict.fromkeys(policy.RUN_ONLY))


def _scenes() -> int:
    width = max(map(len, BUILTIN))
    for name in BUILTIN:
        print(f"{name:<{width}}  {load_scene(name).title}")
    return 0


def _run_scene(args: argparse.Namespace) -> int:
    """``run --scene``: the scene, the flags given as its changes; the summary printed."""
    if args.config is not None:
        raise ValueError(f"config = {args.config!r} with scene = {args.scene!r}; admissible: "
                         "--config or --scene (a scene file holds the whole case)")
    scene = load_scene(args.scene)
    fields = field_info()
    changes = {name: getattr(args, name) for name in sorted(args.given) if name in fields}

    def progress(cycle: int, change: float) -> None:
        print(f"{PROG}: {scene.name}: cycle {cycle}, change {change:.3g}", file=sys.stderr,
              flush=True)

    with _solving():
        result, paths = run_scene_to_folder(scene, args.out, changes=changes,
                                            figures=not args.no_plots, progress=progress)
    summary = result.summary()
    if args.json:
        print(json.dumps(summary))
        return 0
    u = summary["units"]
    mid = summary["sites"]["mid"]
    cycles = summary.get("cycles")
    ran = (f"{cycles['cycles']} cycles (periodic: {cycles['periodic']}, last change "
           f"{_fmt(cycles['last_change'])})" if cycles else "one run")
    print(f"{scene.name}: {ran}, {result.solution.stats['steps']} steps "
          f"({result.solution.stats['cpu_s']:.1f} s CPU).\n"
          f"midpoint, last cycle: P {mid['systolic']:.4g}/{mid['diastolic']:.4g} "
          f"(mean {mid['mean']:.4g}) {u['pressure']}, peak Q {mid['peak_flow']:.4g} "
          f"{u['flow']}, dr {mid['dr_max']:.4g} {u['length']}\n"
          + _scene_target_line(summary) +
          f"Wrote {', '.join(str(p) for p in paths.values())}")
    return 0


def _scene_target_line(summary: dict) -> str:
    est = summary.get("target_error")
    if est is None:
        return ""
    c, parts = est["chosen"], est["parts"]
    return (f"target {est['target']:g} {est['unit']}: estimate {est['estimate']:.3g} "
            f"(space {parts['space']:.2g}, time {parts['time']:.2g}, periodic "
            f"{parts['periodic']:.2g}) at n = {c['n']}, rtol {c['rtol']:g}, tolerance "
            f"{c['tolerance']:.3g}{'' if est['met'] else ' (not met)'}\n")


def _run(args: argparse.Namespace, argv: Sequence[str]) -> int:
    if args.scene is not None:
        return _run_scene(args)
    progress = _Progress()
    folder = {name: getattr(args, name) for name in FOLDER_OPTIONS}
    try:
        outcome = run_to_folder(
            _args_spec(args), args.out, plots=not args.no_plots, folder_options=folder,
            given=args.given, from_file=args.from_file, config_file=args.config,
            command=[PROG, *argv], progress=progress, solving=_solving, warn=warn)
    finally:
        progress.close()
    summary, files, failure = outcome.summary, outcome.files, outcome.failure
    for line in summary.get("warnings", []):
        warn(line)
    if args.json:
        print(json.dumps(summary))
    elif not failure:
        print(
            f"{METHODS[args.method].display_name} reached t = {summary['t_end']:g} in "
            f"{summary['steps']} steps "
            f"({summary['cpu_s']:.1f} s CPU).\n"
            f"R(L/2) final = {summary['R_mid_final']:.6f}; flow rate Q = R^2 u final: "
            f"left {summary['Q_left_final']:.6g}, right {summary['Q_right_final']:.6g}\n"
            + (f"({summary['outflow_note']})\n" if "outflow_note" in summary else "") +
            deformation_line(summary) + _oscillation_line(summary) + _target_line(summary) +
            _sensitivity_line(summary) +
            f"Wrote {', '.join(files.values())}"
        )
    if outcome.status == "interrupted":
        print(f"{PROG}: interrupted at t = {failure.t_reached:.6g} of {args.t_end:g}; "
              f"partial solution saved to {files['solution']}", file=sys.stderr)
    elif failure:
        print(f"{PROG}: solver failed at t = {failure.t_reached:.6g}: {failure.reason}; "
              f"partial solution saved to {files['solution']}", file=sys.stderr)
    return outcome.exit_code


def _fmt(value: Any) -> str:
    return "-" if value is None else f"{value:.4g}" if isinstance(value, float) else str(value)


def _converge(args: argparse.Namespace) -> int:
    _refuse_run_only(args)  # before the slow imports
    # Imported for this subcommand only (start-up time: the studies load matplotlib and
    # scipy.integrate); allowed in tests/test_imports.py's START_UP_IMPORTS.
    from . import studies

    spec = _study_spec(args)
    refinements = {"grids": args.grids, "rtols": args.rtols, "dts": args.dts}
    if all(v is None for v in refinements.values()):
        refinements["grids"] = [50, 100, 200, 400]
    with _solving():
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
        print(f"{row['quantity']:<12} {_fmt(row['level']):<12} {_fmt(row['difference']):<12} "
              f"{_fmt(row['order']):<7} {_fmt(row['error_estimate'])}")
    print(f"Wrote {', '.join(doc['files'].values())}")
    return 0


def _compare(args: argparse.Namespace) -> int:
    _refuse_run_only(args)  # before the slow imports
    # Imported for this subcommand only (start-up time); see _converge.
    from . import studies

    spec = _study_spec(args)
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

    with _solving():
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
                  f"{_fmt(p['cpu_s']):<9} {_fmt(p['mid_error']):<17} "
                  f"{_fmt(p['l2_error']):<12} {_fmt(p['final_error'])}")
        print(f"Wrote {', '.join(doc['files'].values())}")
    return 0 if ok else 1


def _point_line(p: dict[str, Any]) -> str:
    """``compare``'s progress line of a point: the max over t and the L2 errors first (a
    settled run's final error is flat, about 1e-9 from rtol 1e-3 to 1e-5), final last."""
    return (f"{p['family']} {p['setting_name']} {p['setting']:g}: {p['status']}, cpu "
            f"{_fmt(p['cpu_s'])} s, max_t R(L/2) error {_fmt(p['mid_error'])}, L2 error "
            f"{_fmt(p['l2_error'])}, final error {_fmt(p['final_error'])}"
            + (f" ({p['reason']})" if p["reason"] else ""))


def _target_line(summary: dict) -> str:
    """The targeted run's estimate and choice (empty for a plain run)."""
    est, chosen = summary.get("error_estimate"), summary.get("chosen")
    if est is None or chosen is None:
        return ""
    return (f"target error {est['target']:g}: estimated max |R - R_exact| {est['R_max']:.3g} "
            f"(space {est['space']:.3g}, time {est['time']:.3g}) at n = {chosen['n']}, rtol = "
            f"{chosen['rtol']:g}; {len(chosen['trials'])} trials, "
            f"{chosen['cost_cpu_s']:.1f} s CPU\n")


def _sensitivity_line(summary: dict) -> str:
    """The text summary's line of the sensitivities (empty for a run without)."""
    sens = summary.get("sensitivities")
    if not sens:
        return ""
    parts = [f"|dR/d{k}| {sens['max_abs_dR_mid'][k]:.4g}, |dp/d{k}| "
             f"{sens['max_abs_dp_mid'][k]:.4g}" for k in sens["names"]]
    return f"sensitivities at x = L/2, max over t: {'; '.join(parts)}\n"


def _fit(args: argparse.Namespace) -> int:
    # Imported for this subcommand only (matplotlib); allowed in tests/test_imports.py.
    from .fitting import charts

    _refuse_run_only(args)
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
    with _stdout_to_stderr(), _warnings_as_lines():
        try:
            if scene is None:
                result, lines, extra = fit(record, args.params, _study_spec(args),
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


def _oscillation_line(summary: dict) -> str:
    if summary.get("St_star") is not None:
        return (f"natural frequency St* = {summary['St_star']:.5f}, decay rate = "
                f"{summary['decay_rate']:.5f}\n")
    if summary.get("amp_R_mid") is not None:
        return (f"forced amplitudes at x = L/2: R {summary['amp_R_mid']:.4e}, "
                f"p {summary['amp_p_mid']:.4e}\n")
    return f"({summary.get('oscillation_note', 'no oscillation measure')})\n"


def _parse(argv: Sequence[str]) -> argparse.Namespace:
    """Parse; for ``run --config FILE`` the file's options become the defaults and the
    command line is parsed again, so that every flag given wins, even one equal to the
    built-in default.

    The same for ``converge`` and ``compare``, which take the case options of ``run``.
    ``args.given`` is the set of run options given as flags, ``args.from_file`` those
    set by the config file (both empty for ``modes``).
    """
    parser, _ = _parsers()
    args = parser.parse_args(argv)
    args.given, args.from_file = set(), set()
    if args.command not in parser.spec_commands:
        return args
    command = args.command
    options = run_options()
    parser.spec_commands[command].set_defaults(**dict.fromkeys(options, _UNSET))
    flagged = parser.parse_args(argv)
    given = {k for k, v in vars(flagged).items() if k in options and v is not _UNSET}
    from_file: dict[str, Any] = {}
    if args.config is not None:
        from_file = load_config(args.config, options)
    parser, _ = _parsers()
    parser.spec_commands[command].set_defaults(**from_file)
    args = parser.parse_args(argv)
    args.given, args.from_file = given, set(from_file) - given
    return args


#: A default that no flag can produce: tells the flags given from those left out.
_UNSET = object()


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``artery-dae`` console script; returns the exit status."""
    argv = list(sys.argv[1:] if argv is None else argv)
    # Before scikit-sundae loads libgomp: its threads then sleep, not spin, while they wait.
    passive_openmp()
    try:
        args = _parse(argv)
        if args.command == "run":
            return _run(args, argv)
        if args.command == "modes":
            return _modes(args)
        if args.command == "converge":
            return _converge(args)
        if args.command == "compare":
            return _compare(args)
        if args.command == "fit":
            return _fit(args)
        if args.command == "scenes":
            return _scenes()
    except (_UsageError, ValueError) as exc:
        print(f"{PROG}: error: {exc}", file=sys.stderr)
        return 2
    except InitialStateError as exc:
        print(f"{PROG}: error: {exc}", file=sys.stderr)
        return 1
    except MemoryError:
        print(f"{PROG}: error: out of memory (try a smaller n or fewer output times)",
              file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print(f"{PROG}: interrupted before the time stepping; nothing to save",
              file=sys.stderr)
        return 130
    except BrokenPipeError:
        # The reader of stdout left (``artery-dae modes | head``): no traceback, and no
        # second error when Python flushes stdout at exit.
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 1
    return 2


if __name__ == "__main__":
    sys.exit(main())
