"""The studies into a folder: what ``artery-dae converge`` and ``compare`` write, as
library calls that print nothing.

:func:`convergence_to_folder` writes convergence.csv, convergence.json and (with plots)
convergence.png; :func:`work_precision_to_folder` appends work_precision.csv as each point
is measured and writes work_precision.json and work_precision.png. Each creates the
folder first (an unusable one is refused before any run) and clears the files an
earlier run of the same study left (:func:`artery_dae.folder.output_folder`).
"""

from __future__ import annotations

import csv
import json
import os
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

from ..folder import output_folder
from ..spec import RunSpec
from .charts import plot_convergence, plot_work_precision
from .convergence import ROW_FIELDS, ConvergenceResult, convergence
from .work_precision import MAX_WALL_S, Method, WorkPrecisionResult, work_precision


def write_rows(path: str | os.PathLike, rows: list[dict[str, Any]], fields: Sequence[str]
               ) -> None:
    """A CSV table of ``rows`` with the columns ``fields`` (None as an empty cell)."""
    with open(path, "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(fields), extrasaction="ignore")
        w.writeheader()
        w.writerows({k: "" if r.get(k) is None else r[k] for k in fields} for r in rows)


def convergence_to_folder(
    spec: RunSpec, out: str | os.PathLike, quantities: Sequence[str], *,
    time_rtol: float, grids=None, rtols=None, dts=None, plots: bool = True,
    clock: Callable[[], float] = time.perf_counter,
) -> tuple[ConvergenceResult, dict[str, Any]]:
    """:func:`~artery_dae.studies.convergence` of ``spec`` into the folder ``out``.

    Returns
    -------
    (ConvergenceResult, dict)
        The result and convergence.json's content (with ``files`` and ``wall_s``, the
        seconds of ``clock``).

    Raises
    ------
    ValueError
        Bad arguments or an unusable folder. RuntimeError: a run failed (the folder is
        created, nothing written in it).
    """
    folder = output_folder(out, "converge")
    start = clock()
    result = convergence(spec, quantities, time_rtol=time_rtol, grids=grids, rtols=rtols,
                         dts=dts)
    files = {"table": str(folder / "convergence.csv"),
             "result": str(folder / "convergence.json")}
    write_rows(folder / "convergence.csv", result.rows(), ROW_FIELDS)
    if plots:
        files["figure"] = str(folder / "convergence.png")
        plot_convergence(result, files["figure"])
    doc = {**result.to_dict(), "files": files, "wall_s": clock() - start}
    (folder / "convergence.json").write_text(json.dumps(doc, indent=2) + "\n")
    return result, doc


def work_precision_to_folder(
    spec: RunSpec, out: str | os.PathLike, methods: Sequence[Method], *,
    reference_rtol: float, max_wall_s: float | None = None, progress=None,
    repeats: int = 1, plots: bool = True, clock: Callable[[], float] = time.perf_counter,
    reference_refine: int = 1, reference_layout: str | None = None,
) -> tuple[WorkPrecisionResult, dict[str, Any]]:
    """:func:`~artery_dae.studies.work_precision` of ``spec`` into the folder ``out``
    (``max_wall_s`` None or 0: :data:`~artery_dae.studies.MAX_WALL_S`; ``progress(point)``
    after each point, as it is appended to work_precision.csv; ``reference_refine`` and
    ``reference_layout`` as :func:`~artery_dae.studies.work_precision`'s).

    Returns
    -------
    (WorkPrecisionResult, dict)
        The result and work_precision.json's content (with ``spec``, ``files`` and
        ``wall_s``, the seconds of ``clock``).
    """
    folder = output_folder(out, "compare")
    table = Path(folder) / "work_precision.csv"  # cleared above: appended as measured
    start = clock()
    result = work_precision(spec, methods, reference_rtol=reference_rtol, out=table,
                            max_wall_s=max_wall_s or MAX_WALL_S, progress=progress,
                            repeats=repeats, reference_refine=reference_refine,
                            reference_layout=reference_layout)
    files = {"table": str(table), "result": str(folder / "work_precision.json")}
    if plots:
        files["figure"] = str(folder / "work_precision.png")
        plot_work_precision(result.points, files["figure"],
                            title=f"{spec.label()}; reference IDA rtol {reference_rtol:g}"
                            + (f" on {reference_refine} n ({reference_layout or spec.layout})"
                               if reference_refine > 1 else ""))
    doc = {"spec": spec.to_dict(), **result.to_dict(), "files": files,
           "wall_s": clock() - start}
    (folder / "work_precision.json").write_text(json.dumps(doc, indent=2) + "\n")
    return result, doc
