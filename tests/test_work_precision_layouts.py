"""Work-precision of both layouts on one chart (issue 23, build item 4): the methods take
a layout, the reference is finer in space, and the points say their layout."""

from __future__ import annotations

import json

import numpy as np
import pytest

from artery_dae import RunSpec, cli
from artery_dae.studies import Method, default_methods, plot_work_precision, work_precision

CASE = RunSpec(c=20.0, gamma=3.0, n=20, t_end=0.2, dt_out=0.01)


def test_a_method_names_its_layout_and_refuses_one_it_cannot_take():
    assert Method("ida", 1e-6, 5, "staggered4").family == "IDA order 5 (staggered4)"
    assert Method("ida", 1e-6).family == "IDA order 5"
    assert Method("trapezoid", 1e-3, layout="staggered").family == "trapezoid (staggered)"
    with pytest.raises(ValueError, match="layout = 'nope' with kind = 'ida'"):
        Method("ida", 1e-6, layout="nope")
    with pytest.raises(ValueError, match="layout = 'staggered4' with kind = 'BDF'"):
        Method("BDF", 1e-6, layout="staggered4")
    methods = default_methods(ida_rtols=(1e-5,), dts=(1e-3,), layouts=("staggered", "staggered4"))
    assert [(m.kind, m.layout) for m in methods] == [
        ("ida", "staggered"), ("ida", "staggered4"), ("trapezoid", "staggered"),
        ("trapezoid", "staggered4")]


def test_both_layouts_against_a_reference_finer_in_space():
    # at a tight rtol the error is the space error: the fourth-order layout's is smaller
    # on the same grid, and each point says its layout
    methods = [Method("ida", 1e-8, layout=lay) for lay in ("staggered", "staggered4")]
    result = work_precision(CASE, methods, reference_rtol=1e-10, reference_refine=4,
                            reference_layout="staggered4")
    two, four = result.points
    assert (two["layout"], four["layout"]) == ("staggered", "staggered4")
    assert two["status"] == four["status"] == "ok"
    assert four["max_error"] < two["max_error"] / 5
    # staggered4's graded grid is not staggered's: the reference is read at each layout's
    # own nodes, so a second-order reference (16 times less accurate than the run, no
    # interpolation) gives the same error of the second-order run
    own = work_precision(CASE, methods[:1], reference_rtol=1e-10, reference_refine=4,
                         reference_layout="staggered").points[0]
    assert own["max_error"] == pytest.approx(two["max_error"], rel=0.1)
    # the same study against a reference on the spec's grid sees the time error only,
    # and the second-order layout against a fourth-order reference its space error
    same_grid = work_precision(CASE, methods[:1], reference_rtol=1e-10)
    assert same_grid.points[0]["max_error"] < two["max_error"] / 100
    assert "n=80" in result.reference["label"] and "layout=staggered4" in (
        result.reference["label"])
    assert result.reference["rtol"] == 1e-10
    fig = plot_work_precision(result.points)
    labels = [t.get_text() for t in fig.axes[0].get_legend().get_texts()]
    assert labels == ["IDA order 5 (staggered)", "IDA order 5 (staggered4)"]
    with pytest.raises(ValueError, match="reference_refine = 0 is out of range"):
        work_precision(CASE, methods, reference_refine=0)


def test_compare_with_two_layouts_writes_both_lines(tmp_path, capsys):
    code = cli.main(["compare", "--c", "20", "--gamma", "3", "--n", "20", "--t-end", "0.2",
                     "--dt-out", "0.01", "--rtols", "1e-6", "--max-orders", "5", "--dts",
                     "2e-3", "--layouts", "staggered", "staggered4", "--json", "--no-plots",
                     "--out", str(tmp_path)])
    assert code == 0
    doc = json.loads(capsys.readouterr().out)
    families = {p["family"] for p in doc["points"]}
    assert families == {"IDA order 5 (staggered)", "IDA order 5 (staggered4)",
                        "trapezoid (staggered)", "trapezoid (staggered4)"}
    assert np.isfinite([p["max_error"] for p in doc["points"]]).all()
    assert "n=80" in doc["reference"]["label"] and "layout=staggered4" in (
        doc["reference"]["label"])
