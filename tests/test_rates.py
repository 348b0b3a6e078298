"""The fields' time derivatives at the output times (Solution.rates): from IDA's y', the
trapezoid's interpolant and the end conditions, checked against differences of outputs."""

from __future__ import annotations

import math

import numpy as np
import pytest

from artery_dae import (
    GridParameters,
    IDAOptions,
    PhysicalParameters,
    Scenario,
    TrapezoidOptions,
    simulate,
)
from artery_dae.ends import PrescribedPressure, ResistanceOutflow
from artery_dae.layouts import make_model
from artery_dae.problem import build_problem, consistent_start, start_rates
from artery_dae.scenarios import Scenario as ScenarioSpec

DT = 1e-3


def _relative_difference_error(sol, name: str, t_min: float) -> float:
    """max |central difference of the outputs - stored rate| / max |rate|, for t >= t_min."""
    f, r = getattr(sol, name), sol.rates[name]
    fd = (f[2:] - f[:-2]) / (sol.t[2:] - sol.t[:-2])[:, None]
    late = sol.t[1:-1] >= t_min
    return float(np.max(np.abs(fd[late] - r[1:-1][late])) / np.max(np.abs(r)))


@pytest.mark.parametrize("method", ["ida", "trapezoid"])
@pytest.mark.parametrize("scenario", [
    Scenario("forced", eps=1.0, St=2.5),
    Scenario("relaxation", outflow="resistance", r_out=1.0),
], ids=["forced", "resistance"])
def test_rates_are_the_time_derivatives_of_the_fields(method, scenario):
    """Central differences of outputs DT apart agree with the stored rates to O(DT^2)
    (the oscillation at St* ~ 6: (2 pi 6 DT)^2 / 6 ~ 2e-4 of the amplitude), once the
    initial layer (see artery_dae.interpolation) is over."""
    options = TrapezoidOptions(dt=DT / 4) if method == "trapezoid" else IDAOptions()
    sol = simulate(PhysicalParameters(), GridParameters(n=40), scenario, t_end=0.5,
                   dt_out=DT, method=method, options=options)
    assert sorted(sol.rates) == ["R", "S", "p", "u", "u_midpoints"]
    for name in ("u", "R", "S", "p", "u_midpoints"):
        assert sol.rates[name].shape == getattr(sol, name).shape
        err = _relative_difference_error(sol, name, 0.1)
        # The trapezoid's p rate is the slope of a step, first order in its dt.
        bound = 1.5e-3 if (method, name) == ("trapezoid", "p") else 5e-4
        assert err < bound, (name, err)
    # The clamp: R and S do not move at the ends.
    assert np.all(sol.rates["R"][:, [0, -1]] == 0.0) and np.all(sol.rates["S"][:, [0, -1]] == 0.0)
    if scenario.kind == "forced":  # the prescribed end pressure's rate, in closed form
        omega = 2.0 * math.pi * scenario.St
        np.testing.assert_allclose(sol.rates["p"][:, -1], omega * np.cos(omega * sol.t),
                                   rtol=0, atol=1e-12)
        assert np.all(sol.rates["p"][:, 0] == 0.0)
    else:  # the resistance's end pressure is an unknown: its rate is the solver's
        assert np.ptp(sol.rates["p"][:, -1]) > 0.1


def test_the_start_rates_of_the_algebraic_unknowns():
    """At t0 the consistent start has no rate for p; start_rates fills it in. Checked
    against one-sided differences of IDA outputs 1e-7 apart (the initial layer lasts some
    1e-5): measured 1e-5 relative."""
    h = 1e-7
    sol = simulate(PhysicalParameters(), GridParameters(n=40), t_eval=np.arange(4) * h,
                   t_end=3 * h, options=IDAOptions(rtol=1e-10, atol=1e-12))
    for name in ("u", "p"):
        f = sol[name]
        fd = (-3.0 * f[0] + 4.0 * f[1] - f[2]) / (2.0 * h)
        r = sol.rates[name][0]
        assert np.max(np.abs(fd - r)) < 1e-3 * np.max(np.abs(r)), name
    assert np.max(np.abs(sol.rates["p"][0])) > 10.0  # the layer: far from the zeros of yp0


def test_start_rates_keeps_the_differential_rates_and_survives_a_failure(monkeypatch):
    import artery_dae.problem as problem_module

    problem = build_problem(PhysicalParameters(), GridParameters(n=8))
    model = problem.model
    diff = model.differential
    yp = start_rates(model, problem.t0, problem.y0, problem.yp0)
    assert np.array_equal(yp[diff], problem.yp0[diff])
    assert np.all(problem.yp0[~diff] == 0.0) and np.any(yp[~diff] != 0.0)
    # Huge rates shorten the difference step (no differential unknown moves by more than
    # START_RATE_CHANGE): still finite rates.
    wild = start_rates(model, problem.t0, problem.y0, np.where(diff, 1e30, 0.0))
    assert np.all(np.isfinite(wild))

    def no_start(*args):
        raise problem_module.InitialStateError("no consistent start")

    # No consistent state nearby: yp0 comes back unchanged, the run is not stopped.
    monkeypatch.setattr(problem_module, "consistent_start", no_start)
    assert start_rates(model, problem.t0, problem.y0, problem.yp0) is problem.yp0


def test_a_consistent_start_is_a_fixed_point_of_start_rates_direction():
    """The algebraic part at t0 + h from y_d + h y_d' moves by h times the start rate."""
    problem = build_problem(PhysicalParameters(), GridParameters(n=8))
    model, diff = problem.model, problem.model.differential
    yp = start_rates(model, problem.t0, problem.y0, problem.yp0)
    h = 1e-6
    y_h, _ = consistent_start(model, h, problem.y0 + np.where(diff, h * yp, 0.0))
    moved = (y_h - problem.y0)[~diff] / h
    np.testing.assert_allclose(moved, yp[~diff], rtol=1e-3, atol=1e-6)


def test_end_pressure_rates():
    forced = PrescribedPressure(10.0, eps=0.5, St=2.0)
    assert forced.pressure_rate(0.1) == pytest.approx(0.5 * 4 * math.pi * math.cos(0.4 * math.pi))
    assert PrescribedPressure(10.0).pressure_rate(3.0) == 0.0
    assert ResistanceOutflow(10.0, 2.0).pressure_rate(0.0, np.array([11.0]),
                                                      np.array([-3.5])) == -3.5

    class Ramp(PrescribedPressure):  # no closed form: the base class's central difference
        def pressure_rate(self, t, z=None, zp=None):
            return super(PrescribedPressure, self).pressure_rate(t, z, zp)

    ramp = Ramp(10.0, eps=0.5, St=2.0)
    assert ramp.pressure_rate(0.1) == pytest.approx(forced.pressure_rate(0.1), rel=1e-8)


def test_node_rates_map_the_state_rates_onto_the_nodes():
    physics, grid = PhysicalParameters(), GridParameters(n=8)
    model = make_model(physics, grid, ScenarioSpec("forced", eps=1.0, St=2.0).pressures(physics))
    rng = np.random.default_rng(1)
    Y = rng.standard_normal((3, model.size))
    YP = rng.standard_normal((3, model.size))
    t = np.array([0.0, 0.1, 0.2])
    rates = model.node_rates(t, Y, YP)
    lay = model.layout
    np.testing.assert_array_equal(rates["R"][:, 1:-1], YP[:, lay.indices("R")])
    np.testing.assert_array_equal(rates["u_midpoints"], YP[:, lay.indices("u")])
    np.testing.assert_allclose(rates["u"], lay.nodal_velocity(YP[:, lay.indices("u")]))
    np.testing.assert_allclose(rates["p"][:, -1], 4 * math.pi * np.cos(4 * math.pi * t))


def test_a_stepper_without_y_prime_gives_no_rates():
    from test_driver import Toy, ToyOptions

    from artery_dae.solvers.driver import drive

    problem = build_problem(PhysicalParameters(), GridParameters(n=8))
    sol = drive(Toy, problem, 0.5, ToyOptions(), dt_out=0.1)
    assert sol.rates is None and sol.t.size == 6
