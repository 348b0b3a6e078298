"""A record in physical units: CSV columns with their units in brackets, read into model units.

A physical record's header gives each column's unit: ``t [s]``, ``P_mid [mmHg]``,
``R_mid [mm]`` (pressure is the transmural pressure, the outside at 0, as the scenes'
docs/units.md). :func:`read_physical_record` converts every column with
:mod:`artery_dae.units` (pint, loaded on first use) to SI and then with a scene's
:class:`~artery_dae.scaling.Scaling` to the model's units, into the
:class:`~artery_dae.fitting.record.Record` that :func:`~artery_dae.fitting.fit` takes:

==========================  ========  ==============
column                      kind      model series
==========================  ========  ==============
``t``                       time      t
``P_mid`` (or ``p_mid``)    pressure  p_mid
``R_mid`` (or ``r_mid``)    length    R_mid
==========================  ========  ==============

Time t = 0 is the start of the scene's run (see :func:`artery_dae.fitting.scene.fit_scene`).
"""

from __future__ import annotations

import csv
import os
import re
from pathlib import Path

from artery_dae import units
from artery_dae.scaling import Scaling

from .record import Record, read_table, table_columns

#: A column name with its unit: ``P_mid [mmHg]``.
_WITH_UNIT = re.compile(r"^(?P<name>[^\[\]]*?)\s*\[(?P<unit>[^\[\]]+)\]$")
#: Physical column name -> (model series name, dimension / scaling kind).
COLUMNS = {"t": ("t", "time"), "P_mid": ("p_mid", "pressure"), "p_mid": ("p_mid", "pressure"),
           "R_mid": ("R_mid", "length"), "r_mid": ("R_mid", "length")}
_KIND = dict(COLUMNS.values())
PHYSICAL_HELP = "t [s] and one or more of P_mid [mmHg], R_mid [mm] (any unit of that kind)"


def split_unit(column: str) -> tuple[str, str | None]:
    """``"P_mid [mmHg]"`` -> ``("P_mid", "mmHg")``; a name without brackets -> (name, None)."""
    match = _WITH_UNIT.match(column.strip())
    if match is None:
        return column.strip(), None
    return match.group("name").strip(), match.group("unit").strip()


def is_physical(header: list[str]) -> bool:
    """Whether a header gives some column a unit (a physical record)."""
    return any(split_unit(h)[1] is not None for h in header)


def read_physical_record(path: str | os.PathLike, scaling: Scaling) -> Record:
    """Read a CSV record in physical units into a model-unit :class:`Record`.

    Parameters
    ----------
    path : path
        A CSV file whose header names ``t [unit]`` and one or more of ``P_mid [unit]``,
        ``R_mid [unit]`` (:data:`COLUMNS`; any unit of the dimension, e.g. ms, kPa, mm);
        other columns are ignored.
    scaling : Scaling
        The scene's map to model units (time R0 / U0, pressure rho U0^2, length R0).

    Returns
    -------
    Record
        t, p_mid, R_mid in model units; ``source`` the file.

    Raises
    ------
    OSError
        The file cannot be read.
    ValueError
        A known column without a unit (naming it), a unit of the wrong dimension or not a
        unit, no t or no series column, and the checks of :class:`Record`.
    """
    path = Path(path)
    where = f" in {path}"
    header, rows = read_table(path)
    index: dict[str, int] = {}
    unit_of: dict[str, str] = {}
    label: dict[str, str] = {}
    for j, column in enumerate(header):
        name, unit = split_unit(column)
        if name not in COLUMNS:
            continue
        if unit is None:
            raise ValueError(f"column {column!r}{where} has no unit; admissible: every column "
                             f"of a physical record with its unit in brackets ({PHYSICAL_HELP})")
        model_name = COLUMNS[name][0]
        if model_name in index:
            raise ValueError(f"column {column!r}{where} repeats {model_name}; admissible: "
                             "one column of each")
        index[model_name], unit_of[model_name], label[model_name] = j, unit, column
    if "t" not in index or len(index) < 2:
        missing = "t" if "t" not in index else "a series column"
        raise ValueError(f"no {missing}{where} (columns: {', '.join(header)}); admissible: "
                         f"{PHYSICAL_HELP}")
    raw = table_columns(rows, index, where)
    model = {}
    for name, values in raw.items():
        kind = _KIND[name]
        try:
            si = units.to_si(values, kind, unit_of[name])
        except ValueError as exc:
            raise ValueError(f"column {label[name]!r}{where}: {exc}") from None
        model[name] = scaling.to_model(si, kind)
    t = model.pop("t")
    return Record(t, model, source=str(path))


def write_physical_record(record: Record, path: str | os.PathLike, scaling: Scaling,
                          unit: dict[str, str] | None = None) -> Path:
    """Write a model-unit record (t, p_mid, R_mid) as a physical CSV, the inverse of
    :func:`read_physical_record` (17 significant digits).

    Parameters
    ----------
    unit : mapping, optional
        The unit per kind; default ``{"time": "s", "pressure": "mmHg", "length": "mm"}``.
    """
    unit = {"time": "s", "pressure": "mmHg", "length": "mm", **(unit or {})}
    names = {"p_mid": ("P_mid", "pressure"), "R_mid": ("R_mid", "length")}
    bad = [k for k in record.series if k not in names]
    if bad:
        raise ValueError(f"series {bad[0]!r} has no physical column; admissible: "
                         f"{', '.join(names)}")
    columns = {f"t [{unit['time']}]": units.from_si(
        scaling.from_model(record.t, "time"), "time", unit["time"])}
    for k, v in record.series.items():
        label, kind = names[k]
        columns[f"{label} [{unit[kind]}]"] = units.from_si(scaling.from_model(v, kind), kind,
                                                           unit[kind])
    path = Path(path)
    with path.open("w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(list(columns))
        for row in zip(*columns.values(), strict=True):
            w.writerow([repr(float(v)) for v in row])
    return path
