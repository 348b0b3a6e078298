"""Charts of the studies, drawn on :class:`matplotlib.figure.Figure` objects (never pyplot).

As :mod:`artery_dae.plots`: each function returns its Figure and writes it to
``path`` if given.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from typing import Any

import numpy as np
from matplotlib.figure import Figure

from .convergence import ConvergenceResult

#: The errors of a work-precision point, and their axis labels.
ERROR_LABELS = {"final_error": "final-time error max_x |R(x,T) - R_ref|",
                "mid_error": "max_t |R(L/2,t) - R_ref(L/2,t)|",
                "l2_error": "L2 error of R over the outputs",
                "max_error": "max_x,t |R - R_ref|",
                "mid_p_error": "max_t |p(L/2,t) - p_ref(L/2,t)|"}


def _finish(fig: Figure, path: str | os.PathLike | None) -> Figure:
    if path is not None:
        fig.savefig(path, dpi=120)
    return fig


def plot_work_precision(
    points: Sequence[dict[str, Any]],
    path: str | os.PathLike | None = None,
    errors: Sequence[str] = ("mid_error", "l2_error", "final_error"),
    title: str | None = None,
) -> Figure:
    """Error against CPU time, log-log, one line per method family (one panel per error).

    Points whose status is not "ok" (failed, wall limit) are left out.

    Raises
    ------
    ValueError
        An error name that is not one of :data:`ERROR_LABELS`.
    """
    for name in errors:
        if name not in ERROR_LABELS:
            raise ValueError(f"errors = {name!r} is not known; admissible: "
                             f"{', '.join(ERROR_LABELS)}")
    fig = Figure(figsize=(5 * len(errors), 4.5), layout="constrained")
    axes = np.atleast_1d(fig.subplots(1, len(errors)))
    ok = [p for p in points if p.get("status") == "ok" and p.get("cpu_s")]
    families = list(dict.fromkeys(p["family"] for p in ok))
    for ax, name in zip(axes, errors, strict=True):
        for family in families:
            sel = sorted((p for p in ok if p["family"] == family and p.get(name)),
                         key=lambda p: p["cpu_s"])
            ax.loglog([p["cpu_s"] for p in sel], [p[name] for p in sel], "o-", ms=4,
                      label=family)
        ax.set_xlabel("CPU seconds")
        ax.set_ylabel(ERROR_LABELS[name])
        ax.grid(True, which="both", lw=0.3)
    if families:
        axes[0].legend(fontsize=8)
    if title:
        fig.suptitle(title, fontsize=10)
    return _finish(fig, path)


def plot_convergence(result: ConvergenceResult, path: str | os.PathLike | None = None
                     ) -> Figure:
    """Successive differences d_k against the step h_k of each quantity, log-log, with a
    slope-2 guide (grids, dts) through the finest difference."""
    fig = Figure(figsize=(6, 4.5), layout="constrained")
    ax = fig.subplots()
    h = np.asarray(result.h[:-1], dtype=float)
    for q in result.quantities.values():
        d = np.asarray(q.differences, dtype=float)
        ax.loglog(h, d, "o-", label=f"{q.name}: |q(h) - q(h/r)|")
    if result.refine != "rtol" and result.quantities:
        last = next(iter(result.quantities.values())).differences[-1]
        if last > 0:
            ax.loglog(h, last * (h / h[-1]) ** 2, "k:", label="slope 2")
    ax.set_xlabel({"grid": "dx = L / n", "rtol": "IDA rtol", "dt": "trapezoid dt"}
                  [result.refine])
    ax.set_ylabel("successive difference")
    ax.grid(True, which="both", lw=0.3)
    ax.legend(fontsize=8)
    ax.set_title(f"{result.label()}\n{result.method}", fontsize=8)
    return _finish(fig, path)
