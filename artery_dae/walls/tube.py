"""The tube law: the pressure as a function of the radius, a wall of the "tube" family.

    p = p_ref + beta (R / R_u - 1) + gamma R_t / R_u

the elastic law of the 1D literature, P = P_d + beta' (sqrt(A) - sqrt(A_d)), written in
the radius (A = pi R^2, A_d = pi R_u^2 at P_d = p_ref: beta = beta' sqrt(pi) R_u), with
a Kelvin-Voigt term gamma R_t / R_u (gamma = 0: elastic). Unlike a membrane law it has
no axial equation and no S: the wall's only unknown is R, free at the ends
(``docs/model.md``, "Wall families"). Linearised about R = R_u = 1 at rest, with the
fluid's (M), (C), its waves travel at c0 = sqrt(beta / 2) with the characteristic
impedance p' / Q' = c0.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np

from ..checks import check_range, shown
from ..declare import Param
from .base import WallLaw, check_gamma

_GAMMA = next(p for p in WallLaw.PARAMETERS if p.name == "gamma")


@dataclass(frozen=True)
class TubeLaw:
    """p = p_ref + beta (R / R_u - 1) + gamma R_t / R_u (see the module).

    Parameters
    ----------
    beta : float
        Stiffness, > 0 (a pressure: dp/d(R / R_u)).
    gamma : float
        Wall viscosity: 0 (elastic) or at least :data:`GAMMA_MIN_POSITIVE`.
    p_ref : float
        The pressure at R = R_u.
    """

    beta: float
    gamma: float
    p_ref: float
    name: ClassVar[str] = "tube"
    family: ClassVar[str] = "tube"
    #: p_ref is the pressure at R = R_u, any value >= 0 (the benchmark's single pulse
    #: has P_d = 0; :attr:`artery_dae.walls.base.WallLaw.P_REF_POSITIVE`).
    P_REF_POSITIVE: ClassVar[bool] = False
    PARAMETERS: ClassVar[tuple[Param, ...]] = (
        Param("beta", "stiffness beta of the tube law p = p_ref + beta (R / R_u - 1) + "
              "gamma R_t / R_u (wall tube)", low=0.0, low_open=True, dimension="pressure",
              sensitivity=True),
        _GAMMA,
    )

    def __post_init__(self) -> None:
        object.__setattr__(self, "beta", check_range("beta", self.beta, 0.0, low_open=True))
        object.__setattr__(self, "gamma", check_gamma(self.gamma))
        object.__setattr__(self, "p_ref", check_range("p_ref", self.p_ref, 0.0))

    @classmethod
    def from_parameters(cls, physics: Any) -> TubeLaw:
        """The law with beta, gamma and p_ref of ``physics``.

        Raises
        ------
        ValueError
            beta not set (it has no default), or a constant out of range.
        """
        beta = getattr(physics, "beta", None)
        if beta is None:
            raise ValueError(f"beta = {shown(beta)} is not set; admissible: finite numbers "
                             "in (0, inf) with wall = 'tube'")
        return cls(beta=beta, gamma=physics.gamma, p_ref=physics.p_ref)

    @property
    def viscous(self) -> bool:
        """True when gamma > 0: R_t enters the law."""
        return self.gamma > 0.0

    @property
    def wave_speed(self) -> float:
        """c0 = sqrt(beta / 2): the linear waves' speed about R = R_u at p = p_ref
        (c0^2 = (R / 2) dp/dR at R = R_u)."""
        return math.sqrt(0.5 * self.beta)

    def natural_frequency(self, L: float) -> float:
        """c0 / (2 L), the frequency of the tube's lowest mode between two reflecting ends
        (oscillations per unit time; the run's sampling check reads it)."""
        return self.wave_speed / (2.0 * L)

    def pressure(self, R: Any, R_t: Any, inv_R_u: Any) -> np.ndarray:
        """p of the law at radius R, rate R_t, with 1 / R_u given."""
        return self.p_ref + self.beta * (R * inv_R_u - 1.0) + self.gamma * (R_t * inv_R_u)

    def pressure_derivatives(self, inv_R_u: Any) -> tuple[np.ndarray, np.ndarray]:
        """(dp/dR, dp/dR_t) = (beta / R_u, gamma / R_u)."""
        return self.beta * inv_R_u, self.gamma * inv_R_u

    def parameter_derivative(self, R: Any, R_t: Any, inv_R_u: Any, name: str) -> np.ndarray:
        """dp/dtheta for theta = beta (R / R_u - 1) or gamma (R_t / R_u).

        Raises
        ------
        ValueError
            ``name`` is not beta or gamma.
        """
        if name == "beta":
            return R * inv_R_u - 1.0
        if name == "gamma":
            return R_t * inv_R_u
        raise ValueError(f"name = {name!r} is not a constant of the tube law; admissible: "
                         "beta, gamma")
