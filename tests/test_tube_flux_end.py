"""The tube law's flux end: the frozen spectrum about a steady flow.

With the end node's kinetic energy of (M) taken from the extrapolated velocity
1.5 v_0 - 0.5 v_1, a flux inlet made modes grow about a steady flow (here u / c0 = 0.19,
n = 60: growth rate 0.95); with K_end = (Q / R_end^2)^2 / 2, the flux's own, every mode
is neutral or decays (``docs/layouts.md``, "The flux end's kinetic energy").

A flux outlet with a pressure inlet is another matter: there the continuum itself
amplifies, each round trip by (c0 + U) / (c0 - U) (Q' = 0 reflects a wave of A' = a as
one of A' = a (c0 + U) / (c0 - U)), and the rate does not depend on the grid. (That
estimate, ln((c0 + U) / (c0 - U)) (c0^2 - U^2) / (2 L c0), is 0.29 here against 0.467
measured: the state is the viscous steady flow, not the inviscid model's, so the
waves' speeds and U vary along the tube; the test checks only that the rate is the
grid's limit.)
"""

import numpy as np
import pytest
import scipy.linalg as sl

from artery_dae import GridParameters, PhysicalParameters
from artery_dae.ends import Ends, PrescribedPressure
from artery_dae.ends_flow import PrescribedFlow
from artery_dae.layouts import make_model
from artery_dae.problem import consistent_start, steady_flow


def _growth_rates(ends_of, n=60, Q=0.6):
    """Re(s) of the generalized eigenproblem (dF/dy + s dF/dy') v = 0 about the steady
    flow Q of an elastic, inviscid tube law (beta = 20: c0 = 3.16)."""
    physics = PhysicalParameters(wall="tube", beta=20.0, gamma=0.0, p_ref=10.0)
    grid = GridParameters(n=n)
    _, y_steady, dp = steady_flow(physics.replace(Re=100.0), grid, Q, 10.0)
    model = make_model(physics, grid, ends_of(Q, 10.0 + dp))
    y, yp = consistent_start(model, 0.0, model.embed(y_steady))
    J_y, J_yp = model.jacobian_values(0.0, y, yp)
    s = sl.eigvals(-model.to_dense(J_y), model.to_dense(J_yp))
    s = s[np.isfinite(s) & (np.abs(s) < 1e8)]  # the algebraic rows: infinite s
    return s.real, np.abs(s).max()


def test_no_mode_grows_about_a_steady_flow_with_a_flux_inlet():
    rates, s_max = _growth_rates(
        lambda Q, p_in: Ends(PrescribedFlow(Q), PrescribedPressure(10.0)))
    # Neutral modes sit at round-off (1e-13 at Q = 0); the largest rate measured is
    # -0.019, and it was +0.95 with the extrapolated K_end.
    assert rates.max() < 1e-9 * s_max


def test_a_flux_outlet_grows_alike_on_every_grid():
    def ends_of(Q, p_in):
        return Ends(PrescribedPressure(p_in), PrescribedFlow(Q))

    coarse = _growth_rates(ends_of, n=30)[0].max()
    fine = _growth_rates(ends_of, n=120)[0].max()
    # Measured 0.4665 and 0.4672: the continuum's growth, not a grid mode's.
    assert coarse > 0.1
    assert fine == pytest.approx(coarse, rel=0.01)
