"""The paper's exponential wall law (section 2).

Strain energy per unit undeformed area, with the Green strains E_k:

    w = c (e^Q - 1),  Q = c1 (E1^2 + E2^2) + 2 c3 E1 E2,  E_k = (lambda_k^2 - 1) / 2,

and the elastic tensions of eq. (2.2)

    T1e = (1 / lambda2) dw/dlambda1 = (lambda1 / lambda2) c e^Q (2 c1 E1 + 2 c3 E2)
    T2e = (1 / lambda1) dw/dlambda2 = (lambda2 / lambda1) c e^Q (2 c1 E2 + 2 c3 E1).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np

from .base import Tensions, WallLaw, stretches


@dataclass(frozen=True)
class ExponentialWall(WallLaw):
    """The paper's law w = c (e^Q - 1) (section 2, eq. (2.2)); see :class:`WallLaw`."""

    name: ClassVar[str] = "exponential"

    def strain_energy(self, lambda1: Any, lambda2: Any) -> np.ndarray:
        """Strain energy per unit area w(lambda1, lambda2) = c (e^Q - 1), section 2."""
        E1 = 0.5 * (np.asarray(lambda1) ** 2 - 1.0)
        E2 = 0.5 * (np.asarray(lambda2) ** 2 - 1.0)
        Q = self.c1 * (E1 * E1 + E2 * E2) + 2.0 * self.c3 * E1 * E2
        return self.c * np.expm1(Q)

    def tensions(self, lambda1: Any, lambda2: Any) -> tuple[np.ndarray, np.ndarray]:
        """Elastic tensions T1e, T2e of eq. (2.2) (meridional, circumferential).

        Uses Q = E1 a1 + E2 a2 with a1 = c1 E1 + c3 E2, a2 = c1 E2 + c3 E1 (so that
        T1e = 2 c e^Q a1 lambda1 / lambda2): fewer array operations on the hot path.
        """
        c1, c3 = self.c1, self.c3
        l1 = stretches(lambda1)
        l2 = stretches(lambda2)
        E1 = l1 * l1 * 0.5 - 0.5
        E2 = l2 * l2 * 0.5 - 0.5
        a1 = c1 * E1 + c3 * E2
        a2 = c1 * E2 + c3 * E1
        f = np.exp(E1 * a1 + E2 * a2) * (2.0 * self.c)
        ratio = l1 / l2
        return f * a1 * ratio, f * a2 / ratio

    def tensions_and_derivatives(self, lambda1: Any, lambda2: Any) -> Tensions:
        """Elastic tensions and their four partial derivatives, in closed form.

        With A1 = dQ/dE1 = 2 (c1 E1 + c3 E2), A2 = dQ/dE2 = 2 (c1 E2 + c3 E1) and
        dQ/dlambda_k = A_k lambda_k:

            dT1e/dl1 = c e^Q (A1^2 l1^2 + 2 c1 l1^2 + A1) / l2
            dT1e/dl2 = c e^Q l1 (A1 A2 + 2 c3 - A1 / l2^2)
            dT2e/dl1 = c e^Q l2 (A1 A2 + 2 c3 - A2 / l1^2)
            dT2e/dl2 = c e^Q (A2^2 l2^2 + 2 c1 l2^2 + A2) / l1
        """
        c1, c3 = self.c1, self.c3
        l1 = np.asarray(lambda1, dtype=float)
        l2 = np.asarray(lambda2, dtype=float)
        l1s = l1 * l1
        l2s = l2 * l2
        E1 = 0.5 * (l1s - 1.0)
        E2 = 0.5 * (l2s - 1.0)
        ceQ = self.c * np.exp(c1 * (E1 * E1 + E2 * E2) + 2.0 * c3 * E1 * E2)
        A1 = 2.0 * (c1 * E1 + c3 * E2)
        A2 = 2.0 * (c1 * E2 + c3 * E1)
        cross = A1 * A2 + 2.0 * c3
        return Tensions(
            T1e=ceQ * A1 * (l1 / l2),
            T2e=ceQ * A2 * (l2 / l1),
            dT1e_dlambda1=ceQ * (A1 * A1 * l1s + 2.0 * c1 * l1s + A1) / l2,
            dT1e_dlambda2=ceQ * l1 * (cross - A1 / l2s),
            dT2e_dlambda1=ceQ * l2 * (cross - A2 / l1s),
            dT2e_dlambda2=ceQ * (A2 * A2 * l2s + 2.0 * c1 * l2s + A2) / l1,
        )

    def _constant_derivatives(
        self, lambda1: np.ndarray, lambda2: np.ndarray, name: str
    ) -> tuple[np.ndarray, np.ndarray]:
        """dT_ke/dc1 and dT_ke/dc3 in closed form, with f = 2 c e^Q, a1 = c1 E1 + c3 E2,
        a2 = c1 E2 + c3 E1, dQ/dc1 = E1^2 + E2^2 and dQ/dc3 = 2 E1 E2:

            dT1e/dc1 = f (l1 / l2) (a1 dQ/dc1 + E1),  dT1e/dc3 = f (l1 / l2) (a1 dQ/dc3 + E2)
            dT2e/dc1 = f (l2 / l1) (a2 dQ/dc1 + E2),  dT2e/dc3 = f (l2 / l1) (a2 dQ/dc3 + E1)
        """
        c1, c3 = self.c1, self.c3
        E1 = 0.5 * (lambda1 * lambda1 - 1.0)
        E2 = 0.5 * (lambda2 * lambda2 - 1.0)
        a1 = c1 * E1 + c3 * E2
        a2 = c1 * E2 + c3 * E1
        f = np.exp(E1 * a1 + E2 * a2) * (2.0 * self.c)
        ratio = lambda1 / lambda2
        if name == "c1":
            dQ, d1, d2 = E1 * E1 + E2 * E2, E1, E2
        else:
            dQ, d1, d2 = 2.0 * E1 * E2, E2, E1
        return f * ratio * (a1 * dQ + d1), f / ratio * (a2 * dQ + d2)
