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
    assert osc.St_star_fit_err < 1e-3 * osc.St_star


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


def test_continuum_dispersion_relation():
    """The infinite-tube relation: near the clamped tube's lowest mode, undamped without
    wall viscosity, and damped like 3 gamma k^2 / 16 at short wavelengths (the hoop
    viscosity gamma, less the quarter that the relaxing axial strain takes back)."""
    from artery_dae.dispersion import continuum_dispersion

    ph = PhysicalParameters(c=50.0, gamma=2.0)
    low = lowest_oscillatory_mode(linear_modes(ph, GridParameters(n=100)))
    s = continuum_dispersion(ph, np.pi / ph.L)[0, 2]
    # The clamped ends shift the lowest mode by a few tenths of a per cent in St.
    assert abs(s.imag / (2 * np.pi) / low.St - 1.0) < 0.01
    assert abs(-s.real / low.decay_rate - 1.0) < 0.1
    k = np.array([1e3, 1e4])
    waves = continuum_dispersion(ph, k)[:, 2]
    np.testing.assert_allclose(-waves.real / k**2, 3.0 * ph.gamma / 16.0, rtol=1e-2)
    elastic = continuum_dispersion(ph.replace(gamma=0.0), np.array([1.0, 10.0, 100.0]))
    assert np.all(np.abs(elastic[:, 2].real) < 1e-9 * np.abs(elastic[:, 2].imag))
    with pytest.raises(ValueError, match="^k = "):
        continuum_dispersion(ph, [0.0])


def test_the_through_flow_mode_leaves_R_at_rest_and_calls_agree():
    """The St = 0 mode (uniform flux) has only round-off in v_R: weight and shape are 0,
    the same at every call, and repr does not dump the eigenvector."""
    physics, grid = PhysicalParameters(), GridParameters(n=50)
    first = linear_modes(physics, grid, k=8)
    again = linear_modes(physics, grid, k=8)
    flow = first[0]
    assert flow.St == 0.0 and abs(flow.decay_rate) < 1e-9
    assert flow.R_mid_weight == 0.0 and not flow.R_shape.any() and flow.grid_scale == 0.0
    assert [m.to_dict() for m in first] == [m.to_dict() for m in again]
    assert first[1].R_mid_weight == pytest.approx(1.0)
    assert len(repr(first[1])) < 250 and "R_shape" not in repr(first[1])
