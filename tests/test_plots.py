import subprocess
import sys

import matplotlib.image as mpimg
import numpy as np
import pytest
from matplotlib.figure import Figure

from artery_dae import GridParameters, PhysicalParameters, simulate
from artery_dae.plots import plot_R_mid, plot_spacetime


@pytest.fixture(scope="module")
def sol():
    return simulate(PhysicalParameters(), GridParameters(n=16), t_end=0.2, dt_out=0.01)


@pytest.mark.parametrize("plot", [plot_R_mid, plot_spacetime])
def test_figures_are_written(sol, plot, tmp_path):
    path = tmp_path / "fig.png"
    plot(sol, path)
    img = mpimg.imread(path)
    assert img.shape[0] > 300 and img.shape[1] > 600
    assert np.std(img[..., :3]) > 0.01  # not a blank canvas
    assert isinstance(plot(sol, None), Figure)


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
