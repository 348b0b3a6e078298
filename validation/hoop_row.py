"""The hoop tension's node mean at node 1 on graded grids: a study of staggered4's one
unstable closure row on the two-harmonic maps.

On the uniform grid the linear modes of staggered4 grew from one closure row, the node
mean of the hoop tension T2 at node 1 (and n - 1) (docs/layouts.md, "The closures and the
spectrum"). The two-harmonic maps of ``validation/grid_maps.py`` (finer middle cells than
the layout's alpha = 0.8, so more accurate) grow at scattered grids and walls
(docs/layouts.md, "A two-harmonic map"). This script replaces that one row by

- ``least-norm``: the weights of least Euclidean norm over midpoints 1/2 .. 9/2 (five,
  the most the Jacobian's stencil chains take) that are exact for cubics, taken on the
  actual positions (order 4, like every other closure; on the uniform grid it is not
  :data:`~artery_dae.layouts.staggered4.HOOP_MEAN_CLOSURE`, which is exact for
  quadratics only),

against ``layout`` (the layout's own 4-point order-4 mean) and measures, for each map
(a, b) of ``--maps`` and each row of ``--rows`` (the layout's end-cell limit off, and the
end cell of each case in widths delta of the clamped-end layer printed beside it,
:func:`artery_dae.layouts.clamp_layer.clamp_layer_width`):

- ``--static``: the largest Re(s) about the static state on every even n of ``--grids``
  (default 16 .. 100) x c in ``--cs`` x gamma 0 and 0.1; the growing cases (> 1e-6 and
  > 1e-10 max |s|) and the largest rate on grids with end cells <= 2 delta;
- ``--flow``: the largest Re(s) about the steady flow (flow in Q = 0.5, Windkessel out) and
  about the relaxation run's start at gamma = 0 (:mod:`validation.staggered4_dissipation`)
  on n in ``--flow-grids`` x c in ``--flow-cs``; rates above 1e-3;
- ``--conv``: R(1, t) and p(1, t) of the relaxation and the forced run (c = 50, gamma =
  2, t in [0, 2], rtol 1e-10) on n = 24, 50, 100, 200 against the Richardson
  extrapolation of the layout's own n = 800 and 1600 (as shipped), and the orders.

Run: ``python -m validation.hoop_row --maps 0.45,0.3 0.8,0 --rows layout least-norm
--static --flow --conv`` (about 10 minutes a map and row for ``--static`` on the
defaults, a minute for ``--flow``, two for ``--conv`` plus the reference's half minute).
"""

from __future__ import annotations

import argparse
import contextlib

import numpy as np

import artery_dae.layouts.staggered4 as s4
from validation.grid_maps import FULL_C, end_cells, grid_map, grows, growth
from validation.spectrum4 import steady_flow_growth
from validation.staggered4 import observed_orders, richardson, run
from validation.staggered4_dissipation import relaxation_start_growth

ROWS = ("layout", "least-norm")
#: The end-cell limit the summaries apply, in layer widths (the layout's).
LIMIT = s4.MAX_END_CELL


def least_norm_mean(d: np.ndarray, degree: int) -> np.ndarray:
    """The weights of least Euclidean norm on the points at offsets ``d`` whose weighted sum
    is the value at 0 for every polynomial of degree <= ``degree``."""
    V = np.vstack([d**q for q in range(degree + 1)])
    e = np.zeros(degree + 1)
    e[0] = 1.0
    return V.T @ np.linalg.solve(V @ V.T, e)


def least_norm_row(x: np.ndarray, points: int = 5, degree: int = 3):
    """(midpoints, weights) of the least-norm mean at node 1 over the first ``points``
    midpoints of nodes ``x`` that is exact for polynomials of degree <= ``degree``."""
    mids = 0.5 * (x[1:] + x[:-1])
    return np.arange(points), least_norm_mean(mids[:points] - x[1], degree)


@contextlib.contextmanager
def hoop_row(name: str):
    """staggered4's models built inside the block take the hoop row ``name``."""
    original = s4.operators

    def operators(n, dx, hoop=None, nodes=None):
        ops = original(n, dx, None, nodes)
        x = np.arange(n + 1, dtype=float) if nodes is None else np.asarray(nodes, float)
        ops["m2n_i_hoop"] = ops["m2n_i"].with_row(1, *least_norm_row(x))
        return ops

    if name == "least-norm":
        s4.operators = operators
    try:
        yield
    finally:
        s4.operators = original


def static(a: float, b: float, row: str, grids, cs) -> None:
    worst = (-np.inf, None)
    with grid_map(a, b), hoop_row(row):
        for n in grids:
            for c in cs:
                for gamma in (0.0, 0.1):
                    rate, size = growth(c, gamma, n)
                    h = end_cells(a, b, n, c)
                    if grows(rate, size):
                        print(f"  grows: n = {n}, c = {c:g}, gamma = {gamma:g}: {rate:+.3g} "
                              f"(end cell {h:.2f} delta)", flush=True)
                    if h <= LIMIT and rate > worst[0]:
                        worst = (rate, (n, c, gamma))
    print(f"[static] ({a}, {b}) {row}: largest Re(s) with end cells <= {LIMIT:g} delta: "
          f"{worst[0]:+.3g} at (n, c, gamma) = {worst[1]}", flush=True)


def flow(a: float, b: float, row: str, grids, cs) -> None:
    with grid_map(a, b), hoop_row(row):
        for c in cs:
            for n in grids:
                g = steady_flow_growth("staggered4", n, c, 0.0)
                steady = max(v["max_re_nonzero"] for k, v in g.items() if k.startswith("sigma"))
                start = relaxation_start_growth("staggered4", n, c)
                if max(steady, start) > 1e-3:
                    print(f"  [flow] ({a}, {b}) {row}: n = {n}, c = {c:g} (end cell "
                          f"{end_cells(a, b, n, c):.2f} delta): steady flow {steady:+.3g}, "
                          f"relaxation start {start:+.3g}", flush=True)
    print(f"[flow] ({a}, {b}) {row}: done", flush=True)


def convergence(maps, rows, grids=(24, 50, 100, 200)) -> None:
    for case in ("relaxation", "forced"):
        ref = [richardson(p, q) for p, q in zip(run(800, "staggered4", case, 1e-10, 2.0),
                                                run(1600, "staggered4", case, 1e-10, 2.0),
                                                strict=True)]
        for a, b in maps:
            for row in rows:
                with grid_map(a, b), hoop_row(row):
                    runs = {n: run(n, "staggered4", case, 1e-10, 2.0) for n in grids}
                for k, q in enumerate(("R(1, t)", "p(1, t)")):
                    errs = [float(np.abs(runs[n][k] - ref[k]).max()) for n in grids]
                    print(f"| ({a}, {b}) | {row} | {q}, {case} | " +
                          " | ".join(f"{e:.3g}" for e in errs) + " | " +
                          ", ".join(f"{o:.2f}" for o in observed_orders(grids, errs)) + " |",
                          flush=True)


def main(argv=None) -> None:
    # The study measures the growth on grids the layout refuses (its end-cell limit).
    s4.Staggered4DAE.max_end_cell = None
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--maps", nargs="+", default=["0.45,0.3"], help="a,b pairs")
    ap.add_argument("--rows", nargs="+", choices=ROWS, default=list(ROWS))
    ap.add_argument("--static", action="store_true")
    ap.add_argument("--flow", action="store_true")
    ap.add_argument("--conv", action="store_true")
    ap.add_argument("--grids", nargs="+", type=int, default=list(range(16, 101, 2)))
    ap.add_argument("--cs", nargs="+", type=float, default=list(FULL_C))
    ap.add_argument("--flow-grids", nargs="+", type=int,
                    default=[16, 20, 24, 28, 32, 40, 50, 64])
    ap.add_argument("--flow-cs", nargs="+", type=float, default=[100.0, 300.0, 600.0, 1000.0])
    args = ap.parse_args(argv)
    maps = [tuple(float(v) for v in m.split(",")) for m in args.maps]
    for a, b in maps:
        for row in args.rows:
            if args.static:
                static(a, b, row, args.grids, args.cs)
            if args.flow:
                flow(a, b, row, args.flow_grids, args.flow_cs)
    if args.conv:
        convergence(maps, args.rows)


if __name__ == "__main__":
    main()
