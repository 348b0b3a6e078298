import math

import numpy as np
import pytest

from artery_dae import (
    GridParameters,
    IDAOptions,
    PhysicalParameters,
    Scenario,
    SolverFailure,
    TrapezoidOptions,
    build_problem,
    simulate,
    solve_ida,
    solve_trapezoid,
)
from artery_dae.analysis import two_cell_content


@pytest.fixture(scope="module")
def problem():
    return build_problem(PhysicalParameters(c=50.0, gamma=2.0), GridParameters(n=20))


@pytest.fixture(scope="module")
def reference(problem):
    return solve_ida(problem, 0.5, IDAOptions(rtol=1e-11, atol=1e-13), dt_out=0.01)


@pytest.fixture(scope="module")
def paper_problem():
    return build_problem(PhysicalParameters(c=50.0, gamma=2.0),
                         GridParameters(n=20, layout="paper"))


@pytest.fixture(scope="module")
def paper_reference(paper_problem):
    return solve_ida(paper_problem, 0.5, IDAOptions(rtol=1e-11, atol=1e-13), dt_out=0.01)


@pytest.mark.parametrize("layout", ["staggered", "paper"])
def test_temporal_order_is_two(layout, request):
    """On a small grid whose modes dt resolves, halving dt divides the error by 4.

    Both in R and in p; p's error constant is large (fast modes feed it).  The
    staggered layout's fastest modes are about twice as fast as the paper's
    on the same grid (they are resolved, not folded), so its dt starts lower.
    """
    prefix = "" if layout == "staggered" else "paper_"
    problem = request.getfixturevalue(prefix + "problem")
    reference = request.getfixturevalue(prefix + "reference")
    dts = (2e-3, 1e-3, 5e-4, 2.5e-4) if layout == "staggered" else (4e-3, 2e-3, 1e-3, 5e-4)
    err_R, err_p = [], []
    for dt in dts:
        sol = solve_trapezoid(problem, 0.5, TrapezoidOptions(dt=dt), dt_out=0.01)
        err_R.append(np.max(np.abs(sol.R - reference.R)))
        err_p.append(np.max(np.abs(sol.p - reference.p)))
    for err in (err_R, err_p):
        orders = np.log2(np.array(err[:-1]) / np.array(err[1:]))
        assert np.all(np.abs(orders - 2.0) <= 0.2), orders
    assert err_R[-1] < 2e-6 and err_p[-1] < 2e-3


def test_statistics_and_options_recorded(problem):
    sol = solve_trapezoid(problem, 0.2, TrapezoidOptions(dt=1e-2))
    st = sol.stats
    assert st["steps"] == 20 and st["t_reached"] == pytest.approx(0.2)
    assert st["nonlinear_iters"] >= st["steps"]
    assert 1 <= st["jacobian_evals"] <= st["nonlinear_iters"]
    assert st["residual_evals"] > st["nonlinear_iters"]
    assert st["backtracks"] >= 0 and st["nonlinear_conv_failures"] >= 0
    assert st["error_test_failures"] is None  # no error test
    assert st["cpu_s"] > 0 and st["wall_s"] > 0
    assert sol.method == "trapezoid" and sol.options["dt_used"] == pytest.approx(1e-2)


def test_every_step_satisfies_the_dae(problem):
    """F = 0 at every time level, with the trapezoidal derivative."""
    dt = 5e-3
    sol = solve_trapezoid(problem, 0.1, TrapezoidOptions(dt=dt), dt_out=dt)
    model = problem.model
    Y = [model.layout.pack(sol.velocity_unknowns[k], sol.R[k], sol.S[k], sol.p[k])
         for k in range(sol.t.size)]
    yp = problem.yp0
    for k in range(1, len(Y)):
        yp = np.where(model.differential, 2.0 * (Y[k] - Y[k - 1]) / dt - yp, 0.0)
        F = model.residual(sol.t[k], Y[k], yp)
        assert np.max(np.abs(F)) < 1e-6


@pytest.mark.filterwarnings("ignore::artery_dae.solvers.trapezoid.StepWarning")
def test_steps_land_on_t_end(problem):
    sol = solve_trapezoid(problem, 0.1, TrapezoidOptions(dt=0.03))
    assert sol.stats["steps"] == 4 and sol.options["dt_used"] == pytest.approx(0.025)
    assert sol.t[-1] == 0.1


def test_outputs_between_steps_are_interpolated(problem):
    on_grid = solve_trapezoid(problem, 0.2, TrapezoidOptions(dt=1e-3), dt_out=1e-3)
    off_grid = solve_trapezoid(problem, 0.2, TrapezoidOptions(dt=1e-3), t_eval=[0.0, 0.1005, 0.2])
    k = 100
    expected = 0.5 * (on_grid.R[k] + on_grid.R[k + 1])
    np.testing.assert_allclose(off_grid.R[1], expected, atol=1e-6)
    np.testing.assert_array_equal(off_grid.R[-1], on_grid.R[-1])


@pytest.mark.parametrize("layout", ["staggered", "paper"])
def test_converges_from_the_impulsive_start_on_the_papers_grid(layout):
    """The first steps after the t = 0 switch need damping; they must not fail."""
    pb = build_problem(PhysicalParameters(), GridParameters(n=200, layout=layout))
    sol = solve_trapezoid(pb, 0.05, TrapezoidOptions(dt=2e-3))
    assert sol.success and np.all(np.isfinite(sol.p))


def test_trapezoid_leaves_no_two_cell_pattern_in_the_staggered_layout():
    """p near the ends at t = 0.2 after the switch, n = 200, dt = 1e-3 (the paper's layout
    keeps a persistent two-cell pattern there: ``docs/model.md``, section "The paper's
    layout has stiff grid-scale modes")."""
    content = {}
    for layout in ("staggered", "paper"):
        pb = build_problem(PhysicalParameters(), GridParameters(n=200, layout=layout))
        trap = solve_trapezoid(pb, 0.2, TrapezoidOptions(dt=1e-3), t_eval=[0.0, 0.2])
        ida = solve_ida(pb, 0.2, IDAOptions(rtol=1e-9, atol=1e-11), t_eval=[0.0, 0.2])
        content[layout] = (two_cell_content(trap.p[-1]), two_cell_content(ida.p[-1]))
    stag, paper = content["staggered"], content["paper"]
    # Staggered: only the smooth curvature, the same as IDA's.
    assert stag[0] < 1e-4 and stag[0] <= 1.5 * stag[1]
    # Paper: a two-cell pattern 100 times larger, and twice IDA's (undamped ringing).
    assert paper[0] > 100 * stag[0] and paper[0] > 2 * paper[1]


def test_newton_failure_raises_with_the_partial_solution(problem):
    with pytest.raises(SolverFailure) as info:
        solve_trapezoid(problem, 0.5, TrapezoidOptions(dt=1e-2, max_newton_iters=2, rtol=1e-14,
                                                       atol=1e-16), dt_out=0.01)
    exc = info.value
    assert "Newton" in exc.reason
    assert exc.partial.method == "trapezoid" and not exc.partial.success
    assert exc.partial.t.size >= 1 and exc.partial.t[-1] <= exc.t_reached + 1e-12
    assert np.all(np.isfinite(exc.partial.R))


def test_non_finite_residual_is_reported(problem, monkeypatch):
    model = problem.model
    real = model.residual

    def poisoned(t, y, yp, out=None):
        out = real(t, y, yp, out)
        if t > 0.05:
            out[:] = np.nan
        return out

    monkeypatch.setattr(model, "residual", poisoned)
    with pytest.raises(SolverFailure, match="non-finite") as info:
        solve_trapezoid(problem, 0.2, TrapezoidOptions(dt=1e-2), dt_out=0.01)
    assert info.value.t_reached == pytest.approx(0.05)
    assert np.all(np.isfinite(info.value.partial.p))


def test_wall_clock_limit(problem):
    """Read from an injected clock that advances 1 s per reading: the limit of 2.5 s is
    passed after the third step, whatever the machine's speed."""
    readings = iter(range(10**6))
    with pytest.raises(SolverFailure, match="wall-clock limit max_wall_s = 2.5 s") as info:
        solve_trapezoid(problem, 50.0, TrapezoidOptions(dt=1e-2, max_wall_s=2.5),
                        clock=lambda: float(next(readings)))
    assert info.value.stats["steps"] == 3 and info.value.t_reached == pytest.approx(0.03)


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"dt": 0.0}, "^dt = 0.0 is out of range"),
        ({"dt": -1e-3}, "^dt = "),
        ({"dt": math.nan}, "^dt = nan is not finite"),
        ({"dt": math.inf}, "^dt = inf is not finite"),
        ({"rtol": 1.0}, "^rtol = "),
        ({"rtol": 0.0}, "^rtol = "),
        ({"atol": -1.0}, "^atol = "),
        ({"max_newton_iters": 1}, "^max_newton_iters = "),
    ],
)
def test_bad_options(kwargs, match):
    with pytest.raises(ValueError, match=match):
        TrapezoidOptions(**kwargs)


def test_dt_larger_than_the_run(problem):
    with pytest.raises(ValueError, match=r"^dt = 2.0 is out of range; admissible: \(0, t_end"):
        solve_trapezoid(problem, 1.0, TrapezoidOptions(dt=2.0))


def test_too_many_steps_refused_before_running(problem):
    with pytest.raises(ValueError, match="max_steps"):
        solve_trapezoid(problem, 1.0, TrapezoidOptions(dt=1e-6, max_steps=1000))


def test_simulate_with_the_trapezoid():
    sol = simulate(PhysicalParameters(), GridParameters(n=8), t_end=0.05, method="trapezoid",
                   options=TrapezoidOptions(dt=1e-3))
    assert sol.method == "trapezoid" and sol.stats["steps"] == 50


def test_a_step_longer_than_the_physics_allows_is_warned(problem):
    """dt = 0.05 against 1/St* = 0.163 (c = 50): fewer than 10 steps per period."""
    from artery_dae.solvers.trapezoid import StepWarning, check_step_against_period

    with pytest.warns(StepWarning, match=r"^dt = 0.05 is longer than 1/10 .* 1/St\* "
                      r"\(linear estimate\) = 0.16"):
        solve_trapezoid(problem, 0.1, TrapezoidOptions(dt=0.05))
    assert check_step_against_period(problem, 0.015) is None
    forced = build_problem(PhysicalParameters(), GridParameters(n=8),
                           Scenario("forced", St=20.0))
    assert "1/St of the forcing = 0.05" in check_step_against_period(forced, 0.01)
    assert check_step_against_period(forced, 0.005) is None


def test_the_cli_warns_in_one_line(tmp_path, capsys):
    from artery_dae.cli import main

    assert main(["run", "--method", "trapezoid", "--dt", "0.05", "--t-end", "0.1", "--n", "8",
                 "--no-plots", "--out", str(tmp_path)]) == 0
    # The package's lines only: a progress line joins them when a run lasts over 2 s.
    err = [line for line in capsys.readouterr().err.splitlines()
           if line.startswith("artery-dae: ")]
    assert len(err) == 1 and err[0].startswith("artery-dae: warning: dt = 0.05 is longer "
                                               "than 1/10")
