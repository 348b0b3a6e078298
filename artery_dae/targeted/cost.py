"""The layout competition's cost model: CPU per step = b + a n fitted to a layout's own
trials, the CPU it predicts for a run, and the pruning of a layout whose next trial
would cost more than the best candidate so far (:mod:`artery_dae.targeted`)."""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np


def fit_step_cost(trials: Sequence[dict[str, Any]]) -> tuple[float, float]:
    """The cost model of one layout: CPU per step = b + a n, fitted to its trials.

    Parameters
    ----------
    trials : sequence of dict
        Each with ``n``, ``steps`` and ``cpu_s`` (the pilots and probes of the layout).

    Returns
    -------
    (b, a) : tuple of float
        Seconds per step and seconds per step and cell, both >= 0, minimising the
        relative squared error over the trials with steps > 0 and cpu_s > 0; a = 0
        when the trials are all on one grid; (0, 0) when none has a positive cost.
    """
    rows = [(t["n"], t["cpu_s"] / t["steps"]) for t in trials
            if t["steps"] > 0 and t["cpu_s"] > 0]
    if not rows:
        return 0.0, 0.0
    n = np.array([r[0] for r in rows], dtype=float)
    y = np.array([r[1] for r in rows])
    if np.ptp(n) == 0:
        return float(np.median(y)), 0.0
    # relative residuals: each row divided by its own cost per step; two unknowns, so the
    # non-negative least squares is the free fit or the better of the two one-term fits
    # (scipy.optimize is not loaded at the command line's start-up: tests/test_imports.py)
    M = np.column_stack([1.0 / y, n / y])
    b, a = np.linalg.lstsq(M, np.ones_like(y), rcond=None)[0]
    if b < 0 or a < 0:
        only_b = (np.sum(M[:, 0]) / np.sum(M[:, 0] ** 2), 0.0)
        only_a = (0.0, np.sum(M[:, 1]) / np.sum(M[:, 1] ** 2))
        b, a = min((only_b, only_a),
                   key=lambda x: float(np.sum((M @ np.array(x) - 1.0) ** 2)))
    return float(b), float(a)


def predicted_cpu(cost: tuple[float, float], n: int, steps: float) -> float:
    """The cost model's CPU time of a run of ``steps`` steps on n cells: steps (b + a n)."""
    b, a = cost
    return float(steps * (b + a * n))


def next_trial_cpu(trials: Sequence[dict[str, Any]], n: int, rtol: float) -> float:
    """The least CPU a layout's next trial (n, rtol) is expected to take, from the cost
    model of its ``trials`` so far (:func:`fit_step_cost`) and the fewest steps any of them
    at that rtol took (at another rtol, the fewest of all: a tighter rtol takes more);
    0 before the first trial (nothing to predict from)."""
    if not trials:
        return 0.0
    same = [t["steps"] for t in trials if t["rtol"] == rtol] or [t["steps"] for t in trials]
    return predicted_cpu(fit_step_cost(trials), n, min(same))


class Pruned(Exception):
    """A layout's trials took more CPU than the best candidate so far is predicted to."""


def prune_reason(trials: Sequence[dict[str, Any]], n: int, rtol: float,
                 budget: float, what: str = "next trial") -> str | None:
    """Why a layout whose ``trials`` so far are these does not run its next trial (n,
    rtol): its cost model (:func:`next_trial_cpu`) predicts more CPU than ``budget``, the
    predicted CPU of the best candidate so far (any CPU at all when that candidate is a
    trial already run, ``budget`` 0); None to run it. ``what``: "next trial", or "final
    run" for the least final run the layout's pilots allow (its n a lower bound, its
    steps the fewest at the pilots' rtol: a lower bound of its cost)."""
    guess = next_trial_cpu(trials, n, rtol) if budget > 0 else math.inf
    if not guess > budget:
        return None
    where = (f"n >= {n} at rtol <= {rtol:g}" if what == "final run"
             else f"n = {n} at rtol {rtol:g}")
    return (f"its {what}, {where}, would take "
            + (f"about {guess:.3g} s CPU by its cost model" if
               math.isfinite(guess) else "CPU")
            + f", more than the predicted {budget:.3g} s of the best "
            "candidate so far")
