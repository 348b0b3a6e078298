"""The linear wall law: the exponential law (2.2) linearised about the unstrained state.

At lambda1 = lambda2 = 1 the exponential tensions vanish and their
derivatives are dT1e/dl1 = dT2e/dl2 = 2 c c1 and dT1e/dl2 = dT2e/dl1 = 2 c c3
(``docs/model.md``, section "Wall laws"), so to first order in the strains

    T1e = 2 c [c1 (lambda1 - 1) + c3 (lambda2 - 1)]
    T2e = 2 c [c3 (lambda1 - 1) + c1 (lambda2 - 1)],

with the same small-strain stiffness and the same viscous part of (2.3).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np

from .base import Tensions, WallLaw, stretches


@dataclass(frozen=True)
class LinearWall(WallLaw):
    """Tensions linear in the stretches, the small-strain limit of the exponential law.

    See :class:`WallLaw` for the parameters. It has no strain energy: the
    tensions are not (1/lambda2) dw/dlambda1, (1/lambda1) dw/dlambda2 of any w
    unless c1 = 2 c3.
    """

    name: ClassVar[str] = "linear"

    def tensions(self, lambda1: Any, lambda2: Any) -> tuple[np.ndarray, np.ndarray]:
        """Elastic tensions T1e, T2e, linear in the stretches (see the module)."""
        k1 = 2.0 * self.c * self.c1
        k3 = 2.0 * self.c * self.c3
        e1 = stretches(lambda1) - 1.0
        e2 = stretches(lambda2) - 1.0
        return k1 * e1 + k3 * e2, k3 * e1 + k1 * e2

    def tensions_and_derivatives(self, lambda1: Any, lambda2: Any) -> Tensions:
        """Elastic tensions and their (constant) derivatives 2 c c1 and 2 c c3."""
        T1e, T2e = self.tensions(lambda1, lambda2)
        k1 = np.full_like(T1e, 2.0 * self.c * self.c1)
        k3 = np.full_like(T1e, 2.0 * self.c * self.c3)
        return Tensions(T1e=T1e, T2e=T2e, dT1e_dlambda1=k1, dT1e_dlambda2=k3,
                        dT2e_dlambda1=k3, dT2e_dlambda2=k1)

    def _constant_derivatives(
        self, lambda1: np.ndarray, lambda2: np.ndarray, name: str
    ) -> tuple[np.ndarray, np.ndarray]:
        """dT1e/dc1 = 2 c (lambda1 - 1), dT2e/dc1 = 2 c (lambda2 - 1); c3 the other way."""
        e1 = 2.0 * self.c * (lambda1 - 1.0)
        e2 = 2.0 * self.c * (lambda2 - 1.0)
        return (e1, e2) if name == "c1" else (e2, e1)
