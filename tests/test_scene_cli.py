"""``artery-dae scenes`` and ``artery-dae run --scene`` (issue 22): the listing, a short
run's files in physical units, bad scene files and refused flags as one line, exit 2."""

from __future__ import annotations

import csv
import json
import re

import pytest
from test_cli import _one_error_line

import artery_dae as ad
from artery_dae.cli import main
from artery_dae.scenes.scene import BUILTIN, builtin_path


def test_scenes_lists_the_builtin_scenes_one_line_each(capsys):
    assert main(["scenes"]) == 0
    lines = capsys.readouterr().out.strip().splitlines()
    assert [line.split()[0] for line in lines] == list(BUILTIN)
    assert all(ad.load_scene(name).title in line for name, line in zip(BUILTIN, lines,
                                                                       strict=True))


def test_run_scene_writes_the_scenes_files_and_the_flags_override_it(tmp_path, capsys):
    out = tmp_path / "o"
    code = main(["run", "--scene", "single-pulse", "--n", "100", "--t-end", "20",
                 "--out", str(out), "--json"])
    assert code == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["scene"] == "single-pulse" and summary["units"]["pressure"] == "Pa"
    names = {p.name for p in out.iterdir()}
    assert {"probes.csv", "summary.json", "fields.nc", "last_cycle.png", "inflow.csv",
            "scene.toml"} <= names
    assert (out / "scene.toml").read_text() == builtin_path("single-pulse").read_text()
    with (out / "probes.csv").open() as f:
        rows = list(csv.reader(f))
    assert rows[0][:2] == ["t_s", "P_in_Pa"]
    # --t-end 20 (model units) replaced the scene's 1.5 s: 20 R0 / U0 in seconds.
    t_end_s = ad.load_scene("single-pulse").to_si(20.0, "time")
    assert float(rows[-1][0]) == pytest.approx(t_end_s, rel=1e-9)


def test_a_scene_through_the_library_is_the_same_run(tmp_path):
    scene = ad.load_scene("single-pulse")
    run = ad.simulate(scene, n=100, t_end=20.0)
    assert run.solution.grid.n == 100 and run.solution.t[-1] == pytest.approx(20.0)
    with pytest.raises(ValueError, match="positional arguments after a scene"):
        ad.simulate(scene, None)


def _scene_file(tmp_path, edit) -> str:
    path = tmp_path / "scene.toml"
    path.write_text(edit(builtin_path("carotid").read_text()))
    return str(path)


def _line(key: str, value: str):
    return lambda text: re.sub(rf"(?m)^{key} = .*$", f"{key} = {value}", text, count=1)


def _table(rows: str, period: str):
    def edit(text: str) -> str:
        text = text.replace('kind = "fourier"', 'kind = "table"\nfile = "q.csv"\n'
                            't_unit = "s"\nQ_unit = "ml/s"')
        text = re.sub(r'(?m)^series = .*\n', "", text)
        return _line("period", period)(text)
    return edit, rows


BAD_SCENES = [
    ("radius", _line("radius", '"3 kg"'), None, "vessel.radius = '3 kg' has the dimension"),
    ("missing", lambda t: re.sub(r"(?m)^youngs_modulus = .*\n", "", t), None,
     "vessel.youngs_modulus is missing"),
    ("negative length", _line("length", '"-126 mm"'), None,
     "vessel.length = '-126 mm' is not positive"),
    ("t not increasing", *_table("0,5\n0.5,10\n0.5,6\n", '"1.1 s"'),
     "t does not increase at row 3"),
    ("short period", *_table("0,5\n0.5,10\n1.0,6\n", '"0.9 s"'),
     "inflow.period = '0.9 s' is shorter than the table"),
]


@pytest.mark.parametrize("edit, rows, words", [b[1:] for b in BAD_SCENES],
                         ids=[b[0] for b in BAD_SCENES])
def test_a_bad_scene_file_is_one_line_and_exit_2(edit, rows, words, tmp_path, capsys):
    if rows is not None:
        (tmp_path / "q.csv").write_text("t,Q\n" + rows)
    out = tmp_path / "o"
    line = _one_error_line(main(["run", "--scene", _scene_file(tmp_path, edit),
                                 "--out", str(out)]), capsys)
    assert words in line
    assert not out.exists()  # nothing written for a refused scene


@pytest.mark.parametrize("argv, words", [
    (["--scene", "carotid", "--t-end", "5"], "t_end = 5.0 with the periodic scene"),
    (["--scene", "carotid", "--dt-out", "0.5"], "dt_out = 0.5 with the periodic scene"),
    (["--scene", "carotid", "--target-error", "-1"], "target_error = -1.0 is out of range"),
    (["--scene", "carotid", "--target-error", "0.1", "--n", "100"],
     "n = 100 with target_error"),
    (["--scene", "single-pulse", "--target-error", "0.1"], "which has no period"),
    (["--scene", "carotid", "--sensitivities", "r1"], "is not an option of a scene's run"),
    (["--scene", "nowhere"], "scene = 'nowhere' cannot be read"),
    (["--scene", "carotid", "--n", "7"], "n = 7 is odd"),
])
def test_refused_scene_runs_are_one_line_and_exit_2(argv, words, tmp_path, capsys):
    out = tmp_path / "o"
    line = _one_error_line(main(["run", *argv, "--out", str(out)]), capsys)
    assert words in line
    assert not out.exists()


def test_a_scene_and_a_config_file_are_refused_together(tmp_path, capsys):
    config = tmp_path / "c.toml"
    config.write_text("n = 100\n")
    line = _one_error_line(main(["run", "--scene", "carotid", "--config", str(config),
                                 "--out", str(tmp_path / "o")]), capsys)
    assert "--config or --scene" in line


def test_run_scene_to_a_target_error_reports_its_estimate(tmp_path, capsys):
    """The membrane carotid to 0.5 mmHg: pilots at n = 50 and 100, then the chosen run."""
    out = tmp_path / "o"
    assert main(["run", "--scene", "carotid-membrane", "--target-error", "0.5",
                 "--out", str(out), "--json", "--no-plots"]) == 0
    est = json.loads(capsys.readouterr().out)["target_error"]
    assert est["target"] == 0.5 and est["unit"] == "mmHg" and est["met"]
    parts = est["parts"]
    assert all(0 <= v <= 0.5 / 3 for v in parts.values())
    assert est["estimate"] == pytest.approx(sum(parts.values()))
    assert est["chosen"]["n"] >= est["pilot"]["n"] == 50
    assert json.loads((out / "summary.json").read_text())["target_error"] == est
