"""A tapered tube: R_u linear from R_in at x = 0 to R_out at x = L (``--taper R_IN R_OUT``).

    R_u(x) = R_in + (R_out - R_in) x / L,     dR_u/dx = (R_out - R_in) / L,

the membrane clamped at R(0) = R_in and R(L) = R_out (the undeformed radius at each
end: no circumferential pre-stretch there), and the undeformed meridian of length
L sqrt(1 + (dR_u/dx)^2), the default of S(L) = L_u, so that the tube at rest is
stress-free (lambda1 = lambda2 = 1). Nondimensional, in the paper's scaling.
"""

from __future__ import annotations

import math
from typing import Any, ClassVar

import numpy as np

from .declare import Param
from .geometry import Geometry, register


@register
class Taper(Geometry):
    """R_u linear from R_in (x = 0) to R_out (x = L); see the module."""

    kind: ClassVar[str] = "taper"
    PARAMETERS: ClassVar[tuple[Param, ...]] = (
        Param("taper", "tapered tube: the undeformed radius R_u from R_IN at x = 0 to R_OUT "
              "at x = L, linear (default: the straight tube of R_u)", kind=tuple, count=2,
              low=0.0, low_open=True, dimension="length"),
    )

    def __init__(self, L: float, taper: tuple[float, float]) -> None:
        super().__init__(L)
        self.R_in, self.R_out = (float(r) for r in taper)
        self._k = (self.R_out - self.R_in) / self.L

    def radius(self, x: np.ndarray) -> np.ndarray:
        return self.R_in + self._k * np.asarray(x, dtype=float)

    def slope(self, x: np.ndarray) -> np.ndarray:
        return np.full(np.shape(x), self._k)

    @property
    def clamp_radii(self) -> tuple[float, float]:
        return self.R_in, self.R_out

    def meridian_length(self) -> float:
        return self.L * math.sqrt(1.0 + self._k * self._k)

    def to_dict(self) -> dict[str, Any]:
        return {"kind": self.kind, "taper": [self.R_in, self.R_out]}
