"""Fitting a scene's Windkessel to a record of its periodic state (issue 22, item 7)."""

from __future__ import annotations

import json

import numpy as np
import pytest

from artery_dae.cli import main
from artery_dae.fitting.parameters import Coordinates
from artery_dae.fitting.periodic import PeriodicEvaluation, record_phases
from artery_dae.fitting.physical import write_physical_record
from artery_dae.fitting.record import Record
from artery_dae.fitting.scene_fit import check_level, fit_scene, record_state
from artery_dae.scenes.cycles import run_cycles
from artery_dae.scenes.scene import load_scene

#: A coarse carotid for speed (0.2 s CPU a cycle): the record is made on the same grid
#: and tolerances, so the fit may miss the truth by the periodic state's tolerance and
#: IDA's error only.
FAST = {"n": 4, "rtol": 1e-6, "atol": 1e-8}
#: Cycle-to-cycle change of the test's periodic state (IDA's floor at rtol 1e-6, n = 4,
#: is 1e-5): 6 cycles from the charged start.
TOLERANCE = 1e-4
#: The truth: r2 +20 %, compliance -15 % from the scene's values (the fit's start).
CHANGE = {"r2": 1.2, "compliance": 0.85}
SAMPLES = 40


@pytest.fixture(scope="module")
def carotid():
    return load_scene("carotid")


def test_record_phases_take_the_times_modulo_the_period():
    T = 10.0
    phases, index = record_phases(np.array([0.0, 2.5, 5.0, 10.0, 12.5, 17.5 + 1e-13]), T)
    np.testing.assert_allclose(phases, [0.0, 2.5, 5.0, 7.5, 10.0])
    np.testing.assert_array_equal(index, [0, 1, 2, 0, 1, 3])
    # A record starting inside a cycle gets phase 0 added (the cycle's start).
    phases, index = record_phases(np.array([1.0, 4.0]), T)
    np.testing.assert_allclose(phases, [0.0, 1.0, 4.0, 10.0])
    np.testing.assert_array_equal(index, [1, 2])


@pytest.mark.parametrize("t, message", [
    ([-1.0, 5.0], r"starts at t = -1 .*admissible: t >= 0"),
    ([0.0, 600.0], r"ends at t = 600, 60 periods .*admissible: 0 <= t <= 500"),
    ([0.0, 0.5], r"0\.05 of a period .*admissible: a span of at least 0\.1 period"),
])
def test_record_phases_refuse_times_beyond_the_admissible(t, message):
    with pytest.raises(ValueError, match=message):
        record_phases(np.array(t), 10.0)


def test_run_cycles_outputs_at_given_phases_and_restarts_from_a_state(carotid, tmp_path):
    spec = carotid.run_spec(tmp_path).replace(**FAST)
    T = carotid.cycles.period
    phases = np.array([0.0, 0.1, 0.37, 0.9, 1.0]) * T
    first = run_cycles(spec, T, count=3, phases=phases, mean_flow=carotid.inflow.mean)
    np.testing.assert_allclose(first.solution.t[-5:], 2 * T + phases, rtol=1e-12)
    again = run_cycles(spec, T, count=1, phases=phases, initial=first.final_state)
    four = run_cycles(spec, T, count=4, phases=phases, mean_flow=carotid.inflow.mean)
    # One cycle from the third's end state is the fourth cycle (up to the restart's
    # consistent start); the third and fourth differ by the approach to periodicity.
    gap = np.max(np.abs(four.solution.p_mid[-5:] - first.solution.p_mid[-5:]))
    same = np.max(np.abs(again.solution.p_mid[-5:] - four.solution.p_mid[-5:]))
    assert same < 1e-3 * gap
    with pytest.raises(ValueError, match="phases"):
        run_cycles(spec, T, count=1, phases=phases[1:])


@pytest.fixture(scope="module")
def periodic_record(carotid, tmp_path_factory):
    """1.5 cycles of the periodic midpoint pressure at the truth (FAST grid), in mmHg."""
    folder = tmp_path_factory.mktemp("fit_periodic")
    true = {p: carotid.fields[p] * k for p, k in CHANGE.items()}
    spec = carotid.run_spec(folder).replace(**FAST, **true)
    T = carotid.cycles.period
    run = run_cycles(spec, T, tolerance=TOLERANCE / 3, samples=SAMPLES,
                     mean_flow=carotid.inflow.mean)
    last = run.solution.p_mid[-SAMPLES - 1:-1]
    p = np.concatenate([last, last[:SAMPLES // 2]])
    rec = Record(T * np.arange(p.size) / SAMPLES, {"p_mid": p})
    return write_physical_record(rec, folder / "record.csv", carotid.scaling), true


def test_fit_scene_recovers_the_windkessel_from_the_periodic_state(carotid,
                                                                   periodic_record):
    path, true = periodic_record
    done = fit_scene(path, carotid, list(CHANGE), changes=FAST, tolerance=TOLERANCE)
    assert done.state == "periodic" and done.cycles["periodic"]
    # Measured: r2 -1.3e-6, C +1.1e-5 relative; from the start's 17 % and 18 % away.
    for p, v in true.items():
        assert done.result.estimates[p] == pytest.approx(v, rel=1e-3)
    assert any("periodic state" in line for line in done.summary_lines())


def test_a_record_of_the_periodic_state_is_the_default_for_a_periodic_scene(carotid):
    assert record_state(carotid, None) == "periodic"
    assert record_state(load_scene("single-pulse"), None) == "start"
    with pytest.raises(ValueError, match="no period"):
        record_state(load_scene("single-pulse"), "periodic")
    with pytest.raises(ValueError, match="state = 'cycle' is not known"):
        record_state(carotid, "cycle")


def test_the_periodic_model_refuses_sensitivities(carotid, tmp_path):
    spec = carotid.run_spec(tmp_path).replace(**FAST)
    rec = Record(np.linspace(0.0, 300.0, 10), {"p_mid": np.full(10, 12.0)})
    with pytest.raises(ValueError, match="jacobian = 'sensitivities' .*admissible: 'fd'"):
        PeriodicEvaluation(spec, rec, Coordinates.of(["r2"], spec, None), "sensitivities",
                           period=carotid.cycles.period)


def test_check_level_refuses_a_record_in_other_units(carotid, tmp_path):
    spec = carotid.run_spec(tmp_path)
    mean = (spec.r1 + spec.r2) * carotid.inflow.mean  # 12.6: 103 mmHg
    check_level(Record(np.arange(8.0), {"p_mid": np.full(8, mean)}), spec,
                carotid.inflow.mean)
    with pytest.raises(ValueError, match=r"p_mid of the record has mean .*7\.5 times"):
        check_level(Record(np.arange(8.0), {"p_mid": np.full(8, 7.5 * mean)}), spec,
                    carotid.inflow.mean)


def _cli_error(args, capsys) -> str:
    code = main(args)
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1
    return err[0]


def test_cli_refuses_a_record_in_kpa_labelled_mmhg(periodic_record, tmp_path, capsys):
    path, _ = periodic_record
    bad = tmp_path / "kpa.csv"
    bad.write_text(path.read_text().replace("P_mid [mmHg]", "P_mid [kPa]", 1))
    err = _cli_error(["fit", str(bad), "--scene", "carotid", "--params", "r2",
                      "--out", str(tmp_path / "o")], capsys)
    assert err.startswith("artery-dae: error: p_mid of the record in ")
    assert "times the Windkessel's mean pressure" in err


def test_cli_refuses_times_in_ms_under_a_header_in_s(periodic_record, tmp_path, capsys):
    path, _ = periodic_record
    lines = path.read_text().splitlines()
    rows = [f"{1e3 * float(a)!r},{b}" for a, b in (r.split(",") for r in lines[1:])]
    bad = tmp_path / "ms.csv"
    bad.write_text("\n".join([lines[0]] + rows) + "\n")
    err = _cli_error(["fit", str(bad), "--scene", "carotid", "--params", "r2",
                      "--out", str(tmp_path / "o")], capsys)
    assert "periods of" in err and "admissible: 0 <= t <=" in err


def test_cli_state_needs_a_scene(periodic_record, tmp_path, capsys):
    path, _ = periodic_record
    err = _cli_error(["fit", str(path), "--state", "start", "--out", str(tmp_path / "o")],
                     capsys)
    assert "without --scene" in err


def test_cli_passes_the_periodic_options_to_the_fit(periodic_record, tmp_path, capsys):
    path, true = periodic_record
    # One evaluation (the recovery is the library test's): the options' plumbing.
    code = main(["fit", str(path), "--scene", "carotid", "--params", "r2", "--n", "4",
                 "--rtol", "1e-6", "--atol", "1e-8", "--cycle-tolerance", str(TOLERANCE),
                 "--max-nfev", "1", "--no-plots", "--json", "--out", str(tmp_path / "o")])
    assert code == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["state"] == "periodic" and doc["jacobian"] == "fd"
    assert doc["cycles"]["tolerance"] == TOLERANCE and doc["cycles"]["periodic"]
    assert doc["spec"]["n"] == 4 and doc["spec"]["rtol"] == 1e-6
    assert doc["physical"]["r2"]["clinical_unit"] == "mmHg s/ml"
