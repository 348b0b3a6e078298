"""The targeted run's settings: the candidate rtols, the pilot grids, the safety factors
and the layouts' scheme orders (:mod:`artery_dae.targeted` says what each does)."""

from __future__ import annotations

import math

#: The candidate rtols, the pilots' first and decades down (each probed against the next).
RTOLS = (1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10)
#: rtol of the pilot grids of a second-order layout, and the loosest rtol chosen.
RTOL_PILOT = RTOLS[0]
#: Factor on the measured time difference (see :mod:`artery_dae.targeted`).
TIME_SAFETY = 2.0
#: The chosen rtol stays at least this many times above the round-off floor.
ROUND_OFF_MARGIN = 3.0
#: The share of the space budget aimed at (room for the fit of C).
SPACE_AIM = 0.9
#: The coarsest pilot grid (also the grid of the time probes).
PILOT_N = 32
#: The pilot doubling stops once the grid needed is at most this many times the last.
PILOT_REACH = 16
#: The pilots stop doubling here whatever the order.
PILOT_MAX = 1024
#: The pilot doubling stops at a difference below this many times the pilots' time
#: error bound tau(rtol_pilot) (already 2 * 10/9 of the probed difference): it would
#: measure rtol, not the grid. 10 was tried first and stopped the staggered4 pilots of
#: c = 100 at 1e-7 on a genuine space difference (9.5e-8, at t = 0, where the time error
#: is zero) after an overshooting order 4.78: the estimate 9.0e-8 was below the true
#: error 1.02e-7 (docs/performance.md).
PILOT_NOISE = 1.0
#: Observed orders taken as asymptotic for a second-order layout.
ASYMPTOTIC = (1.8, 2.3)
#: layout -> (scheme order, window of observed orders taken as asymptotic); a layout
#: not named here is taken as second order. The window is -10 %, +15 % of the order.
SCHEME_ORDERS: dict[str, tuple[float, tuple[float, float]]] = {
    "staggered": (2.0, ASYMPTOTIC),
    "paper": (2.0, ASYMPTOTIC),
    "staggered4": (4.0, (3.6, 4.6)),
}
#: The layouts of the opt-in competition (``layouts=TARGET_LAYOUTS``, ``--target-layouts
#: staggered staggered4``), the default first.
TARGET_LAYOUTS = ("staggered", "staggered4")
#: Factor on the space estimate when the pilots stop at PILOT_MAX with an observed order
#: outside the window (a guard: none of the measured cases needs it).
NOT_ASYMPTOTIC_SAFETY = 2.0
N_MAX = 8192
MAX_REFINES = 3


def scheme_order(layout: str) -> tuple[float, tuple[float, float]]:
    """The scheme order of ``layout`` and its window of asymptotic observed orders
    (:data:`SCHEME_ORDERS`; second order for a layout not named there)."""
    return SCHEME_ORDERS.get(layout, (2.0, ASYMPTOTIC))


def pilot_rtol(order: float, target_error: float) -> float:
    """The rtol of the pilots of a layout of scheme ``order`` for ``target_error``.

    ``RTOL_PILOT`` for a second-order layout (its pilot differences reach the target's
    size only on fine grids, far above the time error of rtol 1e-5). A higher order's
    differences fall to the target's size on the coarse pilots, so its pilots are at the
    decade at or below the target, from ``RTOL_PILOT`` down to ``RTOLS[2]`` (measured,
    c = 100, gamma = 4, t in [0, 5], staggered4: the pilot differences 128/256 are
    6.5e-7 while the time error at rtol 1e-5 is 3e-7 to 4e-7; at 1e-7 it is 6e-9).
    """
    if order <= 2.0:
        return RTOL_PILOT
    decade = 10.0 ** math.floor(math.log10(target_error) + 1e-9)
    return next((r for r in RTOLS[:3] if r <= decade * (1 + 1e-9)), RTOLS[2])
