"""The model of a record of the periodic state: cardiac cycles run to it at each evaluation.

A measured record is one or a few cardiac cycles of the periodic state (a midpoint pressure
waveform), not the start of a run. :class:`PeriodicEvaluation` is the model that
:func:`~artery_dae.fitting.estimate.fit` calls for such a record: for values of the fitted
parameters it runs the case cycle after cycle to its periodic state
(:func:`artery_dae.scenes.cycles.run_cycles`, the charged start, until the cycle-to-cycle
change of the midpoint pressure falls below ``tolerance``, :data:`PERIODIC_FIT_TOLERANCE`
by default) and compares the **last cycle** with the record at the record's times taken
modulo the period: the record's t = 0 is the start of a cycle (the inflow's phase 0), and a
record longer than one period is compared cycle by cycle with the same periodic cycle. The
cycles' outputs are at exactly those phases (``run_cycles(phases=...)``: IDA's interpolant,
no resampling).

The Jacobian is by forward finite differences of periodic runs (``jacobian="fd"``; the
forward sensitivities are not carried over the cycles' restarts): each perturbed run,
z + h e_i with h = :func:`~artery_dae.fitting.model.fd_step` of the rtol, starts from the
periodic state at z (its ``final_state``), which is O(h) from its own, and runs until
periodic at the same tolerance (:data:`FD_CYCLES` None; or a fixed count). The cycles
shrink the start's error by the periodic state's contraction per cycle (about 0.1 in the
carotid: changes 0.39, 0.041, 0.0042, 4.3e-4 over its first cycles, 0.6 in the thoracic
aorta), so until periodic adapts to the scene; from the periodic state at z it takes 5 to
6 cycles in the carotid against 8 from the charged start. Measured on the carotid at
n = 16, rtol 1e-8 against the forward sensitivities of one 8-cycle run (docs/fitting.md):
the columns are good to 1.1e-3 (forward; the truncation, O(h), h = 2.2e-3), 6e-5 to 3e-4
central at twice the runs.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..problem import InitialStateError
from ..run import build_run
from ..scenes.cycles import CycleRun, run_cycles
from .model import ModelEvaluation, _at, difference_columns, fd_step, field_of
from .record import series_location

#: The periodic state of a fit: cycle-to-cycle change of the midpoint pressure below
#: 1e-6 of the pulse pressure (4e-5 mmHg in the carotid). Tighter than a scene's run
#: (1e-3): the finite differences take differences of periodic states at parameters
#: 1e-3 apart, and a state converged to 1e-3 would be all error there. It needs an IDA
#: tolerance below it: at n = 16 the change stops falling at 5e-5 with rtol 1e-6 and at
#: 4e-7 with rtol 1e-8 (:data:`PERIODIC_FIT_DEFAULTS`).
PERIODIC_FIT_TOLERANCE = 1e-6
#: The most cycles of an evaluation (a non-periodic end is reported, not refused).
PERIODIC_MAX_CYCLES = 30
#: The cycles of a finite-difference run from the periodic state at z: None, until
#: periodic (at the carotid's contraction 4 fixed cycles give the same 1e-3).
FD_CYCLES = None
#: "forward": (y(z + h e_i) - y(z)) / h, one run per parameter; "central": two.
FD_SCHEME = "forward"
#: A fit's grid and IDA tolerances for a periodic scene (a field given wins). The
#: carotid converges at second order with a midpoint error of 2e-3 mmHg at n = 16
#: (docs/scenes.md), far below a measurement's noise; at n = 16 rtol 1e-8 costs what 1e-6
#: does at IDA order 5 (25 400 against 25 800 steps over 7 cycles) and lets the cycles
#: converge to 4e-7. Order 5, not the elastic scenes' 2: on this coarse grid at rtol 1e-8
#: it takes half the steps (30 568 against 69 581 to the periodic state, 8 cycles; 5.5
#: against 11.3 s of CPU), where at n = 200 and rtol 1e-6 order 2 takes a thirtieth.
PERIODIC_FIT_DEFAULTS = {"n": 16, "rtol": 1e-8, "atol": 1e-10, "max_order": 5}
#: Most periods a record may span: a record is one or a few cycles; more (e.g. times in
#: ms under a header in s) is refused.
MAX_RECORD_PERIODS = 50
#: Least share of a period a record must span.
MIN_RECORD_SHARE = 0.1
#: The step budget of a cycle, in steps a cycle of the first run (as
#: :data:`~artery_dae.fitting.model.STEP_BUDGET` for a run).
STEP_BUDGET_CYCLE = 30


def record_phases(t: np.ndarray, period: float,
                  where: str = "") -> tuple[np.ndarray, np.ndarray]:
    """A record's times t modulo the period: the cycle's output phases and each time's
    index (``where``: the record's source, for the messages).

    Returns
    -------
    phases : array
        Increasing, from 0 to ``period`` (both included), holding every t mod period.
    index : array of int, shape (t.size,)
        phases[index[k]] = t[k] mod period (a time within 1e-9 of a period of the next
        cycle's start is phase 0).

    Raises
    ------
    ValueError
        Negative times, a record spanning more than :data:`MAX_RECORD_PERIODS` periods
        or less than :data:`MIN_RECORD_SHARE` of one (naming the values and the range).
    """
    t = np.asarray(t, dtype=float)
    if t[0] < 0:
        raise ValueError(f"the record{where} starts at t = {t[0]:g} (model units); "
                         "admissible: t >= 0, t = 0 the start of a cycle")
    if t[-1] > MAX_RECORD_PERIODS * period:
        raise ValueError(f"the record{where} ends at t = {t[-1]:.6g}, {t[-1] / period:.4g} "
                         f"periods of {period:.6g} (model units); admissible: 0 <= t <= "
                         f"{MAX_RECORD_PERIODS * period:.6g} ({MAX_RECORD_PERIODS} periods: "
                         "is the time column in its header's unit?)")
    if t[-1] - t[0] < MIN_RECORD_SHARE * period:
        raise ValueError(f"the record{where} spans t = {t[0]:.6g} to {t[-1]:.6g}, "
                         f"{(t[-1] - t[0]) / period:.3g} of a period of {period:.6g} (model "
                         f"units); admissible: a span of at least {MIN_RECORD_SHARE:g} "
                         "period (is the time column in its header's unit?)")
    phase = np.mod(t, period)
    phase[np.isclose(phase, period, rtol=0.0, atol=1e-9 * period)] = 0.0
    # Phases equal to 1e-12 of a period are one output (IDA's outputs must increase).
    key = np.round(phase / period, 12)
    unique, index = np.unique(key, return_inverse=True)
    phases = unique * period
    if phases[0] != 0.0:
        phases, index = np.concatenate([[0.0], phases]), index + 1
    return np.concatenate([phases, [period]]), index


@dataclass
class PeriodicEvaluation(ModelEvaluation):
    """The last cycle of the periodic state at a record's times modulo the period.

    Parameters
    ----------
    spec, record, coordinates, jacobian, step
        As :class:`~artery_dae.fitting.model.ModelEvaluation`; ``jacobian`` must be
        "fd" (default step :func:`fd_step` of the spec's rtol).
    period : float
        The inflow's period (model units).
    tolerance : float
        The periodic state's cycle-to-cycle change (:data:`PERIODIC_FIT_TOLERANCE`).
    max_cycles : int
    mean_flow : float or None
        The inflow's mean over a period: the charged start
        (:func:`artery_dae.scenes.cycles.charged_start`); None: the run's steady start.
    fd_cycles : int or None
        Cycles of each finite-difference run from the periodic state at z
        (:data:`FD_CYCLES`; None: until periodic).
    scheme : {"forward", "central"}

    Attributes
    ----------
    runs : int
        Periodic runs made (the finite differences' included).
    cycles : int
        Cycles integrated over all runs.
    log : dict
        Of the last evaluation of the values: ``cycles``, ``last_change``, ``periodic``.
    """

    jacobian: str = "fd"
    period: float = 0.0
    tolerance: float = PERIODIC_FIT_TOLERANCE
    max_cycles: int = PERIODIC_MAX_CYCLES
    mean_flow: float | None = None
    fd_cycles: int | None = FD_CYCLES
    scheme: str = FD_SCHEME
    cycles: int = 0
    not_periodic: int = 0
    log: dict = field(default_factory=dict)
    _state: dict = field(default_factory=dict, repr=False)

    def __post_init__(self) -> None:
        if self.jacobian != "fd":
            raise ValueError(f"jacobian = {self.jacobian!r} with a record of the periodic "
                             "state; admissible: 'fd' (finite differences of periodic "
                             "runs; sensitivities are not carried over the cycles)")
        if self.scheme not in ("forward", "central"):
            raise ValueError(f"scheme = {self.scheme!r}; admissible: 'forward', 'central'")
        if not self.period > 0:
            raise ValueError(f"period = {self.period!r}; admissible: > 0")
        for name in self.record.names:
            if series_location(name)[1] is not None:
                raise ValueError(f"series {name!r} with a record of the periodic state; "
                                 "admissible: R_mid, p_mid")
        where = "" if self.record.source == "data" else f" in {self.record.source}"
        self._phases, self._index = record_phases(self.record.t, self.period, where)
        if self.step is None:
            self.step = fd_step(self.spec.rtol)
        # A bad case is refused now (what build_run refuses).
        build_run(self.spec.replace(**self.coordinates.start_values(), t_end=self.period,
                                    dt_out=None))

    # ------------------------------------------------------------------ runs
    def cycles_of(self, values: dict[str, float], initial: np.ndarray | None = None,
                  count: int | None = None) -> CycleRun:
        """The cycles of the case with ``values``: from the charged start until periodic,
        or ``count`` cycles from the state ``initial``."""
        spec = self.spec.replace(**values)
        if self.budget is not None and spec.max_steps is None:
            spec = spec.replace(max_steps=self.budget)
        run = run_cycles(spec, self.period, count=count, tolerance=self.tolerance,
                         max_cycles=self.max_cycles, phases=self._phases,
                         mean_flow=self.mean_flow if initial is None else None,
                         initial=initial)
        self.runs += 1
        self.cycles += run.cycles
        if self.budget is None:  # per cycle, from the first run's cycles
            steps = int(run.solution.stats.get("steps", 0)) / max(run.cycles, 1)
            self.budget = int(STEP_BUDGET_CYCLE * max(steps, 1000))
        return run

    def series_of(self, run: CycleRun) -> np.ndarray:
        """The model's series at the record's times, stacked in the record's order."""
        m = self._phases.size
        sol = run.solution
        return np.concatenate([_at(sol, name, field_of(sol, name))[-m:][self._index]
                               for name in self.record.names])

    # ------------------------------------------------------------- the model
    def _evaluate(self, z, values) -> tuple[np.ndarray, None]:
        try:
            run = self.cycles_of(values)
        except InitialStateError:
            # No steady start at this trial point (the charged start's steady flow): a
            # rejected point, as a failed run (NaN: least_squares shrinks its region).
            self.failed_runs += 1
            self.log = {"cycles": 0, "last_change": float("nan"), "periodic": False}
            return np.full(self.record.size, np.nan), None
        if not run.periodic:
            self.not_periodic += 1
        self.log = {"cycles": run.cycles, "last_change": run.last_change,
                    "periodic": run.periodic}
        self._state = {tuple(np.asarray(z, dtype=float).tolist()): run.final_state}
        return self.series_of(run), None

    def jacobian_at(self, z: np.ndarray) -> np.ndarray:
        """d series / dz by finite differences of periodic runs (module docstring)."""
        z = np.asarray(z, dtype=float)
        key = tuple(z.tolist())
        y, _ = self(z)
        if key in self._fd_cache:
            return self._fd_cache[key]
        start = self._state.get(key)
        if start is None or not np.all(np.isfinite(y)):
            self._fd_cache.clear()
            self._fd_cache[key] = np.full((y.size, z.size), np.nan)
            return self._fd_cache[key]
        self._fd_cache.clear()
        self._fd_cache[key] = difference_columns(
            z, y, self.step, self.coordinates.z_bounds(),
            lambda zz: self._perturbed(zz, start), central=self.scheme == "central")
        return self._fd_cache[key]

    def _perturbed(self, z: np.ndarray, start: np.ndarray) -> np.ndarray:
        # A failure here ends the start (as model.py's differences): a Jacobian with
        # NaN columns would mislead the least squares.
        run = self.cycles_of(self.coordinates.values(z), initial=start, count=self.fd_cycles)
        return self.series_of(run)
