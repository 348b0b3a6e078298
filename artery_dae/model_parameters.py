"""The physical parameters of a semi-discrete model as inputs: read, changed, differentiated.

The residual and the Jacobian of a :class:`~artery_dae.model.SemiDiscreteDAE` read
their parameters at call time from two places of the model, its wall law
``model.wall`` and its end conditions ``model.ends``. Which parameters there are
comes from the components' declarations (:class:`~artery_dae.declare.Param`), with
no list of names here:

- the wall law's declared constants (:attr:`WallLaw.PARAMETERS`: c, c1, c3, gamma
  of (2.2), (2.3); a new law's constant by its declaration);
- "eps", "St" (:data:`~artery_dae.ends.FORCING_PARAMETERS`): those of the forced
  end's condition (the one with eps > 0; a model without one has neither);
- the end conditions' declared fields (:attr:`EndCondition.PARAMETERS`: the
  Windkessel's r1, r2, compliance, the resistance's r_out, the inflow's q_in, ...),
  by their declared name (the RunSpec field), set in the condition's field of the
  declared argument (R1, R2, C, ...);
- "p_left": the constant part of the left end's prescribed pressure (the steady
  initial state's p_ref + dp: the scenario's dp enters the run only through it,
  :mod:`artery_dae.solvers.sensitivity`).

:func:`set_parameters` replaces those (validated as the components validate
them), so a solver changes c or R2 without rebuilding the discretisation (the
grid, the pattern, the buffers).

dF/dtheta (:func:`parameter_derivative`) is the complex step Im F(t, y, y';
theta + i h) / h, h = 1e-30, on a complex twin of the model (:func:`complex_twin`)
whose wall law or end condition is a copy of the model's own with the one field
complex (:func:`placed`): the components' own code, exact to round-off, no
stand-in object and no hand-written derivative (the residual is analytic in its
parameters).
"""

from __future__ import annotations

import copy
import dataclasses
from collections.abc import Iterator, Mapping
from contextlib import contextmanager
from typing import Any, Protocol, runtime_checkable

import numpy as np

from .declare import Param
from .ends import FORCING_PARAMETERS, INFLOWS, OUTFLOWS, Ends, PrescribedPressure
from .model_inputs import ModelPhysics, ModelWall


@runtime_checkable
class SemiDiscreteModel(Protocol):
    """What this module reads and sets of a model (:class:`~artery_dae.model.SemiDiscreteDAE`
    is one; a protocol, since that class imports this module for its parameter methods)."""

    physics: ModelPhysics
    wall: ModelWall
    ends: Ends
    size: int

    def residual(self, t: float, y: np.ndarray, yp: np.ndarray) -> np.ndarray:
        """F(t, y, y') of the DAE (3.1)-(3.5)."""
        ...


#: The complex step h of :func:`parameter_derivative` (any h far below sqrt(eps) works).
COMPLEX_STEP = 1e-30
FORCING_NAMES = tuple(p.name for p in FORCING_PARAMETERS)
#: Where a parameter sits: "wall", or the side (0: x = 0, 1: x = L) of an end condition.
WALL = "wall"


def declared(component: Any) -> tuple[Param, ...]:
    """The declared fields of a wall law or an end condition (its class's PARAMETERS) that
    are numeric fields of the component itself."""
    fields = {f.name for f in dataclasses.fields(component)} if \
        dataclasses.is_dataclass(component) else set()
    return tuple(p for p in getattr(type(component), "PARAMETERS", ())
                 if p.kind is float and p.argument in fields)


def forced_side(ends: Ends) -> int | None:
    """0 or 1: the end whose condition is forced (eps > 0 of (3.7)); None if neither."""
    for side, cond in enumerate((ends.left, ends.right)):
        if np.any(np.real(getattr(cond, "eps", 0.0)) > 0.0):
            return side
    return None


def end_places(ends: Ends, name: str) -> list[tuple[int, str]]:
    """(side, field) of the end conditions where parameter ``name`` sits ([] where none)."""
    sides = (ends.left, ends.right)
    if name in FORCING_NAMES:
        side = forced_side(ends)
        return [] if side is None else [(side, name)]
    if name == "p_left":
        return [(0, "p")] if isinstance(sides[0], PrescribedPressure) else []
    return [(side, p.argument) for side, cond in enumerate(sides) for p in declared(cond)
            if p.name == name and getattr(cond, p.argument) is not None]


def places(model: SemiDiscreteModel, name: str, *, entering: bool = True) -> list[tuple]:
    """(place, field) where parameter ``name`` sits in the model: (:data:`WALL`, field) or
    (side, field); [] for a name that does not enter (any name: no validation).

    ``entering``: gamma sits in an elastic wall's law (gamma = 0) but does not enter its
    residual (the equations of S are then algebraic; see :func:`enters`).
    """
    for p in declared(model.wall):
        if p.name == name:
            if entering and name == "gamma" and not model.wall.viscous:
                return []
            return [(WALL, p.argument)]
    return end_places(model.ends, name)


def model_parameter_names(model: SemiDiscreteModel) -> tuple[str, ...]:
    """The names this model knows: its wall law's declared constants, eps and St, the
    fields the registered end conditions declare, and p_left (whether they enter or not)."""
    ends = {p.name: None for table in (INFLOWS, OUTFLOWS) for cls in table.values()
            for p in cls.PARAMETERS if p.kind is float}
    return (*(p.name for p in declared(model.wall)), *FORCING_NAMES, *ends, "p_left")


def _check_name(model: SemiDiscreteModel, name: Any) -> str:
    known = model_parameter_names(model)
    if not isinstance(name, str) or name not in known:
        raise ValueError(f"parameter = {name!r:.80} is not a model parameter; admissible: "
                         f"{', '.join(known)}")
    return name


def enters(model: SemiDiscreteModel, name: str) -> bool:
    """Whether the model's residual depends on parameter ``name``.

    The wall law's declared constants always, but gamma only on a viscoelastic wall
    (gamma > 0: at gamma = 0 the equations of S are algebraic, and a change of gamma
    would change the structure of the DAE); eps and St only with a forced end; an end
    condition's field when one of the model's conditions has it; p_left only with a
    prescribed pressure at x = 0.
    """
    return bool(places(model, _check_name(model, name)))


def parameter_values(model: SemiDiscreteModel) -> dict[str, float]:
    """The current values of the model's parameters that enter it (see :func:`enters`;
    gamma is listed also at gamma = 0)."""
    values = {p.name: getattr(model.wall, p.argument) for p in declared(model.wall)}
    sides = (model.ends.left, model.ends.right)
    for name in model_parameter_names(model):
        for side, field in end_places(model.ends, name)[:1]:
            values[name] = getattr(sides[side], field)
    return values


def replaced(component: Any, values: Mapping[str, Any]) -> Any:
    """A copy of a frozen wall law or end condition with ``values`` in its fields, not
    validated: complex numbers theta + i h or arrays of them (the complex step)."""
    new = copy.copy(component)
    for field, value in values.items():
        object.__setattr__(new, field, value)
    return new


def placed(model: SemiDiscreteModel, values: Mapping[str, Any], *, validate: bool = False,
           entering: bool = True, wall_options: Mapping[str, Any] | None = None,
           ) -> tuple[Any, Ends]:
    """The model's wall law and end conditions with ``values`` (name -> value) in place of
    their own, the model unchanged.

    ``validate``: through the components' constructors (``dataclasses.replace``, with
    ``wall_options`` for a changed wall: a value out of range is refused); else copied
    as they are (:func:`replaced`). Names that do not enter are left out (the caller
    checks them).
    """
    changes: dict[Any, dict[str, Any]] = {WALL: {}, 0: {}, 1: {}}
    for name, value in values.items():
        for where, field in places(model, name, entering=entering):
            changes[where][field] = value

    def make(component, fields):
        if not fields:
            return component
        return dataclasses.replace(component, **fields) if validate else \
            replaced(component, fields)

    ends = model.ends
    wall = make(model.wall, {**changes[WALL], **(wall_options or {})} if changes[WALL]
                else {})
    if changes[0] or changes[1]:
        ends = Ends(make(ends.left, changes[0]), make(ends.right, changes[1]), ends.clamp)
    return wall, ends


def _changed(model: SemiDiscreteModel, values: dict[str, Any], strict: bool):
    """The wall law and end conditions with ``values``, validated.

    ``strict``: validate as a user's input (the paper's admissible c unless the
    model's physics allows others); else (a perturbation by a difference step) any c > 0.
    """
    for name in values:
        _check_name(model, name)
        if not places(model, name, entering=False):
            raise ValueError(f"{name} does not enter these end conditions; admissible: one "
                             f"of those that enter this model, "
                             f"{', '.join(parameter_values(model))}")
    wall = model.wall
    gamma = values.get("gamma")
    if gamma is not None and (gamma == 0.0) != (wall.gamma == 0.0):
        raise ValueError(
            f"gamma = {gamma!r} changes the wall from "
            f"{'viscoelastic' if wall.viscous else 'elastic'}: at gamma = 0 the equations "
            "of S are algebraic; admissible: gamma of the same kind (0, or > 0), or a new "
            "model"
        )
    return placed(model, values, validate=True, entering=False,
                  wall_options=None if strict else {"allow_inadmissible_c": True})


def set_parameters(model: SemiDiscreteModel, **values: float) -> None:
    """Change parameters of ``model`` in place (names of :func:`model_parameter_names`).

    The residual and Jacobian read them from then on; ``model.physics`` follows
    the wall's declared constants.

    Raises
    ------
    ValueError
        An unknown name, a value out of range (as the components check it), a parameter
        that does not enter the model, or gamma crossing 0.
    """
    wall, ends = _changed(model, values, strict=True)
    wall_names = {p.name for p in declared(model.wall)}
    wall_changes = {k: v for k, v in values.items() if k in wall_names}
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


def complex_twin(model: SemiDiscreteModel, batch: int | None = None) -> Any:
    """The model's discretisation with complex work buffers (of shape (n + 1, batch) with
    ``batch``): its residual evaluates complex states; set its ``wall`` and ``ends`` to
    those of :func:`placed` for a complex parameter."""
    twin = copy.copy(model)
    twin._allocate(complex, batch=batch)
    return twin


def end_pressure_derivatives(ends: Ends, name: str, t: float) -> tuple[float, float]:
    """(dp(0, t)/dtheta, dp(L, t)/dtheta) of the given end pressures (0 at an end that
    owns its pressure, gives the flux or does not depend on theta), by the complex step
    of the condition's own :meth:`~artery_dae.ends.EndCondition.pressure`."""
    out = [0.0, 0.0]
    sides = (ends.left, ends.right)
    for side, field in end_places(ends, name):
        cond = sides[side]
        if cond.gives != "pressure" or cond.owns_pressure:
            continue
        value = getattr(cond, field) + 1j * COMPLEX_STEP
        out[side] = float(np.imag(replaced(cond, {field: value}).pressure(t)) / COMPLEX_STEP)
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
        One of :func:`model_parameter_names`.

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
    if not enters(model, name):
        return np.zeros(model.size)
    twin = complex_twin(model)
    value = parameter_values(model)[name] + 1j * COMPLEX_STEP
    twin.wall, twin.ends = placed(model, {name: value})
    F = twin.residual(t, np.asarray(y, dtype=complex), np.asarray(yp, dtype=complex),
                      np.empty(model.size, dtype=complex))
    return F.imag / COMPLEX_STEP
