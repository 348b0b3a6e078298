"""Scenarios: what drives a run, the end pressures (3.6) or (3.7), and where it starts.

A :class:`Scenario` is the specification; the initial state it describes
(the viscous steady flow under a pressure drop dp) and the consistent start
are computed by :mod:`artery_dae.problem`.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import Any

from .checks import check_range
from .ends import ENDS, OUTFLOWS, EndPressures, Ends, ResistanceOutflow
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
    outflow : {"pressure", "resistance"}
        The condition at x = L during the run: the paper's prescribed
        pressure (3.6)/(3.7), or a resistance p(L, t) = p_out + r_out Q(L, t)
        (:class:`~artery_dae.ends.ResistanceOutflow`). The initial state is
        the same for both.
    r_out : float or None
        The outflow resistance, >= 0; required with outflow "resistance".
    p_out : float or None
        The pressure beyond the resistance; None: p_ref.
    """

    kind: str = "relaxation"
    eps: float = 1.0
    St: float = 1.0
    end: str = "right"
    dp: float = 1.0
    Re_initial: float = 1.0
    outflow: str = "pressure"
    r_out: float | None = None
    p_out: float | None = None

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
        if self.outflow not in OUTFLOWS:
            raise ValueError(
                f"outflow = {self.outflow!r} is not known; admissible: {', '.join(OUTFLOWS)}"
            )
        for name, low in (("r_out", 0.0), ("p_out", None)):
            if getattr(self, name) is not None:
                object.__setattr__(self, name, check_range(name, getattr(self, name), low))
        if self.outflow == "resistance":
            if self.r_out is None:
                raise ValueError("r_out = None is not set; admissible: a resistance >= 0 "
                                 "with outflow = 'resistance'")
            if self.kind == "forced" and self.end == "right":
                raise ValueError(
                    "end = 'right' is the outflow end; admissible: end = 'left' for a forced "
                    "run with outflow = 'resistance', or outflow = 'pressure'"
                )
        else:
            for name in ("r_out", "p_out"):
                if getattr(self, name) is not None:
                    raise ValueError(
                        f"{name} = {getattr(self, name)!r} is an option of outflow "
                        "'resistance', which outflow 'pressure' does not use; admissible: "
                        f"{name} = None, or outflow = 'resistance'"
                    )

    def ends(self, physics: PhysicalParameters) -> Ends:
        """The end conditions of the run: (3.6) or (3.7), and the outflow at x = L."""
        if self.kind == "relaxation":
            ends = EndPressures(physics.p_ref, physics.p_ref)
        else:
            if self.eps >= physics.p_ref:
                raise ValueError(
                    f"eps = {self.eps!r} is out of range; admissible: (0, p_ref) = "
                    f"(0, {physics.p_ref:g})"
                )
            ends = EndPressures(physics.p_ref, physics.p_ref, self.eps, self.St, self.end)
        if self.outflow == "resistance":
            p_out = physics.p_ref if self.p_out is None else self.p_out
            ends = Ends(ends.left, ResistanceOutflow(p_out, self.r_out))
        return ends

    #: The former name of :meth:`ends`.
    pressures = ends

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)
