"""The graded grid of staggered4 (artery_dae.layouts.grid_map)."""

import numpy as np
import pytest

from artery_dae.layouts.grid_map import check_stretch, end_cell, smallest_even_n, stretched_nodes
from artery_dae.layouts.staggered4 import Staggered4Layout


def test_the_graded_nodes_are_nested_symmetric_and_finer_at_the_ends():
    x = stretched_nodes(16, 2.0, 0.8)
    assert x[0] == 0.0 and x[-1] == 2.0 and np.all(np.diff(x) > 0)
    assert np.allclose(x + x[::-1], 2.0, rtol=0, atol=1e-15)
    assert x[8] == pytest.approx(1.0, abs=1e-15)
    h = np.diff(x) / (2.0 / 16)
    # (1 - alpha cos) dxi to first order: the end cells near 0.2, the middle ones near 1.8
    assert 0.2 < h[0] < 0.3 and 1.7 < h[7] < 1.8
    # every second node of 2n cells is a node of n
    assert np.allclose(stretched_nodes(32, 2.0, 0.8)[::2], x, rtol=0, atol=1e-15)
    assert np.array_equal(stretched_nodes(16, 2.0, 0.0), np.linspace(0.0, 2.0, 17))


@pytest.mark.parametrize("bad", [-0.1, 1.0, 1.5, "x", None])
def test_a_stretch_outside_0_1_is_refused(bad):
    with pytest.raises(ValueError, match="stretch"):
        check_stretch(bad)


def test_staggered4_sits_on_the_graded_grid_and_others_on_the_uniform():
    lay = Staggered4Layout(16, 2.0)
    assert np.array_equal(lay.x, stretched_nodes(16, 2.0, Staggered4Layout.stretch))
    assert np.allclose(lay.x_midpoints, 0.5 * (lay.x[1:] + lay.x[:-1]))
    assert np.allclose(lay.nodes_in_dx, lay.x / (2.0 / 16))


@pytest.mark.parametrize("n, alpha", [(8, 0.8), (16, 0.8), (50, 0.8), (50, 0.0), (30, 0.5)])
def test_end_cell_is_the_first_cell_of_the_nodes(n, alpha):
    x = stretched_nodes(n, 2.0, alpha)
    assert end_cell(n, 2.0, alpha) == pytest.approx(x[1] - x[0], rel=1e-14)
    assert end_cell(n, 2.0, alpha) == pytest.approx(x[-1] - x[-2], rel=1e-12)


@pytest.mark.parametrize("width, n_from", [(0.0156, 2), (0.0156, 40), (0.07, 8), (1e-3, 2),
                                           (0.5, 2)])
def test_smallest_even_n_is_the_first_even_grid_whose_end_cell_fits(width, n_from):
    n = smallest_even_n(2.0, 0.8, width, n_from)
    assert n % 2 == 0 and n >= n_from
    assert end_cell(n, 2.0, 0.8) <= width
    if n - 2 >= max(n_from, 2):
        assert end_cell(n - 2, 2.0, 0.8) > width
