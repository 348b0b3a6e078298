"""Weighted nonlinear least squares from one start, and the covariance of the estimate.

The generic part of a fit, for any model z -> (series, Jacobian):
:class:`Objective` (weighted residuals r = (model - data) / sigma and their
Jacobian), :func:`solve_start` (scipy's ``least_squares``, trust-region
reflective within the bounds, from one start: what an executor's worker runs) and
:func:`covariance` (the inverse Fisher information, scaled by the residual variance
when the noise was estimated).
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..threads import single_threaded

#: model(z) -> series values (m,); jacobian(z) -> (m, p).
Model = Callable[[np.ndarray], np.ndarray]


@dataclass
class Objective:
    """Weighted residuals r(z) = (model(z) - data) / sigma and their Jacobian.

    Parameters
    ----------
    model : object with ``values(z)`` and ``jacobian_at(z)``
        E.g. :class:`artery_dae.fitting.model.ModelEvaluation`; picklable for a
        process pool.
    data : array, shape (m,)
    sigma : array, shape (m,)
        The noise standard deviation of each value (> 0).
    """

    model: Any
    data: np.ndarray
    sigma: np.ndarray

    def residuals(self, z: np.ndarray) -> np.ndarray:
        return (self.model.values(z) - self.data) / self.sigma

    def jacobian(self, z: np.ndarray) -> np.ndarray:
        return self.model.jacobian_at(z) / self.sigma[:, None]


#: progress(evaluation, cost): after each evaluation of the residuals (1, 2, ...), with
#: the cost at that trial point (inf for a rejected one).
EvaluationProgress = Callable[[int, float], None]


def solve_start(objective: Objective, z0: np.ndarray, lower: np.ndarray, upper: np.ndarray,
                max_nfev: int = 30, xtol: float = 1e-6, ftol: float = 1e-6,
                progress: EvaluationProgress | None = None) -> dict[str, Any]:
    """Least squares from one start (scipy.optimize.least_squares, method "trf").

    It stops when a step changes z by less than ``xtol`` (relative), or the cost by less
    than ``ftol`` (relative): with noise, the cost is about m / 2 at the estimate and a
    change of 1e-6 of it is a step of about 0.03 standard deviations.

    Runs with one BLAS thread (:func:`artery_dae.threads.single_threaded`), as a
    sweep's case does: several starts run side by side on an executor. ``progress``
    (optional, in the process that runs the least squares) is called after each
    evaluation of the residuals with its number and cost.

    Returns
    -------
    dict
        ``z0``, ``z`` (the estimate), ``cost`` (half the sum of squared weighted
        residuals), ``residuals`` (the weighted residuals at ``z``, a list), ``nfev``,
        ``njev``, ``success``, ``status``, ``message``, ``wall_s``, ``runs`` (model runs
        of this call, the finite differences' included), ``failed_runs`` (rejected trial
        points: runs that failed, NaN residuals); on an exception in the model (a failed
        run), ``success`` False, ``cost`` inf, no ``residuals`` and its message.
    """
    from scipy.optimize import least_squares

    start = time.perf_counter()
    runs = getattr(objective.model, "runs", 0)
    failed = getattr(objective.model, "failed_runs", 0)
    z0 = np.clip(np.asarray(z0, dtype=float), lower, upper)
    residuals = objective.residuals
    if progress is not None:
        count = 0

        def residuals(z: np.ndarray) -> np.ndarray:
            nonlocal count
            r = objective.residuals(z)
            count += 1
            cost = 0.5 * float(r @ r)
            progress(count, cost if math.isfinite(cost) else math.inf)
            return r

    try:
        with single_threaded():
            res = least_squares(residuals, z0, jac=objective.jacobian,
                                bounds=(lower, upper), method="trf", x_scale=1.0,
                                xtol=xtol, ftol=ftol, gtol=1e-10, max_nfev=max_nfev)
    except Exception as exc:  # a failed run (SolverFailure, no initial state): a failed start
        return {"z0": z0.tolist(), "z": z0.tolist(), "cost": math.inf, "nfev": 0, "njev": 0,
                "success": False, "status": -1, "message": f"{type(exc).__name__}: {exc}",
                "wall_s": time.perf_counter() - start,
                "runs": getattr(objective.model, "runs", 0) - runs,
                "failed_runs": getattr(objective.model, "failed_runs", 0) - failed}
    return {"z0": z0.tolist(), "z": res.x.tolist(), "cost": float(res.cost),
            "residuals": res.fun.tolist(), "nfev": int(res.nfev), "njev": int(res.njev or 0),
            "success": bool(res.success), "status": int(res.status),
            "message": str(res.message), "wall_s": time.perf_counter() - start,
            "runs": getattr(objective.model, "runs", 0) - runs,
            "failed_runs": getattr(objective.model, "failed_runs", 0) - failed}


def covariance(jac: np.ndarray, cost: float, scaled: bool) -> tuple[np.ndarray, float]:
    """The covariance of a least-squares estimate from the Fisher information J^T J.

    Parameters
    ----------
    jac : array, shape (m, p)
        The Jacobian of the weighted residuals r = (model - data) / sigma at the estimate.
    cost : float
        Half the sum of the squared weighted residuals at the estimate.
    scaled : bool
        Whether the noise levels sigma were estimated rather than known: then the
        covariance is scaled by s^2 = 2 cost / (m - p), the residual variance in the
        units of the weights (1 for known noise).

    Returns
    -------
    cov : array, shape (p, p)
        s^2 (J^T J)^-1 (pseudo-inverse if J^T J is singular: the unseen direction
        then has infinite variance, shown as inf).
    s2 : float
        The factor s^2 applied.

    Raises
    ------
    ValueError
        m <= p: no degree of freedom left to estimate the noise (scaled).
    """
    jac = np.asarray(jac, dtype=float)
    m, p = jac.shape
    if scaled and m <= p:
        raise ValueError(f"{m} values for {p} parameters; admissible: more values than "
                         "parameters to estimate the noise")
    s2 = 2.0 * cost / (m - p) if scaled else 1.0
    # Through the SVD: conditioned as J itself, not as J^T J.
    _, sv, vt = np.linalg.svd(jac, full_matrices=False)
    tiny = sv <= sv.max(initial=0.0) * max(m, p) * np.finfo(float).eps
    inv = np.where(tiny, np.inf, 1.0 / np.where(tiny, 1.0, sv) ** 2)
    if np.any(tiny):
        cov = np.full((p, p), np.inf)
        ok = ~tiny
        cov_ok = (vt[ok].T * inv[ok]) @ vt[ok]
        seen = np.all(np.abs(vt[tiny]) < 1e-12, axis=0)
        cov[np.ix_(seen, seen)] = cov_ok[np.ix_(seen, seen)]
        return s2 * cov, s2
    return s2 * (vt.T * inv) @ vt, s2


def correlation(cov: np.ndarray) -> np.ndarray:
    """The correlation matrix of a covariance (NaN where a variance is 0 or inf)."""
    d = np.sqrt(np.diag(cov))
    with np.errstate(invalid="ignore", divide="ignore"):
        corr = cov / np.outer(d, d)
    corr[~np.isfinite(corr)] = np.nan
    return corr
