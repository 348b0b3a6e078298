"""The flow-scaled fourth-difference dissipation of staggered4's (M) (``Staggered4DAE.
flow_dissipation`` = sigma, ``dissipation_skip``; :mod:`artery_dae.layouts.dissipation`):
growth about a steady flow, the static spectrum, and convergence, over sigma.

- ``--growth``: the largest Re(s) of the frozen spectrum at gamma = 0 about two starts:
  flow in Q = 0.5 + Windkessel out from the viscous steady flow
  (:func:`validation.spectrum4.steady_flow_growth`, shift 0.5) and the relaxation run's
  start (:func:`artery_dae.targeted.screen.start_growth_rate` at
  ``run_start(build_run(RunSpec(c=c, gamma=0)))``), on c in ``--cs`` and n in
  ``--grids``, for each sigma of ``--sigmas`` and skip of ``--skips``; the second-order
  layout at the same starts with ``--reference``.
- ``--static``: the static spectrum (:func:`artery_dae.grid_modes.finite_modes` about
  :func:`~artery_dae.grid_modes.static_state`) and the static state with and without the
  dissipation: the largest difference of the sorted eigenvalues and of the states (the
  dissipation vanishes with u, so both must be 0 to round-off).
- ``--convergence``: ``validation/staggered4.py``'s cases (``--cases``; c = 50, gamma = 2,
  t in [0, 2], rtol 1e-10) on n = 24..400, 800, 1600 at each sigma: errors of R(1, t) and
  p(1, t) against the Richardson extrapolation of 800/1600 and the observed orders.

Run: ``python -m validation.staggered4_dissipation --growth [--sigmas 0 0.1 0.3]``, a few
seconds per (sigma, skip); ``--convergence``, about ten minutes per case and sigma on two
shared cores (most of it n = 1600).
"""

from __future__ import annotations

import argparse

import numpy as np

from artery_dae import GridParameters, PhysicalParameters, RunSpec
from artery_dae.grid_modes import finite_modes, static_state
from artery_dae.layouts.staggered4 import Staggered4DAE
from artery_dae.problem import InitialStateError
from artery_dae.run import build_run
from artery_dae.targeted import run_start
from artery_dae.targeted.screen import start_growth_rate
from validation.spectrum4 import steady_flow_growth
from validation.staggered4 import CASES, FINE, FINEST, GRIDS, observed_orders, richardson, run


def set_dissipation(sigma: float, skip: int | None = None) -> None:
    """Staggered4DAE's sigma (and skip) for the models built from here on."""
    Staggered4DAE.flow_dissipation = sigma
    if skip is not None:
        Staggered4DAE.dissipation_skip = skip


def relaxation_start_growth(layout: str, n: int, c: float) -> float:
    """The largest Re(s) about the relaxation run's start at gamma = 0 (inf: no start)."""
    try:
        start = run_start(build_run(RunSpec(c=c, gamma=0.0, layout=layout)))(layout, n)
    except InitialStateError:
        return np.inf
    return start_growth_rate(*start)


def growth_table(layout: str, cs, grids) -> None:
    for c in cs:
        row = []
        for n in grids:
            f = steady_flow_growth(layout, n, c, 0.0)["sigma 0.5"]["max_re"]
            row.append(f"{f:+.2g} / {relaxation_start_growth(layout, n, c):+.2g}")
        label = (f"sigma {Staggered4DAE.flow_dissipation:g}, skip "
                 f"{Staggered4DAE.dissipation_skip}" if layout == "staggered4" else "-")
        print(f"| {layout}, {label}, c = {c:g} | " + " | ".join(row) + " |", flush=True)


def mode_distance(s1: np.ndarray, s0: np.ndarray) -> float:
    """The largest distance from a mode of s1 to the nearest mode of s0, over max |s0|."""
    return float(np.abs(s1[:, None] - s0[None, :]).min(axis=1).max() / np.abs(s0).max())


def static_difference(n: int, c: float, gamma: float, sigma: float
                      ) -> tuple[float, float, float, float]:
    """(:func:`mode_distance` both ways, the larger; max Re(s) off and on; max |y_on - y_off|)
    about the static state."""
    out = []
    for s in (0.0, sigma):
        set_dissipation(s)
        model, y = static_state(PhysicalParameters(c=c, gamma=gamma),
                                GridParameters(n=n, layout="staggered4"))
        modes = finite_modes(model, y)[0]
        out.append((modes, y))
    (s0, y0), (s1, y1) = out
    return (max(mode_distance(s1, s0), mode_distance(s0, s1)), float(s0.real.max()),
            float(s1.real.max()), float(np.abs(y1 - y0).max()))


def convergence(case: str, rtol: float = 1e-10, t_end: float = 2.0) -> None:
    sigma = Staggered4DAE.flow_dissipation
    print(f"[{case}] sigma {sigma:g}, skip {Staggered4DAE.dissipation_skip}", flush=True)
    runs = {n: run(n, "staggered4", case, rtol, t_end) for n in (*GRIDS, FINE, FINEST)}
    rich = [richardson(a, b) for a, b in zip(runs[FINE], runs[FINEST], strict=True)]
    for k, name in enumerate(("R(1,t)", "p(1,t)")):
        errs = [np.abs(runs[n][k] - rich[k]).max() for n in GRIDS]
        print(f"  | {name}, {case}, sigma {sigma:g} | " + " | ".join(f"{e:.3g}" for e in errs)
              + " | " + ", ".join(f"{o:.2f}" for o in observed_orders(GRIDS, errs)) + " |",
              flush=True)


def main(argv=None) -> None:
    # The study measures the growth on grids the layout refuses (its end-cell limit).
    Staggered4DAE.max_end_cell = None
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--growth", action="store_true")
    ap.add_argument("--static", action="store_true")
    ap.add_argument("--convergence", action="store_true")
    ap.add_argument("--sigmas", nargs="+", type=float, default=[0.0, 0.1])
    ap.add_argument("--skips", nargs="+", type=int, default=[Staggered4DAE.dissipation_skip])
    ap.add_argument("--cs", nargs="+", type=float, default=[50.0, 300.0, 1000.0])
    ap.add_argument("--grids", nargs="+", type=int, default=[20, 24, 32, 40, 50, 64, 100])
    ap.add_argument("--reference", action="store_true", help="the staggered layout too")
    ap.add_argument("--cases", nargs="+", choices=list(CASES),
                    default=["relaxation", "flow-windkessel"])
    args = ap.parse_args(argv)
    if args.growth:
        print("| layout, sigma, skip, c | " + " | ".join(f"n = {n}" for n in args.grids)
              + " |  (flow + Windkessel / relaxation start)")
        if args.reference:
            growth_table("staggered", args.cs, args.grids)
        for skip in args.skips:
            for sigma in args.sigmas:
                set_dissipation(sigma, skip)
                growth_table("staggered4", args.cs, args.grids)
    if args.static:
        for sigma in args.sigmas:
            if sigma == 0.0:
                continue
            for n, c, gamma in ((16, 1000.0, 0.0), (32, 50.0, 0.0), (32, 100.0, 0.3),
                                (50, 1000.0, 0.0), (100, 50.0, 2.0)):
                ds, g0, g1, dy = static_difference(n, c, gamma, sigma)
                print(f"static n {n} c {c:g} gamma {gamma:g}, sigma {sigma:g}: modes moved "
                      f"{ds:.1e} of max |s|; max Re(s) {g0:+.2e} -> {g1:+.2e}; max |dy| "
                      f"{dy:.1e}", flush=True)
    if args.convergence:
        for sigma in args.sigmas:
            set_dissipation(sigma)
            for case in args.cases:
                convergence(case)


if __name__ == "__main__":
    main()
