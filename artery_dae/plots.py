"""Figures of a Solution.

Drawn on :class:`matplotlib.figure.Figure` objects, never through pyplot:
importing or calling this module does not touch matplotlib's global state
(the backend of a notebook or an application stays as it is), and needs no
screen. Each function returns its Figure and writes it to ``path`` if given.
"""

from __future__ import annotations

import os

import numpy as np
from matplotlib.figure import Figure

from .solution import Solution


def _title(sol: Solution) -> str:
    ph = sol.physics
    return (f"{sol.scenario.kind}, c = {ph.c:g}, gamma = {ph.gamma:g}, n = {sol.grid.n}, "
            f"{sol.method}")


def _finish(fig: Figure, path: str | os.PathLike | None) -> Figure:
    if path is not None:
        fig.savefig(path, dpi=120)
    return fig


def plot_R_mid(sol: Solution, path: str | os.PathLike | None = None) -> Figure:
    """R(L/2, t) against t, as in the paper's Fig. 1; written to ``path`` if given."""
    fig = Figure(figsize=(7, 3.5), layout="constrained")
    ax = fig.subplots()
    ax.plot(sol.t, sol.R_mid, lw=1.2)
    ax.set_xlabel("t")
    ax.set_ylabel(f"R(x = {sol.x[sol.mid]:g}, t)")
    ax.set_title(_title(sol), fontsize=10)
    ax.grid(alpha=0.3)
    return _finish(fig, path)


def plot_spacetime(sol: Solution, path: str | os.PathLike | None = None) -> Figure:
    """R(x, t) - R(x, t_last) as a space-time picture of the transient.

    The deviation from the last state shows the transient; R - 1 itself is
    dominated by the steady bulge and the layers at the clamped ends.  The
    time axis stops once the deviation has fallen below 1 % of its peak.
    Written to ``path`` if given.
    """
    dev = sol.R - sol.R[-1]
    size = np.abs(dev).max(axis=1)
    vmax = float(size.max()) or 1.0
    alive = np.flatnonzero(size >= 0.01 * vmax)
    k_end = sol.t.size if alive.size == 0 else min(sol.t.size, int(1.2 * alive[-1]) + 2)
    k_end = max(k_end, min(sol.t.size, 2))
    fig = Figure(figsize=(7, 4), layout="constrained")
    ax = fig.subplots()
    mesh = ax.pcolormesh(sol.x, sol.t[:k_end], dev[:k_end], shading="auto", cmap="RdBu_r",
                         vmin=-vmax, vmax=vmax, rasterized=True)
    fig.colorbar(mesh, ax=ax, label=f"R(x, t) - R(x, t = {sol.t[-1]:g})")
    ax.set_xlabel("x")
    ax.set_ylabel("t")
    ax.set_title(_title(sol), fontsize=10)
    return _finish(fig, path)
