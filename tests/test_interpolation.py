"""Solution.at: the fields between output times, cubic Hermite on the stored rates.

The accuracy is measured on the default case (c = 50, gamma = 2, n = 200, IDA at rtol
1e-6) over t in [0, 2], outputs every 0.05 interpolated onto outputs every 0.001 of the
same run. IDA's steps do not depend on the output times (the step counts are asserted
equal), so the fine outputs are the solver's own interpolant and the difference is that
of the interpolation. The relaxation oscillates at St* = 6.14 (omega = 38.6), so with
h = 0.05, h omega = 1.93: a cubic Hermite's error is about h^4 max|y''''| / 384 =
(h omega)^4 / 384 = 3.6 % of the amplitude, linear interpolation's h^2 max|y''| / 8 =
47 %, 13 times more. Measured on t >= 0.5, after the initial layer has spread: Hermite
u 6.9e-4, R 1.4e-5, p 1.6e-2; linear u 6.2e-3, R 1.2e-4, p 0.14, 8 to 9 times more (the
higher modes weigh more in the Hermite error). From dt_out 0.05 to 0.02 the Hermite
error falls 25-fold (fourth order: 39), the linear one 5.4-fold (second order: 6.25).
"""

from __future__ import annotations

import dataclasses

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

FIELDS = ("u", "R", "S", "p")
DEFAULT = dict(physics=PhysicalParameters(c=50.0, gamma=2.0), grid=GridParameters(n=200),
               scenario=Scenario("relaxation", dp=1.0), t_end=2.0,
               options=IDAOptions(rtol=1e-6, atol=1e-8))
COARSE, MEDIUM, FINE = 0.05, 0.02, 0.001
#: Max errors of the Hermite interpolant from dt_out = 0.05 on t >= 0.5: twice the measured.
HERMITE_BOUNDS = {"u": 1.5e-3, "R": 3e-5, "S": 2.5e-6, "p": 3.5e-2}


@pytest.fixture(scope="module")
def runs():
    return {dt: simulate(**DEFAULT, dt_out=dt) for dt in (COARSE, MEDIUM, FINE)}


def _errors(coarse, fine, kind, t_min=0.5):
    got = coarse.at(fine.t, kind=kind)
    late = fine.t >= t_min
    return {k: float(np.max(np.abs(got[k][late] - getattr(fine, k)[late]))) for k in FIELDS}


def test_hermite_is_fourth_order_and_beats_linear_interpolation(runs):
    coarse, medium, fine = runs[COARSE], runs[MEDIUM], runs[FINE]
    assert coarse.stats["steps"] == medium.stats["steps"] == fine.stats["steps"]
    hermite, linear = _errors(coarse, fine, "hermite"), _errors(coarse, fine, "linear")
    for k in FIELDS:
        assert hermite[k] < HERMITE_BOUNDS[k], (k, hermite[k])
        assert hermite[k] < linear[k] / 2.5, (k, hermite[k], linear[k])
    for k in ("u", "R", "p"):
        assert hermite[k] < linear[k] / 5.0, (k, hermite[k], linear[k])
    finer_h, finer_l = _errors(medium, fine, "hermite"), _errors(medium, fine, "linear")
    for k in ("u", "R", "p"):
        assert hermite[k] / finer_h[k] > 15.0, k  # (0.05 / 0.02)^4 = 39; measured 25
        assert linear[k] / finer_l[k] < 8.0, k  # (0.05 / 0.02)^2 = 6.25; measured 5.4


def test_hermite_is_no_worse_than_linear_in_any_output_interval(runs):
    """Including the first, which holds the initial layer (artery_dae.interpolation): there
    the quadratic on y(t0), y(t1), y'(t1) is used, 4 to 15 % better than linear (measured)."""
    coarse, fine = runs[COARSE], runs[FINE]
    hermite, linear = coarse.at(fine.t), coarse.at(fine.t, kind="linear")
    interval = np.minimum((fine.t / COARSE + 1e-9).astype(int), coarse.t.size - 2)
    for k in FIELDS:
        eh = np.abs(hermite[k] - getattr(fine, k)).max(axis=1)
        el = np.abs(linear[k] - getattr(fine, k)).max(axis=1)
        for j in range(coarse.t.size - 1):
            inside = interval == j
            assert eh[inside].max() <= el[inside].max(), (k, j)


def test_the_output_times_are_reproduced_exactly(runs):
    coarse = runs[COARSE]
    for kind in ("hermite", "linear"):
        got = coarse.at(coarse.t, kind=kind)
        for k in (*FIELDS, "u_midpoints"):
            np.testing.assert_array_equal(got[k], getattr(coarse, k))
    np.testing.assert_array_equal(got["t"], coarse.t)


def test_shapes_follow_the_times():
    sol = simulate(PhysicalParameters(), GridParameters(n=8), t_end=0.2, dt_out=0.05)
    one = sol.at(0.07)
    assert one["R"].shape == (9,) and one["u_midpoints"].shape == (8,) and one["t"].shape == ()
    many = sol.at([0.2, 0.01, 0.07])  # any order
    assert many["p"].shape == (3, 9) and many["u_midpoints"].shape == (3, 8)
    np.testing.assert_array_equal(many["R"][2], one["R"])
    np.testing.assert_array_equal(many["R"][0], sol.R[-1])
    grid = sol.at(np.full((2, 2), 0.07))
    assert grid["S"].shape == (2, 2, 9)
    paper = simulate(PhysicalParameters(), GridParameters(n=8, layout="paper"), t_end=0.1)
    assert "u_midpoints" not in paper.at(0.05) and paper.at(0.05)["u"].shape == (9,)


def test_the_trapezoids_own_interpolant_is_reproduced():
    """Outputs at the trapezoid's steps, interpolated by at(), give what the rule itself
    gives between its steps (its cubic Hermite on the same y and y'), for the
    differential unknowns, after the first interval (the initial layer's quadratic)."""
    kw = dict(t_end=0.2, method="trapezoid", options=TrapezoidOptions(dt=0.01))
    at_steps = simulate(PhysicalParameters(), GridParameters(n=16), dt_out=0.01, **kw)
    between = simulate(PhysicalParameters(), GridParameters(n=16), dt_out=0.002, **kw)
    later = between.t >= 0.01
    got = at_steps.at(between.t[later])
    for k in ("R", "u_midpoints", "S"):
        np.testing.assert_allclose(got[k], getattr(between, k)[later], rtol=0, atol=1e-13)
    # ... which linear interpolation is not: the check discriminates.
    linear = at_steps.at(between.t[later], "linear")["u_midpoints"]
    assert np.max(np.abs(linear - between.u_midpoints[later])) > 1e-3


def test_bad_times_and_kinds_are_refused():
    sol = simulate(PhysicalParameters(), GridParameters(n=8), t_end=0.2, dt_out=0.05)
    admissible = r"admissible: finite times within \[t0, t_end\] = \[0, 0.2\]"
    with pytest.raises(ValueError, match=r"^t = 0.25 is out of range; " + admissible):
        sol.at(0.25)
    with pytest.raises(ValueError, match=r"^t\[1\] = -0.1 is out of range; " + admissible):
        sol.at([0.1, -0.1])
    with pytest.raises(ValueError, match=r"^t\[0, 1\] = nan is out of range"):
        sol.at([[0.1, np.nan]])
    with pytest.raises(ValueError, match="is not a number or an array of numbers"):
        sol.at("soon")
    with pytest.raises(ValueError, match="^kind = 'cubic' is not known; admissible: "
                       "hermite, linear$"):
        sol.at(0.1, kind="cubic")
    old = dataclasses.replace(sol, rates=None)
    with pytest.raises(ValueError, match="needs the fields' rates.*admissible: kind = 'linear'"):
        old.at(0.1)
    np.testing.assert_array_equal(old.at(0.1, kind="linear")["R"], sol.at(0.1, "linear")["R"])


def test_a_single_output_time():
    sol = simulate(PhysicalParameters(), GridParameters(n=8), t_eval=[0.0], t_end=0.1)
    np.testing.assert_array_equal(sol.at(0.0)["R"], sol.R[0])
    with pytest.raises(ValueError, match=r"\[t0, t_end\] = \[0, 0\]"):
        sol.at(0.05)
