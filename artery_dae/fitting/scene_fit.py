"""Fitting a scene's parameters to a record in physical units (issue 22).

:func:`fit_scene` reads a physical record (:mod:`.physical`: ``t [s]``, ``P_mid [mmHg]``),
takes the scene's RunSpec fields as the case and estimates some of its parameters (the
Windkessel's ``r1``, ``r2``, ``compliance``, the wall's ...) by :func:`~.estimate.fit`,
then reports every estimate in model units and, for the end conditions', in SI and
clinical units (:data:`PHYSICAL`): the Windkessel that users now estimate by hand.

The record's t = 0 is the start of the scene's run: the viscous steady state of the
scene's spec (RunSpec's own start), run to the record's last time, not the cycles'
charged start nor a periodic state (a record of a periodic state would need the fit to
run the cycles to it for every trial: left for later).
"""

from __future__ import annotations

import os
import tempfile
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from artery_dae import units
from artery_dae.scenes.scene import Scene

from .estimate import FitResult, fit
from .physical import read_physical_record
from .record import Record

#: Fitted parameter -> (scaling kind, the clinical unit it is shown in too).
PHYSICAL = {"r1": ("resistance", "mmHg*s/ml"), "r2": ("resistance", "mmHg*s/ml"),
            "r_out": ("resistance", "mmHg*s/ml"), "compliance": ("compliance", "ml/mmHg")}
#: The SI unit each kind is shown in.
SI_UNITS = {"resistance": "Pa s m^-3", "compliance": "m^3/Pa"}


@dataclass(frozen=True, eq=False)
class SceneFit:
    """The outcome of :func:`fit_scene`: the model-unit fit and its physical values.

    Attributes
    ----------
    scene : Scene
    result : FitResult
        The fit in model units.
    physical : dict of str to dict
        Per fitted parameter with a physical kind (:data:`PHYSICAL`): ``model`` (its
        model value), ``si`` and ``si_unit``, ``clinical`` and ``clinical_unit``, and
        ``ci95_si`` (the interval in SI).
    """

    scene: Scene
    result: FitResult
    physical: dict[str, dict[str, Any]]

    def summary_lines(self) -> list[str]:
        """The fit's lines, then one line per physical estimate."""
        lines = self.result.summary_lines()
        for p, v in self.physical.items():
            lines.append(f"{p} = {v['si']:.5g} {v['si_unit']} = {v['clinical']:.5g} "
                         f"{v['clinical_unit']} (model {v['model']:.6g})")
        return lines

    def to_dict(self) -> dict[str, Any]:
        """:meth:`FitResult.to_dict` without series, with ``scene`` and ``physical``."""
        return {**self.result.to_dict(series=False), "scene": self.scene.name,
                "physical": self.physical}


def physical_estimates(result: FitResult, scene: Scene) -> dict[str, dict[str, Any]]:
    """The estimates of :data:`PHYSICAL`'s parameters in SI and clinical units."""
    out = {}
    for p in result.params:
        if p not in PHYSICAL:
            continue
        kind, clinical = PHYSICAL[p]
        si = float(scene.to_si(result.estimates[p], kind))
        out[p] = {"model": result.estimates[p], "si": si, "si_unit": SI_UNITS[kind],
                  "clinical": float(units.from_si(si, kind, clinical)),
                  "clinical_unit": clinical.replace("*", " "),
                  "ci95_si": [float(scene.to_si(v, kind)) for v in result.ci95[p]]}
    return out


def fit_scene(record: str | os.PathLike | Record, scene: Scene,
              params: Sequence[str] = ("r2", "compliance"), *,
              changes: dict[str, Any] | None = None, **options: Any) -> SceneFit:
    """Fit some of a scene's parameters to a record in physical units.

    Parameters
    ----------
    record : path or Record
        A CSV file in physical units (:func:`~.physical.read_physical_record`), or a
        Record already in model units. t = 0 is the start of the scene's run (module
        docstring).
    scene : Scene
        A physical scene (with a scaling); its RunSpec fields are the case and its values
        of ``params`` the default start.
    params : sequence of str
        As :func:`~.estimate.fit` (r1, r2, compliance for a Windkessel scene).
    changes : mapping, optional
        RunSpec fields that replace the scene's (``n=60``, ``rtol=1e-5``).
    **options
        :func:`~.estimate.fit`'s keywords (``starts``, ``noise``, ``bounds``, ...);
        starts are in model units.

    Returns
    -------
    SceneFit

    Raises
    ------
    ValueError
        A nondimensional scene, a bad record (naming the column), and :func:`fit`'s.
    """
    if scene.scaling is None:
        raise ValueError(f"scene = {scene.name!r} is nondimensional; admissible: a scene "
                         "in physical units (its record's units need its scaling)")
    if not isinstance(record, Record):
        record = read_physical_record(record, scene.scaling)
    # The inflow table must outlive the fit: every trial run reads it.
    with tempfile.TemporaryDirectory() as tmp:
        spec = scene.run_spec(Path(tmp))
        if changes:
            spec = spec.replace(**changes)
        result = fit(record, params, spec, **options)
    return SceneFit(scene, result, physical_estimates(result, scene))
