"""The whole linear spectrum of the paper's layout, grid-scale modes marked.

For n = 50, 100, 200 (``--grids``) the generalized eigenproblem
(dF/dy + s dF/dy') v = 0 about the static state is solved densely (all finite
eigenvalues). For each mode: frequency St = Im(s) / 2 pi, decay rate
-Re(s), the dominant wavenumber index of its R component (the largest
coefficient of its sine transform over the inner nodes, 1 = half a wave
over the tube) and its grid-scale energy fraction (upper half of the
wavenumbers). Modes with grid-scale fraction > 0.5 are marked as grid-scale
(the two-cell modes of the layout).

Writes ``validation/out/spectrum_n{n}.csv`` and ``spectrum.png`` (decay rate
against frequency, and frequency against wavenumber), and prints a summary:
the largest frequency whose decay rate is below 1, and how many oscillatory
modes are grid-scale.

Run: ``python validation/spectrum.py [--grids 50 100 200] [--c 50] [--gamma 2]``.
"""

from __future__ import annotations

import argparse
import csv
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import scipy.linalg as sl  # noqa: E402
from scipy import fft  # noqa: E402

from artery_dae import GridParameters, PhysicalParameters  # noqa: E402
from artery_dae.modes import static_state  # noqa: E402

OUT = Path(__file__).parent / "out"


def spectrum(physics: PhysicalParameters, n: int) -> list[dict]:
    """All finite modes with St >= 0 of the layout on n cells."""
    model, y = static_state(physics, GridParameters(n=n))
    J_y, J_yp = model.jacobian_values(0.0, y, np.zeros(model.size))
    w, V = sl.eig(model.to_dense(J_y), -model.to_dense(J_yp))
    rows = []
    for j in np.flatnonzero(np.isfinite(w) & (w.imag >= 0)):
        v_R = V[model.layout.indices("R"), j]
        c = np.abs(fft.dst(v_R.real, type=1)) ** 2 + np.abs(fft.dst(v_R.imag, type=1)) ** 2
        total = c.sum()
        rows.append({
            "n": n, "St": w[j].imag / (2 * np.pi), "decay_rate": -w[j].real,
            "wavenumber": int(np.argmax(c)) + 1 if total > 0 else 0,
            "grid_scale": float(c[c.size // 2:].sum() / total) if total > 0 else 0.0,
        })
    return sorted(rows, key=lambda r: r["St"])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--grids", type=int, nargs="+", default=[50, 100, 200])
    parser.add_argument("--c", type=float, default=50.0)
    parser.add_argument("--gamma", type=float, default=2.0)
    args = parser.parse_args()
    OUT.mkdir(parents=True, exist_ok=True)
    physics = PhysicalParameters(c=args.c, gamma=args.gamma)
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(11, 4.5), layout="constrained")
    for n in args.grids:
        rows = spectrum(physics, n)
        with open(OUT / f"spectrum_n{n}.csv", "w", newline="") as fh:
            w = csv.DictWriter(fh, fieldnames=list(rows[0]))
            w.writeheader()
            w.writerows(rows)
        # Underdamped modes; s = 0 (the uniform-flux mode of the inviscid fluid) excluded.
        osc = [r for r in rows if 2 * np.pi * r["St"] > abs(r["decay_rate"]) and r["St"] > 1e-6]
        grid = [r for r in osc if r["grid_scale"] > 0.5]
        weak = [r for r in osc if r["decay_rate"] < 1.0]
        print(f"n = {n}: {len(rows)} finite modes, {len(osc)} oscillatory, {len(grid)} of them "
              f"grid-scale; largest St with decay rate < 1: "
              f"{max((r['St'] for r in weak), default=float('nan')):.1f}; largest St: "
              f"{max(r['St'] for r in rows):.1f}; grid-scale decay rates "
              f"{min((r['decay_rate'] for r in grid), default=float('nan')):.2e} .. "
              f"{max((r['decay_rate'] for r in grid), default=float('nan')):.2e}")
        for sel, marker, label in ((False, "o", "physical"), (True, "x", "grid-scale")):
            pts = [r for r in osc if (r["grid_scale"] > 0.5) == sel]
            a1.loglog([r["St"] for r in pts], [max(r["decay_rate"], 1e-8) for r in pts], marker,
                      ms=3, label=f"n = {n}, {label}")
            a2.plot([r["wavenumber"] for r in pts], [r["St"] for r in pts], marker, ms=3,
                    label=f"n = {n}, {label}")
    a1.set_xlabel("St")
    a1.set_ylabel("decay rate")
    a1.legend(fontsize=7)
    a2.set_xlabel("dominant wavenumber index of v_R")
    a2.set_ylabel("St")
    a2.set_yscale("log")
    fig.suptitle(f"spectrum of the paper's layout, c = {args.c:g}, gamma = {args.gamma:g}")
    fig.savefig(OUT / "spectrum.png", dpi=120)
    plt.close(fig)
    print(f"wrote spectrum_n*.csv and spectrum.png into {OUT}")


if __name__ == "__main__":
    main()
