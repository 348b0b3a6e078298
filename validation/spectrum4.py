"""The linear spectrum of the fourth-order layout over gamma in [0, 8] and c in [5, 1000]
(issue 23, build item 2): growing modes, grid-scale modes and the highest resolved
wavenumber, against the second-order layout on the same grid.

The dense generalized eigenproblem of ``validation/spectrum.py`` (every finite mode about
the static state). Per (layout, n, c, gamma): the largest growth rate max(-decay) (a mode
grows if it is > 1e-9), the oscillatory grid-scale modes (more than half of the DST
energy of R in the upper half of the wavenumbers) and the smallest decay rate among
them, and the highest resolved wavenumber: the largest m such that every mode of
dominant wavenumber <= m has its frequency within ``RESOLVED`` (relative) of the
continuum's at k = m pi / L (:func:`artery_dae.dispersion.continuum_dispersion`).

Run: python -m validation.spectrum4 [--grids 50 100]; prints one JSON line per case and
a table; about a minute.
"""

from __future__ import annotations

import argparse
import json

import numpy as np

from artery_dae import PhysicalParameters
from artery_dae.dispersion import continuum_dispersion
from artery_dae.layouts import LAYOUTS
from validation.spectrum import spectrum

GAMMAS = (0.0, 0.1, 0.5, 1.0, 2.0, 4.0, 8.0)
CS = (5.0, 20.0, 100.0, 1000.0)
RESOLVED = 0.01


def resolved_wavenumber(rows: list[dict], physics: PhysicalParameters) -> int:
    """The largest m with every mode of wavenumber <= m within RESOLVED of the continuum."""
    best = 0
    for m in sorted({r["wavenumber"] for r in rows}):
        cont = continuum_dispersion(physics, m * np.pi / physics.L)
        St_c = np.max(np.abs(np.imag(cont))) / (2 * np.pi)
        mine = [r["St"] for r in rows if r["wavenumber"] == m]
        if St_c > 0 and all(abs(St / St_c - 1) <= RESOLVED for St in mine):
            best = m
        else:
            break
    return best


def case(layout: str, n: int, c: float, gamma: float) -> dict:
    physics = PhysicalParameters(c=c, gamma=gamma)
    rows = spectrum(LAYOUTS[layout][1], physics, n)
    osc = [r for r in rows if 2 * np.pi * r["St"] > abs(r["decay_rate"])]
    grid = [r for r in osc if r["grid_scale"] > 0.5]
    growth = max(-r["decay_rate"] for r in rows)
    return {"layout": layout, "n": n, "c": c, "gamma": gamma, "modes": len(rows),
            "max_growth": float(growth), "growing": bool(growth > 1e-9),
            "grid_scale_oscillatory": len(grid),
            "grid_scale_min_decay": min((float(r["decay_rate"]) for r in grid), default=None),
            "resolved_wavenumber": resolved_wavenumber(rows, physics)}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--grids", type=int, nargs="+", default=[50])
    parser.add_argument("--layouts", nargs="+", default=["staggered4", "staggered"])
    args = parser.parse_args()
    out = []
    for n in args.grids:
        for layout in args.layouts:
            for c in CS:
                for gamma in GAMMAS:
                    row = case(layout, n, c, gamma)
                    out.append(row)
                    print(json.dumps(row), flush=True)
    print(f"\n{'layout':>10s} {'n':>4s} {'c':>6s} {'gamma':>5s} {'max growth':>11s} "
          f"{'grid osc':>8s} {'min decay':>9s} {'resolved m':>10s}")
    for r in out:
        d = r["grid_scale_min_decay"]
        print(f"{r['layout']:>10s} {r['n']:4d} {r['c']:6g} {r['gamma']:5g} "
              f"{r['max_growth']:11.3g} {r['grid_scale_oscillatory']:8d} "
              f"{'-' if d is None else f'{d:.3g}':>9s} {r['resolved_wavenumber']:10d}")


if __name__ == "__main__":
    main()
