"""Quantities of a run, by name, read off a :class:`~artery_dae.solution.Solution`.

A quantity is a scalar, a time series (at the run's output times) or a
profile (at the grid's nodes). :func:`measure` reads one; :func:`difference`
is the distance between two readings of the same quantity from runs that
differ in grid or time accuracy: the largest absolute difference, over the
common output times for a series, over the coarser grid's nodes for a
profile (the finer profile interpolated there; the nodes of n are a subset of
those of 2n, so for doubling grids this is exact sampling).

Names (:data:`QUANTITIES`):

- ``R_mid``: R(L/2, t), ``p_mid``: p(L/2, t) (series);
- ``R_final``: R(x, T) (profile);
- ``St_star``, ``decay_rate``, ``R_inf``: the natural oscillation of a
  relaxation run (:func:`artery_dae.analysis.natural_oscillation`);
- ``amp_R_mid``, ``amp_p_mid``: the amplitudes of a forced run at the
  forcing frequency (:func:`artery_dae.analysis.forced_amplitudes`).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from ..analysis import forced_amplitudes, natural_oscillation
from ..solution import Solution

SCALAR, SERIES, PROFILE = "scalar", "series", "profile"
#: name -> kind
QUANTITIES = {
    "R_mid": SERIES, "p_mid": SERIES, "R_final": PROFILE, "St_star": SCALAR,
    "decay_rate": SCALAR, "R_inf": SCALAR, "amp_R_mid": SCALAR, "amp_p_mid": SCALAR,
}


@dataclass(frozen=True)
class Reading:
    """One quantity read off one run.

    Attributes
    ----------
    name : str
    value : float or array
        A float for a scalar; the values at ``where`` for a series or profile.
    where : array or None
        The output times (series) or nodes (profile); None for a scalar.
    """

    name: str
    value: float | np.ndarray
    where: np.ndarray | None = None

    @property
    def kind(self) -> str:
        return QUANTITIES[self.name]


def atol_of(rtol: float) -> float:
    """The studies' absolute tolerance rtol / 100, rounded to 12 digits (1e-11 for 1e-9,
    not 1.0000000000000001e-11, so that labels and tables read as given)."""
    return float(f"{rtol * 1e-2:.12g}")


def check_quantities(names: Sequence[str] | str) -> tuple[str, ...]:
    """The names as a tuple, each checked.

    Raises
    ------
    ValueError
        An empty list or an unknown name.
    """
    names = (names,) if isinstance(names, str) else tuple(names)
    if not names:
        raise ValueError(f"quantities = {list(names)} is empty; admissible: one or more of "
                         f"{', '.join(QUANTITIES)}")
    for name in names:
        if name not in QUANTITIES:
            raise ValueError(f"quantity = {name!r} is not known; admissible: "
                             f"{', '.join(QUANTITIES)}")
    return names


def measure(sol: Solution, name: str) -> Reading:
    """The quantity ``name`` of a run.

    Raises
    ------
    ValueError
        An unknown name; an oscillation measure of the wrong scenario or of a
        run too short for it.
    RuntimeError
        The natural oscillation could not be fitted.
    """
    check_quantities(name)
    if name == "R_mid":
        return Reading(name, np.asarray(sol.R_mid, dtype=float), np.asarray(sol.t))
    if name == "p_mid":
        return Reading(name, np.asarray(sol.p_mid, dtype=float), np.asarray(sol.t))
    if name == "R_final":
        return Reading(name, np.asarray(sol.R[-1], dtype=float), np.asarray(sol.x))
    if name in ("amp_R_mid", "amp_p_mid"):
        return Reading(name, float(forced_amplitudes(sol)[name]))
    if sol.scenario.kind != "relaxation":
        raise ValueError(f"quantity = {name!r} needs scenario = 'relaxation'; got "
                         f"{sol.scenario.kind!r}")
    return Reading(name, float(getattr(natural_oscillation(sol), name)))


def on_common_points(coarse: Reading, fine: Reading) -> tuple[np.ndarray, np.ndarray]:
    """The two readings' values where both are known: the coarser's points (``fine``
    interpolated linearly there, which is exact sampling where its points include them).

    A scalar gives two one-element arrays.
    """
    if coarse.kind == SCALAR:
        return np.atleast_1d(float(coarse.value)), np.atleast_1d(float(fine.value))
    a, b = np.asarray(coarse.value), np.asarray(fine.value)
    if coarse.where.shape == fine.where.shape and np.allclose(coarse.where, fine.where,
                                                              rtol=0, atol=1e-12):
        return a, b
    keep = (coarse.where >= fine.where[0] - 1e-12) & (coarse.where <= fine.where[-1] + 1e-12)
    return a[keep], np.interp(coarse.where[keep], fine.where, b)


def difference(coarse: Reading, fine: Reading) -> float:
    """max |fine - coarse| on the coarser reading's points (absolute value for a scalar)."""
    a, b = on_common_points(coarse, fine)
    if a.size == 0:
        raise ValueError(f"quantity = {coarse.name!r}: the two runs have no common output "
                         "points; admissible: runs over the same time span")
    return float(np.max(np.abs(b - a)))
