"""The checkpoint of a sweep: a JSON-lines file of finished records, read on start and
appended (flushed and synced) as cases finish, so that an interrupted sweep resumes."""

from __future__ import annotations

import json
import os
import warnings
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from .cases import Case, case_key


class Checkpoint:
    """The JSON-lines file of finished records: read on start, appended as cases finish."""

    def __init__(self, path: str | os.PathLike) -> None:
        self.path = Path(path)
        self.done = self._read()
        try:
            self._fh = self.path.open("a", encoding="utf-8")
        except OSError as exc:
            raise ValueError(
                f"checkpoint = {str(self.path)!r} cannot be written ({exc.strerror or exc}); "
                "admissible: a writable file path"
            ) from None

    def _read(self) -> dict[str, dict[str, Any]]:
        """Records by case key; the last line of a case wins. Unreadable lines are skipped."""
        if not self.path.exists():
            return {}
        try:
            text = self.path.read_text(encoding="utf-8", errors="replace")
        except OSError as exc:
            raise ValueError(
                f"checkpoint = {str(self.path)!r} cannot be read ({exc.strerror or exc}); "
                "admissible: a JSON-lines file written by run_sweep"
            ) from None
        done, skipped = {}, 0
        for line in text.splitlines():
            if not line.strip():
                continue
            try:
                record = json.loads(line)
                key = case_key(record["case"])
                if record["status"] not in ("ok", "failed"):
                    raise ValueError(record["status"])
            except (ValueError, KeyError, TypeError):
                skipped += 1  # e.g. the last line cut short by a killed process
                continue
            done[key] = record
        if skipped:
            warnings.warn(f"checkpoint {self.path}: {skipped} unreadable line(s) skipped",
                          RuntimeWarning, stacklevel=3)
        return done

    def fill_done(self, cases: Sequence[Case], records: list, retry_failed: bool) -> list[int]:
        """Copy the recorded results into ``records``; the indices still to run."""
        todo = []
        for i, case in enumerate(cases):
            record = self.done.get(case_key(case))
            if record is not None and (record["status"] == "ok" or not retry_failed):
                records[i] = record
            else:
                todo.append(i)
        return todo

    def append(self, record: dict[str, Any]) -> None:
        self._fh.write(json.dumps(record, default=_json_default) + "\n")
        self._fh.flush()
        os.fsync(self._fh.fileno())

    def close(self) -> None:
        self._fh.close()


def _json_default(value: Any) -> Any:
    """JSON for what a runner may put in a record: numpy values as numbers, the rest as text."""
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, np.ndarray):
        return value.tolist()
    return repr(value)


