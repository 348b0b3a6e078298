"""The whole linear spectrum of each grid layout against the continuum's dispersion relation.

For n = 50, 100, 200 (``--grids``) and each layout, the generalized
eigenproblem (dF/dy + s dF/dy') v = 0 about the static state is solved
densely, by the eigenvalues mu of (A + sigma B)^-1 B (s = sigma - 1/mu; the
algebraic components give mu = 0 and drop out). For each mode: frequency
St = Im(s) / 2 pi, decay rate -Re(s), the dominant wavenumber index m of its
R component (largest coefficient of its sine transform in x over the inner nodes,
:func:`dominant_wavenumber`; m = 1 is half a wave over the tube) and its grid-scale
energy fraction (upper half of the wavenumbers of the node index,
:func:`artery_dae.grid_modes.grid_scale_fraction`).

Layouts: "paper", "staggered" (the library's default), and for the layout
study the two halves of the staggered change on their own: "u-mid" (velocity
at the midpoints, T2 averaged as in the paper) and "T2-nodes" (the whole of
T2 at the nodes, elastic part included), from ``validation/layout_variants.py``.

The continuum curve is :func:`artery_dae.dispersion.continuum_dispersion` at
k = m pi / L (infinite uniform tube; the clamped ends shift the lowest modes
by a few per cent).

Writes ``validation/out/spectrum_{layout}_n{n}.csv`` (every mode) and
``spectrum.png`` (per layout: frequency and decay rate against the wavenumber
index, and decay rate against frequency; grid-scale modes as crosses), and
prints per layout and grid: the largest frequency whose decay rate is below 1,
the smallest decay rate, the number of oscillatory grid-scale modes.

Run: ``python -m validation.spectrum [--grids 50 100 200] [--c 50] [--gamma 2]``.
"""

from __future__ import annotations

import argparse
import csv
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from artery_dae import GridParameters, PhysicalParameters  # noqa: E402
from artery_dae.dispersion import continuum_dispersion  # noqa: E402
from artery_dae.ends import EndPressures  # noqa: E402
from artery_dae.grid_modes import finite_modes, grid_scale_fraction  # noqa: E402
from artery_dae.layouts import LAYOUTS  # noqa: E402
from artery_dae.newton import newton  # noqa: E402
from validation.layout_variants import VARIANTS  # noqa: E402

OUT = Path(__file__).parent / "out"


def static_state(cls, physics: PhysicalParameters, n: int):
    """The model ``cls`` on n cells and its static state under uniform p_ref (continuation)."""
    # the layout whose model the class is (a study variant of the staggered layout: its)
    layout = next((name for name, (_, model) in LAYOUTS.items() if model is cls), "staggered")
    grid = GridParameters(n=n, layout=layout)
    steady = cls(physics.replace(Re=1.0), grid, EndPressures(0.0, 0.0))
    zero = np.zeros(steady.size)
    y = steady.flat_state()
    for frac in (0.25, 0.5, 0.75, 1.0):
        steady.ends = EndPressures(frac * physics.p_ref, frac * physics.p_ref)
        result = newton(lambda z: steady.residual(0.0, z, zero),
                        lambda z: steady.to_banded(steady.jacobian_values(0.0, z, zero)[0]),
                        y, (steady.lband, steady.uband), ftol=1e-11)
        if not result.converged:
            raise RuntimeError(f"no static state for {cls.__name__}, n = {n}: {result.message}")
        y = result.z
    return cls(physics, grid, EndPressures(physics.p_ref, physics.p_ref)), y


def dominant_wavenumber(v: np.ndarray, x: np.ndarray, L: float) -> int:
    """The m = 1..n - 1 of the largest |c_m|^2, c_m = sum_i w_i v_i sin(m pi x_i / L), of a
    nodal field v on the inner nodes x_1..x_(n-1) (complex: the real and imaginary parts'
    energies added), w_i = (x_(i+1) - x_(i-1)) / 2 the trapezoid weights; 0 if v = 0.

    The sine transform in x, not in the node index: on the uniform grid the two are the
    same (DST-I, up to the factor 2 dx), but on staggered4's graded grid a wave
    sin(m pi x / L) is, in the node index, a frequency-modulated sine whose energy the
    index transform spreads over the side bands m +- 2, m +- 4, ... (Jacobi-Anger, index
    0.4 m for the stretch 0.8), so that its maximum names the modes 4, 5, ... wrongly
    (docs/layouts.md, "Highest resolved wavenumber").
    """
    n = x.size - 1
    w = 0.5 * (x[2:] - x[:-2])
    basis = np.sin(np.arange(1, n)[:, None] * np.pi * x[None, 1:-1] / L)
    c = np.abs(basis @ (w * v.real)) ** 2 + np.abs(basis @ (w * np.imag(v))) ** 2
    return int(np.argmax(c)) + 1 if c.sum() > 0 else 0


def spectrum(cls, physics: PhysicalParameters, n: int, sigma: float = 0.5) -> list[dict]:
    """All finite modes with St > 0 of the model class ``cls`` on n cells."""
    model, y = static_state(cls, physics, n)
    s, V = finite_modes(model, y, sigma)
    rows = []
    R_idx = model.layout.indices("R")
    for j in np.flatnonzero(s.imag > 1e-9):
        v_R = V[R_idx, j]
        rows.append({
            "n": n, "St": s[j].imag / (2 * np.pi), "decay_rate": -s[j].real,
            "wavenumber": dominant_wavenumber(v_R, model.layout.x, model.layout.L),
            "grid_scale": grid_scale_fraction(v_R),
        })
    return sorted(rows, key=lambda r: r["St"])


def describe(rows: list[dict]) -> dict:
    """The summary figures of one spectrum."""
    osc = [r for r in rows if 2 * np.pi * r["St"] > abs(r["decay_rate"])]
    grid = [r for r in osc if r["grid_scale"] > 0.5]
    weak = [r["St"] for r in rows if r["decay_rate"] < 1.0]
    return {"modes": len(rows), "oscillatory": len(osc), "grid_scale": len(grid),
            "largest_St_decay_below_1": max(weak) if weak else None,
            "min_decay_rate": min(r["decay_rate"] for r in rows),
            "largest_St": max(r["St"] for r in rows)}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--grids", type=int, nargs="+", default=[50, 100, 200])
    parser.add_argument("--layouts", nargs="+", default=list(VARIANTS), choices=list(VARIANTS))
    parser.add_argument("--c", type=float, default=50.0)
    parser.add_argument("--gamma", type=float, default=2.0)
    args = parser.parse_args()
    OUT.mkdir(parents=True, exist_ok=True)
    physics = PhysicalParameters(c=args.c, gamma=args.gamma)
    fig, axes = plt.subplots(3, len(args.layouts), figsize=(4.2 * len(args.layouts), 11),
                             layout="constrained", squeeze=False)
    n_max = max(args.grids)
    m = np.arange(1, n_max)
    cont = continuum_dispersion(physics, m * np.pi / physics.L)[:, 2]
    for col, name in enumerate(args.layouts):
        a1, a2, a3 = axes[0, col], axes[1, col], axes[2, col]
        for n in args.grids:
            rows = spectrum(VARIANTS[name], physics, n)
            with open(OUT / f"spectrum_{name}_n{n}.csv", "w", newline="") as fh:
                w = csv.DictWriter(fh, fieldnames=list(rows[0]))
                w.writeheader()
                w.writerows(rows)
            d = describe(rows)
            weak = d["largest_St_decay_below_1"]
            print(f"{name:9s} n = {n:4d}: {d['modes']} modes, {d['oscillatory']} oscillatory, "
                  f"{d['grid_scale']} of them grid-scale; largest St with decay rate < 1: "
                  f"{'none' if weak is None else f'{weak:.1f}'}; smallest decay rate "
                  f"{d['min_decay_rate']:.3g}; largest St {d['largest_St']:.0f}")
            # Grid-scale modes (more than half their energy in the upper half of
            # the wavenumbers) are drawn as crosses.
            for sel, marker in ((False, "."), (True, "x")):
                pts = [r for r in rows if (r["grid_scale"] > 0.5) == sel]
                label = f"n = {n}" + (", grid-scale" if sel else "")
                colour = f"C{args.grids.index(n)}"
                k = [r["wavenumber"] for r in pts]
                dec = [max(r["decay_rate"], 1e-5) for r in pts]
                a1.loglog(k, [r["St"] for r in pts], marker, ms=3, color=colour, label=label)
                a2.loglog(k, dec, marker, ms=3, color=colour, label=label)
                a3.loglog([r["St"] for r in pts], dec, marker, ms=3, color=colour, label=label)
        a2.loglog(m, -cont.real, "k-", lw=0.8, label="continuum")
        a3.loglog(cont.imag / (2 * np.pi), -cont.real, "k-", lw=0.8, label="continuum")
        for ax in (a2, a3):
            ax.axhline(1.0, color="grey", lw=0.5, ls=":")
            ax.set_ylabel("decay rate")
            ax.legend(fontsize=6)
        a2.set_xlabel("dominant wavenumber index m of v_R")
        a3.set_xlabel("St")
        a1.loglog(m, cont.imag / (2 * np.pi), "k-", lw=0.8, label="continuum")
        a1.set_title(name)
        a1.set_xlabel("dominant wavenumber index m of v_R")
        a1.set_ylabel("St")
        a1.legend(fontsize=6)
    fig.suptitle(f"linear spectra, c = {args.c:g}, gamma = {args.gamma:g} "
                 "(decay rates below 1e-5 drawn at 1e-5)")
    fig.savefig(OUT / "spectrum.png", dpi=110)
    plt.close(fig)
    print(f"wrote spectrum_*.csv and spectrum.png into {OUT}")


if __name__ == "__main__":
    main()
