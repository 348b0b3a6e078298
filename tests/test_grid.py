import numpy as np
import pytest

from artery_dae import GridParameters, IDAOptions, PhysicalParameters, simulate
from artery_dae.layouts import PaperLayout, StaggeredLayout, make_layout


def test_index_layout_is_node_interleaved():
    lay = PaperLayout(6, 2.0)
    assert lay.size == 22 and lay.dx == pytest.approx(1 / 3)
    assert lay.index("u", [0, 1, 2, 6]).tolist() == [0, 1, 5, 21]
    assert lay.index("R", [0, 1, 2, 5, 6]).tolist() == [-1, 2, 6, 18, -1]
    assert lay.index("S", [1]).tolist() == [3] and lay.index("p", [1]).tolist() == [4]
    assert lay.index("u", [-1, 7]).tolist() == [-1, -1]
    every = np.concatenate([lay.index(f, np.arange(7)) for f in ("u", "R", "S", "p")])
    assert sorted(every[every >= 0].tolist()) == list(range(22))


def test_staggered_layout_puts_u_at_the_midpoints():
    lay = StaggeredLayout(6, 2.0)
    assert lay.size == 21
    assert lay.velocity_points.tolist() == pytest.approx(lay.x_midpoints.tolist())
    assert lay.index("u", [0, 1, 5, 6, -1]).tolist() == [0, 4, 20, -1, -1]
    assert lay.index("R", [0, 1, 2, 5, 6]).tolist() == [-1, 1, 5, 17, -1]
    assert lay.index("S", [1]).tolist() == [2] and lay.index("p", [1]).tolist() == [3]
    every = np.concatenate([lay.indices(f) for f in ("u", "R", "S", "p")])
    assert sorted(every.tolist()) == list(range(21))


def test_staggered_nodal_velocity_is_exact_for_linear_profiles():
    lay = StaggeredLayout(8, 2.0)
    u = lay.nodal_velocity(np.stack([3.0 - 2.0 * lay.x_midpoints, lay.x_midpoints**2]))
    np.testing.assert_allclose(u[0], 3.0 - 2.0 * lay.x, atol=1e-14)
    # Second order: the error of a quadratic is dx^2 / 4 inside, 3 dx^2 / 4 at the ends.
    err = u[1] - lay.x**2
    np.testing.assert_allclose(err[1:-1], lay.dx**2 / 4)
    np.testing.assert_allclose(err[[0, -1]], -3 * lay.dx**2 / 4)


@pytest.mark.parametrize("layout", ["paper", "staggered"])
def test_pack_and_unpack_round_trip(layout):
    lay = make_layout(layout, 8, 2.0)
    rng = np.random.default_rng(0)
    R, S, p = (rng.random(9) for _ in range(3))
    u = rng.random(lay.velocity_points.size)
    y = lay.pack(u, R, S, p)
    f = lay.unpack(y, 1.0, (0.0, 2.0), (10.0, 11.0))
    np.testing.assert_array_equal(f.get("u_midpoints", f["u"]), u)
    np.testing.assert_array_equal(f["u"], lay.nodal_velocity(u))
    for name, field, ends in (("R", R, (1.0, 1.0)), ("S", S, (0.0, 2.0)), ("p", p, (10.0, 11.0))):
        np.testing.assert_array_equal(f[name][1:-1], field[1:-1])
        assert tuple(f[name][[0, -1]]) == ends
    many = lay.unpack(np.stack([y, 2 * y]), 1.0, (0.0, 2.0), (np.array([10.0, 12.0]), 11.0))
    assert many["u"].shape == (2, 9) and many["p"][1, 0] == 12.0


def test_algebraic_components():
    lay = PaperLayout(4, 2.0)
    # p at the inner nodes always; S too when the wall is purely elastic.
    assert lay.algebraic_indices(2.0).tolist() == [4, 8, 12]
    assert lay.algebraic_indices(0.0).tolist() == [3, 4, 7, 8, 11, 12]
    lay = StaggeredLayout(4, 2.0)
    assert lay.algebraic_indices(2.0).tolist() == [3, 7, 11]
    assert lay.algebraic_indices(0.0).tolist() == [2, 3, 6, 7, 10, 11]


def test_simulate_checks_method_and_options():
    with pytest.raises(ValueError, match="^method = 'rk4'"):
        simulate(method="rk4")
    with pytest.raises(ValueError, match="^options = "):
        simulate(options={"rtol": 1e-6})
    sol = simulate(PhysicalParameters(), GridParameters(n=8), t_end=0.05,
                   options=IDAOptions(rtol=1e-5))
    assert sol.options["rtol"] == 1e-5 and sol.t[-1] == 0.05
