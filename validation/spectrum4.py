"""The linear spectrum of the fourth-order layout over gamma in [0, 8] and c in [5, 1000]
(issue 23, build item 2): growing modes, grid-scale modes and the highest resolved
wavenumber, against the second-order layout on the same grid.

The dense generalized eigenproblem of ``validation/spectrum.py`` (every finite mode about
the static state). Per (layout, n, c, gamma): the largest growth rate max(-decay) (a mode
grows if it is > ``ROUND_OFF`` times the largest |s|: the undamped spectrum's round-off
is below 1e-12 of it, and above 1e-9 absolute on the graded grid of n >= 100), the
oscillatory grid-scale modes (more than half of the DST energy of R, in the node index,
in the upper half of the wavenumbers) and the smallest decay rate among them, and the
highest resolved wavenumber: the largest m such that each of the m lowest-frequency
wave modes has its frequency within ``RESOLVED`` (relative) of the clamped tube's m-th
mode (``RESOLVED``: 1 % and 0.1 %).

The clamped tube's modes are not those of the infinite tube at k = m pi / L
(:func:`artery_dae.dispersion.continuum_dispersion`): the clamped ends, their layers in
the static state and the constraint on S shift them by 0.4 % (m = 1) to 18 % (m = 40) at
c = 50, gamma = 2, so no grid is "resolved" to 1 % against that curve. The reference here
is the continuum limit of the discrete spectra themselves: the Richardson extrapolation
of staggered4 on n_ref / 2 and n_ref (order 4), checked against that of staggered on the
same grids (order 2); modes where the two references differ by more than a fifth of the
tolerance are not judged (the figure is then a lower bound, marked ">="; "(all)" marks
a count that reached the last underdamped mode). A mode's
wavenumber m is the dominant wavenumber of the sine transform in x of its R
(:func:`validation.spectrum.dominant_wavenumber`; in x, not in the node index, which on
staggered4's graded grid spreads a mode over side bands), among the underdamped modes only
(the real roots of the axial strain carry round-off imaginary parts and arbitrary DST
maxima; on a very viscous wall, gamma = 8, the high wavenumbers are overdamped and have
no frequency to compare), and a wavenumber claimed by two modes counts as unresolved.

Run: python -m validation.spectrum4 [--grids 50 100] [--ref 200]; prints one JSON line
per case and a table; a few minutes. ``--check`` runs the known-answer check instead:
staggered on n = 50, 100, 200 at c = 50, gamma = 2, whose frequency errors follow the
second-order law C (m pi / n)^2, so that the resolved m grows in proportion to n.

``--growth`` measures growth instead (:func:`growth`): the largest Re(s) of every finite
mode (real ones too) about the static state, c in ``GROWTH_CS``, gamma in
``GROWTH_GAMMAS``, on ``--grids``, with two shifts sigma of
:func:`~artery_dae.grid_modes.finite_modes` (round-off changes with the shift, a growing
mode does not) and as a fraction of max |s|; and about a steady flow
(:func:`steady_flow_growth`: flow in Q = 0.5, Windkessel out, r1 0.5, r2 4, C 0.2, the
run's consistent start, the frozen spectrum of its inviscid model) at c = 50 and 1000,
gamma = 0 and 0.1, n = 50 and 100; ``--layouts`` as above. staggered4 is taken with its
flow dissipation (``Staggered4DAE.flow_dissipation``); docs/layouts.md's steady-flow table
predates it (``validation/staggered4_dissipation.py`` compares both). About 15 minutes with
n = 200 on two shared cores, most of it n = 200.
"""

from __future__ import annotations

import argparse
import json

import numpy as np

from artery_dae import GridParameters, PhysicalParameters, RunSpec
from artery_dae.grid_modes import finite_modes, grid_scale_fraction, static_state
from artery_dae.layouts import LAYOUTS
from artery_dae.run import build_run
from validation.spectrum import spectrum

GAMMAS = (0.0, 0.1, 0.5, 1.0, 2.0, 4.0, 8.0)
CS = (5.0, 20.0, 100.0, 1000.0)
GROWTH_CS = (5.0, 20.0, 50.0, 100.0, 300.0, 1000.0)
GROWTH_GAMMAS = (0.0, 0.01, 0.1, 0.3, 0.5, 1.0, 2.0, 4.0, 8.0)
#: The two shifts of the growth measurement.
SHIFTS = (0.5, 5.0)
#: The steady flow of the growth measurement (docs/layouts.md, "Spectrum over gamma and c").
STEADY_FLOW = {"inflow": "flow", "q_in": 0.5, "outflow": "windkessel", "r1": 0.5, "r2": 4.0,
               "compliance": 0.2}
#: A growth rate above this fraction of the largest |s| grows (round-off is below 1e-12).
ROUND_OFF = 1e-9
#: Relative frequency tolerances of the resolved wavenumber (the first is the headline).
RESOLVED = (0.01, 0.001)
def wave_frequencies(rows: list[dict]) -> np.ndarray:
    """St of the wave mode of each wavenumber index m = 1, 2, ... (entry m - 1).

    A wave mode is underdamped (2 pi St > decay rate: the real roots of the axial strain,
    with round-off imaginary parts, and the overdamped high wavenumbers of a viscous wall
    are not) and is named by the dominant DST wavenumber of its R. An index held by no
    such mode or by more than one is NaN.
    """
    wn = [r["wavenumber"] for r in rows if 2 * np.pi * r["St"] > abs(r["decay_rate"])]
    St = [r["St"] for r in rows if 2 * np.pi * r["St"] > abs(r["decay_rate"])]
    out = np.full(max(wn, default=0), np.nan)
    counts = np.bincount(wn, minlength=out.size + 1)[1:]
    for m, f in zip(wn, St, strict=True):
        if counts[m - 1] == 1:
            out[m - 1] = f
    return out


def reference_frequencies(physics: PhysicalParameters, n_ref: int = 200
                          ) -> tuple[np.ndarray, np.ndarray]:
    """The clamped tube's wave frequencies (continuum limit) per m, and their uncertainty.

    Richardson extrapolations of staggered4 (order 4) and of staggered (order 2) on
    n_ref / 2 and n_ref cells, mode by mode (:func:`wave_frequencies`); returns the
    former and the relative difference of the two (NaN where a grid lacks the mode).
    """
    ext = {}
    for layout, order in (("staggered4", 4), ("staggered", 2)):
        coarse = wave_frequencies(spectrum(LAYOUTS[layout][1], physics, n_ref // 2))
        fine = wave_frequencies(spectrum(LAYOUTS[layout][1], physics, n_ref))
        k = min(coarse.size, fine.size)
        ext[layout] = fine[:k] + (fine[:k] - coarse[:k]) / (2 ** order - 1)
    k = min(ext["staggered4"].size, ext["staggered"].size)
    ref = ext["staggered4"][:k]
    return ref, np.abs(ext["staggered"][:k] / ref - 1.0)


def resolved_wavenumber(St: np.ndarray, St_ref: np.ndarray, uncertainty: np.ndarray,
                        tol: float) -> tuple[int, str]:
    """The largest m with the modes 1..m all within ``tol`` of the reference, and a note.

    The note is ``""`` when the next mode is out of tolerance or missing on the grid
    (none or two modes of that wavenumber), ``">="`` when the reference stopped the count
    first (it lacks the next mode, or its uncertainty there is above tol / 5: the figure
    is a lower bound), ``"all"`` when every wave mode the reference has is resolved and
    the grid has no further one (the higher wavenumbers are overdamped).
    """
    for j in range(St_ref.size):
        if not uncertainty[j] <= tol / 5:  # NaN included
            return j, ">="
        if j >= St.size or not abs(St[j] / St_ref[j] - 1.0) <= tol:
            return j, ""
    more = St.size > St_ref.size and bool(np.isfinite(St[St_ref.size:]).any())
    return St_ref.size, ">=" if more else "all"


def _shown(m: int, note: str) -> str:
    return {"": f"{m}", ">=": f">={m}", "all": f"{m} (all)"}[note]


def case(layout: str, n: int, c: float, gamma: float,
         reference: tuple[np.ndarray, np.ndarray] | None = None) -> dict:
    physics = PhysicalParameters(c=c, gamma=gamma)
    rows = spectrum(LAYOUTS[layout][1], physics, n)
    osc = [r for r in rows if 2 * np.pi * r["St"] > abs(r["decay_rate"])]
    grid = [r for r in osc if r["grid_scale"] > 0.5]
    growth = max(-r["decay_rate"] for r in rows)
    s_max = max(np.hypot(2 * np.pi * r["St"], r["decay_rate"]) for r in rows)
    out = {"layout": layout, "n": n, "c": c, "gamma": gamma, "modes": len(rows),
           "max_growth": float(growth), "growing": bool(growth > ROUND_OFF * s_max),
           "grid_scale_oscillatory": len(grid),
           "grid_scale_min_decay": min((float(r["decay_rate"]) for r in grid), default=None)}
    if reference is not None:
        St = wave_frequencies(rows)
        m = min(St.size, reference[0].size, 10)
        out["max_rel_error_m_le_10"] = float(np.max(np.abs(St[:m] / reference[0][:m] - 1)))
        for tol in RESOLVED:
            out[f"resolved_{tol:g}"] = _shown(*resolved_wavenumber(St, *reference, tol))
    return out


def check(grids=(50, 100, 200), c: float = 50.0, gamma: float = 2.0) -> None:
    """Known answer: staggered's frequency errors are second order, C (m pi / n)^2, so
    the resolved m at tolerance x is (n / pi) sqrt(x / C): proportional to n."""
    physics = PhysicalParameters(c=c, gamma=gamma)
    ref, unc = reference_frequencies(physics, 2 * max(grids))
    print(f"reference: staggered4 Richardson on n = {max(grids)}, {2 * max(grids)}; "
          f"staggered's differs by <= {np.nanmax(unc[:40]):.1e} over m <= 40")
    for n in grids:
        St = wave_frequencies(spectrum(LAYOUTS["staggered"][1], physics, n))
        err = St[:10] / ref[:10] - 1
        C = -err[:3] / (np.arange(1, 4) * np.pi / n) ** 2
        line = [f"n = {n:4d}: error m = 1, 2, 5, 10: " + ", ".join(f"{err[i]:+.2e}"
                                                                    for i in (0, 1, 4, 9)),
                "C(m = 1..3) = " + ", ".join(f"{x:.3f}" for x in C)]
        for tol in RESOLVED:
            shown = _shown(*resolved_wavenumber(St, ref, unc, tol))
            pred = n / np.pi * np.sqrt(tol / C[0])
            line.append(f"resolved {tol:g}: {shown} (law with C(m=1): {pred:.1f})")
        print("; ".join(line), flush=True)


def _largest(model, y: np.ndarray, yp: np.ndarray | None = None) -> dict:
    """Per shift: the largest Re(s) (all finite modes; and without the neutral mode u =
    const, s = 0, of an inviscid tube under equal end pressures), max |s|, and the
    frequency and grid-scale fraction of the fastest-growing mode."""
    R = model.layout.indices("R")
    out = {}
    for sigma in SHIFTS:
        s, V = finite_modes(model, y, sigma, yp)
        j = int(np.argmax(s.real))
        out[f"sigma {sigma:g}"] = {
            "max_re": float(s.real[j]), "max_re_nonzero": float(s.real[np.abs(s) > 1e-6].max()),
            "max_abs": float(np.abs(s).max()), "im_of_max": float(abs(s[j].imag)),
            "grid_scale_of_max": grid_scale_fraction(V[R, j])}
    return out


def growth(layout: str, n: int, c: float, gamma: float) -> dict:
    """Largest growth rates about the static state (:func:`_largest`) of one case."""
    model, y = static_state(PhysicalParameters(c=c, gamma=gamma),
                            GridParameters(n=n, layout=layout))
    return {"layout": layout, "n": n, "c": c, "gamma": gamma, **_largest(model, y)}


def steady_flow_growth(layout: str, n: int, c: float, gamma: float) -> dict:
    """Largest growth rates (:func:`_largest`) of the frozen spectrum about the consistent
    start of a run from the viscous steady flow of :data:`STEADY_FLOW`."""
    problem = build_run(RunSpec(layout=layout, n=n, c=c, gamma=gamma, **STEADY_FLOW)).problem()
    return {"layout": layout, "n": n, "c": c, "gamma": gamma, "state": "steady flow",
            **_largest(problem.model, problem.y0, problem.yp0)}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--grids", type=int, nargs="+", default=[50])
    parser.add_argument("--layouts", nargs="+", default=["staggered4", "staggered"])
    parser.add_argument("--ref", type=int, default=200,
                        help="finer reference grid (Richardson with ref / 2)")
    parser.add_argument("--check", action="store_true",
                        help="the known-answer check of the resolved wavenumber")
    parser.add_argument("--growth", action="store_true",
                        help="the largest growth rates about the static state and a steady "
                             "flow instead")
    args = parser.parse_args()
    if args.check:
        check()
        return
    if args.growth:
        for layout in args.layouts:
            for n in args.grids:
                for c in GROWTH_CS:
                    for gamma in GROWTH_GAMMAS:
                        print(json.dumps(growth(layout, n, c, gamma)), flush=True)
            for n in (50, 100):
                for c in (50.0, 1000.0):
                    for gamma in (0.0, 0.1):
                        print(json.dumps(steady_flow_growth(layout, n, c, gamma)), flush=True)
        return
    out = []
    for c in CS:
        for gamma in GAMMAS:
            reference = reference_frequencies(PhysicalParameters(c=c, gamma=gamma), args.ref)
            for n in args.grids:
                for layout in args.layouts:
                    row = case(layout, n, c, gamma, reference)
                    out.append(row)
                    print(json.dumps(row), flush=True)
    out.sort(key=lambda r: (r["n"], r["layout"] != "staggered4", r["c"], r["gamma"]))
    print(f"\n{'layout':>10s} {'n':>4s} {'c':>6s} {'gamma':>5s} {'max growth':>11s} "
          f"{'grid osc':>8s} {'min decay':>9s} {'err m<=10':>9s} "
          + " ".join(f"{'m ' + format(t, 'g'):>9s}" for t in RESOLVED))
    for r in out:
        d = r["grid_scale_min_decay"]
        print(f"{r['layout']:>10s} {r['n']:4d} {r['c']:6g} {r['gamma']:5g} "
              f"{r['max_growth']:11.3g} {r['grid_scale_oscillatory']:8d} "
              f"{'-' if d is None else f'{d:.3g}':>9s} {r['max_rel_error_m_le_10']:9.2e} "
              + " ".join(f"{r[f'resolved_{t:g}']:>9s}" for t in RESOLVED))


if __name__ == "__main__":
    main()
