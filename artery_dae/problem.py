"""The discretised problem: the model, the reconstructed initial state, a consistent start.

The paper (section 3) starts from "a finite perturbed configuration of the
steady Poiseuille flow, corresponding to a viscous fluid (Re = 1), a purely
elastic wall and a non zero pressure gradient" and defers the details to a
reference we do not have.  Our reading (``docs/model.md``, section "Initial
state"): the steady state of the model with friction (Re = ``Re_initial``)
and end pressures p(0) = p_ref + dp, p(L) = p_ref, found by Newton on the
residual with y' = 0.
At t = 0 the fluid becomes inviscid and the ends switch to the scenario's
pressures, (3.6) or (3.7), or its other end conditions.

With an end condition at x = 0 that prescribes the flux Q_in(t), the start is the
same viscous steady flow with the pressure drop that carries Q_in(0) and the outflow
condition's steady end pressure for that flow (:func:`steady_flow`;
``docs/model.md``, "Initial state").
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .constants import T0
from .ends import EndPressures, Ends, PrescribedPressure
from .layouts import make_model
from .model import SemiDiscreteDAE
from .newton import newton
from .params import GridParameters, PhysicalParameters, check_instance
from .scenarios import Scenario
from .threads import one_blas_thread


class InitialStateError(RuntimeError):
    """The steady initial state or the consistent start could not be computed."""


@dataclass
class Problem:
    """The discretised problem handed to a solver: model and consistent start.

    ``y_steady`` is the steady initial state on the grid's unknowns (the start of
    ``y0``; the initial sensitivities differentiate it), or None; ``steady_model`` the
    model it is the steady state of (the initial friction, constant end pressures: p_ref +
    dp and p_ref, or those that carry a prescribed inflow), or None.
    """

    physics: PhysicalParameters
    grid: GridParameters
    scenario: Scenario
    model: SemiDiscreteDAE
    t0: float
    y0: np.ndarray
    yp0: np.ndarray
    y_steady: np.ndarray | None = None
    steady_model: SemiDiscreteDAE | None = None


def steady_state(
    physics: PhysicalParameters,
    grid: GridParameters,
    pressures: Ends,
    *,
    max_halvings: int = 12,
) -> tuple[SemiDiscreteDAE, np.ndarray]:
    """Steady state F(y, y' = 0) = 0 under constant end pressures, by Newton.

    The end pressures are reached by continuation from the undeformed tube at its
    rest pressure (an exact solution: zero for the membrane, p_ref for a tube law,
    :attr:`SemiDiscreteDAE.rest_pressure`), so that stiff or soft walls do not
    depend on a lucky first guess.

    Returns
    -------
    model, y : the steady model and its steady state vector.
    """
    sides = (pressures.left, pressures.right)
    if not all(isinstance(e, PrescribedPressure) and e.eps == 0.0 for e in sides):
        raise ValueError("steady_state needs constant prescribed end pressures (eps = 0)")
    model = make_model(physics, grid, pressures)
    zero = np.zeros(model.size)
    y = model.flat_state()
    target = np.array([e.p for e in sides])
    rest = model.rest_pressure
    s, ds = 0.0, 0.25
    halvings = 0
    while s < 1.0:
        s_try = min(1.0, s + ds)
        model.ends = EndPressures(*(rest + s_try * (target - rest)))
        result = newton(
            lambda z: model.residual(0.0, z, zero),
            lambda z: model.to_banded(model.jacobian_values(0.0, z, zero)[0]),
            y,
            (model.lband, model.uband),
            ftol=1e-11 * max(1.0, float(np.max(np.abs(target)))),
        )
        if result.converged:
            s, y = s_try, result.z
            ds = min(2.0 * ds, 0.5)
        else:
            halvings += 1
            ds *= 0.5
            if halvings > max_halvings:
                model.ends = pressures
                raise InitialStateError(
                    f"steady state not found at {s_try:.3g} of the end pressures "
                    f"({target[0]:g}, {target[1]:g}): {result.message}"
                )
    model.ends = pressures
    return model, y


#: Relative tolerance of the steady flow rate in :func:`steady_flow`.
STEADY_FLOW_RTOL = 1e-10
#: The absolute part of the steady flow's tolerance: the round-off of a flow rate of order 1.
STEADY_FLOW_ATOL = 1e-14
#: Most secant steps of :func:`steady_flow`.
STEADY_FLOW_STEPS = 30


def steady_flow(
    physics: PhysicalParameters, grid: GridParameters, Q: float, p_out: float
) -> tuple[SemiDiscreteDAE, np.ndarray, float]:
    """The steady state of :func:`steady_state` that carries the flow rate Q = R^2 u.

    The pressure drop dp of the end pressures (p_out + dp, p_out) is found by the secant
    method from the Poiseuille drop of the undeformed tube, dp = 2 (zeta + 2) L Q / Re
    (friction f = -2 (zeta + 2) u / (Re R^2), (3.2) at zeta = 2), until the steady flow
    rate at x = 0 is Q to :data:`STEADY_FLOW_RTOL`.

    Parameters
    ----------
    physics : PhysicalParameters
        Viscous (Re not None): an inviscid steady flow has no pressure drop to find.
    grid : GridParameters
    Q : float
        The flow rate R^2 u (the model's units).
    p_out : float
        The end pressure at x = L.

    Returns
    -------
    model, y, dp : the steady model, its state vector and the pressure drop.

    Raises
    ------
    InitialStateError
        No steady state at some drop, or the secant method does not converge.
    """
    if physics.Re is None:
        raise ValueError("Re = None: an inviscid steady flow has no pressure drop; "
                         "admissible: a viscous steady flow (Re > 0)")

    def flow(dp: float) -> tuple[float, SemiDiscreteDAE, np.ndarray]:
        model, y = steady_state(physics, grid, EndPressures(p_out + dp, p_out))
        return model.end_flow(y, 0), model, y

    dp = (2.0 * (physics.zeta + 2.0)) * physics.L * Q / physics.Re
    q, model, y = flow(dp)
    if Q == 0.0:
        return model, y, dp
    dp_old, q_old = 0.0, 0.0  # no drop, no flow
    for _ in range(STEADY_FLOW_STEPS):
        # The absolute floor: a flow of the size of the steady solve's round-off (an inflow
        # table that starts at 1e-14) is met as it stands, not chased into a 0/0 step.
        if abs(q - Q) <= STEADY_FLOW_RTOL * abs(Q) + STEADY_FLOW_ATOL:
            return model, y, dp
        if q == q_old:
            raise InitialStateError(
                f"no steady flow Q = {Q:g} found: the flow rate {q:g} does not change with "
                f"the pressure drop near {dp:g}")
        dp, dp_old, q_old = dp + (Q - q) * (dp - dp_old) / (q - q_old), dp, q
        q, model, y = flow(dp)
    raise InitialStateError(f"no steady flow Q = {Q:g} found: the flow rate is {q:g} at the "
                            f"pressure drop {dp:g} after {STEADY_FLOW_STEPS} secant steps")


def consistent_start(
    model: SemiDiscreteDAE, t0: float, y_guess: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Complete (y, y') at t0 so that F(t0, y, y') = 0.

    The differential components of ``y_guess`` (u, R, and S when gamma > 0)
    are kept; the algebraic components of y (p, and S when gamma = 0) and
    the derivatives of the differential ones are solved for, by Newton on
    z = (y'_differential, y_algebraic).  F is affine in y', so for gamma > 0
    one Newton step is exact up to the nonlinearity in p (none): it converges
    at once.
    """
    diff = model.differential
    y = np.array(y_guess, dtype=float)
    yp = np.zeros(model.size)

    def split(z):
        y_ = np.where(diff, y, z)
        yp_ = np.where(diff, z, 0.0)
        return y_, yp_

    def fun(z):
        return model.residual(t0, *split(z))

    def jac(z):
        J_y, J_yp = model.jacobian_values(t0, *split(z))
        return model.to_banded(np.where(diff[model.cols], J_yp, J_y))

    z0 = np.where(diff, yp, y)
    result = newton(fun, jac, z0, (model.lband, model.uband), ftol=1e-11 * model.physics.p_ref)
    if not result.converged:
        raise InitialStateError(f"no consistent start at t = {t0:g}: {result.message}")
    return split(result.z)


#: Largest time step of the central difference in :func:`start_rates`.
START_RATE_STEP = 1e-4
#: Largest relative change of a differential component over that step.
START_RATE_CHANGE = 1e-3


def start_rates(
    model: SemiDiscreteDAE, t0: float, y0: np.ndarray, yp0: np.ndarray
) -> np.ndarray:
    """y' at a consistent start with the algebraic components' rates filled in.

    :func:`consistent_start` solves for the differential components' y' and leaves the
    algebraic ones (p, and S when gamma = 0) at 0, which neither solver needs. Their true
    rate is the derivative along the solution of y_a = g(t, y_d), the algebraic part of
    the consistent state given the differential one, computed here by a central
    difference: consistent starts at t0 -+ h from y_d -+ h y_d'. The step h is
    :data:`START_RATE_STEP`, or less so that no differential component changes by more
    than :data:`START_RATE_CHANGE` (|y| + 1) (stiff walls, gamma -> 0). Error: O(h^2) from
    the difference plus the Newton tolerance of the consistent start (1e-11 p_ref in the
    residual) over h.

    Parameters
    ----------
    model : SemiDiscreteDAE
    t0 : float
        The start time.
    y0, yp0 : arrays, shape (size,)
        A consistent start (:func:`consistent_start`).

    Returns
    -------
    array, shape (size,)
        ``yp0`` with the algebraic components replaced by their rates; ``yp0`` itself
        when no consistent state is found at t0 -+ h (the rates are not needed to run,
        and a run is not stopped for them).
    """
    diff = model.differential
    speed = np.max(np.abs(yp0[diff]) / (np.abs(y0[diff]) + 1.0), initial=0.0)
    h = START_RATE_STEP if speed * START_RATE_STEP <= START_RATE_CHANGE else \
        START_RATE_CHANGE / speed
    step = np.where(diff, h * yp0, 0.0)
    try:
        y_plus, _ = consistent_start(model, t0 + h, y0 + step)
        y_minus, _ = consistent_start(model, t0 - h, y0 - step)
    except InitialStateError:
        return yp0
    return np.where(diff, yp0, (y_plus - y_minus) / (2.0 * h))


def build_problem(
    physics: PhysicalParameters | None = None,
    grid: GridParameters | None = None,
    scenario: Scenario | None = None,
) -> Problem:
    """Discretise the run: the model with the scenario's end pressures and its start.

    The initial state is the viscous steady flow described in the module
    docstring; the run itself uses ``physics`` (inviscid in the paper).

    Raises
    ------
    ValueError
        An argument of the wrong type, or a forcing amplitude eps >= p_ref.
    InitialStateError
        The steady initial state or the consistent start was not found.

    Notes
    -----
    Runs with one BLAS thread (:func:`artery_dae.threads.one_blas_thread`).
    """
    physics = check_instance("physics", physics, PhysicalParameters) or PhysicalParameters()
    grid = check_instance("grid", grid, GridParameters) or GridParameters()
    scenario = check_instance("scenario", scenario, Scenario) or Scenario()
    run_ends = scenario.ends(physics)
    initial_physics = physics.replace(Re=scenario.Re_initial)
    # Banded LU of bandwidth ~10: more BLAS threads than one only wait (artery_dae.threads).
    with one_blas_thread():
        if run_ends.left.gives == "flux":
            Q = run_ends.left.value(T0)
            steady, y_steady, _ = steady_flow(initial_physics, grid, Q,
                                              run_ends.right.steady_pressure(Q))
        else:
            steady, y_steady = steady_state(
                initial_physics, grid, EndPressures(physics.p_ref + scenario.dp, physics.p_ref)
            )
        model = make_model(physics, grid, run_ends)
        y0, yp0 = consistent_start(model, T0, model.embed(y_steady))
    return Problem(physics, grid, scenario, model, T0, y0, yp0, y_steady, steady)
