"""Scenarios: what drives a run, the end pressures (3.6) or (3.7), and where it starts.

A :class:`Scenario` is the specification; the initial state it describes
(the viscous steady flow under a pressure drop dp) and the consistent start
are computed by :mod:`artery_dae.problem`.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import Any

from . import ends_flow, ends_windkessel  # noqa: F401  (register "flow", "windkessel")
from .declare import Param, insert_fields, merge
from .ends import ENDS, FORCING_PARAMETERS, INFLOWS, OUTFLOWS, Ends
from .params import PhysicalParameters
from .walls import WALL_LAWS

SCENARIOS = ("relaxation", "forced")
#: Which of (left, right) the inflow and the outflow are.
SIDE_OF = {"inflow": 0, "outflow": 1}
#: The scenario's declared numeric fields: the start's pressure drop, the forcing (3.7)
#: (:data:`artery_dae.ends.FORCING_PARAMETERS`) and the start's Reynolds number.
SCENARIO_PARAMETERS: tuple[Param, ...] = (
    Param("dp", "pressure drop of the steady initial flow, p(0) = p_ref + dp",
          dimension="pressure", sensitivity=True),
    *FORCING_PARAMETERS,
    Param("Re_initial", "Reynolds number of the steady initial flow", low=0.0,
          low_open=True),
)


def end_parameters() -> dict[str, Param]:
    """The declared fields of every registered end condition, by name, each once."""
    groups = {f"{side} {kind!r}": cls.PARAMETERS
              for side, table in (("inflow", INFLOWS), ("outflow", OUTFLOWS))
              for kind, cls in table.items()}
    return merge(groups)


def sensitivity_parameters() -> dict[str, Param]:
    """The parameters a forward sensitivity may be taken to, by name: the declared fields
    flagged ``sensitivity`` of every registered wall law, of the scenario and of every
    registered end condition, in that order (the one source of the names that
    ``simulate(sensitivities=...)``, ``--sensitivities`` and ``fit --params`` accept)."""
    groups = {f"wall {name!r}": cls.PARAMETERS for name, cls in WALL_LAWS.items()}
    groups["scenario"] = SCENARIO_PARAMETERS
    groups.update({f"{side} {kind!r}": cls.PARAMETERS
                   for side, table in (("inflow", INFLOWS), ("outflow", OUTFLOWS))
                   for kind, cls in table.items()})
    return {name: p for name, p in merge(groups).items() if p.sensitivity}


def users(name: str) -> list[tuple[str, str]]:
    """(side, kind) of the conditions that declare field ``name``: ("outflow", "resistance")."""
    return [(side, kind) for side, table in (("inflow", INFLOWS), ("outflow", OUTFLOWS))
            for kind, cls in table.items() if any(p.name == name for p in cls.PARAMETERS)]


@dataclass(frozen=True)
@insert_fields("outflow", {name: (f"{p.kind.__name__} | None", None)
                           for name, p in end_parameters().items()})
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
    inflow : str
        The condition at x = 0 during the run, a key of
        :data:`artery_dae.ends.INFLOWS`: the paper's prescribed pressure "pressure".
    outflow : str
        The condition at x = L during the run, a key of
        :data:`artery_dae.ends.OUTFLOWS`: the paper's prescribed pressure
        (3.6)/(3.7) "pressure", or a resistance p(L, t) = p_out + r_out Q(L, t)
        "resistance" (:class:`~artery_dae.ends.ResistanceOutflow`), ...
    (declared fields) : float or None
        The fields the registered end conditions declare (``r_out``, ``p_out``, ...:
        :func:`end_parameters`), None when not set. A field of a condition that the
        run does not use must stay None; a required one of one it uses must be set.
    """

    kind: str = "relaxation"
    eps: float = 1.0
    St: float = 1.0
    end: str = "right"
    dp: float = 1.0
    Re_initial: float = 1.0
    inflow: str = "pressure"
    outflow: str = "pressure"

    def __post_init__(self) -> None:
        if self.kind not in SCENARIOS:
            raise ValueError(
                f"scenario = {self.kind!r} is not known; admissible: {', '.join(SCENARIOS)}"
            )
        if self.end not in ENDS:
            raise ValueError(f"end = {self.end!r} is not known; admissible: {', '.join(ENDS)}")
        for p in SCENARIO_PARAMETERS:
            object.__setattr__(self, p.name, p.check(getattr(self, p.name)))
        for side, table in (("inflow", INFLOWS), ("outflow", OUTFLOWS)):
            value = getattr(self, side)
            if not isinstance(value, str) or value not in table:
                raise ValueError(f"{side} = {value!r} is not known; admissible: "
                                 f"{', '.join(table)}")
        used = {p.name: p for cls in self.classes for p in cls.PARAMETERS}
        for name in end_parameters():
            value = getattr(self, name)
            if value is None:
                continue
            if name not in used:
                side, kind = users(name)[0]
                current = getattr(self, side)
                raise ValueError(
                    f"{name} = {value!r} is an option of {side} {kind!r}, which {side} "
                    f"{current!r} does not use; admissible: {name} = None, or {side} = "
                    f"{kind!r}"
                )
            object.__setattr__(self, name, used[name].check(value))
        for side, cls in zip(("inflow", "outflow"), self.classes, strict=True):
            for p in cls.PARAMETERS:
                if p.required and getattr(self, p.name) is None:
                    raise ValueError(f"{p.name} = None is not set; admissible: {p.admissible()} "
                                     f"with {side} = {cls.kind!r}")
        if self.classes[0].gives == "flux" and self.dp != 1.0:
            raise ValueError(
                f"dp = {self.dp!r} is not used with inflow {self.inflow!r}: the start is the "
                "steady flow of Q_in(0) (docs/model.md, Initial state); admissible: dp at "
                "its default 1.0, or inflow = 'pressure'"
            )
        forced_end = {"left": "inflow", "right": "outflow"}[self.end]
        if self.kind == "forced" and getattr(self, forced_end) != "pressure" and \
                not getattr(self.classes[SIDE_OF[forced_end]], "forcible", False):
            other = {"right": "left", "left": "right"}[self.end]
            raise ValueError(
                f"end = {self.end!r} is the {forced_end} end, where {forced_end} "
                f"{getattr(self, forced_end)!r} takes no forcing; admissible: end = "
                f"{other!r} for a forced run with {forced_end} = "
                f"{getattr(self, forced_end)!r}, or {forced_end} = 'pressure'"
            )

    @property
    def classes(self) -> tuple[type, type]:
        """The end condition classes at x = 0 and x = L."""
        return INFLOWS[self.inflow], OUTFLOWS[self.outflow]

    def end_options(self) -> dict[str, Any]:
        """The declared end fields and their values (None: not set)."""
        return {name: getattr(self, name) for name in end_parameters()}

    def ends(self, physics: PhysicalParameters) -> Ends:
        """The end conditions of the run: (3.6) or (3.7), and the conditions of
        ``inflow`` and ``outflow``."""
        if self.kind == "forced" and self.eps >= physics.p_ref and (
                self.classes[SIDE_OF[{"left": "inflow", "right": "outflow"}[self.end]]]
                .gives == "pressure"):
            raise ValueError(
                f"eps = {self.eps!r} is out of range; admissible: (0, p_ref) = "
                f"(0, {physics.p_ref:g})"
            )
        options = self.end_options()
        sides = []
        for side, cls in zip(("left", "right"), self.classes, strict=True):
            forced = self.kind == "forced" and self.end == side
            sides.append(cls.from_options(options, physics.p_ref,
                                          self.eps if forced else 0.0, self.St))
        return Ends(sides[0], sides[1])

    #: The former name of :meth:`ends`.
    pressures = ends

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)
