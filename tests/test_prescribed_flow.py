"""The prescribed inflow Q(t) = R^2 u at x = 0: constant, forced, from a CSV table; its
Jacobian, the closed form with a Windkessel outflow and the rate of its late approach."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.linalg
from helpers import assert_jacobians_match, random_state
from scipy.optimize import curve_fit

from artery_dae.cli import main
from artery_dae.ends import INFLOWS, Ends
from artery_dae.ends_flow import PrescribedFlow
from artery_dae.ends_windkessel import Windkessel
from artery_dae.flow_table import FlowTable
from artery_dae.layouts import make_model
from artery_dae.newton import newton
from artery_dae.params import GridParameters, PhysicalParameters
from artery_dae.run import build_run
from artery_dae.scenarios import Scenario
from artery_dae.spec import RunSpec

CLOSED = {"inflow": "flow", "q_in": 0.5, "outflow": "windkessel", "r1": 0.5, "r2": 4.0,
          "compliance": 0.2, "p_out": 10.0}


def _table(tmp_path, rows, name="q.csv"):
    path = tmp_path / name
    path.write_text("t,Q\n" + "".join(f"{t},{q}\n" for t, q in rows))
    return str(path)


def test_a_periodic_table_repeats_and_a_held_one_holds(tmp_path):
    rows = [(0.0, 0.1), (0.2, 0.5), (0.5, 0.3), (0.8, 0.1)]
    held = FlowTable.read(_table(tmp_path, rows))
    periodic = FlowTable.read(_table(tmp_path, rows), period=1.0)
    for t, q in rows:
        assert held(t) == pytest.approx(q, abs=1e-15) and periodic(t + 3.0) == pytest.approx(q)
    assert held(5.0) == 0.1 and held.rate(5.0) == 0.0
    assert periodic(0.9) != 0.1  # the gap from 0.8 to the repeat at 1.0 is interpolated
    # The rate is the derivative of the interpolant, continuous across the rows.
    for table in (held, periodic):
        for t in (0.1, 0.21, 0.45, 0.79, 0.9):  # off the rows (Q'' jumps there)
            h = 1e-6
            fd = (table(t + h) - table(t - h)) / (2 * h)
            assert table.rate(t) == pytest.approx(fd, rel=1e-6, abs=1e-8)
        assert table.rate(0.2 - 1e-9) == pytest.approx(table.rate(0.2 + 1e-9), abs=1e-6)


@pytest.mark.parametrize(("rows", "period", "words"), [
    ([(0.0, 0.1), (0.3, 0.2), (0.3, 0.4)], None, "t is not increasing at row 3"),
    ([(0.0, 0.1), (0.5, 0.2)], 0.4, "q_in_period = 0.4 is shorter than the table"),
    ([(0.0, 0.1), (0.5, 0.2)], 0.5, "q_in_period = 0.5 is the span of the table"),
    ([(0.0, 0.1)], None, "q_in_file = .* has 1 rows"),
])
def test_bad_tables_are_refused(tmp_path, rows, period, words):
    with pytest.raises(ValueError, match=words):
        FlowTable.read(_table(tmp_path, rows), period)


def test_bad_inflow_input_is_refused(tmp_path):
    physics = PhysicalParameters()
    with pytest.raises(ValueError, match="^q_in_file = '.*missing.csv' cannot be read"):
        Scenario(inflow="flow", q_in_file=str(tmp_path / "missing.csv")).ends(physics)
    with pytest.raises(ValueError, match="^q_in = None with no q_in_file"):
        Scenario(inflow="flow").ends(physics)
    with pytest.raises(ValueError, match="^q_in_period = 1.0 is an option of q_in_file"):
        Scenario(inflow="flow", q_in=0.5, q_in_period=1.0).ends(physics)
    with pytest.raises(ValueError, match="^q_in_period = -1.0 is out of range"):
        Scenario(inflow="flow", q_in=0.5, q_in_period=-1.0)
    with pytest.raises(ValueError, match="^q_in = 0.5 is an option of inflow 'flow'"):
        Scenario(q_in=0.5)
    with pytest.raises(ValueError, match="^dp = 2.0 is not used with inflow 'flow'"):
        Scenario(inflow="flow", q_in=0.5, dp=2.0)
    with pytest.raises(ValueError, match="^layout = 'paper' does not take"):
        build_run(RunSpec(layout="paper", **CLOSED))


def test_the_cli_refuses_the_paper_layout_with_a_flow_in_one_line(tmp_path, capsys):
    code = main(["run", "--inflow", "flow", "--q-in", "0.5", "--layout", "paper",
                 "--out", str(tmp_path)])
    out, err = capsys.readouterr()
    assert code == 2 and out == "" and len(err.strip().splitlines()) == 1
    assert err.startswith("artery-dae: error: layout = 'paper' does not take")


def test_the_forms_of_the_inflow(tmp_path):
    assert INFLOWS["flow"] is PrescribedFlow
    physics = PhysicalParameters()
    const = Scenario(inflow="flow", q_in=0.5).ends(physics).left
    assert const.value(3.0) == 0.5 and const.value_rate(3.0) == 0.0
    forced = Scenario("forced", eps=0.1, St=2.0, end="left", inflow="flow",
                      q_in=0.5).ends(physics).left
    assert forced.value(0.125) == pytest.approx(0.6)
    assert forced.value_rate(0.0) == pytest.approx(0.1 * 4.0 * np.pi)
    path = _table(tmp_path, [(0.0, 0.2), (1.0, 0.4)])
    table = Scenario(inflow="flow", q_in_file=path, q_in_period=2.0).ends(physics).left
    assert table.value(2.0) == pytest.approx(0.2) and table.to_dict()["q_in_file"] == path


@pytest.mark.parametrize("gamma", [0.0, 2.0])
def test_jacobian_with_a_table_inflow_and_a_windkessel(tmp_path, gamma):
    table = FlowTable.read(_table(tmp_path, [(0.0, 0.1), (0.1, 0.5), (0.3, 0.2)]), 0.4)
    model = make_model(PhysicalParameters(gamma=gamma), GridParameters(n=12),
                       Ends(PrescribedFlow(table=table), Windkessel(9.0, 0.5, 4.0, 0.2)))
    rng = np.random.default_rng(5)
    for t in (0.05, 0.27):
        y, yp = random_state(model, rng)
        y[model.layout.end_slots[1]] = 10.0 + rng.standard_normal(2)
        y[model.end_pressure_slot(0)] = 10.5
        assert_jacobians_match(model, t, y, yp)


@pytest.fixture(scope="module")
def closed_run():
    """The issue's case: artery-dae run --inflow flow --q-in 0.5 --outflow windkessel
    --r1 0.5 --r2 4 --compliance 0.2 --p-out 10 (n = 200, t in [0, 10])."""
    run = build_run(RunSpec(**CLOSED))
    return run, run.solve()


def test_the_flow_and_windkessel_settle_to_the_closed_form(closed_run):
    _, sol = closed_run
    # p(L) = p_out + (R1 + R2) Q = 12.25 (the discrete steady state's Q(L), the nodal
    # extrapolation, is 0.49986: 5.1e-5 below).
    assert sol.p[-1, -1] == pytest.approx(12.25, rel=1e-4)
    # The first cell carries the prescribed flux: exactly at IDA's steps, to the error of
    # its interpolants between them at the outputs (measured 1.4e-10).
    R = sol.R
    F0 = (0.5 * (R[:, 0] + R[:, 1])) ** 2 * sol.velocity_unknowns[:, 0]
    assert F0[0] == pytest.approx(0.5, rel=1e-14)
    np.testing.assert_allclose(F0, 0.5, rtol=1e-9)


def test_the_late_approach_has_the_slowest_rate_of_the_linearised_system(closed_run):
    """The run's linearisation at its steady state: the slowest pair is the tube's wave
    mode damped by the wall (-0.847 +- 20.0i at n = 200), the next the Windkessel's RC
    mode, which the two-capacitor model C_tube dp/dt = Q_in - Q, C dP_c/dt = Q -
    (P_c - p_out)/R2, p = P_c + R1 Q gives to 1e-4; the late p(L, t) decays at the
    slowest rate."""
    run, sol = closed_run
    model = run.problem().model
    zero = np.zeros(model.size)
    res = newton(lambda z: model.residual(0.0, z, zero),
                 lambda z: model.to_banded(model.jacobian_values(0.0, z, zero)[0]),
                 run.problem().y0, (model.lband, model.uband), ftol=1e-12)
    assert res.converged
    J_y, J_yp = model.jacobian_values(0.0, res.z, zero)
    w = scipy.linalg.eig(-model.to_dense(J_y), model.to_dense(J_yp), right=False)
    w = w[np.isfinite(w)]
    w = w[np.argsort(-w.real)]
    slowest = w[0]
    rc = w[np.abs(w.imag) < 1e-9][0]
    # The tube's volume compliance dV/dp, V = sum R_i^2 dx, from static states.
    from artery_dae.ends import EndPressures
    from artery_dae.problem import steady_state

    def volume(p):
        m, y = steady_state(PhysicalParameters(Re=1.0), GridParameters(), EndPressures(p, p))
        return m.dx * np.sum(y[m.layout.indices("R")] ** 2)

    C_tube = (volume(12.251) - volume(12.249)) / 0.002
    R1, R2, C = 0.5, 4.0, 0.2
    two = np.roots([C_tube * R1 * C, C_tube * (1 + R1 / R2) + C, 1 / R2])
    assert rc.real == pytest.approx(two.real.max(), rel=1e-3)
    assert rc.real == pytest.approx(-1.0 / (R2 * (C + C_tube)), rel=1e-3)
    # The fitted damped oscillation of p(L, t), t in [6, 10].
    t, pL = sol.t, sol.p[:, -1]
    m = t >= 6.0

    def damped(t, a, A, k, om, ph):
        return a + A * np.exp(-k * (t - 6.0)) * np.cos(om * t + ph)

    fits = []
    for ph in np.linspace(0.0, 2 * np.pi, 8, endpoint=False):
        try:
            p, _ = curve_fit(damped, t[m], pL[m], p0=(pL[-1], 1e-4, -slowest.real,
                                                     abs(slowest.imag), ph), maxfev=20000)
        except RuntimeError:
            continue
        fits.append((np.sum((damped(t[m], *p) - pL[m]) ** 2), p))
    _, p = min(fits, key=lambda f: f[0])
    assert p[3] == pytest.approx(abs(slowest.imag), rel=1e-2)
    assert p[2] == pytest.approx(-slowest.real, rel=0.1)
