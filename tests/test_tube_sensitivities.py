"""Forward sensitivities with the tube law: beta (the law's declared constant) and the end
conditions' q_in and r_out, the exact start and whole runs against differences of runs."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

import artery_dae as ad
from artery_dae.problem import build_problem
from artery_dae.solvers.sensitivity import SensitivitySystem, check_sensitivities

TUBE = ad.PhysicalParameters(wall="tube", beta=20.0, gamma=0.0)
GRID = ad.GridParameters(n=20)
#: A prescribed inflow with a resistance outflow: the start is the steady flow of Q_in,
#: whose flow Q = R_0^2 u(0) involves the free end radius R_0.
FLOW_RES = ad.Scenario(inflow="flow", q_in=0.3, outflow="resistance", r_out=5.0, p_out=10.0)
#: The paper's forced pressures, with a viscoelastic tube (gamma > 0: R_0 differential).
FORCED = ad.Scenario("forced", eps=1.0, St=2.5, dp=0.5)
IDA = ad.IDAOptions(rtol=1e-6, atol=1e-8)
IDA_FD = ad.IDAOptions(rtol=1e-10, atol=1e-12)


def _vary(name, value, physics, scenario):
    if hasattr(physics, name) and name != "p_out":
        return physics.replace(**{name: value}), scenario
    return physics, dataclasses.replace(scenario, **{name: value})


def test_beta_is_a_sensitivity_parameter_of_the_tube_only():
    assert check_sensitivities(("beta",), TUBE, FLOW_RES) == ("beta",)
    with pytest.raises(ValueError, match="'beta' is not a constant of the wall law "
                       "'exponential'"):
        check_sensitivities(("beta",), ad.PhysicalParameters(), ad.Scenario())
    with pytest.raises(ValueError, match="'c' is not a constant of the wall law 'tube'"):
        check_sensitivities(("c",), TUBE, FLOW_RES)


def test_model_parameters_of_the_tube():
    model = build_problem(TUBE, GRID, FLOW_RES).model
    assert model.parameters == {"beta": 20.0, "gamma": 0.0, "q_in": 0.3, "r_out": 5.0,
                                "p_out": 10.0}
    with model.with_parameters(beta=25.0):
        assert model.wall.beta == 25.0 and model.parameters["beta"] == 25.0
    assert model.wall.beta == 20.0


@pytest.mark.parametrize(("name", "scenario"), [
    ("beta", FLOW_RES), ("q_in", FLOW_RES), ("r_out", FLOW_RES), ("beta", FORCED)])
def test_initial_sensitivities_match_differences_of_build_problem(name, scenario):
    """The start's flow Q = R_0^2 u(0) is not linear in y at a free end radius: before, its
    derivative squared the sensitivity's own R_0 (q_in's start was off by a factor 500,
    beta's and r_out's by 1 and 0.14 of their size)."""
    physics = TUBE.replace(gamma=0.5) if scenario is FORCED else TUBE
    system = SensitivitySystem(build_problem(physics, GRID, scenario), (name,))
    value = system.values[0]
    h = 1e-3 * value
    up, down = (build_problem(varied, GRID, varied_scenario) for varied, varied_scenario in
                (_vary(name, v, physics, scenario) for v in (value + h, value - h)))
    for got, fd in ((system.S0[0], (up.y0 - down.y0) / (2 * h)),
                    (system.SP0[0], (up.yp0 - down.yp0) / (2 * h))):
        scale = max(np.abs(fd).max(), np.abs(got).max())
        # Measured: 1e-9 of the scale (the differences' O(h^2) and Newton tolerances).
        assert np.abs(got - fd).max() <= 1e-5 * scale + 1e-9
    assert np.abs(system.S0[0]).max() > 0


@pytest.mark.parametrize(("names", "scenario"), [
    (("beta", "q_in", "r_out"), FLOW_RES), (("beta",), FORCED)])
def test_whole_run_sensitivities_match_differences_of_runs(names, scenario):
    physics = TUBE.replace(gamma=0.5) if scenario is FORCED else TUBE
    run = dict(t_end=0.5, dt_out=0.01)
    sol = ad.simulate(physics, GRID, scenario, options=IDA, sensitivities=names, **run)
    tight = ad.simulate(physics, GRID, scenario, options=IDA_FD, sensitivities=names, **run)
    for name in names:
        value = sol.physics.beta if name == "beta" else getattr(scenario, name)
        h = 1e-3 * value
        runs = []
        for v in (value + h, value - h):
            varied, varied_scenario = _vary(name, v, physics, scenario)
            runs.append(ad.simulate(varied, GRID, varied_scenario, options=IDA_FD, **run))
        for field in ("R_mid", "p_mid"):
            fd = (getattr(runs[0], field) - getattr(runs[1], field)) / (2 * h)
            got, ref = sol.sensitivity(name, field), tight.sensitivity(name, field)
            # Measured for beta: 8.3e-5 (p_mid, flow-resistance) and 1.3e-6 (forced) of
            # max |fd|; the tight run within 1.3e-5 of the differences.
            assert np.abs(got - fd).max() <= 1e-3 * np.abs(fd).max(), (name, field)
            assert np.abs(ref - fd).max() <= 1e-4 * np.abs(fd).max(), (name, field)
