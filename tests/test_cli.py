import argparse
import json
import signal
import subprocess
import sys
import tomllib

import numpy as np
import pytest
from test_config import BAD_FILES

from artery_dae import RunSpec, Solution
from artery_dae.analysis import end_flow_rates
from artery_dae.cli import main
from artery_dae.cli.case import refuse_run_only
from artery_dae.run import build_run

BAD_INPUTS = [
    ["run", "--c", "2"],
    ["run", "--c", "-1"],
    ["run", "--c", "nan"],
    ["run", "--gamma", "-0.5"],
    ["run", "--n", "7"],
    ["run", "--n", "2"],
    ["run", "--n", "abc"],
    ["run", "--t-end", "0"],
    ["run", "--t-end", "inf"],
    ["run", "--rtol", "0"],
    ["run", "--rtol", "1"],
    ["run", "--atol", "-1e-8"],
    ["run", "--dt-out", "0"],
    ["run", "--max-steps", "0"],
    ["run", "--scenario", "pulse"],
    ["run", "--scenario", "forced", "--eps", "10"],
    ["run", "--scenario", "forced", "--st", "0"],
    ["run", "--end", "middle"],
    ["run", "--method", "rk4"],
    ["run", "--method", "trapezoid", "--dt", "0"],
    ["run", "--method", "trapezoid", "--dt", "-1e-3"],
    ["run", "--method", "trapezoid", "--dt", "nan"],
    ["run", "--method", "trapezoid", "--dt", "2", "--t-end", "1"],
    ["run", "--method", "trapezoid", "--dt", "1e-9", "--max-steps", "100"],
    ["run", "--bogus"],
    ["fly"],
    [],
    ["modes", "--c", "1"],
    ["modes", "--k", "1"],
    ["modes", "--n", "9"],
    # non-finite and out-of-range values
    ["run", "--c", "inf"],
    ["run", "--c", "4.99"],
    ["run", "--c", "0", "--allow-inadmissible-c"],
    ["run", "--gamma", "nan"],
    ["run", "--n", "1e3"],
    ["run", "--n", "2000000"],
    ["run", "--t-end", "-1"],
    ["run", "--t-end", "nan"],
    ["run", "--dt-out", "nan"],
    ["run", "--dt-out", "-0.01"],
    ["run", "--rtol", "1e-20"],
    ["run", "--atol", "0"],
    ["run", "--atol", "inf"],
    ["run", "--max-steps", "-5"],
    ["run", "--max-steps", "1.5"],
    ["run", "--max-wall-s", "0"],
    ["run", "--max-wall-s", "nan"],
    ["run", "--scenario", "forced", "--eps", "0"],
    ["run", "--scenario", "forced", "--eps", "-1"],
    ["run", "--scenario", "forced", "--st", "-1"],
    ["run", "--scenario", "forced", "--st", "inf"],
    ["run", "--dp", "nan"],
    # dp does not enter the start of a prescribed inflow (the steady flow of Q_in)
    ["run", "--inflow", "flow", "--q-in", "0.5", "--sensitivities", "dp"],
    # inconsistent options
    ["run", "--dt-out", "1e-9"],  # 10^10 output times
    ["run", "--n", "100000", "--dt-out", "0.001"],  # 10001 x 399998 output values
    ["run", "--method", "trapezoid", "--dt", "1e-12"],  # 10^13 steps > max_steps
    # malformed command lines
    ["run", "extra"],
    ["run", "--c"],
    ["run", "--method"],
    ["--bogus"],
    ["modes", "--k", "500"],
    ["modes", "--gamma", "-1"],
    ["modes", "--c", "inf"],
]


@pytest.mark.parametrize("argv", BAD_INPUTS, ids=[" ".join(a) or "empty" for a in BAD_INPUTS])
def test_bad_input_is_one_line_and_exit_2(argv, capsys, tmp_path):
    code = main([*argv, "--out", str(tmp_path)] if argv[:1] == ["run"] else argv)
    out, err = capsys.readouterr()
    assert code == 2
    assert out == ""
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("artery-dae: error: ")
    assert "Traceback" not in err
    assert not any(tmp_path.iterdir())  # nothing written for a refused run


def _own_lines(err: str) -> list[str]:
    """The lines ``artery-dae: ...`` of stderr, without the progress lines ``t = ...``."""
    return [line for line in err.splitlines() if line.startswith("artery-dae: ")]


def _one_error_line(code, capsys) -> str:
    out, err = capsys.readouterr()
    assert code == 2, err
    assert out == "" and "Traceback" not in err
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("artery-dae: error: "), err
    return lines[0]


@pytest.mark.parametrize(("text", "words"), BAD_FILES + [
    ("c = 1.0", "c = 1.0 is below the paper's admissible range"),
    ("n = 7", "n = 7 is odd"),
    ('method = "trapezoid"\ndt = 5.0\nt_end = 1.0', "dt = 5.0 is out of range"),
    ('sensitivities = ["c", "mu"]', "sensitivities = ['c', 'mu'] has 'mu', which is not "
     "known; admissible: an array of strings from 'c', 'c1'"),
    ('sensitivities = "c"', "sensitivities = 'c' is not an array of strings"),
    ("sensitivities = [1]", "sensitivities = [1] is not an array of strings"),
    ('sensitivities = ["eps"]', "sensitivities: 'eps' does not enter a relaxation run"),
])
def test_bad_config_file_is_one_line_and_exit_2(tmp_path, capsys, text, words):
    path = tmp_path / "case.toml"
    path.write_text(text)
    out = tmp_path / "o"
    line = _one_error_line(main(["run", "--config", str(path), "--out", str(out)]), capsys)
    assert words in line
    assert not out.exists()


def test_config_file_that_cannot_be_read(tmp_path, capsys):
    for path, words in [(tmp_path / "missing.toml", "No such file"), (tmp_path, "directory")]:
        line = _one_error_line(main(["run", "--config", str(path), "--out", str(tmp_path)]),
                               capsys)
        assert f"config file {path}: cannot be read" in line and words in line
    bad = tmp_path / "latin1.toml"
    bad.write_bytes(b"c = 50 # \xe9\n")
    line = _one_error_line(main(["run", "--config", str(bad)]), capsys)
    assert "is not UTF-8 text" in line


def test_output_folder_that_cannot_be_used(tmp_path, capsys):
    a_file = tmp_path / "taken"
    a_file.write_text("x")
    for out in (a_file, a_file / "sub"):
        line = _one_error_line(main(["run", "--n", "8", "--out", str(out)]), capsys)
        assert line.startswith(f"artery-dae: error: out = {str(out)!r} cannot be used")
    assert a_file.read_text() == "x"


def test_no_initial_state_is_exit_1_with_the_run_record(tmp_path, capsys):
    out = tmp_path / "o"
    code = main(["run", "--n", "8", "--t-end", "0.05", "--dp", "1e6", "--out", str(out)])
    _, err = capsys.readouterr()
    assert code == 1 and "Traceback" not in err
    assert err.startswith("artery-dae: error: steady state not found")
    record = json.loads((out / "run.json").read_text())
    assert record["status"] == "no initial state" and record["exit_code"] == 1
    assert "build_s" in record["timings"] and (out / "config.toml").exists()


def _default_sigint() -> None:
    """In the child: SIGINT as Python expects it. A test run started in the background of a
    non-interactive shell inherits SIGINT ignored, and Python then never raises
    KeyboardInterrupt, so the Ctrl-C of these tests would be lost."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def test_sigint_during_a_run_saves_a_loadable_partial_solution(tmp_path):
    """Ctrl-C is sent on an event (the first progress line), to a run that cannot finish
    first on any machine (t_end = 1e5 at St = 6 needs over 1e7 steps; the budget is 5e6)."""
    out = tmp_path / "o"
    proc = subprocess.Popen(
        [sys.executable, "-m", "artery_dae", "run", "--n", "40", "--t-end", "1e5",
         "--dt-out", "1", "--scenario", "forced", "--st", "6",
         "--out", str(out), "--no-plots"],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, preexec_fn=_default_sigint,
    )
    # The first progress line comes 2 s into the run, during the time stepping.
    progress = proc.stderr.readline()
    assert progress.startswith("t = ") and "steps" in progress, progress
    t_progress = float(progress.split()[2])
    proc.send_signal(signal.SIGINT)
    stdout, stderr = proc.communicate(timeout=600)  # a guard against a hang, not a limit
    assert proc.returncode == 130, stderr
    assert "Traceback" not in stderr and stdout == ""
    partial = out / "partial_solution.npz"
    assert stderr.strip().splitlines()[-1].endswith(f"partial solution saved to {partial}")
    assert "interrupted at t = " in stderr
    sol = Solution.load(partial)
    assert not sol.success and sol.message.startswith("interrupted")
    # Every output time up to the reported progress is in the partial solution.
    assert sol.t[0] == 0.0 and np.floor(t_progress) <= sol.t[-1] < 1e5
    assert sol.t.size == sol.t[-1] + 1
    for name in ("u", "R", "S", "p"):
        assert np.all(np.isfinite(sol[name]))
    record = json.loads((out / "run.json").read_text())
    assert record["status"] == "interrupted" and record["exit_code"] == 130
    assert json.loads((out / "summary.json").read_text())["t_reached"] >= sol.t[-1]
    assert not (out / "solution.npz").exists()


@pytest.mark.parametrize(("flag", "value"), [("--atol", "-1e-8"), ("--dt", "-1e-3"),
                                             ("--rtol", "-inf"), ("--dp", "-1e400")])
def test_negative_numbers_with_exponents_are_values_not_options(tmp_path, capsys, flag, value):
    line = _one_error_line(main(["run", flag, value, "--out", str(tmp_path)]), capsys)
    assert line.startswith(f"artery-dae: error: {flag[2:]} = -"), line


@pytest.mark.parametrize("argv", [["--method", "trapezoid", "--rtol", "nan"],
                                  ["--method", "ida", "--dt", "-1"]])
def test_options_of_the_other_method_are_checked_too(tmp_path, capsys, argv):
    line = _one_error_line(main(["run", *argv, "--out", str(tmp_path)]), capsys)
    assert argv[-2][2:] + " = " in line


IGNORED_OPTIONS = [
    (["run", "--eps", "0.5"], "eps = 0.5 is an option of --scenario forced, which --scenario "
     "relaxation does not use; admissible: leave out --eps"),
    (["run", "--St", "2"], "St = 2.0 is an option of --scenario forced"),
    (["run", "--end", "left"], "end = 'left' is an option of --scenario forced"),
    (["run", "--r-out", "2"], "r_out = 2.0 is an option of --outflow resistance, which "
     "--outflow pressure does not use"),
    (["run", "--p-out", "9"], "p_out = 9.0 is an option of --outflow resistance"),
    (["run", "--method", "trapezoid", "--rtol", "1e-3"], "rtol = 0.001 is an option of "
     "--method ida, which --method trapezoid does not use"),
    (["run", "--dt-out", "5", "--t-end", "1"], "dt_out = 5.0 is out of range; admissible: "
     "finite numbers in (0, 1]"),
    (["converge", "--eps", "0.5"], "eps = 0.5 is an option of --scenario forced"),
    (["compare", "--reference-rtol", "1e-2"], "reference_rtol = 0.01 is not below the "
     "tightest tolerance it measures, rtol 1e-08"),
    (["compare", "--rtols", "1e-4", "--reference-rtol", "1e-4"], "reference_rtol = 0.0001 "
     "is not below the tightest tolerance it measures, rtol 0.0001"),
]


@pytest.mark.parametrize(("argv", "words"), IGNORED_OPTIONS,
                         ids=[" ".join(a) for a, _ in IGNORED_OPTIONS])
def test_options_that_would_be_ignored_are_refused(tmp_path, capsys, argv, words):
    line = _one_error_line(main([*argv, "--out", str(tmp_path / "o"), "--no-plots"]), capsys)
    assert words in line


def test_fit_refuses_max_nfev_0_before_any_start(tmp_path, capsys):
    data = tmp_path / "record.csv"
    data.write_text("t,R_mid\n" + "".join(f"{0.1 * k:.1f},1.0\n" for k in range(20)))
    line = _one_error_line(main(["fit", str(data), "--max-nfev", "0", "--out",
                                 str(tmp_path / "o")]), capsys)
    assert "max_nfev = 0 is out of range; admissible: integers >= 1" in line


def test_an_ignored_option_from_a_config_file_is_a_warning_and_reset(tmp_path, capsys):
    path = tmp_path / "case.toml"
    path.write_text("eps = 0.5\nt_end = 0.01\nn = 8\n")
    code = main(["run", "--config", str(path), "--out", str(tmp_path / "o"), "--no-plots",
                 "--json"])
    out, err = capsys.readouterr()
    assert code == 0, err
    assert ("eps = 0.5 is an option of --scenario forced, which --scenario relaxation does "
            "not use; it is ignored") in err
    config = tomllib.loads((tmp_path / "o" / "config.toml").read_text())
    assert "eps" not in config and "St" not in config and "dt" not in config


def test_bad_input_through_the_console(tmp_path):
    proc = subprocess.run([sys.executable, "-m", "artery_dae", "run", "--c", "1"],
                          capture_output=True, text=True, cwd=tmp_path)
    assert proc.returncode == 2
    assert proc.stderr.count("\n") == 1 and "Traceback" not in proc.stderr
    assert "c = 1.0" in proc.stderr and "admissible" in proc.stderr


def test_json_run_writes_data_and_figures(tmp_path):
    out = tmp_path / "o"
    proc = subprocess.run(
        [sys.executable, "-m", "artery_dae", "run", "--n", "16", "--t-end", "0.3",
         "--dt-out", "0.01", "--out", str(out), "--json"],
        capture_output=True, text=True,
    )
    assert proc.returncode == 0, proc.stderr
    summary = json.loads(proc.stdout)  # exactly one JSON object on stdout
    for key in ("success", "method", "t_end", "R_mid_final", "Q_left_final", "Q_right_final",
                "max_lambda1", "max_lambda2", "steps", "cpu_s"):
        assert key in summary
    assert summary["success"] is True and summary["method"] == "ida"
    assert summary["t_end"] == pytest.approx(0.3)
    sol = Solution.load(out / "solution.npz")
    assert summary["R_mid_final"] == sol.R_mid[-1]
    assert summary["Q_left_final"] == end_flow_rates(sol)[0][-1]  # the end midpoint's flux
    assert sol.t.size == 31 and sol.R.shape == (31, 17)
    for name in ("R_mid.png", "p_mid.png", "R_spacetime.png", "summary.json"):
        assert (out / name).stat().st_size > 0
    assert json.loads((out / "summary.json").read_text())["steps"] == summary["steps"]
    assert summary["warnings"] == [] and "p_mid_png" in summary["files"]


def test_a_resonant_forced_run_is_warned_about(tmp_path, capsys):
    """At St = St* the transmural pressure at mid-tube swings towards zero: one warning
    line on stderr, and the same text in summary.json."""
    out = tmp_path / "o"
    assert main(["run", "--scenario", "forced", "--St", "6.14", "--eps", "1.5", "--n", "50",
                 "--t-end", "2", "--out", str(out), "--no-plots"]) == 0
    _, err = capsys.readouterr()
    warnings = json.loads((out / "summary.json").read_text())["warnings"]
    assert len(warnings) == 1 and warnings[0].startswith("the transmural pressure falls to p = ")
    assert "below 0.1 p_ref = 1" in warnings[0]
    # Only the package's lines: a progress line joins them when the run lasts over 2 s
    # (a loaded machine).
    assert _own_lines(err) == [f"artery-dae: warning: {warnings[0]}"]


def test_text_summary(tmp_path, capsys):
    assert main(["run", "--n", "8", "--t-end", "0.05", "--out", str(tmp_path), "--no-plots"]) == 0
    out, _ = capsys.readouterr()
    assert "R(L/2) final" in out and "solution.npz" in out
    assert not (tmp_path / "R_mid.png").exists()


def test_the_text_summary_of_a_resistance_outflow_says_where_the_flow_settles(tmp_path,
                                                                             capsys):
    assert main(["run", "--n", "8", "--t-end", "0.05", "--outflow", "resistance", "--r-out",
                 "5", "--out", str(tmp_path), "--no-plots"]) == 0
    out = capsys.readouterr().out.splitlines()
    flow = next(i for i, line in enumerate(out) if "flow rate Q" in line)
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert out[flow].endswith(f"left {summary['Q_left_final']:.6g}, right "
                              f"{summary['Q_right_final']:.6g}")
    assert out[flow + 1] == f"({summary['outflow_note']})"
    assert out[flow + 1].startswith("(resistance outflow: the inviscid through-flow settles "
                                    "towards Q = (p_ref - p_out) / r_out = 0 at the rate")
    assert "not measured" in summary["oscillation_note"] and "admissible" not in "\n".join(out)


def test_solver_failure_saves_the_partial_solution(tmp_path):
    out = tmp_path / "o"
    proc = subprocess.run(
        [sys.executable, "-m", "artery_dae", "run", "--n", "16", "--t-end", "1",
         "--max-steps", "50", "--out", str(out), "--json"],
        capture_output=True, text=True,
    )
    assert proc.returncode == 1
    assert "Traceback" not in proc.stderr and "partial solution saved" in proc.stderr
    summary = json.loads(proc.stdout)
    assert summary["success"] is False and "max_steps" in summary["message"]
    part = Solution.load(out / "partial_solution.npz")
    assert not part.success and np.all(np.isfinite(part.R))
    # t_end is the requested end; the partial solution's last output is said apart.
    assert summary["t_end"] == 1.0 and summary["t_last_output"] == part.t[-1] < 1.0
    assert part.t[-1] <= summary["t_reached"] < 1.0
    assert not (out / "solution.npz").exists()


def test_trapezoid_run_says_which_method_ran(tmp_path):
    out = tmp_path / "o"
    proc = subprocess.run(
        [sys.executable, "-m", "artery_dae", "run", "--method", "trapezoid", "--dt", "1e-3",
         "--n", "16", "--t-end", "0.2", "--out", str(out), "--json"],
        capture_output=True, text=True,
    )
    assert proc.returncode == 0, proc.stderr
    summary = json.loads(proc.stdout)
    assert summary["method"] == "trapezoid" and summary["steps"] == 200
    sol = Solution.load(out / "solution.npz")
    assert sol.method == "trapezoid" and sol.options["dt"] == 1e-3


def test_modes_json(capsys):
    assert main(["modes", "--c", "50", "--gamma", "2", "--n", "40", "--json"]) == 0
    result = json.loads(capsys.readouterr().out)
    assert result["St_star"] == pytest.approx(6.13, rel=0.01)
    assert 1.0 < result["decay_rate"] < 1.5
    assert len(result["modes"]) > 5


def test_a_reader_that_leaves_early_gets_no_traceback():
    """``artery-dae modes | head -1``: the pipe closes while the table is printed."""
    proc = subprocess.Popen([sys.executable, "-m", "artery_dae", "modes", "--n", "16"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    proc.stdout.close()
    with proc.stderr:
        err = proc.stderr.read().decode()
    proc.wait()
    assert "Traceback" not in err and "BrokenPipe" not in err


@pytest.mark.parametrize(("argv", "key", "value"), [
    (["--wall", "linear"], "wall", "linear"),
    (["--outflow", "resistance", "--r-out", "5", "--p-out", "9.5"], "outflow", "resistance"),
])
def test_the_wall_law_and_the_outflow_from_the_command_line(tmp_path, capsys, argv, key, value):
    out = tmp_path / "o"
    assert main(["run", *argv, "--n", "8", "--t-end", "0.05", "--no-plots", "--json",
                 "--out", str(out)]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary[key] == value
    sol = Solution.load(out / "solution.npz")
    assert (sol.physics.wall, sol.scenario.outflow) == (
        ("linear", "pressure") if key == "wall" else ("exponential", "resistance"))
    if key == "outflow":
        assert sol.scenario.r_out == 5.0 and sol.p[0, -1] != 10.0


def test_a_resistance_without_its_value_is_one_line(tmp_path, capsys):
    line = _one_error_line(main(["run", "--outflow", "resistance", "--out", str(tmp_path)]),
                           capsys)
    assert "r_out = None is not set" in line


SENS_CASE = ["--n", "16", "--t-end", "0.2", "--c", "30", "--gamma", "3", "--no-plots"]


def test_a_run_with_sensitivities_saves_and_summarises_them(tmp_path, capsys):
    first, second = tmp_path / "first", tmp_path / "second"
    assert main(["run", *SENS_CASE, "--sensitivities", "c", "gamma", "--json",
                 "--out", str(first)]) == 0
    summary = json.loads(capsys.readouterr().out)
    sol = Solution.load(first / "solution.npz")
    # The flag reaches the run: the library's own run with the same names gives the same.
    expected = build_run(RunSpec(n=16, t_end=0.2, c=30.0, gamma=3.0)).solve(
        sensitivities=("c", "gamma"))
    assert list(sol.sensitivities) == ["c", "gamma"]
    for param in ("c", "gamma"):
        for field in ("u", "R", "S", "p", "u_midpoints"):
            np.testing.assert_array_equal(sol.sensitivity(param, field),
                                          expected.sensitivity(param, field))
    sens = summary["sensitivities"]
    assert sens["names"] == ["c", "gamma"]
    for param in ("c", "gamma"):
        assert sens["max_abs_dR_mid"][param] == np.abs(sol.sensitivity(param, "R_mid")).max()
        assert sens["max_abs_dp_mid"][param] == np.abs(sol.sensitivity(param, "p_mid")).max()
        assert sens["max_abs_dR_mid"][param] > 0 and sens["max_abs_dp_mid"][param] > 0
    assert json.loads((first / "summary.json").read_text())["sensitivities"] == sens
    # config.toml records them, and rerunning it gives the same summary.
    assert tomllib.loads((first / "config.toml").read_text())["sensitivities"] == [
        "c", "gamma"]
    assert main(["run", "--config", str(first / "config.toml"), "--json",
                 "--out", str(second)]) == 0
    again = json.loads(capsys.readouterr().out)
    assert again["sensitivities"] == sens and again["R_mid_final"] == summary["R_mid_final"]


def test_a_run_without_sensitivities_has_no_such_entry(tmp_path, capsys):
    assert main(["run", *SENS_CASE, "--json", "--out", str(tmp_path)]) == 0
    assert "sensitivities" not in json.loads(capsys.readouterr().out)
    assert Solution.load(tmp_path / "solution.npz").sensitivities is None
    assert "sensitivities" not in tomllib.loads((tmp_path / "config.toml").read_text())


def test_a_forced_trapezoid_run_with_sensitivities_in_the_text_summary(tmp_path, capsys):
    assert main(["run", "--n", "12", "--t-end", "0.2", "--method", "trapezoid", "--dt",
                 "2e-3", "--scenario", "forced", "--St", "2", "--eps", "0.5",
                 "--sensitivities", "eps", "St", "--no-plots", "--out", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    sol = Solution.load(tmp_path / "solution.npz")
    assert list(sol.sensitivities) == ["eps", "St"] and sol.method == "trapezoid"
    line = next(ln for ln in out.splitlines() if ln.startswith("sensitivities at x = L/2"))
    d = {k: np.abs(sol.sensitivity(k, q)).max() for k, q in (("eps", "R_mid"),
                                                              ("St", "p_mid"))}
    assert f"|dR/deps| {d['eps']:.4g}," in line and f"|dp/dSt| {d['St']:.4g}" in line


@pytest.mark.parametrize(("argv", "words"), [
    (["--sensitivities", "mu"], "argument --sensitivities: invalid choice: 'mu'"),
    (["--sensitivities"], "argument --sensitivities: expected at least one argument"),
    (["--sensitivities", "eps"], "sensitivities: 'eps' does not enter a relaxation run"),
    (["--sensitivities", "c", "St"], "sensitivities: 'St' does not enter a relaxation run"),
    (["--gamma", "0", "--sensitivities", "gamma"], "'gamma' at gamma = 0 is refused"),
    (["--sensitivities", "c", "c"], "sensitivities = ('c', 'c') repeats a name"),
    (["--sensitivities", "c", "gamma", "--target-error", "1e-4"],
     "--sensitivities c gamma with --target-error, which chooses n and rtol for R, not for "
     "its sensitivities; admissible: leave out --sensitivities, or --target-error"),
])
def test_bad_sensitivities_are_one_line_and_exit_2(tmp_path, capsys, argv, words):
    out = tmp_path / "o"
    line = _one_error_line(main(["run", *argv, "--out", str(out)]), capsys)
    assert words in line
    assert not out.exists()


@pytest.mark.parametrize("command", [["converge"], ["compare"], ["fit", "data.csv"]])
def test_the_studies_refuse_sensitivities(tmp_path, capsys, command):
    line = _one_error_line(main([*command, "--sensitivities", "c", "--out",
                                 str(tmp_path / "o")]), capsys)
    assert line == (f"artery-dae: error: sensitivities = ['c'] is an option of artery-dae run "
                    f"only; {command[0]} saves no solution to carry them; admissible: leave "
                    "out --sensitivities, or artery-dae run --sensitivities")
    assert not (tmp_path / "o").exists()


def test_sensitivities_from_a_config_file_are_only_a_warning_for_a_study(capsys):
    args = argparse.Namespace(sensitivities=["c"], target_error=None, target_layouts=None,
                              given=set(),
                              command="compare", config="case.toml")
    refuse_run_only(args)
    assert capsys.readouterr().err == (
        "artery-dae: warning: config file case.toml: sensitivities = ['c'] is an option of "
        "artery-dae run only; compare saves no solution to carry them; they are ignored\n")
    refuse_run_only(argparse.Namespace(**{**vars(args), "sensitivities": None}))
    assert capsys.readouterr().err == ""
