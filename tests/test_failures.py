"""Solver failures, interruptions and argument checks of both integrators (Python API)."""

from __future__ import annotations

import pickle
import types

import numpy as np
import pytest
import sksundae

import artery_dae.solvers.base as base
from artery_dae import (
    GridParameters,
    IDAOptions,
    PhysicalParameters,
    RunInterrupted,
    Solution,
    SolverFailure,
    TrapezoidOptions,
    build_problem,
    solve_ida,
    solve_trapezoid,
)

SOLVERS = {
    "ida": (solve_ida, IDAOptions()),
    "trapezoid": (solve_trapezoid, TrapezoidOptions(dt=1e-2)),
}


@pytest.fixture(scope="module")
def problem():
    return build_problem(PhysicalParameters(c=50.0, gamma=2.0), GridParameters(n=12))


def _interrupt_after(model, monkeypatch, t_stop: float) -> None:
    """Make the residual raise KeyboardInterrupt (as Ctrl-C would) once t > t_stop."""
    real = model.residual

    def residual(t, y, yp, out=None):
        if t > t_stop:
            raise KeyboardInterrupt
        return real(t, y, yp, out)

    monkeypatch.setattr(model, "residual", residual)


@pytest.mark.parametrize("method", SOLVERS)
def test_ctrl_c_gives_the_partial_solution(problem, monkeypatch, method):
    solve, options = SOLVERS[method]
    _interrupt_after(problem.model, monkeypatch, 0.1)
    with pytest.raises(RunInterrupted) as info:
        solve(problem, 1.0, options, dt_out=0.01)
    exc = info.value
    assert isinstance(exc, KeyboardInterrupt) and not isinstance(exc, Exception)
    assert not isinstance(exc, SolverFailure)
    assert exc.reason.startswith("interrupted")
    part = exc.partial
    assert not part.success and part.method == method
    assert 0.09 <= part.t[-1] <= exc.t_reached <= 0.1 + 1e-9
    assert part.R.shape == (part.t.size, 13)
    for name in ("u", "R", "S", "p"):
        assert np.all(np.isfinite(part[name]))
    assert exc.stats["steps"] > 0 and exc.stats["t_reached"] == exc.t_reached


@pytest.mark.parametrize("method", SOLVERS)
def test_interruption_passes_except_exception_and_is_caught_as_keyboard_interrupt(
    problem, monkeypatch, method
):
    """A user's ``except Exception:`` around a run must not swallow Ctrl-C."""
    solve, options = SOLVERS[method]
    _interrupt_after(problem.model, monkeypatch, 0.05)
    caught = None
    try:
        try:
            solve(problem, 1.0, options, dt_out=0.01)
        except Exception as exc:  # noqa: BLE001 - the user's code under test
            caught = ("Exception", exc)
    except KeyboardInterrupt as exc:
        caught = ("KeyboardInterrupt", exc)
    assert caught[0] == "KeyboardInterrupt"
    assert caught[1].partial.t[-1] > 0.0 and not caught[1].partial.success


def test_solver_failure_pickles_with_its_partial_solution(problem, monkeypatch):
    _interrupt_after(problem.model, monkeypatch, 0.05)
    with pytest.raises(RunInterrupted) as info:
        solve_ida(problem, 1.0, dt_out=0.01)
    back = pickle.loads(pickle.dumps(info.value))
    assert type(back) is RunInterrupted and back.reason == info.value.reason
    assert back.t_reached == info.value.t_reached and back.stats == info.value.stats
    np.testing.assert_array_equal(back.partial.R, info.value.partial.R)
    assert str(back) == str(info.value)


class _PoisonedIDA:
    """Wraps scikit-sundae's IDA; after ``t_bad`` its results carry NaN in ``field``."""

    def __init__(self, real, t_bad: float, field: str) -> None:
        self.real, self.t_bad, self.field = real, t_bad, field

    def init_step(self, *args):
        return self.real.init_step(*args)

    def step(self, t, method, tstop=None):
        r = self.real.step(t, method=method, tstop=tstop)
        if r.t <= self.t_bad:
            return r
        values = {"y": r.y.copy(), "yp": r.yp.copy()}
        values[self.field][2] = np.nan
        return types.SimpleNamespace(t=r.t, success=r.success, status=r.status,
                                     message=r.message, njev=r.njev, **values)


@pytest.mark.parametrize("output_mode", ["normal", "onestep"])
@pytest.mark.parametrize("field", ["y", "yp"])
def test_non_finite_state_from_ida_is_reported_not_stored(problem, monkeypatch, field,
                                                          output_mode):
    """Normal mode: the driver finds the NaN in the output at t = 0.06 and reports the last
    good output, 0.05, as reached; one-step mode: the stepper finds it at the first step
    past 0.05."""
    real_ida = sksundae.ida.IDA
    monkeypatch.setattr(sksundae.ida, "IDA",
                        lambda *a, **k: _PoisonedIDA(real_ida(*a, **k), 0.05, field))
    with pytest.raises(SolverFailure, match=f": non-finite {field} at t") as info:
        solve_ida(problem, 0.2, IDAOptions(output_mode=output_mode), dt_out=0.01)
    exc = info.value
    assert not isinstance(exc, RunInterrupted)
    assert exc.t_reached <= 0.05 and exc.partial.t[-1] <= exc.t_reached
    assert exc.stats["t_reached"] == exc.t_reached
    if output_mode == "normal":
        assert exc.reason == f"non-finite {field} at t = 0.06" and exc.t_reached == 0.05
    assert np.all(np.isfinite(exc.partial.R)) and np.all(np.isfinite(exc.partial.p))


def test_an_error_raised_inside_scikit_sundae_is_a_solver_failure(problem, monkeypatch):
    class Failing(_PoisonedIDA):
        def step(self, t, method, tstop=None):
            r = self.real.step(t, method=method, tstop=tstop)
            if r.t > self.t_bad:
                raise RuntimeError("IDASetStopTime - something SUNDIALS did not like")
            return r

    real_ida = sksundae.ida.IDA
    monkeypatch.setattr(sksundae.ida, "IDA",
                        lambda *a, **k: Failing(real_ida(*a, **k), 0.05, "y"))
    with pytest.raises(SolverFailure, match="IDA: IDASetStopTime") as info:
        solve_ida(problem, 0.2, dt_out=0.01)
    assert np.all(np.isfinite(info.value.partial.R))


# Coarse trapezoid steps are part of the parameter space here: their warning is expected.
@pytest.mark.filterwarnings("ignore::artery_dae.solvers.trapezoid.StepWarning")
def test_non_finite_trapezoid_output_is_reported(problem, monkeypatch):
    import artery_dae.solvers.trapezoid as trap

    real = trap._hermite

    def hermite(t, *args):
        out = real(t, *args)
        if t > 0.05:
            out[1] = np.inf
        return out

    monkeypatch.setattr(trap, "_hermite", hermite)
    with pytest.raises(SolverFailure, match=r": non-finite y at t = 0.07$") as info:
        solve_trapezoid(problem, 0.2, TrapezoidOptions(dt=0.02), dt_out=0.01)
    # Outputs 0.01 ... 0.06 are finite (0.06 is a step point); 0.07 is the first bad one.
    part = info.value.partial
    assert part.t[-1] == pytest.approx(0.06) and np.all(np.isfinite(part.R))
    assert info.value.t_reached == pytest.approx(0.06)


@pytest.mark.parametrize("method", SOLVERS)
@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"problem": "not a problem"}, "^problem = 'not a problem' is not a Problem"),
        ({"options": "fast"}, "^options = 'fast' is not of type"),
        ({"options": {"SOLVERS": 1}}, r"^options = \{'SOLVERS': 1\} is not of type"),
        ({"progress": 3}, "^progress = 3 is not callable"),
        ({"t_eval": "abc"}, "^t_eval = 'abc' is not an array of numbers"),
        ({"t_eval": [[0.0, 0.1]]}, r"^t_eval has shape \(1, 2\)"),
        ({"t_eval": []}, r"^t_eval has shape \(0,\)"),
        ({"t_eval": [0.0, 0.1, 0.1]}, r"^t_eval\[2\] = 0.1 does not increase"),
        ({"t_eval": [-0.1, 0.1]}, r"^t_eval spans \[-0.1, 0.1\]"),
        ({"dt_out": float("nan")}, "^dt_out = nan is not finite"),
        ({"dt_out": 1e-9}, "^dt_out = 1e-09 gives 1e.09 output times"),
        ({"dt_out": True}, "^dt_out = True is not a number"),
        ({"t_end": "1"}, None),  # a numeric string is accepted as float("1")
    ],
)
def test_bad_arguments_are_value_errors(problem, method, kwargs, match):
    solve, options = SOLVERS[method]
    call = {"problem": problem, "t_end": 1.0, "options": options, **kwargs}
    if match is None:
        assert solve(call.pop("problem"), **{**call, "t_end": 0.02, "dt_out": 0.01}).success
        return
    with pytest.raises(ValueError, match=match):
        solve(call.pop("problem"), call.pop("t_end"), call.pop("options"), **call)


def test_output_buffer_is_limited(problem, monkeypatch):
    monkeypatch.setattr(base, "MAX_OUTPUT_VALUES", 1000)
    with pytest.raises(ValueError, match=r"^outputs = 101 times x 45 unknowns .*admissible"):
        solve_ida(problem, 1.0, dt_out=0.01)
    assert base.output_buffer(10, 46).shape == (10, 46)


def test_first_non_finite():
    assert base.first_non_finite(a=np.ones(3), b=np.array([1.0, np.nan])) == "b"
    assert base.first_non_finite(a=np.ones(3)) is None


def test_a_solution_from_a_partial_run_saves_and_loads(problem, monkeypatch, tmp_path):
    _interrupt_after(problem.model, monkeypatch, 0.05)
    with pytest.raises(RunInterrupted) as info:
        solve_trapezoid(problem, 1.0, TrapezoidOptions(dt=1e-2), dt_out=0.01)
    info.value.partial.save(tmp_path / "p.npz")
    back = Solution.load(tmp_path / "p.npz")
    assert not back.success and back.message.startswith("interrupted")
    np.testing.assert_array_equal(back.R, info.value.partial.R)


def test_step_count():
    from artery_dae.solvers.trapezoid import step_count

    assert step_count(1.0, TrapezoidOptions(dt=0.3)) == 4  # equal steps of 0.25 <= dt
    assert step_count(1.0, TrapezoidOptions(dt=0.25)) == 4
    assert step_count(1.0, TrapezoidOptions(dt=1.0)) == 1
    with pytest.raises(ValueError, match=r"^dt = 1.5 is out of range"):
        step_count(1.0, TrapezoidOptions(dt=1.5))
    with pytest.raises(ValueError, match="needs 1000 steps; admissible: at most max_steps = 999"):
        step_count(1.0, TrapezoidOptions(dt=1e-3, max_steps=999))


def test_messages_show_numpy_scalars_as_numbers():
    from artery_dae.params import check_bool, check_instance, shown

    assert shown(np.float64(0.1)) == "0.1" and shown(np.int64(7)) == "7"
    assert shown(np.array([1.0])) == "array([1.])" and shown("a") == "'a'"
    assert check_bool("flag", True) is True
    with pytest.raises(ValueError, match=r"^flag = 1 is not a bool"):
        check_bool("flag", 1)
    assert check_instance("grid", None, GridParameters) is None
    with pytest.raises(ValueError, match="^grid = None is not a GridParameters; admissible: a "
                                         "GridParameters$"):
        check_instance("grid", None, GridParameters, default_ok=False)
