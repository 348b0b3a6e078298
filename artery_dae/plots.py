"""Figures of a Solution (matplotlib, written to files; no screen needed)."""

from __future__ import annotations

import os

import matplotlib
import numpy as np

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from .solution import Solution  # noqa: E402


def _title(sol: Solution) -> str:
    ph = sol.physics
    return (f"{sol.scenario.kind}, c = {ph.c:g}, gamma = {ph.gamma:g}, n = {sol.grid.n}, "
            f"{sol.method}")


def plot_R_mid(sol: Solution, path: str | os.PathLike) -> None:
    """R(L/2, t) against t, as in the paper's Fig. 1."""
    fig, ax = plt.subplots(figsize=(7, 3.5), layout="constrained")
    ax.plot(sol.t, sol.R_mid, lw=1.2)
    ax.set_xlabel("t")
    ax.set_ylabel(f"R(x = {sol.x[sol.mid]:g}, t)")
    ax.set_title(_title(sol), fontsize=10)
    ax.grid(alpha=0.3)
    fig.savefig(path, dpi=120)
    plt.close(fig)


def plot_spacetime(sol: Solution, path: str | os.PathLike) -> None:
    """R(x, t) - R(x, t_last) as a space-time picture of the transient.

    The deviation from the last state shows the transient; R - 1 itself is
    dominated by the steady bulge and the layers at the clamped ends.  The
    time axis stops once the deviation has fallen below 1 % of its peak.
    """
    dev = sol.R - sol.R[-1]
    size = np.abs(dev).max(axis=1)
    vmax = float(size.max()) or 1.0
    alive = np.flatnonzero(size >= 0.01 * vmax)
    k_end = sol.t.size if alive.size == 0 else min(sol.t.size, int(1.2 * alive[-1]) + 2)
    k_end = max(k_end, min(sol.t.size, 2))
    fig, ax = plt.subplots(figsize=(7, 4), layout="constrained")
    mesh = ax.pcolormesh(sol.x, sol.t[:k_end], dev[:k_end], shading="auto", cmap="RdBu_r",
                         vmin=-vmax, vmax=vmax, rasterized=True)
    fig.colorbar(mesh, ax=ax, label=f"R(x, t) - R(x, t = {sol.t[-1]:g})")
    ax.set_xlabel("x")
    ax.set_ylabel("t")
    ax.set_title(_title(sol), fontsize=10)
    fig.savefig(path, dpi=120)
    plt.close(fig)
