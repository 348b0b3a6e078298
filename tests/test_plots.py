import matplotlib.image as mpimg
import numpy as np
import pytest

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
