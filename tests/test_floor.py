"""The round-off floor: the algebraic atol and the ToleranceWarning (issue 13, item 5)."""

import warnings

import numpy as np
import pytest

from artery_dae import GridParameters, IDAOptions, PhysicalParameters, build_problem, solve_ida
from artery_dae.solvers import ToleranceWarning
from artery_dae.solvers.ida import (
    ALGEBRAIC_ATOL_FACTOR,
    algebraic_round_off,
    check_tolerance,
    component_atol,
    floor_at,
    tolerance_floor,
)


@pytest.fixture(scope="module")
def problem():
    return build_problem(PhysicalParameters(), GridParameters(n=200))


def test_round_off_of_p_grows_with_n(problem):
    small = build_problem(PhysicalParameters(), GridParameters(n=50))
    d200 = algebraic_round_off(problem.model, problem.y0, problem.yp0)
    d50 = algebraic_round_off(small.model, small.y0, small.yp0)
    assert d200.shape == problem.model.algebraic_idx.shape
    assert np.all(d200 >= 0)
    # About eps p_ref at least (the O(p_ref) terms of (P)), and more with 1/dx^2.
    assert np.median(d200) > 10 * np.finfo(float).eps
    assert np.median(d200) > 4 * np.median(d50)


def test_default_run_keeps_a_scalar_atol(problem):
    # The default run's error test must be that of a scalar atol, bit for bit.
    assert component_atol(IDAOptions(), problem.model, problem.y0, problem.yp0) == 1e-8
    same = IDAOptions(rtol=1e-11, atol=1e-13, algebraic_atol="same")
    assert component_atol(same, problem.model, problem.y0, problem.yp0) == 1e-13


def test_auto_raises_only_the_algebraic_atol_near_its_round_off(problem):
    model = problem.model
    options = IDAOptions(rtol=1e-10, atol=1e-12)
    atol = component_atol(options, model, problem.y0, problem.yp0)
    assert isinstance(atol, np.ndarray) and atol.shape == (model.size,)
    differential = np.flatnonzero(model.differential)
    assert np.all(atol[differential] == 1e-12)
    a = model.algebraic_idx
    delta = algebraic_round_off(model, problem.y0, problem.yp0)
    raised = atol[a] > 1e-12
    assert raised.any()
    np.testing.assert_array_equal(atol[a][raised], ALGEBRAIC_ATOL_FACTOR * delta[raised])
    near = ALGEBRAIC_ATOL_FACTOR * delta >= 1e-10 * np.abs(problem.y0[a])
    np.testing.assert_array_equal(raised, near & (ALGEBRAIC_ATOL_FACTOR * delta > 1e-12))


def test_a_float_algebraic_atol(problem):
    atol = component_atol(IDAOptions(algebraic_atol=1e-4), problem.model, problem.y0,
                          problem.yp0)
    assert np.all(atol[problem.model.algebraic_idx] == 1e-4)
    assert np.all(atol[problem.model.differential] == 1e-8)


@pytest.mark.parametrize("value", ["none", 0.0, -1e-3])
def test_bad_algebraic_atol(value):
    with pytest.raises(ValueError, match="algebraic_atol"):
        IDAOptions(algebraic_atol=value)


def test_floor_grows_with_n_and_is_higher_without_the_algebraic_atol(problem):
    big = build_problem(PhysicalParameters(), GridParameters(n=400))
    auto, same = IDAOptions(), IDAOptions(algebraic_atol="same")
    assert tolerance_floor(big, auto) > tolerance_floor(problem, auto)
    assert tolerance_floor(problem, same) > tolerance_floor(problem, auto)
    assert 1e-12 < tolerance_floor(problem, auto) < 1e-9


def test_warning_rule(problem):
    floor = tolerance_floor(problem, IDAOptions())
    assert check_tolerance(problem, IDAOptions()) is None
    assert check_tolerance(problem, IDAOptions(rtol=floor * 1.01, atol=1e-14)) is None
    text = check_tolerance(problem, IDAOptions(rtol=floor / 2, atol=1e-14))
    assert text is not None and "n = 200" in text and f"{floor:.3g}" in text


def test_solve_warns_before_stepping(problem):
    options = IDAOptions(rtol=1e-13, atol=1e-15, max_steps=3)
    with pytest.warns(ToleranceWarning, match="round-off floor") as record:
        try:
            solve_ida(problem, 0.001, options)
        except Exception:  # the tiny step budget: only the warning matters here
            pass
    assert record[0].filename == __file__


def test_no_warning_at_the_default_tolerance():
    small = build_problem(PhysicalParameters(), GridParameters(n=20))
    with warnings.catch_warnings():
        warnings.simplefilter("error", ToleranceWarning)
        solve_ida(small, 0.01, IDAOptions())


def test_floor_at_is_the_tolerance_floor_before_any_problem_is_built():
    problem = build_problem(PhysicalParameters(), GridParameters(n=40))
    for options in (IDAOptions(), IDAOptions(algebraic_atol="same")):
        assert floor_at(40, options.algebraic_atol) == tolerance_floor(problem, options)
    assert floor_at(4000) > floor_at(400) > 0
