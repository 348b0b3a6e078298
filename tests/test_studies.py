"""The studies (artery_dae.studies): orders, Richardson, convergence, work-precision."""

import json
import sys
from concurrent.futures import Executor, Future

import numpy as np
import pytest

from artery_dae import RunSpec
from artery_dae.run import build_run
from artery_dae.studies import (
    Method,
    convergence,
    observed_orders,
    plot_work_precision,
    read_points,
    reference_spec,
    richardson,
    work_precision,
)
from artery_dae.studies.work_precision import Deadline, WallLimit, errors

#: A tiny case whose grid sequence 20, 40, 80 is already asymptotic (orders within 0.2 of 2).
TINY = RunSpec(c=20.0, gamma=3.0, n=20, t_end=0.5, dt_out=0.01)


# ------------------------------------------------------------ orders, Richardson
def _differences(q):
    return np.abs(np.diff(q))


def test_observed_orders_of_a_doubling_sequence_are_its_order():
    h = 2.0 / np.array([10, 20, 40, 80])
    q = 1.5 + 0.7 * h ** 2
    np.testing.assert_allclose(observed_orders(_differences(q), h), [2.0, 2.0], rtol=1e-12)
    q3 = 1.5 - 0.2 * h ** 3
    np.testing.assert_allclose(observed_orders(_differences(q3), h), [3.0, 3.0], rtol=1e-9)


def test_observed_orders_of_a_non_doubling_sequence_are_solved_for():
    h = np.array([0.1, 0.07, 0.03, 0.02])
    q = -2.0 + 4.0 * h ** 1.5
    np.testing.assert_allclose(observed_orders(_differences(q), h), [1.5, 1.5], rtol=1e-8)


def test_observed_orders_are_nan_for_a_zero_difference_and_refuse_a_coarsening():
    h = np.array([0.4, 0.2, 0.1])
    assert np.isnan(observed_orders([0.0, 0.1], h)).all()
    with pytest.raises(ValueError, match="h = .*admissible: positive, strictly decreasing"):
        observed_orders([1.0, 0.5], [0.1, 0.2, 0.05])


def test_richardson_is_exact_for_a_pure_power_error():
    h = 0.1
    exact, q_h, q_h2 = 3.0, 3.0 + 5 * h ** 2, 3.0 + 5 * (h / 2) ** 2
    assert richardson(q_h, q_h2, 2.0, 2.0) == pytest.approx(exact, abs=1e-14)
    arrays = richardson(np.array([q_h, 1 + h ** 4]), np.array([q_h2, 1 + (h / 3) ** 4]),
                        np.array([2.0, 3.0])[1], 4.0)
    assert arrays[1] == pytest.approx(1.0, abs=1e-14)
    with pytest.raises(ValueError, match="ratio = 1.0 is out of range"):
        richardson(1.0, 1.0, 1.0, 2.0)
    with pytest.raises(ValueError, match="order = 0 is out of range"):
        richardson(1.0, 1.0, 2.0, 0)


# ------------------------------------------------------------ convergence
class _InlineExecutor(Executor):
    """Runs each submitted call at once, and counts them."""

    def __init__(self):
        self.calls = []

    def submit(self, fn, /, *args, **kwargs):
        self.calls.append(fn.__name__)
        future = Future()
        future.set_result(fn(*args, **kwargs))
        return future


def test_convergence_in_space_on_a_tiny_case_has_orders_near_2():
    executor = _InlineExecutor()
    result = convergence(TINY, ["R_mid", "p_mid", "R_final"], grids=[20, 40, 80],
                         executor=executor)
    assert executor.calls == ["measure_run"] * 3
    assert result.refine == "grid" and result.h == [0.1, 0.05, 0.025]
    assert result.method.startswith("ida, rtol = 1e-09")
    for q in result.quantities.values():
        assert len(q.differences) == 2 and q.differences[1] < q.differences[0]
        assert abs(q.orders[0] - 2.0) < 0.25, (q.name, q.orders)
        # Richardson with order 2: the finest level's error estimate is d / 3.
        assert q.error_estimate == pytest.approx(q.differences[1] / 3.0, rel=1e-9)
    assert result.quantities["R_final"].extrapolated.shape == (41,)  # the n = 40 nodes
    rows = result.rows()
    assert len(rows) == 9 and rows[2]["order"] == pytest.approx(
        result.quantities["R_mid"].orders[0])
    # the record says what the runs used: their n and tolerances, not the base spec's
    doc = json.loads(json.dumps(result.to_dict()))
    assert doc["spec"]["n"] == [20, 40, 80] and TINY.rtol == 1e-6
    assert doc["spec"]["rtol"] == 1e-9 and doc["spec"]["atol"] == 1e-11
    assert doc["spec"]["c"] == 20.0 and result.spec == TINY
    assert result.label().startswith("c=20,gamma=3,n=20..80,relaxation,")
    assert "rtol=1e-09" in result.label() and "n=20," not in result.label()


def test_the_convergence_figure_is_titled_with_the_refined_range(tmp_path):
    from artery_dae.studies import plot_convergence

    result = convergence(TINY.replace(t_end=0.1), "R_mid", rtols=[1e-3, 1e-4, 1e-5])
    assert result.to_dict()["spec"]["rtol"] == [1e-3, 1e-4, 1e-5]
    assert result.to_dict()["spec"]["atol"] == [1e-5, 1e-6, 1e-7]
    assert result.to_dict()["spec"]["n"] == 20
    fig = plot_convergence(result, tmp_path / "c.png")
    title = fig.axes[0].get_title()
    assert "rtol=0.001..1e-05" in title and "atol=1e-05..1e-07" in title, title


def test_convergence_in_time_of_the_trapezoid_is_second_order():
    result = convergence(TINY.replace(t_end=0.2), "R_mid", dts=[0.01, 0.005, 0.0025])
    assert result.method == "trapezoid"
    assert abs(result.quantities["R_mid"].orders[0] - 2.0) < 0.3


@pytest.mark.parametrize("kwargs, match", [
    ({"grids": [20, 40], "dts": [0.01, 0.005]}, "exactly one of grids, rtols, dts"),
    ({}, "exactly one of grids, rtols, dts"),
    ({"grids": [40, 20]}, r"grids = \[40, 20\] is not refining"),
    ({"grids": [20]}, "fewer than 2 levels"),
    ({"rtols": [1e-4, 1e-3]}, "rtols = .* is not refining"),
    ({"grids": [20, 41]}, "n = 41"),
])
def test_convergence_refuses_bad_refinements(kwargs, match):
    with pytest.raises(ValueError, match=match):
        convergence(TINY, "R_mid", **kwargs)


def test_convergence_refuses_an_unknown_quantity():
    with pytest.raises(ValueError, match="quantity = 'R_max' is not known; admissible: R_mid"):
        convergence(TINY, ["R_max"], grids=[20, 40])


# ------------------------------------------------------------ work-precision
class _Clock:
    """A wall clock that stands still until armed, then advances 1 s per reading."""

    def __init__(self):
        self.now, self.armed = 0.0, False

    def __call__(self):
        if self.armed:
            self.now += 1.0
        return self.now


def test_work_precision_writes_each_point_as_it_is_measured(tmp_path):
    clock = _Clock()
    out = tmp_path / "points.csv"
    on_disk = []

    def progress(point):
        on_disk.append(len(read_points(out)))
        clock.armed = True  # the second and third runs hit the limit

    methods = [Method("trapezoid", 0.01), Method("trapezoid", 0.005), Method("ida", 1e-4)]
    result = work_precision(TINY.replace(t_end=0.2), methods, out=out, max_wall_s=5.0,
                            clock=clock, progress=progress)
    assert on_disk == [1, 2, 3]
    points = read_points(out)
    assert [p["status"] for p in points] == ["ok", "wall limit", "wall limit"]
    assert [p["status"] for p in result.points] == ["ok", "wall limit", "wall limit"]
    assert 0 < points[0]["final_error"] < 1e-3 and points[0]["mid_error"] > 0
    assert "max_wall_s = 5 s" in points[1]["reason"]


def test_a_killed_study_keeps_its_first_points(tmp_path):
    out = tmp_path / "points.jsonl"

    def killed_after_the_first(point):
        raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        work_precision(TINY.replace(t_end=0.2),
                       [Method("ida", 1e-4), Method("trapezoid", 0.01)], out=out,
                       progress=killed_after_the_first)
    points = read_points(out)
    assert len(points) == 1 and points[0]["family"] == "IDA order 5"
    assert points[0]["status"] == "ok"


def test_the_wall_limit_stops_solve_ivp(tmp_path):
    clock = _Clock()
    clock.armed = True
    result = work_precision(TINY.replace(t_end=0.2), [Method("BDF", 1e-4)], max_wall_s=3.0,
                            clock=clock)
    (point,) = result.points
    assert point["status"] == "wall limit" and "max_wall_s = 3 s" in point["reason"]
    assert clock.now < 10  # stopped at the deadline: few readings after it


def test_a_deadline_raises_only_after_its_limit():
    times = iter([0.0, 1.0, 2.5, 3.5])
    f = Deadline(lambda x: 2 * x, 3.0, clock=lambda: next(times))
    assert f(1) == 2 and f(2) == 4
    with pytest.raises(WallLimit, match="max_wall_s = 3 s"):
        f(3)


def test_work_precision_refuses_bad_input():
    with pytest.raises(ValueError, match="kind = 'rk4' is not known"):
        Method("rk4", 1e-3)
    with pytest.raises(ValueError, match="max_wall_s = 0 is out of range"):
        work_precision(TINY, [Method("ida", 1e-3)], max_wall_s=0)
    with pytest.raises(ValueError, match="max_order = 6 is out of range"):
        Method("ida", 1e-3, 6)


def test_the_work_precision_chart_has_one_line_per_family():
    points = [{"family": f, "status": s, "cpu_s": c, "final_error": e, "mid_error": e}
              for f, s, c, e in [("IDA order 5", "ok", 0.1, 1e-4), ("IDA order 5", "ok", 0.2,
                                                                       1e-6),
                                 ("trapezoid", "ok", 0.3, 1e-5),
                                 ("trapezoid", "wall limit", None, None)]]
    fig = plot_work_precision(points)
    ax = fig.axes[0]
    assert [line.get_label() for line in ax.get_lines()] == ["IDA order 5", "trapezoid"]
    assert ax.get_xscale() == "log" and ax.get_yscale() == "log"


def test_work_precision_times_are_medians_of_the_repeats(monkeypatch):
    # The package's name work_precision is the function; the module is under sys.modules.
    wp = sys.modules["artery_dae.studies.work_precision"]
    real = wp._run_dae
    cpu = iter([3.0, 1.0, 2.0])

    def timed(spec, method, problem, max_wall_s, clock):
        R, p_mid, stats = real(spec, method, problem, max_wall_s, clock)
        return R, p_mid, {**stats, "cpu_s": next(cpu), "wall_s": 1.0}

    monkeypatch.setattr(wp, "_run_dae", timed)
    reference = build_run(TINY.replace(t_end=0.2, rtol=1e-9, atol=1e-11)).solve()
    reference.stats["cpu_s"] = 4.0
    result = work_precision(TINY.replace(t_end=0.2), [Method("ida", 1e-4)],
                            reference=reference, repeats=3)
    (point,) = result.points
    assert point["repeats"] == 3 and point["cpu_s"] == 2.0 and point["cpu_ratio"] == 0.5
    cpu = iter([3.0])
    (point,) = work_precision(TINY.replace(t_end=0.2), [Method("ida", 1e-4)],
                              reference=reference, repeats=3, repeat_below_s=2.5).points
    assert point["repeats"] == 1 and point["cpu_s"] == 3.0  # a long run is not repeated
    with pytest.raises(ValueError, match="repeats = 0 is out of range"):
        work_precision(TINY, [Method("ida", 1e-3)], repeats=0)


def test_the_work_precision_errors_of_R_and_p():
    R_ref = np.ones((3, 5))
    R = R_ref.copy()
    R[1, 0], R[2, 2], R[0, 4] = 5e-3, 1.0 + 2e-3, 1.0 - 1e-3  # max, mid (L/2), final
    e = errors(R, R_ref, mid=2, p_mid=np.array([0.0, 0.3, 0.1]), p_mid_ref=np.zeros(3))
    assert e["max_error"] == pytest.approx(1 - 5e-3) and e["mid_error"] == pytest.approx(2e-3)
    assert e["final_error"] == pytest.approx(2e-3) and e["mid_p_error"] == pytest.approx(0.3)
    assert errors(R, R_ref, mid=2)["mid_p_error"] is None
    with pytest.raises(ValueError, match=r"shape \(3, 4\)"):
        errors(R[:, :4], R_ref, mid=2)


def test_the_reference_spec_is_a_tight_unlimited_ida_run_of_the_same_case():

    spec = TINY.replace(method="trapezoid", dt=1e-3, max_wall_s=5.0)
    ref = reference_spec(spec, 1e-9)
    assert (ref.method, ref.rtol, ref.atol, ref.max_order) == ("ida", 1e-9, 1e-11, 5)
    assert ref.max_wall_s is None and (ref.n, ref.c, ref.t_end) == (spec.n, spec.c, spec.t_end)
