"""The layout screen: a layout left out of the competition before any trial, for a
growing mode in its linear spectrum about the run's own start (:mod:`artery_dae.targeted`)."""

from __future__ import annotations

from collections.abc import Callable

from ..grid_modes import GROWING
from ..grid_modes import growth_rate as start_growth_rate
from .settings import PILOT_N, scheme_order

#: The second-order layout whose growth at the same start is the continuum's (a steady flow
#: can make the continuum's own modes grow a little: staggered +0.018 at c = 1000, gamma = 0).
REFERENCE_LAYOUT = "staggered"


def unstable_layout(layout: str, start_of: Callable[[str, int], tuple], n: int = PILOT_N
                    ) -> str | None:
    """The reason to leave ``layout`` out of a layout competition, or None.

    Parameters
    ----------
    layout : str
    start_of : callable (layout, n) -> (model, y0, yp0)
        The run's model on n cells in that layout and its consistent start
        (:func:`artery_dae.targeted.solve.run_start`).
    n : int
        The grid of the screen (the coarsest pilot).

    A layout of scheme order above 2 is left out when its frozen spectrum about the run's
    start on n cells has a mode growing faster than the second-order layout's at the same
    start (:data:`REFERENCE_LAYOUT`) by more than :data:`GROWING` (about 0.1 s each at n =
    32). Measured on n = 32, staggered4 on its graded grid: no mode grows about the static
    state on c 5..1000, gamma 0..8; about the viscous steady flow a relaxation run starts
    from, at gamma = 0, it grew at +3.4 (c = 50) and +0.51 (c = 1000) against staggered's
    +0.001 and +0.004 before its flow dissipation, -1e-5 and +1e-4 with it; where it still
    grew (c = 1000 on n = 20 and 24) the layout refuses the grid itself, its end cells being
    too coarse for the clamped-end layer (``Staggered4DAE.max_end_cell``; docs/layouts.md,
    "Coarse end cells"). The
    second-order layouts are not checked. A start that cannot be computed (a case the
    layout's model does not take) gives None: the layout's first pilot then refuses the
    case itself.
    """
    if scheme_order(layout)[0] <= 2.0:
        return None
    try:
        rate = start_growth_rate(*start_of(layout, n))
        base = max(0.0, start_growth_rate(*start_of(REFERENCE_LAYOUT, n)))
    except (ValueError, RuntimeError):
        return None
    if rate <= base + GROWING:
        return None
    return (f"its linear spectrum on n = {n} about the run's start has a growing mode, "
            f"Re(s) = {rate:.3g} against {base:.3g} in {REFERENCE_LAYOUT} (staggered4 grows "
            "about a steady flow at gamma = 0: docs/layouts.md)")
