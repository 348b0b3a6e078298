import numpy as np
import pytest

from artery_dae import GridParameters, IDAOptions, PhysicalParameters, simulate
from artery_dae.grid import Layout


def test_index_layout_is_node_interleaved():
    lay = Layout(6, 2.0)
    assert lay.size == 22 and lay.dx == pytest.approx(1 / 3)
    assert lay.index("u", [0, 1, 2, 6]).tolist() == [0, 1, 5, 21]
    assert lay.index("R", [0, 1, 2, 5, 6]).tolist() == [-1, 2, 6, 18, -1]
    assert lay.index("S", [1]).tolist() == [3] and lay.index("p", [1]).tolist() == [4]
    assert lay.index("u", [-1, 7]).tolist() == [-1, -1]
    every = np.concatenate([lay.index(f, np.arange(7)) for f in ("u", "R", "S", "p")])
    assert sorted(every[every >= 0].tolist()) == list(range(22))


def test_pack_and_unpack_round_trip():
    lay = Layout(8, 2.0)
    rng = np.random.default_rng(0)
    u, R, S, p = (rng.random(9) for _ in range(4))
    y = lay.pack(u, R, S, p)
    f = lay.unpack(y, 1.0, (0.0, 2.0), (10.0, 11.0))
    np.testing.assert_array_equal(f["u"], u)
    for name, field, ends in (("R", R, (1.0, 1.0)), ("S", S, (0.0, 2.0)), ("p", p, (10.0, 11.0))):
        np.testing.assert_array_equal(f[name][1:-1], field[1:-1])
        assert tuple(f[name][[0, -1]]) == ends
    many = lay.unpack(np.stack([y, 2 * y]), 1.0, (0.0, 2.0), (np.array([10.0, 12.0]), 11.0))
    assert many["u"].shape == (2, 9) and many["p"][1, 0] == 12.0


def test_algebraic_components():
    lay = Layout(4, 2.0)
    # p at the inner nodes always; S too when the wall is purely elastic.
    assert lay.algebraic_indices(2.0).tolist() == [4, 8, 12]
    assert lay.algebraic_indices(0.0).tolist() == [3, 4, 7, 8, 11, 12]


def test_simulate_checks_method_and_options():
    with pytest.raises(ValueError, match="^method = 'rk4'"):
        simulate(method="rk4")
    with pytest.raises(ValueError, match="^options = "):
        simulate(options={"rtol": 1e-6})
    sol = simulate(PhysicalParameters(), GridParameters(n=8), t_end=0.05,
                   options=IDAOptions(rtol=1e-5))
    assert sol.options["rtol"] == 1e-5 and sol.t[-1] == 0.05
