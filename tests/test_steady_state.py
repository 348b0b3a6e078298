"""The steady states of the discretisation against the continuous membrane equations."""

import numpy as np
import pytest

from artery_dae import GridParameters, IDAOptions, PhysicalParameters, simulate
from artery_dae.ends import EndPressures
from artery_dae.problem import steady_state
from artery_dae.reference import static_membrane

LAYOUTS = ["staggered", "paper"]


def _static_R_mid(physics, n, layout):
    """Discrete static membrane under uniform p_ref (u = 0), by Newton on the residual."""
    model, y = steady_state(physics.replace(Re=1.0), GridParameters(n=n, layout=layout),
                            EndPressures(physics.p_ref, physics.p_ref))
    return model.fields(0.0, y)["R"][n // 2]


@pytest.mark.parametrize("layout", LAYOUTS)
@pytest.mark.parametrize("c", [5.0, 50.0, 500.0])
def test_relaxation_run_reaches_the_membrane_equilibrium(c, layout):
    """R(1, t_end) of an IDA relaxation run against solve_bvp on the continuous equations.

    The run keeps a constant flux Q (inviscid: the flow does not stop), so the
    reference is the steady membrane with that flux (Bernoulli pressure); with
    Q = 0 it is the static membrane under uniform p_ref.  Admissible error: the
    discretisation error of the same grid (the discrete static state against
    the static BVP, measured here) plus what is still ringing at t_end.
    """
    n = 100
    ph = PhysicalParameters(c=c, gamma=8.0)
    sol = simulate(ph, GridParameters(n=n, layout=layout), t_end=10.0,
                   options=IDAOptions(rtol=1e-8, atol=1e-10), dt_out=0.01)
    Q = sol.flow_rate[-1, [0, -1]]
    assert Q.min() > 0.0
    assert abs(Q[0] - Q[1]) < 1e-3 * Q.mean()
    R_run = sol.R_mid[-1]
    R_ref = static_membrane(ph, Q=float(Q.mean())).sol(1.0)[0]
    disc = abs(_static_R_mid(ph, n, layout) - static_membrane(ph).sol(1.0)[0])
    ringing = np.ptp(sol.R_mid[sol.t >= 9.0])
    assert abs(R_run - R_ref) <= 2.0 * disc + ringing + 1e-9
    # And the deformation itself is right to better than 1e-4 relative.
    assert abs(R_run - R_ref) <= 1e-4 * (R_ref - 1.0)


@pytest.mark.parametrize(
    "c, grids",
    [
        (5.0, (50, 100, 200, 400)),
        # The clamped-end layers are thinner for stiffer walls: n >= 100 for c = 50.
        (50.0, (100, 200, 400, 800)),
    ],
)
@pytest.mark.parametrize("layout", LAYOUTS)
def test_spatial_order_of_the_steady_deformation(c, grids, layout):
    ph = PhysicalParameters(c=c)
    R = np.array([_static_R_mid(ph, n, layout) for n in grids])
    d = np.diff(R)
    orders = np.log2(d[:-1] / d[1:])
    assert np.all(np.abs(orders - 2.0) <= 0.2), orders
    # The error against the continuous solution shrinks at the same order.
    err = np.abs(R - static_membrane(ph).sol(1.0)[0])
    assert np.all(np.abs(np.log2(err[1:-1] / err[2:]) - 2.0) <= 0.2), err


@pytest.mark.parametrize("c", [5.0, 50.0, 1000.0])
def test_reference_bvp_satisfies_its_equations(c):
    """The reference itself: boundary conditions, symmetry about L/2, the plateau value."""
    ph = PhysicalParameters(c=c)
    ref = static_membrane(ph)
    R, a, S, b = ref.sol(np.array([0.0, 0.5, 1.0, 1.5, 2.0]))
    np.testing.assert_allclose(R[[0, -1]], 1.0, atol=1e-10)
    np.testing.assert_allclose([S[0], S[-1]], [0.0, ph.L_u], atol=1e-10)
    assert R[1] == pytest.approx(R[3], abs=1e-9) and abs(a[2]) < 1e-8
    assert R[2] > 1.0
    # Far from the clamped ends a long tube inflates uniformly: T2e(l1, R)/R = p_ref there.
    l1 = np.sqrt(1 + a[2] ** 2) / b[2]
    T2 = ph.wall_law.tensions(l1, R[2])[1]
    assert T2 / R[2] == pytest.approx(ph.p_ref, rel=1e-3)
