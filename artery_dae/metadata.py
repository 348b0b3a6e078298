"""A Solution's metadata as saved (JSON) and back: the one reader of the parameters,
method, options, statistics and outcome that ``.npz`` and netCDF files share."""

from __future__ import annotations

from typing import Any

from .params import GridParameters, PhysicalParameters
from .scenarios import Scenario


def solution_metadata(meta: dict[str, Any]) -> dict[str, Any]:
    """The Solution's keyword arguments other than its arrays, from saved metadata.

    Files written before the grid layouts existed have no ``grid["layout"]``:
    they are the paper's layout.

    Raises
    ------
    KeyError, TypeError, ValueError
        Metadata missing or not valid parameters (the callers name the file).
    """
    return dict(
        physics=PhysicalParameters(**meta["physics"]),
        grid=GridParameters(**{"layout": "paper", **meta["grid"]}),
        scenario=Scenario(**meta["scenario"]),
        method=str(meta["method"]),
        options=dict(meta["options"]),
        stats=dict(meta["stats"]),
        success=bool(meta["success"]),
        message=str(meta["message"]),
        # an accuracy-targeted run's (artery_dae.targeted); absent otherwise
        error_estimate=meta.get("error_estimate"),
        chosen=meta.get("chosen"),
    )
