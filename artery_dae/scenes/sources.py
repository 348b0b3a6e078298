"""A scene's inflow Q(t) in model units, and the table the flow inflow reads.

The prescribed inflow (``inflow = "flow"``, :mod:`artery_dae.ends_flow`) reads a CSV table
``t,Q`` (:class:`~artery_dae.flow_table.FlowTable`: cubic Hermite between the rows with
three-point slopes, periodic or held after its end). A scene's inflow is one of

- ``"fourier"``: the benchmark's series (:class:`~artery_dae.scenes.inflow.FourierInflow`),
  sampled here at :data:`SAMPLES_PER_PERIOD` equally spaced times of a period;
- ``"gaussian"``: Q = Q_peak exp(-((t - t_peak) / width)^2) (the benchmark's single pulse),
  sampled over [0, t_peak + :data:`GAUSSIAN_SPAN` width] and then held, its rows below
  :data:`GAUSSIAN_FLOOR` of the peak set to 0 (the start is then the rest state: the
  benchmark's pulse has Q(0) = e^-25 of its peak, a steady flow below the resolution of
  the steady-flow solve, whose secant step divided by zero before it met such a flow with
  an absolute tolerance);
- ``"table"``: the scene's own table, its rows used as they are.

The interpolation error of a sampled formula is measured by :func:`table_error` (the
tests and ``docs/scenes.md``): third order in the spacing; at 4096 samples a period the
CCA series is reproduced to 3.5e-9 of its peak and the UTA's to 6.0e-8 (1024 samples:
2.3e-7 and 3.8e-6).
"""

from __future__ import annotations

import os
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from artery_dae.flow_table import FlowTable

#: Samples of one period of a Fourier inflow.
SAMPLES_PER_PERIOD = 4096
#: A Gaussian pulse is tabulated to t_peak + this many widths, then held.
GAUSSIAN_SPAN = 8.0
#: Samples of a Gaussian pulse's table.
GAUSSIAN_SAMPLES = 2048
#: A Gaussian pulse's rows below this fraction of its peak are 0 (the module docstring).
GAUSSIAN_FLOOR = 1e-9


@dataclass(frozen=True)
class ModelInflow:
    """A prescribed inflow in model units (flow R^2 u, time R0 / U0).

    Attributes
    ----------
    kind : {"fourier", "gaussian", "table"}
    t, Q : numpy.ndarray
        The rows of the table the run reads (strictly increasing t).
    period : float or None
        The period of a periodic inflow (the table repeats); None: held after its end.
    formula : callable or None
        Q(t) of a formula (vectorised), for :func:`table_error`; None for a table.
    source : str
        Where it comes from (a built-in series, a file), for the records.
    """

    kind: str
    t: np.ndarray
    Q: np.ndarray
    period: float | None
    formula: Callable[[np.ndarray], np.ndarray] | None = None
    source: str = ""

    def flow_table(self) -> FlowTable:
        """The :class:`FlowTable` of the rows (what the run's inflow evaluates)."""
        return FlowTable(self.t, self.Q, self.period, self.source)

    def write(self, path: str | os.PathLike) -> Path:
        """Write the rows as the CSV table ``t,Q`` the flow inflow reads (``q_in_file``),
        to 17 significant digits (the floats exactly)."""
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        np.savetxt(path, np.column_stack([self.t, self.Q]), delimiter=",", header="t,Q",
                   comments="", fmt="%.17g")
        return path

    @property
    def mean(self) -> float:
        """The mean flow over a period (a periodic inflow) or over the table's span, from
        the formula where there is one (its exact mean for the Fourier series)."""
        if self.formula is not None and hasattr(self.formula, "mean"):
            return float(self.formula.mean)
        span = self.period if self.period is not None else float(self.t[-1] - self.t[0])
        tt = np.linspace(self.t[0], self.t[0] + span, 20001)
        table = self.flow_table()
        return float(np.trapezoid([table(x) for x in tt], tt) / span)


def sample(formula: Callable[[np.ndarray], np.ndarray], t_first: float, t_last: float,
           samples: int) -> tuple[np.ndarray, np.ndarray]:
    """``samples + 1`` equally spaced rows (t, Q) of a formula on [t_first, t_last]."""
    t = np.linspace(t_first, t_last, samples + 1)
    return t, np.asarray(formula(t), dtype=float)


def fourier_inflow(series, source: str, samples: int = SAMPLES_PER_PERIOD) -> ModelInflow:
    """A Fourier series (in model units) as a periodic table of ``samples`` rows a period
    (its last row, t = T, equals its first to round-off)."""
    t, Q = sample(series, 0.0, series.T, samples)
    Q[-1] = Q[0]  # the period's end repeats its start: the FlowTable asks it exactly
    return ModelInflow("fourier", t, Q, float(series.T), series, source)


def gaussian_inflow(peak: float, t_peak: float, width: float,
                    samples: int = GAUSSIAN_SAMPLES) -> ModelInflow:
    """Q = peak exp(-((t - t_peak) / width)^2) (model units), tabulated from 0 to
    t_peak + :data:`GAUSSIAN_SPAN` widths and held after, rows below
    :data:`GAUSSIAN_FLOOR` of the peak set to 0."""

    def formula(t):
        return peak * np.exp(-(((np.asarray(t, dtype=float) - t_peak) / width) ** 2))

    t, Q = sample(formula, 0.0, t_peak + GAUSSIAN_SPAN * width, samples)
    Q[np.abs(Q) < GAUSSIAN_FLOOR * abs(peak)] = 0.0
    return ModelInflow("gaussian", t, Q, None, formula,
                       f"gaussian(peak={peak:.6g}, t_peak={t_peak:.6g}, width={width:.6g})")


def table_error(inflow: ModelInflow, points: int = 200_001) -> float:
    """The largest |table(t) - formula(t)| over one period (or the table's span) at
    ``points`` equally spaced times, relative to the largest |formula|: the error of the
    FlowTable that the run reads against the formula it samples."""
    if inflow.formula is None:
        raise ValueError(f"inflow = {inflow.kind!r} has no formula to compare with; "
                         "admissible: a 'fourier' or 'gaussian' inflow")
    span = inflow.period if inflow.period is not None else float(inflow.t[-1] - inflow.t[0])
    t = np.linspace(inflow.t[0], inflow.t[0] + span, points)
    exact = np.asarray(inflow.formula(t), dtype=float)
    table = inflow.flow_table()
    got = np.array([table(x) for x in t])
    return float(np.max(np.abs(got - exact)) / np.max(np.abs(exact)))
