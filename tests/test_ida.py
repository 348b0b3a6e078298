import numpy as np
import pytest
import sksundae

from artery_dae import (
    GridParameters,
    IDAOptions,
    PhysicalParameters,
    SolverFailure,
    build_problem,
    solve_ida,
)


@pytest.fixture(scope="module")
def problem():
    return build_problem(PhysicalParameters(c=50.0, gamma=2.0), GridParameters(n=20))


def test_output_times_and_shapes(problem):
    t_eval = np.linspace(0.0, 0.5, 11)
    sol = solve_ida(problem, 0.5, t_eval=t_eval)
    np.testing.assert_array_equal(sol.t, t_eval)
    for name in ("u", "R", "S", "p"):
        assert sol[name].shape == (11, 21)
        assert np.all(np.isfinite(sol[name]))
    np.testing.assert_array_equal(sol.R[:, [0, -1]], 1.0)
    np.testing.assert_array_equal(sol.S[:, 0], 0.0)
    np.testing.assert_array_equal(sol.S[:, -1], 2.0)
    np.testing.assert_array_equal(sol.p[:, [0, -1]], 10.0)
    assert sol.success and sol.method == "ida"


def test_statistics(problem):
    sol = solve_ida(problem, 0.5)
    st = sol.stats
    assert st["steps"] > 10
    assert st["residual_evals"] >= st["steps"]
    # Analytic Jacobian, start computed by us: every residual call is a Newton iteration.
    assert st["nonlinear_iters"] == st["residual_evals"]
    assert 0 < st["jacobian_evals"] < st["steps"]
    assert st["cpu_s"] > 0 and st["wall_s"] > 0
    assert st["t_reached"] == 0.5
    assert st["nonlinear_conv_failures"] >= 0 and st["error_test_failures"] >= 0
    assert st["backtracks"] is None  # IDA's Newton does no line search


def test_outputs_do_not_change_the_integration(problem):
    """Outputs are interpolated: the internal steps, hence the values, are the same."""
    coarse = solve_ida(problem, 0.5, t_eval=[0.0, 0.25, 0.5])
    fine = solve_ida(problem, 0.5, dt_out=0.001)
    assert coarse.stats["steps"] == fine.stats["steps"]
    k = int(np.argmin(np.abs(fine.t - 0.25)))
    np.testing.assert_allclose(coarse.R[1], fine.R[k], rtol=0, atol=1e-13)
    np.testing.assert_allclose(coarse.R[-1], fine.R[-1], rtol=0, atol=1e-13)


# The reference at rtol 1e-12 is below the floor at n = 20 on purpose (it only has to be
# far more accurate than the runs it judges): its ToleranceWarning is expected.
@pytest.mark.filterwarnings("ignore::artery_dae.solvers.ida.ToleranceWarning")
def test_error_shrinks_with_rtol(problem):
    """Down to rtol 1e-9, without failures (against IDA at rtol 1e-12)."""
    ref = solve_ida(problem, 0.5, IDAOptions(rtol=1e-12, atol=1e-14), dt_out=0.01)
    errors = []
    for rtol in (1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9):
        sol = solve_ida(problem, 0.5, IDAOptions(rtol=rtol, atol=rtol * 1e-2), dt_out=0.01)
        assert sol.success
        errors.append(np.max(np.abs(sol.R - ref.R)))
    assert all(a > b for a, b in zip(errors[:-1], errors[1:], strict=True)), errors
    assert errors[-1] < 1e-9


@pytest.mark.parametrize("linear_solver", ["sparse", "dense"])
def test_linear_solvers_agree(problem, linear_solver):
    band = solve_ida(problem, 0.2, IDAOptions(rtol=1e-9, atol=1e-11), t_eval=[0.0, 0.2])
    other = solve_ida(problem, 0.2, IDAOptions(rtol=1e-9, atol=1e-11, linear_solver=linear_solver),
                      t_eval=[0.0, 0.2])
    assert other.options["linear_solver_used"] == linear_solver
    np.testing.assert_allclose(other.R[-1], band.R[-1], atol=1e-8)


def test_finite_difference_jacobian_agrees(problem):
    ref = solve_ida(problem, 0.1, IDAOptions(rtol=1e-9, atol=1e-11), t_eval=[0.0, 0.1])
    fd = solve_ida(problem, 0.1, IDAOptions(rtol=1e-9, atol=1e-11, linear_solver="dense",
                                            jacobian="finite-difference"), t_eval=[0.0, 0.1])
    np.testing.assert_allclose(fd.p[-1], ref.p[-1], atol=1e-7)
    assert fd.stats["nonlinear_iters"] is None and fd.stats["error_test_failures"] is None
    assert fd.stats["jacobian_evals"] > 0
    # Each difference-quotient Jacobian costs N residual calls.
    assert fd.stats["residual_evals"] > problem.model.size * fd.stats["jacobian_evals"]


@pytest.mark.parametrize("max_order", [1, 2])
def test_low_orders_run(problem, max_order):
    sol = solve_ida(problem, 0.2, IDAOptions(max_order=max_order), t_eval=[0.0, 0.2])
    high = solve_ida(problem, 0.2, IDAOptions(), t_eval=[0.0, 0.2])
    np.testing.assert_allclose(sol.R[-1], high.R[-1], atol=1e-5)


@pytest.mark.parametrize("output_mode", ["normal", "onestep"])
def test_step_budget_raises_with_partial_solution(problem, output_mode):
    with pytest.raises(SolverFailure) as info:
        solve_ida(problem, 1.0, IDAOptions(max_steps=200, output_mode=output_mode),
                  dt_out=0.001)
    exc = info.value
    assert "max_steps" in exc.reason
    assert 0.0 < exc.t_reached < 1.0
    part = exc.partial
    assert not part.success and part.t.size >= 1
    assert part.t[-1] <= exc.t_reached
    assert exc.stats["steps"] == 200
    assert np.all(np.isfinite(part.R))


class FakeClock:
    """A wall clock that advances by ``tick`` seconds each time it is read."""

    def __init__(self, tick: float) -> None:
        self.now = 0.0
        self.tick = tick

    def __call__(self) -> float:
        self.now += self.tick
        return self.now


@pytest.mark.parametrize("output_mode", ["normal", "onestep"])
def test_wall_clock_limit(problem, output_mode):
    """The limit is read from the injected clock: 1 s per reading passes 2.5 s at the third
    step, whatever the machine's speed. The clock is read once at the start and once per
    accepted step, when the next step begins (in normal mode from inside IDA's residual
    callback, in one-step mode too): the same readings in both modes."""
    with pytest.raises(SolverFailure, match="wall-clock limit max_wall_s = 2.5 s") as info:
        solve_ida(problem, 100.0, IDAOptions(max_wall_s=2.5, output_mode=output_mode),
                  clock=FakeClock(1.0))
    assert info.value.stats["steps"] == 3 and info.value.stats["wall_s"] > 2.5
    assert not info.value.partial.success and info.value.t_reached < 1.0
    sol = solve_ida(problem, 0.05, IDAOptions(max_wall_s=1e9), clock=FakeClock(1.0))
    assert sol.success


def test_non_finite_residual_is_reported_not_propagated(problem, monkeypatch):
    model = problem.model
    real = model.residual

    def poisoned(t, y, yp, out=None):
        out = real(t, y, yp, out)
        if t > 0.05:
            out[3] = np.nan
        return out

    monkeypatch.setattr(model, "residual", poisoned)
    with pytest.raises(SolverFailure, match="non-finite") as info:
        solve_ida(problem, 0.2, dt_out=0.01)
    part = info.value.partial
    assert part.t[-1] <= 0.05 + 1e-12
    assert np.all(np.isfinite(part.p))


def test_progress_is_reported(problem, monkeypatch):
    import artery_dae.solvers.driver as driver

    monkeypatch.setattr(driver, "PROGRESS_INTERVAL_S", 0.0)
    calls = []
    solve_ida(problem, 0.1, progress=lambda t, t_end, steps: calls.append((t, t_end, steps)))
    assert calls and all(0 < t <= 0.1 and te == 0.1 for t, te, _ in calls)
    assert [s for *_, s in calls] == sorted(s for *_, s in calls)


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"t_eval": [0.0, 0.2, 0.1]}, "^t_eval.*increas"),
        ({"t_eval": [0.0, 2.0]}, "^t_eval.*admissible"),
        ({"t_eval": [0.0, np.nan]}, r"^t_eval\[1\]"),
        ({"dt_out": 0.0}, "^dt_out"),
        ({"dt_out": 5.0}, "^dt_out"),
    ],
)
def test_bad_output_times(problem, kwargs, match):
    with pytest.raises(ValueError, match=match):
        solve_ida(problem, 1.0, **kwargs)


@pytest.mark.parametrize("t_end", [0.0, -1.0, np.inf, np.nan])
def test_bad_final_time(problem, t_end):
    with pytest.raises(ValueError, match="^t_end = "):
        solve_ida(problem, t_end)


@pytest.mark.parametrize("method", ["ida", "trapezoid"])
def test_dt_out_with_t_eval_is_refused(problem, method):
    """dt_out would be ignored: both names are in the message."""
    from artery_dae import simulate, solve_trapezoid

    solve = solve_ida if method == "ida" else solve_trapezoid
    match = r"^dt_out = 0.1 and t_eval are both given; admissible: one of them"
    with pytest.raises(ValueError, match=match):
        solve(problem, 0.5, t_eval=[0.0, 0.5], dt_out=0.1)
    with pytest.raises(ValueError, match=match):
        simulate(grid=GridParameters(n=8), t_end=0.5, method=method, t_eval=[0.5], dt_out=0.1)


class _CountingIDA:
    """scikit-sundae's IDA with its step() calls counted."""

    def __init__(self, real) -> None:
        self.real, self.calls = real, 0

    def init_step(self, *args):
        return self.real.init_step(*args)

    def step(self, t, method, tstop=None):
        self.calls += 1
        return self.real.step(t, method=method, tstop=tstop)


@pytest.mark.parametrize(
    "physics, grid, scenario",
    [
        ({}, {}, {}),
        ({"c": 5.0}, {}, {}),
        ({"c": 1000.0}, {}, {}),
        ({}, {"layout": "paper"}, {}),
        ({}, {}, {"kind": "forced", "St": 1.2}),
    ],
    ids=["default", "c=5", "c=1000", "paper", "forced"],
)
def test_normal_mode_reproduces_one_step_mode_bit_for_bit(monkeypatch, physics, grid,
                                                          scenario):
    """The steps, failures and evaluations inferred from the residual callback in normal
    mode are those one-step mode reads from IDA's returns, and the outputs are identical,
    with far fewer step() calls."""
    from artery_dae import Scenario

    pb = build_problem(PhysicalParameters(**{"gamma": 2.0, **physics}),
                       GridParameters(**{"n": 16, **grid}), Scenario(**scenario))
    made = []
    real_ida = sksundae.ida.IDA
    monkeypatch.setattr(sksundae.ida, "IDA",
                        lambda *a, **k: made.append(_CountingIDA(real_ida(*a, **k))) or made[-1])
    sols = {mode: solve_ida(pb, 1.0, IDAOptions(output_mode=mode), dt_out=0.01)
            for mode in ("normal", "onestep")}
    normal, onestep = sols["normal"], sols["onestep"]
    for name in ("u", "R", "S", "p"):
        assert np.array_equal(normal[name], onestep[name])
    timing = ("cpu_s", "wall_s")
    counts = {k: v for k, v in normal.stats.items() if k not in timing}
    assert counts == {k: v for k, v in onestep.stats.items() if k not in timing}
    assert counts["steps"] > 100 and counts["t_reached"] == 1.0
    # normal: one call per output time after t0, plus the first one-step call
    assert made[0].calls == 100 + 1 < made[1].calls
    assert made[1].calls >= counts["steps"] + 100


def test_a_failure_gives_the_same_partial_in_both_modes(problem):
    parts = {}
    for mode in ("normal", "onestep"):
        with pytest.raises(SolverFailure) as info:
            solve_ida(problem, 1.0, IDAOptions(max_steps=150, output_mode=mode), dt_out=0.001)
        parts[mode] = info.value
    normal, onestep = parts["normal"], parts["onestep"]
    assert normal.reason == onestep.reason and normal.t_reached == onestep.t_reached
    assert np.array_equal(normal.partial.R, onestep.partial.R) and normal.partial.t.size > 10
    assert normal.stats["residual_evals"] == onestep.stats["residual_evals"]


def test_bad_output_mode():
    with pytest.raises(ValueError, match="^output_mode = 'fast' is not known; admissible: "
                                         "normal, onestep$"):
        IDAOptions(output_mode="fast")
