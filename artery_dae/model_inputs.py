"""What the semi-discrete models read of their inputs: the physics, the grid, the ends.

Protocols of the attributes :mod:`artery_dae.model`, :mod:`artery_dae.layouts` and
:mod:`artery_dae.model_parameters` read (:class:`~artery_dae.params.PhysicalParameters`,
:class:`~artery_dae.params.GridParameters` and :class:`~artery_dae.ends.Ends` are such
inputs), so that those modules name them without importing the classes for their
annotations only. This module imports none of the package.
"""

from __future__ import annotations

from typing import Any, Protocol

import numpy as np


class TubeGeometry(Protocol):
    """What a model reads of the undeformed tube (a :class:`~artery_dae.geometry.Geometry`
    is one)."""

    #: Its name ("uniform", "taper").
    kind: str
    #: Whether R_u(x) is constant.
    uniform: bool

    @property
    def clamp_radii(self) -> tuple[float, float]:
        """R_u at x = 0 and x = L, where the wall is clamped."""
        ...

    def radius(self, x: np.ndarray) -> np.ndarray:
        """R_u at the positions x (nondimensional)."""
        ...


class ModelWall(Protocol):
    """What the models' construction and their parameter methods read of a wall law (a
    :class:`~artery_dae.walls.WallLaw` is one): its family and whether it is viscous, and
    its declared constants (its class's ``PARAMETERS``, read and replaced by name:
    :func:`artery_dae.model_parameters.declared`). The layouts' residuals call its
    tensions and pressure (the interface of :class:`~artery_dae.walls.WallLaw`)."""

    #: "membrane" or "tube": which model class of a layout takes the law.
    family: str

    @property
    def viscous(self) -> bool:
        """Whether the law has a viscous part (gamma > 0)."""
        ...


class ModelPhysics(Protocol):
    """What the models read and set of the physical parameters (a
    :class:`~artery_dae.params.PhysicalParameters` is one)."""

    L: float
    L_u: float | None
    Re: float | None
    zeta: float
    gamma: float
    p_ref: float

    @property
    def geometry(self) -> TubeGeometry:
        """The undeformed tube."""
        ...

    @property
    def wall_law(self) -> ModelWall:
        """The wall law of these parameters."""
        ...

    def replace(self, **changes: Any) -> ModelPhysics:
        """A copy with some fields changed (validated again)."""
        ...


class ModelGrid(Protocol):
    """What the models read of the grid (a :class:`~artery_dae.params.GridParameters` is
    one)."""

    #: Number of cells.
    n: int
    #: The layout's name (:data:`artery_dae.layouts.LAYOUTS`).
    layout: str


class ModelEnds(Protocol):
    """What the models read of their end conditions (an :class:`~artery_dae.ends.Ends` is
    one): the condition at each end (an :class:`~artery_dae.ends.EndCondition`, whose
    residual, rates and guesses the model calls) and the clamp."""

    left: Any
    right: Any
    clamp: Any

    @property
    def sizes(self) -> tuple[int, int]:
        """The number of unknowns each condition owns."""
        ...

    @property
    def gives(self) -> tuple[str, str]:
        """What each condition gives the layout ("pressure" or "flux")."""
        ...
