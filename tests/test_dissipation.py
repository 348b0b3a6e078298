"""The flow-scaled fourth-difference dissipation (artery_dae/layouts/dissipation.py) and its
use in staggered4's (M) (Staggered4DAE.flow_dissipation)."""

import numpy as np
import pytest

from artery_dae import GridParameters, PhysicalParameters, RunSpec
from artery_dae.grid_modes import finite_modes, static_state
from artery_dae.layouts.dissipation import (
    FOURTH,
    dissipation,
    dissipation_jacobian,
    dissipation_pattern,
)
from artery_dae.layouts.grid_map import stretched_nodes
from artery_dae.layouts.staggered4 import Staggered4DAE
from artery_dae.run import build_run
from artery_dae.targeted import run_start
from artery_dae.targeted.screen import start_growth_rate


def dense(m: int, values, skip: int = 0) -> np.ndarray:
    rows, cols = dissipation_pattern(m, skip)
    A = np.zeros((m, m))
    np.add.at(A, (rows, cols), values)
    return A


@pytest.mark.parametrize("skip", [0, 2])
def test_the_jacobian_matches_finite_differences(skip):
    rng = np.random.default_rng(0)
    m = 11
    f = rng.standard_normal(m)  # both signs: the weight's derivative sign(f) matters
    scale = 1.0 + rng.random(m)
    J = dense(m, dissipation_jacobian(f, scale, skip), skip)
    h = 1e-6
    FD = np.stack([(dissipation(f + h * e, scale, skip) - dissipation(f - h * e, scale, skip))
                   / (2 * h) for e in np.eye(m)], axis=1)
    assert np.abs(J - FD).max() <= 1e-7 * np.abs(FD).max()
    assert np.all(FD[:skip] == 0.0) and np.all(FD[m - skip:] == 0.0)


def test_it_is_d4_transposed_times_the_weights_times_d4_and_damps():
    """scale = 1, skip 0: exactly D4^T diag(|f_(r+2)|) D4 f, symmetric positive semidefinite
    for a frozen weight; a batch (second axis) gives the columns' results."""
    rng = np.random.default_rng(1)
    m = 9
    f = rng.standard_normal(m)
    D4 = np.zeros((m - 4, m))
    for r in range(m - 4):
        D4[r, r:r + 5] = FOURTH
    A = D4.T @ np.diag(np.abs(f[2:-2])) @ D4
    assert np.allclose(dissipation(f, np.ones(m)), A @ f)
    assert np.allclose(A, A.T) and np.linalg.eigvalsh(A).min() > -1e-12
    F = rng.standard_normal((m, 3))
    assert np.allclose(dissipation(F, np.ones(m)),
                       np.stack([dissipation(F[:, k], np.ones(m)) for k in range(3)], axis=1))


def test_it_is_of_high_order_on_a_smooth_field_of_the_graded_grid():
    """(1 / h_j) D4^T diag(|u|) D4 u of a smooth u at the midpoints of the graded grid falls
    at order >= 3 (O(h^3) where D4^T has fewer rows, O(h^7) inside)."""
    errs = []
    for n in (40, 80, 160):
        x = stretched_nodes(n, 1.0, 0.8)
        mid = 0.5 * (x[1:] + x[:-1])
        u = 0.5 + 0.3 * np.sin(2.0 * mid)
        errs.append(np.abs(dissipation(u, 1.0 / np.diff(x), 2)).max())
    orders = np.log2(np.array(errs[:-1]) / np.array(errs[1:]))
    assert orders.min() > 2.8, orders


@pytest.mark.parametrize("n, c, gamma", [(32, 50.0, 0.0), (50, 1000.0, 0.0), (32, 100.0, 0.3)])
def test_the_static_state_and_its_spectrum_do_not_change(n, c, gamma, monkeypatch):
    """The dissipation vanishes with u: the static state and every finite mode about it are
    those without it (to round-off: the static u is 1e-15, not 0; the modes move by 1e-11
    of max |s|)."""
    out = []
    for sigma in (0.0, 1.0):
        monkeypatch.setattr(Staggered4DAE, "flow_dissipation", sigma)
        model, y = static_state(PhysicalParameters(c=c, gamma=gamma),
                                GridParameters(n=n, layout="staggered4"))
        out.append((y, finite_modes(model, y)[0]))
    (y0, s0), (y1, s1) = out
    assert np.abs(y1 - y0).max() <= 1e-13
    nearest = np.abs(s1[:, None] - s0[None, :]).min(axis=1)
    assert s1.size == s0.size and nearest.max() <= 1e-9 * np.abs(s0).max()


def test_it_removes_the_growth_about_the_relaxation_runs_start(monkeypatch):
    """The frozen spectrum about the relaxation run's start (the viscous steady flow) at
    gamma = 0, c = 50, n = 32: growing at +3.4 without the dissipation, below 1e-3 (the
    second-order layout's level) with the layout's (docs/layouts.md, "Where the steady
    flow's growth comes from")."""
    start_of = run_start(build_run(RunSpec(c=50.0, gamma=0.0, layout="staggered4")))
    assert Staggered4DAE.flow_dissipation > 0.0
    assert start_growth_rate(*start_of("staggered4", 32)) < 1e-3
    monkeypatch.setattr(Staggered4DAE, "flow_dissipation", 0.0)
    assert start_growth_rate(*start_of("staggered4", 32)) > 1.0


def test_the_operator_form_is_the_same_dissipation():
    from artery_dae.layouts.dissipation import apply_operator, dissipation_operator

    rng = np.random.default_rng(2)
    m = 12
    f, scale = rng.standard_normal((m, 2)), 1.0 + rng.random(m)
    for skip in (0, 2):
        assert np.allclose(apply_operator(dissipation_operator(m, scale, skip), f),
                           dissipation(f, scale, skip), rtol=1e-13, atol=1e-14)
