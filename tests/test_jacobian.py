import zlib

import numpy as np
import pytest
from helpers import fd_jacobians, make_model, random_state

from artery_dae.ends import EndPressures
from artery_dae.params import GridParameters, PhysicalParameters
from artery_dae.walls import WALL_LAWS
from validation.layout_variants import VARIANTS

SCENARIO_PRESSURES = {
    "relaxation": EndPressures(10.0, 10.0),
    "forced-right": EndPressures(10.0, 10.0, eps=1.0, St=2.5, end="right"),
    "forced-left": EndPressures(10.0, 10.0, eps=1.0, St=2.5, end="left"),
}

#: The membrane family's laws (the tube law has no tensions: tests/test_tube.py).
MEMBRANES = sorted(n for n, cls in WALL_LAWS.items() if cls.family == "membrane")


LAYOUTS = ["staggered", "paper"]
WALLS = MEMBRANES


@pytest.mark.parametrize("wall", WALLS)
@pytest.mark.parametrize("layout", LAYOUTS)
@pytest.mark.parametrize("gamma", [0.0, 2.0, 8.0])
@pytest.mark.parametrize("scenario", sorted(SCENARIO_PRESSURES))
@pytest.mark.parametrize("Re", [None, 1.0])
def test_jacobians_match_finite_differences(wall, layout, gamma, scenario, Re):
    rng = np.random.default_rng(zlib.crc32(repr((gamma, scenario, Re)).encode()))
    model = make_model(n=12, pressures=SCENARIO_PRESSURES[scenario], layout=layout, c=50.0,
                       gamma=gamma, Re=Re, wall=wall)
    for t in (0.0, 0.13):
        y, yp = random_state(model, rng)
        J_y, J_yp = model.jacobian_values(t, y, yp)
        FD_y, FD_yp = fd_jacobians(model, t, y, yp)
        A_y, A_yp = model.to_dense(J_y), model.to_dense(J_yp)
        assert np.abs(A_y - FD_y).max() <= 1e-6 * np.abs(FD_y).max()
        assert np.abs(A_yp - FD_yp).max() <= 1e-6 * max(1.0, np.abs(FD_yp).max())
        # Nothing outside the declared pattern.
        outside = np.ones_like(FD_y, dtype=bool)
        outside[model.rows, model.cols] = False
        assert np.abs(FD_y[outside]).max() == 0.0
        assert np.abs(FD_yp[outside]).max() == 0.0


@pytest.mark.parametrize("wall", WALLS)
@pytest.mark.parametrize("layout", LAYOUTS)
@pytest.mark.parametrize("c", [5.0, 1000.0])
def test_jacobian_at_the_ends_of_the_wall_range(wall, layout, c):
    rng = np.random.default_rng(7)
    model = make_model(n=10, layout=layout, c=c, gamma=2.0, wall=wall)
    y, yp = random_state(model, rng)
    J_y, _ = model.jacobian_values(0.0, y, yp)
    FD_y, _ = fd_jacobians(model, 0.0, y, yp)
    assert np.abs(model.to_dense(J_y) - FD_y).max() <= 1e-6 * np.abs(FD_y).max()


@pytest.mark.parametrize("layout, widest", [("paper", 8), ("staggered", 6)])
def test_bandwidth_does_not_grow_with_n(layout, widest):
    models = {n: make_model(n=n, layout=layout) for n in (4, 10, 50, 400)}
    bands = {n: (m.lband, m.uband) for n, m in models.items()}
    assert len(set(bands.values())) == 1
    assert max(bands[400]) <= widest


@pytest.mark.parametrize("layout", LAYOUTS)
def test_iteration_matrix_storage_formats_agree(layout):
    rng = np.random.default_rng(3)
    model = make_model(n=8, layout=layout, gamma=2.0)
    y, yp = random_state(model, rng)
    values = model.iteration_matrix(0.0, y, yp, cj=37.0)
    J_y, J_yp = model.jacobian_values(0.0, y, yp)
    dense = model.to_dense(values)
    np.testing.assert_allclose(dense, model.to_dense(J_y) + 37.0 * model.to_dense(J_yp))
    np.testing.assert_array_equal(model.to_csc(values).toarray(), dense)
    ab = model.to_banded(values)
    rows, cols = np.nonzero(dense)
    assert np.all(cols - rows <= model.uband) and np.all(rows - cols <= model.lband)
    np.testing.assert_array_equal(ab[model.uband + rows - cols, cols], dense[rows, cols])
    pattern = model.sparsity()
    assert pattern.has_canonical_format and pattern.nnz == model.nnz


def test_residual_is_affine_in_the_derivatives():
    """F is linear in y' (what makes the consistent start and the ODE form one solve)."""
    rng = np.random.default_rng(5)
    model = make_model(n=10, layout="staggered", gamma=2.0)
    y, yp = random_state(model, rng)
    d = rng.standard_normal(model.size)
    F0 = model.residual(0.0, y, yp)
    F1 = model.residual(0.0, y, yp + d)
    _, J_yp = model.jacobian_values(0.0, y, yp)
    np.testing.assert_allclose(F1 - F0, model.to_dense(J_yp) @ d, rtol=1e-9, atol=1e-9)


@pytest.mark.parametrize("wall", WALLS)
@pytest.mark.parametrize("variant", ["u-mid", "T2-nodes"])
@pytest.mark.parametrize("gamma", [0.0, 2.0])
def test_jacobians_of_the_staggered_layout_study_variants(wall, variant, gamma):
    """The T2 placements of validation/layout_variants.py: exact Jacobians, other residuals."""
    physics = PhysicalParameters(gamma=gamma, wall=wall)
    args = (GridParameters(n=10), SCENARIO_PRESSURES["forced-right"])
    model = VARIANTS[variant](physics, *args)
    y, yp = random_state(model, np.random.default_rng(9))
    J_y, J_yp = model.jacobian_values(0.1, y, yp)
    FD_y, FD_yp = fd_jacobians(model, 0.1, y, yp)
    assert np.abs(model.to_dense(J_y) - FD_y).max() <= 1e-6 * np.abs(FD_y).max()
    assert np.abs(model.to_dense(J_yp) - FD_yp).max() <= 1e-6 * max(1.0, np.abs(FD_yp).max())
    # The hook is in use: the variant's residual differs from the production
    # layout's, except for "u-mid" on an elastic wall (T2 has no viscous part to move).
    production = VARIANTS["staggered"](physics, *args)
    change = np.abs(model.residual(0.1, y, yp) - production.residual(0.1, y, yp)).max()
    if variant == "u-mid" and gamma == 0.0:
        assert change == 0.0
    else:
        assert change > 1e-3


@pytest.mark.parametrize("layout", LAYOUTS)
def test_jacobian_with_another_velocity_profile(layout):
    """The friction -2 (zeta + 2) u / (Re R^2) and the wall shear of a profile zeta != 2."""
    rng = np.random.default_rng(11)
    model = make_model(n=10, layout=layout, gamma=2.0, Re=1.0, zeta=7.0)
    assert model.friction.k_force == 18.0 and model.friction.k_shear == 9.0
    y, yp = random_state(model, rng)
    J_y, _ = model.jacobian_values(0.0, y, yp)
    FD_y, _ = fd_jacobians(model, 0.0, y, yp)
    assert np.abs(model.to_dense(J_y) - FD_y).max() <= 1e-6 * np.abs(FD_y).max()
    # zeta enters: the residual differs from the paper's profile's.
    paper = make_model(n=10, layout=layout, gamma=2.0, Re=1.0)
    assert np.abs(model.residual(0.0, y, yp) - paper.residual(0.0, y, yp)).max() > 1e-3
