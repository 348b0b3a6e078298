"""A measured record: times and one or more series of the model's outputs, checked.

The series a fit can compare with the model (nondimensional, as the model):

- ``R_mid``, ``p_mid``: R(L/2, t) and p(L/2, t), the paper's R(1, t) and p(1, t);
- ``R(x=X)``, ``p(x=X)``: R or p at another position X in [0, L] (the column names of
  :meth:`artery_dae.Solution.to_dataframe`).

Time t = 0 is the start of the run the case options define: the switch from the
viscous steady flow to the relaxation (3.6) or the forcing (3.7). A record may
start later (t[0] > 0) and need not be uniform.

:func:`read_record` reads a CSV file with a header (column ``t`` and one or more
series); :func:`as_record` takes a mapping, a pandas DataFrame, a :class:`Record`
or a path. Bad data is a ValueError naming what is wrong.
"""

from __future__ import annotations

import csv
import math
import os
import re
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

#: Fewest points a record may hold.
MIN_POINTS = 8
#: A position column: ``R(x=0.5)``, ``p(x=1)``.
_AT_X = re.compile(r"^(R|p)\(x=([-+0-9.eE]+)\)$")
_MID = {"R_mid": "R", "p_mid": "p"}
SERIES_HELP = "R_mid, p_mid, or R(x=X), p(x=X) for a position X"


def series_location(name: str) -> tuple[str, float | None]:
    """The field ("R" or "p") and position (None: mid-tube x = L/2) of a series name.

    Raises
    ------
    ValueError
        A name that is not a series (:data:`SERIES_HELP`).
    """
    if name in _MID:
        return _MID[name], None
    match = _AT_X.match(name)
    if match:
        x = float(match.group(2))
        if math.isfinite(x):
            return match.group(1), x
    raise ValueError(f"series {name!r} is not known; admissible: {SERIES_HELP}")


@dataclass(frozen=True, eq=False)
class Record:
    """Measured times and series, validated on construction.

    Attributes
    ----------
    t : array, shape (m,)
        Times, strictly increasing, >= 0 (t = 0: the start of the run).
    series : dict of str to array, shape (m,)
        Each measured series by name (:func:`series_location`), finite.
    source : str
        Where the record came from (a file name, or "data").

    Raises
    ------
    ValueError
        No series or an unknown one, fewer than :data:`MIN_POINTS` times, a negative,
        non-increasing or non-finite time, a NaN or inf value, series of another length.
    """

    t: np.ndarray
    series: dict[str, np.ndarray]
    source: str = "data"

    def __post_init__(self) -> None:
        where = f" in {self.source}"
        t = _column("t", self.t, where)
        if t.size < MIN_POINTS:
            raise ValueError(f"the record{where} has {t.size} times; admissible: at least "
                             f"{MIN_POINTS}")
        steps = np.diff(t)
        if np.any(steps <= 0):
            k = int(np.flatnonzero(steps <= 0)[0])
            raise ValueError(f"t is not increasing{where}: t[{k + 1}] = {t[k + 1]:g} after "
                             f"t[{k}] = {t[k]:g}; admissible: strictly increasing times")
        if t[0] < 0:
            raise ValueError(f"t[0] = {t[0]:g}{where} is before the start of the run; "
                             "admissible: times >= 0 (t = 0 is the start of the run)")
        if not self.series:
            raise ValueError(f"the record{where} has no series; admissible: one or more of "
                             f"{SERIES_HELP}")
        series = {}
        for name, values in self.series.items():
            series_location(name)
            y = _column(name, values, where)
            if y.shape != t.shape:
                raise ValueError(f"{name} has {y.size} values{where} for {t.size} times; "
                                 "admissible: one value per time")
            series[name] = y
        object.__setattr__(self, "t", t)
        object.__setattr__(self, "series", series)

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(self.series)

    @property
    def size(self) -> int:
        """The number of measured values (times x series)."""
        return self.t.size * len(self.series)

    @property
    def duration(self) -> float:
        return float(self.t[-1] - self.t[0])

    def ranges(self) -> dict[str, float]:
        """The range (max - min) of each series over the record."""
        return {k: float(np.ptp(v)) for k, v in self.series.items()}

    def to_csv(self, path: str | os.PathLike) -> Path:
        """Write the record as CSV (header ``t,<series>...``), which :func:`read_record`
        reads back exactly (17 significant digits)."""
        path = Path(path)
        with path.open("w", newline="") as fh:
            w = csv.writer(fh)
            w.writerow(["t", *self.series])
            for k in range(self.t.size):
                w.writerow([repr(float(self.t[k]))]
                           + [repr(float(v[k])) for v in self.series.values()])
        return path


def _column(name: str, values: Any, where: str) -> np.ndarray:
    try:
        y = np.asarray(values, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{name}{where} is not numeric; admissible: numbers") from None
    if y.ndim != 1:
        raise ValueError(f"{name}{where} has shape {y.shape}; admissible: a 1-D series")
    bad = np.flatnonzero(~np.isfinite(y))
    if bad.size:
        k = int(bad[0])
        raise ValueError(f"{name}[{k}] = {float(y[k])!r}{where} is not finite ({bad.size} such "
                         "values); admissible: finite numbers (no NaN or inf)")
    return y


def read_record(path: str | os.PathLike) -> Record:
    """Read a record from a CSV file with a header.

    The header names the columns: ``t`` and one or more series (:data:`SERIES_HELP`);
    other columns are ignored. Values are numbers; an empty cell is missing.

    Raises
    ------
    OSError
        The file cannot be read.
    ValueError
        No ``t`` column, no series column, a value that is not a number or is missing,
        NaN or inf, non-increasing times, too few points (see :class:`Record`).
    """
    path = Path(path)
    where = f" in {path}"
    header, rows = read_table(path)
    if "t" not in header:
        raise ValueError(f"no column 't'{where} (columns: {', '.join(header)}); admissible: "
                         f"a column t and one or more of {SERIES_HELP}")
    wanted = [h for h in header if is_series(h)]
    if not wanted:
        raise ValueError(f"no series column{where} (columns: {', '.join(header)}); "
                         f"admissible: one or more of {SERIES_HELP}")
    columns = table_columns(rows, {h: header.index(h) for h in ["t", *wanted]}, where)
    return Record(columns["t"], {h: columns[h] for h in wanted}, source=str(path))


def is_series(name: str) -> bool:
    """Whether ``name`` is a series column (:data:`SERIES_HELP`)."""
    return name in _MID or bool(_AT_X.match(name))


def read_table(path: Path) -> tuple[list[str], list[list[str]]]:
    """The stripped header and the non-blank rows after it of a CSV file.

    Raises
    ------
    ValueError
        No header (an empty file).
    """
    with path.open(newline="") as fh:
        rows = [r for r in csv.reader(fh) if any(cell.strip() for cell in r)]
    if not rows:
        raise ValueError(f"no header in {path}; admissible: a CSV file whose first line "
                         f"names the columns (t and one or more of {SERIES_HELP})")
    return [h.strip() for h in rows[0]], rows[1:]


def table_columns(rows: list[list[str]], index: Mapping[str, int],
                  where: str) -> dict[str, np.ndarray]:
    """The numbers of each named column (name -> its index in a row) of ``rows``, the
    rows after the header (line 2 on).

    Raises
    ------
    ValueError
        A cell that is missing or not a number, naming the column and the line.
    """
    columns: dict[str, list[float]] = {h: [] for h in index}
    for line, row in enumerate(rows, start=2):
        for h, j in index.items():
            cell = row[j].strip() if j < len(row) else ""
            try:
                columns[h].append(float(cell))
            except ValueError:
                shown = repr(cell) if cell else "missing"
                raise ValueError(f"{h} on line {line}{where} is {shown}, not a number; "
                                 "admissible: a number in every cell") from None
    return {h: np.array(v) for h, v in columns.items()}


def as_record(data: Any) -> Record:
    """A :class:`Record` from a Record, a path to a CSV file, a mapping or a DataFrame.

    A mapping or DataFrame holds ``t`` and one or more series; other keys are ignored.

    Raises
    ------
    ValueError
        As :class:`Record` and :func:`read_record`; a type that is none of these.
    """
    if isinstance(data, Record):
        return data
    if isinstance(data, (str, os.PathLike)):
        return read_record(data)
    if hasattr(data, "columns") and hasattr(data, "index"):  # a DataFrame
        frame = data
        data = {str(k): np.asarray(frame[k]) for k in frame.columns}
        if "t" not in data and getattr(frame.index, "name", None) == "t":
            data["t"] = np.asarray(frame.index)  # Solution.to_dataframe's index
    if not isinstance(data, Mapping):
        raise ValueError(f"data = {data!r:.60} is not a record; admissible: a path to a CSV "
                         "file, a mapping or DataFrame with t and series, or a Record")
    if "t" not in data:
        raise ValueError(f"no 't' in data (keys: {', '.join(map(str, data))}); admissible: "
                         f"t and one or more of {SERIES_HELP}")
    series = {str(k): v for k, v in data.items() if is_series(str(k))}
    return Record(data["t"], series)
