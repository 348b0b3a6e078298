"""The fluid's friction: the momentum loss f of (3.2) and the wall shear tau of (3.3).

With the axial velocity profile u(r) proportional to 1 - (r / R)^zeta across the
section (zeta = 2: Poiseuille, the paper's), the cross-section mean u gives the wall
shear and the friction per unit volume

    tau = -(zeta + 2) u / (Re R),      f = 2 tau / R = -2 (zeta + 2) u / (Re R^2),

zeta = 2 being the paper's tau = -4 u / (Re R) (3.3) and f = -8 u / (Re R^2) (3.2).
:class:`Friction` gives their coefficients and the pointwise values with their
partial derivatives; both layouts assemble (M) and (X) from them. Re = None is the
inviscid fluid (both vanish).
"""

from __future__ import annotations

import numpy as np


class Friction:
    """f and tau of a fluid of Reynolds number Re with the profile exponent zeta.

    Parameters
    ----------
    Re : float or None
        Reynolds number; None: inviscid (f = tau = 0).
    zeta : float
        Exponent of the velocity profile, > 0 (2: Poiseuille).

    Attributes
    ----------
    inv_Re : float
        1 / Re (0 for the inviscid fluid).
    k_force : float
        2 (zeta + 2) / Re: -f = k_force u / R^2 (8 / Re at zeta = 2).
    k_shear : float
        (zeta + 2) / Re: -tau R = k_shear u (4 / Re at zeta = 2).
    """

    def __init__(self, Re: float | None, zeta: float = 2.0) -> None:
        self.inv_Re = 0.0 if Re is None else 1.0 / Re
        self.zeta = float(zeta)
        self.k_force = (2.0 * (self.zeta + 2.0)) * self.inv_Re
        self.k_shear = (self.zeta + 2.0) * self.inv_Re

    def loss(self, u: np.ndarray, R: np.ndarray) -> np.ndarray:
        """-f = k_force u / R^2, the friction term of (M) (3.1)."""
        return self.k_force * u / (R * R)

    def loss_derivatives(self, u: np.ndarray, R: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(d(-f)/du, d(-f)/dR) = (k_force / R^2, -2 k_force u / R^3)."""
        return self.k_force / (R * R), -2.0 * self.k_force * u / R**3
