"""Wall laws: the elastic tensions (2.2) of the membrane plus the viscous part of (2.3).

:class:`WallLaw` (``base.py``) is the interface the layouts, the reference
BVP and the mode analysis call; each law is a subclass in its own module,
registered in :data:`WALL_LAWS` under the name ``PhysicalParameters(wall=...)``
selects. ``docs/model.md``, section "Wall laws", gives their equations.

Each law belongs to a family (:attr:`WallLaw.family`): the membrane's laws give the
tensions (2.2), (2.3); the layouts assemble each family's unknowns and equations. Each
law declares its constants (``PARAMETERS``, :class:`~artery_dae.declare.Param`); the
physical parameters, the run specification and the flags take them from
:data:`WALL_LAWS` (:func:`wall_parameters`).

This package imports nothing of artery_dae but :mod:`artery_dae.checks` and
:mod:`artery_dae.declare`, so that :mod:`artery_dae.params` can build the law of its
parameters.
"""

from __future__ import annotations

from typing import Any, Protocol

from ..declare import Param, merge
from .base import (
    C_ADMISSIBLE_MAX,
    C_ADMISSIBLE_MIN,
    GAMMA_MIN_POSITIVE,
    Tensions,
    WallLaw,
    check_c,
    check_gamma,
)
from .exponential import ExponentialWall
from .linear import LinearWall
from .tube import TubeLaw

#: name -> wall-law class; the default first.
WALL_LAWS: dict[str, type[Any]] = {
    "exponential": ExponentialWall,
    "linear": LinearWall,
    "tube": TubeLaw,
}


def wall_parameters() -> dict[str, Param]:
    """The declared constants of every registered law, by name, each once."""
    return merge({f"wall {name!r}": cls.PARAMETERS for name, cls in WALL_LAWS.items()})


def wall_users(name: str) -> list[str]:
    """The laws that declare constant ``name`` (``c`` -> exponential, linear)."""
    return [law for law, cls in WALL_LAWS.items()
            if any(p.name == name for p in cls.PARAMETERS)]


def wall_class(wall: object) -> type[Any]:
    """The class of the wall law named ``wall`` (a key of :data:`WALL_LAWS`).

    Raises
    ------
    ValueError
        ``wall`` is not the name of a law, naming the admissible ones.
    """
    if not isinstance(wall, str) or wall not in WALL_LAWS:
        raise ValueError(
            f"wall = {wall!r:.80} is not known; admissible: {', '.join(WALL_LAWS)}"
        )
    return WALL_LAWS[wall]


class WallParameters(Protocol):
    """What :func:`make_wall` reads (:class:`~artery_dae.params.PhysicalParameters` is one;
    a protocol, since the parameters import this package)."""

    wall: str
    c: float
    gamma: float
    c1: float
    c3: float
    allow_inadmissible_c: bool


def make_wall(physics: WallParameters) -> Any:
    """The wall law of ``physics``: its ``wall`` name with the constants it declares.

    Raises
    ------
    ValueError
        Unknown law, or a parameter out of the law's range.
    """
    return wall_class(physics.wall).from_parameters(physics)


__all__ = ["C_ADMISSIBLE_MAX", "C_ADMISSIBLE_MIN", "ExponentialWall", "GAMMA_MIN_POSITIVE",
           "LinearWall", "Tensions", "WALL_LAWS", "WallLaw", "WallParameters", "check_c",
           "check_gamma", "make_wall", "wall_class", "wall_parameters", "wall_users"]
