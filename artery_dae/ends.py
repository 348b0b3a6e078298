"""The ends of the tube: the clamped wall and the fluid condition at x = 0 and x = L.

The wall is clamped at both ends (section 3 of the paper): R = 1, S(0) = 0,
S(L) = L_u, whatever the condition on the fluid (:data:`CLAMP`). The fluid
condition at each end is an :class:`EndCondition`, which gives the layout one of
two things (:attr:`EndCondition.gives`):

- the end pressure ("pressure"): a given function of t (:class:`PrescribedPressure`,
  (3.6), (3.7)), or one of the condition's own unknowns ("p"), fixed by the
  condition's own equations (:class:`ResistanceOutflow`: p(L) = p_out + R_out Q(L));
- the end flux Q = R^2 u ("flux"): the layout then owns the end pressure as an
  algebraic unknown and writes the equations of the end cell with the given flux
  (``docs/model.md``, "End conditions").

A condition may own unknowns, differential or algebraic, with as many equations
(:meth:`EndCondition.residual`) and their derivatives; they sit at its end of the
state vector y (the left one's first, the right one's last), so the Jacobian stays
banded. The layout takes what the condition gives without knowing its kind.

Each condition class declares its parameters (:attr:`EndCondition.PARAMETERS`,
:class:`~artery_dae.declare.Param`) and registers itself for the inlet and/or the
outlet (:func:`register`): the run specification, the config files and the flags
take the declared fields from :data:`INFLOWS` and :data:`OUTFLOWS`. A new condition
(a three-element Windkessel, say) is a new module with one subclass, registered by
importing it (``artery_dae/scenarios.py``).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np

from .checks import check_range
from .declare import Param

SIDES = ("left", "right")
#: The ends a forcing may be applied at, the paper's first.
ENDS = ("right", "left")
#: The forcing (3.7) p + eps sin(2 pi St t) of a forced end (the scenario's fields, and those
#: of the forced condition, :class:`PrescribedPressure` or the prescribed inflow).
FORCING_PARAMETERS: tuple[Param, ...] = (
    Param("eps", "forcing amplitude of (3.7), in (0, p_ref) at a forced pressure",
          low=0.0, low_open=True, dimension="pressure", sensitivity=True),
    Param("St", "Strouhal number of the forcing (3.7)", low=0.0, low_open=True,
          sensitivity=True),
)
#: The conditions at x = 0 and at x = L by name (the values of ``inflow``, ``outflow``),
#: filled by :func:`register`.
INFLOWS: dict[str, type[EndCondition]] = {}
OUTFLOWS: dict[str, type[EndCondition]] = {}


@dataclass(frozen=True)
class Clamp:
    """The clamped wall at the two ends: R = R_end there, S(0) = 0, S(L) = L_u."""

    R_end: float = 1.0

    def S_ends(self, L_u: float) -> tuple[float, float]:
        """S at x = 0 and x = L."""
        return 0.0, float(L_u)


#: The clamp of every run (the paper's): R = 1 at both ends.
CLAMP = Clamp()


def register(*, inflow: bool = False, outflow: bool = False) -> Callable[[type], type]:
    """Class decorator: the condition (its :attr:`EndCondition.kind`) becomes a choice of
    ``inflow`` (x = 0) and/or ``outflow`` (x = L)."""

    def decorate(cls: type) -> type:
        for wanted, table in ((inflow, INFLOWS), (outflow, OUTFLOWS)):
            if wanted:
                table[cls.kind] = cls
        return cls

    return decorate


class EndCondition:
    """The fluid condition at one end of the tube.

    Subclasses set :attr:`kind`, :attr:`gives` ("pressure" or "flux"),
    :attr:`unknowns` (names of the unknowns the condition owns; "p" is the end
    pressure, for a condition that gives the pressure), :attr:`differential` (which
    of them carry a time derivative) and :attr:`PARAMETERS` (the declared fields);
    they implement :meth:`value` and, if they own unknowns, :meth:`residual` and
    :meth:`derivatives`.
    """

    unknowns: ClassVar[tuple[str, ...]] = ()
    differential: ClassVar[tuple[bool, ...]] = ()
    kind: ClassVar[str] = ""
    #: What the condition gives the layout: the end "pressure" or the end "flux" R^2 u.
    gives: ClassVar[str] = "pressure"
    #: The declared fields (RunSpec fields, TOML keys, flags).
    PARAMETERS: ClassVar[tuple[Param, ...]] = ()

    @classmethod
    def from_options(cls, options: Mapping[str, Any], p_ref: float, eps: float = 0.0,
                     St: float = 1.0) -> EndCondition:
        """The condition from the declared fields' values (None: the declared fallback);
        ``eps``, ``St``: the forcing (3.7) when this end is forced (eps = 0 otherwise)."""
        fallbacks = {"p_ref": p_ref}
        kwargs = {}
        for p in cls.PARAMETERS:
            value = options.get(p.name)
            if value is None and p.fallback is not None:
                value = fallbacks[p.fallback]
            if value is not None:
                kwargs[p.argument] = value
        return cls(**kwargs)

    @property
    def size(self) -> int:
        """Number of unknowns (and equations) the condition owns."""
        return len(self.unknowns)

    @property
    def owns_pressure(self) -> bool:
        return "p" in self.unknowns

    def value(self, t: float, z: np.ndarray | None = None) -> float:
        """What the condition gives at time t (the end pressure or the end flux), from its
        own unknowns z."""
        raise NotImplementedError

    def pressure(self, t: float, z: np.ndarray | None = None) -> float:
        """The end pressure at time t, of a condition that gives the pressure."""
        return self.value(t, z)

    def value_rate(self, t: float, z: np.ndarray | None = None,
                   zp: np.ndarray | None = None) -> float:
        """d/dt of :meth:`value` at time t, from the unknowns z and their rates zp.

        The rate of the owned unknown "p" when the condition owns the end pressure; else a
        central difference of :meth:`value` in t (step 1e-6 (1 + |t|), error of order
        1e-12 times the third derivative: subclasses with a closed form override it).
        """
        if self.owns_pressure:
            return float(zp[self.unknowns.index("p")])
        h = 1e-6 * (1.0 + abs(t))
        return (self.value(t + h, z) - self.value(t - h, z)) / (2.0 * h)

    def pressure_rate(self, t: float, z: np.ndarray | None = None,
                      zp: np.ndarray | None = None) -> float:
        """dp/dt of the end pressure, of a condition that gives the pressure."""
        return self.value_rate(t, z, zp)

    def residual(self, t: float, z: np.ndarray, zp: np.ndarray, Q: float) -> np.ndarray:
        """The condition's equations at time t, given the flow rate Q = R^2 u at its end."""
        return np.empty(0)

    def derivatives(
        self, t: float, z: np.ndarray, zp: np.ndarray, Q: float
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(dG/dz, dG/dz', dG/dQ) of :meth:`residual`: shapes (k, k), (k, k), (k,)."""
        k = self.size
        return np.zeros((k, k)), np.zeros((k, k)), np.zeros(k)

    def guess(self, p_end: float, Q: float = 0.0) -> np.ndarray:
        """The unknowns at the start, from the tube's end pressure and end flux there (the
        consistent start solves for the algebraic ones; the differential ones are kept)."""
        return np.full(self.size, p_end)

    def steady_pressure(self, Q: float) -> float:
        """The end pressure of a steady flow Q through the condition (an outflow's; the
        start of a run with a prescribed inflow, ``artery_dae.problem``)."""
        raise NotImplementedError(f"{type(self).__name__} has no steady pressure")

    def to_dict(self) -> dict:
        return {"kind": self.kind}


def forcing(eps: Any, St: Any, t: float) -> Any:
    """eps sin(2 pi St t) of (3.7); 0.0 at eps = 0. eps, St may be complex (theta + i h) or
    arrays of them (a complex-step derivative): the same law, through numpy."""
    if isinstance(eps, float) and isinstance(St, float):
        return 0.0 if eps == 0.0 else eps * math.sin(2.0 * math.pi * St * t)
    return eps * np.sin(2.0 * math.pi * St * t)


def forcing_rate(eps: Any, St: Any, t: float) -> Any:
    """d/dt of :func:`forcing`: 2 pi St eps cos(2 pi St t)."""
    if isinstance(eps, float) and isinstance(St, float):
        if eps == 0.0:
            return 0.0
        omega = 2.0 * math.pi * St
        return eps * omega * math.cos(omega * t)
    omega = 2.0 * math.pi * St
    return eps * omega * np.cos(omega * t)


@register(inflow=True, outflow=True)
@dataclass(frozen=True)
class PrescribedPressure(EndCondition):
    """p(end, t) = p + eps sin(2 pi St t): (3.6) with eps = 0, (3.7) with eps > 0.

    Parameters
    ----------
    p : float
        The constant part (p_ref in the paper).
    eps, St : float
        Amplitude (>= 0) and Strouhal number (> 0) of the oscillation.
    """

    p: float
    eps: float = 0.0
    St: float = 1.0
    kind: ClassVar[str] = "pressure"

    def __post_init__(self) -> None:
        object.__setattr__(self, "p", check_range("p", self.p))
        object.__setattr__(self, "eps", check_range("eps", self.eps, 0.0))
        object.__setattr__(self, "St", check_range("St", self.St, 0.0, low_open=True))

    @classmethod
    def from_options(cls, options: Mapping[str, Any], p_ref: float, eps: float = 0.0,
                     St: float = 1.0) -> PrescribedPressure:
        return cls(p_ref, eps, St)

    def value(self, t: float, z: np.ndarray | None = None) -> float:
        return self.p + forcing(self.eps, self.St, t)

    def value_rate(self, t: float, z: np.ndarray | None = None,
                   zp: np.ndarray | None = None) -> float:
        """dp/dt = 2 pi St eps cos(2 pi St t) (0 in the relaxation, eps = 0)."""
        return forcing_rate(self.eps, self.St, t)

    def steady_pressure(self, Q: float) -> float:
        return self.p

    def to_dict(self) -> dict:
        return {"kind": self.kind, "p": self.p, "eps": self.eps, "St": self.St}


@register(outflow=True)
@dataclass(frozen=True)
class ResistanceOutflow(EndCondition):
    """A resistance at the outlet: p(L, t) = p_out + R_out Q(L, t), Q = R^2 u.

    Owns the end pressure as an algebraic unknown. With R_out = 0 it is the
    prescribed pressure p_out.

    Parameters
    ----------
    p_out : float
        Pressure beyond the resistance (venous side).
    R_out : float
        Resistance, >= 0 (nondimensional: pressure per flow rate Q).
    """

    p_out: float
    R_out: float
    kind: ClassVar[str] = "resistance"
    unknowns: ClassVar[tuple[str, ...]] = ("p",)
    differential: ClassVar[tuple[bool, ...]] = (False,)
    PARAMETERS: ClassVar[tuple[Param, ...]] = (
        Param("r_out", "outflow resistance, >= 0 (outflow resistance)", arg="R_out",
              required=True, low=0.0, dimension="pressure / flow rate", sensitivity=True),
        Param("p_out", "pressure beyond the outflow resistance (default p_ref)",
              fallback="p_ref", dimension="pressure"),
    )

    def __post_init__(self) -> None:
        object.__setattr__(self, "p_out", check_range("p_out", self.p_out))
        object.__setattr__(self, "R_out", check_range("R_out", self.R_out, 0.0))

    def value(self, t: float, z: np.ndarray) -> float:
        return z[0] if np.iscomplexobj(z) else float(z[0])

    def steady_pressure(self, Q: float) -> float:
        return self.p_out + self.R_out * Q

    def residual(self, t: float, z: np.ndarray, zp: np.ndarray, Q: float) -> np.ndarray:
        return np.array([z[0] - self.p_out - self.R_out * Q])

    def derivatives(self, t, z, zp, Q):
        return np.ones((1, 1)), np.zeros((1, 1)), np.array([-self.R_out])

    def to_dict(self) -> dict:
        return {"kind": self.kind, "p_out": self.p_out, "R_out": self.R_out}


@dataclass(frozen=True)
class Ends:
    """The conditions at x = 0 and x = L, and the clamp of the wall.

    Attributes
    ----------
    left, right : EndCondition
    clamp : Clamp
    """

    left: EndCondition
    right: EndCondition
    clamp: Clamp = CLAMP

    def __post_init__(self) -> None:
        for side in SIDES:
            if not isinstance(getattr(self, side), EndCondition):
                raise ValueError(
                    f"{side} = {getattr(self, side)!r:.80} is not an EndCondition; "
                    "admissible: an EndCondition (artery_dae.ends)"
                )

    @property
    def sizes(self) -> tuple[int, int]:
        """Unknowns owned at the left and at the right end."""
        return self.left.size, self.right.size

    @property
    def gives(self) -> tuple[str, str]:
        """What the left and the right condition give ("pressure" or "flux")."""
        return self.left.gives, self.right.gives

    @property
    def prescribed(self) -> bool:
        """True when neither end owns an unknown and both give the pressure (both pressures
        are given functions of t)."""
        return self.sizes == (0, 0) and self.gives == ("pressure", "pressure")

    def __call__(self, t: float) -> tuple[float, float]:
        """(p(0, t), p(L, t)) when both are prescribed."""
        if not self.prescribed:
            raise ValueError("the end pressures are unknowns of the state; use pressures(t, y)")
        return self.left.pressure(t, None), self.right.pressure(t, None)

    def to_dict(self) -> dict:
        return {"left": self.left.to_dict(), "right": self.right.to_dict(),
                "R_end": self.clamp.R_end}


def EndPressures(p_left: float, p_right: float, eps: float = 0.0, St: float = 1.0,  # noqa: N802
                 end: str = "right") -> Ends:
    """Both end pressures prescribed: p(0) = p_left, p(L) = p_right, plus the oscillation
    eps sin(2 pi St t) of (3.7) at ``end`` when eps > 0 (eps = 0: relaxation, (3.6)).

    Raises
    ------
    ValueError
        A bad pressure, amplitude, Strouhal number or end.
    """
    p_left = check_range("p_left", p_left)
    p_right = check_range("p_right", p_right)
    if end not in ENDS:
        raise ValueError(f"end = {end!r} is not known; admissible: {', '.join(ENDS)}")
    forced = {side: (eps if side == end else 0.0) for side in SIDES}
    return Ends(PrescribedPressure(p_left, forced["left"], St),
                PrescribedPressure(p_right, forced["right"], St))
