import dataclasses
import subprocess
import sys

import matplotlib.image as mpimg
import numpy as np
import pytest
from matplotlib.figure import Figure

from artery_dae import (
    GridParameters,
    PhysicalParameters,
    RunSpec,
    Scenario,
    Solution,
    SolverFailure,
    TrapezoidOptions,
    simulate,
)
from artery_dae.analysis import regime_warnings, sampling_warnings, settled_profile, summary
from artery_dae.plots import (
    RUN_FIGURES,
    plot_p_mid,
    plot_R_mid,
    plot_spacetime,
    pressure_curves,
    run_title,
    write_figures,
)
from artery_dae.run import build_run

PLOTS = [plot_R_mid, plot_p_mid, plot_spacetime]


@pytest.fixture(scope="module")
def sol():
    return simulate(PhysicalParameters(), GridParameters(n=16), t_end=0.2, dt_out=0.01)


@pytest.fixture(scope="module")
def forced():
    """A resonant forced run by the trapezoid, on the paper's layout, forced at x = 0."""
    return simulate(PhysicalParameters(c=50.0), GridParameters(n=16, layout="paper"),
                    Scenario("forced", eps=1.0, St=6.14, end="left"), t_end=1.0,
                    method="trapezoid", options=TrapezoidOptions(dt=2e-3), dt_out=0.01)


@pytest.mark.parametrize("plot", PLOTS)
def test_figures_are_written(sol, plot, tmp_path):
    path = tmp_path / "fig.png"
    plot(sol, path)
    img = mpimg.imread(path)
    assert img.shape[0] > 300 and img.shape[1] > 600
    assert np.std(img[..., :3]) > 0.01  # not a blank canvas
    assert isinstance(plot(sol, None), Figure)


def test_write_figures_writes_the_run_figures(sol, tmp_path):
    files = write_figures(sol, tmp_path)
    assert set(files) == set(RUN_FIGURES) == {"R_mid_png", "p_mid_png", "R_spacetime_png"}
    assert sorted(p.name for p in tmp_path.iterdir()) == [
        "R_mid.png", "R_spacetime.png", "p_mid.png"]
    assert all(mpimg.imread(path).shape[1] > 600 for path in files.values())
    assert write_figures(dataclasses.replace(sol, t=sol.t[:1], R=sol.R[:1]), tmp_path) == {}
    with pytest.raises(ValueError, match="is not a folder"):
        write_figures(sol, tmp_path / "missing")


@pytest.mark.parametrize("plot", PLOTS)
def test_titles_name_the_scenario_its_parameters_and_the_method(sol, forced, plot):
    relaxation = plot(sol).axes[0]
    assert relaxation.get_title() == run_title(sol) == (
        "relaxation, dp = 1\nc = 50, gamma = 2, n = 16, staggered layout; IDA, rtol = 1e-06")
    assert "nondimensional" in relaxation.get_xlabel()
    assert "nondimensional" in relaxation.get_ylabel()
    assert plot(forced).axes[0].get_title() == (
        "forced at x = 0, St = 6.14, eps = 1, dp = 1\n"
        "c = 50, gamma = 2, n = 16, paper layout; trapezoid, dt = 0.002")


def test_the_pressure_figure_shows_mid_tube_and_the_forced_end(sol, forced):
    assert list(pressure_curves(sol)) == ["p(x = 1, t)"]  # both ends held at p_ref
    curves = pressure_curves(forced)
    assert list(curves) == ["p(x = 1, t)", "p(x = 0, t)"]
    np.testing.assert_allclose(curves["p(x = 0, t)"],
                               10.0 + np.sin(2 * np.pi * 6.14 * forced.t), atol=1e-12)
    labels = [line.get_label() for line in plot_p_mid(forced).axes[0].get_lines()]
    assert labels[:3] == ["p(x = 1, t)", "p(x = 0, t)", "p_ref = 10"]


def _mesh(fig: Figure):
    (mesh,) = fig.axes[0].collections
    return mesh


@pytest.mark.parametrize("run", ["sol", "forced"])
def test_the_spacetime_figure_spans_the_whole_run(run, request):
    s = request.getfixturevalue(run)
    fig = plot_spacetime(s)
    assert fig.axes[0].get_ylim() == (s.t[0], s.t[-1])
    dev = np.asarray(_mesh(fig).get_array()).reshape(s.t.size, s.x.size)
    np.testing.assert_allclose(dev, s.R - settled_profile(s)[0])
    assert "mean over t in" in fig.axes[1].get_ylabel()


def test_a_forced_run_shows_its_oscillation_to_the_end(forced):
    """Against the mean of the last forcing periods (not R at t_end) the steady forced
    oscillation is not one flat colour: the last period deviates as much as the first."""
    dev = np.asarray(_mesh(plot_spacetime(forced)).get_array()).reshape(forced.R.shape)
    last = forced.t >= forced.t[-1] - 1 / 6.14
    first = forced.t <= 1 / 6.14
    assert np.abs(dev[last]).max() > 0.5 * np.abs(dev[first]).max() > 0


def test_settled_profile_is_the_mean_over_the_last_periods(forced, sol):
    ref, how = settled_profile(forced)
    # t_end = 1: floor(0.5 * 6.14) = 3 forcing periods
    sel = forced.t >= 1.0 - 3 / 6.14 - 1e-12
    np.testing.assert_allclose(ref, forced.R[sel].mean(axis=0))
    assert how == f"mean over t in [{forced.t[sel][0]:.4g}, 1]"
    # relaxation: the last natural period (1/6.12), or the whole run if shorter
    ref, how = settled_profile(sol)
    assert how == "mean over t in [0.04, 0.2]"
    short = dataclasses.replace(sol, t=sol.t[:5], R=sol.R[:5])
    np.testing.assert_allclose(settled_profile(short)[0], sol.R[:5].mean(axis=0))
    with pytest.raises(ValueError, match="no output time"):
        settled_profile(dataclasses.replace(sol, t=sol.t[:0], R=sol.R[:0]))


def test_regime_warnings_name_pressure_and_stretches(sol):
    assert regime_warnings(sol) == []
    low = dataclasses.replace(sol, p=sol.p - 9.5)
    (line,) = regime_warnings(low)
    assert line.startswith("the transmural pressure falls to p = ") and "0.1 p_ref = 1" in line
    # lambda2 = R / R_u: a radius 15 % up is beyond the paper's largest, 1.13
    wide = dataclasses.replace(sol, R=1.15 * sol.R)
    (line,) = regime_warnings(wide)
    assert line.startswith("max lambda2 = ") and "above 1.13" in line
    # lambda1 = sqrt(1 + R_x^2) / S_x: an axial coordinate compressed by 5 %
    short = dataclasses.replace(sol, S=0.95 * sol.S)
    (line,) = regime_warnings(short)
    assert line.startswith("max lambda1 = ") and "above 1.025" in line
    assert regime_warnings(dataclasses.replace(sol, t=sol.t[:0], p=sol.p[:0])) == []


def test_an_output_step_too_coarse_for_the_oscillation_is_warned_about(sol):
    assert sampling_warnings(sol) == []  # c = 50: St* = 6.1, 16 samples a period
    stiff = simulate(PhysicalParameters(c=1000.0), GridParameters(n=8), t_end=0.05,
                     dt_out=0.01)
    (line,) = sampling_warnings(stiff)
    assert line.startswith("the output step 0.01 gives 3.7 samples per natural period "
                           "1 / St* = 0.037 (linear estimate)")
    assert line.endswith("dt_out = 0.0046 or less gives 8")
    assert line in summary(stiff)["warnings"]
    fine = simulate(PhysicalParameters(c=1000.0), GridParameters(n=8), t_end=0.05,
                    dt_out=0.0046)
    assert sampling_warnings(fine) == []
    # a forcing faster than the natural frequency sets the period
    fast = dataclasses.replace(sol, scenario=Scenario("forced", eps=1.0, St=20.0))
    (line,) = sampling_warnings(fast)
    assert "gives 5 samples per forcing period 1 / St = 0.05:" in line
    assert sampling_warnings(dataclasses.replace(sol, t=sol.t[:1])) == []


def test_the_figures_of_a_partial_run_say_how_far_it_got(tmp_path):
    with pytest.raises(SolverFailure) as info:
        build_run(RunSpec(n=8, t_end=1.0, dt_out=2e-4, max_steps=20)).solve()
    partial = info.value.partial
    assert partial.t.size >= 2 and partial.stats["t_end"] == 1.0
    note = (f"partial: t reached {info.value.t_reached:.4g} of 1 (step budget max_steps = 20 "
            "exhausted)")
    for plot in PLOTS:
        assert plot(partial).axes[0].get_title().splitlines()[0] == note
    write_figures(partial, tmp_path)
    # the requested end is saved with the partial solution
    partial.save(tmp_path / "partial.npz")
    assert run_title(Solution.load(tmp_path / "partial.npz")).startswith(note + "\n")


BACKEND_SCRIPT = """
import sys
import matplotlib
matplotlib.use("svg")                      # a program's own choice of backend
import artery_dae.plots as plots
from artery_dae import GridParameters, simulate
sol = simulate(grid=GridParameters(n=8), t_end=0.05, dt_out=0.01)
plots.plot_R_mid(sol, sys.argv[1])
plots.plot_spacetime(sol)
print(matplotlib.get_backend(), "matplotlib.pyplot" in sys.modules)
"""


def test_plotting_leaves_the_programs_backend_alone(tmp_path):
    """Importing and using the plots must not switch the backend (a notebook would lose
    its inline figures), nor load pyplot."""
    proc = subprocess.run([sys.executable, "-c", BACKEND_SCRIPT, str(tmp_path / "R.png")],
                          capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.split() == ["svg", "False"]
    assert mpimg.imread(tmp_path / "R.png").shape[1] > 600
