"""The tube-law family: p = p_ref + beta (R / R_u - 1) + gamma R_t / R_u, free end radii."""

import numpy as np
import pytest
from helpers import assert_jacobians_match

import artery_dae as ad
from artery_dae.ends import EndPressures, Ends, ResistanceOutflow
from artery_dae.ends_flow import PrescribedFlow
from artery_dae.layouts import make_model
from artery_dae.newton import newton
from artery_dae.params import GridParameters, PhysicalParameters
from artery_dae.scenarios import Scenario
from artery_dae.spec import RunSpec
from artery_dae.walls import WALL_LAWS, TubeLaw

ENDS = {
    "pressure": EndPressures(10.5, 10.0, eps=1.0, St=2.0),
    "flux-resistance": Ends(PrescribedFlow(0.3), ResistanceOutflow(10.0, 5.0)),
    "flux-flux": Ends(PrescribedFlow(0.3), PrescribedFlow(0.2)),
}


def _state(model, rng):
    lay = model.layout
    y = np.zeros(model.size)
    y[lay.indices("R")] = 1.0 + 0.1 * rng.random(lay.indices("R").size)
    y[lay.indices("u")] = 0.2 * rng.random(lay.indices("u").size)
    y[lay.indices("p")] = 10.0 + rng.random(lay.indices("p").size)
    for slots in model.cond_slots:
        y[slots] = 10.0 + rng.random(slots.size)
    return y, 0.2 * rng.standard_normal(model.size)


def test_the_law():
    law = TubeLaw(beta=20.0, gamma=0.5, p_ref=10.0)
    assert law.pressure(1.1, 0.2, 1.0) == pytest.approx(10.0 + 2.0 + 0.1, rel=1e-15)
    assert law.pressure_derivatives(0.5) == (10.0, 0.25)
    assert law.parameter_derivative(1.1, 0.2, 1.0, "beta") == pytest.approx(0.1)
    assert law.wave_speed == pytest.approx(np.sqrt(10.0))
    with pytest.raises(ValueError, match="beta = -1"):
        TubeLaw(beta=-1.0, gamma=0.0, p_ref=10.0)
    with pytest.raises(ValueError, match="beta = None is not set"):
        PhysicalParameters(wall="tube")


@pytest.mark.parametrize("ends", sorted(ENDS))
@pytest.mark.parametrize("gamma", [0.0, 2.0])
@pytest.mark.parametrize("Re", [None, 1.0])
@pytest.mark.parametrize("taper", [None, (1.0, 0.8)])
def test_jacobian_of_the_tube_law(ends, gamma, Re, taper):
    physics = PhysicalParameters(wall="tube", beta=20.0, gamma=gamma, Re=Re, taper=taper)
    model = make_model(physics, GridParameters(n=8), ENDS[ends])
    y, yp = _state(model, np.random.default_rng(len(ends) + int(gamma)))
    assert_jacobians_match(model, 0.1, y, yp)
    # The end radii are unknowns: differential where R' enters their rows.
    for side in (0, 1):
        flux = model.ends.gives[side] == "flux"
        assert model.differential[model.end_radius_slot(side)] == (flux or gamma > 0)


def _closed_form_physics(n=40):
    return (PhysicalParameters(wall="tube", beta=20.0, gamma=0.0), GridParameters(n=n),
            Scenario(inflow="flow", q_in=0.3, outflow="resistance", r_out=5.0, p_out=10.0))


def test_the_discrete_steady_state_is_the_closed_form():
    """p = p_out + r_out Q = 11.5 uniform, R = R_u (1 + (p - p_ref) / beta) = 1.075."""
    physics, grid, scenario = _closed_form_physics()
    model = make_model(physics, grid, scenario.ends(physics))
    zero = np.zeros(model.size)
    result = newton(lambda z: model.residual(0.0, z, zero),
                    lambda z: model.to_banded(model.jacobian_values(0.0, z, zero)[0]),
                    model.embed(model.flat_state()[model.layout.core]),
                    (model.lband, model.uband), ftol=1e-12)
    f = model.fields(0.0, result.z)
    np.testing.assert_allclose(f["p"], 11.5, rtol=1e-12)
    np.testing.assert_allclose(f["R"], 1.075, rtol=1e-12)


def test_a_run_settles_to_the_closed_form():
    """artery-dae run --wall tube --beta 20 --gamma 0 --inflow flow --q-in 0.3 --outflow
    resistance --r-out 5 --p-out 10 (n = 200, t_end = 10): the start's viscous drop leaves
    the tube, the resistance absorbs the waves. What stays is the staggered grid's
    odd-even mode, slow on the grid and undamped at gamma = 0 in an inviscid fluid: its
    size at t = 10 is set by IDA's numerical damping, so by its step history, and a
    round-off change of the Jacobian moved max |p - 11.5| from 1.3e-3 to 7.6e-3. The mean
    of neighbouring nodes removes that mode: measured 2.8e-4 and 1.1e-3 in p, 1.4e-5 and
    5.5e-5 in R in those two histories."""
    sol = ad.simulate(*_closed_form_physics(200), t_end=10.0, dt_out=0.5)
    assert np.abs(sol.p[0] - 11.5).max() > 1.0  # the start is far from it
    pair = lambda a: 0.5 * (a[1:] + a[:-1])  # noqa: E731
    assert np.abs(pair(sol.p[-1]) - 11.5).max() < 2e-3
    assert np.abs(pair(sol.R[-1]) - 1.075).max() < 1e-4
    # The odd-even part itself is small against the start's drop.
    assert np.abs(sol.p[-1] - 11.5).max() < 1e-2 * np.abs(sol.p[0] - 11.5).max()


def test_the_paper_layout_refuses_the_tube_law():
    physics = PhysicalParameters(wall="tube", beta=20.0)
    with pytest.raises(ValueError, match="layout = 'paper' does not take a wall of the tube "
                       "family; admissible: layout = 'staggered'") as e:
        make_model(physics, GridParameters(n=8, layout="paper"), EndPressures(10.0, 10.0))
    assert "\n" not in str(e.value)


def test_the_constants_of_another_wall_are_refused():
    RunSpec(wall="tube", beta=20.0).options()
    with pytest.raises(ValueError, match=r"beta = 20.0 is an option of wall 'tube', which "
                       "wall 'exponential' does not use"):
        RunSpec(beta=20.0).options()
    with pytest.raises(ValueError, match=r"c = 7.0 is an option of wall 'exponential', "
                       "which wall 'tube' does not use"):
        RunSpec(wall="tube", beta=20.0, c=7.0).options()
    # gamma is every law's: the Kelvin-Voigt coefficient of the tube too.
    RunSpec(wall="tube", beta=20.0, gamma=0.5).options()


def test_the_end_radii_of_a_forced_run_follow_the_law():
    """Prescribed pressures, the paper's forcing (3.7): the viscous steady flow is the
    start; at each end R is free, p_ref + beta (R - 1) = p(end, t) (gamma = 0)."""
    sol = ad.simulate(PhysicalParameters(wall="tube", beta=20.0, gamma=0.0),
                      GridParameters(n=20), Scenario(kind="forced"), t_end=0.5, dt_out=0.1)
    assert sol.success
    np.testing.assert_allclose(10.0 + 20.0 * (sol.R[:, [0, -1]] - 1.0), sol.p[:, [0, -1]],
                               rtol=1e-9)
    assert np.ptp(sol.R[:, -1]) > 1e-3  # the forced end's radius moves


def test_p_ref_0_is_a_tube_laws_reference_pressure_not_a_membranes():
    """The tube law's p_ref is its pressure at R = R_u, any value >= 0 (the benchmark's
    single pulse has P_d = 0); a membrane needs p_ref > 0 to be inflated at its ends."""
    assert TubeLaw.P_REF_POSITIVE is False and WALL_LAWS["exponential"].P_REF_POSITIVE
    ph = PhysicalParameters(wall="tube", beta=72.0, gamma=0.0, p_ref=0.0)
    assert ph.p_ref == 0.0 and ph.wall_law.pressure(1.0, 0.0, 1.0) == 0.0
    for wall in ("exponential", "linear"):
        with pytest.raises(ValueError, match=r"^p_ref = 0\.0 is out of range"):
            PhysicalParameters(wall=wall, p_ref=0.0)
    with pytest.raises(ValueError, match=r"^p_ref = -1\.0 is out of range"):
        PhysicalParameters(wall="tube", beta=72.0, p_ref=-1.0)
