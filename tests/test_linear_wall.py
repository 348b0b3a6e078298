"""The linear wall law, the small-strain limit of the exponential one (docs/model.md)."""

import numpy as np
import pytest

from artery_dae import GridParameters, PhysicalParameters
from artery_dae.modes import static_state
from artery_dae.reference import static_membrane, uniform_inflation
from artery_dae.walls import ExponentialWall, LinearWall


@pytest.mark.parametrize("c", [5.0, 50.0, 1000.0])
def test_linear_law_is_the_linearisation_of_the_exponential_law(c):
    """Same tensions (zero) and derivatives at lambda1 = lambda2 = 1; differences O(strain^2)."""
    exp = ExponentialWall(c=c, gamma=2.0, c1=11.82, c3=1.18)
    lin = LinearWall(c=c, gamma=2.0, c1=11.82, c3=1.18)
    we, wl = exp.tensions_and_derivatives(1.0, 1.0), lin.tensions_and_derivatives(1.0, 1.0)
    np.testing.assert_allclose(np.array(wl), np.array(we), rtol=1e-14, atol=1e-12 * c)
    assert wl.dT1e_dlambda1 == 2 * c * 11.82 and wl.dT1e_dlambda2 == 2 * c * 1.18
    # Along any direction of strain the difference is quadratic: halving the strain
    # quarters it (ratio 4 to within the cubic term).
    direction = np.array([[0.3, 1.0], [1.0, 0.2], [-0.5, 1.0]])
    err = []
    for eps in (1e-4, 5e-5):
        l1, l2 = 1.0 + eps * direction[:, 0], 1.0 + eps * direction[:, 1]
        err.append(np.abs(np.subtract(lin.tensions(l1, l2), exp.tensions(l1, l2))))
    np.testing.assert_allclose(err[0] / err[1], 4.0, rtol=1e-2)


@pytest.mark.parametrize("c", [5.0, 50.0, 1000.0])
@pytest.mark.parametrize("R_u", [1.0, 1.1])
def test_uniform_inflation_closed_form(c, R_u):
    """T2e(1, R/R_u) / R = p_ref, i.e. 2 c c1 (R/R_u - 1) = p_ref R: R = R_u / (1 - p_ref R_u /
    (2 c c1)). brentq stops within 2e-12 of the root."""
    ph = PhysicalParameters(c=c, R_u=R_u, wall="linear")
    closed = R_u / (1.0 - ph.p_ref * R_u / (2.0 * c * ph.c1))
    assert uniform_inflation(ph) == pytest.approx(closed, rel=0, abs=1e-11)


def _middle(c: float, layout: str, n: int, L: float = 20.0):
    """R and lambda1 at x = L/2 of the discrete static state of a long tube."""
    ph = PhysicalParameters(c=c, L=L, wall="linear")
    model, y = static_state(ph, GridParameters(n=n, layout=layout))
    f = model.fields(0.0, y)
    i = n // 2
    return ph, f["R"][i], model.dx / (f["S"][i + 1] - f["S"][i])


@pytest.mark.parametrize("layout", ["staggered", "paper"])
@pytest.mark.parametrize("c", [5.0, 50.0, 1000.0])
def test_middle_of_a_long_tube_is_the_uniform_inflation(layout, c):
    """In the middle of a tube 20 long the discrete static state is uniform (R_x = 0 there), so
    (P) reads T2e(lambda1, R/R_u) / R = p_ref: R = R_u (1 - (c3/c1)(lambda1 - 1)) / (1 - p_ref
    R_u / (2 c c1)), the closed form at the middle's axial stretch lambda1 (not 1: the end layers
    take up axial length, so lambda1 - 1 ~ 1/L, 2.25e-3 at c = 5; measured 2e-15 .. 2e-14 off at
    n = 1000 .. 4000, round-off).
    """
    ph, R, l1 = _middle(c, layout, n=2000)
    closed = ph.R_u * (1.0 - ph.c3 / ph.c1 * (l1 - 1.0)) / (1.0 - ph.p_ref * ph.R_u
                                                              / (2.0 * c * ph.c1))
    assert abs(R - closed) <= 1e-12
    assert 0.0 < l1 - 1.0 < 3e-3  # pulled: the layers' arc length


def test_middle_of_a_long_tube_converges_to_the_continuous_bvp():
    """R(L/2) against the continuous BVP (reference.py, same law, L = 20) at c = 5, the widest
    layers: second-order error, measured 7.5e-7 (n = 1000) and 1.77e-7 (n = 2000; 4.3e-8 at
    n = 4000). The BVP is good to 2e-9 (Richardson of n = 2000, 4000)."""
    ph, R1, _ = _middle(5.0, "staggered", n=1000)
    _, R2, _ = _middle(5.0, "staggered", n=2000)
    R_bvp = static_membrane(ph).sol(ph.L / 2)[0]
    e1, e2 = abs(R1 - R_bvp), abs(R2 - R_bvp)
    assert 1.8 <= np.log2(e1 / e2) <= 2.2
    assert e2 <= 2.0e-7
