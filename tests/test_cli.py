import json
import subprocess
import sys

import numpy as np
import pytest

from artery_dae import Solution
from artery_dae.cli import main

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
    assert summary["Q_left_final"] == sol.flow_rate[-1, 0]
    assert sol.t.size == 31 and sol.R.shape == (31, 17)
    for name in ("R_mid.png", "R_spacetime.png", "summary.json"):
        assert (out / name).stat().st_size > 0
    assert json.loads((out / "summary.json").read_text())["steps"] == summary["steps"]


def test_text_summary(tmp_path, capsys):
    assert main(["run", "--n", "8", "--t-end", "0.05", "--out", str(tmp_path), "--no-plots"]) == 0
    out, _ = capsys.readouterr()
    assert "R(L/2) final" in out and "solution.npz" in out
    assert not (tmp_path / "R_mid.png").exists()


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
