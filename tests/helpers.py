"""Helpers shared by the tests: random admissible states, small models, finite-difference
Jacobians (imported as ``from helpers import ...``; pytest puts tests/ on the path)."""

from __future__ import annotations

import numpy as np

from artery_dae.ends import EndPressures
from artery_dae.layouts import make_model as _make_model
from artery_dae.model import SemiDiscreteDAE
from artery_dae.params import GridParameters, PhysicalParameters


def random_state(
    model: SemiDiscreteDAE, rng: np.random.Generator
) -> tuple[np.ndarray, np.ndarray]:
    """A random admissible state: inflated tube, stretched wall, some flow, random rates."""
    lay = model.layout
    m = model.n - 1
    y = np.empty(model.size)
    nu = lay.indices("u").size
    y[lay.indices("u")] = 0.1 * rng.random(nu) - 0.02
    # The radius's noise in proportion to the local cells (1 on a uniform grid), so that
    # R_x and R_xx stay moderate on a graded grid's small end cells.
    cells = 0.5 * (lay.x[2:] - lay.x[:-2]) / model.dx
    y[lay.indices("R")] = 1.0 + 0.08 * rng.random(m) * cells
    # S increasing with slope near 1 (on the layout's own cells, which a graded grid
    # varies), so that lambda1 stays near 1.
    dS = (1.0 + 0.04 * (rng.random(model.n) - 0.5)) * np.diff(lay.x)
    S = np.concatenate([[0.0], np.cumsum(dS)])
    S *= model.physics.L_u / S[-1]
    y[lay.indices("S")] = S[1:-1]
    y[lay.indices("p")] = model.physics.p_ref + rng.standard_normal(m)
    yp = 0.2 * rng.standard_normal(model.size)
    return y, yp


def make_model(
    n: int = 10, pressures: EndPressures | None = None, layout: str = "staggered", **physics
) -> SemiDiscreteDAE:
    ph = PhysicalParameters(**physics)
    if pressures is None:
        pressures = EndPressures(ph.p_ref, ph.p_ref)
    return _make_model(ph, GridParameters(n=n, layout=layout), pressures)


def fd_jacobians(model: SemiDiscreteDAE, t: float, y: np.ndarray, yp: np.ndarray, h: float = 1e-6):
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


def assert_jacobians_match(model: SemiDiscreteDAE, t: float, y: np.ndarray, yp: np.ndarray,
                           rel: float = 1e-6) -> None:
    """dF/dy and dF/dy' of the model against central differences (to ``rel`` of the largest
    entry), and nothing outside the declared pattern."""
    J_y, J_yp = model.jacobian_values(t, y, yp)
    FD_y, FD_yp = fd_jacobians(model, t, y, yp)
    assert np.abs(model.to_dense(J_y) - FD_y).max() <= rel * np.abs(FD_y).max()
    assert np.abs(model.to_dense(J_yp) - FD_yp).max() <= rel * max(1.0, np.abs(FD_yp).max())
    outside = np.ones_like(FD_y, dtype=bool)
    outside[model.rows, model.cols] = False
    assert np.abs(FD_y[outside]).max() == 0.0 and np.abs(FD_yp[outside]).max() == 0.0
