"""The wall-law interface: elastic tensions (2.2) of a law, and the viscous part of (2.3).

A wall law gives the tensions of the membrane as functions of the stretches
lambda1 (meridional) and lambda2 (circumferential) and of their rates:

    T1 = T1e(lambda1, lambda2) + T1v(lambda1_t, lambda2_t)                   (2.3)
    T2 = T2e(lambda1, lambda2) + T2v(lambda1_t, lambda2_t)

The elastic part T_ke is the law's own (a subclass's :meth:`WallLaw.tensions`
and :meth:`WallLaw.tensions_and_derivatives`); the viscous part is the
paper's Kelvin-Voigt term, the same for every law and defined here:

    T1v = gamma (lambda1_t + lambda2_t / 2),  T2v = gamma (lambda2_t + lambda1_t / 2),

with the constant derivatives dT1v/dl1t = dT2v/dl2t = gamma and
dT1v/dl2t = dT2v/dl1t = gamma / 2.  Tensions are per unit length of the
deformed wall, nondimensional like everything else (``docs/model.md``).

All methods are vectorised over numpy arrays of stretches and rates and add
no Python-level work per point: the residual calls them about 10^4 times per
run.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass, field
from typing import Any, ClassVar, NamedTuple

import numpy as np

from ..checks import check_bool, check_finite, check_range, shown
from ..declare import Param

#: The wall parameters the paper calls physically admissible (section 4): 5 <= c <= 1000.
C_ADMISSIBLE_MIN = 5.0
C_ADMISSIBLE_MAX = 1000.0
#: Smallest positive wall viscosity. The rate equation of S scales as 1 / gamma: below
#: this the consistent start is singular in floating point and IDA fails on its inputs
#: (found by the property tests at gamma ~ 1e-174 and below); gamma = 0 is the elastic wall.
GAMMA_MIN_POSITIVE = 1e-12


def stretches(value: Any) -> np.ndarray:
    """``value`` as a float array, or as a complex one if it is complex (the
    complex-step derivatives of the sensitivities evaluate the laws at complex stretches)."""
    a = np.asarray(value)
    return a if np.iscomplexobj(a) else a.astype(float, copy=False)


class Tensions(NamedTuple):
    """Elastic tensions and their partial derivatives with respect to the stretches."""

    T1e: np.ndarray
    T2e: np.ndarray
    dT1e_dlambda1: np.ndarray
    dT1e_dlambda2: np.ndarray
    dT2e_dlambda1: np.ndarray
    dT2e_dlambda2: np.ndarray


def check_c(value: Any, allow_inadmissible_c: bool = False) -> float:
    """Validate the wall parameter c: > 0, and in the paper's [5, 1000] unless allowed.

    Raises
    ------
    ValueError
        Naming c, its value and the admissible range.
    """
    c = check_range("c", value, 0.0, low_open=True)
    if not C_ADMISSIBLE_MIN <= c <= C_ADMISSIBLE_MAX and not allow_inadmissible_c:
        side = "below" if c < C_ADMISSIBLE_MIN else "above"
        raise ValueError(
            f"c = {shown(value)} is {side} the paper's admissible range; admissible: "
            f"[{C_ADMISSIBLE_MIN:g}, {C_ADMISSIBLE_MAX:g}] (allow_inadmissible_c=True, or "
            "--allow-inadmissible-c, accepts any c > 0)"
        )
    return c


def check_gamma(value: Any) -> float:
    """Validate the wall viscosity gamma of (2.3): 0 or at least :data:`GAMMA_MIN_POSITIVE`.

    Raises
    ------
    ValueError
        Naming gamma, its value and the admissible range.
    """
    admissible = f"0 or finite numbers in [{GAMMA_MIN_POSITIVE:g}, inf)"
    gamma = check_finite("gamma", value, admissible)
    if gamma < 0.0 or 0.0 < gamma < GAMMA_MIN_POSITIVE:
        raise ValueError(f"gamma = {shown(value)} is out of range; admissible: {admissible} "
                         "(use 0 for a purely elastic wall)")
    return gamma


@dataclass(frozen=True)
class WallLaw(ABC):
    """A wall law: elastic tensions T1e, T2e (2.2) of a subclass plus Kelvin-Voigt viscosity.

    Parameters
    ----------
    c : float
        Stiffness scale of the law (the c of w = c (e^Q - 1), section 2), in
        the paper's admissible [5, 1000] unless ``allow_inadmissible_c``.
    gamma : float
        Wall viscosity of (2.3): 0 (purely elastic wall) or at least
        :data:`GAMMA_MIN_POSITIVE`.
    c1, c3 : float
        Material constants of the law (section 2), c1 > 0 and c3 >= 0.
    allow_inadmissible_c : bool
        Accept any c > 0.

    Raises
    ------
    ValueError
        A parameter out of its range, naming it, its value and the range.

    Notes
    -----
    Subclasses set ``name`` (their key in :data:`artery_dae.walls.WALL_LAWS`)
    and define :meth:`tensions` and :meth:`tensions_and_derivatives`. The
    object is immutable and may be shared by any number of models.
    """

    c: float
    gamma: float
    c1: float
    c3: float
    allow_inadmissible_c: bool = field(default=False, compare=False)

    #: The law's key in :data:`artery_dae.walls.WALL_LAWS`.
    name: ClassVar[str] = ""
    #: The wall family: "membrane" (unknowns R and S, the equilibria (X), (P) (3.5),
    #: clamped ends). The layouts assemble a family's equations (``docs/model.md``).
    family: ClassVar[str] = "membrane"
    #: Whether the reference pressure p_ref must be > 0 with this law: a membrane is
    #: inflated by p_ref to its radius at the ends (T2e / R = p_ref), so p_ref = 0 leaves
    #: it slack; a tube law's p_ref is only the pressure at R = R_u and may be 0.
    P_REF_POSITIVE: ClassVar[bool] = True
    #: The law's declared constants (its fields and the PhysicalParameters fields of the
    #: same names; RunSpec fields, flags): a constant that some law does not declare is
    #: refused with it (``spec.py``); a sensitivity may be taken to those so flagged, and
    #: its dF/dtheta is the complex step of the law's own code
    #: (:mod:`artery_dae.model_parameters`), so that a law's new constant needs its
    #: declaration only.
    PARAMETERS: ClassVar[tuple[Param, ...]] = (
        Param("c", "wall parameter c of w = c (e^Q - 1)", low=0.0, low_open=True,
              dimension="tension", sensitivity=True),
        Param("c1", "constant c1 of the exponent Q", low=0.0, low_open=True,
              sensitivity=True),
        Param("c3", "constant c3 of the exponent Q", low=0.0, sensitivity=True),
        Param("gamma", "wall viscosity gamma of (2.3)", low=0.0, dimension="tension time",
              sensitivity=True),
    )

    @classmethod
    def from_parameters(cls, physics: Any) -> WallLaw:
        """The law with the constants of ``physics`` (the physical parameters)."""
        return cls(c=physics.c, gamma=physics.gamma, c1=physics.c1, c3=physics.c3,
                   allow_inadmissible_c=physics.allow_inadmissible_c)

    def __post_init__(self) -> None:
        check_bool("allow_inadmissible_c", self.allow_inadmissible_c)
        object.__setattr__(self, "c", check_c(self.c, self.allow_inadmissible_c))
        object.__setattr__(self, "gamma", check_gamma(self.gamma))
        object.__setattr__(self, "c1", check_range("c1", self.c1, 0.0, low_open=True))
        object.__setattr__(self, "c3", check_range("c3", self.c3, 0.0))

    # ------------------------------------------------------------- elastic part
    @abstractmethod
    def tensions(self, lambda1: Any, lambda2: Any) -> tuple[np.ndarray, np.ndarray]:
        """Elastic tensions (T1e, T2e) of eq. (2.2) at the stretches (lambda1, lambda2)."""

    @abstractmethod
    def tensions_and_derivatives(self, lambda1: Any, lambda2: Any) -> Tensions:
        """Elastic tensions and their four partial derivatives dT_ke / dlambda_j."""

    #: The law's constants with respect to which :meth:`parameter_derivatives` differentiates.
    CONSTANTS: ClassVar[tuple[str, ...]] = ("c", "c1", "c3")

    def parameter_derivatives(
        self, lambda1: Any, lambda2: Any, name: str
    ) -> tuple[np.ndarray, np.ndarray]:
        """(dT1e/dtheta, dT2e/dtheta) of the elastic tensions (2.2) for theta = c, c1 or c3.

        Every law is linear in its scale c (dT/dc = T / c, exact); c1 and c3 are the
        subclass's (:meth:`_constant_derivatives`). The viscous part of (2.3) depends on
        gamma only (dT1v/dgamma = lambda1_t + lambda2_t / 2, ...).

        Raises
        ------
        ValueError
            ``name`` not one of :attr:`CONSTANTS`.
        """
        if name == "c":
            T1, T2 = self.tensions(lambda1, lambda2)
            return T1 / self.c, T2 / self.c
        if name in ("c1", "c3"):
            return self._constant_derivatives(np.asarray(lambda1, dtype=float),
                                              np.asarray(lambda2, dtype=float), name)
        raise ValueError(f"name = {name!r} is not a constant of the wall law; admissible: "
                         f"{', '.join(self.CONSTANTS)}")

    def _constant_derivatives(
        self, lambda1: np.ndarray, lambda2: np.ndarray, name: str
    ) -> tuple[np.ndarray, np.ndarray]:
        """(dT1e/dtheta, dT2e/dtheta) for theta = c1 or c3 (a subclass's closed form)."""
        raise NotImplementedError

    # ------------------------------------------------------------- viscous part
    @property
    def viscous(self) -> bool:
        """True when the wall is viscoelastic (gamma > 0): the rates enter (2.3)."""
        gamma = self.gamma
        if isinstance(gamma, float):
            return gamma > 0.0
        # A complex gamma + i h (or an array of them) in a complex-step derivative.
        return bool(np.all(np.real(gamma) > 0.0))

    @property
    def dT1v_dlambda1t(self) -> float:
        """dT1v / dlambda1_t = gamma (2.3)."""
        return self.gamma

    @property
    def dT1v_dlambda2t(self) -> float:
        """dT1v / dlambda2_t = gamma / 2 (2.3)."""
        return 0.5 * self.gamma

    @property
    def dT2v_dlambda1t(self) -> float:
        """dT2v / dlambda1_t = gamma / 2 (2.3)."""
        return 0.5 * self.gamma

    @property
    def dT2v_dlambda2t(self) -> float:
        """dT2v / dlambda2_t = gamma (2.3)."""
        return self.gamma

    def viscous_T1(self, lambda1_t: Any, lambda2_t: Any) -> np.ndarray:
        """Viscous part of T1 in (2.3): gamma (lambda1_t + lambda2_t / 2)."""
        return self.gamma * lambda1_t + (0.5 * self.gamma) * lambda2_t

    def viscous_T2(self, lambda1_t: Any, lambda2_t: Any) -> np.ndarray:
        """Viscous part of T2 in (2.3): gamma (lambda2_t + lambda1_t / 2)."""
        return self.gamma * lambda2_t + (0.5 * self.gamma) * lambda1_t

    def viscous_tensions(self, lambda1_t: Any, lambda2_t: Any) -> tuple[np.ndarray, np.ndarray]:
        """Viscous parts (T1v, T2v) of (2.3) at the strain rates (1/time)."""
        return self.viscous_T1(lambda1_t, lambda2_t), self.viscous_T2(lambda1_t, lambda2_t)

    def add_viscous_tensions(
        self, T1: np.ndarray, T2: np.ndarray, lambda1_t: np.ndarray, lambda2_t: np.ndarray
    ) -> None:
        """T1 += T1v, T2 += T2v in place (2.3): elastic arrays made viscoelastic, no copies."""
        T1 += self.viscous_T1(lambda1_t, lambda2_t)
        T2 += self.viscous_T2(lambda1_t, lambda2_t)
