"""Quantities read off a Solution: stretches, end flow rates, the run summary."""

from __future__ import annotations

from typing import Any

import numpy as np

from .solution import Solution


def stretches(sol: Solution) -> tuple[np.ndarray, np.ndarray]:
    """lambda1 = sqrt(1 + R_x^2) / S_x and lambda2 = R / R_u at the midpoints.

    Evaluated as the model does (section 4): differences of the neighbouring
    nodes and their mean, shape (len(t), n).
    """
    dx = np.diff(sol.x)
    Rx = np.diff(sol.R, axis=1) / dx
    Sx = np.diff(sol.S, axis=1) / dx
    lambda1 = np.sqrt(1.0 + Rx * Rx) / Sx
    lambda2 = 0.5 * (sol.R[:, 1:] + sol.R[:, :-1]) / sol.physics.R_u
    return lambda1, lambda2


def end_flow_rates(sol: Solution) -> tuple[np.ndarray, np.ndarray]:
    """Q = R^2 u at x = 0 and x = L over time (R = 1 there, so Q = u)."""
    Q = sol.flow_rate
    return Q[:, 0], Q[:, -1]


def summary(sol: Solution) -> dict[str, Any]:
    """The run summary printed by ``artery-dae run --json``.

    Keys: success, method, t_end, R_mid_final, Q_left_final, Q_right_final,
    max_lambda1, max_lambda2 (over the midpoints and the output times),
    steps, cpu_s, and the parameters that identify the run.
    """
    lambda1, lambda2 = stretches(sol)
    Q_left, Q_right = end_flow_rates(sol)
    return {
        "success": bool(sol.success),
        "method": sol.method,
        "scenario": sol.scenario.kind,
        "c": sol.physics.c,
        "gamma": sol.physics.gamma,
        "n": sol.grid.n,
        "t_end": float(sol.t[-1]),
        "R_mid_final": float(sol.R_mid[-1]),
        "Q_left_final": float(Q_left[-1]),
        "Q_right_final": float(Q_right[-1]),
        "max_lambda1": float(lambda1.max()),
        "max_lambda2": float(lambda2.max()),
        "steps": int(sol.stats.get("steps", 0)),
        "cpu_s": float(sol.stats.get("cpu_s", float("nan"))),
        "wall_s": float(sol.stats.get("wall_s", float("nan"))),
    }
