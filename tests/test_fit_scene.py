"""Records in physical units and the fit of a scene's Windkessel (issue 22)."""

from __future__ import annotations

import json
import tempfile

import numpy as np
import pytest

from artery_dae.cli import main
from artery_dae.fitting.physical import (
    is_physical,
    read_physical_record,
    split_unit,
    write_physical_record,
)
from artery_dae.fitting.record import Record
from artery_dae.fitting.scene_fit import fit_scene, physical_estimates
from artery_dae.run import build_run
from artery_dae.scenes.scene import load_scene

MMHG = 133.322387415  # Pa
#: The fit's grid: coarse, for speed. The record is made on the same grid and tolerances,
#: so a noiseless record is the model at the true values up to IDA's rtol 1e-6 and the
#: CSV's 17 digits: the estimates may differ from the truth by the solver's error only
#: (measured: r2 +9e-8, C -1.2e-6 relative, correlation 0.78), so 1e-3 leaves a factor
#: ~1000 of margin yet fails on a wrong unit or scale (a factor of 133 or 1e6).
N = 40
TOL = 1e-3


def test_split_unit_and_is_physical():
    assert split_unit("P_mid [mmHg]") == ("P_mid", "mmHg")
    assert split_unit(" t[ms] ") == ("t", "ms")
    assert split_unit("p_mid") == ("p_mid", None)
    assert is_physical(["t [s]", "P_mid [mmHg]"]) and not is_physical(["t", "p_mid"])


def test_read_physical_record_converts_each_column_with_the_scaling(tmp_path):
    scaling = load_scene("carotid").scaling
    path = tmp_path / "r.csv"
    t_ms = np.linspace(0.0, 70.0, 8)
    path.write_text("t [ms],P_mid [kPa],R_mid [mm],note\n" + "".join(
        f"{t},{11.0 + 0.1 * k},{3.0 + 0.01 * k},x\n" for k, t in enumerate(t_ms)))
    rec = read_physical_record(path, scaling)
    k = np.arange(8)
    # Independent arithmetic: the scales of docs/units.md.
    np.testing.assert_allclose(rec.t, t_ms * 1e-3 * scaling.U0 / scaling.R0, rtol=1e-12)
    np.testing.assert_allclose(rec.series["p_mid"], (11.0 + 0.1 * k) * 1e3
                               / (scaling.rho * scaling.U0**2), rtol=1e-12)
    np.testing.assert_allclose(rec.series["R_mid"], (3.0 + 0.01 * k) * 1e-3 / scaling.R0,
                               rtol=1e-12)


@pytest.mark.parametrize("header, message", [
    ("t,P_mid [mmHg]", "column 't'"),
    ("t [s],P_mid", "column 'P_mid'"),
    ("t [s],P_mid [mm]", "P_mid [mm]"),
    ("t [s],Q [ml/s]", "no a series column"),
])
def test_read_physical_record_refuses_bad_columns(tmp_path, header, message):
    path = tmp_path / "r.csv"
    path.write_text(header + "\n" + "".join(f"{k},{80 + k}\n" for k in range(8)))
    with pytest.raises(ValueError, match=message.replace("[", r"\[").replace("]", r"\]")):
        read_physical_record(path, load_scene("carotid").scaling)


def test_physical_record_round_trip(tmp_path):
    scaling = load_scene("carotid").scaling
    rec = Record(np.linspace(0, 7, 8), {"p_mid": np.linspace(10, 12, 8),
                                        "R_mid": np.linspace(1, 1.1, 8)})
    path = write_physical_record(rec, tmp_path / "r.csv", scaling)
    assert path.read_text().splitlines()[0] == "t [s],P_mid [mmHg],R_mid [mm]"
    back = read_physical_record(path, scaling)
    np.testing.assert_allclose(back.t, rec.t, rtol=1e-14, atol=1e-14)
    for k in rec.series:
        np.testing.assert_allclose(back.series[k], rec.series[k], rtol=1e-14)


@pytest.fixture(scope="module")
def record_file(tmp_path_factory):
    """A 150-model-unit (0.44 s, beyond one R2 C = 0.33 s) midpoint pressure record of
    the carotid-membrane scene from its start, written in mmHg and s."""
    scene = load_scene("carotid-membrane")
    with tempfile.TemporaryDirectory() as tmp:
        sol = build_run(scene.run_spec(tmp).replace(n=N, t_end=150.0, dt_out=1.5)).solve()
    path = tmp_path_factory.mktemp("fit_scene") / "record.csv"
    return write_physical_record(Record(sol.t, {"p_mid": sol.p_mid}), path, scene.scaling)


def test_fit_scene_recovers_the_windkessel_in_physical_units(record_file):
    scene = load_scene("carotid-membrane")
    true = {"r2": scene.fields["r2"], "compliance": scene.fields["compliance"]}
    start = {"r2": 1.3 * true["r2"], "compliance": 0.75 * true["compliance"]}
    done = fit_scene(record_file, scene, ["r2", "compliance"], changes={"n": N},
                     starts=[start], state="start")
    assert done.state == "start"
    for p, v in true.items():
        assert done.result.estimates[p] == pytest.approx(v, rel=TOL)
    # Back in the scene file's units (its R2, C in SI) and the clinical ones.
    assert done.physical["r2"]["si"] == pytest.approx(scene.physical["outflow.R2"], rel=TOL)
    assert done.physical["compliance"]["si"] == pytest.approx(scene.physical["outflow.C"],
                                                              rel=TOL)
    assert done.physical["r2"]["clinical"] == pytest.approx(
        scene.physical["outflow.R2"] * 1e-6 / MMHG, rel=TOL)
    assert done.physical["compliance"]["clinical"] == pytest.approx(
        scene.physical["outflow.C"] * 1e6 * MMHG, rel=TOL)
    assert physical_estimates(done.result, scene) == done.physical
    assert any("mmHg s/ml" in line for line in done.summary_lines())


def test_fit_scene_refuses_a_nondimensional_scene(record_file):
    with pytest.raises(ValueError, match="nondimensional"):
        fit_scene(record_file, load_scene("pontrelli"), ["r2"])


def test_cli_fit_scene(record_file, tmp_path, capsys):
    code = main(["fit", str(record_file), "--scene", "carotid-membrane", "--params", "r2",
                 "compliance", "--n", str(N), "--starts", "r2=60,compliance=1.8",
                 "--state", "start",
                 "--no-plots", "--json", "--out", str(tmp_path / "o")])
    assert code == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["scene"] == "carotid-membrane"
    assert doc["physical"]["r2"]["si"] == pytest.approx(1.8697e9, rel=TOL)
    assert doc["physical"]["compliance"]["clinical_unit"] == "ml/mmHg"


def test_cli_fit_scene_bad_record_is_one_line_and_exit_2(record_file, tmp_path, capsys):
    bad = tmp_path / "bad.csv"
    text = record_file.read_text()
    bad.write_text(text.replace("P_mid [mmHg]", "P_mid", 1))
    code = main(["fit", str(bad), "--scene", "carotid-membrane", "--params", "r2",
                 "--state", "start", "--out", str(tmp_path / "o")])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1
    assert err[0].startswith("artery-dae: error: column 'P_mid'")
