"""The run as a library call (runner.run_to_folder), the policy of the options on a
RunSpec (policy.py), the run record (record.py) and the shared default output spacing."""

import json

import pytest

from artery_dae import Run, RunSpec
from artery_dae.cases import case_key
from artery_dae.policy import check_run, refuse_run_only, target_error, unused_options
from artery_dae.record import RunRecord
from artery_dae.run import build_run, solve_spec
from artery_dae.runner import recorded_options, run_to_folder
from artery_dae.solvers.base import DT_OUT, run_dt_out

TINY = RunSpec(n=8, t_end=0.05)


def test_run_to_folder_writes_the_folder_and_says_what_it_did(tmp_path):
    outcome = run_to_folder(TINY.replace(sensitivities=["c"]), tmp_path / "o", plots=False)
    assert (outcome.status, outcome.exit_code, outcome.failure) == ("ok", 0, None)
    assert set(outcome.files) == {"solution", "summary", "run", "config"}
    summary = json.loads((tmp_path / "o" / "summary.json").read_text())
    assert summary["sensitivities"]["names"] == ["c"] == outcome.summary["sensitivities"]["names"]
    record = json.loads((tmp_path / "o" / "run.json").read_text())
    assert record["command"] == [] and record["exit_code"] == 0
    assert record["config"]["sensitivities"] == ["c"] and "dt" not in record["config"]
    assert "sensitivities = [\"c\"]" in (tmp_path / "o" / "config.toml").read_text()


def test_run_to_folder_refuses_a_bad_case_before_the_folder(tmp_path):
    with pytest.raises(ValueError, match="trapezoid's dt is not chosen"):
        run_to_folder(TINY.replace(method="trapezoid", target_error=1e-3), tmp_path / "o")
    assert not (tmp_path / "o").exists()


def test_unused_options_refuse_a_given_one_and_reset_one_from_a_file():
    spec = TINY.replace(eps=0.5)
    with pytest.raises(ValueError, match="^eps = 0.5 is an option of --scenario forced"):
        unused_options(spec, given={"eps"})
    reset, lines = unused_options(spec, from_file={"eps"}, config="case.toml")
    assert reset.eps == RunSpec().eps
    assert lines == ["config file case.toml: eps = 0.5 is an option of --scenario forced, "
                     "which --scenario relaxation does not use; it is ignored"]
    assert unused_options(spec) == (spec, [])  # neither given nor from a file: left to build


def test_the_run_only_options_are_put_back_for_a_study():
    spec, lines = refuse_run_only(TINY.replace(target_error=1e-4), "converge", config="a.toml")
    assert spec.target_error is None and len(lines) == 1 and "a.toml" in lines[0]
    with pytest.raises(ValueError, match="leave out --target-error"):
        refuse_run_only(TINY.replace(target_error=1e-4), "converge", given={"target_error"})


def test_the_target_error_refuses_the_fields_it_chooses_only_when_given():
    spec = TINY.replace(target_error=1e-3, n=16)
    assert target_error(spec) == 1e-3
    with pytest.raises(ValueError, match="^--n with --target-error"):
        target_error(spec, given={"n"})


def test_check_run_calls_warn_before_a_later_check_raises():
    seen = []
    with pytest.raises(ValueError, match="with --target-error"):
        check_run(TINY.replace(eps=0.5, target_error=1e-3, sensitivities=("c",)),
                  from_file={"eps"}, config="c.toml", warn=seen.append)
    assert len(seen) == 1 and seen[0].startswith("config file c.toml: eps = 0.5")


def test_the_record_times_its_laps_on_the_clock_given(tmp_path):
    ticks = iter([0.0, 1.5, 4.0, 4.0])
    record = RunRecord(tmp_path, {"n": 8, "dt_out": None}, ["artery-dae", "run"],
                       clock=lambda: next(ticks))
    record.lap("build_s")
    record.write("ok", 0)
    doc = json.loads((tmp_path / "run.json").read_text())
    assert doc["timings"] == {"build_s": 1.5, "total_s": 4.0}
    assert doc["command"] == ["artery-dae", "run"]
    assert "n = 8" in (tmp_path / "config.toml").read_text()
    assert "dt_out" not in (tmp_path / "config.toml").read_text()  # None: the default


def test_recorded_options_leave_out_what_the_choices_do_not_read():
    options = recorded_options(RunSpec(method="trapezoid"), {"out": "o"})
    assert "rtol" not in options and options["dt"] == RunSpec().dt
    assert list(options)[-1] == "out"


def test_the_default_output_spacing_is_one_rule_for_run_simulate_and_runspec():
    assert RunSpec().dt_out == DT_OUT == Run.__dataclass_fields__["dt_out"].default
    assert run_dt_out(0.0, 0.004) == 0.004  # cut to a shorter span
    assert run_dt_out(0.0, 10.0) == DT_OUT
    assert run_dt_out(0.0, 10.0, t_eval=[1.0]) is None  # the default yields to t_eval
    assert run_dt_out(0.0, 1.0, dt_out=5.0) == 5.0  # a choice passes (refused later)
    assert run_dt_out(0.0, 10.0, dt_out=None) is None  # (t_end - t0) / 1000
    assert build_run(RunSpec(t_end=0.004)).output_times.tolist() == [0.0, 0.004]
    assert Run(t_end=1.0, t_eval=[0.5, 1.0]).output_times.tolist() == [0.5, 1.0]


def test_runspec_solve_honours_its_run_options():
    sol = solve_spec(TINY.replace(sensitivities=["c"]))
    assert list(sol.sensitivities) == ["c"]
    assert TINY.replace(sensitivities=["c"]).label().endswith("sensitivities=c")


def test_a_recorded_case_without_a_newer_field_keeps_its_key():
    old = {k: v for k, v in TINY.to_dict().items() if k not in ("target_error",
                                                                "sensitivities")}
    assert case_key(old) == case_key(TINY)
