"""Which part of staggered4 makes its modes grow about a steady flow at gamma = 0 on the graded
grid (docs/layouts.md, "Spectrum over gamma and c" and "The steady flow's growth").

The frozen spectrum (:func:`artery_dae.grid_modes.finite_modes` at (y0, y0')) of the
inviscid model at the consistent start from the viscous steady flow of Q = 0.5 (Re_initial
of the scenario; :func:`artery_dae.problem.steady_flow`, outlet pressure p_ref + 4.5 Q), as
``validation/spectrum4.py --growth`` (``steady_flow_growth``) measures it, with the run's
model given other ends on the same state:

- ``--ends``: flow in + Windkessel out (r1 0.5, r2 4, C 0.2; spectrum4's), flow in +
  pressure out, pressure in + Windkessel out, pressure in + resistance out (r_out 4.5), and
  both pressures prescribed (the steady flow's own drop: the inviscid model accelerates
  from it);
- ``--swap``: spectrum4's ends, the layout's graded grid, one closure row at a time (with
  its mirror) replaced by the second-order stencil on its points
  (:func:`validation.staggered4_closures.closures` at the layout's stretch), and the end
  velocity of the flux and Windkessel conditions (``end_velocity_weights``) the
  second-order extrapolation from the two end midpoints;
- ``--terms``: the frozen spectrum with the Jacobian's advective terms (those
  proportional to the flow: the kinetic energy gradient of (M), ``J_kin``, and the
  2 R v R' of the flux of (C), ``J_flux_R``) dropped, one, the other or both (at the same
  consistent start), and, for n = 50, c = 50, each equation row's share of the growth of
  the fastest-growing mode to first order in the flow, delta s = -w^H dA x / (w^H B x)
  (w, x the left and right modes without the advective terms dA, B = dF/dy'; exact
  here to 6 digits).

Prints the largest Re(s) (shift 0.5), |Im s| / max |s| and the grid-scale fraction of its
mode. The layout is taken without its flow dissipation (``Staggered4DAE.flow_dissipation``,
which removes this growth; ``validation/staggered4_dissipation.py``), ``--dissipation
SIGMA`` with it. Run: ``python -m validation.staggered4_flow [--ends] [--swap]
[--dissipation SIGMA]``; a few seconds per case on two shared cores.
"""

from __future__ import annotations

import argparse
import contextlib

import numpy as np

import artery_dae.layouts.staggered4 as s4
from artery_dae import GridParameters, PhysicalParameters
from artery_dae.ends import EndPressures, Ends, PrescribedPressure, ResistanceOutflow
from artery_dae.ends_flow import PrescribedFlow
from artery_dae.ends_windkessel import Windkessel
from artery_dae.grid_modes import finite_modes, grid_scale_fraction
from artery_dae.layouts import make_model
from artery_dae.problem import consistent_start, steady_flow
from artery_dae.scenarios import Scenario
from validation.staggered4_closures import closures, second_order_row

Q = 0.5
#: The Windkessel of spectrum4's steady flow (r1 + r2 = 4.5).
R1, R2, C = 0.5, 4.0, 0.2
#: (n, c) of the cases, gamma = 0.
CASES = ((50, 50.0), (100, 50.0), (50, 1000.0))
#: The rows swapped by ``--swap``: (operator, row), and "end_velocity".
#: The Jacobian terms proportional to the flow (their places in
#: ``Staggered4DAE._jacobian_terms``).
ADVECTIVE = {"flux R'": 8, "kinetic": 9}
SWAPS = (("n2m_d", 0), ("n2m_d", 1), ("n2m_i", 0), ("n2m_i", 1), ("m2n_d", 0), ("m2n_d", 1),
         ("m2n_i", 0), ("m2n_i", 1), ("m2n_i", 2), ("d1", 0), ("d2", 0), "end_velocity")


def ends(kind: str, p_ref: float, dp: float) -> Ends:
    """The run's ends of ``kind`` ("flow+wk", "flow+p", "p+wk", "p+res", "p+p") about the
    steady flow of drop dp into p_ref + (R1 + R2) Q."""
    p_end = p_ref + (R1 + R2) * Q
    out = {"flow+wk": lambda: Ends(PrescribedFlow(Q), Windkessel(p_ref, R1, R2, C)),
           "flow+p": lambda: Ends(PrescribedFlow(Q), PrescribedPressure(p_end)),
           "p+wk": lambda: Ends(PrescribedPressure(p_end + dp), Windkessel(p_ref, R1, R2, C)),
           "p+res": lambda: Ends(PrescribedPressure(p_end + dp),
                                 ResistanceOutflow(p_ref, R1 + R2)),
           "p+p": lambda: EndPressures(p_end + dp, p_end)}
    return out[kind]()


def frozen_start(kind: str, n: int, c: float, gamma: float = 0.0,
                 layout: str = "staggered4"):
    """(model, y0, y0') of the run of ``kind`` ends from the viscous steady flow."""
    physics = PhysicalParameters(c=c, gamma=gamma)
    grid = GridParameters(n=n, layout=layout)
    p_end = physics.p_ref + (R1 + R2) * Q
    _, y, dp = steady_flow(physics.replace(Re=Scenario().Re_initial), grid, Q, p_end)
    model = make_model(physics, grid, ends(kind, physics.p_ref, dp))
    return (model, *consistent_start(model, 0.0, model.embed(y)))


def frozen_growth(kind: str, n: int, c: float, gamma: float = 0.0,
                  layout: str = "staggered4", drop=()) -> tuple[float, float, float]:
    """(largest Re(s), |Im s| / max |s|, grid-scale fraction) of the frozen spectrum, with
    the Jacobian terms ``drop`` (:data:`ADVECTIVE`) left out."""
    model, y0, yp0 = frozen_start(kind, n, c, gamma, layout)
    with dropped(drop):
        s, V = finite_modes(model, y0, 0.5, yp0)
    j = int(np.argmax(s.real))
    return (float(s[j].real), float(abs(s[j].imag) / np.abs(s).max()),
            grid_scale_fraction(V[model.layout.indices("R"), j]))


@contextlib.contextmanager
def dropped(terms):
    """Staggered4DAE's Jacobian without the terms ``terms`` (names of :data:`ADVECTIVE`)."""
    original = s4.Staggered4DAE._jacobian_terms
    drop = {ADVECTIVE[t] for t in terms}

    def jacobian_terms(self, t, y, yp):
        return [term[:5] + (0.0 * np.asarray(term[5]),) if k in drop else term
                for k, term in enumerate(original(self, t, y, yp))]

    if drop:
        s4.Staggered4DAE._jacobian_terms = jacobian_terms
    try:
        yield
    finally:
        s4.Staggered4DAE._jacobian_terms = original


def row_shares(kind: str, n: int, c: float) -> tuple[complex, complex, list]:
    """(largest s, its first-order estimate, [(row name, share of Re delta s)]) of the
    fastest-growing mode to first order in the advective terms (module docstring)."""
    import scipy.linalg as sl

    model, y0, yp0 = frozen_start(kind, n, c)

    def dense(drop=()):
        with dropped(drop):
            J_y, J_yp = model.jacobian_values(0.0, y0, yp0)
        return model.to_dense(J_y), model.to_dense(J_yp)

    A, B = dense()
    A0, _ = dense(tuple(ADVECTIVE))
    s = sl.eigvals(-A, B)
    s0, W, V = sl.eig(-A0, B, left=True, right=True)
    finite = np.isfinite(s0)
    W, V = W[:, finite], V[:, finite]
    den = np.einsum("ij,ik,kj->j", W.conj(), B, V)
    ds = -np.einsum("ij,ik,kj->j", W.conj(), A - A0, V) / den
    k = int(np.argmax(ds.real))
    share = (-(W[:, k].conj() * ((A - A0) @ V[:, k])) / den[k]).real
    lay = model.layout
    names = {int(i): f"(M) x_{j + 0.5:g}" for j, i in enumerate(lay.indices("u"))}
    names.update({int(i): f"(C) x_{j + 1}" for j, i in enumerate(lay.indices("R"))})
    top = np.argsort(-np.abs(share))[:10]
    return (complex(s[np.isfinite(s)][np.argmax(s[np.isfinite(s)].real)]), complex(ds[k]),
            [(names.get(int(r), f"row {r}"), float(share[r])) for r in top])


@contextlib.contextmanager
def end_velocity_second_order():
    """The end velocity of the flux and Windkessel conditions from the two end midpoints
    (the second-order extrapolation on their positions)."""
    saved = s4.Staggered4Layout.end_velocity_weights

    def weights(self, side):
        cols, w = second_order_row(self._mean, 0 if side == 0 else self.n)
        return cols, w

    s4.Staggered4Layout.end_velocity_weights = weights
    try:
        yield
    finally:
        s4.Staggered4Layout.end_velocity_weights = saved


def _show(label: str, rows) -> None:
    print(f"{label}: " + "; ".join(f"n {n} c {c:g}: {g:+.3g} ({im:.2f}, {gs:.2f})"
                                   for (n, c), (g, im, gs) in rows), flush=True)


def main(argv=None) -> None:
    # The study measures the growth on grids the layout refuses (its end-cell limit).
    s4.Staggered4DAE.max_end_cell = None
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--ends", action="store_true")
    ap.add_argument("--swap", action="store_true")
    ap.add_argument("--terms", action="store_true")
    ap.add_argument("--dissipation", type=float, default=0.0,
                    help="Staggered4DAE.flow_dissipation (0: without, the diagnosis's)")
    args = ap.parse_args(argv)
    s4.Staggered4DAE.flow_dissipation = args.dissipation
    if args.ends:
        for kind in ("flow+wk", "flow+p", "p+wk", "p+res", "p+p"):
            _show(kind, [(case, frozen_growth(kind, *case)) for case in CASES])
        for kind in ("flow+wk", "p+p"):
            _show(f"{kind}, staggered", [(case, frozen_growth(kind, *case, layout="staggered"))
                                         for case in CASES])
    if args.terms:
        for drop in ((), ("kinetic",), ("flux R'",), tuple(ADVECTIVE)):
            for kind in ("flow+wk", "p+p"):
                _show(f"{kind}, without {', '.join(drop) or 'nothing'}",
                      [(case, frozen_growth(kind, *case, drop=drop)) for case in CASES])
        for kind in ("flow+wk", "p+p"):
            s, ds, top = row_shares(kind, 50, 50.0)
            print(f"{kind}, n 50 c 50: s = {s:.6g}, first order Re {ds.real:.6g}; shares: "
                  + ", ".join(f"{name} {v:+.2f}" for name, v in top), flush=True)
    if args.swap:
        stretch = s4.STRETCH
        for swap in (None, *SWAPS):
            for kind in ("flow+wk", "p+p"):
                if swap == "end_velocity":
                    ctx = contextlib.ExitStack()
                    ctx.enter_context(closures(None, None, stretch))
                    ctx.enter_context(end_velocity_second_order())
                else:
                    ctx = closures(None, swap, stretch)
                with ctx:
                    _show(f"{kind}, {swap or 'no'} row swapped",
                          [(case, frozen_growth(kind, *case)) for case in CASES])


if __name__ == "__main__":
    main()
