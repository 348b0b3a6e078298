"""What the readers of a solution's outputs see of it: the :class:`Outputs` protocol.

:mod:`artery_dae.interpolation` and :mod:`artery_dae.export` work on a solution's arrays,
and :class:`~artery_dae.solution.Solution` hands itself to them. They read it through this
protocol, so that they sit below the solution in the import graph (``tests/test_imports.py``)
instead of importing the class that imports them.
"""

from __future__ import annotations

from typing import Any, Protocol, runtime_checkable

import numpy as np


@runtime_checkable
class Outputs(Protocol):
    """A solution's stored outputs: the arrays and :meth:`meta` of
    :class:`~artery_dae.solution.Solution`, whose docstring gives their shapes and units
    (a Solution is one)."""

    t: np.ndarray
    x: np.ndarray
    u: np.ndarray
    R: np.ndarray
    S: np.ndarray
    p: np.ndarray
    u_midpoints: np.ndarray | None
    rates: dict[str, np.ndarray] | None
    sensitivities: dict[str, dict[str, np.ndarray]] | None

    def meta(self) -> dict[str, Any]:
        """The metadata of the run (parameters, method, options, statistics, outcome)."""
        ...
