"""The tapered tube (``--taper R_IN R_OUT``): R_u linear from x = 0 to x = L."""

import numpy as np
import pytest
from helpers import assert_jacobians_match, random_state

import artery_dae as ad
from artery_dae.ends import EndPressures
from artery_dae.geometry import Uniform
from artery_dae.geometry_taper import Taper
from artery_dae.layouts import make_model
from artery_dae.params import GridParameters, PhysicalParameters
from artery_dae.spec import RunSpec


def _model(n=12, layout="staggered", pressures=None, **physics):
    ph = PhysicalParameters(taper=(1.0, 0.8), **physics)
    return make_model(ph, GridParameters(n=n, layout=layout),
                      pressures or EndPressures(10.0, 10.0, eps=1.0, St=2.5))


def test_the_taper_geometry():
    g = Taper(2.0, (1.0, 0.8))
    x = np.array([0.0, 1.0, 2.0])
    np.testing.assert_allclose(g.radius(x), [1.0, 0.9, 0.8], rtol=1e-15)
    np.testing.assert_allclose(g.slope(x), -0.1, rtol=1e-15)
    assert g.clamp_radii == (1.0, 0.8)
    assert g.meridian_length() == pytest.approx(2.0 * np.sqrt(1.01), rel=1e-15)
    u = Uniform(2.0, 1.3)
    assert u.clamp_radii == (1.0, 1.0) and u.meridian_length() == 2.0
    np.testing.assert_array_equal(u.radius(x), 1.3)


@pytest.mark.parametrize("gamma", [0.0, 2.0])
@pytest.mark.parametrize("Re", [None, 1.0])
def test_jacobian_of_the_tapered_membrane(gamma, Re):
    model = _model(gamma=gamma, Re=Re)
    y, yp = random_state(model, np.random.default_rng(4))
    # The random state is near the straight tube: make it near the taper.
    y[model.layout.indices("R")] *= model.R_u_nodes[1:-1]
    assert_jacobians_match(model, 0.13, y, yp)


def test_the_tapered_tube_at_rest_is_stress_free():
    """R = R_u(x), S the undeformed meridian's arc length: no tension, zero pressure."""
    model = _model(pressures=EndPressures(0.0, 0.0), gamma=2.0)
    y = model.flat_state()
    assert np.abs(model.residual(0.0, y, np.zeros(model.size))).max() < 1e-10


def test_a_tapered_run_keeps_the_clamp_radii_exactly():
    sol = ad.simulate(PhysicalParameters(taper=(1.0, 0.8)), GridParameters(n=20),
                      t_end=0.3, dt_out=0.05)
    assert np.all(sol.R[:, 0] == 1.0) and np.all(sol.R[:, -1] == 0.8)
    # The wall between follows the taper, inflated by the pressure.
    R_u = 1.0 - 0.1 * sol.x[1:-1]
    assert np.all(sol.R[-1, 1:-1] > R_u) and np.all(sol.R[-1, 1:-1] < 1.2 * R_u)


def test_the_paper_layout_refuses_a_taper():
    with pytest.raises(ValueError, match=r"layout = 'paper' does not take a non-uniform") as e:
        _model(layout="paper")
    assert "\n" not in str(e.value)


def test_taper_as_a_run_field_and_its_bad_values(tmp_path):
    assert RunSpec(taper=[1.0, 0.8]).physics().geometry.clamp_radii == (1.0, 0.8)
    for bad, match in (((1.0, -0.8), "out of range"), ((1.0, 0.8, 0.7), "is not 2 numbers"),
                       ("1.0", "is not 2 numbers")):
        with pytest.raises(ValueError, match=match):
            PhysicalParameters(taper=bad)
    with pytest.raises(ValueError, match="R_u = 1.2 is the uniform tube's radius"):
        PhysicalParameters(taper=(1.0, 0.8), R_u=1.2)
    from artery_dae.config import load_config
    path = tmp_path / "c.toml"
    path.write_text("taper = [1.0, 0.8]\n")
    assert load_config(path)["taper"] == (1.0, 0.8)  # an array option is a tuple
    path.write_text("taper = [1.0]\n")
    with pytest.raises(ValueError, match="is not an array of 2 numbers"):
        load_config(path)
