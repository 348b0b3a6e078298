"""The time-stepping driver: one loop over the output times for every stepper.

The driver owns what both methods share: the output times, the limits (step
budget, wall clock), Ctrl-C, the non-finite check of the outputs, the
partial solution, progress reports and the statistics. A stepper
(:class:`~artery_dae.solvers.stepper.Stepper`) only steps and interpolates.

Statistics (``Solution.stats``, and ``.stats`` of SolverFailure and
RunInterrupted), the same names for both methods, None where a method has
no such count:

``steps``
    Accepted steps.
``residual_evals``
    Residual evaluations (IDA: every call of the residual, SUNDIALS'
    difference quotients included).
``jacobian_evals``
    Jacobian evaluations (the trapezoid: factorisations of its Newton
    matrix; IDA with ``jacobian="finite-difference"``: scikit-sundae's
    count).
``nonlinear_iters``
    Newton iterations (IDA: None with the finite-difference Jacobian, whose
    residual calls cannot be told from iterations).
``nonlinear_conv_failures``
    Step attempts whose Newton iteration did not converge (IDA: inferred,
    see :mod:`artery_dae.solvers.ida`, None with the finite-difference
    Jacobian; the trapezoid: steps whose reused-matrix Newton failed and
    were solved again by damped full Newton).
``error_test_failures``
    Step attempts rejected by the local error test (IDA, inferred; None
    with the finite-difference Jacobian; the trapezoid has no error test:
    None).
``backtracks``
    Halvings of the Newton step in the line search (the trapezoid; IDA's
    Newton does no line search: None).
``cpu_s``, ``wall_s``
    CPU and wall time of the time stepping (``wall_s`` from the clock the
    limits read).
``t_reached``
    The time of the last accepted step; after a non-finite output, the last
    output time with finite values (the step it came from is not trusted).
``t_end``
    The end the run was asked for (a partial solution's figures say how far it got).
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..params import check_int, check_range
from ..problem import Problem, start_rates
from ..solution import RunInterrupted, Solution, SolverFailure
from .base import (
    ProgressCallback,
    WallClock,
    check_clock,
    check_output_size,
    check_run_arguments,
    first_non_finite,
    make_solution,
    output_buffer,
    output_times,
)
from .sensitivity import SensitivitySystem, check_sensitivities
from .stepper import COUNTER_NAMES, StepFailure, Stepper

#: progress(t, t_end, steps) is called at most every ``PROGRESS_INTERVAL_S`` seconds.
PROGRESS_INTERVAL_S = 0.5
#: The statistics of every run, in this order (see the module's docstring).
STATISTICS = ("steps", *COUNTER_NAMES, "cpu_s", "wall_s", "t_reached", "t_end")


class LimitReached(StepFailure):
    """The step budget or the wall-clock limit stopped the run."""


@dataclass(frozen=True)
class Limits:
    """What bounds a run: a step budget and a wall-clock limit read from ``clock``.

    Both are checked once per accepted step, before the next step begins
    (never after the last one), so a test that injects a fake clock sees
    the same readings on any machine.

    Parameters
    ----------
    max_steps : int
        Step budget, >= 1.
    max_wall_s : float or None
        Wall-clock limit in seconds (> 0), or None.
    clock : callable() -> float
        The wall clock (seconds from any origin); default ``time.perf_counter``.
    """

    max_steps: int = 5_000_000
    max_wall_s: float | None = None
    clock: WallClock = time.perf_counter

    def __post_init__(self) -> None:
        object.__setattr__(self, "max_steps", check_int("max_steps", self.max_steps, 1))
        if self.max_wall_s is not None:
            object.__setattr__(
                self, "max_wall_s", check_range("max_wall_s", self.max_wall_s, 0.0, low_open=True)
            )
        object.__setattr__(self, "clock", check_clock(self.clock))

    @classmethod
    def from_options(cls, options: Any, clock: WallClock | None = None) -> Limits:
        """The limits of an IDAOptions or TrapezoidOptions (``max_steps``, ``max_wall_s``)."""
        return cls(options.max_steps, options.max_wall_s, check_clock(clock))


class _Watch:
    """CPU and wall time since creation; checks the limits and reports progress per step."""

    def __init__(self, limits: Limits, progress: ProgressCallback | None, t_end: float) -> None:
        self.limits = limits
        self.progress = progress
        self.t_end = t_end
        self.cpu0 = time.process_time()
        self.wall0 = limits.clock()
        self.next_report = self.wall0 + PROGRESS_INTERVAL_S

    def cpu(self) -> float:
        return time.process_time() - self.cpu0

    def wall(self) -> float:
        return self.limits.clock() - self.wall0

    def on_step(self, stepper: Stepper) -> None:
        """After an accepted step, before the next: the limits, then progress."""
        limits = self.limits
        if stepper.steps >= limits.max_steps:
            raise LimitReached(f"step budget max_steps = {limits.max_steps} exhausted")
        if limits.max_wall_s is not None and self.wall() > limits.max_wall_s:
            raise LimitReached(f"wall-clock limit max_wall_s = {limits.max_wall_s:g} s reached")
        if self.progress is not None:
            now = limits.clock()
            if now >= self.next_report:
                self.next_report = now + PROGRESS_INTERVAL_S
                self.progress(stepper.t, self.t_end, stepper.steps)


def drive(
    stepper_type: type[Stepper],
    problem: Problem,
    t_end: float,
    options: Any = None,
    *,
    t_eval=None,
    dt_out: float | None = None,
    progress: ProgressCallback | None = None,
    clock: WallClock | None = None,
    sensitivities=(),
) -> Solution:
    """Integrate ``problem`` to ``t_end`` with a stepper of ``stepper_type``.

    Parameters are those of :func:`artery_dae.solvers.ida.solve_ida`;
    ``options`` (default ``stepper_type.options_type()``) must be of the
    stepper's options type, and give the :class:`Limits`. ``sensitivities``:
    names of parameters whose forward sensitivities are integrated with the
    state (:mod:`artery_dae.solvers.sensitivity`; their consistent start is
    computed before the clocks start, like the state's).

    Returns
    -------
    Solution
        With the statistics listed in this module's docstring.

    Raises
    ------
    ValueError
        Bad output times or arguments, or options the stepper refuses.
    SolverFailure
        The stepper failed, an output was not finite, or a limit was
        reached; carries the outputs computed so far.
    RunInterrupted
        A KeyboardInterrupt during the stepping, with the outputs so far.
    """
    options_type = stepper_type.options_type
    options = options_type() if options is None else options
    check_run_arguments(problem, options, options_type, progress)
    t_out = output_times(problem.t0, t_end, t_eval, dt_out)
    t_end = float(t_out[-1]) if t_eval is not None else float(t_end)
    limits = Limits.from_options(options, clock)
    names = check_sensitivities(sensitivities, problem.physics, problem.scenario)
    stepper = stepper_type(problem, t_end, options)
    system = None
    if names:
        stepper.enable_sensitivities(SensitivitySystem(problem, names))
        system = stepper.sens
    check_output_size(t_out.size, problem.model.size * (1 + len(names)))
    Y = output_buffer(t_out.size, problem.model.size)
    SENS = None if system is None else np.empty((t_out.size, system.p, problem.model.size))
    # y' at the outputs, for the fields' rates (Solution.rates); None once a stepper
    # gives no y'.
    YP: np.ndarray | None = np.empty_like(Y)
    watch = _Watch(limits, progress, t_end)
    stepper.on_step = watch.on_step
    k = 0
    failure = None
    interrupted = False
    t_reached = None
    with np.errstate(all="ignore"):
        try:
            stepper.start()
            while k < t_out.size:
                y, yp = stepper.advance(float(t_out[k]))
                bad = first_non_finite(y=y) if yp is None else first_non_finite(y=y, yp=yp)
                if bad is not None:
                    t_reached = float(t_out[k - 1]) if k else stepper.t0
                    raise StepFailure(f"non-finite {bad} at t = {t_out[k]:.6g}")
                Y[k] = y
                if SENS is not None:
                    if not np.isfinite(stepper.sens_out).all():
                        t_reached = float(t_out[k - 1]) if k else stepper.t0
                        raise StepFailure(f"non-finite sensitivities at t = {t_out[k]:.6g}")
                    SENS[k] = stepper.sens_out
                if yp is None:
                    YP = None
                elif YP is not None:
                    YP[k] = yp
                k += 1
        except StepFailure as exc:
            failure = str(exc)
        except KeyboardInterrupt:
            interrupted = True
            failure = "interrupted (KeyboardInterrupt)"
    if t_reached is None or t_reached > stepper.t:
        t_reached = stepper.t
    stats = {"steps": stepper.steps, **stepper.counters.as_dict(), "cpu_s": watch.cpu(),
             "wall_s": watch.wall(), "t_reached": t_reached, "t_end": t_end}
    sens = None
    if system is not None:
        stats["sensitivity_residual_evals"] = system.residual_evals
        sens = (system, SENS[:k])
    record = stepper.record()
    if YP is not None and k and t_out[0] <= problem.t0:
        # The start's y' has no rates for the algebraic components: complete it.
        YP[0] = start_rates(problem.model, problem.t0, problem.y0, YP[0])
    YP = None if YP is None else YP[:k]
    if failure is None:
        return make_solution(problem, t_out, Y, stepper.method, record, stats, YP=YP,
                             sensitivities=sens)
    partial = make_solution(problem, t_out[:k], Y[:k], stepper.method, record, stats, False,
                            failure, YP=YP, sensitivities=sens)
    raise (RunInterrupted if interrupted else SolverFailure)(failure, partial, t_reached, stats)
