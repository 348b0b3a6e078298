"""Declared parameters: a component of the case states each of its fields once.

A :class:`Param` is one field of a component (an end condition, say): its name,
which is also the RunSpec field, the TOML key and, with dashes, the CLI flag; its
kind, default, admissible range, physical dimension (in the paper's scaling:
lengths by the undeformed radius, pressures by the wall's stress scale, times by
the radius over the wave speed scale), and whether a sensitivity may be taken to
it. :func:`insert_fields` adds declared fields to a dataclass before the dataclass
is made, so that the schema (RunSpec, Scenario) follows the declarations with no
hand-written list.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from .checks import check_range, shown


@dataclass(frozen=True)
class Param:
    """One declared field of a component.

    Attributes
    ----------
    name : str
        The field's name (RunSpec field, TOML key; the flag with dashes).
    help : str
        One line for ``--help``.
    kind : {float, str, tuple}
        Its type; tuple: ``count`` finite numbers, each in the admissible interval (a
        flag taking ``count`` values, a TOML array of numbers).
    arg : str or None
        The component's constructor argument it sets (default: ``name``).
    required : bool
        True: the component needs a value (there is no default).
    fallback : str or None
        A physical parameter whose value applies when the field is not set (``"p_ref"``).
    low, high : float or None
        The admissible interval (None: unbounded), open at the ends named by
        ``low_open``, ``high_open``.
    dimension : str
        The physical dimension, in words ("pressure", "pressure / flow rate").
    sensitivity : bool
        Whether a forward sensitivity may be taken to it.
    count : int
        The number of values of a tuple field.
    """

    name: str
    help: str
    kind: type = float
    arg: str | None = None
    required: bool = False
    fallback: str | None = None
    low: float | None = None
    high: float | None = None
    low_open: bool = False
    high_open: bool = False
    dimension: str = ""
    sensitivity: bool = False
    count: int = 1

    @property
    def argument(self) -> str:
        """The constructor argument the field sets."""
        return self.arg or self.name

    def admissible(self) -> str:
        """The admissible values in words."""
        if self.kind is str:
            return "a string"
        if self.kind is tuple:
            one = dataclasses.replace(self, kind=float).admissible()
            return f"{self.count} numbers in {one}" if self.low is not None or \
                self.high is not None else f"{self.count} finite numbers"
        if self.low is None and self.high is None:
            return "a finite number"
        lo = "-inf" if self.low is None else f"{self.low:g}"
        hi = "inf" if self.high is None else f"{self.high:g}"
        return f"{'(' if self.low_open or self.low is None else '['}{lo}, {hi}" \
               f"{')' if self.high_open or self.high is None else ']'}"

    def check(self, value: Any) -> Any:
        """The value, validated (ValueError naming the name, the value and the range)."""
        if self.kind is float:
            return check_range(self.name, value, self.low, self.high,
                               low_open=self.low_open, high_open=self.high_open)
        if self.kind is tuple:
            if isinstance(value, str) or not hasattr(value, "__len__") or \
                    len(value) != self.count:
                raise ValueError(f"{self.name} = {shown(value):.80} is not {self.count} "
                                 f"numbers; admissible: {self.admissible()}")
            return tuple(check_range(self.name, v, self.low, self.high,
                                     low_open=self.low_open, high_open=self.high_open)
                         for v in value)
        if not isinstance(value, str) or not value:
            raise ValueError(f"{self.name} = {shown(value):.80} is not a string; admissible: "
                             f"{self.admissible()}")
        return value


def merge(groups: dict[str, tuple[Param, ...]]) -> dict[str, Param]:
    """The parameters of several components by name, each once (components sharing a
    name, ``p_out``, must declare it alike but for its help and its argument).

    Raises
    ------
    TypeError
        Two components declare one name with different kinds or ranges (a programming
        error).
    """
    out: dict[str, Param] = {}
    for owner, params in groups.items():
        for p in params:
            seen = out.get(p.name)
            if seen is None:
                out[p.name] = p
            elif (seen.kind, seen.low, seen.high, seen.dimension) != (
                    p.kind, p.low, p.high, p.dimension):
                raise TypeError(f"{owner} declares {p.name} unlike another component")
    return out


def insert_fields(after: str, fields: dict[str, tuple[str, Any]]) -> Callable[[type], type]:
    """Class decorator (under ``@dataclass``): fields ``name -> (annotation, default)``
    inserted after field ``after``, in order, unless the class writes them itself."""

    def decorate(cls: type) -> type:
        own = cls.__dict__.get("__annotations__", {})
        annotations = {}
        for name, annotation in own.items():
            annotations[name] = annotation
            if name == after:
                for new, (ann, default) in fields.items():
                    if new not in own:
                        annotations[new] = ann
                        setattr(cls, new, default)
        cls.__annotations__ = annotations
        return cls

    return decorate
