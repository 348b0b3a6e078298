"""Forward sensitivities s_i = dy/dtheta_i of a run: their DAE, their start, their residual.

Differentiating F(t, y, y'; theta) = 0 along the solution gives, for each
parameter theta_i, the linear sensitivity DAE

    F_y s_i + F_y' s_i' + F_theta_i = 0,                                   (S)

with the state's Jacobians, integrated with the state by both solvers
(``docs/sensitivities.md``): IDA on the augmented system [y, s_1, ..., s_p]
(:mod:`artery_dae.solvers.ida`), the trapezoid by a linear iteration after each
step (:class:`TrapezoidSensitivities`).

The residual of (S) (:meth:`SensitivitySystem.residual`) is the complex step
Im F(t, y + i h s_i, y' + i h s_i'; theta_i + i h) / h, h = 1e-30, on a complex twin
of the model: exact to round-off (no cancellation), all parameters in one batched
evaluation where the layout allows it (:meth:`SensitivitySystem.residuals`), whose
real part is the state's residual F(t, y, y') (IDA's augmented residual uses it).

The initial sensitivities are exact: the steady state solves G(y; theta) = 0,
so ds/dtheta = -G_y^{-1} G_theta; the consistent start keeps the differential
components and solves for the algebraic ones and the differential rates, so
its sensitivity solves the same linear system as its Newton step with the
right-hand side -(F_theta + F_y s_differential) (the implicit-function theorem).

Parameters (:data:`SENSITIVITY_PARAMETERS`): the wall's c, c1, c3, gamma
(gamma > 0 only), and the scenario's dp (the initial pressure drop, which enters
only the steady initial state: F_dp = 0 during the run), eps and St (forced
runs only).
"""

from __future__ import annotations

import cmath
import copy
import math
from typing import TYPE_CHECKING, Any

import numpy as np

from ..ends import EndCondition, EndPressures, Ends
from ..layouts import make_model
from ..model_parameters import (
    WALL_PARAMETERS,
    end_pressure_derivatives,
    forced_side,
    parameter_derivative,
)
from ..newton import BandedLU

if TYPE_CHECKING:
    from ..params import PhysicalParameters
    from ..problem import Problem
    from ..scenarios import Scenario

#: The parameters whose sensitivities a run can compute.
SENSITIVITY_PARAMETERS = ("c", "c1", "c3", "gamma", "dp", "eps", "St")
#: Smallest contraction rate the trapezoid's sensitivity iteration assumes from the state's.
MIN_RATE_ESTIMATE = 1e-3
#: The complex step h of the sensitivity residual (any h far below sqrt(eps) works).
COMPLEX_STEP = 1e-30
#: The trapezoid's linear iteration of (S) stops at this relative tolerance or its rtol,
#: whichever is larger: the forward difference of the residual is good to about 1e-8.
TRAPEZOID_SENS_RTOL = 1e-6


def check_sensitivities(
    sensitivities: Any, physics: PhysicalParameters, scenario: Scenario
) -> tuple[str, ...]:
    """The validated tuple of parameter names (empty for None or ()).

    Raises
    ------
    ValueError
        Not a sequence of names, an unknown or repeated name, gamma at gamma = 0 (the
        equations of S are then algebraic, and gamma > 0 makes them differential: no
        derivative across that change), eps or St in a relaxation run (3.6), which
        has no forcing.
    """
    if sensitivities is None:
        return ()
    admissible = f"a tuple of names from {', '.join(SENSITIVITY_PARAMETERS)}"
    if isinstance(sensitivities, str):
        raise ValueError(f"sensitivities = {sensitivities!r} is a string; admissible: "
                         f"{admissible}, e.g. ({sensitivities!r},)")
    try:
        names = tuple(sensitivities)
    except TypeError:
        raise ValueError(f"sensitivities = {sensitivities!r:.80} is not a sequence; "
                         f"admissible: {admissible}") from None
    for name in names:
        if not isinstance(name, str) or name not in SENSITIVITY_PARAMETERS:
            raise ValueError(f"sensitivities: {name!r:.80} is not a parameter; admissible: "
                             f"{admissible}")
    if len(set(names)) != len(names):
        raise ValueError(f"sensitivities = {names!r} repeats a name; admissible: "
                         f"{admissible}, each once")
    if "gamma" in names and physics.gamma == 0.0:
        raise ValueError("sensitivities: 'gamma' at gamma = 0 is refused: the elastic wall's "
                         "equations of S are algebraic and any gamma > 0 makes them "
                         "differential; admissible: gamma > 0 for a sensitivity to gamma")
    for name in ("eps", "St"):
        if name in names and scenario.kind != "forced":
            raise ValueError(f"sensitivities: {name!r} does not enter a {scenario.kind} run "
                             "(no end pressure oscillates); admissible: a forced run (3.7), "
                             "or one of c, c1, c3, gamma, dp")
    return names


def parameter_value(name: str, physics: PhysicalParameters, scenario: Scenario) -> float:
    """The value of a sensitivity parameter in the run's physics or scenario."""
    return float(getattr(scenario if name in ("dp", "eps", "St") else physics, name))


class SensitivitySystem:
    """The sensitivity DAE (S) of one problem for a tuple of parameters.

    Parameters
    ----------
    problem : Problem
        From :func:`artery_dae.problem.build_problem` (with its ``y_steady``).
    names : tuple of str
        Parameters (:func:`check_sensitivities`).

    Attributes
    ----------
    names : tuple of str
    p : int
        Number of parameters.
    values, pbar : arrays, shape (p,)
        The parameter values and their scales |theta| (1 for theta = 0): IDAS's pbar,
        dividing the absolute tolerance of s_i.
    S0, SP0 : arrays, shape (p, size)
        The consistent initial sensitivities and their rates.
    residual_evals : int
        Model residuals evaluated for (S).
    """

    def __init__(self, problem: Problem, names: Any) -> None:
        self.problem = problem
        self.model = problem.model
        self.names = check_sensitivities(names, problem.physics, problem.scenario)
        self.p = len(self.names)
        self.values = np.array([parameter_value(k, problem.physics, problem.scenario)
                                for k in self.names])
        self.pbar = np.where(self.values != 0.0, np.abs(self.values), 1.0)
        # The name in the run's model; dp does not enter the run (F_dp = 0).
        self.model_names = tuple(None if k == "dp" else k for k in self.names)
        N = self.model.size
        # The complex twin: the same discretisation with complex work buffers.
        self._twin = copy.copy(self.model)
        self._twin._allocate(complex)
        self._parts = [self._complex_parts(i) for i in range(self.p)]
        self._yc = np.empty(N, dtype=complex)
        self._ypc = np.empty(N, dtype=complex)
        self._fc = np.empty(N, dtype=complex)
        self.residual_evals = 0
        self.S0, self.SP0 = self.initial()
        #: Whether :meth:`residuals` evaluates all parameters in one batched call.
        self.batched = self._make_batched()
        #: The diagonal of F_aa (the algebraic rows and unknowns) where it is diagonal and
        #: constant (the staggered layout's p: -1), for :meth:`project_algebraic`; None
        #: where each projection factors F_aa at its state.
        self.algebraic_diagonal = self._constant_algebraic_diagonal()

    def _make_batched(self) -> bool:
        """A twin with work buffers of shape (n + 1, p) that evaluates the p complex steps
        at once, if the layout's residual allows it (the staggered one does: it slices the
        first axis only) and agrees with the one-at-a-time residual at the start."""
        if self.p == 0:
            return False
        model = self.model
        N = model.size
        twin = copy.copy(model)
        twin._allocate(complex, batch=self.p)
        values = {}
        for i, name in enumerate(self.model_names):
            if name is not None:  # names are unique: one complex column per parameter
                values[name] = np.full(self.p, self.values[i], dtype=complex)
                values[name][i] += 1j * COMPLEX_STEP
        wall_values = {k: v for k, v in values.items() if k in WALL_PARAMETERS}
        forcing = {k: v for k, v in values.items() if k in ("eps", "St")}
        ends = model.ends
        if forcing:
            sides = [ends.left, ends.right]
            side = forced_side(ends)
            sides[side] = _ComplexForcing(sides[side], forcing)
            ends = Ends(sides[0], sides[1], ends.clamp)
        twin.wall = _ComplexWall(model.wall, wall_values) if wall_values else model.wall
        twin._ends = ends
        self._batch = (twin, np.empty((N, self.p), dtype=complex),
                       np.empty((N, self.p), dtype=complex), np.empty((N, self.p), dtype=complex))
        rng = np.random.default_rng(0)
        S = rng.standard_normal((self.p, N))
        SP = rng.standard_normal((self.p, N))
        pb = self.problem
        try:
            with np.errstate(all="raise"):
                got = self._batched_residuals(pb.t0, pb.y0, pb.yp0, S, SP, np.empty_like(S))
        except (ValueError, IndexError, TypeError, FloatingPointError):
            return False
        want = np.array([self.residual(pb.t0, pb.y0, pb.yp0, S[i], SP[i], i)
                         for i in range(self.p)])
        self.residual_evals = 0
        return bool(np.abs(got - want).max() <= 1e-12 * max(np.abs(want).max(), 1.0))

    def _batched_residuals(self, t, y, yp, S, SP, out):
        twin, yc, ypc, fc = self._batch
        yc.real = y[:, None]
        yc.imag = S.T
        yc.imag *= COMPLEX_STEP
        ypc.real = yp[:, None]
        ypc.imag = SP.T
        ypc.imag *= COMPLEX_STEP
        twin.residual(t, yc, ypc, fc)
        np.multiply(fc.imag.T, 1.0 / COMPLEX_STEP, out=out)
        return out

    def residuals(
        self, t: float, y: np.ndarray, yp: np.ndarray, S: np.ndarray, SP: np.ndarray,
        out: np.ndarray | None = None, state_out: np.ndarray | None = None,
    ) -> np.ndarray:
        """The residuals of (S) for every parameter, shape (p, size): :meth:`residual` for
        each row of S (p, size) and SP, in one batched evaluation when
        :attr:`batched`.

        ``state_out`` (shape (size,)), if given, receives the state's residual F(t, y, y')
        as the real part of the same complex evaluation (of its first column, or of the
        first parameter's residual when not batched): Re F(y + i h s) = F(y) + O(h^2),
        with h^2 = 1e-60 far below round-off, so no separate real residual is needed. It
        agrees with ``model.residual`` to a fraction of the round-off of each row's terms
        (not bit for bit: the complex exp, sqrt and powers round differently;
        ``tests/test_sensitivities.py``).
        """
        if out is None:
            out = np.empty((self.p, self.model.size))
        if self.batched:
            self.residual_evals += 1
            self._batched_residuals(t, y, yp, S, SP, out)
            if state_out is not None:
                state_out[:] = self._batch[3].real[:, 0]
            return out
        for i in range(self.p):
            self.residual(t, y, yp, S[i], SP[i], i, out[i])
            if i == 0 and state_out is not None:
                state_out[:] = self._fc.real
        return out

    # ---------------------------------------------------------------- residual
    def _complex_parts(self, i: int) -> tuple:
        """(wall, ends) of the complex twin for parameter i: theta_i + i h where it enters
        the run's residual, the model's own (real) where it does not (dp)."""
        model, name = self.model, self.model_names[i]
        value = self.values[i] + 1j * COMPLEX_STEP
        if name in WALL_PARAMETERS:
            return _ComplexWall(model.wall, {name: value}), model.ends
        if name in ("eps", "St"):
            ends = model.ends
            sides = [ends.left, ends.right]
            side = forced_side(ends)
            sides[side] = _ComplexForcing(sides[side], {name: value})
            return model.wall, Ends(sides[0], sides[1], ends.clamp)
        return model.wall, model.ends

    def residual(
        self, t: float, y: np.ndarray, yp: np.ndarray, s: np.ndarray, sp: np.ndarray,
        i: int, out: np.ndarray | None = None,
    ) -> np.ndarray:
        """F_y s + F_y' s' + F_theta_i at (t, y, y'), by the complex step.

        Parameters
        ----------
        t, y, yp :
            The state.
        s, sp : arrays, shape (size,)
            The sensitivity s_i and its rate.
        i : int
            The parameter's position in :attr:`names`.
        out : array, optional
            Filled in place.

        Returns
        -------
        array, shape (size,)
            Im F(t, y + i h s, y' + i h s'; theta_i + i h) / h with h =
            :data:`COMPLEX_STEP`: the directional derivative without cancellation (the
            residual is analytic in its arguments), exact to O(h^2) and round-off.
        """
        if out is None:
            out = np.empty(self.model.size)
        twin = self._twin
        yc, ypc = self._yc, self._ypc
        yc.real, yc.imag = y, s
        yc.imag *= COMPLEX_STEP
        ypc.real, ypc.imag = yp, sp
        ypc.imag *= COMPLEX_STEP
        twin.wall, twin._ends = self._parts[i]
        self.residual_evals += 1
        twin.residual(t, yc, ypc, self._fc)
        np.multiply(self._fc.imag, 1.0 / COMPLEX_STEP, out=out)
        return out

    # ---------------------------------------------------------------- the start
    def steady_sensitivities(self) -> np.ndarray:
        """d y_steady / d theta_i = -G_y^{-1} G_theta_i of the steady initial state, shape
        (p, size of y_steady): G(y) = F(0, y, 0) of the model with the initial friction
        and end pressures p_ref + dp, p_ref (:func:`artery_dae.problem.build_problem`).

        Raises
        ------
        ValueError
            The problem has no ``y_steady`` (not made by build_problem).
        """
        pb = self.problem
        if pb.y_steady is None:
            raise ValueError("problem.y_steady = None: the initial sensitivities need the "
                             "steady state; admissible: a problem from build_problem")
        ph = pb.physics
        steady = make_model(ph.replace(Re=pb.scenario.Re_initial), pb.grid,
                            EndPressures(ph.p_ref + pb.scenario.dp, ph.p_ref))
        y, zero = pb.y_steady, np.zeros(steady.size)
        J_y, _ = steady.jacobian_values(0.0, y, zero)
        lu = BandedLU(steady.to_banded(J_y), steady.lband, steady.uband)
        out = np.zeros((self.p, steady.size))
        for i, name in enumerate(self.names):
            if name in ("eps", "St"):
                continue  # the forcing starts at t = 0
            G_theta = parameter_derivative(steady, 0.0, y, zero, "p_left" if name == "dp"
                                           else name)
            out[i] = -lu.solve(G_theta)
        return out

    def initial(self) -> tuple[np.ndarray, np.ndarray]:
        """The consistent initial sensitivities (s_i(t0), s_i'(t0)), shapes (p, size).

        The consistent start (:func:`artery_dae.problem.consistent_start`) keeps the
        differential components of the embedded steady state and solves F = 0 for
        z = (y'_differential, y_algebraic); differentiating, A dz/dtheta =
        -(F_theta + F_y s_differential) with A its Newton matrix (dF/dy' in the
        differential columns, dF/dy in the algebraic ones). The algebraic rates are 0,
        as in the state's start.
        """
        pb = self.problem
        model = self.model
        N = model.size
        diff = model.differential
        steady = self.steady_sensitivities()
        J_y, J_yp = model.jacobian_values(pb.t0, pb.y0, pb.yp0)
        lu = BandedLU(model.to_banded(np.where(diff[model.cols], J_yp, J_y)),
                      model.lband, model.uband)
        S0 = np.zeros((self.p, N))
        SP0 = np.zeros((self.p, N))
        for i, name in enumerate(self.model_names):
            s = np.zeros(N)
            s[model.layout.core] = steady[i]
            s = np.where(diff, s, 0.0)
            rhs = np.bincount(model.rows, J_y * s[model.cols], minlength=N)
            if name is not None:
                rhs += parameter_derivative(model, pb.t0, pb.y0, pb.yp0, name)
            z = lu.solve(-rhs)
            S0[i] = np.where(diff, s, z)
            SP0[i] = np.where(diff, z, 0.0)
        return S0, SP0

    # ------------------------------------------------------ algebraic projection
    def _constant_algebraic_diagonal(self) -> np.ndarray | None:
        """The diagonal of F_aa if the pattern's algebraic block is diagonal and its values
        are the same at the start and at a perturbed state and time; else None."""
        model, pb = self.model, self.problem
        a = model.algebraic_idx
        if a.size == 0:
            return None
        is_a = np.zeros(model.size, dtype=bool)
        is_a[a] = True
        block = is_a[model.rows] & is_a[model.cols]
        rows, cols = model.rows[block], model.cols[block]
        if rows.size != a.size or not np.array_equal(rows, cols):
            return None
        order = np.argsort(cols)
        J0, _ = model.jacobian_values(pb.t0, pb.y0, pb.yp0)
        rng = np.random.default_rng(0)
        y1 = pb.y0 * (1.0 + 1e-3 * rng.standard_normal(pb.y0.size))
        yp1 = pb.yp0 + 1e-3 * rng.standard_normal(pb.y0.size)
        J1, _ = model.jacobian_values(pb.t0 + 0.1, y1, yp1)
        d0, d1 = J0[block][order], J1[block][order]
        if not np.array_equal(d0, d1) or np.any(d0 == 0.0):
            return None
        return d0

    def project_algebraic(self, t: float, y: np.ndarray, yp: np.ndarray, S: np.ndarray,
                          SP: np.ndarray) -> None:
        """Make the algebraic rows of (S) hold exactly at (t, y, y'), in place: the
        algebraic sensitivities S[:, a] -= F_aa^{-1} r_a, r the residual of (S) at (S, SP).

        (S) is affine in the algebraic unknowns with the matrix F_aa, and the algebraic
        rows have no y' of an algebraic unknown, so one correction is exact. IDA's output
        of them is its interpolant, which nothing controls when they are out of the error
        and Newton tests (``docs/sensitivities.md``): up to 21 % from the exact
        sensitivity of p(1, t) at rtol 1e-6, 1e-4 after this projection.
        """
        a = self.model.algebraic_idx
        if a.size == 0:
            return
        r = self.residuals(t, y, yp, S, SP)[:, a]
        if self.algebraic_diagonal is not None:
            S[:, a] -= r / self.algebraic_diagonal
            return
        from scipy.sparse.linalg import splu

        J_y, _ = self.model.jacobian_values(t, y, yp)
        block = self.model.to_csc(J_y)[a][:, a].tocsc()
        S[:, a] -= splu(block).solve(np.ascontiguousarray(r.T)).T

    # ---------------------------------------------------------------- outputs
    def node_fields(self, t: np.ndarray, S: np.ndarray) -> dict[str, dict[str, np.ndarray]]:
        """Sensitivities of the node fields: name -> field -> array (m, n+1).

        ``S`` has shape (m, p, size) (the sensitivities of the state at times t). The
        clamped R, S at the ends do not depend on theta; the end pressure's derivative
        is the condition's own (eps, St of the forcing; the sensitivity of the owned
        unknown at an end that owns its pressure).
        """
        model = self.model
        lay = model.layout
        t = np.asarray(t, dtype=float)
        sides = (model.ends.left, model.ends.right)
        out = {}
        for i, name in enumerate(self.names):
            Si = S[:, i, :]
            ends = []
            for side, _ in enumerate(sides):
                place = model.end_pressure_slot(side)
                if place is not None:
                    ends.append(Si[:, place])
                elif self.model_names[i] is None:
                    ends.append(np.zeros(t.size))
                else:
                    ends.append(np.array([end_pressure_derivatives(model.ends, name, tk)[side]
                                          for tk in t]))
            out[name] = lay.unpack(Si, 0.0, (0.0, 0.0), (ends[0], ends[1]))
        return out


class SensitivityFailure(ArithmeticError):
    """The trapezoid's linear iteration for the sensitivities did not converge."""


class TrapezoidSensitivities:
    """The sensitivities through the trapezoidal rule, one linear solve per step.

    After the state's step to t_(k+1) has converged, (S) at t_(k+1) with
    s' = cj (s - s_k) - s'_k (cj = 2 / dt; s' = 0 for the algebraic components) is
    linear in s_(k+1) with the matrix F_y + cj F_y', the state's Newton matrix. It is
    solved by the iteration s <- s - M^{-1} r(s) with the state's factorisation M
    (of an older Jacobian; refreshed at the step's state when the iteration
    contracts slower than ``slow_rate``), from the extrapolation 2 s_k - s_(k-1),
    until the estimated error of the weighted RMS norm (weights rtol_s |s| + atol_s,
    rtol_s = max(rtol, :data:`TRAPEZOID_SENS_RTOL`), atol_s = rtol_s max|s_k| + atol /
    pbar_i) is below ``tol``.
    """

    def __init__(self, system: SensitivitySystem, newton, options, *, tol: float,
                 slow_rate: float) -> None:
        self.system = system
        self.newton = newton
        self.options = options
        self.tol = tol
        self.slow_rate = slow_rate
        self.rtol = max(options.rtol, TRAPEZOID_SENS_RTOL)
        self.S = system.S0.copy()
        self.SP = system.SP0.copy()
        self.previous: tuple[np.ndarray, np.ndarray] | None = None
        self._older: np.ndarray | None = None  # s two steps back, for the predictor
        self.iterations = 0
        self.refreshes = 0

    def _wrms(self, delta: np.ndarray, s: np.ndarray, atol: float) -> float:
        w = self.rtol * np.abs(s) + atol
        return math.sqrt(float(np.mean((delta / w) ** 2)))

    def step(self, t: float, dt: float, y: np.ndarray, yp: np.ndarray) -> None:
        """Advance every s_i to the accepted step (t, y, y'), all parameters together (one
        batched residual per iteration when the system is batched); the iteration stops
        when every parameter's test holds.

        Raises
        ------
        SensitivityFailure
            No convergence in ``max_newton_iters`` corrections after a refresh.
        """
        sys_, nt = self.system, self.newton
        diff = sys_.model.differential
        cj = nt.cj
        S_k, SP_k = self.S, self.SP
        if self.previous is None:
            S = S_k + dt * SP_k
        elif self._older is None:
            S = 2.0 * S_k - self.previous[0]
        else:
            S = 3.0 * (S_k - self.previous[0]) + self._older
        atol = (self.rtol * np.abs(S_k).max(axis=1) + self.options.atol / sys_.pbar)[:, None]
        delta = np.empty_like(S)
        norm_prev = None
        refreshed = False
        for _ in range(self.options.max_newton_iters + 1):
            SP = np.where(diff, cj * (S - S_k) - SP_k, 0.0)
            r = sys_.residuals(t, y, yp, S, SP)
            for i in range(sys_.p):
                delta[i] = nt.lu.solve(-r[i])
            w = self.rtol * np.abs(S) + atol
            norm = np.sqrt(np.mean((delta / w) ** 2, axis=1))
            S = S + delta
            self.iterations += 1
            if not np.isfinite(norm).all():
                raise SensitivityFailure("non-finite sensitivity correction")
            if norm_prev is not None:
                rate = norm / norm_prev
            elif not refreshed and nt.last_rate is not None:
                # The state's iteration with the same matrix contracted at this rate (the
                # sensitivities' iteration is that iteration, linearised).
                rate = np.full(sys_.p, max(nt.last_rate, MIN_RATE_ESTIMATE))
            else:
                rate = None
            if rate is None:
                done = bool(np.all(norm <= self.tol))
            else:
                with np.errstate(divide="ignore", invalid="ignore"):
                    done = bool(np.all((rate < 1.0) & (rate / (1.0 - rate) * norm <= self.tol)))
            if done:
                break
            if norm_prev is not None and np.any(rate > self.slow_rate) and not refreshed:
                nt._factorise(t, y, yp)
                self.refreshes += 1
                refreshed, norm_prev = True, None
            else:
                norm_prev = norm
        else:
            raise SensitivityFailure(f"the sensitivities did not converge in "
                                     f"{self.options.max_newton_iters} corrections")
        self._older = None if self.previous is None else self.previous[0]
        self.previous = (self.S, self.SP)
        self.S, self.SP = S, np.where(diff, cj * (S - S_k) - SP_k, 0.0)

class _ComplexWall:
    """The model's wall law with one constant complex (theta + i h): what the layouts'
    residuals call (``tensions``, ``viscous``, ``viscous_T1``, ``viscous_T2``,
    ``add_viscous_tensions``), the law's own code on complex numbers."""

    def __init__(self, law, values: dict) -> None:
        self._type = type(law)
        self.c, self.c1, self.c3, self.gamma = law.c, law.c1, law.c3, law.gamma
        for name, value in values.items():  # complex numbers, or arrays over a batch
            setattr(self, name, value)
        self.viscous = law.viscous

    def tensions(self, lambda1, lambda2):
        return self._type.tensions(self, lambda1, lambda2)

    def viscous_T1(self, lambda1_t, lambda2_t):
        return self._type.viscous_T1(self, lambda1_t, lambda2_t)

    def viscous_T2(self, lambda1_t, lambda2_t):
        return self._type.viscous_T2(self, lambda1_t, lambda2_t)

    def add_viscous_tensions(self, T1, T2, lambda1_t, lambda2_t) -> None:
        T1 += self.viscous_T1(lambda1_t, lambda2_t)
        T2 += self.viscous_T2(lambda1_t, lambda2_t)


class _ComplexForcing(EndCondition):
    """A prescribed pressure p + eps sin(2 pi St t) (3.7) with eps or St complex."""

    kind = "pressure"

    def __init__(self, cond, values: dict) -> None:
        self.p, self.eps, self.St = cond.p, cond.eps, cond.St
        for name, value in values.items():  # complex numbers, or arrays over a batch
            setattr(self, name, value)

    def value(self, t: float, z=None) -> complex:
        if np.ndim(self.eps) or np.ndim(self.St):
            return self.p + self.eps * np.sin(2.0 * math.pi * self.St * t)
        return self.p + self.eps * cmath.sin(2.0 * math.pi * self.St * t)
