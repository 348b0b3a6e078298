"""The model's parameters as inputs: set at call time, and dF/dtheta against differences."""

from __future__ import annotations

import numpy as np
import pytest
from helpers import make_model, random_state

from artery_dae.ends import EndPressures, Ends, PrescribedPressure, ResistanceOutflow
from artery_dae.ends_flow import PrescribedFlow
from artery_dae.ends_windkessel import Windkessel
from artery_dae.model_parameters import (
    SemiDiscreteModel,
    end_pressure_derivatives,
    enters,
    model_parameter_names,
    parameter_derivative,
    parameter_values,
    perturbed,
)
from artery_dae.walls import ExponentialWall, LinearWall

FORCED_RIGHT = EndPressures(10.5, 10.0, 1.0, 2.5, "right")
FORCED_LEFT_RESISTANCE = Ends(PrescribedPressure(10.0, 0.7, 1.3), ResistanceOutflow(10.0, 3.0))
WINDKESSEL = Ends(PrescribedPressure(10.0), Windkessel(10.0, 0.5, 4.0, 0.2))
FORCED_FLOW_WINDKESSEL = Ends(PrescribedFlow(0.5, 0.2, 1.3), Windkessel(10.0, 0.5, 4.0, 0.2))


@pytest.mark.parametrize("law", [ExponentialWall, LinearWall])
@pytest.mark.parametrize("name", ["c", "c1", "c3"])
def test_wall_parameter_derivatives_match_differences(law, name):
    rng = np.random.default_rng(3)
    l1 = 1.0 + 0.05 * rng.random(7)
    l2 = 1.0 + 0.1 * rng.random(7)
    wall = law(c=50.0, gamma=2.0, c1=11.82, c3=1.18)
    d1, d2 = wall.parameter_derivatives(l1, l2, name)
    h = 1e-6 * getattr(wall, name)
    up = law(**{"c": 50.0, "gamma": 2.0, "c1": 11.82, "c3": 1.18, name: getattr(wall, name) + h})
    down = law(**{"c": 50.0, "gamma": 2.0, "c1": 11.82, "c3": 1.18,
                  name: getattr(wall, name) - h})
    fd = [(a - b) / (2 * h) for a, b in zip(up.tensions(l1, l2), down.tensions(l1, l2),
                                               strict=True)]
    np.testing.assert_allclose(d1, fd[0], rtol=1e-7, atol=1e-9 * np.abs(fd[0]).max())
    np.testing.assert_allclose(d2, fd[1], rtol=1e-7, atol=1e-9 * np.abs(fd[1]).max())


def test_wall_parameter_derivatives_refuse_gamma():
    with pytest.raises(ValueError, match="name = 'gamma'.*admissible: c, c1, c3"):
        ExponentialWall(c=50.0, gamma=2.0, c1=11.82, c3=1.18).parameter_derivatives(1.0, 1.0,
                                                                                     "gamma")


CASES = [
    ("staggered", "exponential", 2.0, None),
    ("staggered", "linear", 3.0, FORCED_RIGHT),
    ("staggered", "exponential", 0.0, FORCED_LEFT_RESISTANCE),
    ("paper", "exponential", 2.0, FORCED_RIGHT),
    ("paper", "linear", 0.0, None),
    ("staggered", "exponential", 2.0, WINDKESSEL),
    ("paper", "linear", 2.0, WINDKESSEL),
    ("staggered", "exponential", 2.0, FORCED_FLOW_WINDKESSEL),
]


@pytest.mark.parametrize(("layout", "wall", "gamma", "ends"), CASES)
def test_parameter_derivative_matches_central_differences(layout, wall, gamma, ends):
    m = make_model(n=10, pressures=ends, layout=layout, wall=wall, gamma=gamma, Re=5.0)
    y, yp = random_state(m, np.random.default_rng(7))
    for side, slots in enumerate(m.cond_slots):  # the conditions' own unknowns
        y[slots], yp[slots] = 10.2 + 0.1 * np.arange(slots.size), 0.3 - side
    t = 0.37
    checked = 0
    for name, value in m.parameters.items():
        if not enters(m, name):
            assert not parameter_derivative(m, t, y, yp, name).any()
            continue
        d = m.parameter_derivative(t, y, yp, name)
        h = 1e-6 * max(abs(value), 1.0)
        with m.with_parameters(**{name: value + h}):
            up = m.residual(t, y, yp)
        with m.with_parameters(**{name: value - h}):
            down = m.residual(t, y, yp)
        fd = (up - down) / (2 * h)
        assert np.abs(fd).max() > 0
        assert np.abs(d - fd).max() <= 1e-6 * np.abs(fd).max(), name
        checked += 1
    assert checked >= 4
    # The end conditions' declared fields are model parameters like the wall's.
    declared = {"r1", "r2", "compliance", "p_out"} if isinstance(m.ends.right, Windkessel) \
        else set()
    assert declared <= set(m.parameters)


def test_set_parameters_gives_the_residual_of_a_model_built_so():
    m = make_model(n=10, pressures=FORCED_RIGHT, gamma=2.0)
    y, yp = random_state(m, np.random.default_rng(1))
    m.set_parameters(c=80.0, gamma=3.5, c1=10.0, c3=1.5, eps=0.5, St=1.7)
    fresh = make_model(n=10, pressures=EndPressures(10.5, 10.0, 0.5, 1.7, "right"), c=80.0,
                       gamma=3.5, c1=10.0, c3=1.5)
    assert np.array_equal(m.residual(0.3, y, yp), fresh.residual(0.3, y, yp))
    J, Jf = m.jacobian_values(0.3, y, yp), fresh.jacobian_values(0.3, y, yp)
    assert np.array_equal(J[0], Jf[0]) and np.array_equal(J[1], Jf[1])
    assert m.physics.c == 80.0 and m.parameters["St"] == 1.7


def test_a_model_is_what_the_parameter_functions_read():
    """model_parameters reads a model through its protocol (it cannot import the model)."""
    m = make_model(n=10, pressures=FORCED_RIGHT, gamma=2.0)
    assert isinstance(m, SemiDiscreteModel)
    assert not isinstance(object(), SemiDiscreteModel)


def test_with_parameters_and_perturbed_restore_the_model():
    m = make_model(n=10, gamma=2.0)
    y, yp = random_state(m, np.random.default_rng(2))
    before = m.residual(0.0, y, yp)
    with m.with_parameters(c=60.0, p_left=11.0):
        assert m.parameters["c"] == 60.0 and m.parameters["p_left"] == 11.0
        assert not np.array_equal(m.residual(0.0, y, yp), before)
    with perturbed(m, "c", 4.0):  # below the admissible range: a difference step may be
        assert m.wall.c == 4.0
    assert np.array_equal(m.residual(0.0, y, yp), before)
    assert parameter_values(m) == {"c": 50.0, "c1": 11.82, "c3": 1.18, "gamma": 2.0,
                                   "p_left": 10.0}


def test_set_parameters_refuses_bad_input():
    m = make_model(n=10, gamma=0.0)
    with pytest.raises(ValueError, match="parameter = 'Re' is not a model parameter"):
        m.set_parameters(Re=3.0)
    with pytest.raises(ValueError, match="gamma = 1.0 changes the wall from elastic"):
        m.set_parameters(gamma=1.0)
    with pytest.raises(ValueError, match="eps does not enter"):
        m.set_parameters(eps=0.5)
    with pytest.raises(ValueError, match="c = 2.0 is below"):
        m.set_parameters(c=2.0)
    assert m.wall.c == 50.0
    assert set(model_parameter_names(m)) >= set(m.parameters)


def test_end_pressure_derivatives_are_those_of_the_forcing():
    t = 0.3
    d_eps = end_pressure_derivatives(FORCED_RIGHT, "eps", t)
    d_st = end_pressure_derivatives(FORCED_RIGHT, "St", t)
    h = 1e-6
    fd_eps = (PrescribedPressure(10.0, 1.0 + h, 2.5).pressure(t)
              - PrescribedPressure(10.0, 1.0 - h, 2.5).pressure(t)) / (2 * h)
    fd_st = (PrescribedPressure(10.0, 1.0, 2.5 + h).pressure(t)
             - PrescribedPressure(10.0, 1.0, 2.5 - h).pressure(t)) / (2 * h)
    assert d_eps[0] == 0.0 and d_st[0] == 0.0
    assert d_eps[1] == pytest.approx(fd_eps, rel=1e-8)
    assert d_st[1] == pytest.approx(fd_st, rel=1e-7)
    assert end_pressure_derivatives(FORCED_RIGHT, "p_left", t) == (1.0, 0.0)
