"""Accuracy-targeted runs (artery_dae.targeted): the estimate of the returned run bounds
its true error within a factor 10 on tiny cases, the choice is reported, saved and
printed, and what cannot be targeted is refused."""

from __future__ import annotations

import argparse
import dataclasses
import itertools
import json

import numpy as np
import pytest

from artery_dae import (
    GridParameters,
    IDAOptions,
    PhysicalParameters,
    RunSpec,
    Scenario,
    Solution,
    cli,
    simulate,
)
from artery_dae.cli.case import refuse_run_only
from artery_dae.run import build_run, solve_to
from artery_dae.targeted import (
    TargetedRun,
    check_target_error,
    choose_and_solve,
    solve_run_to,
)

SPEC = RunSpec(c=100, gamma=4, t_end=0.5, dt_out=0.05)
FORCED = RunSpec(c=50, scenario="forced", St=6, t_end=0.3, dt_out=0.05)


def true_errors(spec: RunSpec, sol: Solution, k: int = 4) -> tuple[float, float, float]:
    """(total, space, time) max errors of R of a returned run: the truth is the Richardson
    extrapolation of k n and 2 k n at rtol / 100, on the nodes of n."""
    n, rtol = sol.chosen["n"], sol.chosen["rtol"] / 100
    a, b, tight = (build_run(spec.replace(n=m * n, rtol=rtol, atol=rtol / 100)).solve()
                   for m in (k, 2 * k, 1))
    exact = (b.R[:, ::2] + (b.R[:, ::2] - a.R) / 3.0)[:, ::k]
    return (float(np.abs(sol.R - exact).max()), float(np.abs(tight.R - exact).max()),
            float(np.abs(sol.R - tight.R).max()))


@pytest.mark.parametrize("spec", [SPEC, FORCED], ids=["relaxation", "forced"])
def test_the_estimate_bounds_the_true_error_within_a_factor_10(spec):
    # coarse, pre-asymptotic grids (n = 64 against the pilot 32): the observed order of
    # the pilots (below 2 for the relaxation) keeps the estimate above the truth
    target = 1e-3
    sol = solve_to(spec, target)
    est = sol.error_estimate
    assert sol.grid.n == sol.chosen["n"] and sol.options["rtol"] == sol.chosen["rtol"]
    assert est["R_max"] <= target
    assert est["R_max"] == pytest.approx(est["space"] + est["time"])
    true, space, time_part = true_errors(spec, sol)
    assert true <= est["R_max"] <= 10 * true
    assert space <= est["space"] and time_part <= est["time"]
    # the R(1, t) estimate: one per output time, within the max, bounding the truth there
    assert len(est["R_mid"]) == sol.t.size
    assert max(est["R_mid"]) <= est["R_max"]


def test_a_tighter_target_takes_a_finer_grid_and_stays_honest():
    # 3e-5 needs a grid beyond the finest pilot (a multiple of it, Richardson against it)
    loose, tight = solve_to(SPEC, 1e-3), solve_to(SPEC, 3e-5)
    pilots = [t["n"] for t in tight.chosen["trials"] if "pilot" in t["role"]]
    assert tight.chosen["n"] > max(pilots) > loose.chosen["n"]
    assert tight.chosen["n"] % (max(pilots) // 2) == 0
    assert tight.error_estimate["R_max"] <= 3e-5
    true, space, time_part = true_errors(SPEC, tight, k=2)
    assert true <= tight.error_estimate["R_max"] <= 10 * true
    assert space <= tight.error_estimate["space"] and time_part <= tight.error_estimate["time"]


def test_the_cost_is_the_sum_of_the_trials_on_the_injected_clock():
    ticks = itertools.count()
    sol = choose_and_solve(lambda n, rtol: build_run(SPEC.replace(n=n, rtol=rtol, atol=rtol / 100))
                           .solve(), 1e-3, clock=lambda: float(next(ticks)))
    trials = sol.chosen["trials"]
    assert all(t["cpu_s"] == 1.0 for t in trials)
    assert sol.chosen["cost_cpu_s"] == len(trials)
    # each (n, rtol) is run once; the returned one is among the trials
    assert len({(t["n"], t["rtol"]) for t in trials}) == len(trials)
    assert any("returned" in t["role"] and t["n"] == sol.chosen["n"] for t in trials)


def test_an_unreachable_target_is_refused_with_the_best_reachable():
    with pytest.raises(ValueError, match=r"target_error = 1e-13 cannot be met.*best"):
        solve_to(SPEC, 1e-13, pilot_n=8, n_max=40)


@pytest.mark.parametrize("bad", [0.0, -1e-6, float("nan"), float("inf"), True, "1e-6"])
def test_a_bad_target_is_refused(bad):
    with pytest.raises(ValueError, match="target_error = .* admissible: a positive finite"):
        check_target_error(bad)
    with pytest.raises(ValueError, match="target_error"):
        solve_to(SPEC, bad)


def test_bad_pilot_or_grid_limits_are_refused():
    with pytest.raises(ValueError, match="pilot_n = 7"):
        solve_to(SPEC, 1e-3, pilot_n=7)
    with pytest.raises(ValueError, match="n_max = 64 .* >= 4 pilot_n = 128"):
        solve_to(SPEC, 1e-3, n_max=64)


def test_simulate_with_a_target_error_is_the_targeted_run():
    sol = simulate(PhysicalParameters(c=100.0, gamma=4.0), GridParameters(n=200),
                   Scenario("relaxation"), t_end=0.5, dt_out=0.05, target_error=1e-3,
                   options=IDAOptions(rtol=1e-6, atol=1e-8))
    again = solve_to(SPEC, 1e-3)
    assert sol.chosen["n"] == again.chosen["n"] == sol.grid.n != 200
    assert sol.error_estimate["R_max"] == again.error_estimate["R_max"]
    assert sol.options["atol"] == sol.chosen["rtol"] / 100
    with pytest.raises(ValueError, match="'trapezoid'.*admissible: 'ida'"):
        simulate(t_end=0.5, method="trapezoid", target_error=1e-3)
    with pytest.raises(ValueError, match=r"sensitivities = \('c',\) with target_error"):
        simulate(t_end=0.5, target_error=1e-3, sensitivities=("c",))


def test_solve_run_to_is_solve_to_for_a_built_run_with_its_progress_and_clock():
    calls = []
    ticks = itertools.count(step=100)  # every step is 100 s late: progress reports each
    sol = solve_run_to(build_run(SPEC), 1e-3, clock=lambda: float(next(ticks)),
                       progress=lambda t, t_end, steps: calls.append(t_end))
    assert sol.chosen["n"] == solve_to(SPEC, 1e-3).chosen["n"]
    assert calls and set(calls) == {SPEC.t_end}
    with pytest.raises(ValueError, match="'trapezoid' with target_error"):
        solve_run_to(build_run(SPEC.replace(method="trapezoid")), 1e-3)


def test_a_run_is_what_the_targeted_run_reads():
    """targeted reads a run through its protocol: run.py imports targeted (and spec.py)."""
    assert isinstance(build_run(SPEC), TargetedRun)
    assert dataclasses.is_dataclass(build_run(SPEC))  # the trials are replace() copies
    assert not isinstance(object(), TargetedRun)


def test_the_estimate_and_choice_survive_save_and_load(tmp_path):
    sol = solve_to(SPEC, 1e-3)
    again = Solution.load(sol.save(tmp_path / "targeted"))
    assert again == sol
    assert again.error_estimate == sol.error_estimate and again.chosen == sol.chosen
    plain = build_run(SPEC).solve()
    assert Solution.load(plain.save(tmp_path / "plain")).error_estimate is None


def test_the_json_summary_holds_the_estimate_and_the_choice(tmp_path, capsys):
    code = cli.main(["run", "--c", "100", "--gamma", "4", "--t-end", "0.5", "--dt-out", "0.05",
                     "--target-error", "1e-3", "--json", "--no-plots", "--out", str(tmp_path)])
    assert code == 0
    summary = json.loads(capsys.readouterr().out)
    est, chosen = summary["error_estimate"], summary["chosen"]
    assert est["R_max"] <= 1e-3 and len(est["R_mid"]) == 11
    assert {"space", "time", "target", "method"} <= set(est)
    assert chosen["n"] == summary["n"] and {"rtol", "max_order", "why"} <= set(chosen)
    assert any("returned" in t["role"] for t in chosen["trials"] if t["n"] == chosen["n"])
    saved = Solution.load(tmp_path / "solution.npz")
    assert saved.error_estimate == est and saved.chosen == chosen


@pytest.mark.parametrize("argv, message", [
    (["converge", "--target-error", "1e-6"], "option of artery-dae run only; converge"),
    (["compare", "--target-error", "1e-6"], "option of artery-dae run only; compare"),
    (["fit", "data.csv", "--target-error", "1e-6"], "option of artery-dae run only; fit"),
    (["run", "--target-error", "1e-6", "--method", "trapezoid"],
     "trapezoid's dt is not chosen"),
    (["run", "--target-error", "1e-6", "--n", "100"], "--n with --target-error"),
    (["run", "--target-error", "1e-6", "--rtol", "1e-7"], "--rtol with --target-error"),
    (["run", "--target-error", "-1"], "target_error = -1.0 is out of range"),
])
def test_what_cannot_be_targeted_is_refused(argv, message, tmp_path, capsys):
    out = tmp_path / "out"
    assert cli.main([*argv, "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert message in err and "admissible" in err
    assert not out.exists()


def test_a_target_error_from_a_config_file_is_only_a_warning_for_a_study(capsys):
    args = argparse.Namespace(target_error=1e-6, sensitivities=None, target_layouts=None,
                              given=set(),
                              command="converge", config="case.toml")
    refuse_run_only(args)
    assert "warning: config file case.toml: target_error = 1e-06 is an option" in (
        capsys.readouterr().err)
    with pytest.raises(ValueError, match="leave out --target-error"):
        refuse_run_only(argparse.Namespace(**{**vars(args), "given": {"target_error"}}))

