"""One validated run: parameters, method, options and output times, and its solve.

:class:`Run` is what a :class:`~artery_dae.spec.RunSpec` (the flat run
specification of the CLI, config files and sweeps) builds, and what
:func:`simulate` (the object-level API) builds from its arguments: there is
one path from a case to a :class:`~artery_dae.solution.Solution`::

    RunSpec -> Run -> build_problem -> stepper and driver -> Solution

:func:`build_run` is that first arrow (the specification does not know the run it
becomes); :func:`solve_spec` and :func:`solve_to` are a specification's whole path, plain
or targeted.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .constants import T0
from .layouts import LAYOUTS, make_layout
from .model import check_layout_takes
from .params import GridParameters, PhysicalParameters, check_instance
from .problem import Problem, build_problem
from .scenarios import Scenario
from .solution import Solution
from .solvers import solver_method
from .solvers.base import (
    DT_OUT,
    ProgressCallback,
    WallClock,
    check_output_size,
    output_times,
    run_dt_out,
)
from .solvers.sensitivity import check_sensitivities
from .spec import RunSpec
from .targeted import N_MAX, PILOT_N, solve_run_to


@dataclass(frozen=True)
class Run:
    """A run whose every part has been checked, before anything is computed.

    Parameters
    ----------
    physics, grid, scenario :
        Defaults: c = 50, gamma = 2, inviscid; n = 200; relaxation (3.6)
        from the viscous steady flow with dp = 1.
    method : str
        A key of :data:`artery_dae.solvers.METHODS`, the table of methods: "ida" or
        "trapezoid".
    options :
        The method's options (:class:`IDAOptions` or :class:`TrapezoidOptions`);
        None gives the method's defaults.
    t_end : float
        Final time (> t0 = 0).
    t_eval : array, optional
        Output times; or ``dt_out``, their spacing (not both).
    dt_out : float or None
        The spacing of the output times; default :data:`~artery_dae.solvers.base.DT_OUT`
        (0.01, as ``RunSpec.dt_out`` and ``--dt-out``), cut to a shorter span and dropped
        when ``t_eval`` is given; None: (t_end - t0) / 1000. Stored as resolved.

    Raises
    ------
    ValueError
        On construction, for any bad part or combination: an unknown method,
        options of another method, bad output times, t_eval with dt_out, a
        trapezoid step count over its budget, outputs too large to store, a
        forcing amplitude eps >= p_ref.
    """

    physics: PhysicalParameters = field(default_factory=PhysicalParameters)
    grid: GridParameters = field(default_factory=GridParameters)
    scenario: Scenario = field(default_factory=Scenario)
    method: str = "ida"
    options: Any = None
    t_end: float = 10.0
    t_eval: Any = None
    dt_out: float | None = DT_OUT

    def __post_init__(self) -> None:
        for name, cls in (("physics", PhysicalParameters), ("grid", GridParameters),
                          ("scenario", Scenario)):
            value = check_instance(name, getattr(self, name), cls) or cls()
            object.__setattr__(self, name, value)
        method = solver_method(self.method)
        options_type = method.options_class
        if self.options is None:
            object.__setattr__(self, "options", options_type())
        elif not isinstance(self.options, options_type):
            raise ValueError(
                f"options = {type(self.options).__name__}(...) do not belong to method "
                f"{self.method!r}; admissible: options of type {options_type.__name__}"
            )
        object.__setattr__(self, "dt_out", run_dt_out(T0, self.t_end, self.t_eval, self.dt_out))
        t_out = output_times(T0, self.t_end, self.t_eval, self.dt_out)
        object.__setattr__(self, "t_end", float(self.t_end))
        if method.check_span is not None:
            method.check_span(float(t_out[-1]) - T0, self.options)
        size = make_layout(self.grid.layout, self.grid.n, self.physics.L).size
        check_output_size(t_out.size, size)
        # eps < p_ref, the end conditions' fields, and what the layout takes.
        check_layout_takes(LAYOUTS[self.grid.layout][1], self.scenario.ends(self.physics))

    @property
    def output_times(self) -> np.ndarray:
        """The output times of the run."""
        return output_times(T0, self.t_end, self.t_eval, self.dt_out)

    def solve(
        self, progress: ProgressCallback | None = None, clock: WallClock | None = None,
        sensitivities=(),
    ) -> Solution:
        """Build the discretised problem (steady initial state, consistent start) and
        integrate it; with ``sensitivities`` (names from c, c1, c3, gamma, beta, dp, eps,
        St, ..., checked first) also the forward sensitivities of the state
        (``Solution.sensitivity``, ``docs/sensitivities.md``).

        Raises
        ------
        InitialStateError
            No steady initial state or consistent start.
        SolverFailure
            The integration failed; ``.partial`` holds what was computed.
        RunInterrupted
            Ctrl-C during the integration (a KeyboardInterrupt with the partial solution).
        """
        check_sensitivities(sensitivities, self.physics, self.scenario)
        return self.integrate(self.problem(), progress, clock, sensitivities)

    def problem(self) -> Problem:
        """The discretised problem: the model and its consistent start (InitialStateError
        if there is none)."""
        return build_problem(self.physics, self.grid, self.scenario)

    def integrate(
        self, problem: Problem, progress: ProgressCallback | None = None,
        clock: WallClock | None = None, sensitivities=(),
    ) -> Solution:
        """Integrate ``problem`` (from :meth:`problem`) with the run's method and outputs
        (and the ``sensitivities``, as :meth:`solve`)."""
        solve = solver_method(self.method).solve
        return solve(problem, self.t_end, self.options, t_eval=self.t_eval,
                     dt_out=self.dt_out, progress=progress, clock=clock,
                     sensitivities=sensitivities)


def simulate(
    physics: PhysicalParameters | None = None,
    grid: GridParameters | None = None,
    scenario: Scenario | None = None,
    *,
    t_end: float = 10.0,
    method: str = "ida",
    options=None,
    t_eval=None,
    dt_out: float | None = DT_OUT,
    progress: ProgressCallback | None = None,
    clock: WallClock | None = None,
    target_error: float | None = None,
    n_max: int = N_MAX,
    sensitivities=(),
    target_layouts=None,
) -> Solution:
    """Build the problem and integrate it: the whole pipeline in one call.

    Parameters
    ----------
    physics, grid, scenario, method, options, t_end, t_eval, dt_out :
        See :class:`Run` (``dt_out``: 0.01, at most t_end - t0; None: (t_end - t0) / 1000).
    progress : callable(t, t_end, steps), optional
        Called about every 0.5 s of wall time.
    clock : callable() -> float, optional
        The wall clock of ``max_wall_s`` and the progress reports.
    target_error : float, optional
        Choose the grid n (the layout of ``grid`` is kept, its n ignored) and IDA's
        rtol (atol = rtol / 100; the other options kept) so that the estimated max
        over nodes and output times of |R - R_exact| is at most this
        (:mod:`artery_dae.targeted`); the solution carries ``error_estimate`` and
        ``chosen``. IDA only; ValueError for a target that cannot be met with
        n <= ``n_max``. Not with ``sensitivities``.
    target_layouts : sequence of str, optional
        With ``target_error``: choose the layout too, between these (e.g.
        ``("staggered", "staggered4")``, :data:`artery_dae.targeted.TARGET_LAYOUTS`);
        default: the layout of ``grid`` alone.
    sensitivities : tuple of str
        Parameters whose forward sensitivities dy/dtheta are integrated with the
        state: names from :data:`artery_dae.solvers.sensitivity.SENSITIVITY_PARAMETERS`
        (the declared ones: c, c1, c3, gamma, beta, dp, eps, St, q_in, r_out, r1, r2,
        compliance; those that enter the run); read them with ``sol.sensitivity("c",
        "R_mid")`` (``docs/sensitivities.md``).

    Raises
    ------
    ValueError
        Bad parameters, options or output times, checked before the problem
        is built (see :class:`Run`).
    InitialStateError
        No steady initial state or consistent start.
    SolverFailure
        The integration failed; ``.partial`` holds what was computed.
    RunInterrupted
        Ctrl-C during the integration: a KeyboardInterrupt (not an Exception)
        that carries the partial solution like SolverFailure.
    """
    run = Run(physics, grid, scenario, method, options, t_end, t_eval, dt_out)
    return solve_run(run, target_error=target_error, sensitivities=sensitivities,
                     progress=progress, clock=clock, n_max=n_max,
                     target_layouts=target_layouts)


def solve_run(
    run: Run, *, target_error: float | None = None, sensitivities=(),
    progress: ProgressCallback | None = None, clock: WallClock | None = None,
    n_max: int = N_MAX, target_layouts=None,
) -> Solution:
    """Solve a built run: targeted (``target_error``, :func:`~artery_dae.targeted.solve_run_to`)
    or with its ``sensitivities`` (:meth:`Run.solve`); what :func:`simulate` and
    :func:`solve_spec` share. Parameters and exceptions as :func:`simulate`'s.
    """
    if target_error is None:
        if target_layouts is not None:
            raise ValueError(f"target_layouts = {tuple(target_layouts)!r} without "
                             "target_error; admissible: a target_error, or no target_layouts")
        return run.solve(progress, clock, sensitivities)
    if sensitivities:
        raise ValueError(f"sensitivities = {tuple(sensitivities)!r} with target_error; "
                         "admissible: one or the other (a targeted run chooses n and rtol "
                         "for R, not for its sensitivities)")
    return solve_run_to(run, target_error, progress=progress, clock=clock, n_max=n_max,
                        layouts=target_layouts)


def build_run(spec: RunSpec) -> Run:
    """The validated run of a run specification: every field and every combination checked
    once.

    Raises
    ------
    ValueError
        ``spec`` not a :class:`~artery_dae.spec.RunSpec`; any bad value or combination,
        naming the field, its value and what is admissible.
    """
    if not isinstance(spec, RunSpec):
        raise ValueError(f"spec = {type(spec).__name__}(...) is not a run specification; "
                         "admissible: a RunSpec")
    return Run(spec.physics(), spec.grid(), spec.scenario_parameters(), spec.method,
               spec.options(), spec.t_end, dt_out=spec.dt_out)


def solve_spec(spec: RunSpec, progress: ProgressCallback | None = None,
               clock: WallClock | None = None) -> Solution:
    """The Solution of a run specification: :func:`build_run`, then the targeted run
    (``target_error``) or the run with its ``sensitivities`` (:func:`solve_run`; the
    exceptions of :func:`simulate`)."""
    return solve_run(build_run(spec), target_error=spec.target_error,
                     sensitivities=spec.sensitivities or (), progress=progress,
                     clock=clock, target_layouts=spec.target_layouts)


def solve_to(spec: RunSpec, target_error: float, *, n_max: int = N_MAX,
             pilot_n: int = PILOT_N, layouts: Sequence[str] | None = None,
             cpu_clock: Callable[[], float] = time.process_time) -> Solution:
    """Run ``spec`` (IDA) in the layout, on the grid and at the rtol chosen for
    ``target_error`` (:mod:`artery_dae.targeted`).

    The spec's n, rtol and atol are replaced (atol = rtol / 100), and its layout by the
    chosen one of :func:`~artery_dae.targeted.candidate_layouts` (``layouts``: the
    candidates, e.g. :data:`~artery_dae.targeted.TARGET_LAYOUTS`; default: the spec's
    ``target_layouts`` if it has them, else its own layout alone); its other fields,
    max_order included, are kept. ``cpu_clock`` measures the trials' costs. See
    :mod:`artery_dae.targeted` for the estimate.

    Raises
    ------
    ValueError
        A spec whose method is not IDA, a bad target, or a target that cannot be met.
    """
    if spec.method != "ida":
        raise ValueError(f"method = {spec.method!r} with target_error; admissible: 'ida' "
                         "(the trapezoid's dt is not chosen)")
    if layouts is None:
        layouts = spec.target_layouts
    return solve_run_to(build_run(spec), target_error, n_max=n_max, pilot_n=pilot_n,
                        layouts=layouts, cpu_clock=cpu_clock)
