"""Shared helpers for the tests."""

from __future__ import annotations

import numpy as np

from artery_dae.boundary import EndPressures
from artery_dae.model import ArteryDAE
from artery_dae.params import GridParameters, PhysicalParameters


def random_state(model: ArteryDAE, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    """A random admissible state: inflated tube, stretched wall, some flow, random rates."""
    lay = model.layout
    m = model.n - 1
    y = np.empty(model.size)
    y[0], y[-1] = 0.05 + 0.1 * rng.random(2)
    block = lay.inner_block(y)
    block[:, 0] = 0.1 * rng.random(m) - 0.02
    block[:, 1] = 1.0 + 0.08 * rng.random(m)
    # S increasing with slope near 1, so that lambda1 stays near 1.
    dS = (1.0 + 0.04 * (rng.random(model.n) - 0.5)) * model.dx
    S = np.concatenate([[0.0], np.cumsum(dS)])
    S *= model.physics.L_u / S[-1]
    block[:, 2] = S[1:-1]
    block[:, 3] = model.physics.p_ref + rng.standard_normal(m)
    yp = 0.2 * rng.standard_normal(model.size)
    return y, yp


def make_model(n: int = 10, pressures: EndPressures | None = None, **physics) -> ArteryDAE:
    ph = PhysicalParameters(**physics)
    if pressures is None:
        pressures = EndPressures(ph.p_ref, ph.p_ref)
    return ArteryDAE(ph, GridParameters(n=n), pressures)


def fd_jacobians(model: ArteryDAE, t: float, y: np.ndarray, yp: np.ndarray, h: float = 1e-6):
    """Central finite differences of F with respect to y and y' (dense)."""
    N = model.size
    Jy = np.empty((N, N))
    Jyp = np.empty((N, N))
    for j in range(N):
        e = np.zeros(N)
        e[j] = h * max(1.0, abs(y[j]))
        Jy[:, j] = (model.residual(t, y + e, yp) - model.residual(t, y - e, yp)) / (2 * e[j])
        e[j] = h * max(1.0, abs(yp[j]))
        Jyp[:, j] = (model.residual(t, y, yp + e) - model.residual(t, y, yp - e)) / (2 * e[j])
    return Jy, Jyp
