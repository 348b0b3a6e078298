"""The record of a run folder: ``run.json`` (resolved options, versions, timings, outcome)
and ``config.toml`` (the resolved options as a file that reruns the case).

:class:`RunRecord` is started before anything is computed, timed in laps (build, solve,
write) and written once with the outcome, also when the run fails or is interrupted;
:func:`artery_dae.runner.run_to_folder` keeps one, and so may any caller of the library
that writes a folder of its own.
"""

from __future__ import annotations

import json
import os
import time
from collections.abc import Callable, Mapping, Sequence
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

from .config import dump_toml
from .provenance import package_version, versions

#: The command name in the record and in the rerun line of config.toml.
PROG = "artery-dae"


class RunRecord:
    """What run.json and config.toml say about a run: options, versions, timings, outcome.

    Parameters
    ----------
    out : path
        The run folder (it exists).
    config : mapping
        The resolved run options by name (:func:`artery_dae.runner.recorded_options`);
        config.toml holds those that are not None.
    command : sequence of str
        The command line that started the run, program name first (``[]`` for a call of
        the library).
    config_file : str or None
        The configuration file the options were read from.
    clock : callable() -> float
        The clock of the timings, in seconds (default :func:`time.perf_counter`).
    """

    def __init__(self, out: str | os.PathLike, config: Mapping[str, Any],
                 command: Sequence[str] = (), config_file: str | None = None,
                 clock: Callable[[], float] = time.perf_counter) -> None:
        self.clock = clock
        self.start = clock()
        self.started = datetime.now(UTC).isoformat(timespec="seconds")
        self.doc: dict[str, Any] = {
            "command": list(command), "cwd": os.getcwd(), "config_file": config_file,
            "config": dict(config),
            "versions": versions(), "started": self.started, "timings": {},
        }
        self.out = Path(out)
        self._lap = self.start

    def lap(self, name: str) -> None:
        """Record the time since the previous lap (or the start) as ``timings[name]``."""
        now = self.clock()
        self.doc["timings"][name] = now - self._lap
        self._lap = now

    def write(self, status: str, exit_code: int, files: Mapping[str, str] | None = None
              ) -> None:
        """Write run.json (with the total time, the outcome and the files) and config.toml."""
        self.doc["timings"]["total_s"] = self.clock() - self.start
        self.doc.update(status=status, exit_code=exit_code, files=dict(files or {}),
                        finished=datetime.now(UTC).isoformat(timespec="seconds"))
        (self.out / "run.json").write_text(json.dumps(self.doc, indent=2) + "\n")
        header = (f"artery-dae run configuration, written by artery_dae {package_version()} "
                  f"on {self.started}.\nRerun: {PROG} run --config {self.out / 'config.toml'} "
                  "--out NEW_FOLDER\n(without --out the rerun writes into "
                  f"{self.out}, replacing this run's files)")
        (self.out / "config.toml").write_text(dump_toml(self.doc["config"], header))
