"""The model at a record's times, and its Jacobian with respect to the fitted parameters.

:class:`ModelEvaluation` is what the least-squares fit calls: for values of the
fitted parameters it runs the case (a :class:`~artery_dae.spec.RunSpec` with those
values) with the record's times as output times (``t_eval``: IDA's own interpolant
between its steps, which the output times do not change) and gives the model's
series stacked in the record's order, and their derivatives with respect to the
fit's coordinates z (:mod:`artery_dae.fitting.parameters`: z = log theta for c and
gamma) in one of two ways (``jacobian``):

- ``"sensitivities"`` (the default): the forward sensitivities of one run,
  ``run.solve(sensitivities=names)`` and ``sol.sensitivity(name, field)``
  (d field / d theta at the output times), multiplied by d theta / dz;
- ``"fd"``: central finite differences of whole runs, z -+ h, two runs per
  parameter (:func:`fd_step`; one-sided at a bound), a cross-check.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, replace

import numpy as np

from ..run import Run
from ..solution import Solution, SolverFailure
from ..spec import RunSpec
from .parameters import Coordinates
from .record import Record, series_location

#: The Jacobian methods.
JACOBIANS = ("fd", "sensitivities")
#: The step budget of a trial run, in steps of the first run (unless the case sets
#: max_steps): a trust-region step can land where the runs are very long (gamma -> 0.01
#: at c = 240 took 523 000 steps, 84 s, against 2 800 at the start); a run cut there is
#: a rejected trial point (NaN residuals: least_squares shrinks its trust region).
STEP_BUDGET = 30
#: Central-difference step in z of a fixed-step method (the trapezoid), whose runs
#: are smooth in the parameters.
FD_STEP = 1e-3
#: IDA's sensitivity_atol_factor in the runs of the sensitivity Jacobian: their
#: sensitivities good to about 1e-3 of their size instead of 1e-4, at 1.2 times a plain
#: run's steps instead of 2.5 to 3.2; the fit table's estimates moved by at most 0.05
#: of their standard deviations, its slowest fits took 2.5 times less (docs/fitting.md).
SENSITIVITY_ATOL_FACTOR = 100.0


def fd_step(rtol: float) -> float:
    """The central-difference step in z for runs at IDA tolerance ``rtol``.

    The quotient's error is the truncation, ~h^2, plus the runs' own error over h: an
    adaptive run's error, ~rtol, changes from one parameter value to the next. Measured
    at c = 50, gamma = 2, n = 100 against h = 3e-2 (docs/fitting.md): the c column is
    smooth (its truncation at h = 1e-2 is 0.4 %), the gamma column is the noisy one: at
    rtol = 1e-6 it moves by 1.4 % at h = 1e-2, 5 % at 3e-3, 15 % at 1e-3; at rtol = 1e-7
    by 0.2 %, 0.6 %, 4 %. h = rtol^(1/3) (1e-2 at rtol 1e-6, 4.6e-3 at 1e-7) keeps both
    within about 1 to 2 %, within [1e-4, 3e-2].
    """
    return float(np.clip(float(rtol) ** (1.0 / 3.0), 1e-4, 3e-2))


@dataclass
class ModelEvaluation:
    """The model's series at a record's times for given parameter values (picklable).

    Parameters
    ----------
    spec : RunSpec
        The case; its t_end and dt_out are replaced by the record's times.
    record : Record
    coordinates : Coordinates
        The fitted parameters and their coordinates z.
    jacobian : {"fd", "sensitivities"}
    step : float, optional
        Central-difference step in z (default :func:`fd_step` of the spec's rtol).
    sensitivity_atol_factor : float
        IDA's ``sensitivity_atol_factor`` in the runs with sensitivities (default
        :data:`SENSITIVITY_ATOL_FACTOR`): the Jacobian's accuracy against its cost; the
        model's values keep the case's tolerances.

    Attributes
    ----------
    runs : int
        The runs made so far (in this process).
    failed_runs : int
        Trial runs that failed (SolverFailure: the step budget, a solver error); their
        values are NaN.
    budget : int or None
        The step budget of the runs: :data:`STEP_BUDGET` times the steps of the first
        run, unless the case sets max_steps.

    The last values and Jacobian are kept: least squares asks for the Jacobian at the
    point whose values it has just computed, and the covariance at the estimate.
    """

    spec: RunSpec
    record: Record
    coordinates: Coordinates
    jacobian: str = "sensitivities"
    step: float | None = None
    sensitivity_atol_factor: float = SENSITIVITY_ATOL_FACTOR
    runs: int = 0
    failed_runs: int = 0
    budget: int | None = None
    _cache: dict = field(default_factory=dict, repr=False)
    _fd_cache: dict = field(default_factory=dict, repr=False)

    def __post_init__(self) -> None:
        if self.jacobian not in JACOBIANS:
            raise ValueError(f"jacobian = {self.jacobian!r} is not known; admissible: "
                             f"{', '.join(map(repr, JACOBIANS))}")
        if self.step is None:
            self.step = fd_step(self.spec.rtol) if self.spec.method == "ida" else FD_STEP
        self.run_of(self.coordinates.start_values())  # a bad case is refused now

    # ------------------------------------------------------------------ runs
    def run_of(self, values: dict[str, float]) -> Run:
        """The run of the case with ``values`` at the record's times."""
        spec = self.spec.replace(**values, t_end=float(self.record.t[-1]), dt_out=None)
        if self.budget is not None and spec.max_steps is None:
            spec = spec.replace(max_steps=self.budget)
        options = spec.options()
        if spec.method == "ida":  # the factor acts in the runs with sensitivities only
            options = replace(options, sensitivity_atol_factor=self.sensitivity_atol_factor)
        return Run(spec.physics(), spec.grid(), spec.scenario_parameters(), spec.method,
                   options, float(self.record.t[-1]), t_eval=self.record.t)

    def solve(self, values: dict[str, float], sensitivities: Sequence[str] = ()) -> Solution:
        """Run the case with ``values`` (and forward sensitivities, if asked for)."""
        run = self.run_of(values)
        self.runs += 1
        sol = run.solve(sensitivities=tuple(sensitivities)) if sensitivities else run.solve()
        if self.budget is None:
            self.budget = STEP_BUDGET * max(int(sol.stats.get("steps", 0)), 1000)
        return sol

    def series(self, sol: Solution) -> np.ndarray:
        """The model's series, stacked in the record's order, shape (record.size,)."""
        return np.concatenate([_at(sol, name, field_of(sol, name)) for name in
                               self.record.names])

    # ------------------------------------------------------------- the model
    def __call__(self, z: np.ndarray) -> tuple[np.ndarray, np.ndarray | None]:
        """Model series at z and, for ``jacobian="sensitivities"``, its Jacobian."""
        key = tuple(np.asarray(z, dtype=float).tolist())
        if key not in self._cache:
            self._cache.clear()
            values = self.coordinates.values(z)
            try:
                self._cache[key] = self._evaluate(z, values)
            except SolverFailure:
                # A rejected trial point: least_squares shrinks its trust region.
                self.failed_runs += 1
                nan = np.full(self.record.size, np.nan)
                self._cache[key] = (nan, np.full((nan.size, z.size), np.nan))
        return self._cache[key]

    def _evaluate(self, z, values) -> tuple[np.ndarray, np.ndarray | None]:
        if self.jacobian == "sensitivities":
            sol = self.solve(values, self.coordinates.names)
            dtheta = self.coordinates.dtheta_dz(z)
            cols = [np.concatenate([_at(sol, name, sol.sensitivity(p, _field_key(name)))
                                    for name in self.record.names]) * dtheta[i]
                    for i, p in enumerate(self.coordinates.names)]
            return self.series(sol), np.column_stack(cols)
        return self.series(self.solve(values)), None

    def values(self, z: np.ndarray) -> np.ndarray:
        return self(z)[0]

    def jacobian_at(self, z: np.ndarray) -> np.ndarray:
        """d series / dz, shape (record.size, number of parameters)."""
        y, jac = self(z)
        if jac is not None:
            return jac
        z = np.asarray(z, dtype=float)
        key = tuple(z.tolist())
        if key in self._fd_cache:
            return self._fd_cache[key]
        # Central differences; one-sided (first order) where z -+ h leaves the bounds,
        # which may be the admissible range (c in [5, 1000]).
        self._fd_cache.clear()
        self._fd_cache[key] = difference_columns(
            z, y, self.step, self.coordinates.z_bounds(),
            lambda zz: self.series(self.solve(self.coordinates.values(zz))), central=True)
        return self._fd_cache[key]


def difference_columns(z: np.ndarray, y: np.ndarray, step: float,
                       bounds: tuple[np.ndarray, np.ndarray],
                       evaluate: Callable[[np.ndarray], np.ndarray],
                       central: bool) -> np.ndarray:
    """d y / dz by finite differences of ``evaluate`` (z -> series; y = evaluate(z)), one
    column per coordinate: central where ``central`` and z -+ step stay within ``bounds``
    (lower, upper), else forward, else backward (inward at an upper bound); a coordinate
    whose range is narrower than the step in both directions gets NaN with ``central``.
    """
    lower, upper = bounds
    cols = []
    for i in range(z.size):
        dz = np.zeros_like(z)
        dz[i] = step
        up, down = z[i] + step <= upper[i], z[i] - step >= lower[i]
        if central and up and down:
            cols.append((evaluate(z + dz) - evaluate(z - dz)) / (2.0 * step))
        elif up:
            cols.append((evaluate(z + dz) - y) / step)
        elif down or not central:
            cols.append((y - evaluate(z - dz)) / step)
        else:
            cols.append(np.full(y.shape, np.nan))
    return np.column_stack(cols)


def _field_key(name: str) -> str:
    """The sensitivity interface's key of a series: R_mid, p_mid, or the field R, p."""
    field_name, x = series_location(name)
    return name if x is None else field_name


def field_of(sol: Solution, name: str) -> np.ndarray:
    """The model output behind a series: R_mid, p_mid, or the whole field R or p."""
    field_name, x = series_location(name)
    if x is None:
        return sol.R_mid if field_name == "R" else sol.p_mid
    return sol[field_name]


def _at(sol: Solution, name: str, values: np.ndarray) -> np.ndarray:
    """A series from its output ``values``: as is for mid-tube (n_t,), or linearly
    interpolated between the nodes at the series' position from a field (n_t, n + 1)."""
    _, x = series_location(name)
    if x is None:
        return np.asarray(values, dtype=float)
    nodes = sol.x
    if not nodes[0] - 1e-12 <= x <= nodes[-1] + 1e-12:
        raise ValueError(f"series {name!r}: x = {x:g} is outside the tube; admissible: "
                         f"0 <= x <= L = {nodes[-1]:g}")
    j = int(np.clip(np.searchsorted(nodes, x) - 1, 0, nodes.size - 2))
    w = (x - nodes[j]) / (nodes[j + 1] - nodes[j])
    return (1.0 - w) * values[:, j] + w * values[:, j + 1]
