"""Validation helpers: every ValueError names the parameter, its value and the admissible range.

The bottom module of the package (it imports nothing of artery_dae), so that
both :mod:`artery_dae.params` and :mod:`artery_dae.walls` can use it;
:mod:`artery_dae.params` re-exports these names.
"""

from __future__ import annotations

import math
import numbers
from typing import Any


def shown(value: Any) -> str:
    """``repr`` of a value for messages, numpy scalars shown as plain numbers (0.1, not
    np.float64(0.1))."""
    if type(value).__module__ == "numpy" and hasattr(value, "item") and not getattr(
        value, "shape", ()
    ):
        value = value.item()
    return repr(value)


def check_finite(name: str, value: Any, admissible: str = "a finite real number") -> float:
    """Return ``value`` as a float, or raise ValueError if it is not a finite real number.

    Only real numbers are accepted (int, float, numpy's numbers), as in a config
    file: a string such as ``"50"`` or a bool is refused, not converted.
    """
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise ValueError(
            f"{name} = {shown(value):.80} is not a number; admissible: {admissible}"
        )
    try:
        x = float(value)
    except (TypeError, ValueError, OverflowError):
        raise ValueError(
            f"{name} = {shown(value):.80} is not a number; admissible: {admissible}"
        ) from None
    if not math.isfinite(x):
        raise ValueError(f"{name} = {shown(value)} is not finite; admissible: {admissible}")
    return x


def check_range(
    name: str,
    value: Any,
    low: float | None = None,
    high: float | None = None,
    *,
    low_open: bool = False,
    high_open: bool = False,
) -> float:
    """Validate a finite real number against an interval.

    Raises
    ------
    ValueError
        Naming the parameter, its value and the admissible interval.
    """
    lo = "(-inf" if low is None else ("(" if low_open else "[") + f"{low:g}"
    hi = "inf)" if high is None else f"{high:g}" + (")" if high_open else "]")
    interval = f"finite numbers in {lo}, {hi}"
    x = check_finite(name, value, interval)
    lo_ok = low is None or (x > low if low_open else x >= low)
    hi_ok = high is None or (x < high if high_open else x <= high)
    if not (lo_ok and hi_ok):
        raise ValueError(f"{name} = {shown(value)} is out of range; admissible: {interval}")
    return x


def check_int(name: str, value: Any, low: int, high: int | None = None) -> int:
    """Validate an integer in ``[low, high]`` (an int or a numpy integer; not 200.0, not "200")."""
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        raise ValueError(
            f"{name} = {shown(value):.80} is not an integer; admissible: integers >= {low}"
        )
    k = int(value)
    if k < low or (high is not None and k > high):
        top = "" if high is None else f" and <= {high}"
        raise ValueError(
            f"{name} = {shown(value)} is out of range; admissible: integers >= {low}{top}"
        )
    return k


def check_bool(name: str, value: Any) -> bool:
    """Validate a flag: only True or False (not 0, 1, or a string)."""
    if not isinstance(value, bool):
        raise ValueError(f"{name} = {value!r} is not a bool; admissible: True or False")
    return value


def check_instance(name: str, value: Any, cls: type, default_ok: bool = True) -> Any:
    """Validate that ``value`` is a ``cls`` (or None when ``default_ok``)."""
    if (value is None and default_ok) or isinstance(value, cls):
        return value
    none = " or None (the default)" if default_ok else ""
    raise ValueError(
        f"{name} = {value!r:.120} is not a {cls.__name__}; admissible: a {cls.__name__}{none}"
    )
