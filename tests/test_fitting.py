"""Fitting the wall (issue 15, items 3 and 4): records, coordinates, the least squares, the
covariance, the remarks, the figure and the ``fit`` command.

Small grids and short records (n = 8, t in [0, 1]); the data are made at the fit's own grid
and tolerance here (an inverse crime, on purpose: noiseless data must be recovered to the
solver's accuracy). The fits without inverse crime are validation/fit.py's.
"""

from __future__ import annotations

import json
import math
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest

import artery_dae as ad
from artery_dae.cli import main
from artery_dae.fitting import (
    Coordinates,
    FitResult,
    ModelEvaluation,
    Record,
    as_record,
    default_bounds,
    fit,
    identifiability_remarks,
    matched_start,
    read_record,
)
from artery_dae.fitting.estimate import check_duration, dominant_frequency
from artery_dae.fitting.least_squares import Objective, correlation, covariance, solve_start
from artery_dae.fitting.model import fd_step
from artery_dae.run import build_run

#: The small case of these tests: n = 8, IDA rtol 1e-6, t in [0, 1] every 0.02.
CASE = {"n": 8, "rtol": 1e-6, "atol": 1e-8}
TRUTH = {"c": 30.0, "gamma": 3.0}


def _solution(c=TRUTH["c"], gamma=TRUTH["gamma"], t_end=1.0, dt=0.02, **extra):
    spec = ad.RunSpec(c=c, gamma=gamma, t_end=t_end, dt_out=dt, **{**CASE, **extra})
    return build_run(spec).solve()


@pytest.fixture(scope="module")
def solution():
    return _solution()


#: The tolerances of the noiseless fit to R_mid and p_mid: at rtol 1e-6 the fit's runs
#: (with sensitivities: other steps than the record's run) differ from the record by
#: their own error, which moves the minimum by more than the 1e-5 asserted below.
TIGHT = {"rtol": 1e-8, "atol": 1e-10}


@pytest.fixture(scope="module")
def both_fit_progress():
    """A fit of (c, gamma) to noiseless R_mid and p_mid of the same small case, and what
    it told its progress callback."""
    solution = _solution(**TIGHT)
    data = {"t": solution.t, "R_mid": solution.R_mid, "p_mid": solution.p_mid}
    events = []
    return fit(data, ("c", "gamma"), progress=events.append, **{**CASE, **TIGHT}), events


@pytest.fixture(scope="module")
def both_fit(both_fit_progress):
    return both_fit_progress[0]


# ------------------------------------------------------------------ records
def _write(path, text):
    path.write_text(text)
    return path


def _rows(n=10, dt=0.1, extra=""):
    return "".join(f"{k * dt:g},{1.0 + 1e-3 * k}{extra}\n" for k in range(n))


@pytest.mark.parametrize("text, words", [
    ("x,R_mid\n" + _rows(), "no column 't'"),
    ("t,u\n" + _rows(), "no series column"),
    ("t,R_mid\n0,1\n0.1,1\n0.1,1\n" + _rows(8, 0.1).replace("0,", "0.5,", 1), "not increasing"),
    ("t,R_mid\n0,1\n0.1,nan\n" + "".join(f"{0.2 + 0.1 * k:g},1\n" for k in range(8)),
     "R_mid[1] = nan"),
    ("t,R_mid\n0,1\n0.1,inf\n" + "".join(f"{0.2 + 0.1 * k:g},1\n" for k in range(8)),
     "is not finite"),
    ("t,R_mid\n0,1\n0.1,1\n", "has 2 times"),
    ("t,R_mid\n0,1\n0.1,abc\n" + _rows(), "'abc', not a number"),
    ("t,R_mid\n0,1\n0.1,\n" + _rows(), "missing, not a number"),
    ("t,R_mid\n-0.5,1\n" + "".join(f"{0.1 * k:g},1\n" for k in range(9)), "t[0] = -0.5"),
    ("", "no header"),
])
def test_read_record_refuses_bad_data(tmp_path, text, words):
    with pytest.raises(ValueError, match=None) as info:
        read_record(_write(tmp_path / "bad.csv", text))
    message = str(info.value)
    assert words in message and "\n" not in message and "admissible" in message


def test_a_record_round_trips_through_csv_and_takes_positions(tmp_path, solution):
    record = Record(solution.t, {"R_mid": solution.R_mid, "p(x=0.5)": solution.p[:, 2]})
    again = read_record(record.to_csv(tmp_path / "r.csv"))
    assert again.names == ("R_mid", "p(x=0.5)")
    assert np.array_equal(again.t, record.t)
    assert all(np.array_equal(again.series[k], record.series[k]) for k in record.names)
    with pytest.raises(ValueError, match="series 'q_mid' is not known"):
        Record(solution.t, {"q_mid": solution.R_mid})
    with pytest.raises(ValueError, match="has 3 values"):
        Record(solution.t, {"R_mid": [1.0, 2.0, 3.0]})


def test_as_record_takes_a_mapping_a_dataframe_or_a_path(tmp_path, solution):
    pd = pytest.importorskip("pandas")
    frame = solution.to_dataframe(points=[1.0], fields=["R"])  # index t, column R(x=1)
    record = as_record(frame)
    assert record.names == ("R(x=1)",) and np.array_equal(record.series["R(x=1)"],
                                                          solution.R_mid)
    mapping = as_record({"t": solution.t, "R_mid": solution.R_mid, "other": 1})
    assert mapping.names == ("R_mid",)
    assert as_record(pd.DataFrame({"t": solution.t, "p_mid": solution.p_mid})).names == (
        "p_mid",)
    with pytest.raises(ValueError, match="no 't' in data"):
        as_record({"R_mid": solution.R_mid})
    with pytest.raises(ValueError, match="is not a record"):
        as_record(3.0)


def test_a_record_shorter_than_one_natural_period_is_refused(solution):
    spec = ad.RunSpec(**CASE)  # c = 50: St* = 6.12, period 0.163
    short = Record(solution.t[:8], {"R_mid": solution.R_mid[:8]})  # lasts 0.14
    with pytest.raises(ValueError, match=r"less than one natural period 0\.163"):
        check_duration(short, spec)
    check_duration(Record(solution.t[:10], {"R_mid": solution.R_mid[:10]}), spec)
    with pytest.raises(ValueError, match="starting model"):
        fit(short, **CASE)


# -------------------------------------------------------------- coordinates
def test_coordinates_are_logarithmic_for_c_and_gamma_and_bounded():
    spec = ad.RunSpec(c=50.0, gamma=2.0, dp=-0.5)
    co = Coordinates.of(("c", "gamma", "dp"), spec)
    z = co.start_z()
    assert np.allclose(z[:2], np.log([50.0, 2.0])) and z[2] == -0.5  # scale max(|dp|, 1)
    assert co.values(z + np.array([np.log(2.0), 0.0, 0.25])) == pytest.approx(
        {"c": 100.0, "gamma": 2.0, "dp": -0.25})
    assert np.allclose(co.dtheta_dz(z), [50.0, 2.0, 1.0])
    assert (co.lower[:2], co.upper[:2]) == ((5.0, 1e-2), (1000.0, 1e2))
    assert default_bounds("c", spec.replace(allow_inadmissible_c=True), 50.0)[0] < 5.0
    assert default_bounds("c1", spec, 11.82) == pytest.approx((1.182, 118.2))
    with pytest.raises(ValueError, match="'p_ref' cannot be fitted"):
        Coordinates.of(("p_ref",), spec)
    with pytest.raises(ValueError, match="names a parameter twice"):
        Coordinates.of(("c", "c"), spec)
    with pytest.raises(ValueError, match=r"bounds\['gamma'\] = \(0, 1\)"):
        Coordinates.of(("gamma",), spec, {"gamma": (0.0, 1.0)})
    with pytest.raises(ValueError, match="bounds for 'c', which is not fitted"):
        Coordinates.of(("gamma",), spec, {"c": (5.0, 10.0)})
    with pytest.raises(ValueError, match=r"start c = 2000 is outside the bounds"):
        co.start_z({"c": 2000.0})
    with pytest.raises(ValueError, match="sets 'St', which is not fitted"):
        co.start_z({"St": 1.0})


def test_fd_step_grows_with_the_tolerance_within_its_limits():
    assert fd_step(1e-6) == pytest.approx(1e-2)
    assert fd_step(1e-6) > fd_step(1e-7) > fd_step(1e-9)
    assert fd_step(1e-16) == 1e-4 and fd_step(1.0) == 3e-2


# ----------------------------------------------------------- least squares
def _linear_problem(sigma_true=0.1, m=40, seed=3):
    """y = a + b t + noise: a model whose covariance is known in closed form."""
    rng = np.random.default_rng(seed)
    t = np.linspace(0.0, 2.0, m)
    X = np.column_stack([np.ones(m), t])

    class Linear:
        runs = 0

        def values(self, z):
            return X @ z

        def jacobian_at(self, z):
            return X

    y = X @ np.array([1.0, -0.5]) + rng.normal(0.0, sigma_true, m)
    return Linear(), X, y


def test_covariance_of_a_linear_model_is_the_textbook_one():
    model, X, y = _linear_problem()
    sigma = 0.1
    objective = Objective(model, y, np.full(y.size, sigma))
    out = solve_start(objective, np.zeros(2), np.full(2, -10.0), np.full(2, 10.0))
    beta = np.linalg.lstsq(X, y, rcond=None)[0]
    assert out["success"] and np.allclose(out["z"], beta, atol=1e-8)
    jac = objective.jacobian(np.array(out["z"]))
    known, s2 = covariance(jac, out["cost"], scaled=False)
    assert s2 == 1.0 and np.allclose(known, sigma**2 * np.linalg.inv(X.T @ X))
    rss = float(np.sum((X @ beta - y) ** 2))
    estimated, s2 = covariance(jac, out["cost"], scaled=True)
    assert s2 == pytest.approx(rss / sigma**2 / (y.size - 2))
    assert np.allclose(estimated, rss / (y.size - 2) * np.linalg.inv(X.T @ X))
    corr = correlation(known)
    assert np.allclose(np.diag(corr), 1.0) and -1.0 < corr[0, 1] < 0.0  # a, b anticorrelated


def test_covariance_of_an_unseen_parameter_is_infinite():
    jac = np.column_stack([np.arange(5.0), np.zeros(5)])
    cov, _ = covariance(jac, 1.0, scaled=False)
    assert np.isfinite(cov[0, 0]) and cov[1, 1] == math.inf
    assert np.isnan(correlation(cov)[0, 1])
    with pytest.raises(ValueError, match="2 values for 2 parameters"):
        covariance(np.eye(2), 1.0, scaled=True)


# ------------------------------------------------------------------ the fit
def test_a_noiseless_fit_recovers_c_and_gamma(both_fit):
    res = both_fit
    assert res.success and res.params == ("c", "gamma")
    for p, truth in TRUTH.items():
        assert res.estimates[p] == pytest.approx(truth, rel=1e-5)
        lo, hi = res.ci95[p]
        assert lo < res.estimates[p] < hi and res.std[p] > 0
    assert res.noise_estimated == {"R_mid": True, "p_mid": True}
    assert res.s2 == pytest.approx(1.0, rel=1e-6)  # the sigmas come from the residuals
    assert res.starts[0]["start"]["gamma"] == 2.0  # the case's gamma; c was matched
    assert abs(res.starts[0]["start"]["c"] / TRUTH["c"] - 1.0) < 0.05
    assert set(res.residuals) == {"R_mid", "p_mid"}
    assert np.allclose(res.data["R_mid"] - res.fitted["R_mid"], res.residuals["R_mid"])
    assert res.remarks == []


def test_the_fit_with_given_noise_gives_the_noise_induced_covariance(solution):
    data = {"t": solution.t, "R_mid": solution.R_mid}
    res = fit(data, ("c", "gamma"), noise={"R_mid": 1e-5}, starts=[TRUTH], **CASE)
    assert res.s2 == 1.0 and res.noise == {"R_mid": 1e-5}
    # std scales with the given sigma: ten times the noise, ten times the std
    res10 = fit(data, ("c", "gamma"), noise={"R_mid": 1e-4}, starts=[TRUTH], **CASE)
    assert res10.std["c"] == pytest.approx(10.0 * res.std["c"], rel=1e-3)
    # residuals far below the given noise: remarked on
    assert any("times the given noise" in r for r in res.remarks)


def test_several_starts_run_on_an_executor_and_the_best_wins(solution):
    data = {"t": solution.t, "p_mid": solution.p_mid}
    # the second start at the bound c = 5: its finite differences are one-sided there
    starts = [{"c": 30.5, "gamma": 2.5}, {"c": 5.0, "gamma": 0.5}]
    with ThreadPoolExecutor(2) as pool:
        res = fit(data, ("c", "gamma"), starts=starts, executor=pool, max_nfev=6, **CASE)
    assert len(res.starts) == 2 and [s["start"] for s in res.starts] == starts
    costs = [s["cost"] for s in res.starts]
    assert all(math.isfinite(c) for c in costs)
    assert res.best_start == int(np.argmin(costs))
    assert res.starts[res.best_start]["estimate"]["c"] == pytest.approx(res.estimates["c"],
                                                                        rel=1e-3)
    assert res.estimates["c"] == pytest.approx(TRUTH["c"], rel=1e-4)


def test_the_starts_costs_are_on_the_scale_of_the_fits_cost(solution, both_fit):
    # one series, noise estimated: the least squares ran weighted by the series' range,
    # the result's cost is weighted by the estimated noise; a start's cost is the latter
    data = {"t": solution.t, "R_mid": solution.R_mid + 1e-4 * np.sin(37.0 * solution.t)}
    res = fit(data, ("c", "gamma"), starts=[TRUTH], max_nfev=8, **CASE)
    row = res.starts[0]
    assert row["cost"] == pytest.approx(res.cost, rel=1e-9)
    scale = (np.ptp(data["R_mid"]) / res.noise["R_mid"]) ** 2
    assert row["cost_first_weights"] * scale == pytest.approx(res.cost, rel=1e-9)
    assert scale > 100  # the two scales do differ: the renaming matters
    # two series: the second pass moves the estimate from the best start's, whose cost at
    # the final weights is then no lower than the result's
    best = both_fit.starts[both_fit.best_start]
    assert best["cost"] >= both_fit.cost * (1 - 1e-9)
    assert best["cost"] != best["cost_first_weights"]


def test_fit_reports_progress_per_evaluation_and_per_start(both_fit_progress, solution):
    res, events = both_fit_progress
    first = [e for e in events if e.stage == "start"]
    second = [e for e in events if e.stage == "reweight"]
    assert first and second and events[-1] is second[-1]
    for stage in (first, second):
        steps, end = stage[:-1], stage[-1]
        assert end.done and not any(e.done for e in steps)
        assert [e.evaluation for e in steps] == list(range(1, len(steps) + 1))
        assert all(e.start == 1 and e.starts == 1 for e in stage)
    assert first[-1].weights == "series ranges" and second[-1].weights == "estimated noise"
    assert first[-1].evaluation == res.starts[0]["nfev"]
    assert first[-1].cost == pytest.approx(res.starts[0]["cost_first_weights"])
    assert min(e.cost for e in second[:-1]) == pytest.approx(second[-1].cost)
    # starts on an executor: one line each as it finishes, noise given: its weights
    data = {"t": solution.t, "p_mid": solution.p_mid}
    events = []
    with ThreadPoolExecutor(2) as pool:
        res = fit(data, ("c", "gamma"), starts=[TRUTH, {"c": 31.0, "gamma": 3.1}],
                  executor=pool, max_nfev=3, noise={"p_mid": 1e-4}, progress=events.append,
                  **CASE)
    assert sorted(e.start for e in events) == [1, 2]
    assert all(e.done and e.starts == 2 and e.weights == "given noise" for e in events)
    # The same cost summed two ways (scipy's dot, the start row's np.sum of the rescaled
    # residuals): equal to the last bits, not always bit for bit.
    assert sorted(e.cost for e in events) == pytest.approx(sorted(s["cost"] for s in
                                                                  res.starts), rel=1e-13)


def test_the_fit_commands_progress_lines_are_throttled_by_the_clock():
    import io

    from artery_dae.cli.fit import _FitProgressLines
    from artery_dae.fitting import FitProgress

    now = [0.0]
    out = io.StringIO()
    lines = _FitProgressLines(every_s=5.0, clock=lambda: now[0], file=out)
    for i, t in enumerate([0.0, 1.0, 4.9, 5.0, 6.0, 11.0], start=1):
        now[0] = t
        lines(FitProgress("start", 1, 2, i, 10.0 / i, "series ranges"))
    lines(FitProgress("start", 1, 2, 6, 1.5, "series ranges", done=True))
    lines(FitProgress("reweight", 1, 2, 1, 149.5, "estimated noise"))  # 0 s after 11 s
    lines(FitProgress("reweight", 1, 2, 2, 149.5, "estimated noise", done=True))
    shown = out.getvalue().splitlines()
    assert shown == [
        "fit start 1/2: evaluation 1, cost 10 (weights: series ranges)",
        "fit start 1/2: evaluation 4, cost 2.5 (weights: series ranges)",
        "fit start 1/2: evaluation 6, cost 1.66667 (weights: series ranges)",
        "fit start 1/2 done: 6 evaluations, cost 1.5 (weights: series ranges)",
        "fit second pass from start 1 (reweighted) done: 2 evaluations, cost 149.5 "
        "(weights: estimated noise)"]


def test_matched_start_moves_c_to_the_records_frequency(solution):
    record = Record(solution.t, {"R_mid": solution.R_mid})
    spec = ad.RunSpec(c=80.0, gamma=3.0, **CASE)
    model = ModelEvaluation(spec, record, Coordinates.of(("c", "gamma"), spec))
    start = matched_start(model, record)
    assert abs(start["c"] / TRUTH["c"] - 1.0) < 0.05 and start["gamma"] == 3.0
    f = dominant_frequency(solution.t, solution.R_mid)
    assert f == pytest.approx(ad.dispersion.natural_frequency_estimate(
        ad.PhysicalParameters(c=30.0, gamma=3.0)), rel=0.2)
    with pytest.raises(ValueError, match="constant series"):
        dominant_frequency(solution.t, np.ones_like(solution.t))


def test_the_frequency_window_keeps_noise_from_hiding_a_damped_oscillation():
    rng = np.random.default_rng(0)
    t = np.arange(0.0, 10.0, 0.01)
    y = np.exp(-3.0 * t) * np.cos(2 * np.pi * 15.0 * t)  # gone by t ~ 2, like c=300, gamma=5
    y = y + rng.normal(0.0, 0.01 * np.ptp(y), t.size)
    assert dominant_frequency(t, y, alpha=1.1, band=(1.0, 50.0)) == pytest.approx(15.0,
                                                                                 rel=0.01)
    with pytest.raises(ValueError, match="resolves no frequency"):
        dominant_frequency(t, y, band=(60.0, 70.0))  # above Nyquist (50)


def test_a_trial_run_over_the_step_budget_is_a_rejected_point(solution):
    record = Record(solution.t, {"R_mid": solution.R_mid})
    spec = ad.RunSpec(**TRUTH, **CASE)
    model = ModelEvaluation(spec, record, Coordinates.of(("c", "gamma"), spec))
    z = model.coordinates.start_z()
    assert np.all(np.isfinite(model.values(z))) and model.budget >= 30 * 1000
    model.budget = 10
    values = model.values(z + 0.1)
    assert values.shape == (record.size,) and np.all(np.isnan(values))
    assert model.failed_runs == 1 and model.runs == 2


def test_fit_refuses_bad_arguments(solution):
    data = {"t": solution.t, "R_mid": solution.R_mid}
    with pytest.raises(ValueError, match="noise for 'p_mid', which the record does not hold"):
        fit(data, noise={"p_mid": 0.1}, **CASE)
    with pytest.raises(ValueError, match=r"noise\['R_mid'\] = -1"):
        fit(data, noise={"R_mid": -1.0}, **CASE)
    with pytest.raises(ValueError, match="jacobian = 'exact' is not known"):
        fit(data, jacobian="exact", **CASE)
    with pytest.raises(ValueError, match="starts = \\[\\] is empty"):
        fit(data, starts=[], **CASE)
    with pytest.raises(ValueError, match="not a RunSpec"):
        fit(data, spec={"c": 5})


def test_a_fit_result_saves_and_loads(both_fit, tmp_path):
    again = FitResult.load(both_fit.save(tmp_path / "fit.json"))
    assert again.estimates == both_fit.estimates and again.ci95 == both_fit.ci95
    assert np.array_equal(again.covariance, both_fit.covariance)
    assert np.array_equal(again.residuals["p_mid"], both_fit.residuals["p_mid"])
    doc = both_fit.to_dict(series=False)
    assert set(doc["estimates"]["c"]) == {"value", "ci95", "std"} and "series" not in doc
    assert doc["correlation"]["c"]["c"] == pytest.approx(1.0)
    json.dumps(doc)  # JSON-able
    (tmp_path / "bad.json").write_text("{}")
    with pytest.raises(ValueError, match="is not a saved fit result"):
        FitResult.load(tmp_path / "bad.json")


def test_the_figure_shows_data_model_and_residuals_per_series(both_fit, tmp_path):
    from artery_dae.fitting.charts import plot_fit

    fig = plot_fit(both_fit, tmp_path / "fit.png")
    assert len(fig.axes) == 4 and (tmp_path / "fit.png").stat().st_size > 1000
    lines = fig.axes[0].get_lines()
    assert np.array_equal(lines[1].get_ydata(), both_fit.fitted["R_mid"])
    assert np.array_equal(fig.axes[3].get_lines()[0].get_ydata(), both_fit.residuals["p_mid"])


# --------------------------------------------------------- identifiability
def _remarks(corr=0.0, std=(0.01, 0.01), t_end=10.0, c=50.0, gamma=2.0, **kwargs):
    t = np.linspace(0.0, t_end, 50)
    record = Record(t, {"R_mid": np.sin(t)})
    spec = ad.RunSpec(c=c, gamma=gamma)
    return identifiability_remarks(("c", "gamma"), {"c": c, "gamma": gamma},
                                   {"c": std[0] * c, "gamma": std[1] * gamma},
                                   np.array([[1.0, corr], [corr, 1.0]]), record, spec,
                                   **kwargs)


def test_the_identifiability_remarks_trigger_each_on_its_own():
    assert _remarks() == []
    (r,) = _remarks(corr=-0.97)
    assert "c and gamma are strongly correlated (correlation -0.970)" in r
    (r,) = _remarks(std=(0.01, 0.3))
    assert r.startswith("gamma is poorly determined: relative standard deviation 30 %")
    assert any("not identifiable" in r for r in _remarks(std=(0.01, math.inf)))
    short = _remarks(t_end=0.3)  # 1.8 periods of St* = 6.12
    assert any("holds 1.8 natural periods" in r for r in short)
    slow = _remarks(t_end=1.0, gamma=0.05)  # decay ~0.03 over the record
    assert any("decays by only" in r and "gamma" in r for r in slow)
    (r,) = _remarks(at_bound=("c",))
    assert "c = 50 is at its bound" in r
    (r,) = _remarks(chi2=9.0, noise_given=True)
    assert "the residuals are 3 times the given noise" in r
    assert _remarks(chi2=9.0) == []  # estimated noise: chi-square is 1 by construction


def test_gamma_from_a_short_record_with_little_decay_is_remarked_on():
    sol = _solution(c=30.0, gamma=0.1, t_end=0.8)
    res = fit({"t": sol.t, "R_mid": sol.R_mid}, ("c", "gamma"), starts=[{"c": 30.0,
                                                                         "gamma": 0.1}],
              noise={"R_mid": 0.01 * np.ptp(sol.R_mid)}, **CASE)
    assert any("decays by only" in r for r in res.remarks)
    assert res.std["gamma"] / res.estimates["gamma"] > 10 * res.std["c"] / res.estimates["c"]


# ------------------------------------------------------------- sensitivities
def test_the_sensitivity_jacobian_agrees_with_finite_differences(solution):
    record = Record(solution.t, {"R_mid": solution.R_mid})
    spec = ad.RunSpec(**TRUTH, **CASE)
    co = Coordinates.of(("c", "gamma"), spec)
    z = co.start_z()
    # The reference: central differences of whole runs far tighter than the fit's.
    tight = ad.RunSpec(**TRUTH, n=CASE["n"], rtol=1e-10, atol=1e-12)
    ref = ModelEvaluation(tight, record, co, "fd").jacobian_at(z)
    sens = ModelEvaluation(spec, record, co, "sensitivities").jacobian_at(z)
    fd = ModelEvaluation(spec, record, co, "fd").jacobian_at(z)
    for j in range(2):
        scale = np.max(np.abs(ref[:, j]))
        # Measured 3e-6 (c) and 3e-5 (gamma), against 4e-4 and 4e-3 for the fit's own
        # finite differences at the same rtol.
        assert np.max(np.abs(sens[:, j] - ref[:, j])) < 1e-3 * scale
        assert np.max(np.abs(sens[:, j] - ref[:, j])) < np.max(np.abs(fd[:, j] - ref[:, j]))
    data = {"t": solution.t, "R_mid": solution.R_mid}
    res = fit(data, ("c", "gamma"), jacobian="sensitivities", **CASE)
    assert res.estimates["c"] == pytest.approx(TRUTH["c"], rel=1e-5)
    assert res.jacobian == "sensitivities"


# ------------------------------------------------------------------ command
def _csv(tmp_path, sol, names=("R_mid", "p_mid")):
    return Record(sol.t, {k: getattr(sol, k) for k in names}).to_csv(tmp_path / "data.csv")


def test_fit_command_json_and_files(tmp_path, capsys, solution):
    path = _csv(tmp_path, solution, ("R_mid",))
    out = tmp_path / "out"
    code = main(["fit", str(path), "--params", "c", "gamma", "--n", "8", "--rtol", "1e-6",
                 "--atol", "1e-8", "--json", "--out", str(out)])
    assert code == 0
    doc = json.loads(capsys.readouterr().out)
    assert {"estimates", "correlation", "cost", "nfev", "success", "wall_s"} <= set(doc)
    assert set(doc["estimates"]["gamma"]) == {"value", "ci95", "std"}
    assert doc["estimates"]["c"]["value"] == pytest.approx(TRUTH["c"], rel=1e-5)
    low, high = doc["estimates"]["c"]["ci95"]
    assert low < doc["estimates"]["c"]["value"] < high
    assert doc["spec"]["n"] == 8 and doc["success"] is True
    assert doc["spec"]["t_end"] == solution.t[-1]  # the run ends with the record
    assert (out / "fit.png").stat().st_size > 1000
    assert FitResult.load(out / "fit.json").estimates["c"] == doc["estimates"]["c"]["value"]


def test_fit_command_uses_the_fit_defaults_of_grid_and_tolerance():
    from artery_dae.cli.parse import parse
    from artery_dae.fitting import FIT_DEFAULTS

    args = parse(["fit", "data.csv"])
    assert (args.n, args.rtol, args.atol) == (FIT_DEFAULTS["n"], FIT_DEFAULTS["rtol"],
                                              FIT_DEFAULTS["atol"])
    assert parse(["fit", "d.csv", "--n", "40"]).n == 40


@pytest.mark.parametrize("text, words", [
    ("x,R_mid\n" + _rows(), "no column 't'"),
    ("t,R_mid\n0,1\n0.1,1\n0.1,1\n" + _rows(8).replace("0,", "0.5,", 1), "not increasing"),
    ("t,R_mid\n0,1\n0.1,nan\n" + "".join(f"{0.2 + 0.1 * k:g},1\n" for k in range(8)),
     "is not finite"),
    ("t,R_mid\n" + _rows(10, 0.01), "less than one natural period"),
])
def test_fit_command_bad_data_is_one_line_and_exit_2(tmp_path, capsys, text, words):
    path = _write(tmp_path / "bad.csv", text)
    code = main(["fit", str(path), "--out", str(tmp_path / "out")])
    err = capsys.readouterr().err
    assert code == 2 and words in err
    assert err.startswith("artery-dae: error: ") and err.count("\n") == 1


def test_fit_command_refuses_bad_starts_and_missing_files(tmp_path, capsys):
    code = main(["fit", str(tmp_path / "none.csv"), "--out", str(tmp_path / "o")])
    assert code == 2 and "cannot be read" in capsys.readouterr().err
    path = _write(tmp_path / "d.csv", "t,R_mid\n" + _rows())
    code = main(["fit", str(path), "--starts", "c:20", "--out", str(tmp_path / "o")])
    assert code == 2 and "--starts 'c:20' is not a start" in capsys.readouterr().err


def test_a_fit_recovers_the_windkessel_r2_and_compliance_from_a_pressure_record():
    # The end conditions' declared sensitivity fields are fit parameters (log coordinates:
    # declared > 0), their Jacobian the forward sensitivities of one run.
    case = ad.RunSpec(inflow="flow", q_in=0.5, outflow="windkessel", r1=0.5, r2=4.0,
                      compliance=0.2, p_out=10.0, n=20, t_end=1.0, dt_out=0.02, rtol=1e-6,
                      atol=1e-8)
    sol = build_run(case).solve()
    coords = Coordinates.of(("r2", "compliance"), case)
    assert np.allclose(coords.to_z([4.0, 0.2]), np.log([4.0, 0.2]))
    result = fit({"t": sol.t, "p_mid": sol.p_mid}, ("r2", "compliance"),
                 case.replace(r2=3.0, compliance=0.3))
    assert result.estimates["r2"] == pytest.approx(4.0, rel=1e-3)
    assert result.estimates["compliance"] == pytest.approx(0.2, rel=1e-3)
