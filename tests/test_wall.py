import numpy as np
import pytest

from artery_dae.wall import strain_energy, tensions, tensions_and_derivatives

C1, C3 = 11.82, 1.18


@pytest.fixture
def stretches():
    rng = np.random.default_rng(1)
    return 0.95 + 0.2 * rng.random(50), 0.95 + 0.25 * rng.random(50)


@pytest.mark.parametrize("c", [5.0, 50.0, 1000.0])
def test_tensions_are_derivatives_of_the_strain_energy(stretches, c):
    """Eq. (2.2): T1e = (1/l2) dw/dl1, T2e = (1/l1) dw/dl2, against differences of w."""
    l1, l2 = stretches
    h = 1e-6
    dw1 = (strain_energy(l1 + h, l2, c, C1, C3) - strain_energy(l1 - h, l2, c, C1, C3)) / (2 * h)
    dw2 = (strain_energy(l1, l2 + h, c, C1, C3) - strain_energy(l1, l2 - h, c, C1, C3)) / (2 * h)
    T1, T2 = tensions(l1, l2, c, C1, C3)
    np.testing.assert_allclose(T1, dw1 / l2, rtol=1e-6, atol=1e-9 * c)
    np.testing.assert_allclose(T2, dw2 / l1, rtol=1e-6, atol=1e-9 * c)


@pytest.mark.parametrize("c", [5.0, 50.0, 1000.0])
def test_tension_derivatives_against_finite_differences(stretches, c):
    l1, l2 = stretches
    h = 1e-6
    w = tensions_and_derivatives(l1, l2, c, C1, C3)
    p1 = tensions(l1 + h, l2, c, C1, C3)
    m1 = tensions(l1 - h, l2, c, C1, C3)
    p2 = tensions(l1, l2 + h, c, C1, C3)
    m2 = tensions(l1, l2 - h, c, C1, C3)
    scale = np.abs(w.dT1e_dlambda1).max()
    for analytic, fd in [
        (w.dT1e_dlambda1, (p1[0] - m1[0]) / (2 * h)),
        (w.dT1e_dlambda2, (p2[0] - m2[0]) / (2 * h)),
        (w.dT2e_dlambda1, (p1[1] - m1[1]) / (2 * h)),
        (w.dT2e_dlambda2, (p2[1] - m2[1]) / (2 * h)),
    ]:
        np.testing.assert_allclose(analytic, fd, rtol=1e-6, atol=1e-8 * scale)


def test_both_tension_functions_agree(stretches):
    l1, l2 = stretches
    w = tensions_and_derivatives(l1, l2, 50.0, C1, C3)
    T1, T2 = tensions(l1, l2, 50.0, C1, C3)
    np.testing.assert_allclose(T1, w.T1e, rtol=1e-13)
    np.testing.assert_allclose(T2, w.T2e, rtol=1e-13)


def test_unstretched_wall_carries_no_tension():
    T1, T2 = tensions(1.0, 1.0, 50.0, C1, C3)
    assert T1 == 0.0 and T2 == 0.0
    assert strain_energy(1.0, 1.0, 50.0, C1, C3) == 0.0
