"""Where staggered4's error at coarse grids comes from: its interior stencils or its closures.

An experiment, not a layout: the interior stencils of ``staggered4`` are replaced by those
of order 6 on the same graded grid (the staggered derivative and mean on 6 points, R_x and
R_xx on 7), and every closure keeps its number of points and its order 4 (one more
closure row at each end, where the wider interior stencil does not fit). If the error at
n <= 100 were the closures', it would hardly change; if it is the interior's (the wave
and the front of the impulsive start crossing the tube), it falls many times.

- ``--growth``: the largest Re(s) of the linear modes about the static state
  (:func:`artery_dae.grid_modes.finite_modes` about
  :func:`~artery_dae.grid_modes.static_state`) on stiff walls at small gamma, where the
  layout's former closures grew (:data:`GROWTH_CASES`), for both variants.
- ``--convergence``: R(1, t) and p(1, t) of the relaxation (c = 50, gamma = 2, t in
  [0, 2], rtol 1e-10; ``validation/staggered4.py``'s case) on n = 24, 50, 100, 200
  against the Richardson extrapolation of the layout's own n = 800 and 1600, for both
  variants, with the observed orders.

Run: ``python -m validation.staggered4_interior --growth --convergence`` (about two
minutes on two shared cores, most of it the n = 1600 reference).
"""

from __future__ import annotations

import argparse
import contextlib

import numpy as np

import artery_dae.layouts.staggered4 as s4
from validation.grid_maps import growth as static_growth
from validation.staggered4 import FINE, FINEST, observed_orders, richardson, run

#: (n, c, gamma) of the growth check.
GROWTH_CASES = ((32, 100.0, 0.0), (32, 1000.0, 0.0), (50, 50.0, 0.0), (50, 1000.0, 0.0),
                (64, 300.0, 0.1), (100, 1000.0, 0.0))
#: The grids of the convergence check.
GRIDS = (24, 50, 100, 200)


def sixth_order_interior(n: int, dx: float, hoop=None, nodes=None) -> dict:
    """:func:`artery_dae.layouts.staggered4.operators` with interior stencils of order 6
    (``hoop`` is not taken: the layout's hoop mean is its node mean)."""
    nodes = np.arange(n + 1, dtype=float) if nodes is None else np.asarray(nodes, float)
    mids = 0.5 * (nodes[1:] + nodes[:-1])
    inner = nodes[1:-1]
    op = s4.Operator
    mean = op(nodes, mids, 0, 6, 4, dx)
    return {"n2m_d": op(mids, nodes, 1, 6, 5, dx), "n2m_i": op(mids, nodes, 0, 6, 4, dx),
            "m2n_d": op(inner, mids, 1, 6, 5, dx), "m2n_i": mean, "m2n_i_hoop": mean,
            "d1": op(inner, nodes, 1, 7, 5, dx), "d2": op(inner, nodes, 2, 7, 6, dx)}


@contextlib.contextmanager
def variant(name: str):
    """staggered4's models built inside the block take the variant ``name``
    ("layout" or "interior 6")."""
    saved = s4.operators
    if name == "interior 6":
        s4.operators = sixth_order_interior
    try:
        yield
    finally:
        s4.operators = saved


VARIANTS = ("layout", "interior 6")


def growth() -> None:
    print("| n | c | gamma | " + " | ".join(f"{v}: max Re(s)" for v in VARIANTS) + " |")
    for n, c, gamma in GROWTH_CASES:
        rates = []
        for name in VARIANTS:
            with variant(name):
                rates.append(static_growth(c, gamma, n)[0])
        print(f"| {n} | {c:g} | {gamma:g} | " + " | ".join(f"{r:.3g}" for r in rates) + " |",
              flush=True)


def convergence() -> None:
    fine, finest = (run(n, "staggered4", "relaxation", 1e-10, 2.0) for n in (FINE, FINEST))
    ref = [richardson(a, b) for a, b in zip(fine, finest, strict=True)]
    for name in VARIANTS:
        with variant(name):
            runs = {n: run(n, "staggered4", "relaxation", 1e-10, 2.0) for n in GRIDS}
        for k, q in enumerate(("R(1, t)", "p(1, t)")):
            errs = [float(np.abs(runs[n][k] - ref[k]).max()) for n in GRIDS]
            print(f"| {q}, {name} | " + " | ".join(f"{e:.3g}" for e in errs) + " | " +
                  ", ".join(f"{o:.2f}" for o in observed_orders(GRIDS, errs)) + " |",
                  flush=True)


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--growth", action="store_true")
    ap.add_argument("--convergence", action="store_true")
    args = ap.parse_args(argv)
    if args.growth:
        growth()
    if args.convergence:
        convergence()


if __name__ == "__main__":
    main()
