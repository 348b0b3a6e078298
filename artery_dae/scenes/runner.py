"""A scene into a folder: what ``artery-dae run --scene`` does, as a library call.

:func:`run_scene_to_folder`: the changes checked (every field before any write), the
scene run (:func:`~artery_dae.scenes.simulate.simulate_scene`, or
:func:`~artery_dae.scenes.targeted.simulate_scene_to` with ``target_error``) and its
outputs written with its inflow table and a copy of the scene file.
"""

from __future__ import annotations

import os
import shutil
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import Any

from artery_dae.folder import output_folder
from artery_dae.run import build_run
from artery_dae.scenes.scene import Scene
from artery_dae.scenes.simulate import (
    SceneRun,
    check_changes,
    scene_spec,
    simulate_scene,
    write_outputs,
)
from artery_dae.scenes.targeted import check_target, simulate_scene_to


def run_scene_to_folder(scene: Scene, out: str | os.PathLike, *,
                        changes: dict[str, Any] | None = None, figures: bool = True,
                        progress: Callable[[int, float], None] | None = None
                        ) -> tuple[SceneRun, dict[str, Path]]:
    """Run ``scene`` with ``changes`` (RunSpec fields, :func:`check_changes`; a
    ``target_error`` is the midpoint pressure's, in the scene's pressure unit) and write
    its outputs into ``out`` (created; an earlier scene run's files removed): the scene's
    outputs (without the figure if not ``figures``), its inflow table ``inflow.csv`` and
    the scene file copied as ``scene.toml``.

    Returns
    -------
    (SceneRun, dict of output name -> path)

    Raises
    ------
    ValueError
        Bad changes or an unusable folder (nothing written); and as :func:`simulate_scene`.
    """
    changes = dict(changes or {})
    target = changes.pop("target_error", None)
    check_changes(scene, changes)
    if target is not None:
        check_target(scene, target, changes)
    with tempfile.TemporaryDirectory() as tmp:
        build_run(scene_spec(scene, tmp, **changes))  # every field checked before any write
    folder = output_folder(out, "scene")
    if target is None:
        result = simulate_scene(scene, folder, progress=progress, **changes)
    else:
        result = simulate_scene_to(scene, target, folder, progress=progress, **changes)
    wanted = tuple(o for o in scene.outputs if figures or o != "figures")
    paths = write_outputs(result, folder, wanted)
    if Path(scene.source).is_file():
        paths["scene"] = Path(shutil.copyfile(scene.source, folder / "scene.toml"))
    if scene.inflow is not None:
        paths["inflow"] = folder / "inflow.csv"
    return result, paths
