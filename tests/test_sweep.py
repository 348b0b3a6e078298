"""Parameter sweeps on a process pool, a thread pool and a local dask.distributed cluster."""

from __future__ import annotations

import csv
import dataclasses
import json
import math
import os
import pickle
import signal
import subprocess
import sys
import threading
import time
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest

from artery_dae import RunInterrupted
from artery_dae.sweep import Case, SweepInterrupted, grid_cases, run_case, run_sweep, simulate_case

#: Small and short, so that a case takes about 0.1 s.
QUICK = {"n": 8, "t_end": 0.1, "dt_out": 0.01}
#: The quantities a run determines exactly (timings excluded).
DETERMINISTIC = ("R_mid_final", "Q_left_final", "Q_right_final", "max_lambda1", "steps")
#: Cases that must fail: (case, error_type, words of the reason).
BAD = [
    (Case(c=2.0, **QUICK), "ValueError", "c = 2"),
    (Case(method="trapezoid", dt=1.0, **QUICK), "ValueError", "dt = 1"),
    (Case(max_steps=3, **QUICK), "SolverFailure", "max_steps"),
]


def good_cases() -> list[Case]:
    """24 forced cases: c from 5 to 1000, two gamma, three St."""
    return grid_cases(
        c=[5, 20, 100, 1000], gamma=[0.5, 2.0], St=[0.5, 1.0, 2.0], scenario="forced", **QUICK
    )


def sweep_cases() -> list[Case]:
    """The good cases with the bad ones spread among them (positions 8, 17, 26)."""
    good = good_cases()
    bad = [case for case, _, _ in BAD]
    return good[:8] + bad[:1] + good[8:16] + bad[1:2] + good[16:] + bad[2:]


def _check_sweep(result, cases) -> None:
    assert len(result) == len(cases)
    assert [r["case"] for r in result] == [case.to_dict() for case in cases]
    assert [r["label"] for r in result] == [case.label() for case in cases]
    bad = {case: (kind, words) for case, kind, words in BAD}
    for case, record in zip(cases, result, strict=True):
        if case in bad:
            assert record["status"] == "failed", record
            assert record["error_type"] == bad[case][0]
            assert bad[case][1] in record["reason"]
        else:
            assert record["status"] == "ok", record
            assert record["result"]["success"]
            assert all(math.isfinite(record["result"][k]) for k in DETERMINISTIC)
    assert result.summary_line().startswith(f"{len(cases)} cases: 24 ok, 3 failed")


@pytest.fixture(scope="module")
def pool_sweep():
    cases = sweep_cases()
    return cases, run_sweep(cases)


# --- cases -------------------------------------------------------------------------------


def test_case_defaults_are_the_papers_and_cross_process_boundaries():
    case = Case()
    paper = {"c": 50.0, "gamma": 2.0, "n": 200, "scenario": "relaxation", "t_end": 10.0}
    paper |= {"method": "ida", "rtol": 1e-6, "atol": 1e-8, "dt": 1e-3, "dt_out": 0.01}
    assert {k: case.to_dict()[k] for k in paper} == paper
    assert case.label() == "c=50,gamma=2,n=200,relaxation"
    assert pickle.loads(pickle.dumps(case)) == case
    numpy_case = Case(c=np.float64(20.0), n=np.int64(16))
    assert type(numpy_case.n) is int
    assert Case(**json.loads(json.dumps(numpy_case.to_dict()))) == numpy_case


def test_grid_cases_is_the_cartesian_product_in_order():
    cases = grid_cases(c=[5, 50], gamma=np.array([0.5, 2.0]), St=(0.9, 1.1), n=16, end="left")
    assert len(cases) == 8
    first = [(k.c, k.gamma, k.St) for k in cases[:3]]
    assert first == [(5, 0.5, 0.9), (5, 0.5, 1.1), (5, 2.0, 0.9)]
    assert all(k.n == 16 and k.end == "left" for k in cases)
    assert len({k.label() for k in cases}) == 8
    with pytest.raises(ValueError, match="Reynolds"):
        grid_cases(c=[5], Reynolds=[1.0])
    assert [k.Re for k in grid_cases(Re=[1.0, 2.0])] == [1.0, 2.0]  # every run field is one
    with pytest.raises(ValueError, match="St = \\[\\] is empty"):
        grid_cases(St=[])


@pytest.mark.parametrize(("case", "error_type", "words"), BAD)
def test_run_case_reports_a_failure_with_its_reason(case, error_type, words):
    record = run_case(case)
    assert record["status"] == "failed"
    assert record["error_type"] == error_type
    assert words in record["reason"]
    assert record["case"] == case.to_dict()
    if error_type == "SolverFailure":
        assert 0.0 <= record["t_reached"] < case.t_end


# --- executors ---------------------------------------------------------------------------


def test_sweep_on_the_default_process_pool(pool_sweep):
    cases, result = pool_sweep
    _check_sweep(result, cases)
    here = run_case(cases[0])["result"]
    assert [result[0]["result"][k] for k in DETERMINISTIC] == [here[k] for k in DETERMINISTIC]


def test_table_csv_and_json(pool_sweep, tmp_path):
    cases, result = pool_sweep
    rows = result.table()
    assert len(rows) == len(cases)
    assert rows[0]["c"] == cases[0].c and "R_mid_final" in rows[0]
    assert rows[8]["status"] == "failed" and "c = 2" in rows[8]["reason"]
    with result.to_csv(tmp_path / "sweep.csv").open(newline="") as fh:
        back = list(csv.DictReader(fh))
    assert [row["label"] for row in back] == [case.label() for case in cases]
    assert {"reason", "R_mid_final", "St"} <= set(back[0])
    assert back[26]["error_type"] == "SolverFailure"
    doc = json.loads(result.to_json(tmp_path / "sweep.json").read_text())
    assert doc["summary"] == result.summary_line()
    assert doc["records"][5]["result"]["steps"] == result[5]["result"]["steps"]


def test_thread_pool_keeps_order_under_shuffled_completion_and_stays_open():
    cases = grid_cases(c=[5, 10, 20, 50, 100, 200], **QUICK)
    finished = []
    lock = threading.Lock()
    # Each case waits until the next one has finished, so they finish in reverse order
    # on any machine (all run at once: one thread per case).
    done = [threading.Event() for _ in cases] + [threading.Event()]
    done[-1].set()

    def slow_first(case):
        k = cases.index(case)
        assert done[k + 1].wait(timeout=600)  # a guard against a hang, not a timing
        with lock:
            finished.append(case)
        done[k].set()
        return {"case": case.to_dict(), "label": case.label(), "status": "ok", "result": {}}

    calls = []
    with ThreadPoolExecutor(max_workers=len(cases)) as pool:
        result = run_sweep(cases, pool, runner=slow_first, progress=lambda *a: calls.append(a))
        assert pool.submit(int, "7").result() == 7  # the caller's executor is not shut down
    assert finished == cases[::-1]
    assert [r["case"]["c"] for r in result] == [case.c for case in cases]
    assert calls == [(k, len(cases)) for k in range(1, len(cases) + 1)]


def test_thread_pool_runs_real_cases():
    cases = sweep_cases()[6:10]  # three good, one bad
    with ThreadPoolExecutor(max_workers=2) as pool:
        result = run_sweep(cases, pool)
    assert [r["status"] for r in result] == ["ok", "ok", "failed", "ok"]


def _raise_for_large_c(case: Case) -> dict:
    if case.c > 50:
        raise RuntimeError(f"runner broke on c = {case.c}")
    return {"case": case.to_dict(), "label": case.label(), "status": "ok", "result": {}}


def _die_for_small_c(case: Case) -> dict:
    if case.c < 10:
        os._exit(3)
    time.sleep(0.5)  # still running when the pool breaks
    return _raise_for_large_c(case)


def _not_a_record(case: Case):
    return None


def test_exceptions_in_the_worker_are_failed_cases_not_dropped():
    cases = grid_cases(c=[5, 20, 100, 1000], **QUICK)
    result = run_sweep(cases, runner=_raise_for_large_c)
    assert [r["status"] for r in result] == ["ok", "ok", "failed", "failed"]
    assert result[2]["error_type"] == "RuntimeError"
    assert result[3]["reason"] == "runner broke on c = 1000"
    assert result.summary_line().startswith("4 cases: 2 ok, 2 failed")


def test_a_dead_worker_and_a_pickling_error_are_failed_cases():
    cases = grid_cases(c=[5, 20, 100], **QUICK)
    result = run_sweep(cases, runner=_die_for_small_c)
    assert len(result) == 3
    assert result[0]["error_type"] == "BrokenProcessPool"
    assert all(r["status"] == "ok" or r["error_type"] == "BrokenProcessPool" for r in result)
    result = run_sweep(cases[:2], runner=lambda case: case)  # a lambda does not pickle
    assert all(r["status"] == "failed" and "pickle" in r["reason"] for r in result)
    assert {r["error_type"] for r in result} <= {"PicklingError", "AttributeError"}
    with ThreadPoolExecutor(max_workers=1) as pool:
        result = run_sweep(cases[:1], pool, runner=_not_a_record)
    assert result[0]["error_type"] == "TypeError" and "None" in result[0]["reason"]


def test_an_empty_sweep_starts_no_pool():
    result = run_sweep([])
    assert len(result) == 0 and result.summary_line().startswith("0 cases: 0 ok, 0 failed")


# A local dask.distributed cluster: 2 worker processes, 1 thread each (5-12 s to start here).
def test_sweep_on_a_local_dask_cluster(pool_sweep):
    distributed = pytest.importorskip("distributed")
    import dask

    cases, on_pool = pool_sweep
    # dask's connect and start-up timeouts (30 s) are guards against a hang here, not
    # part of the test: a loaded machine must not fail it.
    guard = {"distributed.comm.timeouts.connect": "600s", "distributed.comm.timeouts.tcp": "600s",
             "distributed.deploy.lost-worker-timeout": "600s"}
    with (
        dask.config.set(guard),
        distributed.LocalCluster(
            n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
        ) as cluster,
        distributed.Client(cluster, timeout="600s") as client,
    ):
        result = run_sweep(cases, client.get_executor())
    _check_sweep(result, cases)
    for a, b in zip(result, on_pool, strict=True):
        if a["status"] == "ok":
            assert {k: a["result"][k] for k in DETERMINISTIC} == {
                k: b["result"][k] for k in DETERMINISTIC
            }
        else:
            assert (a["error_type"], a["reason"]) == (b["error_type"], b["reason"])


# --- checkpoints, interruption, resume ---------------------------------------------------


class _Counting:
    """A runner that records which cases it ran; optionally 'Ctrl-C' at the k-th call."""

    def __init__(self, interrupt_at: int | None = None, fail_c: float | None = None) -> None:
        self.calls: list[Case] = []
        self.interrupt_at = interrupt_at
        self.fail_c = fail_c
        self.lock = threading.Lock()

    def __call__(self, case: Case) -> dict:
        with self.lock:
            self.calls.append(case)
            if self.interrupt_at is not None and len(self.calls) == self.interrupt_at:
                raise KeyboardInterrupt
        record = {"case": case.to_dict(), "label": case.label()}
        if case.c == self.fail_c:
            return {**record, "status": "failed", "error_type": "X", "reason": "flaky"}
        return {**record, "status": "ok", "result": {"c": case.c, "run": len(self.calls)}}


def _lines(path) -> list[dict]:
    return [json.loads(line) for line in path.read_text().splitlines()]


def test_interrupted_sweep_keeps_the_finished_cases_and_resume_redoes_none(tmp_path):
    cases = grid_cases(c=[5, 10, 20, 50, 100, 200, 500, 1000], **QUICK)
    log = tmp_path / "sweep.jsonl"
    first = _Counting(interrupt_at=4)  # the 4th case (c = 50) is "interrupted"
    with ThreadPoolExecutor(max_workers=1) as pool, pytest.raises(SweepInterrupted) as info:
        run_sweep(cases, pool, runner=first, checkpoint=log)
    stop = info.value
    assert isinstance(stop, KeyboardInterrupt) and str(log) in str(stop)
    statuses = [r["status"] for r in stop.result]
    assert statuses[:4] == ["ok", "ok", "ok", "interrupted"]
    ok = {r["case"]["c"] for r in stop.result if r["status"] == "ok"}
    # The one worker may have finished some later cases before the main thread
    # cancelled the rest: those are kept too, and no unfinished one is.
    assert ok == {k.c for k in first.calls} - {50}
    assert {r["case"]["c"] for r in _lines(log)} == ok
    assert stop.result.summary_line().startswith(
        f"8 cases: {len(ok)} ok, 0 failed, {8 - len(ok)} interrupted")
    second = _Counting()
    with ThreadPoolExecutor(max_workers=2) as pool:
        result = run_sweep(cases, pool, runner=second, checkpoint=log)
    assert sorted(k.c for k in second.calls) == sorted({k.c for k in cases} - ok)
    assert [r["case"]["c"] for r in result] == [k.c for k in cases]
    assert all(r["status"] == "ok" for r in result)
    assert [r["result"]["run"] for r in result[:3]] == [1, 2, 3]  # from the first sweep
    assert len(_lines(log)) == 8
    third = _Counting()
    with ThreadPoolExecutor(max_workers=1) as pool:
        again = run_sweep(cases, pool, runner=third, checkpoint=log)
    assert third.calls == [] and again.records == result.records


def test_failed_cases_are_retried_unless_asked_not_to(tmp_path):
    cases = grid_cases(c=[5, 10, 20], **QUICK)
    log = tmp_path / "sweep.jsonl"
    with ThreadPoolExecutor(max_workers=1) as pool:
        run_sweep(cases, pool, runner=_Counting(fail_c=10), checkpoint=log)
        kept = _Counting()
        result = run_sweep(cases, pool, runner=kept, checkpoint=log, retry_failed=False)
        assert kept.calls == [] and result[1]["reason"] == "flaky"
        retry = _Counting()
        result = run_sweep(cases, pool, runner=retry, checkpoint=log)
    assert [k.c for k in retry.calls] == [10]
    assert [r["status"] for r in result] == ["ok", "ok", "ok"]
    assert [r["status"] for r in _lines(log)] == ["ok", "failed", "ok", "ok"]


def test_a_truncated_checkpoint_line_is_skipped(tmp_path):
    cases = grid_cases(c=[5, 10], **QUICK)
    log = tmp_path / "sweep.jsonl"
    record = {"case": cases[0].to_dict(), "label": cases[0].label(), "status": "ok",
              "result": {}}
    log.write_text(json.dumps(record) + "\n" + json.dumps(record)[:30])
    runner = _Counting()
    with ThreadPoolExecutor(max_workers=1) as pool, pytest.warns(RuntimeWarning, match="1 unr"):
        result = run_sweep(cases, pool, runner=runner, checkpoint=log)
    assert [k.c for k in runner.calls] == [10] and len(result.ok) == 2


def test_a_cases_ctrl_c_stops_the_sweep_instead_of_being_a_failed_record(monkeypatch):
    import artery_dae.cases as cases

    def interrupted(case):
        raise RunInterrupted("interrupted (KeyboardInterrupt)", None, 0.5, {})

    monkeypatch.setattr(cases, "simulate_case", interrupted)
    with pytest.raises(RunInterrupted):
        run_case(Case(**QUICK))


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"cases": [{"c": 50}]}, r"^cases\[0\] = \{'c': 50\} is not a Case"),
        ({"executor": "pool"}, "^executor = 'pool' has no submit method"),
        ({"runner": 3}, "^runner = 3 is not callable"),
        ({"progress": "bar"}, "^progress = 'bar' is not callable"),
        ({"checkpoint": "."}, r"^checkpoint = '\.' cannot be read"),
        ({"checkpoint": "/nonexistent-dir/x.jsonl"}, "^checkpoint = .* cannot be written"),
    ],
)
def test_bad_sweep_arguments(kwargs, match):
    call = {"cases": [Case(**QUICK)], **kwargs}
    with pytest.raises(ValueError, match=match):
        run_sweep(call.pop("cases"), **call)


#: Two quick cases, then ten that cannot finish on any machine (forced at St = 6 to
#: t = 1e6: over 1e8 steps, far beyond the 5e6 budget). The default pool of two workers
#: takes the cases in order, so exactly the two quick ones finish before the Ctrl-C.
def _sweep_cases():
    cases = grid_cases(c=[5, 10, 20, 50, 100, 200, 500, 1000, 7, 70, 700, 300], n=40,
                       dt_out=None, scenario="forced", St=6.0)
    return [dataclasses.replace(k, t_end=2.0 if i < 2 else 1e6) for i, k in enumerate(cases)]


SWEEP_SCRIPT = """
import dataclasses, sys
from artery_dae.sweep import SweepInterrupted, grid_cases, run_sweep
cases = grid_cases(c=[5, 10, 20, 50, 100, 200, 500, 1000, 7, 70, 700, 300], n=40,
                   dt_out=None, scenario="forced", St=6.0)
cases = [dataclasses.replace(k, t_end=2.0 if i < 2 else 1e6) for i, k in enumerate(cases)]
try:
    run_sweep(cases, checkpoint=sys.argv[1])
except SweepInterrupted as stop:
    print(f"stopped: {stop}", file=sys.stderr)
    sys.exit(130)
"""


def _default_sigint() -> None:
    """In the child: SIGINT as Python expects it (a test run in the background of a
    non-interactive shell inherits SIGINT ignored, and the Ctrl-C would be lost)."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def test_sigint_during_a_sweep_on_the_default_pool_then_resume(tmp_path):
    """Ctrl-C on an event (two records in the checkpoint), to a sweep that cannot finish."""
    log = tmp_path / "sweep.jsonl"
    proc = subprocess.Popen([sys.executable, "-c", SWEEP_SCRIPT, str(log)],
                            stderr=subprocess.PIPE, text=True, preexec_fn=_default_sigint)
    while not log.exists() or log.read_text().count("\n") < 2:
        assert proc.poll() is None, proc.stderr.read()
        time.sleep(0.05)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=600)  # a guard against a hang, not a timing
    assert proc.returncode == 130, err
    assert "Traceback" not in err and f"recorded in {log}" in err
    finished = {r["case"]["c"] for r in _lines(log)}
    assert finished == {5, 10} and all(r["status"] == "ok" for r in _lines(log))
    runner = _Counting()
    cases = _sweep_cases()
    with ThreadPoolExecutor(max_workers=2) as pool:
        result = run_sweep(cases, pool, runner=runner, checkpoint=log)
    assert sorted(k.c for k in runner.calls) == sorted({k.c for k in cases} - finished)
    assert len(result.ok) == 12


def _quick_then_blocked(case: Case) -> dict:
    """Cases with c < 10 finish at once; the others block until their worker is terminated."""
    if case.c >= 10:
        time.sleep(600)  # a guard against a hang: the interrupted sweep terminates this worker
    return {"case": case.to_dict(), "label": case.label(), "status": "ok", "result": {}}


def test_interrupt_on_a_slow_machine_prints_no_thread_traceback(monkeypatch, tmp_path):
    """The order a loaded machine can give: a terminated worker is dead, and the pool's
    manager thread has seen it, before the main thread goes on. Its manager thread must
    not raise (it did: InvalidStateError on the futures the sweep had cancelled)."""
    from concurrent.futures import process

    broken = threading.Event()  # the manager thread saw a dead worker
    wait = process._ExecutorManagerThread.wait_result_broken_or_wakeup

    def noting_wait(self):
        result_item, is_broken, cause = wait(self)
        if is_broken:
            broken.set()
        return result_item, is_broken, cause

    terminate = process.mp.process.BaseProcess.terminate

    def slow_terminate(self):
        terminate(self)
        self.join(timeout=600)  # guards against a hang, not timings
        assert broken.wait(timeout=600)

    hooked = []
    monkeypatch.setattr(process._ExecutorManagerThread, "wait_result_broken_or_wakeup",
                        noting_wait)
    monkeypatch.setattr(process.mp.process.BaseProcess, "terminate", slow_terminate)
    monkeypatch.setattr(threading, "excepthook", hooked.append)
    monkeypatch.setattr(os, "cpu_count", lambda: 2)  # two workers: eight cases stay pending

    def ctrl_c(done, total):
        if done == 2:
            raise KeyboardInterrupt

    cases = grid_cases(c=[5, 7, 10, 20, 50, 100, 200, 500, 1000, 70], **QUICK)
    log = tmp_path / "sweep.jsonl"
    with pytest.raises(SweepInterrupted) as info:
        run_sweep(cases, runner=_quick_then_blocked, progress=ctrl_c, checkpoint=log)
    assert broken.is_set()
    assert [f"{h.exc_type.__name__}: {h.exc_value}" for h in hooked] == []
    assert [r["status"] for r in info.value.result] == ["ok"] * 2 + ["interrupted"] * 8
    assert {r["case"]["c"] for r in _lines(log)} == {5, 7}


def test_case_options_check_the_other_methods_values_too():
    assert Case(method="trapezoid", dt=0.01).options().dt == 0.01
    with pytest.raises(ValueError, match="^rtol = nan"):
        Case(method="trapezoid", rtol=float("nan")).options()
    with pytest.raises(ValueError, match="^dt = -1"):
        Case(method="ida", dt=-1.0).options()


def test_case_sets_the_layout_and_idas_order():
    case = Case(method="ida", max_order=2, layout="paper", n=8, t_end=0.05)
    assert case.options().max_order == 2 and case.options().rtol == 1e-6
    with pytest.raises(ValueError, match="^max_order = 7"):
        Case(max_order=7).options()
    sol = simulate_case(case)
    assert sol.grid.layout == "paper" and sol.options["max_order"] == 2


def test_case_key_is_the_same_for_a_case_and_its_record():
    from artery_dae.sweep import case_key

    case = Case(c=20.0, n=16)
    assert case_key(case) == case_key(json.loads(json.dumps(case.to_dict())))
    assert case_key(case) != case_key(Case(c=20.0, n=18))
