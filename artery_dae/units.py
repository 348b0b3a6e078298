"""Quantities with units at the edges: parsed and checked by pint, returned as SI floats.

The core is nondimensional (docs/units.md); a physiological scene states its numbers with
units ("3 mm", "80 mmHg", "4 mPa*s", "6.5 ml/s", "2.84e5/3 dyn/cm^2"). This module is the
only one that imports pint, and only when a unit is first parsed or converted: importing
pint and building its registry takes 1-2 s (docs/units.md, "pint's cost"), which
``import artery_dae`` and ``artery-dae --help`` do not pay.

Every bad input is a ValueError naming the name, the value and what is admissible::

    radius = '3 kg' has the dimension of mass; admissible: a length, e.g. '3 mm'
"""

from __future__ import annotations

import functools
import math
import numbers
import re
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np

from artery_dae.checks import shown

Sign = Literal["positive", "nonnegative", "any"]


@dataclass(frozen=True)
class Dimension:
    """A physical dimension a parameter may have.

    Attributes
    ----------
    name : the key (``"length"``)
    pint : pint's dimensionality expression (``"[length]"``)
    si : the SI unit the parsed value is returned in (``"m"``)
    phrase : how messages name it (``"a length"``)
    example : an admissible value (``"3 mm"``)
    sign : the default sign rule of :func:`parse`
    """

    name: str
    pint: str
    si: str
    phrase: str
    example: str
    sign: Sign


#: The dimensions a scene's numbers have. Flows, velocities, pressures and tensions may be
#: negative (a diastolic backflow, a gauge pressure below the outside's); the others may not.
DIMENSIONS: dict[str, Dimension] = {d.name: d for d in (
    Dimension("length", "[length]", "m", "a length", "3 mm", "nonnegative"),
    Dimension("time", "[time]", "s", "a time", "1.1 s", "nonnegative"),
    Dimension("frequency", "1/[time]", "Hz", "a frequency", "1.2 Hz", "nonnegative"),
    Dimension("velocity", "[length]/[time]", "m/s", "a velocity", "6.6 m/s", "any"),
    Dimension("pressure", "[pressure]", "Pa", "a pressure", "80 mmHg", "any"),
    Dimension("modulus", "[pressure]", "Pa", "an elastic modulus", "700 kPa", "nonnegative"),
    Dimension("density", "[mass]/[length]**3", "kg/m^3", "a density", "1060 kg/m^3",
              "nonnegative"),
    Dimension("viscosity", "[pressure]*[time]", "Pa*s", "a dynamic viscosity", "4 mPa*s",
              "nonnegative"),
    Dimension("volume", "[length]**3", "m^3", "a volume", "1 ml", "nonnegative"),
    Dimension("flow", "[length]**3/[time]", "m^3/s", "a flow rate", "6.5 ml/s", "any"),
    Dimension("resistance", "[pressure]*[time]/[length]**3", "Pa*s/m^3",
              "a flow resistance", "2.4875e8 Pa*s/m^3", "nonnegative"),
    Dimension("compliance", "[length]**3/[pressure]", "m^3/Pa", "a compliance",
              "1.7529e-10 m^3/Pa", "nonnegative"),
    Dimension("tension", "[force]/[length]", "N/m", "a membrane tension", "20 N/m", "any"),
    Dimension("dimensionless", "[]", "", "a pure number", "2", "any"),
)}

_SIGN_WORDS = {"positive": "> 0", "nonnegative": ">= 0", "any": ""}


@functools.cache
def registry() -> Any:
    """The one pint UnitRegistry of the package, built on first use (pint is imported here).

    One registry because pint refuses arithmetic between quantities of two registries.
    It knows the field's units: mmHg, dyn (dyne), ml (mL), cm^3 (cc), mPa*s, cP, kPa.
    """
    import pint  # the only pint import of the package: 1-2 s, paid only by scenes with units

    return pint.UnitRegistry()


def _dimension(dimension: str) -> Dimension:
    if dimension not in DIMENSIONS:
        raise ValueError(
            f"dimension = {dimension!r} is not known; admissible: one of {sorted(DIMENSIONS)}"
        )
    return DIMENSIONS[dimension]


def _admissible(dim: Dimension, sign: Sign) -> str:
    rule = _SIGN_WORDS[sign]
    return f"{dim.phrase}{' ' + rule if rule else ''}, e.g. '{dim.example}'"


def _dimension_words(quantity: Any) -> str:
    """'mass', 'length / time' ...: a quantity's dimensionality in words for a message."""
    text = str(quantity.dimensionality).replace("[", "").replace("]", "")
    return text or "a pure number"


def parse_quantity(value: Any, dimension: str, name: str, sign: Sign | None = None) -> Any:
    """Parse and check one quantity with units; return it as a pint Quantity in SI units.

    Parameters
    ----------
    value : str, pint Quantity or number
        ``"3 mm"``, ``"2.84e5/3 dyn/cm^2"`` (pint evaluates the expression), a Quantity of
        :func:`registry`; a plain number only for ``dimension="dimensionless"``: a number
        without a unit is refused where a unit is required (is "3" a radius in m or mm?).
    dimension : str
        A key of :data:`DIMENSIONS`.
    name : str
        The parameter's name, for the message.
    sign : {"positive", "nonnegative", "any"}, optional
        The admissible sign; the dimension's default (lengths, times, densities,
        viscosities, resistances, compliances >= 0; pressures and flows any) when omitted.

    Raises
    ------
    ValueError
        Naming ``name``, the value and what is admissible: not a quantity pint understands,
        no number, no unit where one is required, the wrong dimension, not finite, the
        wrong sign.
    """
    dim = _dimension(dimension)
    sign = dim.sign if sign is None else sign
    if sign not in _SIGN_WORDS:
        raise ValueError(f"sign = {sign!r} is not known; admissible: one of {list(_SIGN_WORDS)}")
    admissible = _admissible(dim, sign)
    ureg = registry()
    if isinstance(value, ureg.Quantity):
        quantity = value
    elif isinstance(value, numbers.Real) and not isinstance(value, bool):
        if dim.name != "dimensionless":
            raise ValueError(f"{name} = {shown(value)} has no unit; admissible: {admissible}")
        quantity = ureg.Quantity(float(value))
    elif isinstance(value, str):
        quantity = _parse_text(value, name, admissible)
    else:
        raise ValueError(
            f"{name} = {shown(value):.80} is not a quantity (a string with a unit); "
            f"admissible: {admissible}"
        )
    if not quantity.check(dim.pint):
        if quantity.dimensionless:
            raise ValueError(
                f"{name} = {_shown_input(value)} has no unit; admissible: {admissible}"
            )
        raise ValueError(
            f"{name} = {_shown_input(value)} has the dimension of "
            f"{_dimension_words(quantity)}; admissible: {admissible}"
        )
    si = quantity.to(dim.si) if dim.si else quantity.to("dimensionless")
    magnitude = si.magnitude
    if not isinstance(magnitude, numbers.Real) or not math.isfinite(magnitude):
        raise ValueError(
            f"{name} = {_shown_input(value)} is not a finite number; admissible: {admissible}"
        )
    if (sign == "positive" and magnitude <= 0) or (sign == "nonnegative" and magnitude < 0):
        word = "not positive" if sign == "positive" else "negative"
        raise ValueError(f"{name} = {_shown_input(value)} is {word}; admissible: {admissible}")
    return si


def _shown_input(value: Any) -> str:
    return repr(value) if isinstance(value, str) else f"'{value}'"


def _parse_text(text: str, name: str, admissible: str) -> Any:
    # pint reads "kPa" as 1 kPa: a forgotten number would pass silently.
    if not re.search(r"\d|inf|nan", text, re.IGNORECASE):
        raise ValueError(f"{name} = {text!r} has no number; admissible: {admissible}")
    import pint  # already loaded by registry(); for its exception classes

    try:
        quantity = registry().Quantity(text)
    except pint.UndefinedUnitError as error:
        raise ValueError(
            f"{name} = {text!r} names a unit pint does not know ({error}); "
            f"admissible: {admissible}"
        ) from None
    except Exception as error:  # pint's parser raises many kinds
        raise ValueError(
            f"{name} = {text!r} is not a quantity pint understands "
            f"({type(error).__name__}); admissible: {admissible}"
        ) from None
    if not isinstance(quantity, registry().Quantity):
        quantity = registry().Quantity(quantity)
    return quantity


def parse(value: Any, dimension: str, name: str, sign: Sign | None = None) -> float:
    """Parse and check one quantity with units (:func:`parse_quantity`); return its SI value.

    ``parse("3 mm", "length", "radius")`` is 0.003 (m); ``parse("80 mmHg", "pressure",
    "P_d")`` is 10665.79 (Pa); ``parse("4 mPa*s", "viscosity", "mu")`` is 0.004 (Pa s).
    """
    return float(parse_quantity(value, dimension, name, sign).magnitude)


@functools.lru_cache(maxsize=64)
def _factor(unit: str, dimension: str) -> float:
    """How many ``unit`` one SI unit of ``dimension`` is (1 Pa = 0.0075006 mmHg)."""
    dim = _dimension(dimension)
    ureg = registry()
    try:
        target = ureg.Unit(unit)
    except Exception as error:  # pint's parser raises many kinds
        raise ValueError(
            f"unit = {unit!r} is not a unit pint understands ({type(error).__name__}); "
            f"admissible: a unit of {dim.phrase}, e.g. {dim.si!r}"
        ) from None
    one = ureg.Quantity(1.0, dim.si or "dimensionless")
    if not one.is_compatible_with(target):
        raise ValueError(
            f"unit = {unit!r} is not a unit of {dim.phrase}; "
            f"admissible: a unit of {dim.phrase}, e.g. {dim.si!r}"
        )
    return float(one.to(target).magnitude)


def from_si(values: Any, dimension: str, unit: str) -> Any:
    """SI values (a number or an array) of ``dimension`` in ``unit``: Pa -> mmHg or kPa,
    m^3/s -> ml/s, m -> mm. Vectorised: one factor times the array."""
    factor = _factor(unit, dimension)
    return factor * np.asarray(values, dtype=float) if np.ndim(values) else factor * values


def to_si(values: Any, dimension: str, unit: str) -> Any:
    """Values in ``unit`` (a number or an array) in SI units: the inverse of :func:`from_si`."""
    factor = _factor(unit, dimension)
    return np.asarray(values, dtype=float) / factor if np.ndim(values) else values / factor


@dataclass(frozen=True)
class OutputUnits:
    """The units a scene reports its fields in (checked on construction).

    Attributes
    ----------
    pressure : str
        e.g. ``"mmHg"`` (clinical) or ``"kPa"`` (the benchmark's tables).
    flow : str
        e.g. ``"ml/s"``.
    length : str
        radii and positions, e.g. ``"mm"``.
    time : str
        e.g. ``"s"``.
    """

    pressure: str = "mmHg"
    flow: str = "ml/s"
    length: str = "mm"
    time: str = "s"

    def __post_init__(self) -> None:
        for field in ("pressure", "flow", "length", "time"):
            unit = getattr(self, field)
            if not isinstance(unit, str):
                raise ValueError(
                    f"{field} = {shown(unit):.80} is not a unit name; admissible: a unit of "
                    f"{DIMENSIONS[field].phrase}, e.g. {DIMENSIONS[field].si!r}"
                )
            _factor(unit, field)

    def convert(self, dimension: str, values_si: Any) -> Any:
        """SI values of ``dimension`` ("pressure", "flow", "length", "time") in these units."""
        if dimension not in ("pressure", "flow", "length", "time"):
            raise ValueError(
                f"dimension = {dimension!r} has no output unit; admissible: "
                "'pressure', 'flow', 'length', 'time'"
            )
        return from_si(values_si, dimension, getattr(self, dimension))
