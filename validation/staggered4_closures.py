"""Which closure of staggered4 made its grid-scale modes grow on the uniform grid, and the hoop
mean that does not (issue 23, build item 2; docs/layouts.md, "The closures and the spectrum").

The largest Re(s) of the dense spectrum about the static state
(:func:`artery_dae.grid_modes.finite_modes`) over c in {5, 20, 50, 100, 1000}, gamma in
{0, 0.1, 0.3, 0.5, 2}, n = 32 and 50, for:

- ``--swap``: the layout (its order-4 hoop mean, ``hoop_mean_closure = None``) with one
  closure row at a time (with its mirror) replaced by the second-order layout's two- or
  three-point stencil;
- ``--hoop``: node means of the hoop tension at node 1 (mirrored at n - 1): the two-point
  mean, the three-point one of order 3, the order-4 one on midpoints 1/2..7/2, the order-4
  ones on 1/2..9/2 (a line of them) and the order-3 ones on 1/2..9/2 (a plane of them:
  least-norm weights + a N_1 + b N_2, N the null space of the moments 0..2), each
  stopped at its first growing case (the known bad cases first);
- ``--orders``: the layout and the variant (``HOOP_MEAN_CLOSURE``): R(1, t) and p(1, t),
  max over t in [0, 2], of the relaxation and the forced run (c = 50, gamma = 2) at
  n = 50..400 against n = 1600 (IDA rtol 1e-10, atol 1e-12), and max over x and t of
  |R - R_ref| on the work-precision test's case (c = 20, gamma = 3, t in [0, 0.2]) at
  n = 20..160 against the layout at n = 640;
- default: the layout and the variant, every case.

Everything here is on the uniform grid, where the closures were studied: the context
:func:`closures` sets ``Staggered4Layout.stretch = 0`` by default (the layout's own grid
is graded, stretch 0.8, on which the layout's closures have no growing mode on these cases;
docs/layouts.md, "The graded grid"; ``validation/staggered4_flow.py`` uses the context at
0.8, and the swapped rows take the second-order weights of their own positions,
:func:`second_order_row`). The variant's row, ``HOOP_MEAN_CLOSURE``, has
uniform-grid weights and is meant for the uniform grid only.

A case grows if Re(s) > GROWING (1e-6; round-off about the undamped spectrum is 1e-10).
Run: ``python -m validation.staggered4_closures [--swap] [--hoop] [--orders]``; about 20 s
per closure set on every case, a few minutes for ``--orders``.
"""

from __future__ import annotations

import argparse
import contextlib
import itertools

import numpy as np

import artery_dae.layouts.staggered4 as s4
from artery_dae.grid_modes import GROWING, finite_modes, static_state
from artery_dae.params import GridParameters, PhysicalParameters
from artery_dae.run import build_run
from validation.hoop_row import least_norm_mean

CS = (5.0, 20.0, 50.0, 100.0, 1000.0)
GAMMAS = (0.0, 0.1, 0.3, 0.5, 2.0)
GRIDS = (32, 50)
#: The cases that grew with the closures before the fix, tried first by ``--hoop``.
BAD_FIRST = ((32, 100.0, 0.0), (50, 1000.0, 0.0), (50, 100.0, 0.0), (32, 50.0, 0.0),
             (32, 1000.0, 0.3), (32, 100.0, 0.3))
CASES = list(BAD_FIRST) + [k for k in itertools.product(GRIDS, CS, GAMMAS)
                           if k not in BAD_FIRST]
#: operator -> (row, points, weights) of the second-order layout's stencil there.
SECOND_ORDER = {"n2m_d": (0, [0, 1], [-1.0, 1.0]), "n2m_i": (0, [0, 1], [0.5, 0.5]),
                "m2n_d": (0, [0, 1], [-1.0, 1.0]), "m2n_i": (1, [0, 1], [0.5, 0.5]),
                "d1": (0, [0, 1, 2], [-0.5, 0.0, 0.5]), "d2": (0, [0, 1, 2], [1.0, -2.0, 1.0])}


def second_order_row(op: s4.Operator, row: int, k: int = 2) -> tuple[np.ndarray, np.ndarray]:
    """(points, weights) of the second-order layout's stencil for ``op``'s row ``row``: the
    k (2; R_x, R_xx: 3) of the row's points nearest its target, with the weights of
    their positions (on the uniform grid those of :data:`SECOND_ORDER`), padded with zeros
    to the row's points (which the Jacobian's chains need)."""
    cols = op.cols[row][op.used[row]]
    x = op._sources[cols]
    near = np.sort(np.argsort(np.abs(x - op._targets[row]), kind="stable")[:k])
    full = np.zeros(cols.size)
    full[near] = s4.stencil_weights(x[near], op._targets[row], op._order)
    return cols, full


@contextlib.contextmanager
def closures(hoop, swap=None, stretch: float = 0.0):
    """The layout on the grid of ``stretch`` (default 0, the uniform grid) with the hoop
    mean ``hoop`` and, if ``swap``, one closure row (with its mirror) replaced by the
    second-order stencil (:func:`second_order_row`): ``swap`` an operator's name (its row of
    :data:`SECOND_ORDER`) or (name, row)."""
    original, saved = s4.operators, s4.Staggered4DAE.hoop_mean_closure
    saved_stretch = s4.Staggered4Layout.stretch

    def operators(n, dx, _hoop=None, nodes=None):
        ops = original(n, dx, hoop, nodes)
        if swap is not None:
            name, row = (swap, SECOND_ORDER[swap][0]) if isinstance(swap, str) else swap
            k = 3 if name in ("d1", "d2") else 2
            ops[name] = ops[name].with_row(row, *second_order_row(ops[name], row, k))
            if name == "m2n_i":
                ops["m2n_i_hoop"] = (ops["m2n_i"] if hoop is None
                                     else ops[name].with_row(1, *hoop))
        return ops

    s4.operators, s4.Staggered4DAE.hoop_mean_closure = operators, hoop
    s4.Staggered4Layout.stretch = stretch
    try:
        yield
    finally:
        s4.operators, s4.Staggered4DAE.hoop_mean_closure = original, saved
        s4.Staggered4Layout.stretch = saved_stretch


def largest_growth(n: int, c: float, gamma: float) -> float:
    model, y = static_state(PhysicalParameters(c=c, gamma=gamma),
                            GridParameters(n=n, layout="staggered4"))
    return float(finite_modes(model, y)[0].real.max())


def scan(hoop, swap=None, stop: bool = False) -> tuple[float, list]:
    """(largest Re(s) over the cases, [(case, Re(s)) of the growing ones])."""
    worst, bad = -np.inf, []
    with closures(hoop, swap):
        for case in CASES:
            s = largest_growth(*case)
            worst = max(worst, s)
            if s > GROWING:
                bad.append((case, round(s, 2)))
                if stop:
                    break
    return worst, bad


def hoop_rows():
    """(label, (points, weights)) of the hoop means tried."""
    x = np.arange(5) - 0.5  # midpoints 1/2..9/2 about node 1
    yield "2 points, order 2", ([0, 1], [0.5, 0.5])
    yield "3 points, order 3", ([0, 1, 2], s4.stencil_weights(x[:3], 0.0, 0))
    yield "4 points, order 4 (before)", ([0, 1, 2, 3], s4.stencil_weights(x[:4], 0.0, 0))
    for q, params in ((4, [(t,) for t in np.linspace(-1.0, 1.0, 9)]),
                      (3, list(itertools.product(np.linspace(-0.6, 0.6, 7), repeat=2)))):
        w0 = least_norm_mean(x, q - 1)
        N = np.linalg.svd(np.array([x**k for k in range(q)]))[2][q:]
        for p in params:
            w = w0 + np.asarray(p) @ N
            yield f"5 points, order {q}, {np.round(p, 2).tolist()}", (np.arange(5), w)


def _solve(hoop, **spec):
    from artery_dae import RunSpec

    with closures(hoop):
        sol = build_run(RunSpec(layout="staggered4", dt_out=0.01, rtol=1e-10, atol=1e-12,
                                **spec)).solve()
    return np.asarray(sol.R_mid), np.asarray(sol.p_mid), np.asarray(sol.R)


def _line(label: str, errs) -> str:
    errs = np.asarray(errs)
    return (f"{label}: " + " ".join(f"{e:.3e}" for e in errs) + "; orders "
            + " ".join(f"{o:.2f}" for o in np.log2(errs[:-1] / errs[1:])))


def orders() -> None:
    grids = (50, 100, 200, 400)
    for scenario in ("relaxation", "forced"):
        for label, hoop in (("layout", None), ("variant", s4.HOOP_MEAN_CLOSURE)):
            runs = {n: _solve(hoop, n=n, scenario=scenario, c=50.0, gamma=2.0, t_end=2.0)
                    for n in (*grids, 1600)}
            for k, name in enumerate(("R(1,t)", "p(1,t)")):
                print(_line(f"{label} {scenario} {name}, n = 50..400 against 1600",
                            [np.abs(runs[n][k] - runs[1600][k]).max() for n in grids]),
                      flush=True)
    case = {"c": 20.0, "gamma": 3.0, "t_end": 0.2}
    ref = _solve(None, n=640, **case)[2]
    for label, hoop in (("layout", None), ("variant", s4.HOOP_MEAN_CLOSURE)):
        errs = [np.abs(_solve(hoop, n=n, **case)[2] - ref[:, ::640 // n]).max()
                for n in (20, 40, 80, 160)]
        print(_line(f"{label} c = 20, gamma = 3, max_x,t |R - R_ref|, n = 20..160", errs),
              flush=True)


def main(argv=None) -> None:
    # The study measures the growth on grids the layout refuses (its end-cell limit).
    s4.Staggered4DAE.max_end_cell = None
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--swap", action="store_true")
    ap.add_argument("--hoop", action="store_true")
    ap.add_argument("--orders", action="store_true")
    args = ap.parse_args(argv)
    if args.orders:
        orders()
    if args.swap:
        for name in (None, *SECOND_ORDER):
            worst, bad = scan(None, name)
            print(f"hoop order 4, {name or 'no'} row swapped: largest Re(s) {worst:.3g}, "
                  f"growing {bad}", flush=True)
    if args.hoop:
        for label, hoop in hoop_rows():
            worst, bad = scan(hoop, stop=True)
            w = np.round(np.asarray(hoop[1]) * 280, 2).tolist()
            print(f"{label}: weights x 280 {w}: "
                  + (f"grows at {bad[0]}" if bad else f"stable, largest Re(s) {worst:.2g}"),
                  flush=True)
    if not (args.swap or args.hoop or args.orders):
        for label, hoop in (("layout", None), ("variant", s4.HOOP_MEAN_CLOSURE)):
            worst, bad = scan(hoop)
            print(f"{label}: largest Re(s) {worst:.3g}; growing: {bad}", flush=True)


if __name__ == "__main__":
    main()
