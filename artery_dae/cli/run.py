"""``artery-dae run``: one case into a folder (:func:`artery_dae.runner.run_to_folder`), or
with ``--scene`` a physiological scene (:func:`artery_dae.scenes.runner.run_scene_to_folder`);
the text summary."""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Sequence

from ..analysis import deformation_line
from ..config import FOLDER_OPTIONS
from ..runner import run_to_folder
from ..scenes.runner import run_scene_to_folder
from ..scenes.scene import load_scene
from ..solvers import METHODS
from ..spec import GROUPS, field_info
from .case import args_spec
from .console import PROG, Progress, fmt, solving, warn
from .flags import HelpFormatter, add_folder_fields, add_spec_fields


def add_parser(sub) -> argparse.ArgumentParser:
    """``run``: the run specification's flags, the folder's, --config and --scene."""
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
        formatter_class=HelpFormatter,
    )
    add_spec_fields(run, GROUPS)
    add_folder_fields(run)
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
    return run


def command(args: argparse.Namespace, argv: Sequence[str]) -> int:
    if args.scene is not None:
        return _run_scene(args)
    progress = Progress()
    folder = {name: getattr(args, name) for name in FOLDER_OPTIONS}
    try:
        outcome = run_to_folder(
            args_spec(args), args.out, plots=not args.no_plots, folder_options=folder,
            given=args.given, from_file=args.from_file, config_file=args.config,
            command=[PROG, *argv], progress=progress, solving=solving, warn=warn)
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

    with solving():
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
           f"{fmt(cycles['last_change'])})" if cycles else "one run")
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


def _oscillation_line(summary: dict) -> str:
    if summary.get("St_star") is not None:
        return (f"natural frequency St* = {summary['St_star']:.5f}, decay rate = "
                f"{summary['decay_rate']:.5f}\n")
    if summary.get("amp_R_mid") is not None:
        return (f"forced amplitudes at x = L/2: R {summary['amp_R_mid']:.4e}, "
                f"p {summary['amp_p_mid']:.4e}\n")
    return f"({summary.get('oscillation_note', 'no oscillation measure')})\n"
