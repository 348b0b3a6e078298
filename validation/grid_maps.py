"""Grid maps for the fourth-order layout: stability and convergence of a two-harmonic family.

``staggered4`` sits on the graded grid x(xi) = xi - alpha L/(2 pi) sin(2 pi xi/L)
(:mod:`artery_dae.layouts.grid_map`, alpha = :attr:`Staggered4Layout.stretch` = 0.8).
This script measures the two-harmonic family

    x'(xi) = 1 - a cos(theta) - b cos(2 theta),   theta = 2 pi xi / L,
    x(xi)  = xi - a L/(2 pi) sin(theta) - b L/(4 pi) sin(2 theta),

(b = 0 is the layout's map with alpha = a): smooth, odd about L/2 (x = L/2 is a node for
even n), nested (the nodes of n cells are every second node of 2 n); end cells
(1 - a - b) dx, the middle one (1 + a - b) dx, dx = L/n; x' > 0 for a + b < 1, b >= 0
(x' is concave in cos(theta), its minimum is at an end: 1 - a - b or 1 + a - b); b < 0
(a gentler grading next to the ends) is taken where x' > 0 (checked on a fine grid).  The
maps are put in by replacing :meth:`Staggered4Layout._node_positions`; stencil weights
are those of the actual node positions, midpoints the means of neighbouring nodes.

Measured, for each map (a, b):

- ``screen``: the largest Re(s) of the linear modes about the static state
  (:func:`artery_dae.grid_modes.static_state`, :func:`~artery_dae.grid_modes.finite_modes`)
  on c in {1000, 300}, gamma in {0, 0.01, 0.1, 0.3}, n = 16..128 (step 8) and 50, 100
  (the convergence grids); a rate grows when > 1e-6 and > 1e-10 max|s|.  With
  ``--stop`` the map is dropped at its first growing case.
- ``full``: the same on c in {5, 10, 20, 30, 50, 70, 100, 150, 200, 300, 500, 700, 1000},
  gamma in {0, 0.05, 0.2}, the same grids and 200.
- ``conv``: R(1, t) and p(1, t) (x = 1 = L/2, the middle node) of the relaxation and
  the forced run, c = 50, gamma = 2, t in [0, 2], rtol 1e-10, atol 1e-12, dt_out 0.01, at
  n = 24, 50, 100, 200; error = max over the output times of |R(1, t) - R_ref(1, t)|,
  the reference the layout's own map (alpha = 0.8) at n = 1600 (one reference for every
  map: the maps discretise the same continuum solution); observed orders
  log(e_n1 / e_n2) / log(n2 / n1) between successive grids, and the error
  ratio to alpha = 0.8 at each n.

Run (one process; the n = 1600 references take ~10 s each, the screen ~1 min a map
without ``--stop``):

    python -m validation.grid_maps screen --sums 0.7 0.8 0.9 --bs 0 0.1 0.2 0.3 0.4 0.5 --stop
    python -m validation.grid_maps full --maps 0.5,0.3
    python -m validation.grid_maps conv --maps 0.8,0 0.5,0.3 [--grids 24 50 100 200]

The off-grid check of the report (n even, not on the step-8 grids):
``screen --maps 0.8,0 0.45,0.3 --grids 18 20 22 26 28 30 34 36 38 42 44 46 52 54 58 60
62 66 68 70 76 84 92``.

``--maps a,b ...`` gives maps directly; ``--sums S ... --bs B ...`` the maps a = S - B.
``--cs`` replaces the stage's c values; ``--within-limit`` keeps only the grids whose end
cell the layout's end-cell limit takes (x_1 - x_0 <= MAX_END_CELL delta of each case):
``screen --maps 0.7,0 0.8,0 --cs 200 500 1000 --grids 32 40 50 64 100 --within-limit``.
"""

from __future__ import annotations

import argparse
import contextlib
import time

import numpy as np

from artery_dae import RunSpec
from artery_dae.grid_modes import GROWING, finite_modes, static_state
from artery_dae.layouts.clamp_layer import clamp_layer_width
from artery_dae.layouts.staggered4 import MAX_END_CELL, Staggered4DAE, Staggered4Layout
from artery_dae.params import GridParameters, PhysicalParameters
from artery_dae.run import build_run

SCREEN_C = (1000.0, 300.0)
SCREEN_GAMMA = (0.0, 0.01, 0.1, 0.3)
FULL_C = (5.0, 10.0, 20.0, 30.0, 50.0, 70.0, 100.0, 150.0, 200.0, 300.0, 500.0, 700.0,
          1000.0)
FULL_GAMMA = (0.0, 0.05, 0.2)
SCREEN_GRIDS = tuple(sorted({*range(16, 129, 8), 50, 100}))
FULL_GRIDS = (*SCREEN_GRIDS, 200)
CONV_GRIDS = (24, 50, 100, 200)
REFERENCE_N = 1600
REFERENCE_MAP = (0.8, 0.0)


def two_harmonic_nodes(n: int, L: float, a: float, b: float) -> np.ndarray:
    """The n + 1 nodes x(xi_i), xi_i = i L / n, of the module docstring's map.

    Raises
    ------
    ValueError
        a, b outside 0 <= b, 0 <= a, a + b < 1 (the map would not be monotone).
    """
    th = np.linspace(0.0, 2.0 * np.pi, 4001)
    if not (a >= 0.0 and (1.0 - a * np.cos(th) - b * np.cos(2.0 * th)).min() > 0.0):
        raise ValueError(f"(a, b) = ({a!r}, {b!r}) is out of range; admissible: "
                         "a >= 0 and x' > 0 (a + b < 1 for b >= 0)")
    xi = np.linspace(0.0, L, n + 1)
    th = 2.0 * np.pi * xi / L
    x = xi - a * L / (2.0 * np.pi) * np.sin(th) - b * L / (4.0 * np.pi) * np.sin(2.0 * th)
    x[0], x[-1] = 0.0, L
    return x


@contextlib.contextmanager
def grid_map(a: float, b: float):
    """Staggered4Layout on the map (a, b) inside the block."""
    saved = Staggered4Layout._node_positions

    def nodes(self):
        return two_harmonic_nodes(self.n, self.L, a, b)

    Staggered4Layout._node_positions = nodes
    try:
        yield
    finally:
        Staggered4Layout._node_positions = saved


def growth(c: float, gamma: float, n: int) -> tuple[float, float]:
    """(largest Re(s), max |s|) of the static state's finite modes."""
    model, y = static_state(PhysicalParameters(c=c, gamma=gamma),
                            GridParameters(n=n, layout="staggered4"))
    s, _ = finite_modes(model, y)
    return float(s.real.max()), float(np.abs(s).max())


def grows(rate: float, size: float) -> bool:
    return rate > GROWING and rate > 1e-10 * size


def end_cells(a: float, b: float, n: int, c: float) -> float:
    """The end cell of n on the map (a, b), in widths delta of the layer of wall c."""
    physics = PhysicalParameters(c=c)
    return float(two_harmonic_nodes(n, physics.L, a, b)[1]) / clamp_layer_width(physics)


def within_limit(a: float, b: float, c: float, n: int) -> bool:
    """Whether the layout's end-cell limit (MAX_END_CELL delta) takes map (a, b) at n."""
    return end_cells(a, b, n, c) <= MAX_END_CELL


def stability(a: float, b: float, cs, gammas, grids, stop: bool,
              limit: bool = False) -> dict:
    """The largest Re(s) over the cases, the case, and the growing cases.

    With ``limit`` only the grids whose end cell the layout's limit takes.
    """
    worst, where, growing = -np.inf, None, []
    with grid_map(a, b):
        for n in grids:
            for c in cs:
                for g in gammas:
                    if limit and not within_limit(a, b, c, n):
                        continue
                    rate, size = growth(c, g, n)
                    if rate > worst:
                        worst, where = rate, (c, g, n)
                    if grows(rate, size):
                        growing.append((c, g, n, rate))
                        if stop:
                            return {"max": worst, "at": where, "growing": growing}
    return {"max": worst, "at": where, "growing": growing}


def midline(scenario: str, n: int) -> tuple[np.ndarray, np.ndarray]:
    sol = build_run(RunSpec(n=n, layout="staggered4", scenario=scenario, c=50.0, gamma=2.0,
                            t_end=2.0, dt_out=0.01, rtol=1e-10, atol=1e-12)).solve()
    return np.asarray(sol.R_mid), np.asarray(sol.p_mid)


def convergence(maps, grids, scenarios=("relaxation", "forced")) -> None:
    """Print errors, orders and the error ratio to alpha = 0.8 of each map."""
    for scenario in scenarios:
        t0 = time.perf_counter()
        with grid_map(*REFERENCE_MAP):
            ref = midline(scenario, REFERENCE_N)
            base = {n: midline(scenario, n) for n in grids}
        print(f"[{scenario}] reference n = {REFERENCE_N} ({time.perf_counter() - t0:.0f} s)")
        base_err = {n: [np.abs(q - r).max() for q, r in zip(base[n], ref, strict=True)]
                    for n in grids}
        for a, b in maps:
            with grid_map(a, b):
                runs = base if (a, b) == REFERENCE_MAP else {n: midline(scenario, n)
                                                             for n in grids}
            for k, name in enumerate(("R(1,t)", "p(1,t)")):
                err = [np.abs(runs[n][k] - ref[k]).max() for n in grids]
                orders = [np.log(e0 / e1) / np.log(n1 / n0) for e0, e1, n0, n1
                          in zip(err, err[1:], grids, grids[1:], strict=False)]
                ratio = [e / base_err[n][k] for e, n in zip(err, grids, strict=True)]
                print(f"  a={a:.2f} b={b:.2f} {name}: err " +
                      " ".join(f"{e:.2e}" for e in err) + " | orders " +
                      " ".join(f"{o:.2f}" for o in orders) + " | /alpha0.8 " +
                      " ".join(f"{r:.2f}" for r in ratio), flush=True)


def parse_maps(args) -> list[tuple[float, float]]:
    maps = [tuple(float(v) for v in m.split(",")) for m in (args.maps or [])]
    maps += [(round(s - b, 10), b) for s in (args.sums or []) for b in (args.bs or [0.0])
             if s - b >= 0.0]
    return maps


def main() -> None:
    # The study measures the growth on grids the layout refuses (its end-cell limit).
    Staggered4DAE.max_end_cell = None
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("stage", choices=("screen", "full", "conv"))
    ap.add_argument("--maps", nargs="*", help="a,b pairs")
    ap.add_argument("--sums", nargs="*", type=float, help="a + b values")
    ap.add_argument("--bs", nargs="*", type=float, help="b values (with --sums)")
    ap.add_argument("--grids", nargs="*", type=int, help="override the stage's grids")
    ap.add_argument("--stop", action="store_true", help="drop a map at its first growth")
    ap.add_argument("--scenarios", nargs="*", default=("relaxation", "forced"))
    ap.add_argument("--cs", nargs="*", type=float, help="override the stage's c values")
    ap.add_argument("--within-limit", action="store_true",
                    help="only grids whose end cell the layout's end-cell limit takes")
    args = ap.parse_args()
    maps = parse_maps(args)
    if args.stage == "conv":
        convergence(maps, tuple(args.grids or CONV_GRIDS), tuple(args.scenarios))
        return
    cs, gammas, grids = ((SCREEN_C, SCREEN_GAMMA, SCREEN_GRIDS) if args.stage == "screen"
                         else (FULL_C, FULL_GAMMA, FULL_GRIDS))
    grids = tuple(args.grids or grids)
    cs = tuple(args.cs or cs)
    for a, b in maps:
        t0 = time.perf_counter()
        r = stability(a, b, cs, gammas, grids, args.stop, args.within_limit)
        c, g, n = r["at"]
        grow = ("none" if not r["growing"] else
                f"{len(r['growing'])} growing, first c={r['growing'][0][0]:g} "
                f"gamma={r['growing'][0][1]:g} n={r['growing'][0][2]} "
                f"(+{r['growing'][0][3]:.3g})")
        print(f"a={a:.2f} b={b:.2f} (ends {1 - a - b:.2f} dx, middle {1 + a - b:.2f} dx): "
              f"max Re(s) {r['max']:+.3g} at c={c:g} gamma={g:g} n={n}; {grow} "
              f"({time.perf_counter() - t0:.0f} s)", flush=True)
        for c, g, n, rate in r["growing"][1:]:
            print(f"    also c={c:g} gamma={g:g} n={n} (+{rate:.3g})")


if __name__ == "__main__":
    main()
