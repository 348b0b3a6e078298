"""The files each command writes into its output folder, and clearing an earlier run's.

A folder used again must not mix two runs: an interrupted or a ``--no-plots`` run would
leave the earlier run's solution and figures beside its own summary. Before a command
writes, the files that the package itself writes for that command are removed (never
anything else); :func:`clear_earlier_outputs`. ``tests/test_folder.py`` checks that
these names cover the figures and files the commands write.
"""

from __future__ import annotations

import os
from pathlib import Path

#: File names each command writes (any of them may be missing from a given run).
COMMAND_FILES: dict[str, tuple[str, ...]] = {
    "run": ("solution.npz", "partial_solution.npz", "R_mid.png", "p_mid.png",
            "R_spacetime.png", "summary.json", "run.json", "config.toml"),
    "converge": ("convergence.csv", "convergence.json", "convergence.png"),
    "compare": ("work_precision.csv", "work_precision.json", "work_precision.png"),
    "fit": ("fit.json", "fit.png"),
    # run --scene (artery_dae.scenes.runner.run_scene_to_folder)
    "scene": ("probes.csv", "summary.json", "fields.nc", "last_cycle.png", "inflow.csv",
              "scene.toml"),
}


def clear_earlier_outputs(folder: str | os.PathLike, command: str) -> list[Path]:
    """Remove from ``folder`` the files that ``command`` writes, left by an earlier run.

    Parameters
    ----------
    folder : path
        The output folder (it exists).
    command : str
        A key of :data:`COMMAND_FILES`.

    Returns
    -------
    list of Path
        The files removed.

    Raises
    ------
    ValueError
        An unknown command.
    """
    if command not in COMMAND_FILES:
        raise ValueError(f"command = {command!r} is not known; admissible: "
                         f"{', '.join(COMMAND_FILES)}")
    removed = []
    for name in COMMAND_FILES[command]:
        path = Path(folder) / name
        if path.is_file() or path.is_symlink():
            path.unlink()
            removed.append(path)
    return removed


def output_folder(path: str | os.PathLike, command: str) -> Path:
    """The output folder of ``command``, created, without the files an earlier run of it
    left there (a folder used again must not mix two runs).

    Raises
    ------
    ValueError
        The folder cannot be used (a file, no permission), naming ``out`` and the reason.
    """
    out = Path(path)
    try:
        if out.exists() and not out.is_dir():
            raise ValueError("it is a file")
        out.mkdir(parents=True, exist_ok=True)
        if not os.access(out, os.W_OK | os.X_OK):
            raise ValueError("it is not writable")
    except (OSError, ValueError) as exc:
        why = exc.strerror if isinstance(exc, OSError) and exc.strerror else str(exc)
        raise ValueError(
            f"out = {os.fspath(path)!r} cannot be used as the output folder ({why}); "
            "admissible: a writable folder, or a path where one can be created"
        ) from None
    clear_earlier_outputs(out, command)
    return out
