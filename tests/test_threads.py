"""Thread settings: one BLAS thread in the set-up and in a sweep's cases, passive OpenMP."""

import os

import numpy as np  # noqa: F401  (a BLAS library is loaded)
import pytest
from threadpoolctl import threadpool_info

import artery_dae.cases as cases
import artery_dae.problem as problem
from artery_dae import GridParameters, build_problem
from artery_dae.cases import Case, run_case
from artery_dae.threads import OMP_WAIT_POLICY, one_blas_thread, passive_openmp, single_threaded


def _threads(api: str | None = None) -> list[int]:
    return [pool["num_threads"] for pool in threadpool_info()
            if api is None or pool["user_api"] == api]


def test_one_blas_thread_limits_every_blas_library_and_restores_them():
    before = _threads("blas")
    assert before
    with one_blas_thread():
        assert _threads("blas") == [1] * len(before)
    assert _threads("blas") == before


def test_single_threaded_limits_blas_and_openmp():
    before = _threads()
    with single_threaded():
        assert _threads() == [1] * len(before)
    assert _threads() == before


def test_passive_openmp_sets_the_policy_only_when_unset(monkeypatch):
    monkeypatch.delenv("OMP_WAIT_POLICY", raising=False)
    assert passive_openmp() is True
    assert os.environ["OMP_WAIT_POLICY"] == OMP_WAIT_POLICY == "PASSIVE"
    monkeypatch.setenv("OMP_WAIT_POLICY", "ACTIVE")
    assert passive_openmp() is False and os.environ["OMP_WAIT_POLICY"] == "ACTIVE"


def test_the_set_up_runs_with_one_blas_thread(monkeypatch):
    seen = []
    real = problem.consistent_start

    def spy(*args, **kwargs):
        seen.append(_threads("blas"))
        return real(*args, **kwargs)

    monkeypatch.setattr(problem, "consistent_start", spy)
    build_problem(grid=GridParameters(n=8))
    assert len(seen) == 1 and set(seen[0]) == {1}


def test_a_sweep_case_runs_single_threaded(monkeypatch):
    seen = []
    real = cases.simulate_case

    def spy(case):
        seen.append(_threads())
        return real(case)

    monkeypatch.setattr(cases, "simulate_case", spy)
    record = run_case(Case(n=8, t_end=0.05))
    assert record["status"] == "ok" and set(seen[0]) == {1}


@pytest.mark.parametrize("context", [one_blas_thread, single_threaded])
def test_the_limits_are_restored_after_an_exception(context):
    before = _threads()
    with pytest.raises(RuntimeError), context():
        raise RuntimeError("boom")
    assert _threads() == before
