"""The three-element Windkessel outflow at x = L (``docs/model.md``, "End conditions").

    p(L, t) = P_c + R1 Q(L, t),
    C dP_c/dt = Q(L, t) - (P_c - p_out) / R2,          Q = R^2 u,

a proximal resistance R1 in series with a capacitor C (the distal arteries'
compliance) at the pressure P_c that drains through the distal resistance R2 to
p_out. It owns the end pressure p(L) (algebraic) and P_c (differential).
Nondimensional, in the paper's scaling: pressures, resistances as pressure per
flow rate Q, C as flow rate times time per pressure.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from .checks import check_range
from .declare import Param
from .ends import EndCondition, register

RESISTANCE = "pressure / flow rate"


@register(outflow=True)
@dataclass(frozen=True)
class Windkessel(EndCondition):
    """The three-element Windkessel outflow (see the module's text).

    Parameters
    ----------
    p_out : float
        The pressure beyond the distal resistance (venous side).
    R1 : float
        Proximal resistance, >= 0 (pressure per flow rate).
    R2 : float
        Distal resistance, > 0.
    C : float
        Compliance, > 0 (flow rate times time per pressure): C = 0 would make P_c
        algebraic, another structure of the DAE.
    """

    p_out: float
    R1: float
    R2: float
    C: float
    kind: ClassVar[str] = "windkessel"
    unknowns: ClassVar[tuple[str, ...]] = ("p", "P_c")
    differential: ClassVar[tuple[bool, ...]] = (False, True)
    PARAMETERS: ClassVar[tuple[Param, ...]] = (
        Param("r1", "Windkessel proximal resistance R1, >= 0 (outflow windkessel)", arg="R1",
              required=True, low=0.0, dimension=RESISTANCE, sensitivity=True),
        Param("r2", "Windkessel distal resistance R2, > 0 (outflow windkessel)", arg="R2",
              required=True, low=0.0, low_open=True, dimension=RESISTANCE, sensitivity=True),
        Param("compliance", "Windkessel compliance C, > 0 (outflow windkessel)", arg="C",
              required=True, low=0.0, low_open=True,
              dimension="flow rate * time / pressure", sensitivity=True),
        Param("p_out", "pressure beyond the outflow's resistance (default p_ref)",
              fallback="p_ref", dimension="pressure"),
    )

    def __post_init__(self) -> None:
        for p in self.PARAMETERS:
            object.__setattr__(self, p.argument, p.check(getattr(self, p.argument)))
        check_range("p_out", self.p_out)

    def value(self, t: float, z: np.ndarray) -> float:
        return z[0] if np.iscomplexobj(z) else float(z[0])

    def residual(self, t: float, z: np.ndarray, zp: np.ndarray, Q: float) -> np.ndarray:
        return np.array([z[0] - z[1] - self.R1 * Q,
                         self.C * zp[1] - Q + (z[1] - self.p_out) / self.R2])

    def derivatives(self, t, z, zp, Q):
        return (np.array([[1.0, -1.0], [0.0, 1.0 / self.R2]]),
                np.array([[0.0, 0.0], [0.0, self.C]]), np.array([-self.R1, -1.0]))

    def guess(self, p_end: float, Q: float = 0.0) -> np.ndarray:
        """p(L) and P_c with p(L) at the tube's end pressure: P_c = p_end - R1 Q (at a steady
        start, P_c = p_out + R2 Q)."""
        return np.array([p_end, p_end - self.R1 * Q])

    def steady_pressure(self, Q: float) -> float:
        """p(L) = p_out + (R1 + R2) Q."""
        return self.p_out + (self.R1 + self.R2) * Q

    def to_dict(self) -> dict:
        return {"kind": self.kind, "p_out": self.p_out, "R1": self.R1, "R2": self.R2,
                "C": self.C}
