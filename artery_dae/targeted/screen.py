"""The layout screen: a layout left out of the competition before any trial, for a
growing mode in its linear spectrum about the static state (:mod:`artery_dae.targeted`)."""

from __future__ import annotations

from typing import Any

from ..grid_modes import GROWING, largest_growth_rate
from .settings import PILOT_N, scheme_order


def unstable_layout(layout: str, physics: Any, n: int = PILOT_N) -> str | None:
    """The reason to leave ``layout`` out of a layout competition for ``physics``, or None.

    A layout of scheme order above 2 whose model on n cells has a growing mode about the
    static state, grid-scale or not (:func:`artery_dae.grid_modes.largest_growth_rate`,
    about 0.1 s at n = 32), is left out: measured, staggered4 at c = 100 grows at +83
    (gamma = 0), +65 (0.1), +30 (0.3) on n = 32, and at c = 1000, gamma = 0.3 at +3.9 in a
    mode that is not grid-scale (its run grows: docs/layouts.md, the stability map); none
    at gamma >= 0.5 or c <= 20. The second-order layouts have none, and are not checked. A
    spectrum that cannot be computed (a case the layout's model does not take, no static
    state) gives None: the layout's first pilot then refuses the case itself.
    """
    if scheme_order(layout)[0] <= 2.0:
        return None
    try:
        rate = largest_growth_rate(layout, physics, n)
    except (ValueError, RuntimeError):
        return None
    if rate <= GROWING:
        return None
    return (f"its linear spectrum on n = {n} about the static state (c = {physics.c:g}, "
            f"gamma = {physics.gamma:g}) has a growing mode, Re(s) = {rate:.3g} "
            "(staggered4 grows at gamma <= 0.3 for c >= 50 on n = 32: docs/layouts.md)")
