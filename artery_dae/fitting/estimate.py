"""Fitting the wall: least squares of the model against a measured record.

:func:`fit` estimates some parameters (by default the wall's c and gamma) from
measured R(1, t) and/or p(1, t) (and R, p at other positions), and gives a
:class:`FitResult`: the estimates, their covariance from the Fisher information,
95 % confidence intervals, the correlation matrix, the residuals, every start's
outcome and remarks on what the record cannot identify. Method and defaults
(measured): docs/fitting.md.
"""

from __future__ import annotations

import json
import math
import os
import signal
import time
from collections.abc import Callable, Mapping, Sequence
from concurrent.futures import Executor, ProcessPoolExecutor, as_completed
from dataclasses import dataclass, field
from functools import partial
from pathlib import Path
from typing import Any

import numpy as np

from ..checks import check_int
from ..dispersion import continuum_dispersion, natural_frequency_estimate
from ..solution import SolverFailure
from ..spec import RunSpec
from ..threads import passive_openmp
from .least_squares import Objective, correlation, covariance, solve_start
from .model import SENSITIVITY_ATOL_FACTOR, STEP_BUDGET, ModelEvaluation
from .parameters import Coordinates
from .record import Record, as_record

#: The fit's default grid and IDA tolerances (a case field given to :func:`fit` wins).
#: Measured (validation/fit.py --study bias, docs/fitting.md) on noiseless records made
#: at n = 400, rtol 1e-9, as bias / noise-induced std of a 1 %-noise record of R_mid and
#: p_mid on t in [0, 10]: c = 10, gamma = 0.5 (the longest ringing, the sharpest c):
#: n = 50: 6.7, n = 100: 1.6, n = 200: 0.38 for c (gamma below 0.4 everywhere);
#: rtol 1e-6 against 1e-7 changes neither by more than 0.1.
FIT_DEFAULTS = {"n": 200, "rtol": 1e-6, "atol": 1e-8}
#: |correlation| above which two estimates are called strongly correlated.
CORRELATION_MAX = 0.95
#: Relative standard deviation above which an estimate is called poorly determined.
RELATIVE_STD_MAX = 0.1
#: Most natural periods a record must hold for its frequency to be seen.
MIN_PERIODS = 1.0
#: Largest number of least-squares iterations (model evaluations) per start.
MAX_NFEV = 30


@dataclass(frozen=True, eq=False)
class FitResult:
    """The outcome of :func:`fit`.

    Attributes
    ----------
    params : tuple of str
        The fitted parameters.
    estimates, std : dict of str to float
        Estimates and their standard deviations (delta method from the covariance of
        the fit's coordinates: for log coordinates std = theta sigma_z).
    ci95 : dict of str to (float, float)
        95 % confidence intervals, in the fit's coordinates (for c and gamma
        exp(log theta -+ q sigma_z), q the normal quantile 1.96 for known noise, the
        Student-t quantile for estimated noise).
    covariance, correlation : arrays, shape (p, p)
        Of the estimates (in the parameters' own units).
    t : array
        The record's times.
    data, fitted, residuals : dict of str to array
        Per series: the measured values, the fitted model, data - model.
    noise : dict of str to float
        The noise standard deviation of each series (given, or estimated from the
        residuals of that series).
    noise_estimated : dict of str to bool
    s2 : float
        The factor of the covariance (2 cost / (m - p) when all noise was estimated, else 1).
    cost : float
        Half the sum of squared weighted residuals at the estimate, weighted by 1 /
        ``noise`` (the final sigmas: given, or estimated from the residuals).
    nfev, njev : int
        Least-squares evaluations of the best start (scipy's counts).
    runs : int
        Model runs of all starts and the reweighting, finite differences included.
    success : bool
    message : str
    wall_s : float
    starts : list of dict
        Every start: ``start`` and ``estimate`` (parameter values), ``cost`` (at the
        start's estimate, weighted by 1 / ``noise`` as the fit's ``cost``: comparable
        with it and between the starts), ``cost_first_weights`` (the cost its least
        squares minimised, weighted by the given noise or else by each series' range),
        ``nfev``, ``success``, ``message``, ``wall_s``; the best (lowest cost) is
        ``best_start``.
    best_start : int
    remarks : list of str
        What the record cannot identify (strong correlation, a poorly determined
        estimate, a record too short, an estimate at a bound, residuals that do not
        match the given noise).
    spec : dict
        The case (RunSpec fields) at the estimate.
    jacobian : str
    """

    params: tuple[str, ...]
    estimates: dict[str, float]
    std: dict[str, float]
    ci95: dict[str, tuple[float, float]]
    covariance: np.ndarray
    correlation: np.ndarray
    t: np.ndarray
    data: dict[str, np.ndarray]
    fitted: dict[str, np.ndarray]
    residuals: dict[str, np.ndarray]
    noise: dict[str, float]
    noise_estimated: dict[str, bool]
    s2: float
    cost: float
    nfev: int
    njev: int
    runs: int
    success: bool
    message: str
    wall_s: float
    starts: list[dict[str, Any]] = field(default_factory=list)
    best_start: int = 0
    remarks: list[str] = field(default_factory=list)
    spec: dict[str, Any] = field(default_factory=dict)
    jacobian: str = "sensitivities"

    def to_dict(self, series: bool = True) -> dict[str, Any]:
        """A JSON-able dict: ``estimates`` (per parameter ``value``, ``ci95`` as [low,
        high], ``std``), ``correlation`` (by parameter pair), ``cost``, ``nfev``,
        ``success``, ``wall_s``, ``remarks``, ``starts``, ...; with ``series`` also the
        times, data, fitted values and residuals (:meth:`load` reads them back)."""
        doc = {
            "params": list(self.params),
            "estimates": {p: {"value": self.estimates[p], "ci95": list(self.ci95[p]),
                              "std": self.std[p]} for p in self.params},
            "correlation": {a: {b: _num(self.correlation[i, j])
                                for j, b in enumerate(self.params)}
                            for i, a in enumerate(self.params)},
            "covariance": [[_num(v) for v in row] for row in self.covariance],
            "cost": self.cost, "nfev": self.nfev, "njev": self.njev, "runs": self.runs,
            "success": self.success, "message": self.message, "wall_s": self.wall_s,
            "noise": self.noise, "noise_estimated": self.noise_estimated, "s2": self.s2,
            "remarks": list(self.remarks), "starts": self.starts,
            "best_start": self.best_start, "spec": self.spec, "jacobian": self.jacobian,
        }
        if series:
            doc["series"] = {"t": self.t.tolist(),
                             **{k: {"data": self.data[k].tolist(),
                                    "fitted": self.fitted[k].tolist()} for k in self.data}}
        return doc

    def save(self, path: str | os.PathLike) -> Path:
        """Write :meth:`to_dict` as JSON; :meth:`load` reads it back."""
        path = Path(path)
        path.write_text(json.dumps(self.to_dict(), indent=1) + "\n")
        return path

    @classmethod
    def load(cls, path: str | os.PathLike) -> FitResult:
        """Read a result written by :meth:`save`.

        Raises
        ------
        ValueError
            The file is not a saved fit result.
        """
        try:
            doc = json.loads(Path(path).read_text())
            params = tuple(doc["params"])
            series = doc["series"]
            data = {k: np.array(v["data"]) for k, v in series.items() if k != "t"}
            fitted = {k: np.array(v["fitted"]) for k, v in series.items() if k != "t"}
            est = doc["estimates"]
            return cls(
                params=params,
                estimates={p: est[p]["value"] for p in params},
                std={p: est[p]["std"] for p in params},
                ci95={p: tuple(est[p]["ci95"]) for p in params},
                covariance=np.array(doc["covariance"], dtype=float),
                correlation=np.array([[_nan(doc["correlation"][a][b]) for b in params]
                                      for a in params]),
                t=np.array(series["t"]), data=data, fitted=fitted,
                residuals={k: data[k] - fitted[k] for k in data},
                noise=doc["noise"], noise_estimated=doc["noise_estimated"], s2=doc["s2"],
                cost=doc["cost"], nfev=doc["nfev"], njev=doc["njev"], runs=doc["runs"],
                success=doc["success"], message=doc["message"], wall_s=doc["wall_s"],
                starts=doc["starts"], best_start=doc["best_start"],
                remarks=doc["remarks"], spec=doc["spec"], jacobian=doc["jacobian"])
        except (KeyError, TypeError, ValueError) as exc:
            raise ValueError(f"{path} is not a saved fit result ({type(exc).__name__}: "
                             f"{exc}); admissible: a file written by FitResult.save") from None

    def summary_lines(self) -> list[str]:
        """One line per parameter (estimate, std, interval), then the remarks."""
        lines = [f"{p} = {self.estimates[p]:.6g} +- {self.std[p]:.3g} (95 %: "
                 f"[{self.ci95[p][0]:.6g}, {self.ci95[p][1]:.6g}])" for p in self.params]
        return lines + [f"remark: {r}" for r in self.remarks]


@dataclass(frozen=True)
class FitProgress:
    """What :func:`fit` tells its ``progress`` callback.

    Attributes
    ----------
    stage : {"start", "reweight"}
        The least squares from a start, or the second pass with the estimated sigmas
        (several series).
    start, starts : int
        The start (1-based) and the number of starts (the best start for "reweight").
    evaluation : int
        Evaluations of the residuals so far in this stage (one model run each; the
        Jacobian's runs are not counted); with ``done`` the start's total.
    cost : float
        Half the sum of squared weighted residuals at that point (inf: a rejected point).
    weights : str
        What the cost is weighted by: "given noise", "series ranges" (the first pass of
        a series whose noise is estimated: a different scale from the result's ``cost``)
        or "estimated noise".
    done : bool
        The start (stage) finished; ``cost`` is then its best.
    """

    stage: str
    start: int
    starts: int
    evaluation: int
    cost: float
    weights: str
    done: bool = False


#: progress(FitProgress): see :func:`fit`.
FitProgressCallback = Callable[[FitProgress], None]


def _num(v: float) -> float | None:
    return None if not math.isfinite(v) else float(v)


def _nan(v: float | None) -> float:
    return float("nan") if v is None else float(v)


def fit(
    data: Any,
    params: Sequence[str] = ("c", "gamma"),
    spec: RunSpec | None = None,
    *,
    noise: Mapping[str, float] | None = None,
    bounds: Mapping[str, Sequence[float]] | None = None,
    starts: Sequence[Mapping[str, float]] | Mapping[str, Sequence[float]] | None = None,
    executor: Executor | None = None,
    jacobian: str = "sensitivities",
    max_nfev: int = MAX_NFEV,
    sensitivity_atol_factor: float = SENSITIVITY_ATOL_FACTOR,
    progress: FitProgressCallback | None = None,
    evaluation: Callable[..., ModelEvaluation] = ModelEvaluation,
    **case: Any,
) -> FitResult:
    """Least squares of the model against a measured record.

    Parameters
    ----------
    data : path, mapping, DataFrame or Record
        Column ``t`` and one or more of R_mid, p_mid, R(x=X), p(x=X)
        (:mod:`artery_dae.fitting.record`); t = 0 is the start of the run the case
        defines (the switch from the viscous steady flow to relaxation or forcing).
    params : sequence of str
        The parameters to estimate, from :data:`artery_dae.fitting.FIT_PARAMETERS` (the
        sensitivities' declared parameters: c, c1, c3, gamma, dp, eps, St, and the end
        conditions' q_in, r_out, r1, r2, compliance where the case uses them).
    spec : RunSpec, optional
        The case (the other parameters, the scenario, the grid and the solver);
        default ``RunSpec(**FIT_DEFAULTS)``. Its values of ``params`` are the default
        start. Its t_end and dt_out are replaced by the record's times.
    **case
        RunSpec fields that replace those of ``spec`` (``n=200``, ``scenario="forced"``).
    noise : mapping of series name to float, optional
        The noise standard deviation of a series (weight 1 / sigma). A series left out
        has its sigma estimated from its residuals: the fit is weighted by the series'
        range first, then by the estimated sigmas (once more from the estimate, when
        there are several series), and the covariance is scaled by s^2 = 2 cost / (m - p)
        when no sigma was given.
    bounds : mapping of name to (low, high), optional
        Default :func:`artery_dae.fitting.parameters.default_bounds` (c in [5, 1000],
        gamma in [0.01, 100]).
    starts : list of mappings, or a mapping of name to values (their grid), optional
        Starting points (a parameter left out takes the case's value). Default: one
        start, the case's values with c moved to match the record's frequency (a
        relaxation case fitting c, :func:`matched_start`): the cost has many local
        minima in c, one per period slipped over the record.
    executor : concurrent.futures.Executor, optional
        Runs the starts (``executor.submit``; any executor, a dask client's too).
        Default: in this process for one start, a process pool for several.
    jacobian : {"sensitivities", "fd"}
        The forward sensitivities of one run (default; ``docs/sensitivities.md``), or
        central finite differences of whole runs (two per parameter), a cross-check.
    max_nfev : int
        Most least-squares evaluations per start.
    sensitivity_atol_factor : float
        IDA's ``sensitivity_atol_factor`` in the sensitivity Jacobian's runs (default
        :data:`~artery_dae.fitting.model.SENSITIVITY_ATOL_FACTOR`, docs/fitting.md).
    progress : callable, optional
        Called with a :class:`FitProgress` after each evaluation of the residuals of a
        start run in this process (one start, no ``executor``) and when each start
        finishes (for starts on an executor, only then: the workers cannot call back).
    evaluation : callable
        Makes the model: ``evaluation(spec, record, coordinates, jacobian,
        sensitivity_atol_factor=...)``; default :class:`ModelEvaluation` (the run from
        the case's start); :class:`~artery_dae.fitting.periodic.PeriodicEvaluation`
        (through a partial with its period) for a record of the periodic state.

    Returns
    -------
    FitResult

    Raises
    ------
    ValueError
        Bad data (see :class:`Record`), a record shorter than one natural period of the
        starting model (1 / St* of the case's values), unknown parameters or series,
        bad bounds, starts, noise or case fields, max_nfev < 1.
    """
    clock = time.perf_counter()
    max_nfev = check_int("max_nfev", max_nfev, 1)
    record = as_record(data)
    base = RunSpec(**FIT_DEFAULTS) if spec is None else spec
    if not isinstance(base, RunSpec):
        raise ValueError(f"spec = {spec!r:.60} is not a RunSpec; admissible: a RunSpec or "
                         "None")
    base = base.replace(**case) if case else base
    coords = Coordinates.of(params, base, bounds)
    check_duration(record, base)
    given = _check_noise(noise, record)
    model = evaluation(base, record, coords, jacobian,
                       sensitivity_atol_factor=sensitivity_atol_factor)
    start_values, notes = _starts(starts, coords, model, record)
    runs = model.runs  # the matched start's; then those of each step, counted as deltas
    z_starts = [coords.start_z(s) for s in start_values]
    lower, upper = coords.z_bounds()
    ranges = record.ranges()
    sigma = {k: given.get(k, ranges[k] or 1.0) for k in record.names}
    objective = _objective(model, record, sigma)
    first_sigma = dict(sigma)
    weights = "given noise" if len(given) == len(record.names) else "series ranges"
    outcomes = _run_starts(objective, z_starts, lower, upper, max_nfev, executor,
                           _reporter(progress, len(z_starts), weights))
    best = int(np.argmin([o["cost"] for o in outcomes]))
    runs += sum(o["runs"] for o in outcomes)  # in this process or in a worker
    final = outcomes[best]
    if not math.isfinite(final["cost"]):
        raise RuntimeError(f"every start failed; the best: {final['message']}")
    failed = sum(o.get("failed_runs", 0) for o in outcomes)
    before, failed_before = model.runs, model.failed_runs  # the rest runs in this process
    final, sigma = _reweight(final, sigma, given, model, record, max_nfev,
                             _reporter(progress, len(z_starts), "estimated noise",
                                       "reweight", best))
    failed += model.failed_runs - failed_before
    if failed:
        notes = notes + [f"{failed} trial runs failed (the step budget, {STEP_BUDGET} times "
                         "the first run's steps, or the solver) and were rejected"]
    out = _result(final, sigma, given, model, record, base, notes)
    runs += model.runs - before
    return FitResult(**out, nfev=int(outcomes[best]["nfev"]),
                     njev=int(outcomes[best]["njev"]), runs=int(runs),
                     wall_s=time.perf_counter() - clock,
                     starts=[_start_row(o, s, coords, _rescale(first_sigma, sigma, record))
                             for o, s in zip(outcomes, start_values, strict=True)],
                     best_start=best, jacobian=jacobian)


def _objective(model: ModelEvaluation, record: Record,
               sigma: Mapping[str, float]) -> Objective:
    data = np.concatenate([record.series[k] for k in record.names])
    return Objective(model, data, _per_point(sigma, record))


def _reporter(progress: FitProgressCallback | None, starts: int, weights: str,
              stage: str = "start", first: int = 0):
    """progress(i, evaluation, cost, done) of start i (0-based) -> ``progress`` of a
    FitProgress; None without a callback."""
    if progress is None:
        return None

    def report(i: int, evaluation: int, cost: float, done: bool = False) -> None:
        progress(FitProgress(stage, first + i + 1, starts, evaluation, cost, weights, done))

    return report


def _rescale(first: Mapping[str, float], final: Mapping[str, float],
             record: Record) -> np.ndarray:
    """Per value: first sigma / final sigma (weighted residuals of the first weights
    times it are those of the final weights)."""
    return _per_point(first, record) / _per_point(final, record)


def _reweight(final: dict[str, Any], sigma: dict[str, float], given: Mapping[str, float],
              model: ModelEvaluation, record: Record, max_nfev: int,
              report=None) -> tuple[dict[str, Any], dict[str, float]]:
    """The weights 1 / sigma with each sigma not given from its own residuals; with
    several series the estimate moves with the weights: once more from the estimate."""
    if len(given) == len(record.names):
        return final, sigma
    z = np.array(final["z"])
    sigma = _reweighted(sigma, given, model, z, record)
    if len(record.names) > 1:
        lower, upper = model.coordinates.z_bounds()
        final = solve_start(_objective(model, record, sigma), z, lower, upper, max_nfev,
                            progress=None if report is None else partial(report, 0))
        if report is not None:
            report(0, int(final["nfev"]), float(final["cost"]), True)
        sigma = _reweighted(sigma, given, model, np.array(final["z"]), record)
    return final, sigma


def _result(final: dict[str, Any], sigma: dict[str, float], given: Mapping[str, float],
            model: ModelEvaluation, record: Record, base: RunSpec,
            notes: list[str]) -> dict[str, Any]:
    """The estimate's fields of a FitResult: covariance, intervals, residuals, remarks."""
    coords = model.coordinates
    names, z = coords.names, np.array(final["z"])
    objective = _objective(model, record, sigma)
    r = objective.residuals(z)
    cost = 0.5 * float(r @ r)
    scaled = not given
    cov_z, s2 = covariance(objective.jacobian(z), cost, scaled)
    dtheta = coords.dtheta_dz(z)
    cov = cov_z * np.outer(dtheta, dtheta)
    std_z = np.sqrt(np.diag(cov_z))
    q = _quantile(record.size - len(names), scaled)
    low, high = coords.to_theta(z - q * std_z), coords.to_theta(z + q * std_z)
    estimates = coords.values(z)
    std = {p: float(v) for p, v in zip(names, np.sqrt(np.diag(cov)), strict=True)}
    fitted = dict(zip(record.names, np.split(model.values(z), len(record.names)),
                      strict=True))
    corr = correlation(cov)
    # The fitted case as run: to the record's last time (its outputs are the record's).
    spec_at = base.replace(**estimates, t_end=float(record.t[-1]), dt_out=None)
    lower, upper = coords.z_bounds()
    remarks = notes + identifiability_remarks(
        names, estimates, std, corr, record, spec_at,
        at_bound=_at_bound(z, lower, upper, names),
        chi2=2.0 * cost / max(record.size - len(names), 1), noise_given=bool(given))
    if not final["success"]:
        remarks.append(f"the least squares stopped before converging: {final['message']}")
    return dict(
        params=names, estimates=estimates, std=std,
        ci95={p: (float(lo), float(hi)) for p, lo, hi in zip(names, low, high, strict=True)},
        covariance=cov, correlation=corr, t=record.t, data=dict(record.series),
        fitted=fitted, residuals={k: record.series[k] - fitted[k] for k in record.names},
        noise={k: float(v) for k, v in sigma.items()},
        noise_estimated={k: k not in given for k in record.names}, s2=float(s2), cost=cost,
        success=bool(final["success"]), message=str(final["message"]),
        remarks=remarks, spec=spec_at.to_dict())


# ------------------------------------------------------------------ checks
def natural_period(spec: RunSpec) -> float:
    """1 / St* of the case (the linear estimate of its lowest natural frequency)."""
    return 1.0 / natural_frequency_estimate(spec.physics())


def check_duration(record: Record, spec: RunSpec) -> None:
    """Refuse a record shorter than one natural period of the starting model.

    Raises
    ------
    ValueError
        The record's duration t[-1] - t[0] is below :data:`MIN_PERIODS` times
        1 / St* of ``spec`` (the case's values of the fitted parameters).
    """
    period = natural_period(spec)
    if record.duration < MIN_PERIODS * period:
        raise ValueError(
            f"the record{_where(record)} lasts {record.duration:.4g} (t = {record.t[0]:g} "
            f"to {record.t[-1]:g}), less than one natural period {period:.4g} of the "
            f"starting model (c = {spec.c:g}, gamma = {spec.gamma:g}: St* = {1 / period:.4g}); "
            f"admissible: a record of at least {MIN_PERIODS * period:.4g}")


def _where(record: Record) -> str:
    return "" if record.source == "data" else f" in {record.source}"


def _check_noise(noise: Mapping[str, float] | None, record: Record) -> dict[str, float]:
    out = {}
    for name, value in dict(noise or {}).items():
        if name not in record.series:
            raise ValueError(f"noise for {name!r}, which the record does not hold; "
                             f"admissible: noise of {', '.join(record.names)}")
        v = float(value) if isinstance(value, (int, float)) and not isinstance(
            value, bool) else float("nan")
        if not (math.isfinite(v) and v > 0):
            raise ValueError(f"noise[{name!r}] = {value!r}; admissible: a standard "
                             "deviation > 0")
        out[name] = v
    return out


def _per_point(sigma: Mapping[str, float], record: Record) -> np.ndarray:
    return np.concatenate([np.full(record.t.size, sigma[k]) for k in record.names])


def _reweighted(sigma: dict[str, float], given: Mapping[str, float], model: ModelEvaluation,
                z: np.ndarray, record: Record) -> dict[str, float]:
    """sigma of each series not given, from its residuals: RMS with the degrees of freedom
    shared out by the series' share of the values."""
    data = np.concatenate([record.series[k] for k in record.names])
    r = (model.values(z) - data).reshape(len(record.names), -1)
    dof = record.t.size * (1.0 - len(model.coordinates.names) / record.size)
    out = dict(sigma)
    for k, rk in zip(record.names, r, strict=True):
        if k not in given:
            out[k] = float(np.sqrt(rk @ rk / dof)) or sigma[k]
    return out


def _quantile(dof: int, estimated: bool) -> float:
    if not estimated:
        return 1.959963984540054
    from scipy.stats import t as student

    return float(student.ppf(0.975, max(dof, 1)))


def _at_bound(z, lower, upper, names) -> list[str]:
    span = upper - lower
    near = (z - lower <= 1e-6 * span) | (upper - z <= 1e-6 * span)
    return [n for n, hit in zip(names, near, strict=True) if hit]


def _start_row(outcome: dict[str, Any], start: dict[str, float], coords: Coordinates,
               rescale: np.ndarray) -> dict[str, Any]:
    """A start's row of FitResult.starts: its cost at the final weights (the result's
    scale), and the cost its least squares minimised (``cost_first_weights``)."""
    r = outcome.get("residuals")
    cost = math.inf if r is None else 0.5 * float(np.sum((np.asarray(r) * rescale) ** 2))
    return {"start": start, "estimate": coords.values(outcome["z"]), "cost": cost,
            "cost_first_weights": outcome.get("cost"),
            **{k: outcome.get(k) for k in ("nfev", "success", "message", "wall_s",
                                            "runs", "failed_runs")}}


# ------------------------------------------------------------------ starts
def _starts(starts, coords: Coordinates, model: ModelEvaluation,
            record: Record) -> tuple[list[dict[str, float]], list[str]]:
    """The starts as parameter values (every fitted one), and notes on how they came."""
    if starts is None:
        try:
            return [matched_start(model, record)], []
        except (ValueError, SolverFailure) as exc:
            return [coords.start_values()], [f"the start is the case's values (no "
                                             f"frequency match: {exc})"]
    if isinstance(starts, Mapping):
        axes = {k: list(np.atleast_1d(v)) for k, v in starts.items()}
        grid = np.meshgrid(*axes.values(), indexing="ij")
        starts = [dict(zip(axes, map(float, point), strict=True))
                  for point in zip(*(g.ravel() for g in grid), strict=True)]
    starts = list(starts)
    if not starts:
        raise ValueError("starts = [] is empty; admissible: None or one or more starts")
    for s in starts:
        coords.start_z(s)  # checked: names, numbers, bounds
    return [{**coords.start_values(), **{k: float(v) for k, v in s.items()}}
            for s in starts], []


def matched_start(model: ModelEvaluation, record: Record) -> dict[str, float]:
    """The case's values with c moved so that the model's frequency is the record's.

    The dominant frequency of each series (:func:`dominant_frequency`, with the window
    e^(-alpha t) of the case's own decay rate alpha, so that the noise after the
    oscillation has died out does not hide it) in the record and in a run of the case
    at the record's times give their ratio q (the median over the series); c is moved
    by q^(1 / b), b = d log St* / d log c of the linear estimate
    (:func:`artery_dae.dispersion.natural_frequency_estimate`), twice. Only for a
    relaxation case that fits c; otherwise the case's values.

    Raises
    ------
    ValueError
        No frequency could be read off the record.
    """
    coords, spec = model.coordinates, model.spec
    values = coords.start_values()
    if "c" not in coords.names or spec.scenario != "relaxation":
        return values
    i = coords.names.index("c")
    low, high = coords.lower[i], coords.upper[i]
    alpha = decay_rate(spec.replace(**values))
    band = (0.5 * natural_frequency_estimate(spec.replace(c=low, allow_inadmissible_c=True)
                                             .physics()),
            2.0 * natural_frequency_estimate(spec.replace(c=high, allow_inadmissible_c=True)
                                             .physics()))
    f_data = [dominant_frequency(record.t, y, alpha, band) for y in record.series.values()]
    for _ in range(2):
        sol = model.solve(values)
        ratios = [fd / dominant_frequency(record.t, ym, alpha, band) for fd, ym in
                  zip(f_data, np.split(model.series(sol), len(record.names)), strict=True)]
        q = float(np.median(ratios))
        b = _frequency_slope(spec.replace(**values))
        values["c"] = float(np.clip(values["c"] * q ** (1.0 / b), low, high))
        if abs(q - 1.0) < 1e-3:
            break
    return values


def decay_rate(spec: RunSpec) -> float:
    """The decay rate of the lowest wave mode of the linearised continuum (k = pi / L)."""
    s = continuum_dispersion(spec.physics(), math.pi / spec.L)[0]
    return float(-np.real(s[np.argmax(np.abs(s.imag))]))


def _frequency_slope(spec: RunSpec) -> float:
    """d log St* / d log c of the linear estimate (about 1/2)."""
    h = 0.05
    up = natural_frequency_estimate(spec.replace(c=spec.c * math.exp(h),
                                                 allow_inadmissible_c=True).physics())
    down = natural_frequency_estimate(spec.replace(c=spec.c * math.exp(-h),
                                                   allow_inadmissible_c=True).physics())
    slope = math.log(up / down) / (2.0 * h)
    return slope if math.isfinite(slope) and slope > 0.05 else 0.5


def dominant_frequency(t: np.ndarray, y: np.ndarray, alpha: float = 0.0,
                       band: tuple[float, float] = (0.0, math.inf)) -> float:
    """The frequency of the largest spectral peak of y(t) within ``band``.

    y is resampled to uniform times, weighted by the window e^(-alpha (t - t[0])) (its
    weighted mean taken off), zero-padded to 16 times its length; the peak is refined by
    a parabola through the log magnitudes. A band reaching below two cycles over the
    record starts there.

    Raises
    ------
    ValueError
        No peak (a constant series), or no frequency of the band resolved.
    """
    n = t.size
    tu = np.linspace(t[0], t[-1], n)
    yu = np.interp(tu, t, y)
    if not np.ptp(yu) > 0:
        raise ValueError("a constant series has no frequency")
    w = np.exp(-max(alpha, 0.0) * (tu - tu[0]))
    yw = (yu - np.average(yu, weights=w)) * w
    mag = np.abs(np.fft.rfft(yw, 16 * n))
    f = np.fft.rfftfreq(16 * n, tu[1] - tu[0])
    inside = np.flatnonzero((f >= max(band[0], 2.0 / (t[-1] - t[0]))) & (f <= band[1]))
    if inside.size == 0:
        raise ValueError(f"the record resolves no frequency in {band[0]:.3g} .. "
                         f"{band[1]:.3g}")
    k = int(inside[np.argmax(mag[inside])])
    if 1 <= k < mag.size - 1:
        a, b, c = np.log(mag[k - 1:k + 2] + 1e-300)
        if a - 2 * b + c != 0:
            return float(f[k] + 0.5 * (a - c) / (a - 2 * b + c) * (f[1] - f[0]))
    return float(f[k])


# ------------------------------------------------------------------ executors
def _run_starts(objective: Objective, z_starts, lower, upper, max_nfev,
                executor: Executor | None, report=None) -> list[dict[str, Any]]:
    if executor is None and len(z_starts) == 1:
        outcome = solve_start(objective, z_starts[0], lower, upper, max_nfev,
                              progress=None if report is None else partial(report, 0))
        if report is not None:
            report(0, int(outcome["nfev"]), float(outcome["cost"]), True)
        return [outcome]
    own = executor is None
    if own:
        executor = ProcessPoolExecutor(max_workers=min(len(z_starts), os.cpu_count() or 1),
                                       initializer=_init_worker)
    try:
        futures = {executor.submit(solve_start, objective, z0, lower, upper, max_nfev): i
                   for i, z0 in enumerate(z_starts)}
        outcomes: list[dict[str, Any]] = [{} for _ in z_starts]
        for future in as_completed(futures):  # reported as they finish
            i = futures[future]
            try:
                outcomes[i] = future.result()
            except Exception as exc:  # a worker that died, a pickling error
                z0 = list(z_starts[i])
                outcomes[i] = {"z0": z0, "z": z0, "cost": math.inf, "nfev": 0, "njev": 0,
                               "success": False, "status": -1,
                               "message": f"{type(exc).__name__}: {exc}", "wall_s": 0.0,
                               "runs": 0}
            if report is not None:
                report(i, int(outcomes[i]["nfev"]), float(outcomes[i]["cost"]), True)
        return outcomes
    finally:
        if own:
            executor.shutdown(wait=True, cancel_futures=True)


def _init_worker() -> None:
    """Ctrl-C reaches the parent only; OpenMP threads sleep while they wait."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    passive_openmp()


# --------------------------------------------------------- identifiability
def identifiability_remarks(
    names: Sequence[str], estimates: Mapping[str, float], std: Mapping[str, float],
    corr: np.ndarray, record: Record, spec: RunSpec, *, at_bound: Sequence[str] = (),
    chi2: float = 1.0, noise_given: bool = False,
) -> list[str]:
    """What the record cannot identify, in words (empty when all is well).

    - two estimates with |correlation| > :data:`CORRELATION_MAX`: the record fixes a
      combination of them rather than each;
    - an estimate whose relative standard deviation exceeds :data:`RELATIVE_STD_MAX`
      (or infinite: the record does not see it at all);
    - a record holding fewer than 3 natural periods of the fitted model (1 / St*), or
      for gamma, whose oscillation decays by less than 10 % over the record (gamma is
      seen through the decay of the oscillation);
    - an estimate at a bound (the bound, not the data, sets it; its interval does not
      hold);
    - known noise and residuals far from it (reduced chi-square outside [0.5, 2]).
    """
    out = []
    for i, a in enumerate(names):
        for j in range(i + 1, len(names)):
            r = corr[i, j]
            if np.isfinite(r) and abs(r) > CORRELATION_MAX:
                out.append(f"{a} and {names[j]} are strongly correlated (correlation "
                           f"{r:+.3f}): the record fixes a combination of them rather than "
                           "each")
    for a in names:
        value, s = estimates[a], std[a]
        rel = s / abs(value) if value else math.inf
        if not math.isfinite(s):
            out.append(f"{a} is not identifiable from this record (the Jacobian does not "
                       "see it)")
        elif rel > RELATIVE_STD_MAX:
            out.append(f"{a} is poorly determined: relative standard deviation "
                       f"{100 * rel:.3g} %")
    try:
        period = natural_period(spec)
    except ValueError:
        period = math.nan
    periods = record.duration / period if period > 0 else math.nan
    if periods < 3:
        out.append(f"the record holds {periods:.2g} natural periods of the fitted model "
                   f"(1 / St* = {period:.3g}): c and gamma are seen through less than "
                   "three oscillations")
    if "gamma" in names:
        decay = decay_rate(spec)
        drop = 1.0 - math.exp(-decay * record.duration)
        if drop < 0.1:
            out.append(f"the oscillation decays by only {100 * drop:.2g} % over the record "
                       f"(decay rate {decay:.3g}): gamma, seen through the decay, is hardly "
                       "seen")
    for a in at_bound:
        out.append(f"{a} = {estimates[a]:.6g} is at its bound: the bound, not the data, "
                   "sets it, and its interval does not hold")
    if noise_given and not 0.5 <= chi2 <= 2.0:
        out.append(f"the residuals are {math.sqrt(chi2):.3g} times the given noise (reduced "
                   f"chi-square {chi2:.3g}): the noise level or the model does not fit")
    return out
