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

Parameters (:data:`SENSITIVITY_PARAMETERS`): those the components declare with
``sensitivity=True`` (:func:`artery_dae.scenarios.sensitivity_parameters`): the wall
law's constants (c, c1, c3, gamma; gamma > 0 only), the scenario's dp (the initial
pressure drop, which enters only the steady initial state: F_dp = 0 during the run;
not with a prescribed inflow, whose start carries the inflow instead), eps and St
(forced runs only), and the end conditions' (the Windkessel's r1, r2, compliance,
the resistance's r_out, the prescribed inflow's q_in) where the run's conditions
have them. The run's components with theta_i + i h in a field (copies of the
model's own, :func:`artery_dae.model_parameters.placed`) give every derivative:
no stand-in object and no list of names here.
"""

from __future__ import annotations

import math
from typing import Any, Protocol

import numpy as np

from ..ends import Ends
from ..model_parameters import COMPLEX_STEP, complex_twin, placed, places, replaced
from ..newton import BandedLU
from ..scenarios import Scenario, users
from ..solver_options import SENSITIVITY_PARAMETERS
from ..walls import WALL_LAWS, WallLaw

#: Smallest contraction rate the trapezoid's sensitivity iteration assumes from the state's.
MIN_RATE_ESTIMATE = 1e-3
#: The trapezoid's linear iteration of (S) stops at this relative tolerance or its rtol,
#: whichever is larger: the forward difference of the residual is good to about 1e-8.
TRAPEZOID_SENS_RTOL = 1e-6


class SensitivityPhysics(Protocol):
    """What this module reads of the physical parameters (a
    :class:`~artery_dae.params.PhysicalParameters` is one; the wall law's constants it
    reads by name)."""

    gamma: float
    wall_law: WallLaw


class SensitivityProblem(Protocol):
    """What the sensitivity system reads of a problem (:class:`~artery_dae.problem.Problem`
    is one; a protocol, since the problem is built above the solvers' modules)."""

    physics: SensitivityPhysics
    scenario: Scenario
    #: The model and the steady state's: :class:`~artery_dae.model.SemiDiscreteDAE`.
    model: Any
    steady_model: Any
    t0: float
    y0: np.ndarray
    yp0: np.ndarray
    y_steady: np.ndarray | None


def check_sensitivities(
    sensitivities: Any, physics: SensitivityPhysics, scenario: Scenario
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
    law = physics.wall_law
    entering = [k for k in SENSITIVITY_PARAMETERS if _refusal(k, law, scenario) is None]
    for name in names:
        why = _refusal(name, law, scenario)
        if why is not None:
            raise ValueError(f"sensitivities: {name!r} {why}; admissible: one of "
                             f"{', '.join(entering)}")
    return names


def _wall_names() -> set[str]:
    return {p.name for cls in WALL_LAWS.values() for p in cls.PARAMETERS}


def _refusal(name: str, law: Any, scenario: Scenario) -> str | None:
    """Why parameter ``name`` does not enter a run with this wall law and scenario (the
    rest of a sentence), or None if it does."""
    if name in _wall_names():
        if name not in {p.name for p in law.PARAMETERS if p.sensitivity}:
            return f"is not a constant of the wall law {law.name!r}"
        if name == "gamma" and not law.viscous:
            return "does not enter an elastic wall (gamma = 0)"
        return None
    if name in ("eps", "St"):
        if scenario.kind != "forced":
            return (f"does not enter a {scenario.kind} run (no end condition "
                    "oscillates: a forced run (3.7) has it)")
        return None
    if name == "dp":
        if scenario.classes[0].gives == "flux":
            return (f"does not enter a run with inflow {scenario.inflow!r} (its start is the "
                    "steady flow of the prescribed inflow, not a pressure drop)")
        return None
    kinds = [f"{side} {kind!r}" for side, kind in users(name)]
    if not any(getattr(scenario, side) == kind for side, kind in users(name)):
        return f"is an option of {' or '.join(kinds)}, which this run does not use"
    if getattr(scenario, name) is None:
        return "is not set in this run"
    return None


def parameter_value(name: str, physics: SensitivityPhysics, scenario: Scenario) -> float:
    """The value of a sensitivity parameter: the wall law's constant in the run's physics,
    the scenario's or an end condition's field in the scenario."""
    return float(getattr(physics if name in _wall_names() else scenario, name))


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

    def __init__(self, problem: SensitivityProblem, names: Any) -> None:
        self.problem = problem
        self.model = problem.model
        self.names = check_sensitivities(names, problem.physics, problem.scenario)
        self.p = len(self.names)
        self.values = np.array([parameter_value(k, problem.physics, problem.scenario)
                                for k in self.names])
        self.pbar = np.where(self.values != 0.0, np.abs(self.values), 1.0)
        # The name where it enters the run's model; None where it does not (dp: F_dp = 0).
        self.model_names = tuple(k if places(self.model, k) else None for k in self.names)
        N = self.model.size
        # The complex twin: the same discretisation with complex work buffers.
        self._twin = complex_twin(self.model)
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
        twin = complex_twin(model, batch=self.p)
        values = {}
        for i, name in enumerate(self.model_names):
            if name is not None:  # names are unique: one complex column per parameter
                values[name] = np.full(self.p, self.values[i], dtype=complex)
                values[name][i] += 1j * COMPLEX_STEP
        twin.wall, twin.ends = placed(model, values)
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
        """(wall, ends) of the complex twin for parameter i: copies of the model's own with
        theta_i + i h where it enters the run's residual, the model's own where it does not
        (dp)."""
        name = self.model_names[i]
        if name is None:
            return self.model.wall, self.model.ends
        return placed(self.model, {name: self.values[i] + 1j * COMPLEX_STEP})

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
        twin.wall, twin.ends = self._parts[i]
        self.residual_evals += 1
        twin.residual(t, yc, ypc, self._fc)
        np.multiply(self._fc.imag, 1.0 / COMPLEX_STEP, out=out)
        return out

    # ---------------------------------------------------------------- the start
    def steady_sensitivities(self) -> np.ndarray:
        """d y_steady / d theta_i of the steady initial state, shape (p, size of y_steady).

        The steady state solves G(y; theta, p_l, p_r) = F(0, y, 0) = 0 of the problem's
        ``steady_model`` (the initial friction, constant end pressures p_l, p_r), so
        dy = -G_y^{-1} (G_theta + G_pl dp_l + G_pr dp_r), the three by the complex step:

        - a pressure inflow: p_l = p_ref + dp, p_r = p_ref (dp_l = 1 for dp, else 0);
        - a prescribed inflow Q_in (:func:`artery_dae.problem.steady_flow`): p_r = P(Q_in)
          the outflow's steady pressure, p_l = P + dp_Q with the drop dp_Q such that the
          steady flow at x = 0 is Q_in; with a = G_y^{-1} G_pl, b = G_y^{-1} G_pr, c =
          G_y^{-1} G_theta and Q' the flow Q = R_0^2 u(0) linearised at the steady state
          (Q is linear in y at a clamped end, not at a free end radius), dy = -c - (a + b)
          dP - a d(dp_Q), and Q'(dy) = dQ_in gives d(dp_Q) = -(dQ_in + Q'(c) + Q'(a + b)
          dP) / Q'(a); dQ_in and dP are the complex steps of the run's conditions (the
          inflow's value at t0, the outflow's steady pressure of that flow).

        Raises
        ------
        ValueError
            The problem has no ``y_steady`` (not made by build_problem).
        """
        pb = self.problem
        if pb.y_steady is None or pb.steady_model is None:
            raise ValueError("problem.y_steady = None: the initial sensitivities need the "
                             "steady state; admissible: a problem from build_problem")
        steady, y = pb.steady_model, pb.y_steady
        zero = np.zeros(steady.size)
        J_y, _ = steady.jacobian_values(0.0, y, zero)
        lu = BandedLU(steady.to_banded(J_y), steady.lband, steady.uband)
        twin = complex_twin(steady)
        h = COMPLEX_STEP
        G = np.empty(steady.size, dtype=complex)

        def solved(values: dict) -> np.ndarray:
            """G_y^{-1} dG along theta + i h of ``values`` (steady model names)."""
            twin.wall, twin.ends = placed(steady, values)
            return lu.solve(twin.residual(0.0, y.astype(complex), zero.astype(complex),
                                          G).imag / h)

        p_l, p_r = steady.ends.left.p, steady.ends.right.p
        a = solved({"p_left": p_l + 1j * h})
        # The inflow's derivative along a direction of y (Q is not linear in y: the end
        # flux Rbar^2 v of a clamped end).
        _, Q_cols, Q_grad = steady.end_flow_gradient(y, 0)

        def Q_along(d: np.ndarray) -> float:  # noqa: N802
            return float(Q_grad @ d[Q_cols])

        flux = self.model.ends.left.gives == "flux"
        if flux:
            # p_right is not a model parameter; its end is a prescribed pressure (the steady
            # model's), whose field p the complex copy sets.
            twin.wall, twin.ends = steady.wall, Ends(
                steady.ends.left, replaced(steady.ends.right, {"p": p_r + 1j * h}),
                steady.ends.clamp)
            b = lu.solve(twin.residual(0.0, y.astype(complex), zero.astype(complex), G).imag / h)
            Q_a, Q_ab = Q_along(a), Q_along(a + b)
        out = np.zeros((self.p, steady.size))
        for i, name in enumerate(self.names):
            c = solved({name: self.values[i] + 1j * h}) if places(steady, name) else 0.0
            if not flux:
                out[i] = -c - (a if name == "dp" else 0.0)
                continue
            ends = self._parts[i][1]
            Q_c = ends.left.value(pb.t0)
            dQ, dP = np.imag(Q_c) / h, np.imag(ends.right.steady_pressure(Q_c)) / h
            Q_of_c = Q_along(c) if np.ndim(c) else 0.0
            d_drop = -(dQ + Q_of_c + Q_ab * dP) / Q_a
            out[i] = -c - (a + b) * dP - a * d_drop
        return out

    def initial(self) -> tuple[np.ndarray, np.ndarray]:
        """The consistent initial sensitivities (s_i(t0), s_i'(t0)), shapes (p, size).

        The state at t0 embeds the steady state (:meth:`SemiDiscreteDAE.embed`: the end
        conditions' own unknowns from their guesses, which may depend on theta, the
        Windkessel's P_c = p - R1 Q), differentiated by the complex step of the embedding
        on the complex twin. The consistent start
        (:func:`artery_dae.problem.consistent_start`) keeps its differential components and
        solves F = 0 for z = (y'_differential, y_algebraic); differentiating, A dz/dtheta
        = -(F_theta + F_y s_differential) with A its Newton matrix (dF/dy' in the
        differential columns, dF/dy in the algebraic ones), the right-hand side one
        complex-step residual of (S). The algebraic rates are 0, as in the state's start.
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
        zero = np.zeros(N)
        for i in range(self.p):
            self._twin.wall, self._twin.ends = self._parts[i]
            embedded = self._twin.embed(pb.y_steady + 1j * COMPLEX_STEP * steady[i])
            s = np.where(diff, embedded.imag / COMPLEX_STEP, 0.0)
            z = lu.solve(-self.residual(pb.t0, pb.y0, pb.yp0, s, zero, i))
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
        out = {}
        for i, name in enumerate(self.names):
            Si = S[:, i, :]
            ends = []
            complex_ends = self._parts[i][1]
            for side, cond in enumerate((complex_ends.left, complex_ends.right)):
                place = model.end_pressure_slot(side)
                if place is not None:
                    ends.append(Si[:, place])
                else:  # a given end pressure: the complex step of the condition's own
                    ends.append(np.array([np.imag(cond.pressure(tk)) for tk in t])
                                / COMPLEX_STEP)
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
