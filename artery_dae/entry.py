"""``artery_dae.simulate``: one call for a run's parameters or a scene.

:func:`simulate` is :func:`artery_dae.run.simulate` for the physical, grid and scenario
parameters, and :func:`artery_dae.scenes.simulate.simulate_scene` for a
:class:`~artery_dae.scenes.scene.Scene` (``ad.simulate(ad.load_scene("carotid"))``).
"""

from __future__ import annotations

from typing import Any

from .run import simulate as simulate_run
from .scenes.scene import Scene
from .scenes.simulate import SceneRun, simulate_scene
from .solution import Solution


def simulate(physics: Any = None, *args: Any, **kwargs: Any) -> Solution | SceneRun:
    """Run a case: :func:`artery_dae.run.simulate` (its arguments; a Solution), or a scene.

    Parameters
    ----------
    physics : PhysicalParameters, Scene or None
        A :class:`~artery_dae.scenes.scene.Scene` runs the scene
        (:func:`~artery_dae.scenes.simulate.simulate_scene`: keywords ``folder``,
        ``progress`` and RunSpec fields that replace the scene's, ``n=100``) and gives a
        :class:`~artery_dae.scenes.simulate.SceneRun` (``.solution``, ``.cycles``,
        ``.summary()`` in the scene's units); anything else is
        :func:`artery_dae.run.simulate`'s first argument.

    Raises
    ------
    ValueError
        Positional arguments after a scene; and as the function called.
    """
    if isinstance(physics, Scene):
        if args:
            raise ValueError(f"{len(args)} positional arguments after a scene; admissible: "
                             "simulate(scene, folder=..., progress=..., n=..., ...)")
        return simulate_scene(physics, **kwargs)
    return simulate_run(physics, *args, **kwargs)
