"""Observed orders of convergence from the differences of a refined sequence.

Shared by the convergence studies (:mod:`artery_dae.studies.convergence`) and the
targeted runs (:mod:`artery_dae.targeted`), which sit below the studies in the
package's data flow.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np


def observed_orders(differences: Sequence[float], h: Sequence[float]) -> np.ndarray:
    """Observed orders p_k from successive differences of a sequence refined in h.

    With q_k = q + C h_k^p, the differences d_k = |q_(k+1) - q_k| satisfy
    d_k / d_(k+1) = (h_k^p - h_(k+1)^p) / (h_(k+1)^p - h_(k+2)^p). For a constant
    ratio r = h_k / h_(k+1) (grids doubling: r = 2) this is r^p, and
    p_k = log(d_k / d_(k+1)) / log r (log2 for doubling). For a non-constant ratio
    the equation is solved for p by bisection on (0, 30].

    Parameters
    ----------
    differences : sequence of float, length m - 1
        d_0 ... d_(m-2).
    h : sequence of float, length m
        The steps of the m levels, strictly decreasing and positive.

    Returns
    -------
    array, length m - 2
        p_k for the triple of levels k, k+1, k+2; NaN where a difference is 0
        or not finite, or where no order in (0, 30] fits.

    Raises
    ------
    ValueError
        ``h`` not positive and strictly decreasing, or lengths that do not match.
    """
    d = np.asarray(differences, dtype=float)
    h = np.asarray(h, dtype=float)
    if h.ndim != 1 or d.shape != (max(h.size - 1, 0),):
        raise ValueError(f"differences of length {d.size} for {h.size} levels; admissible: "
                         "one difference fewer than levels")
    if np.any(~np.isfinite(h)) or np.any(h <= 0) or np.any(np.diff(h) >= 0):
        raise ValueError(f"h = {h.tolist()} is not refining; admissible: positive, strictly "
                         "decreasing steps")
    out = np.full(max(h.size - 2, 0), np.nan)
    for k in range(out.size):
        a, b = d[k], d[k + 1]
        if not (np.isfinite(a) and np.isfinite(b) and a > 0 and b > 0):
            continue
        r1, r2 = h[k] / h[k + 1], h[k + 1] / h[k + 2]
        if math.isclose(r1, r2, rel_tol=1e-9):
            out[k] = math.log(a / b) / math.log(r1)
        else:
            out[k] = _solve_order(a / b, r1, r2)
    return out


def _solve_order(ratio: float, r1: float, r2: float) -> float:
    """p with (r1^p - 1) / (1 - r2^-p) = ratio (increasing in p), or NaN if none in (0, 30]."""
    def g(p: float) -> float:
        return (r1 ** p - 1.0) / (1.0 - r2 ** -p) - ratio

    lo, hi = 1e-6, 30.0
    if g(lo) > 0 or g(hi) < 0:
        return float("nan")
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if g(mid) < 0 else (lo, mid)
    return 0.5 * (lo + hi)
