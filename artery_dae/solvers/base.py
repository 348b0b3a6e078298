"""What the driver and the steppers share: output times, argument checks, the Solution."""

from __future__ import annotations

import time
from collections.abc import Callable

import numpy as np

from ..params import check_finite, check_range, shown
from ..problem import Problem
from ..solution import Solution
from ..solver_options import DT_OUT

#: progress(t, t_end, steps): called by the driver at most every
#: :data:`artery_dae.solvers.driver.PROGRESS_INTERVAL_S` seconds.
ProgressCallback = Callable[[float, float, int], None]


class NonFiniteError(ArithmeticError):
    """A residual evaluation produced NaN or inf."""


#: Most output times a run may ask for (dt_out too small for t_end is refused).
MAX_OUTPUT_TIMES = 10_000_000
#: Most stored output values (output times x unknowns): 2**27 doubles, 1 GiB.
MAX_OUTPUT_VALUES = 2**27


def run_dt_out(t0: float, t_end: float, t_eval=None, dt_out: float | None = DT_OUT
               ) -> float | None:
    """The output spacing a run passes to :func:`output_times`: the default
    :data:`DT_OUT` yields to ``t_eval`` and is cut to a shorter span (a run to t = 0.005 has
    its end as its one output step); any other value, None included ((t_end - t0) / 1000),
    is the caller's and passes unchanged (a longer one is refused there).
    """
    if dt_out is None or dt_out != DT_OUT or isinstance(dt_out, bool):
        return dt_out
    if t_eval is not None:
        return None
    try:
        span = float(t_end) - t0
    except (TypeError, ValueError):  # refused by output_times, naming t_end
        return dt_out
    return min(DT_OUT, span) if span > 0 else dt_out


def output_times(
    t0: float, t_end: float, t_eval=None, dt_out: float | None = None
) -> np.ndarray:
    """Validated output times: ``t_eval`` if given, else t0, t0 + dt_out, ..., t_end.

    ``dt_out`` defaults to (t_end - t0) / 1000.

    Raises
    ------
    ValueError
        t_eval and dt_out both given (dt_out would be ignored);
        t_end not finite or not after t0; dt_out not in (0, t_end - t0], or
        giving more than :data:`MAX_OUTPUT_TIMES` times; t_eval not a
        non-empty 1-D array of finite, strictly increasing numbers within
        [t0, t_end].
    """
    t_end = check_range("t_end", t_end, t0, low_open=True)
    if t_eval is not None and dt_out is not None:
        raise ValueError(
            f"dt_out = {shown(dt_out)} and t_eval are both given; admissible: one of them "
            "(t_eval lists the output times, dt_out spaces them evenly)"
        )
    if t_eval is None:
        if dt_out is None:
            dt_out = (t_end - t0) / 1000.0
        dt_out = check_range("dt_out", dt_out, 0.0, t_end - t0, low_open=True)
        count = (t_end - t0) / dt_out
        if not count < MAX_OUTPUT_TIMES:
            raise ValueError(
                f"dt_out = {dt_out!r} gives {count:.3g} output times on [{t0:g}, {t_end:g}]; "
                f"admissible: at most {MAX_OUTPUT_TIMES} output times (a larger dt_out)"
            )
        m = int(np.floor(count * (1.0 + 1e-12)))
        t = t0 + dt_out * np.arange(m + 1)
        if t_end - t[-1] > 1e-9 * dt_out:
            t = np.append(t, t_end)
        t[-1] = min(t[-1], t_end)
        return t
    admissible = "a non-empty 1-D array of finite, strictly increasing times in [t0, t_end]"
    try:
        t = np.atleast_1d(np.asarray(t_eval, dtype=float))
    except (TypeError, ValueError):
        raise ValueError(
            f"t_eval = {t_eval!r:.80} is not an array of numbers; admissible: {admissible}"
        ) from None
    if t.ndim != 1 or t.size == 0:
        raise ValueError(f"t_eval has shape {t.shape}; admissible: {admissible}")
    for k, tk in enumerate(t):
        check_finite(f"t_eval[{k}]", tk)
    if np.any(np.diff(t) <= 0):
        k = int(np.flatnonzero(np.diff(t) <= 0)[0])
        raise ValueError(
            f"t_eval[{k + 1}] = {float(t[k + 1])!r} does not increase; admissible: strictly "
            "increasing times"
        )
    if t[0] < t0 or t[-1] > t_end:
        raise ValueError(
            f"t_eval spans [{t[0]:g}, {t[-1]:g}]; admissible: within [t0, t_end] = "
            f"[{t0:g}, {t_end:g}]"
        )
    return t


def output_buffer(n_times: int, size: int) -> np.ndarray:
    """An empty (n_times, size) array for the outputs, refused if it would be too large.

    Raises
    ------
    ValueError
        More than :data:`MAX_OUTPUT_VALUES` values.
    """
    check_output_size(n_times, size)
    return np.empty((n_times, size))


def check_output_size(n_times: int, size: int) -> None:
    """Refuse outputs of more than :data:`MAX_OUTPUT_VALUES` values (n_times x size)."""
    if n_times * size > MAX_OUTPUT_VALUES:
        raise ValueError(
            f"outputs = {n_times} times x {size} unknowns ({n_times * size * 8 / 2**30:.3g} "
            f"GiB) is too large; admissible: at most {MAX_OUTPUT_VALUES} values "
            "(a larger dt_out, fewer t_eval times or a smaller n)"
        )


def check_run_arguments(problem, options, options_type: type, progress) -> None:
    """Refuse a solver call whose problem, options or progress callback has the wrong kind.

    Raises
    ------
    ValueError
        ``problem`` not a :class:`Problem`, ``options`` not an ``options_type``,
        ``progress`` neither None nor callable.
    """
    if not isinstance(problem, Problem):
        raise ValueError(
            f"problem = {problem!r:.80} is not a Problem; admissible: the result of "
            "build_problem"
        )
    if not isinstance(options, options_type):
        shown = f"{type(options).__name__}(...)" if hasattr(options, "__dataclass_fields__") \
            else f"{options!r:.80}"
        raise ValueError(
            f"options = {shown} is not of type {options_type.__name__}; admissible: options "
            f"of type {options_type.__name__}, or None"
        )
    if progress is not None and not callable(progress):
        raise ValueError(
            f"progress = {progress!r:.80} is not callable; admissible: None or a function "
            "progress(t, t_end, steps)"
        )


def first_non_finite(**arrays: np.ndarray) -> str | None:
    """The name of the first array holding NaN or inf, or None if all are finite."""
    for name, a in arrays.items():
        if not np.isfinite(a).all():
            return name
    return None


#: A wall clock: seconds as a float from an arbitrary origin (``time.perf_counter``).
WallClock = Callable[[], float]


def check_clock(clock: WallClock | None) -> WallClock:
    """The wall clock to use: ``time.perf_counter`` by default, else a callable."""
    if clock is None:
        return time.perf_counter
    if not callable(clock):
        raise ValueError(
            f"clock = {clock!r:.80} is not callable; admissible: None or a function returning "
            "seconds"
        )
    return clock


def make_solution(
    problem: Problem,
    t: np.ndarray,
    Y: np.ndarray,
    method: str,
    options: dict,
    stats: dict,
    success: bool = True,
    message: str = "final time reached",
    *,
    YP: np.ndarray | None = None,
    sensitivities=None,
) -> Solution:
    """Node fields from state vectors Y of shape (len(t), model.size), and their time
    derivatives (``Solution.rates``) from the rates YP of the same shape, if given;
    ``sensitivities``: (SensitivitySystem, array (len(t), p, model.size)) or None, for
    ``Solution.sensitivities``."""
    # The end conditions give the boundary values (clamp, end pressures) and their rates.
    t = np.asarray(t, dtype=float)
    f = problem.model.node_fields(t, Y)
    rates = None if YP is None else problem.model.node_rates(t, Y, YP)
    return Solution(
        t=t, x=problem.model.layout.x.copy(), **f,
        physics=problem.physics, grid=problem.grid, scenario=problem.scenario,
        method=method, options=options, stats=stats, success=success, message=message,
        rates=rates,
        sensitivities=None if sensitivities is None
        else sensitivities[0].node_fields(t, sensitivities[1]),
    )
