"""Figures of a Solution.

Drawn on :class:`matplotlib.figure.Figure` objects, never through pyplot:
importing or calling this module does not touch matplotlib's global state
(the backend of a notebook or an application stays as it is), and needs no
screen. Each plot function returns its Figure and writes it to ``path`` if
given; :func:`write_figures` writes those of ``artery-dae run``. All
quantities are nondimensional, as in the model.

The CLI imports this module only when it plots (matplotlib takes about 0.3 s
to import).
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
from matplotlib.colors import SymLogNorm
from matplotlib.figure import Figure

from .analysis import P_MIN_FRACTION, settled_profile
from .solution import Solution

#: The space-time figure's colour scale is logarithmic down to this fraction of the
#: largest deviation, linear below (matplotlib's SymLogNorm linthresh).
SPACETIME_DECADES = 4

_METHOD_NAMES = {"ida": "IDA", "trapezoid": "trapezoid"}


def run_title(sol: Solution) -> str:
    """The title of a run's figures: scenario and its parameters, physics, grid, method.

    For example ``relaxation, dp = 1; c = 50, gamma = 2, n = 200, staggered; IDA,
    rtol = 1e-06`` or ``forced at x = L, St = 6.14, eps = 1, dp = 1; ...;
    trapezoid, dt = 0.001``, on two lines; a partial run's (``success`` False) has
    :func:`partial_note` above them.
    """
    sc, ph = sol.scenario, sol.physics
    if sc.kind == "forced":
        where = "x = L" if sc.end == "right" else "x = 0"
        scenario = f"forced at {where}, St = {sc.St:g}, eps = {sc.eps:g}, dp = {sc.dp:g}"
    else:
        scenario = f"relaxation, dp = {sc.dp:g}"
    if sc.outflow == "resistance":
        scenario += f", outflow resistance r_out = {sc.r_out:g}"
    method = _METHOD_NAMES.get(sol.method, sol.method)
    # The trapezoid's options hold a Newton rtol too: its step is what identifies the run.
    key = "dt" if sol.method == "trapezoid" else "rtol"
    if key in sol.options:
        method += f", {key} = {sol.options[key]:g}"
    title = (f"{scenario}\nc = {ph.c:g}, gamma = {ph.gamma:g}, n = {sol.grid.n}, "
             f"{sol.grid.layout} layout; {method}")
    return title if sol.success else f"{partial_note(sol)}\n{title}"


def partial_note(sol: Solution) -> str:
    """``partial: t reached 0.42 of 10 (step budget ... exhausted)``: the first line of a
    failed or interrupted run's titles (the requested end from ``stats["t_end"]``; a
    file saved before it was recorded names none)."""
    reached = sol.stats.get("t_reached", float(sol.t[-1]) if sol.t.size else float("nan"))
    end = sol.stats.get("t_end")
    return (f"partial: t reached {reached:.4g}" + (f" of {end:g}" if end is not None else "")
            + f" ({sol.message})")


def _finish(fig: Figure, path: str | os.PathLike | None) -> Figure:
    if path is not None:
        fig.savefig(path, dpi=120)
    return fig


def _axes(size: tuple[float, float]):
    fig = Figure(figsize=size, layout="constrained")
    return fig, fig.subplots()


def plot_R_mid(sol: Solution, path: str | os.PathLike | None = None) -> Figure:
    """R(L/2, t) against t, as in the paper's Fig. 1; written to ``path`` if given."""
    fig, ax = _axes((7, 3.5))
    ax.plot(sol.t, sol.R_mid, lw=1.2)
    ax.set_xlabel("t (nondimensional)")
    ax.set_ylabel(f"R(x = {sol.x[sol.mid]:g}, t) (nondimensional)")
    ax.set_title(run_title(sol), fontsize=9)
    ax.grid(alpha=0.3)
    return _finish(fig, path)


def pressure_curves(sol: Solution) -> dict[str, np.ndarray]:
    """The transmural pressures of :func:`plot_p_mid`, by label.

    p(L/2, t) always; each end whose pressure changes during the run (the
    forced end, a resistance outflow); at a prescribed constant end pressure
    the curve would be flat (p_ref, drawn as a reference line instead).
    """
    curves = {f"p(x = {sol.x[sol.mid]:g}, t)": sol.p_mid}
    for name, j in (("x = 0", 0), ("x = L", -1)):
        series = sol.p[:, j]
        if series.size and np.ptp(series) > 1e-12 * max(1.0, abs(sol.physics.p_ref)):
            curves[f"p({name}, t)"] = series
    return curves


def plot_p_mid(sol: Solution, path: str | os.PathLike | None = None) -> Figure:
    """The transmural pressure at mid-tube, and at the ends where it varies, against t.

    A dotted line marks p_ref; when the pressure comes within twice the
    warning threshold of zero (:data:`artery_dae.analysis.P_MIN_FRACTION` p_ref)
    the threshold is drawn too. Written to ``path`` if given.
    """
    fig, ax = _axes((7, 3.5))
    curves = pressure_curves(sol)
    for k, (label, series) in enumerate(curves.items()):
        ax.plot(sol.t, series, lw=1.3 if k == 0 else 0.9, label=label)
    p_ref = sol.physics.p_ref
    ax.axhline(p_ref, color="0.4", lw=0.8, ls=":", label=f"p_ref = {p_ref:g}")
    low = P_MIN_FRACTION * p_ref
    if min(float(s.min()) for s in curves.values()) < 2.0 * low:
        ax.axhline(low, color="tab:red", lw=0.8, ls="--",
                   label=f"{P_MIN_FRACTION:g} p_ref (warning)")
    ax.set_xlabel("t (nondimensional)")
    ax.set_ylabel("transmural pressure p (nondimensional)")
    ax.set_title(run_title(sol), fontsize=9)
    ax.legend(fontsize=8, loc="best")
    ax.grid(alpha=0.3)
    return _finish(fig, path)


def plot_spacetime(sol: Solution, path: str | os.PathLike | None = None) -> Figure:
    """R(x, t) minus the profile it settles about, over the whole run, on a log scale.

    The reference is :func:`artery_dae.analysis.settled_profile`: the time
    mean over the last forcing periods (forced) or the last natural period
    (relaxation), so that a forced run shows its steady oscillation and a
    relaxation run its transient (R - 1 itself is dominated by the steady
    bulge and the layers at the clamped ends). The colour scale is a
    symmetric log norm, logarithmic over :data:`SPACETIME_DECADES` decades
    below the largest deviation and linear under that: the relaxation decays
    exponentially (e^-12 over the default run), so a linear scale shows
    nothing after a few periods, while on the log scale each decade of decay
    takes the same colour step. A deviation scaled by its envelope would show
    the shape at late times but hide the amplitude. Below the linear
    threshold the deviation is at the level of the solver's error (IDA's
    rtol = 1e-6 on R ~ 1 against a peak of ~1e-2). Written to ``path`` if given.
    """
    ref, how = settled_profile(sol)
    dev = sol.R - ref
    vmax = float(np.abs(dev).max()) or 1.0
    norm = SymLogNorm(linthresh=vmax * 10.0**-SPACETIME_DECADES, linscale=0.5,
                      vmin=-vmax, vmax=vmax, base=10)
    fig, ax = _axes((7, 4.5))
    mesh = ax.pcolormesh(sol.x, sol.t, dev, shading="auto", cmap="RdBu_r", norm=norm,
                         rasterized=True)
    top = int(np.floor(np.log10(vmax)))
    ticks = [10.0**e for e in range(top - SPACETIME_DECADES + 1, top + 1)]
    fig.colorbar(mesh, ax=ax, ticks=[-t for t in reversed(ticks)] + [0.0] + ticks,
                 label=f"R(x, t) - R_settled(x) (symmetric log scale)\nR_settled: {how}")
    ax.set_xlabel("x (nondimensional)")
    ax.set_ylabel("t (nondimensional)")
    ax.set_ylim(float(sol.t[0]), float(sol.t[-1]))
    ax.set_title(run_title(sol), fontsize=9)
    return _finish(fig, path)


#: The figures of ``artery-dae run``: file name, plot function.
RUN_FIGURES = {
    "R_mid_png": ("R_mid.png", plot_R_mid),
    "p_mid_png": ("p_mid.png", plot_p_mid),
    "R_spacetime_png": ("R_spacetime.png", plot_spacetime),
}


def write_figures(sol: Solution, folder: str | os.PathLike) -> dict[str, str]:
    """Write the figures of ``artery-dae run`` into ``folder``: R_mid.png, p_mid.png,
    R_spacetime.png.

    Returns
    -------
    dict
        The files written, by key of :data:`RUN_FIGURES` (none for a solution with
        fewer than two output times).

    Raises
    ------
    ValueError
        ``folder`` is not an existing folder.
    """
    folder = Path(folder)
    if not folder.is_dir():
        raise ValueError(f"folder = {os.fspath(folder)!r} is not a folder; admissible: an "
                         "existing folder")
    if sol.t.size < 2:
        return {}
    files = {}
    for key, (name, plot) in RUN_FIGURES.items():
        files[key] = str(folder / name)
        plot(sol, files[key])
    return files
