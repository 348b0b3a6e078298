"""The linearised continuous model: dispersion relation and the estimate of St*.

Cheap (a cubic in s per wavenumber, numpy only, no grid and no eigensolver),
so that what needs only an estimate of the natural frequency (the trapezoid's
step check, the run summary) does not load the eigensolver of
:mod:`artery_dae.modes` and scipy.sparse with it.
"""

from __future__ import annotations

import numpy as np

from .params import PhysicalParameters
from .reference import uniform_inflation


def continuum_dispersion(
    physics: PhysicalParameters | None = None, k: np.ndarray | float = np.pi / 2.0
) -> np.ndarray:
    """Eigenvalues s(k) of the linearised continuous model on an infinite uniform tube.

    About the uniform inflation R0 under p_ref (lambda1 = 1, S_x = 1, u = 0,
    inviscid fluid), a perturbation ~ e^(i k x + s t) obeys (derivation in
    ``docs/layouts.md``)

        s^2 + (R0 k^2 / 2) Z(s, k) = 0,
        Z = k^2 T1 - T2 / R0^2 + [(T2_1 + gamma s / 2) l + (T2_2 + gamma s) / R_u] / R0,
        l = -[(T1 - T2) / R0 + (T1_2 + gamma s / 2) / R_u] / (T1_1 + gamma s),

    with T_j the tensions and T_j_k = dT_je / dlambda_k at the base state;
    multiplied by (T1_1 + gamma s) it is a cubic in s: two wave roots and,
    for gamma > 0, one real root (the viscous relaxation of the axial strain).

    Parameters
    ----------
    physics : PhysicalParameters
    k : float or array
        Wavenumbers (rad per unit length), > 0. The clamped tube's n-th
        mode is near k = n pi / L.

    Returns
    -------
    array, shape (k.size, 3), complex: the roots for each k, sorted by
    imaginary part (the wave pair is s[:, 0] = conj(s[:, 2]) when it oscillates).
    """
    physics = PhysicalParameters() if physics is None else physics
    k = np.atleast_1d(np.asarray(k, dtype=float))
    if not np.all(np.isfinite(k) & (k > 0)):
        raise ValueError(f"k = {k!r} is out of range; admissible: finite wavenumbers > 0")
    R0 = uniform_inflation(physics)
    Ru, g = physics.R_u, physics.gamma
    w = physics.wall_law.tensions_and_derivatives(1.0, R0 / Ru)
    T1, T2 = float(w.T1e), float(w.T2e)
    T11, T12 = float(w.dT1e_dlambda1), float(w.dT1e_dlambda2)
    T21, T22 = float(w.dT2e_dlambda1), float(w.dT2e_dlambda2)
    out = np.empty((k.size, 3), dtype=complex)
    for j, kj in enumerate(k):
        # D(s) = T1_1 + gamma s;  Z(s) D(s) = z0 D(s) + [(T2_1 + g s/2) N(s) + (T2_2 + g s) D(s)
        # / R_u] / R0 with N(s) = -[(T1 - T2)/R0 + (T1_2 + g s/2)/R_u]: polynomials in s.
        P = np.polynomial.Polynomial  # coefficients in increasing powers of s
        D = P([T11, g])
        N = -P([(T1 - T2) / R0 + T12 / Ru, 0.5 * g / Ru])
        z0 = float(kj * kj * T1 - T2 / R0**2)
        ZD = z0 * D + (P([T21, 0.5 * g]) * N + P([T22, g]) * D / Ru) / R0
        poly = P([0.0, 0.0, 1.0]) * D + (R0 * kj * kj / 2.0) * ZD
        roots = poly.roots()
        roots = np.concatenate([roots, np.full(3 - roots.size, np.nan + 0j)])
        out[j] = roots[np.argsort(roots.imag)]
    return out


def natural_frequency_estimate(physics: PhysicalParameters | None = None) -> float:
    """A cheap estimate of St*, the lowest natural frequency of the clamped tube.

    The frequency of the continuum's wave pair (:func:`continuum_dispersion`)
    at the wavenumber k = pi / L of the tube's lowest mode: a cubic in s, no
    grid and no eigensolver. Measured against the transients (docs/paper.md)
    it is within 0.5 % for c = 5..1000 and gamma = 0..8 (2.311 against 2.310
    at c = 5, 6.117 against 6.137 at c = 50, 27.06 against 27.15 at c = 1000).

    Returns
    -------
    float
        St* estimate, oscillations per unit time (NaN if the pair does not
        oscillate).
    """
    physics = PhysicalParameters() if physics is None else physics
    own = getattr(physics.wall_law, "natural_frequency", None)
    if own is not None:
        # A wall family other than the membrane gives its own estimate.
        return float(own(physics.L))
    s = continuum_dispersion(physics, np.pi / physics.L)[0]
    St = float(np.max(np.abs(s.imag))) / (2.0 * np.pi)
    return St if St > 0.0 else float("nan")
