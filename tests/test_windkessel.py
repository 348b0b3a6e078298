"""The three-element Windkessel outflow: its Jacobian, its steady state, its law along a
run, its fields as flags and TOML keys, and bad input."""

from __future__ import annotations

import numpy as np
import pytest
from helpers import assert_jacobians_match, random_state

from artery_dae.analysis import end_flow_rates
from artery_dae.cli import main
from artery_dae.ends import OUTFLOWS, EndPressures, Ends
from artery_dae.ends_windkessel import Windkessel
from artery_dae.layouts import make_model
from artery_dae.params import GridParameters, PhysicalParameters
from artery_dae.run import build_run
from artery_dae.scenarios import Scenario
from artery_dae.spec import RunSpec, field_info

WK = {"outflow": "windkessel", "r1": 0.5, "r2": 4.0, "compliance": 0.2}


@pytest.mark.parametrize("layout", ["staggered", "paper"])
@pytest.mark.parametrize("gamma", [0.0, 2.0])
@pytest.mark.parametrize("Re", [None, 1.0])
def test_jacobian_with_a_windkessel_matches_finite_differences(layout, gamma, Re):
    left = EndPressures(10.0, 10.0, eps=1.0, St=2.5, end="left").left
    model = make_model(PhysicalParameters(gamma=gamma, Re=Re), GridParameters(n=10,
                       layout=layout), Ends(left, Windkessel(9.0, 0.5, 4.0, 0.2)))
    p_L, P_c = model.layout.end_slots[1]
    assert model.layout.index("p", [10])[0] == p_L
    assert not model.differential[p_L] and model.differential[P_c]
    rng = np.random.default_rng(11)
    for t in (0.0, 0.13):
        y, yp = random_state(model, rng)
        y[[p_L, P_c]] = 10.0 + rng.standard_normal(2)
        assert_jacobians_match(model, t, y, yp)


@pytest.fixture(scope="module")
def windkessel_run():
    """Prescribed p(0) = p_ref = 10 and p_out = 9: the inviscid tube carries a steady flow
    with p(L) = p(0) (Bernoulli between the clamped ends), so Q -> (p_ref - p_out) / (R1 + R2)."""
    spec = RunSpec(n=40, t_end=30.0, dt_out=0.25, rtol=1e-8, atol=1e-10, p_out=9.0, **WK)
    return build_run(spec).solve()


def test_the_windkessel_settles_to_its_closed_form(windkessel_run):
    sol = windkessel_run
    Q_steady = (10.0 - 9.0) / (0.5 + 4.0)
    assert end_flow_rates(sol)[1][-1] == pytest.approx(Q_steady, rel=1e-6)
    assert end_flow_rates(sol)[0][-1] == pytest.approx(Q_steady, rel=1e-6)
    assert sol.p[-1, -1] == pytest.approx(10.0, rel=1e-6)
    assert np.ptp(sol.p[:, -1]) > 0.1  # it starts away from there


def test_the_windkessel_law_along_the_run(windkessel_run):
    """P_c = p(L) - R1 Q(L) obeys C dP_c/dt = Q - (P_c - p_out) / R2 (differences of the
    outputs: second order in the output spacing)."""
    sol = windkessel_run
    Q = end_flow_rates(sol)[1]
    P_c = sol.p[:, -1] - 0.5 * Q
    dt = np.diff(sol.t)
    lhs = 0.2 * np.diff(P_c) / dt
    mid = lambda a: 0.5 * (a[1:] + a[:-1])  # noqa: E731
    rhs = mid(Q) - (mid(P_c) - 9.0) / 4.0
    late = sol.t[1:] > 5.0  # past the start's fast transient, which 0.25 does not resolve
    assert np.abs(lhs - rhs)[late].max() < 1e-3 * np.abs(rhs).max() + 1e-4


def test_the_windkessel_fields_are_flags_and_keys():
    assert OUTFLOWS["windkessel"] is Windkessel
    info = field_info()
    for name in ("r1", "r2", "compliance"):
        assert info[name].sensitivity and info[name].default is None
    assert info["compliance"].dimension == "flow rate * time / pressure"
    ends = Scenario(**WK).ends(PhysicalParameters())
    assert ends.right == Windkessel(10.0, 0.5, 4.0, 0.2)  # p_out: p_ref
    assert Windkessel(9.0, 0.5, 4.0, 0.2).steady_pressure(0.5) == 9.0 + 4.5 * 0.5


@pytest.mark.parametrize(("changes", "words"), [
    ({"r1": -1.0}, "r1 = -1.0 is out of range"),
    ({"r2": 0.0}, "r2 = 0.0 is out of range"),
    ({"compliance": -0.2}, "compliance = -0.2 is out of range"),
    ({"compliance": None}, "compliance = None is not set"),
    ({"outflow": "resistance", "r_out": 1.0}, "r1 = 0.5 is an option of outflow "
     "'windkessel', which outflow 'resistance' does not use"),
    ({"r_out": 1.0}, "r_out = 1.0 is an option of outflow 'resistance', which outflow "
     "'windkessel' does not use"),
    ({"scenario": "forced"}, "end = 'right' is the outflow end"),
])
def test_bad_windkessel_input_is_refused(changes, words):
    with pytest.raises(ValueError, match="^" + words):
        Scenario(**{"kind": changes.pop("scenario", "relaxation"), **WK, **changes})


def test_the_cli_refuses_windkessel_options_with_another_outflow(tmp_path, capsys):
    code = main(["run", "--outflow", "resistance", "--r-out", "1", "--compliance", "0.2",
                 "--out", str(tmp_path)])
    out, err = capsys.readouterr()
    assert code == 2 and out == "" and len(err.strip().splitlines()) == 1
    assert "compliance = 0.2 is an option of --outflow windkessel" in err
