import numpy as np
import pytest
import scipy.linalg as sl

from artery_dae import GridParameters, PhysicalParameters, simulate
from artery_dae.analysis import natural_oscillation
from artery_dae.modes import linear_modes, lowest_oscillatory_mode, static_state


def test_shift_invert_matches_the_dense_generalized_eigensolver():
    ph, grid = PhysicalParameters(c=50.0, gamma=2.0), GridParameters(n=20)
    model, y = static_state(ph, grid)
    J_y, J_yp = model.jacobian_values(0.0, y, np.zeros(model.size))
    w = sl.eigvals(model.to_dense(J_y), -model.to_dense(J_yp))
    w = w[np.isfinite(w) & (w.imag > 1e-6)]
    modes = linear_modes(ph, grid, k=24)
    for m in modes:
        if m.St > 0.01:
            assert np.min(np.abs(w - m.s)) < 1e-6 * abs(m.s)


def test_lowest_mode_is_symmetric_and_the_next_antisymmetric():
    modes = [m for m in linear_modes(PhysicalParameters(), GridParameters(n=40))
             if m.oscillatory and m.decay_rate > 0.1]
    assert modes[0].R_mid_weight > 0.99 and modes[1].R_mid_weight < 1e-6
    assert modes[1].St == pytest.approx(2 * modes[0].St, rel=0.01)
    low = lowest_oscillatory_mode(linear_modes(PhysicalParameters(), GridParameters(n=40)))
    assert low.St == pytest.approx(modes[0].St, rel=1e-12)
    assert low.grid_scale < 0.01


def test_spurious_two_cell_modes_are_recognised():
    """Coarse grid, stiff wall: an almost undamped grid-scale mode lies below the physical one."""
    modes = linear_modes(PhysicalParameters(c=200.0), GridParameters(n=40, layout="paper"))
    spurious = [m for m in modes if m.oscillatory and m.St > 0 and m.grid_scale > 0.5]
    physical = lowest_oscillatory_mode(modes)
    below = [m for m in spurious if m.St < physical.St]
    assert below and all(m.decay_rate < 0.01 * physical.decay_rate for m in below)
    assert physical.grid_scale < 0.01


def test_frequency_converges_at_second_order_in_space():
    St = [lowest_oscillatory_mode(linear_modes(PhysicalParameters(), GridParameters(n=n))).St
          for n in (50, 100, 200, 400)]
    d = np.diff(St)
    assert np.all(np.abs(np.log2(d[:-1] / d[1:]) - 2.0) < 0.2)


@pytest.mark.parametrize("c", [10.0, 50.0, 200.0])
def test_transient_and_linear_modes_agree(c):
    """St* within 1 % and decay within 3 % (measured: a few 1e-5)."""
    ph, grid = PhysicalParameters(c=c, gamma=2.0), GridParameters(n=40)
    sol = simulate(ph, grid, t_end=8.0, dt_out=0.005)
    osc = natural_oscillation(sol)
    mode = lowest_oscillatory_mode(linear_modes(ph, grid))
    assert osc.St_star == pytest.approx(mode.St, rel=1e-3)
    assert osc.decay_rate == pytest.approx(mode.decay_rate, rel=1e-2)
    assert osc.St_star_err < 1e-3 * osc.St_star


def test_bad_mode_arguments():
    with pytest.raises(ValueError, match="^k = "):
        linear_modes(k=1)
    with pytest.raises(ValueError, match="^sigma = "):
        linear_modes(sigma=0.0)


def test_staggered_layout_has_no_weakly_damped_grid_modes():
    """The same coarse, stiff case in the staggered layout: every mode decays at least as
    fast as the physical one (the paper's layout has modes 100 times slower, above)."""
    modes = linear_modes(PhysicalParameters(c=200.0), GridParameters(n=40), k=60)
    physical = lowest_oscillatory_mode(modes)
    decaying = [m for m in modes if m.St > 0]
    assert len(decaying) > 20
    assert min(m.decay_rate for m in decaying) >= 0.99 * physical.decay_rate
