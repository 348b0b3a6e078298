"""A run into a folder: what ``artery-dae run`` does, as a library call.

:func:`run_to_folder` checks a run specification (:func:`artery_dae.policy.check_run`),
builds the discretised problem, integrates it (or runs it to a target error), and writes
the folder: ``solution.npz`` (``partial_solution.npz`` after a failure or Ctrl-C), the
figures, ``summary.json``, ``run.json`` and ``config.toml`` (:mod:`artery_dae.record`).
It prints nothing: the :class:`RunOutcome` says what happened, with the exit status of
the command line (0 done, 1 solver failure, 130 interrupted)::

    from artery_dae import RunSpec
    from artery_dae.runner import run_to_folder

    outcome = run_to_folder(RunSpec(c=20.0, t_end=5.0), "out")
    outcome.status, outcome.files["summary"], outcome.summary["R_mid_final"]
"""

from __future__ import annotations

import contextlib
import json
import os
from collections.abc import Callable, Collection, Mapping, Sequence
from contextlib import AbstractContextManager
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from . import analysis
from .folder import output_folder
from .policy import CheckedRun, check_run
from .problem import InitialStateError
from .record import RunRecord
from .run import solve_to
from .solution import RunInterrupted, Solution, SolverFailure
from .solvers.base import ProgressCallback
from .spec import RunSpec, field_info

#: Exit status of each outcome (the command line's).
EXIT_CODES = {"ok": 0, "failed": 1, "interrupted": 130}


@dataclass
class RunOutcome:
    """What :func:`run_to_folder` did.

    Attributes
    ----------
    status : {"ok", "failed", "interrupted"}
    exit_code : int
        0, 1 or 130 (:data:`EXIT_CODES`).
    solution : Solution
        The solution, or the partial one of a failure (maybe without output times).
    summary : dict
        summary.json's content.
    files : dict of str to str
        What was written, by role (solution, figures, summary, run, config).
    failure : SolverFailure or RunInterrupted or None
    warnings : list of str
        One line each: the policy's (a config file's ignored options) and the summary's.
    """

    status: str
    exit_code: int
    solution: Solution
    summary: dict[str, Any]
    files: dict[str, str]
    failure: SolverFailure | RunInterrupted | None = None
    warnings: list[str] = field(default_factory=list)


def recorded_options(spec: RunSpec, folder: Mapping[str, Any] | None = None
                     ) -> dict[str, Any]:
    """The resolved run options for run.json and config.toml: the spec's fields without
    those its choices leave unread (the other method's, the forcing's in a relaxation run:
    a rerun from config.toml must not be warned about them), then the folder's options
    (``out``, ``json``, ``no_plots``)."""
    unused = set(spec.unused_fields())
    options = {name: getattr(spec, name) for name in field_info() if name not in unused}
    return {**options, **(folder or {})}


def sensitivity_summary(sol: Solution) -> dict[str, Any]:
    """summary.json's ``sensitivities``: the names and, per name, max over the output times
    of |dR(L/2, t)/dtheta| and |dp(L/2, t)/dtheta|."""
    names = list(sol.sensitivities or ())
    return {"names": names, **{
        f"max_abs_d{q[0]}_mid": {k: float(abs(sol.sensitivity(k, q)).max()) for k in names}
        for q in ("R_mid", "p_mid")}}


def write_solution(sol: Solution, out: Path, stem: str, with_plots: bool) -> dict[str, str]:
    """``{stem}.npz`` and (with outputs to draw) the figures; the files by role."""
    files = {"solution": str(out / f"{stem}.npz")}
    sol.save(files["solution"])
    if with_plots and sol.t.size > 1:
        # Imported only when plotting (start-up time: matplotlib takes about 0.3 s);
        # allowed in tests/test_imports.py's START_UP_IMPORTS.
        from . import plots

        files.update(plots.write_figures(sol, out))
    return files


def run_to_folder(
    spec: RunSpec | CheckedRun, out: str | os.PathLike, *, plots: bool = True,
    folder_options: Mapping[str, Any] | None = None, given: Collection[str] = (),
    from_file: Collection[str] = (), config_file: str | None = None,
    command: Sequence[str] = (), progress: ProgressCallback | None = None,
    solving: Callable[[], AbstractContextManager] = contextlib.nullcontext,
    warn: Callable[[str], None] | None = None,
) -> RunOutcome:
    """Run ``spec`` and write its folder ``out`` (created; an earlier run's files removed).

    Parameters
    ----------
    spec : RunSpec or CheckedRun
        The case; a RunSpec is checked first (:func:`~artery_dae.policy.check_run` with
        ``given``, ``from_file`` and ``config_file``), before the folder is touched.
    out : path
        The run folder.
    plots : bool
        Write the figures.
    folder_options : mapping, optional
        The folder's options as the record should hold them (default: ``out`` and
        ``no_plots`` of this call).
    command : sequence of str
        The command line, for run.json (``[]`` for a library call).
    progress : callable(t, t_end, steps), optional
        The time stepping's progress.
    solving : callable() -> context manager
        Entered around the build of the problem and the time stepping (the command line
        sends stdout to stderr there and shows warnings as lines).
    warn : callable(str), optional
        Called with each warning as it arises (the policy's before a later check raises).

    Returns
    -------
    RunOutcome
        Also for a failed or interrupted time stepping (the partial solution saved).

    Raises
    ------
    ValueError
        A bad option or combination, or an unusable folder (nothing written).
    InitialStateError, KeyboardInterrupt
        No initial state, or Ctrl-C, before the time stepping: run.json and config.toml
        are written ("no initial state", exit status 1; "interrupted", 130) and the
        exception propagates.
    """
    checked = spec if isinstance(spec, CheckedRun) else check_run(
        spec, given, from_file, config_file, warn)
    folder = output_folder(out, "run")
    options = {"out": str(out), "no_plots": not plots} if folder_options is None \
        else folder_options
    record = RunRecord(folder, recorded_options(checked.spec, options), command, config_file)
    run, target = checked.run, checked.target_error
    failure: SolverFailure | RunInterrupted | None = None
    with solving():
        try:
            problem = run.problem() if target is None else None
        except (InitialStateError, KeyboardInterrupt) as exc:
            record.lap("build_s")
            stopped = isinstance(exc, KeyboardInterrupt)
            record.write("interrupted" if stopped else "no initial state", 130 if stopped else 1)
            raise
        record.lap("build_s")
        try:
            if target is None:
                sol = run.integrate(problem, progress, sensitivities=checked.sensitivities)
            else:
                sol = solve_to(checked.spec, target, layouts=checked.target_layouts)
        except (SolverFailure, RunInterrupted) as exc:
            failure = exc
            sol = exc.partial
        finally:
            record.lap("solve_s")
    status = ("interrupted" if isinstance(failure, RunInterrupted) else "failed" if failure
              else "ok")
    files = write_solution(sol, folder, "partial_solution" if failure else "solution", plots)
    summary = analysis.summary(sol) if sol.t.size else {"success": False,
                                                        "method": run.method}
    if failure:
        # t_end is the requested end, as in a successful run; the partial solution's
        # last output time is t_last_output.
        summary.update(success=False, message=failure.reason, t_end=float(run.t_end),
                       t_reached=failure.t_reached,
                       t_last_output=float(sol.t[-1]) if sol.t.size else None,
                       steps=failure.stats["steps"], cpu_s=failure.stats["cpu_s"])
    if sol.sensitivities and sol.t.size:
        summary["sensitivities"] = sensitivity_summary(sol)
    files.update(summary=str(folder / "summary.json"), run=str(folder / "run.json"),
                 config=str(folder / "config.toml"))
    summary["files"] = files
    (folder / "summary.json").write_text(json.dumps(summary, indent=2) + "\n")
    record.lap("write_s")
    record.write(status, EXIT_CODES[status], files)
    return RunOutcome(status, EXIT_CODES[status], sol, summary, files, failure,
                      [*checked.warnings, *summary.get("warnings", [])])
