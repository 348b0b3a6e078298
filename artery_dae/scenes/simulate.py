"""Run a scene and write its outputs.

:func:`simulate_scene` runs a
:class:`~artery_dae.scenes.scene.Scene`: a periodic scene cycle after cycle
(:func:`~artery_dae.scenes.cycles.run_cycles`, a fixed count or until periodic), another
(the single pulse, the paper's run) as one run. :func:`write_outputs` writes what the
scene asks for (``run.outputs``): ``probes.csv``, ``summary.json``, ``fields.nc`` and
``last_cycle.png`` (:mod:`artery_dae.scenes.report`).
"""

from __future__ import annotations

import json
import os
import tempfile
import warnings
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from artery_dae.run import build_run
from artery_dae.scenes import report
from artery_dae.scenes.cycles import CycleRun, run_cycles
from artery_dae.scenes.scene import Scene
from artery_dae.solution import Solution
from artery_dae.spec import FIELD_NAMES, RunSpec

#: RunSpec fields that a periodic scene sets from its cycles ([run] cycles, samples).
CYCLE_FIELDS = ("t_end", "dt_out")
#: RunSpec's run options, which a scene's run does not take (target_error: the run to a
#: target, :mod:`artery_dae.scenes.targeted`).
SCENE_REFUSED = ("target_error", "sensitivities")

#: The file of each output.
OUTPUT_FILES = {"probes": "probes.csv", "summary": "summary.json", "netcdf": "fields.nc",
                "figures": "last_cycle.png"}


@dataclass
class SceneRun:
    """A scene's run: the solution, the cycles' log when it ran cycles, and the error
    estimate of a run to a target (:mod:`artery_dae.scenes.targeted`)."""

    scene: Scene
    solution: Solution
    cycles: CycleRun | None = None
    estimate: dict[str, Any] | None = None

    def summary(self) -> dict[str, Any]:
        """:func:`artery_dae.scenes.report.summary` with the cycle log (and the estimate
        as ``target_error``)."""
        log = None if self.cycles is None else self.cycles.log()
        out = report.summary(self.solution, self.scene, log)
        if self.estimate is not None:
            out["target_error"] = self.estimate
        return out


def check_changes(scene: Scene, changes: dict[str, Any]) -> None:
    """Refuse changes that a scene's run would not apply: a name that is not a RunSpec
    field, t_end or dt_out in a periodic scene (its cycles set them), the run options
    :data:`SCENE_REFUSED`.

    Raises
    ------
    ValueError
        Naming the field and what is admissible.
    """
    for name, value in changes.items():
        if name not in FIELD_NAMES:
            raise ValueError(f"{name} = {value!r:.80} is not a run field; admissible: "
                             f"{', '.join(sorted(FIELD_NAMES))}")
        if name in CYCLE_FIELDS and scene.cycles.period is not None:
            raise ValueError(f"{name} = {value!r:.80} with the periodic scene "
                             f"{scene.name!r}, whose cycles set it; admissible: no {name} "
                             "(the scene file's [run] cycles and samples_per_cycle)")
        if name in SCENE_REFUSED and value is not None:
            raise ValueError(f"{name} = {value!r:.80} is not an option of a scene's run; "
                             f"admissible: no {name} with a scene")


def scene_spec(scene: Scene, folder: str | os.PathLike, **changes: Any) -> RunSpec:
    """The scene's RunSpec (its inflow table written into ``folder``), with ``changes``
    (RunSpec fields: ``n=100``, ``rtol=1e-5``) applied."""
    spec = scene.run_spec(folder)
    return spec.replace(**changes) if changes else spec


def simulate_scene(scene: Scene, folder: str | os.PathLike | None = None, *,
                   progress: Callable[[int, float], None] | None = None,
                   **changes: Any) -> SceneRun:
    """Run the scene; ``folder`` receives its inflow table (a temporary folder if None).

    Parameters
    ----------
    scene : Scene
    folder : path, optional
    progress : callable(cycle, change), optional
        After each cycle of a periodic scene.
    **changes
        RunSpec fields that replace the scene's (the grid, the tolerances).

    Raises
    ------
    ValueError
        A scene that this version cannot run (the tube law), bad changes.
    InitialStateError, SolverFailure
        As a run's.
    """
    check_changes(scene, changes)
    with tempfile.TemporaryDirectory() as tmp:
        spec = scene_spec(scene, tmp if folder is None else folder, **changes)
        c = scene.cycles
        if c.period is None:
            return SceneRun(scene, build_run(spec).solve())
        mean_flow = scene.inflow.mean if c.start == "charged" else None
        cycles = run_cycles(spec, c.period, count=c.count, tolerance=c.tolerance,
                            max_cycles=c.max_cycles, samples=c.samples, progress=progress,
                            mean_flow=mean_flow)
        return SceneRun(scene, cycles.solution, cycles)


def write_outputs(result: SceneRun, folder: str | os.PathLike,
                  outputs: tuple[str, ...] | None = None) -> dict[str, Path]:
    """Write the scene's outputs (``outputs``, default the scene's own) into ``folder``;
    returns output name -> path."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    wanted = result.scene.outputs if outputs is None else outputs
    bad = sorted(set(wanted) - set(OUTPUT_FILES))
    if bad:
        raise ValueError(f"outputs has {bad[0]!r}; admissible: some of {list(OUTPUT_FILES)}")
    sol, scene = result.solution, result.scene
    paths = {}
    for name in wanted:
        path = folder / OUTPUT_FILES[name]
        if name == "probes":
            report.write_probes(sol, scene, path)
        elif name == "summary":
            path.write_text(json.dumps(result.summary(), indent=2) + "\n", encoding="utf-8")
        elif name == "netcdf":
            # fields.nc needs the export extra (xarray); a plain install writes the rest.
            try:
                report.write_netcdf(sol, scene, path)
            except ImportError as exc:
                warnings.warn(f"{path.name} not written: {exc}", stacklevel=2)
                continue
        else:
            report.plot_last_cycle(sol, scene, path)
        paths[name] = path
    return paths

