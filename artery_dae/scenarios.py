"""Scenarios: what drives a run, the end pressures (3.6) or (3.7), and where it starts.

A :class:`Scenario` is the specification; the initial state it describes
(the viscous steady flow under a pressure drop dp) and the consistent start
are computed by :mod:`artery_dae.problem`.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import Any

from .boundary import ENDS, EndPressures
from .checks import check_range
from .params import PhysicalParameters

SCENARIOS = ("relaxation", "forced")


@dataclass(frozen=True)
class Scenario:
    """What drives the run and where it starts.

    Parameters
    ----------
    kind : {"relaxation", "forced"}
        Equal constant end pressures (3.6), or an oscillating pressure (3.7).
    eps : float
        Forcing amplitude of (3.7), 0 < eps < p_ref (checked against p_ref
        when the problem is built). Ignored for relaxation.
    St : float
        Strouhal number of the forcing, > 0. Ignored for relaxation.
    end : {"right", "left"}
        The forced end. The paper forces the right end.
    dp : float
        Pressure drop of the viscous steady flow that is the initial state:
        p(0) = p_ref + dp, p(L) = p_ref. Default 1 (10 % of p_ref).
    Re_initial : float
        Reynolds number of that initial steady flow. Paper: 1.
    """

    kind: str = "relaxation"
    eps: float = 1.0
    St: float = 1.0
    end: str = "right"
    dp: float = 1.0
    Re_initial: float = 1.0

    def __post_init__(self) -> None:
        if self.kind not in SCENARIOS:
            raise ValueError(
                f"scenario = {self.kind!r} is not known; admissible: {', '.join(SCENARIOS)}"
            )
        if self.end not in ENDS:
            raise ValueError(f"end = {self.end!r} is not known; admissible: {', '.join(ENDS)}")
        object.__setattr__(self, "eps", check_range("eps", self.eps, 0.0, low_open=True))
        object.__setattr__(self, "St", check_range("St", self.St, 0.0, low_open=True))
        object.__setattr__(self, "dp", check_range("dp", self.dp))
        object.__setattr__(
            self, "Re_initial", check_range("Re_initial", self.Re_initial, 0.0, low_open=True)
        )

    def pressures(self, physics: PhysicalParameters) -> EndPressures:
        """End pressures of the run, (3.6) or (3.7)."""
        if self.kind == "relaxation":
            return EndPressures(physics.p_ref, physics.p_ref)
        if self.eps >= physics.p_ref:
            raise ValueError(
                f"eps = {self.eps!r} is out of range; admissible: (0, p_ref) = "
                f"(0, {physics.p_ref:g})"
            )
        return EndPressures(physics.p_ref, physics.p_ref, self.eps, self.St, self.end)

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)
