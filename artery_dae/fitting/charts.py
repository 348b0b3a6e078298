"""The figure of a fit: per series, the data against the fitted model, and the residuals.

Drawn on a :class:`matplotlib.figure.Figure`, never through pyplot (as
:mod:`artery_dae.plots`); imports matplotlib, so the fitting package does not import it.
"""

from __future__ import annotations

import os

import numpy as np
from matplotlib.figure import Figure

from .estimate import FitResult

_LABELS = {"R_mid": "R(x = L/2, t)", "p_mid": "p(x = L/2, t)"}


def fit_title(result: FitResult) -> str:
    """E.g. ``fit of c, gamma: c = 50.01 +- 0.02, gamma = 1.998 +- 0.004; n = 100,
    IDA rtol = 1e-07, jacobian fd``."""
    est = ", ".join(f"{p} = {result.estimates[p]:.5g} +- {result.std[p]:.2g}"
                    for p in result.params)
    spec = result.spec
    return (f"fit of {', '.join(result.params)}: {est}\n{spec.get('scenario')}, n = "
            f"{spec.get('n')}, {spec.get('method')} rtol = {spec.get('rtol'):g}; jacobian "
            f"{result.jacobian}; cost {result.cost:.4g}, {result.runs} runs, "
            f"{result.wall_s:.1f} s")


def plot_fit(result: FitResult, path: str | os.PathLike | None = None) -> Figure:
    """Data (points) and fitted model (line) of each series above its residuals (data -
    model) with the band -+ 2 sigma of its noise; written to ``path`` if given."""
    names = list(result.data)
    fig = Figure(figsize=(8, 2.6 * len(names) + 0.6), layout="constrained")
    axes = fig.subplots(2 * len(names), 1, sharex=True,
                        gridspec_kw={"height_ratios": [2, 1] * len(names)})
    t = result.t
    for k, name in enumerate(names):
        top, bottom = axes[2 * k], axes[2 * k + 1]
        label = _LABELS.get(name, name)
        top.plot(t, result.data[name], ".", ms=2, color="0.45", label="data")
        top.plot(t, result.fitted[name], lw=1.1, color="tab:blue", label="fitted model")
        top.set_ylabel(label, fontsize=8)
        top.legend(fontsize=7, loc="best")
        top.grid(alpha=0.3)
        sigma = result.noise[name]
        how = "estimated" if result.noise_estimated[name] else "given"
        bottom.plot(t, result.residuals[name], ".", ms=2, color="tab:red")
        bottom.axhline(0.0, color="0.3", lw=0.7)
        for s in (-2.0, 2.0):
            bottom.axhline(s * sigma, color="0.5", lw=0.7, ls="--")
        bottom.set_ylabel(f"residual\n(-+2 sigma, {how})", fontsize=8)
        bottom.grid(alpha=0.3)
        rms = float(np.sqrt(np.mean(result.residuals[name] ** 2)))
        bottom.text(0.99, 0.04, f"rms {rms:.3g}, sigma {sigma:.3g}", ha="right", va="bottom",
                    fontsize=7, transform=bottom.transAxes)
    axes[-1].set_xlabel("t (nondimensional; 0 = start of the run)")
    axes[0].set_title(fit_title(result), fontsize=8)
    if path is not None:
        fig.savefig(path, dpi=120)
    return fig
