"""The paper's time integrator: the fixed-step trapezoidal rule with a globalised Newton method.

Each step solves F(t_(k+1), y_(k+1), y'_(k+1)) = 0 with

    y'_(k+1) = 2 (y_(k+1) - y_k) / dt - y'_k            (trapezoidal rule)

for the differential components; the algebraic ones (p, and S when gamma = 0)
have no derivative in F and are simply solved for.  The Newton matrix is the
model's iteration matrix dF/dy + cj dF/dy' with cj = 2/dt, factorised by a
banded LU (LAPACK dgbtrf) and reused across iterations and steps while
Newton converges fast.  Globalisation: a backtracking line search with
Deuflhard's natural monotonicity test (the weighted norm of the simplified
correction J^-1 F must decrease; NLEQ-ERR), which, unlike the 2-norm of F,
does not depend on how the equations are scaled.  When it fails with an old
factorisation, the matrix is refreshed at the current iterate; if the
iteration with reused matrices fails, the step is solved again by damped
full Newton.  Convergence is tested on the Newton correction in a weighted
RMS norm like IDA's.

The rule is A-stable but not L-stable: it does not damp stiff modes (its
amplification factor tends to -1), which matters on the paper's layout.
"""

from __future__ import annotations

import math
import warnings

import numpy as np

from ..dispersion import natural_frequency_estimate
from ..newton import BandedLU, SingularMatrixError
from ..problem import Problem
from ..solution import Solution
from ..solver_options import TrapezoidOptions
from .base import ProgressCallback, WallClock
from .driver import drive
from .sensitivity import SensitivityFailure, TrapezoidSensitivities
from .stepper import Counters, StepFailure, Stepper

#: Newton corrections are accepted once the estimated remaining error is below
#: this fraction of the WRMS unit (IDA uses 0.33 of its error-test norm).
NEWTON_TOL = 0.1
#: Contraction rate above which the factorisation is refreshed at the iterate.
SLOW_RATE = 0.3
#: Fewest steps per period of the fastest physical oscillation before a warning: at 10
#: the rule's phase error is (2 pi / 10)^2 / 12 = 3 % of a period per period.
MIN_STEPS_PER_PERIOD = 10


class StepWarning(UserWarning):
    """The trapezoid's step is too long for the oscillations the run carries."""


def check_step_against_period(problem: Problem, dt: float) -> str | None:
    """A warning text when dt exceeds 1/10 of the shortest physical period, else None.

    The periods that can be estimated without a solve: the natural
    oscillation 1 / St* (:func:`artery_dae.dispersion.natural_frequency_estimate`,
    within 0.5 % for c = 5..1000) and, in a forced run, the forcing period
    1 / St. A longer step runs (the rule is A-stable) but cannot represent
    the oscillation: at dt = 0.25 against 1 / St* = 0.163 it is aliased.
    """
    periods = {"natural": 1.0 / natural_frequency_estimate(problem.physics)}
    if problem.scenario.kind == "forced":
        periods["forcing"] = 1.0 / problem.scenario.St
    name, period = min(periods.items(), key=lambda item: item[1])
    if not math.isfinite(period) or dt * MIN_STEPS_PER_PERIOD <= period:
        return None
    what = "1/St* (linear estimate)" if name == "natural" else "1/St of the forcing"
    return (f"dt = {dt:.4g} is longer than 1/{MIN_STEPS_PER_PERIOD} of the shortest physical "
            f"period, {what} = {period:.4g}: the trapezoidal rule cannot represent that "
            f"oscillation; dt <= {period / MIN_STEPS_PER_PERIOD:.3g} resolves it")


class _StepFailure(Exception):
    pass


class _Newton:
    """Newton iterations of one trapezoidal step, with a reusable banded LU."""

    def __init__(self, model, options: TrapezoidOptions, cj: float, counters: Counters) -> None:
        self.model = model
        self.options = options
        self.cj = cj
        self.diff = model.differential
        self.lu: BandedLU | None = None
        #: The last contraction rate measured with a reused matrix (None: not yet).
        self.last_rate: float | None = None
        # nonlinear_conv_failures: steps whose Newton iteration with a reused
        # matrix failed and that were solved again by damped full Newton.
        self.count = counters

    def _residual(self, t, z, y_k, yp_k):
        yp = np.where(self.diff, self.cj * (z - y_k) - yp_k, 0.0)
        self.count.residual_evals += 1
        return self.model.residual(t, z, yp), yp

    def _factorise(self, t, z, yp) -> None:
        m = self.model
        self.count.jacobian_evals += 1
        try:
            self.lu = BandedLU(m.to_banded(m.iteration_matrix(t, z, yp, self.cj)),
                               m.lband, m.uband)
        except SingularMatrixError as exc:
            raise _StepFailure(f"singular Newton matrix: {exc}") from None

    def _refresh(self, t, z, yp, G):
        """Factorise at the iterate z; the Newton correction there and its norm."""
        self._factorise(t, z, yp)
        delta = self.lu.solve(-G)
        return delta, self._wrms(delta, z)

    def _wrms(self, delta, z) -> float:
        w = self.options.rtol * np.abs(z) + self.options.atol
        return math.sqrt(float(np.mean((delta / w) ** 2)))

    def step(self, t, y_k, yp_k, z):
        """Solve F = 0 for y_(k+1) from the predictor z; returns (y, y').

        First with the factorisation kept from earlier iterations and steps,
        refreshed at the current iterate when the contraction rate exceeds
        SLOW_RATE or the damping fails; if that does not converge, again from
        the predictor with a matrix refreshed at every iterate (damped full
        Newton). Only a failure of the latter ends the run.
        """
        try:
            return self._solve(t, y_k, yp_k, z, full=False)
        except _StepFailure:
            self.count.nonlinear_conv_failures += 1
            self.lu = None
            return self._solve(t, y_k, yp_k, z, full=True)

    def _solve(self, t, y_k, yp_k, z, full):
        G, yp = self._residual(t, z, y_k, yp_k)
        if not np.all(np.isfinite(G)):
            raise _StepFailure("non-finite residual at the predictor")
        at_z = self.lu is None
        if at_z:
            self._factorise(t, z, yp)
        delta = self.lu.solve(-G)
        norm = self._wrms(delta, z)
        rate = None
        iters = 0  # corrections applied; a refresh of the matrix is not one
        while True:
            if not math.isfinite(norm):
                raise _StepFailure("non-finite Newton correction")
            if (rate is None and norm <= NEWTON_TOL) or (
                rate is not None and rate < 1.0 and rate / (1.0 - rate) * norm <= NEWTON_TOL
            ):
                self.count.nonlinear_iters += 1
                z = z + delta
                G, yp = self._residual(t, z, y_k, yp_k)
                if not np.all(np.isfinite(G)):
                    raise _StepFailure("non-finite residual")
                return z, yp
            if iters >= self.options.max_newton_iters:
                raise _StepFailure(
                    f"no convergence in {self.options.max_newton_iters} Newton iterations"
                )
            if not at_z and (full or (rate is not None and rate > SLOW_RATE)):
                delta, norm = self._refresh(t, z, yp, G)
                at_z, rate = True, None
                continue
            # Damping by Deuflhard's natural monotonicity test: the simplified
            # correction J^-1 F(z + lam delta) must shrink in the weighted norm.
            # Unlike |F|, this is invariant to the scaling of the equations
            # (the radial equilibrium rows are O(p_ref), the others not).
            lam = 1.0
            while lam >= 2.0**-10:
                z_try = z + lam * delta
                G_try, yp_try = self._residual(t, z_try, y_k, yp_k)
                if np.all(np.isfinite(G_try)):
                    delta_try = self.lu.solve(-G_try)
                    norm_try = self._wrms(delta_try, z_try)
                    if norm_try <= (1.0 - 0.25 * lam) * norm:
                        break
                lam *= 0.5
                self.count.backtracks += 1
            else:
                if at_z:
                    raise _StepFailure("damped Newton cannot reduce the correction")
                delta, norm = self._refresh(t, z, yp, G)
                at_z, rate = True, None
                continue
            rate = norm_try / norm if lam == 1.0 else None
            if rate is not None:
                self.last_rate = rate  # the sensitivities' estimate of their contraction
            z, G, yp, delta, norm = z_try, G_try, yp_try, delta_try, norm_try
            at_z = False
            iters += 1
            self.count.nonlinear_iters += 1


def _hermite(t, t0, t1, y0, y1, yp0, yp1, diff):
    """Cubic Hermite interpolation (differential components), linear for the algebraic."""
    h = t1 - t0
    s = (t - t0) / h
    h00 = (1 + 2 * s) * (1 - s) ** 2
    h10 = s * (1 - s) ** 2
    h01 = s * s * (3 - 2 * s)
    h11 = s * s * (s - 1)
    cubic = h00 * y0 + h10 * h * yp0 + h01 * y1 + h11 * h * yp1
    return np.where(diff, cubic, (1 - s) * y0 + s * y1)


def _hermite_rate(t, t0, t1, y0, y1, yp0, yp1, diff):
    """d/dt of :func:`_hermite`: the cubic's derivative, the linear part's slope."""
    h = t1 - t0
    s = (t - t0) / h
    d00 = 6.0 * s * (s - 1.0) / h
    d10 = (1.0 - s) * (1.0 - 3.0 * s)
    d01 = -d00
    d11 = s * (3.0 * s - 2.0)
    cubic = d00 * y0 + d10 * yp0 + d01 * y1 + d11 * yp1
    return np.where(diff, cubic, (y1 - y0) / h)


def step_count(span: float, options: TrapezoidOptions) -> int:
    """The number of equal steps of ``options.dt`` or less that cover ``span``.

    Raises
    ------
    ValueError
        dt larger than the span, or more steps than ``options.max_steps``.
    """
    if options.dt > span * (1.0 + 1e-12):
        raise ValueError(
            f"dt = {options.dt!r} is out of range; admissible: (0, t_end - t0] = (0, {span:g}]"
        )
    n_steps = max(1, math.ceil(span / options.dt * (1.0 - 1e-12)))
    if n_steps > options.max_steps:
        raise ValueError(
            f"dt = {options.dt!r} needs {n_steps} steps; admissible: at most "
            f"max_steps = {options.max_steps}"
        )
    return n_steps



class TrapezoidStepper(Stepper):
    """The trapezoidal rule on one problem: equal steps landing on t_end, Hermite outputs.

    Warns
    -----
    StepWarning
        A step longer than 1/10 of the shortest physical period
        (:func:`check_step_against_period`).

    Raises
    ------
    ValueError
        dt larger than t_end - t0, or more steps than ``max_steps``
        (:func:`step_count`: refused before starting).
    """

    method = "trapezoid"
    options_type = TrapezoidOptions

    def __init__(self, problem: Problem, t_end: float, options: TrapezoidOptions) -> None:
        super().__init__(problem, t_end, options)
        self.n_steps = step_count(self.t_end - self.t0, options)
        self.dt = (self.t_end - self.t0) / self.n_steps
        coarse = check_step_against_period(problem, self.dt)
        if coarse is not None:
            # 4: the caller of solve_trapezoid (here < drive < solve_trapezoid < caller).
            warnings.warn(coarse, StepWarning, stacklevel=4)
        self.counters = Counters(error_test_failures=None)
        self.newton = _Newton(problem.model, options, 2.0 / self.dt, self.counters)
        self.y, self.yp = problem.y0.copy(), problem.yp0.copy()
        self._previous = None  # (t, y, y') at the start of the last step

    def record(self) -> dict:
        return {**super().record(), "dt_used": self.dt}

    def enable_sensitivities(self, system) -> None:
        """The sensitivities by a linear solve after each step, with the step's
        factorisation (:class:`~artery_dae.solvers.sensitivity.TrapezoidSensitivities`)."""
        self.sens = system
        self._sens = TrapezoidSensitivities(system, self.newton, self.options, tol=NEWTON_TOL,
                                            slow_rate=SLOW_RATE)

    def _advance_impl(self, t_out: float):
        tol = 1e-12 * self.dt
        while t_out > self.t + tol:
            self._begin_step()
            self._step_impl()
        # y' is that of the interpolant: the rule's own y' for the differential components
        # at a step, the slope of the step for the algebraic ones (whose y' the rule does
        # not have).
        t, y, yp = self._previous
        diff = self.problem.model.differential
        if self.sens is not None:
            sens = self._sens
            if abs(t_out - self.t) <= tol:
                self.sens_out = sens.S
            else:
                self.sens_out = _hermite(t_out, t, self.t, sens.previous[0], sens.S,
                                         sens.previous[1], sens.SP, diff)
        if abs(t_out - self.t) <= tol:
            return self.y, np.where(diff, self.yp, (self.y - y) / (self.t - t))
        args = (t_out, t, self.t, y, self.y, yp, self.yp, diff)
        return _hermite(*args), _hermite_rate(*args)

    def _step_impl(self) -> None:
        j = self.steps + 1
        t_new = self.t0 + j * self.dt if j < self.n_steps else self.t_end
        # Predictor: linear extrapolation of the last two step values, i.e.
        # y_k + dt (y'_(k-1) + y'_k) / 2. Not y_k + dt y'_k: the rule's y'
        # keeps the undamped ringing of stiff modes and predicts badly.
        y, yp = self.y, self.yp
        predictor = y + self.dt * yp if self._previous is None else 2.0 * y - self._previous[1]
        try:
            y_new, yp_new = self.newton.step(t_new, y, yp, predictor)
            if not (np.isfinite(y_new).all() and np.isfinite(yp_new).all()):
                raise _StepFailure("non-finite y or y'")
            if self.sens is not None:
                self._sens.step(t_new, self.dt, y_new, yp_new)
        except (_StepFailure, SensitivityFailure) as exc:
            raise StepFailure(f"trapezoidal step to t = {t_new:.6g} failed: {exc}") from None
        self._previous = (self.t, y, yp)
        self.y, self.yp = y_new, yp_new
        self._accept(t_new)


def solve_trapezoid(
    problem: Problem,
    t_end: float,
    options: TrapezoidOptions | None = None,
    *,
    t_eval=None,
    dt_out: float | None = None,
    progress: ProgressCallback | None = None,
    clock: WallClock | None = None,
    sensitivities=(),
) -> Solution:
    """Integrate with the fixed-step trapezoidal rule from the consistent start.

    Parameters
    ----------
    problem : Problem
    t_end : float
        Final time.
    options : TrapezoidOptions
    t_eval, dt_out, progress, clock :
        As for :func:`artery_dae.solvers.ida.solve_ida`. Outputs between two
        step points are interpolated (cubic Hermite with the rule's own
        derivatives; linear for the algebraic components).
    sensitivities : tuple of str
        As for :func:`artery_dae.solvers.ida.solve_ida`: after each step, a linear
        solve with the step's factorisation
        (:class:`~artery_dae.solvers.sensitivity.TrapezoidSensitivities`).

    Returns
    -------
    Solution
        ``stats`` as listed in :mod:`artery_dae.solvers.driver`
        (jacobian_evals counts factorisations, nonlinear_conv_failures the
        steps rescued by damped full Newton, error_test_failures is None);
        ``options["dt_used"]`` is the step taken.

    Warns
    -----
    StepWarning
        A step longer than 1/10 of the shortest physical period
        (:func:`check_step_against_period`).

    Raises
    ------
    ValueError
        dt larger than t_end - t0, more steps than ``max_steps`` (refused
        before starting: the step count is known), bad output times, or
        arguments of the wrong kind.
    SolverFailure
        A step whose Newton iteration cannot converge, non-finite values in
        the residual, y or y', or the wall-clock limit; carries the partial
        solution up to the last good output time.
    RunInterrupted
        A KeyboardInterrupt during the integration (itself a
        KeyboardInterrupt, not an Exception), with the partial solution.
    """
    return drive(TrapezoidStepper, problem, t_end, options, t_eval=t_eval, dt_out=dt_out,
                 progress=progress, clock=clock, sensitivities=sensitivities)
