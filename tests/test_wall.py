import pickle

import numpy as np
import pytest

from artery_dae import PhysicalParameters
from artery_dae.walls import (
    GAMMA_MIN_POSITIVE,
    WALL_LAWS,
    ExponentialWall,
    WallLaw,
    check_c,
    check_gamma,
    make_wall,
    wall_class,
)

C1, C3 = 11.82, 1.18

#: The membrane family's laws (the tube law has no tensions: tests/test_tube.py).
MEMBRANES = sorted(n for n, cls in WALL_LAWS.items() if cls.family == "membrane")


def law(name: str = "exponential", c: float = 50.0, gamma: float = 2.0) -> WallLaw:
    return WALL_LAWS[name](c=c, gamma=gamma, c1=C1, c3=C3)


@pytest.fixture
def stretches():
    rng = np.random.default_rng(1)
    return 0.95 + 0.2 * rng.random(50), 0.95 + 0.25 * rng.random(50)


@pytest.mark.parametrize("c", [5.0, 50.0, 1000.0])
def test_tensions_are_derivatives_of_the_strain_energy(stretches, c):
    """Eq. (2.2): T1e = (1/l2) dw/dl1, T2e = (1/l1) dw/dl2, against differences of w."""
    l1, l2 = stretches
    w = law(c=c)
    h = 1e-6
    dw1 = (w.strain_energy(l1 + h, l2) - w.strain_energy(l1 - h, l2)) / (2 * h)
    dw2 = (w.strain_energy(l1, l2 + h) - w.strain_energy(l1, l2 - h)) / (2 * h)
    T1, T2 = w.tensions(l1, l2)
    np.testing.assert_allclose(T1, dw1 / l2, rtol=1e-6, atol=1e-9 * c)
    np.testing.assert_allclose(T2, dw2 / l1, rtol=1e-6, atol=1e-9 * c)


@pytest.mark.parametrize("name", MEMBRANES)
@pytest.mark.parametrize("c", [5.0, 50.0, 1000.0])
def test_tension_derivatives_against_finite_differences(stretches, name, c):
    l1, l2 = stretches
    wl = law(name, c=c)
    h = 1e-6
    w = wl.tensions_and_derivatives(l1, l2)
    p1 = wl.tensions(l1 + h, l2)
    m1 = wl.tensions(l1 - h, l2)
    p2 = wl.tensions(l1, l2 + h)
    m2 = wl.tensions(l1, l2 - h)
    scale = np.abs(w.dT1e_dlambda1).max()
    for analytic, fd in [
        (w.dT1e_dlambda1, (p1[0] - m1[0]) / (2 * h)),
        (w.dT1e_dlambda2, (p2[0] - m2[0]) / (2 * h)),
        (w.dT2e_dlambda1, (p1[1] - m1[1]) / (2 * h)),
        (w.dT2e_dlambda2, (p2[1] - m2[1]) / (2 * h)),
    ]:
        assert np.shape(analytic) == l1.shape
        np.testing.assert_allclose(analytic, fd, rtol=1e-6, atol=1e-8 * scale)


@pytest.mark.parametrize("name", MEMBRANES)
def test_both_tension_functions_agree(stretches, name):
    l1, l2 = stretches
    wl = law(name)
    w = wl.tensions_and_derivatives(l1, l2)
    T1, T2 = wl.tensions(l1, l2)
    np.testing.assert_allclose(T1, w.T1e, rtol=1e-13)
    np.testing.assert_allclose(T2, w.T2e, rtol=1e-13)


@pytest.mark.parametrize("name", MEMBRANES)
def test_unstretched_wall_carries_no_tension(name):
    T1, T2 = law(name).tensions(1.0, 1.0)
    assert T1 == 0.0 and T2 == 0.0


def test_unstretched_wall_stores_no_energy():
    assert law().strain_energy(1.0, 1.0) == 0.0


@pytest.mark.parametrize("name", MEMBRANES)
@pytest.mark.parametrize("gamma", [0.0, 2.0, 8.0])
def test_viscous_part_is_the_kelvin_voigt_law_of_eq_2_3(name, gamma):
    """T1v = gamma (l1t + l2t / 2), T2v = gamma (l2t + l1t / 2), and their coefficients."""
    rng = np.random.default_rng(4)
    l1t, l2t = rng.standard_normal((2, 20))
    w = law(name, gamma=gamma)
    T1v, T2v = w.viscous_tensions(l1t, l2t)
    np.testing.assert_allclose(T1v, gamma * (l1t + 0.5 * l2t), rtol=1e-14, atol=1e-14)
    np.testing.assert_allclose(T2v, gamma * (l2t + 0.5 * l1t), rtol=1e-14, atol=1e-14)
    np.testing.assert_array_equal(T1v, w.viscous_T1(l1t, l2t))
    np.testing.assert_array_equal(T2v, w.viscous_T2(l1t, l2t))
    # The coefficients are the derivatives of the (linear) viscous part.
    e = np.ones_like(l1t)
    np.testing.assert_allclose(w.viscous_T1(l1t + e, l2t) - T1v, w.dT1v_dlambda1t, atol=1e-13)
    np.testing.assert_allclose(w.viscous_T1(l1t, l2t + e) - T1v, w.dT1v_dlambda2t, atol=1e-13)
    np.testing.assert_allclose(w.viscous_T2(l1t + e, l2t) - T2v, w.dT2v_dlambda1t, atol=1e-13)
    np.testing.assert_allclose(w.viscous_T2(l1t, l2t + e) - T2v, w.dT2v_dlambda2t, atol=1e-13)
    assert (w.dT1v_dlambda1t, w.dT1v_dlambda2t, w.dT2v_dlambda1t, w.dT2v_dlambda2t) == (
        gamma, gamma / 2, gamma / 2, gamma)
    assert w.viscous == (gamma > 0.0)
    # In place, on the elastic tensions.
    T1, T2 = w.tensions(1.0 + 0.01 * e, 1.0 + 0.02 * e)
    T1e, T2e = T1.copy(), T2.copy()
    w.add_viscous_tensions(T1, T2, l1t, l2t)
    np.testing.assert_allclose(T1, T1e + T1v, rtol=1e-14, atol=1e-14)
    np.testing.assert_allclose(T2, T2e + T2v, rtol=1e-14, atol=1e-14)


def test_the_law_of_the_physical_parameters():
    ph = PhysicalParameters(c=20.0, gamma=3.0, c1=10.0, c3=2.0)
    w = ph.wall_law
    assert isinstance(w, ExponentialWall) and w.name == "exponential" == ph.wall
    assert (w.c, w.gamma, w.c1, w.c3) == (20.0, 3.0, 10.0, 2.0)
    assert make_wall(ph) == w and ph.wall_law is w
    assert ph.replace(c=30.0).wall_law.c == 30.0
    # Picklable (sweep workers) and equal after the round trip, its law included.
    back = pickle.loads(pickle.dumps(ph))
    assert back == ph and back.wall_law == w
    assert ph.to_dict()["wall"] == "exponential"


def test_wall_law_is_immutable():
    with pytest.raises(AttributeError):
        law().c = 10.0


@pytest.mark.parametrize("wall", ["elastic", "", 3, None, "Exponential"])
def test_unknown_wall_law_is_refused(wall):
    with pytest.raises(ValueError, match=rf"^wall = .* is not known; admissible: "
                       rf"{', '.join(WALL_LAWS)}$"):
        PhysicalParameters(wall=wall)
    with pytest.raises(ValueError, match="^wall = "):
        wall_class(wall)


@pytest.mark.parametrize("name", MEMBRANES)
@pytest.mark.parametrize(
    "kwargs, param",
    [({"c": 4.0}, "c"), ({"c": 1001.0}, "c"), ({"c": -1.0}, "c"), ({"gamma": -1.0}, "gamma"),
     ({"gamma": 1e-13}, "gamma"), ({"c1": 0.0}, "c1"), ({"c3": -0.5}, "c3"),
     ({"c1": float("nan")}, "c1")],
)
def test_the_law_validates_its_parameters(name, kwargs, param):
    """The checks live in the law: the same messages from the law and from PhysicalParameters."""
    args = {"c": 50.0, "gamma": 2.0, "c1": C1, "c3": C3, **kwargs}
    with pytest.raises(ValueError, match=rf"^{param} = .*admissible") as direct:
        WALL_LAWS[name](**args)
    with pytest.raises(ValueError) as via_params:
        PhysicalParameters(wall=name, **kwargs)
    assert str(direct.value) == str(via_params.value)


def test_c_and_gamma_checks():
    assert check_c(2.0, allow_inadmissible_c=True) == 2.0
    with pytest.raises(ValueError, match=r"^c = 2.0 is below the paper's admissible range"):
        check_c(2.0)
    assert check_gamma(0) == 0.0 and check_gamma(GAMMA_MIN_POSITIVE) == GAMMA_MIN_POSITIVE
    with pytest.raises(ValueError, match=r"^gamma = 1e-13 is out of range; admissible: 0 or"):
        check_gamma(1e-13)
