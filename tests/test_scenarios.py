import numpy as np
import pytest

from artery_dae import GridParameters, PhysicalParameters, Scenario, build_problem
from artery_dae.ends import EndPressures
from artery_dae.problem import consistent_start, steady_state


@pytest.mark.parametrize("c", [5.0, 50.0, 1000.0])
def test_viscous_steady_state_solves_the_residual(c):
    ph = PhysicalParameters(c=c, Re=1.0)
    model, y = steady_state(ph, GridParameters(n=40), EndPressures(11.0, 10.0))
    F = model.residual(0.0, y, np.zeros(model.size))
    assert np.max(np.abs(F[model.algebraic_idx])) < 1e-7 * c
    assert np.max(np.abs(F)) < 1e-7 * c
    f = model.fields(0.0, y)
    # Poiseuille-like flow from the high-pressure end, the tube inflated.
    assert np.all(f["u"] > 0) and np.all(f["R"][1:-1] > 1.0)
    assert np.all(np.diff(f["p"]) < 0)


@pytest.mark.parametrize("gamma", [0.0, 2.0])
def test_consistent_start(gamma):
    pb = build_problem(PhysicalParameters(gamma=gamma), GridParameters(n=40))
    model = pb.model
    F = model.residual(pb.t0, pb.y0, pb.yp0)
    assert np.max(np.abs(F)) < 1e-7
    # Algebraic components have no derivative; the differential ones are kept.
    assert np.all(pb.yp0[model.algebraic_idx] == 0.0)
    assert model.pressures(0.0) == (10.0, 10.0)


def test_consistent_start_keeps_the_differential_components():
    ph = PhysicalParameters(gamma=2.0)
    pb = build_problem(ph, GridParameters(n=20))
    y_guess = pb.y0 + 1e-3 * pb.model.differential
    y, yp = consistent_start(pb.model, 0.0, y_guess)
    np.testing.assert_array_equal(y[pb.model.differential], y_guess[pb.model.differential])


def test_initial_flow_drives_the_relaxation():
    """The switch of the left end from p_ref + dp to p_ref decelerates the flow there."""
    pb = build_problem(PhysicalParameters(), GridParameters(n=40), Scenario(dp=1.0))
    f = pb.model.fields(0.0, pb.y0)
    fp = pb.model.fields(0.0, pb.yp0)
    assert f["u"][0] > 0.05
    assert fp["u"][0] < 0.0


def test_forced_scenario_problem():
    sc = Scenario(kind="forced", eps=1.0, St=2.0, end="left")
    pb = build_problem(PhysicalParameters(), GridParameters(n=20), sc)
    assert pb.model.pressures(0.125) == pytest.approx((11.0, 10.0))
