"""The light spectrum module (artery_dae.grid_modes): the grid-scale share of a vector,
the dense finite modes, and the growing grid-scale modes of a layout."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import fft

from artery_dae import GridParameters, PhysicalParameters
from artery_dae.grid_modes import (
    GROWING,
    finite_modes,
    grid_scale_fraction,
    growing_grid_modes,
    largest_growth_rate,
    static_state,
)
from artery_dae.layouts.staggered4 import Staggered4DAE, Staggered4Layout


def test_the_grid_scale_share_is_that_of_the_sine_transform():
    m = 31
    j = np.arange(1, m + 1)
    assert grid_scale_fraction(np.sin(np.pi * 2 * j / (m + 1))) == pytest.approx(0.0, abs=1e-20)
    assert grid_scale_fraction(np.sin(np.pi * 30 * j / (m + 1))) == pytest.approx(1.0)
    assert grid_scale_fraction(np.zeros(m)) == 0.0
    v = np.random.default_rng(0).standard_normal(m) + 1j * np.random.default_rng(1) \
        .standard_normal(m)
    c = np.abs(fft.dst(v.real, type=1)) ** 2 + np.abs(fft.dst(v.imag, type=1)) ** 2
    assert grid_scale_fraction(v) == pytest.approx(c[m // 2:].sum() / c.sum(), rel=1e-12)


def test_the_finite_modes_solve_the_generalized_eigenproblem():
    physics = PhysicalParameters(c=50.0, gamma=2.0)
    model, y = static_state(physics, GridParameters(n=16, layout="staggered4"))
    s, V = finite_modes(model, y)
    J_y, J_yp = model.jacobian_values(0.0, y, np.zeros(model.size))
    A, B = model.to_dense(J_y), model.to_dense(J_yp)
    residual = [np.linalg.norm((A + s[j] * B) @ V[:, j]) / np.linalg.norm(A)
                for j in range(s.size)]
    assert s.size > 0 and max(residual) < 1e-8


def test_staggered4_grows_at_small_gamma_on_a_stiff_wall_and_staggered_does_not(
        monkeypatch):
    # staggered4 on the uniform grid (the closure studies' stretch 0); its own graded grid
    # has no growing mode here (tests/test_staggered4.py)
    monkeypatch.setattr(Staggered4Layout, "stretch", 0.0)
    monkeypatch.setattr(Staggered4DAE, "max_end_cell", None)  # it refuses these grids
    stiff = PhysicalParameters(c=100.0, gamma=0.0)
    assert growing_grid_modes("staggered4", stiff) > 10.0  # measured +83 on n = 32
    assert growing_grid_modes("staggered", stiff) < GROWING
    assert growing_grid_modes("staggered4", PhysicalParameters(c=100.0, gamma=4.0)) < 0.0
    with pytest.raises(ValueError, match="layout"):
        growing_grid_modes("nope", stiff)


def test_the_largest_growth_rate_takes_every_mode(monkeypatch):
    # c = 1000, gamma = 0.3 on n = 32: staggered4's growing mode on the uniform grid (+3.9)
    # is not grid-scale
    monkeypatch.setattr(Staggered4Layout, "stretch", 0.0)
    monkeypatch.setattr(Staggered4DAE, "max_end_cell", None)
    wall = PhysicalParameters(c=1000.0, gamma=0.3)
    rate = largest_growth_rate("staggered4", wall)
    assert rate > 1.0 and rate > growing_grid_modes("staggered4", wall)
    assert largest_growth_rate("staggered", wall) < GROWING
