"""work_precision reads its reference at each run's own nodes (studies.work_precision)."""

from types import SimpleNamespace

import numpy as np

from artery_dae.layouts.grid_map import stretched_nodes
from artery_dae.studies.work_precision import reference_on_nodes


def field(x):
    return np.stack([1.0 + 0.1 * np.sin(3.0 * x + t) for t in (0.0, 0.5)])


def test_the_reference_is_read_at_the_runs_own_nodes():
    fine = stretched_nodes(64, 2.0, 0.8)
    ref = SimpleNamespace(x=fine, R=field(fine))
    # nested (the same graded grid, every 4th node): the reference's own values
    assert np.array_equal(reference_on_nodes(ref, 4, fine[::4]), ref.R[:, ::4])
    # a uniform run against the graded reference: the spline, to its order
    x = np.linspace(0.0, 2.0, 17)
    assert np.abs(reference_on_nodes(ref, 4, x) - field(x)).max() < 1e-5
    assert np.abs(ref.R[:, ::4] - field(x)).max() > 1e-2
