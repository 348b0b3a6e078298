"""What every time integrator shares: output times, progress, building the Solution."""

from __future__ import annotations

import time
from collections.abc import Callable

import numpy as np

from ..params import check_finite, check_range
from ..scenarios import Problem
from ..solution import Solution

#: progress(t, t_end, steps) is called at most every ``PROGRESS_INTERVAL_S`` seconds.
ProgressCallback = Callable[[float, float, int], None]
PROGRESS_INTERVAL_S = 0.5


class NonFiniteError(ArithmeticError):
    """A residual evaluation produced NaN or inf."""


def output_times(
    t0: float, t_end: float, t_eval=None, dt_out: float | None = None
) -> np.ndarray:
    """Validated output times: ``t_eval`` if given, else t0, t0 + dt_out, ..., t_end.

    ``dt_out`` defaults to (t_end - t0) / 1000.
    """
    t_end = check_range("t_end", t_end, t0, low_open=True)
    if t_eval is None:
        if dt_out is None:
            dt_out = (t_end - t0) / 1000.0
        dt_out = check_range("dt_out", dt_out, 0.0, t_end - t0, low_open=True)
        m = int(np.floor((t_end - t0) / dt_out * (1.0 + 1e-12)))
        t = t0 + dt_out * np.arange(m + 1)
        if t_end - t[-1] > 1e-9 * dt_out:
            t = np.append(t, t_end)
        t[-1] = min(t[-1], t_end)
        return t
    t = np.atleast_1d(np.asarray(t_eval, dtype=float))
    if t.ndim != 1 or t.size == 0:
        raise ValueError(f"t_eval has shape {t.shape}; admissible: a non-empty 1-D array")
    for k, tk in enumerate(t):
        check_finite(f"t_eval[{k}]", tk)
    if np.any(np.diff(t) <= 0):
        k = int(np.flatnonzero(np.diff(t) <= 0)[0])
        raise ValueError(
            f"t_eval[{k + 1}] = {t[k + 1]!r} does not increase; admissible: strictly "
            "increasing times"
        )
    if t[0] < t0 or t[-1] > t_end:
        raise ValueError(
            f"t_eval spans [{t[0]:g}, {t[-1]:g}]; admissible: within [t0, t_end] = "
            f"[{t0:g}, {t_end:g}]"
        )
    return t


class Clock:
    """CPU and wall time since creation, and a throttle for progress reports."""

    def __init__(self, progress: ProgressCallback | None) -> None:
        self.cpu0 = time.process_time()
        self.wall0 = time.perf_counter()
        self._progress = progress
        self._next = self.wall0 + PROGRESS_INTERVAL_S

    def cpu(self) -> float:
        return time.process_time() - self.cpu0

    def wall(self) -> float:
        return time.perf_counter() - self.wall0

    def tick(self, t: float, t_end: float, steps: int) -> None:
        if self._progress is None:
            return
        now = time.perf_counter()
        if now >= self._next:
            self._next = now + PROGRESS_INTERVAL_S
            self._progress(t, t_end, steps)


def make_solution(
    problem: Problem,
    t: np.ndarray,
    Y: np.ndarray,
    method: str,
    options: dict,
    stats: dict,
    success: bool = True,
    message: str = "final time reached",
) -> Solution:
    """Node fields from state vectors Y of shape (len(t), model.size)."""
    model = problem.model
    ends = np.array([model.pressures(tk) for tk in t]).reshape(len(t), 2)
    f = model.layout.unpack(Y, 1.0, (0.0, problem.physics.L_u), (ends[:, 0], ends[:, 1]))
    return Solution(
        t=np.asarray(t, dtype=float), x=model.layout.x.copy(), **f,
        physics=problem.physics, grid=problem.grid, scenario=problem.scenario,
        method=method, options=options, stats=stats, success=success, message=message,
    )
