"""The clamped-end layer width (artery_dae.layouts.clamp_layer)."""

import numpy as np
import pytest

from artery_dae.layouts.clamp_layer import clamp_layer_width
from artery_dae.params import PhysicalParameters
from artery_dae.reference import static_membrane


def bvp_efolding(c: float) -> float:
    """x at which R_x of the continuous static membrane has fallen by e from x = 0."""
    sol = static_membrane(PhysicalParameters(c=c))
    x = np.linspace(0.0, 0.3, 30001)
    a = np.abs(sol.sol(x)[1])
    return float(x[np.argmax(a < a[0] / np.e)])


@pytest.mark.parametrize("c", [5.0, 50.0, 1000.0])
def test_the_width_is_the_bvps_efolding_to_a_quarter(c):
    """The linearisation leaves out the axial stretch's coupling: 8 to 23 % short of the
    continuous equations' layer, never longer."""
    delta, ref = clamp_layer_width(PhysicalParameters(c=c)), bvp_efolding(c)
    assert 0.75 * ref < delta < ref


def test_the_width_falls_like_the_inverse_square_root_of_c():
    d = [clamp_layer_width(PhysicalParameters(c=c)) for c in (10.0, 1000.0)]
    assert d[0] / d[1] == pytest.approx(10.0, rel=0.25)


def test_no_inflation_and_no_axial_tension_is_no_layer():
    """p_ref so small that no inflation is found: the undeformed tube, T1e = 0."""
    assert clamp_layer_width(PhysicalParameters(p_ref=1e-12)) == np.inf
