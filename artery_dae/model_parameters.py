"""The physical parameters of a semi-discrete model as inputs: read, changed, differentiated.

The residual and the Jacobian of a :class:`~artery_dae.model.SemiDiscreteDAE` read
their parameters at call time from two places of the model, its wall law
``model.wall`` (c, c1, c3, gamma of (2.2), (2.3)) and its end conditions
``model.ends`` (the forcing amplitude eps and Strouhal number St of (3.7), the
constant end pressure of (3.6)). :func:`set_parameters` replaces those, so a
solver changes c or gamma without rebuilding the discretisation (the grid, the
pattern, the buffers); :func:`parameter_derivative` gives dF/dtheta.

The model's parameters (:data:`MODEL_PARAMETERS`):

- "c", "c1", "c3", "gamma": the wall law's;
- "eps", "St": those of the forced end's :class:`~artery_dae.ends.PrescribedPressure`
  (the one with eps > 0; a model without one has neither);
- "p_left": the constant part of the left end's prescribed pressure (the
  steady initial state's p_ref + dp: the scenario's dp enters the run only
  through it, :mod:`artery_dae.solvers.sensitivity`).

dF/dtheta is analytic, from two facts of both layouts: the axial and radial
equilibria (X), (P) (3.5) are affine in the tensions T1, T2, and every
equation is affine in the end pressures. So dF/dtheta = F[T -> dT/dtheta] -
F[T -> 0] for a wall parameter (the residual evaluated with a stand-in wall
law whose tensions are the derivatives dT/dtheta, and with one whose tensions
are zero: the momentum and continuity rows cancel exactly), and dF/dtheta =
F[p_end -> dp_end/dtheta] - F[p_end -> 0] for an end parameter. dT/dc = T/c
and dT/dgamma = the strain-rate factors of (2.3) are exact; dT/dc1, dT/dc3
are the wall law's closed forms (:meth:`WallLaw.parameter_derivatives`).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Iterator
from contextlib import contextmanager
from typing import TYPE_CHECKING, Any, Protocol, runtime_checkable

import numpy as np

from .ends import Ends, PrescribedPressure

if TYPE_CHECKING:
    from .params import PhysicalParameters
    from .walls import WallLaw


@runtime_checkable
class SemiDiscreteModel(Protocol):
    """What this module reads and sets of a model (:class:`~artery_dae.model.SemiDiscreteDAE`
    is one; a protocol, since that class imports this module for its parameter methods)."""

    physics: PhysicalParameters
    wall: WallLaw
    ends: Ends
    size: int

    def residual(self, t: float, y: np.ndarray, yp: np.ndarray) -> np.ndarray:
        """F(t, y, y') of the DAE (3.1)-(3.5)."""
        ...


WALL_PARAMETERS = ("c", "c1", "c3", "gamma")
FORCING_PARAMETERS = ("eps", "St")
#: The parameters a model reads at call time (see the module's text).
MODEL_PARAMETERS = (*WALL_PARAMETERS, *FORCING_PARAMETERS, "p_left")


def _check_name(name: Any) -> str:
    if not isinstance(name, str) or name not in MODEL_PARAMETERS:
        raise ValueError(f"parameter = {name!r:.80} is not a model parameter; admissible: "
                         f"{', '.join(MODEL_PARAMETERS)}")
    return name


def forced_side(ends: Ends) -> int | None:
    """0 or 1: the end whose prescribed pressure oscillates (eps > 0); None if neither."""
    for side, cond in enumerate((ends.left, ends.right)):
        if isinstance(cond, PrescribedPressure) and cond.eps > 0.0:
            return side
    return None


def enters(model: SemiDiscreteModel, name: str) -> bool:
    """Whether the model's residual depends on parameter ``name``.

    The wall's c, c1, c3 always; gamma only on a viscoelastic wall (gamma > 0: at
    gamma = 0 the equations of S are algebraic, and a change of gamma would change
    the structure of the DAE); eps and St only with a forced end; p_left only with a
    prescribed pressure at x = 0.
    """
    name = _check_name(name)
    if name in ("c", "c1", "c3"):
        return True
    if name == "gamma":
        return model.wall.viscous
    if name in FORCING_PARAMETERS:
        return forced_side(model.ends) is not None
    return isinstance(model.ends.left, PrescribedPressure)


def parameter_values(model: SemiDiscreteModel) -> dict[str, float]:
    """The current values of the model's parameters that enter it (see :func:`enters`;
    gamma is listed also at gamma = 0)."""
    wall = model.wall
    values = {"c": wall.c, "c1": wall.c1, "c3": wall.c3, "gamma": wall.gamma}
    side = forced_side(model.ends)
    if side is not None:
        cond = (model.ends.left, model.ends.right)[side]
        values.update(eps=cond.eps, St=cond.St)
    if isinstance(model.ends.left, PrescribedPressure):
        values["p_left"] = model.ends.left.p
    return values


def _changed(model: SemiDiscreteModel, values: dict[str, Any], strict: bool):
    """The wall law and end conditions with ``values`` in place of the model's own.

    ``strict``: validate as a user's input (the paper's admissible c unless the
    model's physics allows others); else (a perturbation by a difference step) any c > 0.
    """
    for name in values:
        _check_name(name)
    wall, ends = model.wall, model.ends
    wall_changes = {k: v for k, v in values.items() if k in WALL_PARAMETERS}
    if "gamma" in wall_changes and (wall_changes["gamma"] == 0.0) != (wall.gamma == 0.0):
        raise ValueError(
            f"gamma = {wall_changes['gamma']!r} changes the wall from "
            f"{'viscoelastic' if wall.viscous else 'elastic'}: at gamma = 0 the equations "
            "of S are algebraic; admissible: gamma of the same kind (0, or > 0), or a new "
            "model"
        )
    if wall_changes:
        if not strict:
            wall_changes["allow_inadmissible_c"] = True
        wall = dataclasses.replace(wall, **wall_changes)
    forcing = {k: v for k, v in values.items() if k in FORCING_PARAMETERS}
    sides = [ends.left, ends.right]
    if forcing:
        side = forced_side(ends)
        if side is None:
            name = next(iter(forcing))
            raise ValueError(f"{name} does not enter these end conditions (no end pressure "
                             "oscillates); admissible: a model with a forced end (3.7)")
        sides[side] = dataclasses.replace(sides[side], **forcing)
    if "p_left" in values:
        if not isinstance(sides[0], PrescribedPressure):
            raise ValueError("p_left does not enter these end conditions (x = 0 owns its "
                             "pressure); admissible: a prescribed pressure at x = 0")
        sides[0] = dataclasses.replace(sides[0], p=values["p_left"])
    if forcing or "p_left" in values:
        ends = Ends(sides[0], sides[1], ends.clamp)
    return wall, ends


def set_parameters(model: SemiDiscreteModel, **values: float) -> None:
    """Change parameters of ``model`` in place (names of :data:`MODEL_PARAMETERS`).

    The residual and Jacobian read them from then on; ``model.physics`` follows
    the wall's (c, c1, c3, gamma).

    Raises
    ------
    ValueError
        An unknown name, a value out of range (as the parameter classes check it),
        a parameter that does not enter the model, or gamma crossing 0.
    """
    wall, ends = _changed(model, values, strict=True)
    wall_changes = {k: v for k, v in values.items() if k in WALL_PARAMETERS}
    if wall_changes:
        model.physics = model.physics.replace(**wall_changes)
        model.wall = model.physics.wall_law
    model.ends = ends


@contextmanager
def with_parameters(model: SemiDiscreteModel, **values: float) -> Iterator[SemiDiscreteModel]:
    """Context in which ``model`` has the parameters ``values``; restored on exit."""
    saved = (model.physics, model.wall, model.ends)
    set_parameters(model, **values)
    try:
        yield model
    finally:
        model.physics, model.wall = saved[0], saved[1]
        model.ends = saved[2]


@contextmanager
def perturbed(model: SemiDiscreteModel, name: str, value: float) -> Iterator[None]:
    """Context in which one parameter has ``value`` (a difference step: no range check of
    c's admissibility); the model's wall and ends are restored on exit."""
    wall, ends = _changed(model, {name: value}, strict=False)
    saved = model.wall, model.ends
    model.wall, model.ends = wall, ends
    try:
        yield
    finally:
        model.wall, model.ends = saved


class _DerivativeWall:
    """A stand-in wall law whose tensions are dT/dtheta of the model's law (or zero).

    Implements what the layouts' residuals call: ``tensions``, ``viscous``,
    ``viscous_T1``, ``viscous_T2``, ``add_viscous_tensions``.
    """

    def __init__(self, law, name: str | None) -> None:
        self.law = law
        self.name = name  # None: every tension zero
        self.viscous = law.viscous

    def tensions(self, lambda1, lambda2):
        if self.name in ("c", "c1", "c3"):
            return self.law.parameter_derivatives(lambda1, lambda2, self.name)
        zero = np.zeros_like(np.asarray(lambda1, dtype=float))
        return zero, zero.copy()

    def viscous_T1(self, lambda1_t, lambda2_t):
        if self.name == "gamma":
            return lambda1_t + 0.5 * lambda2_t
        return 0.0 * lambda1_t

    def viscous_T2(self, lambda1_t, lambda2_t):
        if self.name == "gamma":
            return lambda2_t + 0.5 * lambda1_t
        return 0.0 * lambda2_t

    def add_viscous_tensions(self, T1, T2, lambda1_t, lambda2_t) -> None:
        T1 += self.viscous_T1(lambda1_t, lambda2_t)
        T2 += self.viscous_T2(lambda1_t, lambda2_t)


def end_pressure_derivatives(ends: Ends, name: str, t: float) -> tuple[float, float]:
    """(dp(0, t)/dtheta, dp(L, t)/dtheta) of the prescribed end pressures (0 at an end that
    owns its pressure or does not depend on theta): eps, St of (3.7), p_left."""
    out = [0.0, 0.0]
    if name in FORCING_PARAMETERS:
        side = forced_side(ends)
        if side is not None:
            cond = (ends.left, ends.right)[side]
            omega = 2.0 * math.pi * cond.St
            out[side] = (math.sin(omega * t) if name == "eps"
                         else cond.eps * 2.0 * math.pi * t * math.cos(omega * t))
    elif name == "p_left" and isinstance(ends.left, PrescribedPressure):
        out[0] = 1.0
    return out[0], out[1]


def parameter_derivative(
    model: SemiDiscreteModel, t: float, y: np.ndarray, yp: np.ndarray, name: str
) -> np.ndarray:
    """dF/dtheta at (t, y, y') for a model parameter theta (see the module's text).

    Parameters
    ----------
    model : SemiDiscreteModel
        A :class:`~artery_dae.model.SemiDiscreteDAE`.
    t : float
    y, yp : arrays, shape (size,)
    name : str
        One of :data:`MODEL_PARAMETERS`.

    Returns
    -------
    array, shape (size,)
        dF/dtheta, in the units of F per unit of theta; zero for a parameter that
        does not enter (:func:`enters`).

    Raises
    ------
    ValueError
        ``name`` is not a model parameter.
    """
    name = _check_name(name)
    if not enters(model, name):
        return np.zeros(model.size)
    if name in WALL_PARAMETERS:
        law = model.wall
        try:
            model.wall = _DerivativeWall(law, name)
            F1 = model.residual(t, y, yp)
            model.wall = _DerivativeWall(law, None)
            F0 = model.residual(t, y, yp)
        finally:
            model.wall = law
        return F1 - F0
    ends = model.ends
    d = end_pressure_derivatives(ends, name, t)
    sides = [ends.left, ends.right]
    with_d, with_0 = list(sides), list(sides)
    for side in (0, 1):
        if isinstance(sides[side], PrescribedPressure):
            with_d[side] = PrescribedPressure(d[side])
            with_0[side] = PrescribedPressure(0.0)
    try:
        model.ends = Ends(*with_d, ends.clamp)
        F1 = model.residual(t, y, yp)
        model.ends = Ends(*with_0, ends.clamp)
        F0 = model.residual(t, y, yp)
    finally:
        model.ends = ends
    return F1 - F0
