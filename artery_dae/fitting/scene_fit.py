"""Fitting a scene's parameters to a record in physical units (issue 22).

:func:`fit_scene` reads a physical record (:mod:`.physical`: ``t [s]``, ``P_mid [mmHg]``),
takes the scene's RunSpec fields as the case and estimates some of its parameters (the
Windkessel's ``r1``, ``r2``, ``compliance``, the wall's ...) by :func:`~.estimate.fit`,
then reports every estimate in model units and, for the end conditions', in SI and
clinical units (:data:`PHYSICAL`): the Windkessel that users now estimate by hand.

What the record is (``state``):

- ``"periodic"``, the default for a periodic scene (an inflow period and ``[run]
  cycles``): one or a few cardiac cycles of the periodic state, as measured. The record's
  t = 0 is the start of a cycle (the inflow's phase 0); each evaluation runs the scene's
  cycles to the periodic state and compares the last cycle at the record's times modulo
  the period (:class:`~.periodic.PeriodicEvaluation`, its tolerance
  :data:`~.periodic.PERIODIC_FIT_TOLERANCE`, not the scene's 1e-3), on the fit's grid
  and tolerances :data:`~.periodic.PERIODIC_FIT_DEFAULTS` (n = 16, rtol 1e-8) unless
  ``changes`` set them;
- ``"start"``, the default otherwise: t = 0 is the start of the scene's run from its
  viscous steady state (RunSpec's own start, not the cycles' charged start), run to the
  record's last time, on the scene's own grid (issue 22's first fit).

Before any run the record's level is checked against the scene (:func:`check_level`): a
mean pressure more than :data:`LEVEL_FACTOR` times off the Windkessel's P_out + (R1 + R2)
mean Q, or a mean radius that far off r_d, is a record in other units than its header's.
"""

from __future__ import annotations

import os
import tempfile
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from artery_dae import units
from artery_dae.scenes.scene import Scene
from artery_dae.spec import RunSpec

from .estimate import FitResult, fit
from .periodic import PERIODIC_FIT_DEFAULTS, PERIODIC_FIT_TOLERANCE, PeriodicEvaluation
from .physical import read_physical_record
from .record import Record

#: Fitted parameter -> (scaling kind, the clinical unit it is shown in too).
PHYSICAL = {"r1": ("resistance", "mmHg*s/ml"), "r2": ("resistance", "mmHg*s/ml"),
            "r_out": ("resistance", "mmHg*s/ml"), "compliance": ("compliance", "ml/mmHg")}
#: The SI unit each kind is shown in.
SI_UNITS = {"resistance": "Pa s m^-3", "compliance": "m^3/Pa"}
#: What a record can be (module docstring).
STATES = ("periodic", "start")
#: A record's mean pressure (radius) more than this factor from the scene's is refused:
#: mmHg read as kPa is 7.5, kPa as mmHg 1 / 7.5, mm as cm 10.
LEVEL_FACTOR = 3.0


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
    state : {"periodic", "start"}
        What the record was taken to be (module docstring).
    cycles : dict
        For ``state="periodic"``: the fitted model's cycles to its periodic state
        (``cycles``, ``last_change``, ``periodic``), the ``tolerance``, the runs' total
        ``cycles_run`` and ``not_periodic`` (evaluations that stopped at max_cycles).
    """

    scene: Scene
    result: FitResult
    physical: dict[str, dict[str, Any]]
    state: str = "start"
    cycles: dict[str, Any] = field(default_factory=dict)

    def summary_lines(self) -> list[str]:
        """The fit's lines, then one line per physical estimate and the record's state."""
        lines = self.result.summary_lines()
        for p, v in self.physical.items():
            lines.append(f"{p} = {v['si']:.5g} {v['si_unit']} = {v['clinical']:.5g} "
                         f"{v['clinical_unit']} (model {v['model']:.6g})")
        if self.state == "periodic":
            c = self.cycles
            lines.append(f"record: the periodic state, t = 0 the start of a cycle (--state "
                         f"start: from the run's start); the fitted model periodic after "
                         f"{c['cycles']} cycles (change {c['last_change']:.2g}, tolerance "
                         f"{c['tolerance']:g}); {c['cycles_run']} cycles run in all")
            if not c["periodic"] or c["not_periodic"]:
                lines.append(f"remark: {c['not_periodic']} evaluations stopped at max_cycles "
                             f"before the change fell below {c['tolerance']:g} (the fitted "
                             f"model's last change {c['last_change']:.2g}): the IDA error "
                             "may be above the tolerance; tighten --rtol or loosen "
                             "--cycle-tolerance")
        else:
            lines.append("record: t = 0 the start of the scene's run from its steady state")
        return lines

    def to_dict(self) -> dict[str, Any]:
        """:meth:`FitResult.to_dict` without series, with ``scene``, ``physical``,
        ``state`` and ``cycles``."""
        return {**self.result.to_dict(series=False), "scene": self.scene.name,
                "physical": self.physical, "state": self.state, "cycles": self.cycles}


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


def check_level(record: Record, spec: RunSpec, mean_flow: float | None) -> None:
    """Refuse a record whose level is not the scene's: a record in other units than its
    header says (module docstring).

    The mean of p_mid against the Windkessel's (or resistance's) periodic mean pressure
    P_out + (R1 + R2) mean Q_in of ``spec`` (when it has one and ``mean_flow`` is given),
    the mean of R_mid against 1 (r_d); each within a factor :data:`LEVEL_FACTOR`.

    Raises
    ------
    ValueError
        Naming the series, its mean in model units, the scene's and the admissible range.
    """
    expected = {"R_mid": 1.0}
    resistance = None
    if spec.outflow == "windkessel":
        resistance = spec.r1 + spec.r2
    elif spec.outflow == "resistance":
        resistance = spec.r_out
    if mean_flow is not None and resistance is not None and spec.inflow == "flow":
        expected["p_mid"] = spec.p_out + resistance * mean_flow
    where = "" if record.source == "data" else f" in {record.source}"
    for name, values in record.series.items():
        level = expected.get(name)
        if level is None or not level > 0:
            continue
        mean = float(np.mean(values))
        if not level / LEVEL_FACTOR <= mean <= level * LEVEL_FACTOR:
            what = ("the Windkessel's mean pressure P_out + (R1 + R2) mean Q"
                    if name == "p_mid" else "the radius r_d")
            raise ValueError(f"{name} of the record{where} has mean {mean:.4g} (model units), "
                             f"{mean / level:.3g} times {what} {level:.4g}; admissible: "
                             f"{level / LEVEL_FACTOR:.4g} to {level * LEVEL_FACTOR:.4g} (is "
                             "the column in its header's unit?)")


def record_state(scene: Scene, state: str | None) -> str:
    """``state``, or its default: "periodic" for a periodic scene, else "start".

    Raises
    ------
    ValueError
        An unknown state, or "periodic" for a scene without a period.
    """
    periodic = scene.cycles.period is not None
    if state is None:
        return "periodic" if periodic else "start"
    if state not in STATES:
        raise ValueError(f"state = {state!r} is not known; admissible: "
                         f"{', '.join(map(repr, STATES))}")
    if state == "periodic" and not periodic:
        raise ValueError(f"state = 'periodic' with scene {scene.name!r}, which has no period; "
                         "admissible: state 'start' (its run from the steady state)")
    return state


def fit_scene(record: str | os.PathLike | Record, scene: Scene,
              params: Sequence[str] = ("r2", "compliance"), *,
              changes: dict[str, Any] | None = None, state: str | None = None,
              tolerance: float = PERIODIC_FIT_TOLERANCE, **options: Any) -> SceneFit:
    """Fit some of a scene's parameters to a record in physical units.

    Parameters
    ----------
    record : path or Record
        A CSV file in physical units (:func:`~.physical.read_physical_record`), or a
        Record already in model units. t = 0 is the start of a cycle of the periodic
        state, or of the scene's run (``state``, module docstring).
    scene : Scene
        A physical scene (with a scaling); its RunSpec fields are the case and its values
        of ``params`` the default start.
    params : sequence of str
        As :func:`~.estimate.fit` (r1, r2, compliance for a Windkessel scene).
    changes : mapping, optional
        RunSpec fields that replace the scene's (``n=60``, ``rtol=1e-5``); for
        ``state="periodic"`` they replace :data:`~.periodic.PERIODIC_FIT_DEFAULTS`.
    state : {"periodic", "start"}, optional
        What the record is: default "periodic" for a periodic scene, else "start".
    tolerance : float
        The periodic state's cycle-to-cycle change (``state="periodic"``; default
        :data:`~.periodic.PERIODIC_FIT_TOLERANCE`, 1e-6).
    **options
        :func:`~.estimate.fit`'s keywords (``starts``, ``noise``, ``bounds``,
        ``jacobian``: "fd", the only one for the periodic state, is its default there);
        starts are in model units.

    Returns
    -------
    SceneFit

    Raises
    ------
    ValueError
        A nondimensional scene, a bad record (naming the column), a record whose level
        or times are not the scene's (:func:`check_level`,
        :func:`~.periodic.record_phases`), a bad state or tolerance, and :func:`fit`'s.
    """
    if scene.scaling is None:
        raise ValueError(f"scene = {scene.name!r} is nondimensional; admissible: a scene "
                         "in physical units (its record's units need its scaling)")
    state = record_state(scene, state)
    if not isinstance(record, Record):
        record = read_physical_record(record, scene.scaling)
    mean_flow = None if scene.inflow is None else scene.inflow.mean
    made: list[PeriodicEvaluation] = []
    # The inflow table must outlive the fit: every trial run reads it.
    with tempfile.TemporaryDirectory() as tmp:
        spec = scene.run_spec(Path(tmp))
        if state == "periodic":
            spec = spec.replace(**PERIODIC_FIT_DEFAULTS)
        if changes:
            spec = spec.replace(**changes)
        check_level(record, spec, mean_flow)
        if state == "start":
            result = fit(record, params, spec, **options)
            return SceneFit(scene, result, physical_estimates(result, scene))
        if not tolerance > 0:
            raise ValueError(f"tolerance = {tolerance!r} is out of range; admissible: > 0")
        cycles = scene.cycles
        charged = mean_flow if cycles.start == "charged" else None

        def evaluation(*args: Any, **kwargs: Any) -> PeriodicEvaluation:
            made.append(PeriodicEvaluation(
                *args, **kwargs, period=cycles.period, tolerance=tolerance,
                max_cycles=cycles.max_cycles, mean_flow=charged))
            return made[-1]

        result = fit(record, params, spec, **{"jacobian": "fd", **options},
                     evaluation=evaluation)
    model = made[-1]
    log = {**model.log, "tolerance": tolerance, "cycles_run": model.cycles,
           "not_periodic": model.not_periodic}
    return SceneFit(scene, result, physical_estimates(result, scene), state, log)
