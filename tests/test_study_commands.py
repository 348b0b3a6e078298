"""``artery-dae converge`` and ``artery-dae compare``: --json output, the files, --config."""

import csv
import json

from artery_dae.cli import QUANTITY_NAMES, main
from artery_dae.studies import QUANTITIES, read_points


def test_the_cli_knows_every_quantity():
    assert QUANTITY_NAMES == tuple(QUANTITIES)


def test_converge_command_json_and_files(tmp_path, capsys):
    config = tmp_path / "case.toml"
    config.write_text("c = 20.0\ngamma = 3.0\nt_end = 0.5\n")
    out = tmp_path / "conv"
    code = main(["converge", "--config", str(config), "--quantity", "R_mid", "R_final",
                 "--grids", "20", "40", "80", "--json", "--out", str(out)])
    assert code == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["spec"]["c"] == 20.0 and doc["spec"]["t_end"] == 0.5
    assert abs(doc["quantities"]["R_mid"]["orders"][0] - 2.0) < 0.25
    with open(out / "convergence.csv", newline="") as fh:
        rows = list(csv.DictReader(fh))
    assert len(rows) == 6 and rows[2]["quantity"] == "R_mid" and float(rows[2]["order"]) > 1.7
    assert (out / "convergence.png").stat().st_size > 1000
    assert json.loads((out / "convergence.json").read_text())["levels"] == [20, 40, 80]


def test_converge_command_refuses_bad_grids(tmp_path, capsys):
    code = main(["converge", "--grids", "40", "20", "--out", str(tmp_path / "x")])
    assert code == 2
    assert "grids = [40, 20] is not refining" in capsys.readouterr().err


def test_compare_command_json_and_files(tmp_path, capsys):
    out = tmp_path / "cmp"
    code = main(["compare", "--n", "20", "--t-end", "0.2", "--rtols", "1e-3", "1e-4",
                 "--max-orders", "5", "--dts", "0.01", "0.005", "--json", "--out",
                 str(out)])
    assert code == 0
    doc = json.loads(capsys.readouterr().out)
    families = [p["family"] for p in doc["points"]]
    assert families == ["IDA order 5"] * 2 + ["trapezoid"] * 2
    assert all(p["status"] == "ok" and p["final_error"] > 0 for p in doc["points"])
    assert doc["reference"]["rtol"] == 1e-10
    assert len(read_points(out / "work_precision.csv")) == 4
    assert (out / "work_precision.png").stat().st_size > 1000


def test_compare_command_leads_with_the_max_and_l2_errors(tmp_path, capsys):
    code = main(["compare", "--n", "20", "--t-end", "0.2", "--rtols", "1e-3",
                 "--max-orders", "5", "--dts", "0.01", "--out", str(tmp_path / "cmp")])
    assert code == 0
    captured = capsys.readouterr()
    lines = [x for x in captured.err.splitlines() if x.startswith(("IDA", "trapezoid"))]
    assert len(lines) == 2
    for line in lines:
        assert line.index("max_t R(L/2) error") < line.index("L2 error") < line.index(
            "final error"), line
    header = next(x for x in captured.out.splitlines() if x.startswith("method"))
    assert header.split()[4:] == ["max_t", "R(L/2)", "err", "L2", "error", "final", "error"]
    doc = json.loads((tmp_path / "cmp" / "work_precision.json").read_text())
    row = next(x for x in captured.out.splitlines() if x.startswith("trapezoid"))
    trapezoid = doc["points"][-1]
    assert row.split()[4:] == [f"{trapezoid[k]:.4g}" for k in ("mid_error", "l2_error",
                                                                "final_error")]
