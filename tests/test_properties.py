"""Property-based tests over the parameter space, within and just outside the ranges.

Within the ranges every call returns a Solution whose fields are all finite
(or raises SolverFailure with a finite partial solution); with one parameter
just outside its range it raises a ValueError naming that parameter; with
any mix, it does one of these. Short runs (t_end 0.01 or 0.02) on small
grids, so each example takes milliseconds. A longer search:
``PROPERTY_EXAMPLES=2000 python -m pytest tests/test_properties.py``.
"""

from __future__ import annotations

import math
import os

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from artery_dae import (
    GridParameters,
    IDAOptions,
    PhysicalParameters,
    Scenario,
    Solution,
    SolverFailure,
    TrapezoidOptions,
    simulate,
)
from artery_dae.sweep import Case, run_case

NAN, INF = math.nan, math.inf
#: Examples per property (the whole file runs in a few seconds at the default 80).
EXAMPLES = int(os.environ.get("PROPERTY_EXAMPLES", "80"))


def _log_uniform(low: float, high: float):
    return st.floats(math.log10(low), math.log10(high)).map(lambda e: 10.0**e)


#: name -> (values within the range, its ends included; values just outside or not finite).
PARAMETERS = {
    "c": (st.floats(5.0, 1000.0), [4.999, 0.0, -1.0, 1e-3, 2.0, NAN, INF]),
    "gamma": (st.just(0.0) | st.floats(1e-12, 20.0) | _log_uniform(1e-12, 1e-3),
              [-1e-9, -1.0, 1e-13, 5e-324, NAN, INF]),
    "n": (st.integers(2, 10).map(lambda half: 2 * half), [0, 2, 3, 7, 21, -4, 7.5]),
    "rtol": (_log_uniform(1e-10, 1e-2) | st.just(1e-2), [1e-15, 0.0101, 0.0, -1e-6, NAN]),
    "dt": (_log_uniform(2e-4, 0.01) | st.just(0.01), [0.0, -1e-3, 0.0101, 0.5, NAN]),
    "St": (st.floats(0.1, 10.0), [0.0, -1.0, INF, NAN]),
    "eps": (st.floats(0.01, 9.99), [0.0, 10.0, 10.001, -0.5, NAN]),
    "t_end": (st.sampled_from([0.01, 0.02]), [0.0, -0.01, NAN, INF]),
    "dt_out": (st.sampled_from([None, 0.001, 0.005]), [0.0, -0.001, 0.05, NAN]),
}
INSIDE = {name: inside for name, (inside, _) in PARAMETERS.items()}
ANY = {name: inside | st.sampled_from(outside) for name, (inside, outside) in PARAMETERS.items()}


def run(c, gamma, n, rtol, dt, St, eps, t_end, dt_out, method, kind, allow=False) -> Solution:
    """Validate the parameters through the public classes and simulate."""
    physics = PhysicalParameters(c=c, gamma=gamma, allow_inadmissible_c=allow)
    grid = GridParameters(n=n)
    scenario = Scenario(kind=kind, St=St, eps=eps)
    options = IDAOptions(rtol=rtol) if method == "ida" else TrapezoidOptions(dt=dt)
    return simulate(physics, grid, scenario, t_end=t_end, method=method, options=options,
                    dt_out=dt_out)


def assert_finite(sol: Solution) -> None:
    assert np.all(np.isfinite(sol.t)) and np.all(np.isfinite(sol.x))
    for name in ("u", "R", "S", "p"):
        assert np.all(np.isfinite(sol[name])), name


def assert_failure_is_documented(exc: SolverFailure, t_end: float) -> None:
    assert exc.reason and exc.t_reached < t_end and not exc.partial.success
    assert_finite(exc.partial)


METHODS = st.sampled_from(["ida", "trapezoid"])
KINDS = st.sampled_from(["relaxation", "forced"])


# Coarse trapezoid steps are part of the parameter space here: their warning is expected.
@pytest.mark.filterwarnings("ignore::artery_dae.solvers.trapezoid.StepWarning")
@settings(max_examples=EXAMPLES, deadline=None)
@given(method=METHODS, kind=KINDS, **INSIDE)
def test_within_the_ranges_every_run_is_finite(method, kind, **values):
    try:
        sol = run(method=method, kind=kind, **values)
    except SolverFailure as exc:  # allowed, but not seen on these short runs so far
        assert_failure_is_documented(exc, values["t_end"])
        return
    assert sol.success and sol.t[-1] == values["t_end"]
    assert sol.R.shape == (sol.t.size, values["n"] + 1)
    assert_finite(sol)


@st.composite
def one_outside(draw):
    """All parameters within their ranges but one, which is just outside (or not finite)."""
    values = {name: draw(inside) for name, inside in INSIDE.items()}
    name = draw(st.sampled_from(sorted(PARAMETERS)))
    values[name] = draw(st.sampled_from(PARAMETERS[name][1]))
    # Make the bad value matter: rtol is IDA's, dt the trapezoid's, eps >= p_ref only
    # counts when forced; dt = 0.0101 and dt_out = 0.05 are too large for t_end = 0.01.
    method = {"rtol": "ida", "dt": "trapezoid"}.get(name, draw(METHODS))
    kind = "forced" if name == "eps" else draw(KINDS)
    if name in ("dt", "dt_out"):
        values["t_end"] = 0.01
    return name, values, method, kind


@settings(max_examples=EXAMPLES, deadline=None)
@given(case=one_outside())
def test_one_parameter_outside_is_a_value_error_naming_it(case):
    name, values, method, kind = case
    try:
        run(method=method, kind=kind, **values)
    except ValueError as exc:
        message = str(exc)
        assert message.startswith(f"{name} = ") and "admissible" in message, (name, message)
        assert "\n" not in message
        return
    raise AssertionError(f"{name} = {values[name]!r} was accepted")


# Coarse trapezoid steps are part of the parameter space here: their warning is expected.
@pytest.mark.filterwarnings("ignore::artery_dae.solvers.trapezoid.StepWarning")
@settings(max_examples=EXAMPLES, deadline=None)
@given(method=METHODS, kind=KINDS, allow=st.booleans(), **ANY)
def test_any_mix_returns_finite_or_raises_the_documented_exceptions(method, kind, allow,
                                                                    **values):
    try:
        sol = run(method=method, kind=kind, allow=allow, **values)
    except ValueError as exc:
        assert " = " in str(exc) and "admissible" in str(exc), str(exc)
        return
    except SolverFailure as exc:
        assert_failure_is_documented(exc, values["t_end"])
        return
    assert sol.success
    assert_finite(sol)


@settings(max_examples=EXAMPLES // 2, deadline=None)
@given(method=st.sampled_from(["ida", "trapezoid", "rk4"]),
       kind=st.sampled_from(["relaxation", "forced", "pulse"]), **ANY)
def test_run_case_never_raises(method, kind, c, gamma, n, rtol, dt, St, eps, t_end, dt_out):
    case = Case(c=c, gamma=gamma, n=n, method=method, rtol=rtol, dt=dt, scenario=kind, St=St,
                eps=eps, t_end=t_end, dt_out=dt_out)
    record = run_case(case)
    assert record["status"] in ("ok", "failed")
    if record["status"] == "ok":
        result = record["result"]
        assert result["success"]
        assert all(math.isfinite(result[k]) for k in ("R_mid_final", "Q_left_final",
                                                      "max_lambda1", "max_lambda2"))
    else:
        assert record["error_type"] in ("ValueError", "SolverFailure"), record
        assert "traceback" not in record
