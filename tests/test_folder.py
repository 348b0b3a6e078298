"""A folder used again holds one run's files: the earlier run's are removed first (only
those the package writes)."""

import json

import pytest

from artery_dae import plots
from artery_dae.cli import main
from artery_dae.folder import COMMAND_FILES, clear_earlier_outputs

SHORT = ["--n", "8", "--t-end", "0.2"]


def _files(folder):
    return {p.name for p in folder.iterdir()}


def test_a_no_plots_run_into_a_used_folder_leaves_no_file_of_the_first(tmp_path, capsys):
    out = tmp_path / "o"
    assert main(["run", *SHORT, "--out", str(out)]) == 0
    first = _files(out)
    assert {"R_mid.png", "p_mid.png", "R_spacetime.png", "solution.npz"} <= first
    (out / "notes.txt").write_text("mine")  # not the package's: kept
    assert main(["run", *SHORT, "--no-plots", "--c", "60", "--out", str(out)]) == 0
    assert _files(out) == {"solution.npz", "summary.json", "run.json", "config.toml",
                           "notes.txt"}
    assert json.loads((out / "summary.json").read_text())["files"]["solution"].endswith(
        "solution.npz")
    assert (out / "notes.txt").read_text() == "mine"


def test_a_failed_run_into_a_used_folder_leaves_no_solution_of_the_first(tmp_path, capsys):
    out = tmp_path / "o"
    assert main(["run", *SHORT, "--no-plots", "--out", str(out)]) == 0
    assert main(["run", "--n", "16", "--t-end", "1", "--max-steps", "50", "--no-plots",
                 "--out", str(out)]) == 1
    assert "solution.npz" not in _files(out) and "partial_solution.npz" in _files(out)


def test_the_names_cover_every_file_a_run_writes(tmp_path, capsys):
    assert {name for name, _ in plots.RUN_FIGURES.values()} <= set(COMMAND_FILES["run"])
    out = tmp_path / "o"
    assert main(["run", *SHORT, "--out", str(out)]) == 0
    assert _files(out) <= set(COMMAND_FILES["run"])


def test_clear_earlier_outputs_removes_only_the_commands_files(tmp_path):
    for name in ("fit.json", "fit.png", "solution.npz", "data.csv"):
        (tmp_path / name).write_text("x")
    removed = clear_earlier_outputs(tmp_path, "fit")
    assert sorted(p.name for p in removed) == ["fit.json", "fit.png"]
    assert _files(tmp_path) == {"solution.npz", "data.csv"}
    with pytest.raises(ValueError, match="command = 'fly' is not known; admissible: run"):
        clear_earlier_outputs(tmp_path, "fly")


def test_the_config_comment_says_where_a_rerun_writes(tmp_path, capsys):
    out = tmp_path / "o"
    assert main(["run", *SHORT, "--no-plots", "--out", str(out)]) == 0
    text = (out / "config.toml").read_text()
    assert f"--config {out / 'config.toml'} --out NEW_FOLDER" in text
    assert f"without --out the rerun writes into {out}, replacing this run's files" in text
