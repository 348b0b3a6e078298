"""The time-stepping driver on its own: limits, outputs, failures, statistics, with a toy
stepper whose steps are known in advance (nothing here depends on the machine's speed)."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from artery_dae import (
    GridParameters,
    IDAOptions,
    PhysicalParameters,
    RunInterrupted,
    SolverFailure,
    TrapezoidOptions,
    build_problem,
    solve_ida,
    solve_trapezoid,
)
from artery_dae.solvers.driver import STATISTICS, LimitReached, Limits, drive
from artery_dae.solvers.stepper import COUNTER_NAMES, Counters, StepFailure, Stepper


@pytest.fixture(scope="module")
def problem():
    return build_problem(PhysicalParameters(c=50.0, gamma=2.0), GridParameters(n=8))


@dataclasses.dataclass(frozen=True)
class ToyOptions:
    h: float = 0.1
    max_steps: int = 1000
    max_wall_s: float | None = None
    nan_after: float = math.inf  # outputs after this time are NaN
    fail_at_step: int = 0  # raise StepFailure on this step (0: never)
    interrupt_at_step: int = 0  # raise KeyboardInterrupt on this step (0: never)


class Toy(Stepper):
    """Steps of h landing on t_end; the state stays the start; counts one residual a step."""

    method = "toy"
    options_type = ToyOptions

    def __init__(self, problem, t_end, options):
        super().__init__(problem, t_end, options)
        self.counters = Counters(error_test_failures=None)

    def _advance_impl(self, t_out):
        o = self.options
        while self.t < t_out - 1e-12:
            self._begin_step()
            j = self.steps + 1
            if j == o.fail_at_step:
                raise StepFailure(f"toy step {j} failed")
            if j == o.interrupt_at_step:
                raise KeyboardInterrupt
            self.counters.residual_evals += 1
            self._accept(min(self.t0 + j * o.h, self.t_end))
        y = self.problem.y0.copy()
        if t_out > o.nan_after:
            y[0] = np.nan
        return y, None


class CountingClock:
    def __init__(self) -> None:
        self.readings = 0

    def __call__(self) -> float:
        self.readings += 1
        return float(self.readings)


def test_a_run_reads_the_clock_once_per_accepted_step_but_the_last(problem):
    clock = CountingClock()
    sol = drive(Toy, problem, 1.0, ToyOptions(max_wall_s=1e9), dt_out=0.05, clock=clock)
    assert sol.success and sol.method == "toy" and sol.t.size == 21
    assert sol.stats["steps"] == 10 and sol.stats["t_reached"] == 1.0
    # start, steps 1..9 (the 10th is the last), wall_s at the end
    assert clock.readings == 1 + 9 + 1
    assert tuple(sol.stats) == STATISTICS
    assert sol.stats["residual_evals"] == 10 and sol.stats["error_test_failures"] is None
    np.testing.assert_array_equal(sol.R, np.tile(sol.R[0], (21, 1)))


def test_the_budget_stops_after_the_outputs_its_steps_cover(problem):
    with pytest.raises(SolverFailure, match="^solver failed at t = 0.3: step budget "
                       "max_steps = 3 exhausted$") as info:
        drive(Toy, problem, 1.0, ToyOptions(max_steps=3), dt_out=0.05)
    exc = info.value
    assert exc.stats["steps"] == 3 and exc.t_reached == pytest.approx(0.3)
    assert exc.partial.t[-1] == pytest.approx(0.3) and exc.partial.t.size == 7
    assert not exc.partial.success and exc.partial.message == exc.reason


def test_the_wall_clock_limit(problem):
    with pytest.raises(SolverFailure, match="wall-clock limit max_wall_s = 2.5 s") as info:
        drive(Toy, problem, 1.0, ToyOptions(max_wall_s=2.5), clock=CountingClock())
    assert info.value.stats["steps"] == 3  # readings 2, 3, 4: 3 s after the start at 1


def test_a_non_finite_output_is_not_stored(problem):
    with pytest.raises(SolverFailure, match=r"^solver failed at t = 0.4: non-finite y at "
                       r"t = 0.45$") as info:
        drive(Toy, problem, 1.0, ToyOptions(nan_after=0.42), dt_out=0.05)
    exc = info.value
    assert exc.partial.t[-1] == pytest.approx(0.4) and np.all(np.isfinite(exc.partial.R))
    assert exc.t_reached == exc.stats["t_reached"] == pytest.approx(0.4)
    assert exc.stats["steps"] == 5  # the step to 0.5 was taken; its output is not trusted


def test_a_step_failure_and_ctrl_c_carry_the_partial_solution(problem):
    with pytest.raises(SolverFailure, match="toy step 4 failed") as info:
        drive(Toy, problem, 1.0, ToyOptions(fail_at_step=4), dt_out=0.1)
    assert info.value.t_reached == pytest.approx(0.3) and info.value.partial.t.size == 4
    with pytest.raises(RunInterrupted, match="interrupted") as info:
        drive(Toy, problem, 1.0, ToyOptions(interrupt_at_step=2), dt_out=0.1)
    assert info.value.t_reached == pytest.approx(0.1) and info.value.partial.t.size == 2
    assert not isinstance(info.value, Exception)


def test_limits():
    limits = Limits.from_options(IDAOptions(max_steps=7, max_wall_s=2.0))
    assert (limits.max_steps, limits.max_wall_s) == (7, 2.0) and callable(limits.clock)
    assert Limits.from_options(TrapezoidOptions(), clock=CountingClock()).max_wall_s is None
    with pytest.raises(dataclasses.FrozenInstanceError):
        limits.max_steps = 8
    with pytest.raises(ValueError, match="^max_steps = 0 "):
        Limits(max_steps=0)
    with pytest.raises(ValueError, match="^max_wall_s = -1.0 "):
        Limits(max_wall_s=-1.0)
    with pytest.raises(ValueError, match="^clock = 3 is not callable"):
        Limits(clock=3)
    assert issubclass(LimitReached, StepFailure)


def test_both_methods_report_the_same_statistics(problem):
    ida = solve_ida(problem, 0.1, t_eval=[0.0, 0.1])
    trap = solve_trapezoid(problem, 0.1, TrapezoidOptions(dt=1e-2), t_eval=[0.0, 0.1])
    assert tuple(ida.stats) == tuple(trap.stats) == STATISTICS
    assert STATISTICS[1:1 + len(COUNTER_NAMES)] == COUNTER_NAMES
    assert ida.stats["backtracks"] is None and trap.stats["error_test_failures"] is None
    for sol in (ida, trap):
        assert all(isinstance(sol.stats[k], int) for k in STATISTICS[:-4]
                   if sol.stats[k] is not None)


def test_a_stepper_advances_once_finished_only_by_refusing(problem):
    toy = Toy(problem, 0.2, ToyOptions())
    assert toy.status == "running" and toy.t == problem.t0
    y, yp = toy.advance(problem.t0)
    assert y is problem.y0 and toy.steps == 0
    toy.advance(0.2)
    assert toy.status == "finished" and toy.steps == 2 and toy.t == pytest.approx(0.2)
    with pytest.raises(RuntimeError, match="status is 'finished'"):
        toy.advance(0.3)
