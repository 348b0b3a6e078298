"""End conditions as objects: prescribed pressures and a resistance outflow that owns the
end pressure as an unknown (Jacobian, volume balance, the outflow law itself)."""

from __future__ import annotations

import numpy as np
import pytest
from helpers import fd_jacobians, make_model, random_state

from artery_dae import GridParameters, IDAOptions, PhysicalParameters, RunSpec, Scenario
from artery_dae.analysis import end_flow_rates
from artery_dae.ends import EndPressures, Ends, PrescribedPressure, ResistanceOutflow
from artery_dae.problem import build_problem, consistent_start
from artery_dae.run import build_run
from artery_dae.solvers import solve_ida

LAYOUTS = ["staggered", "paper"]


def resistance_ends(r_out: float = 20.0, p_out: float = 10.0, forced_left: bool = False):
    left = PrescribedPressure(10.0, 1.0 if forced_left else 0.0, 2.5)
    return Ends(left, ResistanceOutflow(p_out, r_out))


@pytest.mark.parametrize("layout", LAYOUTS)
@pytest.mark.parametrize("gamma", [0.0, 2.0])
@pytest.mark.parametrize("Re", [None, 1.0])
def test_jacobian_with_a_resistance_outflow_matches_finite_differences(layout, gamma, Re):
    model = make_model(n=10, pressures=resistance_ends(forced_left=True), layout=layout,
                       gamma=gamma, Re=Re)
    assert model.size == model.layout.core_size + 1
    assert model.layout.index("p", [0, 10]).tolist() == [-1, model.size - 1]
    assert not model.differential[-1]  # the end pressure is algebraic
    rng = np.random.default_rng(3)
    for t in (0.0, 0.13):
        y, yp = random_state(model, rng)
        y[-1] = 10.0 + rng.standard_normal()
        J_y, J_yp = model.jacobian_values(t, y, yp)
        FD_y, FD_yp = fd_jacobians(model, t, y, yp)
        assert np.abs(model.to_dense(J_y) - FD_y).max() <= 1e-6 * np.abs(FD_y).max()
        assert np.abs(model.to_dense(J_yp) - FD_yp).max() <= 1e-6 * max(1.0, np.abs(FD_yp).max())
        outside = np.ones_like(FD_y, dtype=bool)
        outside[model.rows, model.cols] = False
        assert np.abs(FD_y[outside]).max() == 0.0
    # The end unknown sits at the end of y: the band is as narrow as with given pressures.
    given = make_model(n=10, layout=layout, gamma=gamma, Re=Re)
    assert (model.lband, model.uband) == (given.lband, given.uband)


@pytest.fixture(scope="module", params=LAYOUTS)
def resistance_run(request):
    scenario = Scenario(outflow="resistance", r_out=20.0)
    pb = build_problem(PhysicalParameters(), GridParameters(n=40, layout=request.param), scenario)
    sol = solve_ida(pb, 0.5, IDAOptions(rtol=1e-8, atol=1e-10), dt_out=0.05)
    return pb, sol


def test_the_outflow_pressure_follows_the_resistance_law(resistance_run):
    _, sol = resistance_run
    Q_L = end_flow_rates(sol)[1]
    # Exact at t = 0 (the consistent start); the other outputs are IDA's interpolants
    # between steps, which keep the linear law to their interpolation error, well below
    # the tolerance's rtol p_ref = 1e-7 (measured: 2e-11).
    assert sol.p[0, -1] == pytest.approx(10.0 + 20.0 * Q_L[0], rel=0, abs=1e-12)
    np.testing.assert_allclose(sol.p[:, -1], 10.0 + 20.0 * Q_L, rtol=0, atol=1e-9)
    assert np.ptp(sol.p[:, -1]) > 0.1  # the end pressure moves with the outflow
    np.testing.assert_array_equal(sol.p[:, 0], 10.0)


def test_volume_balance_with_a_resistance_outflow(resistance_run):
    """d/dt int R^2 dx = Q(0) - Q(L): exact through the midpoint fluxes (staggered), to the
    discretisation error of the end fluxes (paper)."""
    pb, sol = resistance_run
    model = pb.model
    worst, scale = 0.0, 0.0
    for k, t in enumerate(sol.t):
        y = model.layout.pack(sol.velocity_unknowns[k], sol.R[k], sol.S[k], sol.p[k])
        y[-1] = sol.p[k, -1]
        y, yp = consistent_start(model, t, y)
        f = model.fields(t, y)
        dV_dt = model.dx * np.sum(2.0 * f["R"][1:-1] * yp[model.layout.indices("R")])
        if model.layout.velocity_at_midpoints:
            F = (0.5 * (f["R"][1:] + f["R"][:-1])) ** 2 * f["u_midpoints"]
            flux = F[0] - F[-1]
        else:
            Q = f["R"] ** 2 * f["u"]
            flux = Q[0] - Q[-1]
        worst, scale = max(worst, abs(dV_dt - flux)), max(scale, abs(flux))
    # Paper layout: the discretisation error of its end fluxes, measured 9.2e-3 of the flux
    # at n = 40, 1.9e-3 at 80, 4.6e-4 at 160 (second order); staggered: 2e-16.
    limit = 1e-12 if model.layout.velocity_at_midpoints else 1.5e-2
    assert scale > 1e-3 and worst <= limit * scale


def test_a_zero_resistance_is_the_prescribed_pressure():
    """r_out = 0: p(L) = p_out = p_ref, the paper's condition, through another unknown."""
    spec = RunSpec(n=20, t_end=0.5, dt_out=0.05, rtol=1e-9, atol=1e-11)
    given = build_run(spec).solve()
    zero = build_run(spec.replace(outflow="resistance", r_out=0.0)).solve()
    np.testing.assert_array_equal(zero.p[:, -1], 10.0)
    assert np.abs(zero.R - given.R).max() < 1e-8
    assert np.abs(zero.u - given.u).max() < 1e-7


def test_scenario_checks_the_outflow_fields():
    with pytest.raises(ValueError, match="^r_out = None is not set"):
        Scenario(outflow="resistance")
    with pytest.raises(ValueError, match="^r_out = 3.0 is an option of outflow 'resistance'"):
        Scenario(r_out=3.0)
    with pytest.raises(ValueError, match="^end = 'right' is the outflow end"):
        Scenario("forced", outflow="resistance", r_out=1.0)
    with pytest.raises(ValueError, match="^r_out = -1.0 is out of range"):
        Scenario(outflow="resistance", r_out=-1.0)
    with pytest.raises(ValueError, match="^outflow = 'lumped' is not known"):
        Scenario(outflow="lumped")
    ends = Scenario("forced", end="left", outflow="resistance", r_out=5.0, p_out=9.0).ends(
        PhysicalParameters())
    assert ends.right == ResistanceOutflow(9.0, 5.0) and ends.left.eps == 1.0


def test_end_objects():
    ends = EndPressures(11.0, 10.0, eps=1.0, St=0.25, end="right")
    assert ends(1.0) == (11.0, 11.0) and ends.prescribed and ends.sizes == (0, 0)
    r = ResistanceOutflow(10.0, 2.0)
    assert r.size == 1 and r.owns_pressure and r.pressure(0.0, np.array([12.5])) == 12.5
    np.testing.assert_array_equal(r.residual(0.0, np.array([12.0]), np.zeros(1), 1.0), [0.0])
    with pytest.raises(ValueError, match="unknowns of the state"):
        Ends(PrescribedPressure(10.0), r)(0.0)
    with pytest.raises(ValueError, match="^right = 3 is not an EndCondition"):
        Ends(PrescribedPressure(10.0), 3)
    assert Ends(PrescribedPressure(10.0), r).to_dict()["right"] == {
        "kind": "resistance", "p_out": 10.0, "R_out": 2.0}
