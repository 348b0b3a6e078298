"""Cardiac cycles to a periodic state: whole cycles, each restarted from the last state.

:func:`run_cycles` builds the run's problem once (the steady initial state of the scene's
own fluid carrying Q_in(0), ``docs/model.md``, "Initial state") and integrates it with IDA
one period at a time, through the package's driver (:func:`artery_dae.solvers.driver.drive`
with the IDA stepper). Each cycle starts from the state and rates at the end of the last
(completed by :func:`artery_dae.problem.consistent_start`, so that the algebraic part is
consistent to the Newton tolerance), with the output times of every cycle at the same
phases. After each cycle the change of the midpoint pressure p(L/2, t) from the previous
cycle, at the same phases, is measured relative to the cycle's pulse pressure:

    change_k = max_j |p_k(t_j) - p_(k-1)(t_j)| / (max_j p_k - min_j p_k).

A run "until periodic" stops at the first cycle with change_k below the tolerance
(default 1e-3: 0.1 % of the pulse pressure, below the 0.3 % of its range by which the
benchmark's 1D codes differ from one another) or after ``max_cycles``; a fixed count runs
exactly that many. The cycles' outputs are joined into one Solution (the first output of
each later cycle, the previous cycle's last, dropped), with the statistics summed.

The start (``start="charged"``, the default with a Windkessel outflow): the steady flow
carrying Q_in(0) that ends at the periodic mean pressure p_out + (R1 + R2) mean Q_in
rather than at p_out + (R1 + R2) Q_in(0), the Windkessel's capacitor charged to it less
R1 Q_in(0) (a state of the run, not its steady state: P_c then relaxes). The benchmark's
"run from a mean-flow state": the level of the pressure, which the steady start misses
by the pulse's share of the mean, does not have to build up over the Windkessel's time
constant, which with the tube's own compliance is about twice a cycle in the thoracic
aorta (``docs/scenes.md``: cycles to the periodic state either way). ``start="steady"``
is the run's own start.

The restart costs IDA a new start at each cycle (order 1, a small first step): a few
dozen steps against the thousands of a cycle (``docs/scenes.md``).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from artery_dae.problem import Problem, consistent_start, steady_flow
from artery_dae.run import build_run
from artery_dae.solution import FIELD_NAMES, Solution
from artery_dae.solvers.driver import drive
from artery_dae.solvers.ida import IDAStepper
from artery_dae.spec import RunSpec
from artery_dae.threads import one_blas_thread

#: The starts of :func:`run_cycles` (the module docstring).
STARTS = ("charged", "steady")

#: The statistics that add up over the cycles.
_ADDED = ("steps", "residual_evals", "jacobian_evals", "nonlinear_iters",
          "nonlinear_conv_failures", "error_test_failures", "cpu_s", "wall_s")


@dataclass
class CycleRun:
    """What :func:`run_cycles` returns.

    Attributes
    ----------
    solution : Solution
        The whole run, every cycle's outputs joined.
    period : float
        The period (model units).
    changes : list of float
        change_k of each cycle after the first (NaN for the first).
    cpu_s : list of float
        The CPU time of each cycle's integration [s].
    periodic : bool
        Whether the last change is below the tolerance.
    tolerance : float
    final_state : array or None
        The state y at the end of the last cycle (phase 0 of the next): what a later
        run's ``initial`` takes.
    """

    solution: Solution
    period: float
    changes: list[float] = field(default_factory=list)
    cpu_s: list[float] = field(default_factory=list)
    periodic: bool = False
    tolerance: float = 0.0
    final_state: np.ndarray | None = None

    @property
    def cycles(self) -> int:
        """The number of cycles run."""
        return len(self.changes)

    @property
    def last_change(self) -> float:
        """change_k of the last cycle (NaN after a single cycle)."""
        return self.changes[-1]

    def log(self) -> dict[str, Any]:
        """The cycles as JSON-able data (for a summary)."""
        return {"cycles": self.cycles, "periodic": self.periodic,
                "tolerance": self.tolerance,
                "last_change": None if np.isnan(self.last_change) else self.last_change,
                "changes": [None if np.isnan(c) else c for c in self.changes],
                "cpu_s": self.cpu_s}


def _keeping(last: dict[str, Any]) -> type[IDAStepper]:
    """The IDA stepper that also keeps its last output (y, y'), for the next cycle."""

    class KeepingIDAStepper(IDAStepper):
        def advance(self, t_out: float):
            y, yp = super().advance(t_out)
            last.update(t=t_out, y=np.array(y), yp=None if yp is None else np.array(yp))
            return y, yp

    return KeepingIDAStepper


def cycle_change(p_now: np.ndarray, p_before: np.ndarray) -> float:
    """max |p_now - p_before| over the pulse pressure of ``p_now`` (same phases)."""
    pulse = float(np.max(p_now) - np.min(p_now))
    diff = float(np.max(np.abs(p_now - p_before)))
    return diff / pulse if pulse > 0 else (0.0 if diff == 0 else float("inf"))


def charged_start(problem: Problem, mean_flow: float) -> Problem:
    """The problem started from the steady flow carrying Q_in(0) that ends at the
    Windkessel's periodic mean pressure p_out + (R1 + R2) ``mean_flow`` (module docstring).

    Raises
    ------
    ValueError
        An inflow that does not prescribe the flow, or an outflow without
        ``steady_pressure`` (not a Windkessel or resistance).
    InitialStateError
        No steady flow found.
    """
    ends = problem.model.ends
    left, right = ends.left, ends.right
    if left.gives != "flux" or not hasattr(right, "steady_pressure"):
        raise ValueError(f"start = 'charged' with inflow {left.kind!r} and outflow "
                         f"{right.kind!r}; admissible: a prescribed flow into a resistance "
                         "or a Windkessel")
    Q0 = left.value(problem.t0)
    initial = problem.physics.replace(Re=problem.scenario.Re_initial)
    with one_blas_thread():
        steady, y_steady, _ = steady_flow(initial, problem.grid, Q0,
                                          right.steady_pressure(mean_flow))
        y0, yp0 = consistent_start(problem.model, problem.t0, problem.model.embed(y_steady))
    return dataclasses.replace(problem, y0=y0, yp0=yp0, y_steady=y_steady,
                               steady_model=steady)


def run_cycles(spec: RunSpec, period: float, *, count: int | None = None,
               tolerance: float = 1e-3, max_cycles: int = 30, samples: int = 200,
               progress: Callable[[int, float], None] | None = None,
               mean_flow: float | None = None, phases: np.ndarray | None = None,
               initial: np.ndarray | None = None) -> CycleRun:
    """Integrate ``spec`` cycle after cycle (module docstring).

    Parameters
    ----------
    spec : RunSpec
        The run (method "ida"); its t_end and dt_out are replaced by the cycles'.
    period : float
        The period (model units).
    count : int, optional
        Run exactly this many cycles; None: until periodic.
    tolerance : float
        The periodic state's cycle-to-cycle change (relative to the pulse pressure).
    max_cycles : int
        The most cycles until periodic.
    samples : int
        Output intervals a cycle (uniform phases).
    progress : callable(cycle, change), optional
        Called after each cycle.
    mean_flow : float, optional
        The inflow's mean over a period: start from :func:`charged_start` (None: the
        run's own steady start).
    phases : array, optional
        The output phases of every cycle instead of ``samples`` uniform ones: increasing,
        from 0 to ``period`` (both included; the last is the next cycle's start). The
        change is measured at them. For a fit, whose record's times taken modulo the
        period are the outputs (:mod:`artery_dae.fitting.periodic`).
    initial : array, optional
        Start from this state y at t = 0 (completed by :func:`consistent_start`): the
        ``final_state`` of an earlier run, e.g. at nearby parameter values (not with
        ``mean_flow``).

    Raises
    ------
    ValueError
        A method other than IDA, bad counts; and what :func:`artery_dae.run.build_run` refuses.
    InitialStateError, SolverFailure
        As :meth:`artery_dae.run.Run.solve` (a failure in cycle k carries that cycle's
        partial solution).
    """
    if spec.method != "ida":
        raise ValueError(f"method = {spec.method!r}: the cycles run with IDA; admissible: "
                         "'ida'")
    if not period > 0:
        raise ValueError(f"period = {period!r} is out of range; admissible: > 0")
    for name, value in (("count", count), ("max_cycles", max_cycles), ("samples", samples)):
        if value is not None and (isinstance(value, bool) or not isinstance(value, int)
                                  or value < 1):
            raise ValueError(f"{name} = {value!r} is out of range; admissible: an integer "
                             ">= 1")
    if not tolerance > 0:
        raise ValueError(f"tolerance = {tolerance!r} is out of range; admissible: > 0")
    if phases is None:
        phases = period * np.arange(samples + 1) / samples
    phases = np.asarray(phases, dtype=float)
    if (phases.ndim != 1 or phases.size < 2 or phases[0] != 0.0
            or abs(phases[-1] - period) > 1e-12 * period or not np.all(np.diff(phases) > 0)):
        raise ValueError(f"phases = {np.array2string(phases, threshold=6)} are not a "
                         f"cycle's outputs; admissible: increasing, from 0 to the period "
                         f"{period:g}")
    run = build_run(spec.replace(t_end=period, dt_out=period / samples))
    problem = run.problem()
    if mean_flow is not None and initial is not None:
        raise ValueError("mean_flow and initial are both given; admissible: one start")
    if mean_flow is not None:
        problem = charged_start(problem, mean_flow)
    if initial is not None:
        initial = np.asarray(initial, dtype=float)
        if initial.shape != problem.y0.shape:
            raise ValueError(f"initial has shape {initial.shape}; admissible: the "
                             f"problem's state, shape {problem.y0.shape}")
        with one_blas_thread():
            y0, yp0 = consistent_start(problem.model, problem.t0, initial)
        problem = dataclasses.replace(problem, y0=y0, yp0=yp0)
    total = count if count is not None else max_cycles
    last: dict[str, Any] = {}
    stepper = _keeping(last)
    parts: list[Solution] = []
    result = CycleRun(solution=None, period=period, tolerance=tolerance)  # type: ignore
    mid = problem.grid.n // 2
    for k in range(total):
        t0 = k * period
        if k:
            with one_blas_thread():
                y0, yp0 = consistent_start(problem.model, t0, last["y"])
            problem = dataclasses.replace(problem, t0=t0, y0=y0, yp0=yp0)
        t_eval = t0 + phases
        t_eval[-1] = t0 + period
        part = drive(stepper, problem, float(t_eval[-1]), run.options, t_eval=t_eval)
        parts.append(part)
        result.cpu_s.append(float(part.stats["cpu_s"]))
        change = float("nan") if k == 0 else cycle_change(part.p[:, mid], parts[-2].p[:, mid])
        result.changes.append(change)
        if progress is not None:
            progress(k + 1, change)
        if count is None and change < tolerance:
            result.periodic = True
            break
    else:
        result.periodic = count is not None and total > 1 and result.changes[-1] < tolerance
    result.solution = join(parts)
    result.final_state = last["y"]
    return result


def join(parts: list[Solution]) -> Solution:
    """One Solution of consecutive runs (each starting at the last one's end time): the
    fields and rates joined in time, each later run's first output dropped, the counts
    and times of the statistics summed."""
    first = parts[0]
    keep = [slice(None)] + [slice(1, None)] * (len(parts) - 1)

    def cat(get):
        return np.concatenate([get(s)[sl] for s, sl in zip(parts, keep, strict=True)])

    arrays = {name: cat(lambda s, n=name: getattr(s, n)) for name in ("t", *FIELD_NAMES)}
    if first.u_midpoints is not None:
        arrays["u_midpoints"] = cat(lambda s: s.u_midpoints)
    rates = None
    if all(s.rates is not None for s in parts):
        rates = {name: cat(lambda s, n=name: s.rates[n]) for name in first.rates}
    stats = dict(parts[-1].stats)
    for name in _ADDED:
        values = [s.stats.get(name) for s in parts]
        if all(v is not None for v in values):
            stats[name] = sum(values)
    stats["cycles"] = len(parts)
    return dataclasses.replace(parts[-1], rates=rates, stats=stats, **arrays)
