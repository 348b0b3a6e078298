"""The paper's membrane in a physiological scene: its unstrained radius and its wave speed.

A scene states the vessel's radius at its reference pressure P_d (the model's p_ref = 10,
radius 1 with R0 = r_d). The membrane is unstrained at R_u: :func:`unstrained_radius` finds
the R_u whose uniform inflation under p_ref is R = 1 (``reference.uniform_inflation``:
T2e(1, R / R_u) / R = p_ref at lambda1 = 1), so that the clamped ends, held at R = 1, sit at
the reference state as the tube law's do.

:func:`wave_speed` is the membrane's linear (long-wave) wave speed about the uniform
inflation under a pressure p, from the package's dispersion relation
(:func:`artery_dae.dispersion.continuum_dispersion`, elastic, at a wavenumber k much
below 1 / L); :func:`match_c` chooses c so that it equals a given speed (the tube law's at
the scene's mean pressure: the ``carotid-membrane`` scene, ``docs/scenes.md``).

A bound (``docs/scenes.md``): at lambda1 = 1 the exponential law's hoop tension is
T2e = 2 c c1 lambda E e^(c1 E^2), E = (lambda^2 - 1) / 2, and the long-wave speed
c_w^2 = (R / 2) dp/dR is about (p / 2) lambda^2 (1 / E + 2 c1 E) >= p lambda^2 sqrt(2 c1):
with the paper's c1 = 11.82 no c gives c_w^2 / p below about 6.7 (9.14 at p = 12.6), while
the carotid's tube law has rho c0^2 / P_mean = 3.39. :func:`match_c` raises a ValueError
naming the smallest reachable speed when the target is below it.
"""

from __future__ import annotations

import numpy as np

from artery_dae.dispersion import continuum_dispersion
from artery_dae.params import PhysicalParameters
from artery_dae.reference import uniform_inflation

#: The wavenumber of the long-wave speed: far below the scenes' 1 / L (1 / 42 for the
#: carotid) and their pulses' 2 pi / (c0 T) (2.6e-3 for the carotid's fundamental).
K_LONG = 1e-4


def _membrane(c: float, c1: float, c3: float, R_u: float, p: float) -> PhysicalParameters:
    return PhysicalParameters(c=c, c1=c1, c3=c3, gamma=0.0, R_u=R_u, p_ref=p,
                              allow_inadmissible_c=True)


def unstrained_radius(c: float, c1: float, c3: float, p_ref: float = 10.0) -> float:
    """The R_u whose uniform inflation under ``p_ref`` is R = 1 (the exponential law).

    Raises
    ------
    ValueError
        No such R_u in (0.34, 1): the membrane is too soft to hold p_ref at R = 1
        with a stretch below 3.
    """
    from scipy.optimize import brentq  # as reference.uniform_inflation: not at import

    def excess(R_u: float) -> float:
        try:
            return uniform_inflation(_membrane(c, c1, c3, R_u, p_ref)) - 1.0
        except ValueError:  # no inflation below 3 R_u (> 1): far beyond R = 1
            return 1.0

    try:
        return float(brentq(excess, 0.34, 1.0 - 1e-12, xtol=1e-15, rtol=1e-15))
    except ValueError:
        raise ValueError(f"c = {c!r} with c1 = {c1!r}, c3 = {c3!r}: no unstrained radius "
                         f"inflates to R = 1 under p_ref = {p_ref!r}; admissible: a stiffer "
                         "membrane (larger c)") from None


def wave_speed(c: float, c1: float, c3: float, R_u: float, p: float, k: float = K_LONG
               ) -> float:
    """The membrane's linear wave speed |Im s| / k about the uniform inflation under ``p``
    (model units; the elastic wall, the long-wave limit at the default k)."""
    s = continuum_dispersion(_membrane(c, c1, c3, R_u, p), k)[0]
    return float(np.max(np.abs(s.imag)) / k)


def match_c(target: float, p: float, c1: float, c3: float, p_ref: float = 10.0,
            c_range: tuple[float, float] = (0.5, 5000.0)) -> tuple[float, float]:
    """The c (and its unstrained radius R_u, :func:`unstrained_radius`) for which the
    membrane's long-wave speed under the pressure ``p`` is ``target`` (model units).

    The speed is not monotone in c (a soft membrane is far inflated, where the exponential
    stiffens): the root taken is the one above the c of the smallest speed, the stiffer
    branch, found on a geometric grid of ``c_range``.

    Returns
    -------
    c, R_u

    Raises
    ------
    ValueError
        The target is below the smallest speed the law reaches (naming it).
    """
    from scipy.optimize import brentq

    def speed(c: float) -> float:
        return wave_speed(c, c1, c3, unstrained_radius(c, c1, c3, p_ref), p)

    def speed_or_nan(c: float) -> float:
        try:
            return speed(c)
        except ValueError:  # too soft: no unstrained radius (the grid's low end)
            return float("nan")

    grid = np.geomspace(*c_range, 60)
    speeds = np.array([speed_or_nan(c) for c in grid])
    if np.isnan(speeds).all():
        raise ValueError(f"c_range = {c_range!r} holds no c with an unstrained radius; "
                         "admissible: a range of stiffer membranes")
    i = int(np.nanargmin(speeds))
    if speeds[i] > target or speeds[-1] < target:
        raise ValueError(
            f"wave speed = {target:.6g} at p = {p:.6g} is out of reach of the membrane "
            f"with c1 = {c1!r}, c3 = {c3!r}; admissible: a speed in [{speeds[i]:.6g}, "
            f"{speeds[-1]:.6g}] (c in {c_range}), or a smaller c1")
    c = float(brentq(lambda x: speed(x) - target, grid[i], grid[-1], xtol=1e-13,
                     rtol=1e-14))
    return c, unstrained_radius(c, c1, c3, p_ref)
