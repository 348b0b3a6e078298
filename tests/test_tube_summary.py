"""The run summary by wall family: the tube law's R and p ranges, not the membrane's
stretches and regime warnings."""

from __future__ import annotations

import dataclasses

import pytest

import artery_dae as ad
from artery_dae.analysis import deformation, deformation_line, family, regime_warnings, summary
from artery_dae.cli import main

TUBE = ad.PhysicalParameters(wall="tube", beta=20.0, gamma=0.0)
#: Forced at eps = 3: the tube's R swings by 15 to 20 %, beyond the membrane's warning
#: thresholds (lambda2 1.13, and lambda1 of the unused S 1.4).
FORCED = ad.Scenario(kind="forced", eps=3.0, St=2.0)


@pytest.fixture(scope="module")
def tube_run():
    return ad.simulate(TUBE, ad.GridParameters(n=20), FORCED, t_end=0.5, dt_out=0.01)


@pytest.fixture(scope="module")
def membrane_run():
    return ad.simulate(ad.PhysicalParameters(), ad.GridParameters(n=8), t_end=0.05,
                       dt_out=0.01)


def test_the_tube_summary_gives_the_ranges_of_r_and_p(tube_run):
    sol = tube_run
    assert family(sol) == "tube"
    s = summary(sol)
    assert (s["R_min"], s["R_max"]) == (sol.R.min(), sol.R.max())
    assert (s["p_min"], s["p_max"]) == (sol.p.min(), sol.p.max())
    assert s["R_max"] > 1.13 and s["p_min"] < 10.0 - 2.5  # the run leaves the membrane's
    assert "max_lambda1" not in s and "max_lambda2" not in s
    assert s["beta"] == 20.0 and "c" not in s
    assert s["warnings"] == [] and regime_warnings(sol) == []
    assert deformation_line(s) == (f"R from {sol.R.min():.6g} to {sol.R.max():.6g}, "
                                   f"p from {sol.p.min():.6g} to {sol.p.max():.6g}\n")


def test_the_membrane_summary_keeps_its_stretches_and_warnings(membrane_run):
    sol = membrane_run
    assert family(sol) == "membrane"
    s = summary(sol)
    assert set(deformation(sol)) == {"max_lambda1", "max_lambda2"} and s["c"] == 50.0
    assert "R_min" not in s and "beta" not in s
    assert deformation_line(s) == (f"max lambda1 = {s['max_lambda1']:.5f}, "
                                   f"max lambda2 = {s['max_lambda2']:.5f}\n")
    (line,) = regime_warnings(dataclasses.replace(sol, R=1.15 * sol.R))
    assert line.startswith("max lambda2 = ")


def test_the_cli_prints_the_tube_ranges_and_no_stretch_warning(tmp_path, capsys):
    code = main(["run", "--wall", "tube", "--beta", "20", "--gamma", "0", "--scenario",
                 "forced", "--eps", "3", "--St", "2", "--n", "20", "--t-end", "0.3",
                 "--dt-out", "0.01", "--no-plots", "--out", str(tmp_path / "o")])
    out, err = capsys.readouterr()
    assert code == 0, err
    assert "\nR from 0." in out and ", p from " in out
    assert "lambda" not in out and "lambda" not in err
