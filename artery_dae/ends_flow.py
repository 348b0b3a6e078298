"""A prescribed inflow at x = 0: the end flux Q(t) = R^2 u given (``docs/model.md``).

Q is a constant (``q_in``), the forcing form of (3.7) on the flow (a forced run
with ``end = "left"``: Q = q_in + eps sin(2 pi St t)), or a CSV table
(``q_in_file``, :class:`~artery_dae.flow_table.FlowTable`: periodic with
``q_in_period``, or held at its last value after its end). The condition gives the
layout the flux; the layout owns the end pressure and writes the end cell's
equations (the staggered layout; the paper's refuses a flux). Units: the model's,
as the resistance outflow's Q.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any, ClassVar

from .checks import check_range
from .declare import Param
from .ends import EndCondition, forcing, forcing_rate, register
from .flow_table import FlowTable


@register(inflow=True)
@dataclass(frozen=True)
class PrescribedFlow(EndCondition):
    """Q(0, t) given: ``Q + eps sin(2 pi St t)``, or ``table(t)``.

    Parameters
    ----------
    Q : float or None
        The constant flow rate (None with a table).
    eps, St : float
        The forcing (3.7) on the flow: amplitude >= 0 and Strouhal number > 0.
    table : FlowTable or None
        Q(t) from a CSV table, in place of Q.
    """

    Q: float | None = None
    eps: float = 0.0
    St: float = 1.0
    table: FlowTable | None = None
    kind: ClassVar[str] = "flow"
    gives: ClassVar[str] = "flux"
    #: A forced run may force this end (the flow's forcing form).
    forcible: ClassVar[bool] = True
    PARAMETERS: ClassVar[tuple[Param, ...]] = (
        Param("q_in", "prescribed inflow Q = R^2 u at x = 0 (inflow flow; or q_in_file)",
              arg="Q", dimension="flow rate", sensitivity=True),
        Param("q_in_file", "CSV table of the inflow, columns t, Q (inflow flow)", kind=str),
        Param("q_in_period", "period of the q_in_file table, >= its span (default: held at "
              "its last value after its end)", low=0.0, low_open=True, dimension="time"),
    )

    def __post_init__(self) -> None:
        if (self.Q is None) == (self.table is None):
            raise ValueError(
                f"q_in = {self.Q!r} with {'a' if self.table else 'no'} q_in_file: admissible: "
                "exactly one of q_in (a flow rate) and q_in_file (a CSV table) with "
                "inflow = 'flow'"
            )
        if self.Q is not None:
            object.__setattr__(self, "Q", check_range("q_in", self.Q))
        elif self.eps != 0.0:
            raise ValueError(f"eps = {self.eps!r} forces a table inflow (q_in_file); "
                             "admissible: a forced inflow with q_in, or a relaxation run")
        object.__setattr__(self, "eps", check_range("eps", self.eps, 0.0))
        object.__setattr__(self, "St", check_range("St", self.St, 0.0, low_open=True))

    @classmethod
    def from_options(cls, options: Mapping[str, Any], p_ref: float, eps: float = 0.0,
                     St: float = 1.0) -> PrescribedFlow:
        path, period = options.get("q_in_file"), options.get("q_in_period")
        if period is not None and path is None:
            raise ValueError(f"q_in_period = {period!r} is an option of q_in_file, which is "
                             "not set; admissible: q_in_period = None, or a q_in_file")
        if path is not None and options.get("q_in") is not None:
            raise ValueError(f"q_in = {options['q_in']!r} is given with q_in_file = "
                             f"{path!r}; admissible: one of them")
        table = None if path is None else FlowTable.read(path, period)
        return cls(options.get("q_in"), eps, St, table)

    def value(self, t: float, z=None) -> float:
        if self.table is not None:
            return self.table(t)
        return self.Q + forcing(self.eps, self.St, t)

    def value_rate(self, t: float, z=None, zp=None) -> float:
        if self.table is not None:
            return self.table.rate(t)
        return forcing_rate(self.eps, self.St, t)

    def to_dict(self) -> dict:
        if self.table is not None:
            return {"kind": self.kind, "q_in_file": self.table.source,
                    "q_in_period": self.table.period}
        return {"kind": self.kind, "Q": self.Q, "eps": self.eps, "St": self.St}
