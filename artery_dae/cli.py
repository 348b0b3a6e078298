"""Command line: ``artery-dae run`` and ``artery-dae modes``.

Exit status: 0 success, 1 solver failure (the partial solution is saved as
``partial_solution.npz``) or no initial state, 2 bad input (one line on
stderr, no traceback), 130 interrupted by Ctrl-C (the partial solution is
saved). ``run --config case.toml`` reads the run options from a TOML file
(:mod:`artery_dae.config`); flags override it. Every run folder gets
``summary.json``, ``run.json`` (resolved options, versions, timings, exit
status) and ``config.toml`` (reruns the case).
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
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

from . import analysis, plots
from .config import Option, dump_toml, load_config, options_from_parser, versions
from .modes import linear_modes, lowest_oscillatory_mode
from .params import LAYOUT_NAMES, GridParameters, PhysicalParameters, shown
from .scenarios import SCENARIOS, T0, InitialStateError, Scenario, build_problem
from .solution import RunInterrupted, Solution, SolverFailure, package_version
from .solvers import METHODS, IDAOptions, TrapezoidOptions
from .solvers.base import check_output_size, output_times
from .solvers.trapezoid import StepWarning, step_count

PROG = "artery-dae"
_METHOD_NAMES = {"ida": "IDA", "trapezoid": "The trapezoidal rule"}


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


def _add_case_arguments(parser: argparse.ArgumentParser) -> None:
    """The wall and grid options that every subcommand shares."""
    parser.add_argument("--c", type=float, default=50.0, help="wall parameter c (5..1000)")
    parser.add_argument("--gamma", type=float, default=2.0,
                        help="wall viscosity gamma (0, or >= 1e-12)")
    parser.add_argument("--n", type=int, default=200, help="number of cells (even, >= 4)")
    parser.add_argument("--layout", choices=LAYOUT_NAMES, default=LAYOUT_NAMES[0],
                        help="grid layout: velocity at the midpoints (staggered, no undamped "
                        "grid-scale modes) or the paper's (velocity at the nodes)")
    parser.add_argument("--allow-inadmissible-c", action="store_true",
                        help="accept any c > 0 outside the paper's admissible range 5..1000")


def _parser() -> argparse.ArgumentParser:
    return _parsers()[0]


def _parsers() -> tuple[argparse.ArgumentParser, argparse.ArgumentParser]:
    """The command line parser and its ``run`` subparser."""
    parser = _Parser(prog=PROG, description="Pulse and pressure waves in a deformable artery.")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    run = sub.add_parser(
        "run",
        help="simulate one case and write data and figures",
        description="Simulate one case (defaults: the paper's relaxation run, c = 50, "
        "gamma = 2, n = 200, t_end = 10, IDA at rtol 1e-6) and write solution.npz, "
        "R_mid.png, R_spacetime.png, summary.json, run.json (options, versions, timings) "
        "and config.toml (reruns the case with --config) into --out. --method trapezoid "
        "runs the paper's fixed-step trapezoidal rule instead. Exit status: 0 done, "
        "1 solver failure (partial_solution.npz saved), 2 bad input, 130 Ctrl-C "
        "(partial_solution.npz saved).",
        formatter_class=argparse.ArgumentDefaultsHelpFormatter,
    )
    _add_case_arguments(run)
    run.add_argument("--t-end", type=float, default=10.0, help="final time")
    run.add_argument("--dt-out", type=float, default=0.01,
                     help="spacing of the output times (at most t_end)")
    run.add_argument("--method", choices=tuple(METHODS), default="ida",
                     help="time integrator: SUNDIALS IDA (adaptive BDF) or the fixed-step "
                     "trapezoidal rule")
    run.add_argument("--rtol", type=float, default=1e-6, help="IDA relative tolerance")
    run.add_argument("--atol", type=float, default=1e-8, help="IDA absolute tolerance")
    run.add_argument("--dt", type=float, default=1e-3, help="trapezoid time step")
    run.add_argument("--max-steps", type=int, default=5_000_000, help="step budget")
    run.add_argument("--max-wall-s", type=float, default=None,
                     help="wall-clock limit of the time stepping, in seconds")
    run.add_argument("--scenario", choices=SCENARIOS, default="relaxation",
                     help="end pressures: (3.6) relaxation or (3.7) forced")
    run.add_argument("--eps", type=float, default=1.0, help="forcing amplitude (forced)")
    run.add_argument("--st", type=float, default=1.0, help="forcing Strouhal number (forced)")
    run.add_argument("--end", choices=("right", "left"), default="right",
                     help="forced end (forced)")
    run.add_argument("--dp", type=float, default=1.0,
                     help="pressure drop of the initial viscous steady flow")
    run.add_argument("--out", default="artery-dae-out", help="output folder")
    run.add_argument("--json", action="store_true",
                     help="print one JSON summary on stdout instead of the text summary")
    run.add_argument("--no-plots", action="store_true", help="skip the PNG figures")
    run.add_argument("--config", metavar="FILE.toml", default=None,
                     help="read these options from a TOML file (keys as the flags, with "
                     "underscores: t_end = 5.0); flags given here override it")
    modes = sub.add_parser(
        "modes",
        help="linear modes about the static state (no time integration)",
        description="Lowest modes of the semi-discrete model linearised about the static "
        "membrane under p_ref: frequency St and decay rate of each, and St_star, "
        "decay_rate of the lowest oscillatory mode seen at x = L/2.",
        formatter_class=argparse.ArgumentDefaultsHelpFormatter,
    )
    _add_case_arguments(modes)
    modes.add_argument("--k", type=int, default=24, help="number of eigenvalues computed")
    modes.add_argument("--json", action="store_true", help="print one JSON object")
    return parser, run


def run_options() -> dict[str, Option]:
    """The options of ``artery-dae run`` that a config file may set (all but --config)."""
    return options_from_parser(_parsers()[1])


def _modes(args: argparse.Namespace) -> int:
    physics = PhysicalParameters(
        c=args.c, gamma=args.gamma, allow_inadmissible_c=args.allow_inadmissible_c
    )
    found = linear_modes(physics, GridParameters(n=args.n, layout=args.layout), k=args.k)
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
    """The package's own warnings (a step too long for the physics) as one line each on
    stderr, without Python's file and line; any other warning as Python shows it."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", StepWarning)
        try:
            yield
        finally:
            for w in caught:
                if issubclass(w.category, StepWarning):
                    warn(str(w.message))
                else:
                    warnings.showwarning(w.message, w.category, w.filename, w.lineno)


def _write_outputs(sol: Solution, out: Path, stem: str, with_plots: bool) -> dict[str, str]:
    files = {"solution": str(out / f"{stem}.npz")}
    sol.save(files["solution"])
    if with_plots and sol.t.size > 1:
        files["R_mid_png"] = str(out / "R_mid.png")
        files["R_spacetime_png"] = str(out / "R_spacetime.png")
        plots.plot_R_mid(sol, files["R_mid_png"])
        plots.plot_spacetime(sol, files["R_spacetime_png"])
    return files


def _case(args: argparse.Namespace):
    """Physics, grid, scenario and options of the run, all checked before anything runs.

    Raises ValueError for any bad value or inconsistent combination (output
    times, dt against t_end and max_steps, the size of the outputs).
    """
    _check_method_options(args)
    physics = PhysicalParameters(
        c=args.c, gamma=args.gamma, allow_inadmissible_c=args.allow_inadmissible_c
    )
    grid = GridParameters(n=args.n, layout=args.layout)
    scenario = Scenario(kind=args.scenario, eps=args.eps, St=args.st, end=args.end, dp=args.dp)
    scenario.pressures(physics)  # eps < p_ref
    limits = {"max_steps": args.max_steps, "max_wall_s": args.max_wall_s}
    # Both are built, so that a bad value is refused whichever method runs.
    ida = IDAOptions(rtol=args.rtol, atol=args.atol, **limits)
    trapezoid = TrapezoidOptions(dt=args.dt, **limits)
    options = ida if args.method == "ida" else trapezoid
    t_out = output_times(T0, args.t_end, dt_out=min(args.dt_out, args.t_end))
    if args.method == "trapezoid":
        step_count(float(t_out[-1]) - T0, options)
    check_output_size(t_out.size, 4 * grid.n - 2)
    return physics, grid, scenario, options


def _output_folder(path: str) -> Path:
    """The output folder, created; ValueError if it cannot be (a file, no permission)."""
    out = Path(path)
    try:
        if out.exists() and not out.is_dir():
            raise ValueError("it is a file")
        out.mkdir(parents=True, exist_ok=True)
        if not os.access(out, os.W_OK | os.X_OK):
            raise ValueError("it is not writable")
    except (OSError, ValueError) as exc:
        why = exc.strerror if isinstance(exc, OSError) and exc.strerror else str(exc)
        raise ValueError(
            f"out = {path!r} cannot be used as the output folder ({why}); admissible: a "
            "writable folder, or a path where one can be created"
        ) from None
    return out


def _config(args: argparse.Namespace) -> dict[str, Any]:
    """The resolved run options (file and flags merged), by option name, without those of
    the method that did not run (a rerun from config.toml must not be warned about them)."""
    unused = {n for m, names in METHOD_OPTIONS.items() if m != args.method for n in names}
    return {k: v for k, v in vars(args).items() if k in run_options() and k not in unused}


class _Record:
    """What run.json and config.toml say about a run: options, versions, timings, outcome."""

    def __init__(self, args: argparse.Namespace, argv: Sequence[str], out: Path) -> None:
        self.start = time.perf_counter()
        self.started = datetime.now(UTC).isoformat(timespec="seconds")
        self.doc: dict[str, Any] = {
            "command": [PROG, *argv], "cwd": os.getcwd(), "config_file": args.config,
            "config": _config(args),
            "versions": versions(), "started": self.started, "timings": {},
        }
        self.out = out
        self._lap = self.start

    def lap(self, name: str) -> None:
        now = time.perf_counter()
        self.doc["timings"][name] = now - self._lap
        self._lap = now

    def write(self, status: str, exit_code: int, files: dict[str, str] | None = None) -> None:
        self.doc["timings"]["total_s"] = time.perf_counter() - self.start
        self.doc.update(status=status, exit_code=exit_code, files=files or {},
                        finished=datetime.now(UTC).isoformat(timespec="seconds"))
        (self.out / "run.json").write_text(json.dumps(self.doc, indent=2) + "\n")
        header = (f"artery-dae run configuration, written by artery_dae {package_version()} "
                  f"on {self.started}.\nRerun: {PROG} run --config {self.out / 'config.toml'}")
        (self.out / "config.toml").write_text(dump_toml(self.doc["config"], header))


def _run(args: argparse.Namespace, argv: Sequence[str]) -> int:
    physics, grid, scenario, options = _case(args)
    out = _output_folder(args.out)
    record = _Record(args, argv, out)
    solve = METHODS[args.method][1]
    progress = _Progress()
    failure: SolverFailure | RunInterrupted | None = None
    with _stdout_to_stderr():
        try:
            problem = build_problem(physics, grid, scenario)
        except (InitialStateError, KeyboardInterrupt) as exc:
            record.lap("build_s")
            stopped = isinstance(exc, KeyboardInterrupt)
            record.write("interrupted" if stopped else "no initial state", 130 if stopped else 1)
            raise
        record.lap("build_s")
        try:
            with _warnings_as_lines():
                sol = solve(problem, args.t_end, options, dt_out=min(args.dt_out, args.t_end),
                            progress=progress)
        except (SolverFailure, RunInterrupted) as exc:
            failure = exc
            sol = exc.partial
        finally:
            progress.close()
            record.lap("solve_s")
    interrupted = isinstance(failure, RunInterrupted)
    files = _write_outputs(sol, out, "partial_solution" if failure else "solution",
                           not args.no_plots)
    summary = analysis.summary(sol) if sol.t.size else {"success": False,
                                                        "method": args.method}
    if failure:
        # t_end is the requested end, as in a successful run; the partial solution's
        # last output time is t_last_output.
        summary.update(success=False, message=failure.reason, t_end=float(args.t_end),
                       t_reached=failure.t_reached,
                       t_last_output=float(sol.t[-1]) if sol.t.size else None,
                       steps=failure.stats["steps"], cpu_s=failure.stats["cpu_s"])
    files.update(summary=str(out / "summary.json"), run=str(out / "run.json"),
                 config=str(out / "config.toml"))
    summary["files"] = files
    (out / "summary.json").write_text(json.dumps(summary, indent=2) + "\n")
    record.lap("write_s")
    code = 130 if interrupted else 1 if failure else 0
    record.write("interrupted" if interrupted else "failed" if failure else "ok", code, files)
    if args.json:
        print(json.dumps(summary))
    elif not failure:
        print(
            f"{_METHOD_NAMES[args.method]} reached t = {summary['t_end']:g} in "
            f"{summary['steps']} steps "
            f"({summary['cpu_s']:.1f} s CPU).\n"
            f"R(L/2) final = {summary['R_mid_final']:.6f}; flow rate Q = R^2 u final: "
            f"left {summary['Q_left_final']:.6f}, right {summary['Q_right_final']:.6f}\n"
            f"max lambda1 = {summary['max_lambda1']:.5f}, "
            f"max lambda2 = {summary['max_lambda2']:.5f}\n"
            + _oscillation_line(summary) +
            f"Wrote {', '.join(files.values())}"
        )
    if interrupted:
        print(f"{PROG}: interrupted at t = {failure.t_reached:.6g} of {args.t_end:g}; "
              f"partial solution saved to {files['solution']}", file=sys.stderr)
    elif failure:
        print(f"{PROG}: solver failed at t = {failure.t_reached:.6g}: {failure.reason}; "
              f"partial solution saved to {files['solution']}", file=sys.stderr)
    return code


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

    ``args.given`` is the set of run options given as flags, ``args.from_file`` those
    set by the config file (both empty for ``modes``).
    """
    parser, run = _parsers()
    args = parser.parse_args(argv)
    args.given, args.from_file = set(), set()
    if args.command != "run":
        return args
    options = options_from_parser(run)
    run.set_defaults(**dict.fromkeys(options, _UNSET))
    flagged = parser.parse_args(argv)
    given = {k for k, v in vars(flagged).items() if k in options and v is not _UNSET}
    from_file: dict[str, Any] = {}
    if args.config is not None:
        from_file = load_config(args.config, options)
    parser, run = _parsers()
    run.set_defaults(**from_file)
    args = parser.parse_args(argv)
    args.given, args.from_file = given, set(from_file) - given
    return args


#: A default that no flag can produce: tells the flags given from those left out.
_UNSET = object()
#: The options each method reads; the other method's are refused when given as flags.
METHOD_OPTIONS = {"ida": ("rtol", "atol"), "trapezoid": ("dt",)}


def _check_method_options(args: argparse.Namespace) -> None:
    """Refuse a flag of the other method (it would be ignored); warn for one from a file.

    A config file written by an earlier ``run`` holds the options of both methods, so a
    file value is only a warning, which keeps such files working.
    """
    for method, names in METHOD_OPTIONS.items():
        if method == args.method:
            continue
        for name in names:
            text = (f"{name} = {shown(getattr(args, name))} is an option of --method {method}, "
                    f"which --method {args.method} does not use")
            if name in args.given:
                raise ValueError(f"{text}; admissible: leave out --{name}, or --method {method}")
            if name in args.from_file:
                warn(f"config file {args.config}: {text}; it is ignored")


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``artery-dae`` console script; returns the exit status."""
    argv = list(sys.argv[1:] if argv is None else argv)
    try:
        args = _parse(argv)
        if args.command == "run":
            return _run(args, argv)
        if args.command == "modes":
            return _modes(args)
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
