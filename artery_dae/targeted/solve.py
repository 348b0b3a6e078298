"""The targeted run's entry for a built run: :func:`solve_run_to` (:mod:`artery_dae.targeted`;
a run specification's is :func:`artery_dae.run.solve_to`)."""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import replace
from typing import Any, Protocol, runtime_checkable

from .compete import candidate_layouts, choose_layout_and_solve
from .plan import TrialGrid, TrialSolution
from .screen import unstable_layout
from .settings import N_MAX, PILOT_N


class TrialOptions(Protocol):
    """What the targeted run reads of a run's options (:class:`artery_dae.solvers.IDAOptions`
    is one; the trials replace rtol and atol)."""

    rtol: float
    atol: float
    max_order: int


@runtime_checkable
class TargetedRun(Protocol):
    """What :func:`solve_run_to` reads of a run: a dataclass (its trials are
    ``dataclasses.replace`` copies) with these fields and :meth:`solve`.

    :class:`artery_dae.run.Run` is one; a protocol, since :mod:`artery_dae.run` imports
    this package for ``simulate(..., target_error=...)``.
    """

    method: str
    grid: TrialGrid
    options: TrialOptions

    def solve(self, progress=None, clock=None) -> TrialSolution:
        """The run's solution."""
        ...

    def problem(self) -> Any:
        """The discretised problem (``model``, ``y0``, ``yp0``: the consistent start)."""
        ...


def solve_run_to(run: TargetedRun, target_error: float, *, progress=None, clock=None,
                 n_max: int = N_MAX, pilot_n: int = PILOT_N,
                 layouts: Sequence[str] | None = None,
                 cpu_clock: Callable[[], float] = time.process_time) -> TrialSolution:
    """:func:`artery_dae.run.solve_to` for a built :class:`~artery_dae.run.Run` (IDA): its
    trials are the run with layout, n, rtol and atol = rtol / 100 replaced, each solved with
    ``progress`` and ``clock`` (``simulate(..., target_error=...)``)."""
    if run.method != "ida":
        raise ValueError(f"method = {run.method!r} with target_error; admissible: 'ida' "
                         "(the trapezoid's dt is not chosen)")

    def solve_at(layout: str, n: int, rtol: float) -> TrialSolution:
        trial = replace(run, grid=replace(run.grid, n=n, layout=layout),
                        options=replace(run.options, rtol=rtol, atol=rtol / 100))
        return trial.solve(progress, clock)

    return choose_layout_and_solve(solve_at, target_error,
                                   candidate_layouts(run.grid.layout, layouts), n_max=n_max,
                                   pilot_n=pilot_n, max_order=run.options.max_order,
                                   clock=cpu_clock,
                                   screen=lambda layout: unstable_layout(
                                       layout, run_start(run), pilot_n))


def run_start(run: TargetedRun) -> Callable[[str, int], tuple]:
    """``start_of(layout, n)``: the run's model on n cells in ``layout`` and its consistent
    start (model, y0, yp0), for the screen (:func:`.screen.unstable_layout`)."""

    def start_of(layout: str, n: int) -> tuple:
        problem = replace(run, grid=replace(run.grid, n=n, layout=layout)).problem()
        return problem.model, problem.y0, problem.yp0

    return start_of
