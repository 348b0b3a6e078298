"""The undeformed tube: its radius R_u(x), the clamp radii and the meridian's length.

A :class:`Geometry` gives the layouts R_u at the nodes and at the midpoints (and its
slope dR_u/dx), the radii at which a membrane is clamped at x = 0 and x = L, and the
undeformed length of the meridian, the default of S(L) = L_u. The wall laws read
R_u through the circumferential stretch lambda2 = R / R_u(x) (2.1) or the tube law
(``docs/model.md``, "Geometry"). R_u does not depend on the unknowns, so its partial
derivatives with respect to them are zero: what the layouts differentiate is the
stretches, at fixed R_u(x).

:class:`Uniform` is the paper's straight tube: R_u constant, clamped at R = 1 at both
ends whatever R_u is. A geometry declares its fields (:attr:`Geometry.PARAMETERS`,
:class:`~artery_dae.declare.Param`) and registers itself (:func:`register`); the
physical parameters, the run specification, the TOML keys and the flags take the
declared fields from :data:`GEOMETRIES`, and a geometry applies when its field is set
(:func:`geometry_of`). A new geometry (a taper, say) is a new module with one
subclass, registered by importing it (``artery_dae/params.py``).

This module imports nothing of artery_dae but :mod:`artery_dae.declare`, so that the
parameters can build the geometry of their values.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, ClassVar

import numpy as np

from .declare import Param

#: name -> geometry class, filled by :func:`register`; the default first.
GEOMETRIES: dict[str, type[Geometry]] = {}


def register(cls: type) -> type:
    """Class decorator: the geometry becomes one of :data:`GEOMETRIES` (under its kind)."""
    GEOMETRIES[cls.kind] = cls
    return cls


class Geometry:
    """The undeformed tube of length L.

    Subclasses set :attr:`kind` and :attr:`PARAMETERS` (the declared fields; the
    geometry applies when its first field is set) and define :meth:`radius`,
    :meth:`slope` and :attr:`clamp_radii`.
    """

    kind: ClassVar[str] = ""
    #: The declared fields (physical parameters, RunSpec fields, TOML keys, flags).
    PARAMETERS: ClassVar[tuple[Param, ...]] = ()
    #: True when R_u is one constant (the layouts that refuse other geometries read it).
    uniform: ClassVar[bool] = False

    def __init__(self, L: float) -> None:
        self.L = float(L)

    def radius(self, x: np.ndarray) -> np.ndarray:
        """R_u at the positions x (the tube's length units)."""
        raise NotImplementedError

    def slope(self, x: np.ndarray) -> np.ndarray:
        """dR_u/dx at the positions x."""
        raise NotImplementedError

    @property
    def clamp_radii(self) -> tuple[float, float]:
        """The radii at which a clamped wall is held at x = 0 and at x = L."""
        raise NotImplementedError

    def meridian_length(self) -> float:
        """The undeformed length of the meridian (the default of S(L) = L_u): S is the
        undeformed arc length along it, so that the undeformed tube is stress-free."""
        raise NotImplementedError

    def to_dict(self) -> dict[str, Any]:
        return {"kind": self.kind}


@register
class Uniform(Geometry):
    """The paper's straight tube: R_u constant; the clamp holds R = 1 at both ends
    whatever R_u is (R_u != 1 is a pre-stretch lambda2 = 1 / R_u there)."""

    kind: ClassVar[str] = "uniform"
    uniform: ClassVar[bool] = True

    def __init__(self, L: float, R_u: float = 1.0) -> None:
        super().__init__(L)
        self.R_u = float(R_u)

    def radius(self, x: np.ndarray) -> np.ndarray:
        return np.full(np.shape(x), self.R_u)

    def slope(self, x: np.ndarray) -> np.ndarray:
        return np.zeros(np.shape(x))

    @property
    def clamp_radii(self) -> tuple[float, float]:
        return 1.0, 1.0

    def meridian_length(self) -> float:
        return self.L

    def to_dict(self) -> dict[str, Any]:
        return {"kind": self.kind, "R_u": self.R_u}


def geometry_parameters() -> dict[str, Param]:
    """The declared fields of every registered geometry, by name."""
    return {p.name: p for cls in GEOMETRIES.values() for p in cls.PARAMETERS}


def geometry_of(values: Callable[[str], Any], L: float, R_u: float) -> Geometry:
    """The geometry whose declared field is set (``values(name)`` not None), built from its
    fields' values (validated by the declarations), or the uniform tube of R_u.

    Raises
    ------
    ValueError
        Fields of two geometries set, or a field's value out of its range.
    """
    chosen = [cls for cls in GEOMETRIES.values()
              if cls.PARAMETERS and values(cls.PARAMETERS[0].name) is not None]
    if len(chosen) > 1:
        names = [cls.PARAMETERS[0].name for cls in chosen]
        raise ValueError(f"{names[0]} = {values(names[0])!r} is given with {names[1]} = "
                         f"{values(names[1])!r}; admissible: one geometry")
    if not chosen:
        return Uniform(L, R_u)
    cls = chosen[0]
    kwargs = {p.argument: p.check(values(p.name)) for p in cls.PARAMETERS
              if values(p.name) is not None}
    if R_u != 1.0:
        raise ValueError(f"R_u = {R_u!r} is the uniform tube's radius, not used with "
                         f"{cls.PARAMETERS[0].name}; admissible: R_u at its default 1.0")
    return cls(L, **kwargs)


__all__ = ["GEOMETRIES", "Geometry", "Uniform", "geometry_of", "geometry_parameters",
           "register"]
