"""End pressures: the boundary conditions (3.6) and (3.7) of the paper."""

from __future__ import annotations

import math
from dataclasses import dataclass

from .params import check_range

ENDS = ("right", "left")


@dataclass(frozen=True)
class EndPressures:
    """Transmural pressure at x = 0 and x = L as a function of time.

    p(0, t) = p_left and p(L, t) = p_right, plus, at the end ``end``, the
    oscillation eps sin(2 pi St t) of eq. (3.7) when eps > 0.  eps = 0 is the
    relaxation condition (3.6) when p_left = p_right = p_ref.
    """

    p_left: float
    p_right: float
    eps: float = 0.0
    St: float = 1.0
    end: str = "right"

    def __post_init__(self) -> None:
        for name in ("p_left", "p_right"):
            object.__setattr__(self, name, check_range(name, getattr(self, name)))
        object.__setattr__(self, "eps", check_range("eps", self.eps, 0.0))
        object.__setattr__(self, "St", check_range("St", self.St, 0.0, low_open=True))
        if self.end not in ENDS:
            raise ValueError(f"end = {self.end!r} is not known; admissible: {', '.join(ENDS)}")

    def __call__(self, t: float) -> tuple[float, float]:
        """(p(0, t), p(L, t))."""
        if self.eps == 0.0:
            return self.p_left, self.p_right
        wave = self.eps * math.sin(2.0 * math.pi * self.St * t)
        if self.end == "right":
            return self.p_left, self.p_right + wave
        return self.p_left + wave, self.p_right
