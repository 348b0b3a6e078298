"""Convergence of one run under refinement: in space (grids) or in time (rtols, dts).

:func:`convergence` runs the refinements of one :class:`~artery_dae.spec.RunSpec`
and reads some quantities (:mod:`artery_dae.studies.quantities`) off each run:

- in space, ``grids`` (n = 50, 100, 200, ...) at a fixed, tight time accuracy:
  IDA at ``time_rtol`` (default 1e-9, atol = rtol / 100), so that the time
  error stays far below the space error (the spec's trapezoid keeps its dt);
- in time, IDA at ``rtols`` or the trapezoidal rule at ``dts``, on the spec's
  grid.

Per quantity it gives the values, the successive differences d_k = |q_(k+1) - q_k|
(max over the common points for a series or profile), the observed orders
(:func:`observed_orders`), the Richardson extrapolation of the two finest
levels (:func:`richardson`) and the error estimate of the finest, its distance
to the extrapolation.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from concurrent.futures import Executor
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..orders import observed_orders
from ..run import build_run
from ..solution import SolverFailure
from ..spec import RunSpec
from .quantities import (
    SCALAR,
    Reading,
    atol_of,
    check_quantities,
    difference,
    measure,
    on_common_points,
)

#: The refinements: name -> (what it refines, the step h of a level as a function of it).
REFINEMENTS = ("grid", "rtol", "dt")
#: IDA's relative tolerance of a grid study (atol = rtol / 100): far below the space error.
TIME_RTOL = 1e-9


def richardson(coarse: Any, fine: Any, ratio: float, order: float) -> Any:
    """Richardson extrapolation fine + (fine - coarse) / (ratio^order - 1).

    Parameters
    ----------
    coarse, fine : float or array
        Values at steps h and h / ratio (arrays on the same points).
    ratio : float
        h_coarse / h_fine, > 1.
    order : float
        The order p of the leading error term, > 0.

    Raises
    ------
    ValueError
        ratio <= 1 or order <= 0 (or not finite).
    """
    if not (math.isfinite(ratio) and ratio > 1):
        raise ValueError(f"ratio = {ratio!r} is out of range; admissible: finite numbers > 1")
    if not (math.isfinite(order) and order > 0):
        raise ValueError(f"order = {order!r} is out of range; admissible: finite numbers > 0")
    fine = np.asarray(fine, dtype=float)
    out = fine + (fine - np.asarray(coarse, dtype=float)) / (ratio ** order - 1.0)
    return float(out) if out.ndim == 0 else out


@dataclass
class QuantityConvergence:
    """The convergence of one quantity.

    Attributes
    ----------
    name, kind : str
    values : list of float or None
        The scalar's value at each level (None for a series or profile).
    differences : list of float
        d_k = max |q_(k+1) - q_k| on common points, one fewer than the levels.
    orders : list of float
        Observed orders (:func:`observed_orders`), two fewer than the levels.
    order_used : float or None
        The order of the Richardson extrapolation: the expected order if given,
        else the last finite observed order (None: no extrapolation).
    extrapolated : float, array or None
        The Richardson extrapolation of the two finest levels (an array on the
        second-finest level's points for a series or profile).
    error_estimate : float or None
        max |q_finest - extrapolated|: the estimated error of the finest level.
    """

    name: str
    kind: str
    values: list[float] | None
    differences: list[float]
    orders: list[float]
    order_used: float | None
    extrapolated: Any
    error_estimate: float | None

    def to_dict(self, series: bool = False) -> dict[str, Any]:
        """JSON-able; a series' extrapolation only with ``series=True`` (as a list)."""
        extra = self.extrapolated
        if isinstance(extra, np.ndarray):
            extra = extra.tolist() if series else None
        return {"name": self.name, "kind": self.kind, "values": self.values,
                "differences": self.differences, "orders": _nan_to_none(self.orders),
                "order_used": self.order_used, "extrapolated": extra,
                "error_estimate": self.error_estimate}


@dataclass
class ConvergenceResult:
    """What :func:`convergence` measured.

    Attributes
    ----------
    spec : RunSpec
        The base run, as given (a grid study runs it at other tolerances: see
        ``level_specs``).
    refine : {"grid", "rtol", "dt"}
    levels : list
        The grids n, the rtols or the dts, coarsest first.
    h : list of float
        The step of each level: L / n, rtol or dt.
    method : str
        The method of the runs, with its fixed accuracy for a grid study.
    runs : list of dict
        Per level: ``label``, ``cpu_s``, ``steps``.
    quantities : dict of str to QuantityConvergence
    level_specs : list of RunSpec
        The runs as made, one per level (default: ``spec`` at each level).
    """

    spec: RunSpec
    refine: str
    levels: list
    h: list[float]
    method: str
    runs: list[dict[str, Any]]
    quantities: dict[str, QuantityConvergence] = field(default_factory=dict)
    level_specs: list[RunSpec] = field(default_factory=list)

    def _run_fields(self) -> dict[str, list]:
        """Each RunSpec field's values over the levels' runs."""
        specs = self.level_specs or [self.spec]
        dicts = [s.to_dict() for s in specs]
        return {k: [d[k] for d in dicts] for k in dicts[0]}

    def runs_spec(self) -> dict[str, Any]:
        """The fields of the runs as made: a field the levels share as its value (the
        tolerances a grid study ran at, not the base spec's), one that varies with the
        level as the list of its values, coarsest first."""
        return {k: v[0] if all(x == v[0] for x in v) else v
                for k, v in self._run_fields().items()}

    def label(self) -> str:
        """The runs' :meth:`~artery_dae.spec.RunSpec.label` with each refined field as
        its range: ``c=50,gamma=2,n=50..400,relaxation,rtol=1e-09,atol=1e-11``."""
        specs = self.level_specs or [self.spec]
        varying = {k: v for k, v in self._run_fields().items()
                   if any(x != v[0] for x in v)}
        parts = []
        for part in specs[0].label().split(","):
            name = part.partition("=")[0]
            if name not in varying:
                parts.append(part)
            elif name == "n":  # in place: n is always in a label
                parts.append(f"n={varying['n'][0]}..{varying['n'][-1]}")
        parts += [f"{k}={_shown(v[0])}..{_shown(v[-1])}" for k, v in varying.items()
                  if k != "n"]
        return ",".join(parts)

    def to_dict(self, series: bool = False) -> dict[str, Any]:
        """JSON-able: ``spec`` (the runs' fields as made, :meth:`runs_spec`), the levels,
        the runs and each quantity."""
        return {"spec": self.runs_spec(), "refine": self.refine, "levels": self.levels,
                "h": self.h, "method": self.method, "runs": self.runs,
                "quantities": {k: q.to_dict(series) for k, q in self.quantities.items()}}

    def rows(self) -> list[dict[str, Any]]:
        """The table: one row per quantity and level (difference and order to the
        previous levels; the extrapolation and error estimate on the finest row)."""
        out = []
        for q in self.quantities.values():
            for k, level in enumerate(self.levels):
                finest = k == len(self.levels) - 1
                extra = q.extrapolated if finest and not isinstance(q.extrapolated,
                                                                    np.ndarray) else None
                out.append({
                    "quantity": q.name, "refine": self.refine, "level": level,
                    "h": self.h[k], "value": None if q.values is None else q.values[k],
                    "difference": q.differences[k - 1] if k >= 1 else None,
                    "order": _nan_to_none(q.orders[k - 2:k - 1])[0] if k >= 2 else None,
                    "extrapolated": extra,
                    "error_estimate": q.error_estimate if finest else None,
                    "cpu_s": self.runs[k]["cpu_s"], "steps": self.runs[k]["steps"],
                })
        return out


ROW_FIELDS = ("quantity", "refine", "level", "h", "value", "difference", "order",
              "extrapolated", "error_estimate", "cpu_s", "steps")


def _shown(value: Any) -> str:
    return f"{value:g}" if isinstance(value, float) else str(value)


def _nan_to_none(values: Sequence[float]) -> list[float | None]:
    return [None if not math.isfinite(v) else float(v) for v in values]


def measure_run(spec: RunSpec, names: Sequence[str]) -> dict[str, Any]:
    """Run ``spec`` and read the quantities: ``readings`` (name -> Reading), ``label``,
    ``cpu_s``, ``steps``. Module-level, so that a process pool can run it."""
    sol = build_run(spec).solve()
    return {"label": spec.label(), "readings": {n: measure(sol, n) for n in names},
            "cpu_s": float(sol.stats.get("cpu_s", float("nan"))),
            "steps": int(sol.stats.get("steps", 0))}


def _levels(grids, rtols, dts) -> tuple[str, list]:
    given = {k: v for k, v in (("grid", grids), ("rtol", rtols), ("dt", dts)) if v is not None}
    if len(given) != 1:
        raise ValueError(f"refinements = {sorted(given) or 'none'} given; admissible: "
                         "exactly one of grids, rtols, dts")
    (refine, levels), = given.items()
    levels = list(levels)
    name = {"grid": "grids", "rtol": "rtols", "dt": "dts"}[refine]
    if len(levels) < 2:
        raise ValueError(f"{name} = {levels} has fewer than 2 levels; admissible: 2 or more "
                         "(3 or more for an observed order)")
    if refine == "grid":
        if not all(isinstance(n, int) and not isinstance(n, bool) for n in levels) or \
                any(b <= a for a, b in zip(levels, levels[1:], strict=False)):
            raise ValueError(f"grids = {levels} is not refining; admissible: strictly "
                             "increasing integers n")
    elif any(not (isinstance(v, int | float) and math.isfinite(v) and v > 0)
             for v in levels) or any(b >= a for a, b in zip(levels, levels[1:], strict=False)):
        raise ValueError(f"{name} = {levels} is not refining; admissible: positive, strictly "
                         "decreasing numbers")
    return refine, levels


def _level_specs(spec: RunSpec, refine: str, levels: list, time_rtol: float
                 ) -> tuple[list[RunSpec], str]:
    defaults = RunSpec()
    if refine == "grid":
        if spec.method == "ida":
            rtol = min(spec.rtol, time_rtol)
            base = spec.replace(rtol=rtol, atol=min(spec.atol, atol_of(rtol)))
            method = f"ida, rtol = {base.rtol:g}, atol = {base.atol:g}"
        else:
            base, method = spec, f"trapezoid, dt = {spec.dt:g}"
        return [base.replace(n=n) for n in levels], method
    if refine == "rtol":
        base = spec.replace(method="ida", dt=defaults.dt)
        return [base.replace(rtol=r, atol=atol_of(r)) for r in levels], "ida, atol = rtol / 100"
    base = spec.replace(method="trapezoid", rtol=defaults.rtol, atol=defaults.atol,
                        max_order=defaults.max_order)
    return [base.replace(dt=dt) for dt in levels], "trapezoid"


def convergence(
    spec: RunSpec,
    quantities: Sequence[str] | str = ("R_mid",),
    *,
    grids: Sequence[int] | None = None,
    rtols: Sequence[float] | None = None,
    dts: Sequence[float] | None = None,
    executor: Executor | None = None,
    time_rtol: float = TIME_RTOL,
    expected_order: float | None = None,
) -> ConvergenceResult:
    """Run the refinements of ``spec`` and measure the convergence of ``quantities``.

    Parameters
    ----------
    spec : RunSpec
        The base run (its other fields are kept).
    quantities : str or sequence of str
        Names of :data:`artery_dae.studies.quantities.QUANTITIES`.
    grids, rtols, dts : sequence, exactly one given
        ``grids``: n, strictly increasing, at IDA rtol ``min(spec.rtol, time_rtol)``
        (with the spec's trapezoid: at its dt). ``rtols``: IDA tolerances
        (atol = rtol / 100), strictly decreasing. ``dts``: trapezoid steps,
        strictly decreasing.
    executor : concurrent.futures.Executor, optional
        Runs the levels (``executor.submit(measure_run, ...)``); default: one after
        the other in this process.
    time_rtol : float
        The time accuracy of a grid study (default 1e-9).
    expected_order : float, optional
        The order of the Richardson extrapolation; default 2 for grids and dts
        (the schemes' order), the last observed order for rtols.

    Returns
    -------
    ConvergenceResult

    Raises
    ------
    ValueError
        Bad quantities, refinements or spec fields (checked before any run).
    RuntimeError
        A run failed (the level named; the SolverFailure chained).
    """
    names = check_quantities(quantities)
    if not isinstance(spec, RunSpec):
        raise ValueError(f"spec = {spec!r:.60} is not a RunSpec; admissible: a RunSpec")
    if not (isinstance(time_rtol, int | float) and 0 < time_rtol < 1):
        raise ValueError(f"time_rtol = {time_rtol!r} is out of range; admissible: (0, 1)")
    refine, levels = _levels(grids, rtols, dts)
    specs, method = _level_specs(spec, refine, levels, time_rtol)
    for s in specs:
        build_run(s)  # every bad field before any run
    if executor is None:
        results = [_checked(lambda s=s: measure_run(s, names), s, refine) for s in specs]
    else:
        futures = [executor.submit(measure_run, s, names) for s in specs]
        results = [_checked(f.result, s, refine) for f, s in zip(futures, specs, strict=True)]
    h = [spec.L / n for n in levels] if refine == "grid" else [float(v) for v in levels]
    if expected_order is None and refine != "rtol":
        expected_order = 2.0
    out = ConvergenceResult(spec, refine, levels, h, method,
                            [{k: r[k] for k in ("label", "cpu_s", "steps")} for r in results],
                            level_specs=specs)
    for name in names:
        readings = [r["readings"][name] for r in results]
        out.quantities[name] = _quantity(name, readings, h, expected_order)
    return out


def _checked(call, spec: RunSpec, refine: str) -> dict[str, Any]:
    try:
        return call()
    except (SolverFailure, RuntimeError) as exc:
        level = {"grid": f"n = {spec.n}", "rtol": f"rtol = {spec.rtol:g}",
                 "dt": f"dt = {spec.dt:g}"}[refine]
        raise RuntimeError(f"the convergence run at {level} failed: {exc}") from exc


def _quantity(name: str, readings: list[Reading], h: list[float],
              expected_order: float | None) -> QuantityConvergence:
    diffs = [difference(a, b) for a, b in zip(readings, readings[1:], strict=False)]
    orders = observed_orders(diffs, h).tolist()
    order = expected_order
    if order is None:
        finite = [p for p in orders if math.isfinite(p) and p > 0]
        order = finite[-1] if finite else None
    extrapolated = error = None
    if order is not None:
        coarse, fine = on_common_points(readings[-2], readings[-1])
        extrapolated = richardson(coarse, fine, h[-2] / h[-1], order)
        error = float(np.max(np.abs(np.asarray(fine) - extrapolated)))
        if readings[0].kind == SCALAR:
            extrapolated = float(np.asarray(extrapolated).ravel()[0])
    values = [float(r.value) for r in readings] if readings[0].kind == SCALAR else None
    return QuantityConvergence(name, readings[0].kind, values, diffs, orders,
                               None if order is None else float(order), extrapolated, error)
