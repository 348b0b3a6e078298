"""The fourth-order staggered layout: the unknowns of ``staggered``, fourth-order stencils.

The unknowns and their order are those of the staggered layout (u at the n
midpoints, R, S, p at the nodes, clamped ends R = R_u, S fixed):

    y = [v_0 | R_1 S_1 p_1 v_1 | ... | R_(n-1) S_(n-1) p_(n-1) v_(n-1)]

and so are the equations and where they are written: (M) at the midpoints,
(C) in flux form, (X) and (P) at the inner nodes, T1 and the elastic T2 at the
midpoints, the viscous part of T2 at the nodes.  Every difference and every
mean of the staggered layout is replaced by a fourth-order one
(``docs/layouts.md``, "staggered4"):

- node -> midpoint and midpoint -> node, derivative
  (-f_(k+3/2) + 27 f_(k+1/2) - 27 f_(k-1/2) + f_(k-3/2)) / (24 dx), error
  (3/640) dx^4 f^(5);
- the same, mean (-f_(k+3/2) + 9 f_(k+1/2) + 9 f_(k-1/2) - f_(k-3/2)) / 16,
  error (3/128) dx^4 f^(4);
- R_x and R_xx at the nodes: (f_(i-2) - 8 f_(i-1) + 8 f_(i+1) - f_(i+2)) / (12 dx)
  and (-f_(i-2) + 16 f_(i-1) - 30 f_i + 16 f_(i+1) - f_(i+2)) / (12 dx^2).

Closures: where a stencil would reach past an end node (or past the first or
last midpoint), the same number of points is shifted inwards against the end and
one more point is added to a derivative's stencil, so that the closure is of
truncation order 4 as well (:func:`closure_orders`): a one-sided mean of 4
points, a one-sided first derivative of 5 points and a second derivative of 6
points (nodes 0..5).  With no stencil of order below 4 anywhere, the global
error is O(dx^4) wherever the scheme is stable; the convergence study measures
it (``validation/staggered4.py``).

The grid is graded (:mod:`.grid_map`, :attr:`Staggered4Layout.stretch` = 0.8: end
cells 0.2 dx, the middle one 1.8 dx, dx = L / n), and every stencil's weights are
those of its own points (the formulas above are the uniform grid's).  On the
uniform grid the closures span several widths of the clamped-end layers at small n
and stiff walls: the observed orders overshoot and fall, and at small gamma on
stiff walls linear modes grow (+15 to +729 on c 50..1000, n 32..100, from the hoop
tension's node mean at nodes 1 and n - 1; a study variant replaces that row,
:attr:`Staggered4DAE.hoop_mean_closure`, :data:`HOOP_MEAN_CLOSURE`,
``validation/staggered4_closures.py``, for the uniform grid only).  The graded grid
resolves the layers: no growing mode about the static state on c 5..1000, gamma 0..8,
every even n from 16 to 100 but n = 20 at c = 1000, and order 4 from n = 50
(docs/layouts.md, "The graded grid").  A grid whose end cell is over
:attr:`Staggered4DAE.max_end_cell` = 2 widths of the clamped-end layer
(:mod:`.clamp_layer`) is refused: every growth found, about the static state, a steady
flow or a run's start, was on such a grid (n = 20 at c = 1000 among them).  About a
steady flow at gamma = 0 exactly, grid-scale modes in the end cells grew (+15 at
c = 50, n = 50, Q = 0.5; from the advective terms of (M) and (C) over the closure
rows, which are not summation-by-parts: ``validation/staggered4_flow.py``).  A
flow-scaled fourth-difference dissipation in (M) removes them
(:attr:`Staggered4DAE.flow_dissipation`, :mod:`.dissipation`: + (sigma / h_j)
(D4^T diag(|v|) D4 v)_j, sigma = 0.1, none at the two end midpoints of each side):
every case measured with n >= 32 (c 50..1000) is below 1e-4, but c = 1000 on
n = 20 and 24 (+5.6, +0.016), grids the end-cell limit refuses; it vanishes with u,
so the static states and their spectra are those without it, and it leaves order 4
(the error at n = 100 +0.1 % for the relaxation, +2.8 % for the flow case;
``validation/staggered4_dissipation.py``).

The residual is three sparse products (the node fields to every midpoint and node
derivative and mean they go through; the midpoint quantities to the nodes; the
kinetic energy and pressure to the midpoints) and pointwise arithmetic.  The
Jacobian is analytic: the chain rule through the same stencils, its index triples
found once (:mod:`.stencil_chain`), each evaluation a few gathers and products.

Every end condition is taken (:class:`Staggered4DAE`); the membrane wall only (the
tube law has no staggered4 model) and a uniform tube only.
"""

from __future__ import annotations

import copy
from math import factorial

import numpy as np
import scipy

from ..model import SemiDiscreteDAE
from .clamp_layer import clamp_layer_width
from .dissipation import (
    apply_operator,
    dissipation_jacobian,
    dissipation_operator,
    dissipation_pattern,
)
from .grid_map import end_cell, smallest_even_n, stretched_nodes
from .staggered import StaggeredLayout, load_membrane_nodes
from .stencil_chain import Chain, aligned, structure
from .tensions import tension_derivatives

#: The smallest number of cells the closures fit in (a node's stencils reach six nodes).
N_MIN = 8

#: The graded grid's alpha (:attr:`Staggered4Layout.stretch`).
STRETCH = 0.8

#: The largest end cell the layout takes, in widths delta of the clamped-end layer
#: (:attr:`Staggered4DAE.max_end_cell`).
MAX_END_CELL = 2.0

#: The layout's sigma of the flow dissipation (:attr:`Staggered4DAE.flow_dissipation`).
DISSIPATION = 0.1

#: A node mean of the hoop tension T2 at node 1 (mirrored at n - 1) without growing
#: modes, for the study variant: midpoints 1/2..9/2, the weights of least norm that
#: are exact for quadratics (order 3, (150, 93, 46, 9, -18) / 280).  The layout's
#: order-4 mean there (midpoints 1/2..7/2) gives growing grid-scale modes at small
#: gamma on stiff walls (+83 at c = 100, gamma = 0, n = 32), and so does every
#: order-4 mean on midpoints 1/2..9/2 that was tried; this one has none on the
#: grids measured, but a larger error next to the ends (docs/layouts.md, "The
#: closures and the spectrum").
HOOP_MEAN_CLOSURE = (np.arange(5), np.array([150.0, 93.0, 46.0, 9.0, -18.0]) / 280.0)


def stencil_weights(offsets, x0: float, order: int) -> np.ndarray:
    """Weights w with sum_k w_k f(offsets_k) = f^(order)(x0) dx^order for polynomials of
    degree < len(offsets) (offsets and x0 in units of dx).

    Parameters
    ----------
    offsets : sequence of float
        The points of the stencil, distinct.
    x0 : float
        Where the derivative (order 0: the value) is taken.
    order : int
        The derivative, 0 (interpolation), 1 or 2.

    Returns
    -------
    array, shape (len(offsets),)
    """
    d = np.asarray(offsets, dtype=float) - x0
    K = d.size
    V = np.array([d**q / factorial(q) for q in range(K)])
    rhs = np.zeros(K)
    rhs[order] = 1.0
    return np.linalg.solve(V, rhs)


def truncation_order(offsets, x0: float, order: int) -> int:
    """The truncation order of the stencil: the smallest q - order (q >= len(offsets)) whose
    moment sum_k w_k (offsets_k - x0)^q does not vanish."""
    w = stencil_weights(offsets, x0, order)
    d = np.asarray(offsets, dtype=float) - x0
    for q in range(d.size, d.size + 4):
        if abs(w @ d**q) > 1e-9:
            return q - order
    return d.size + 4 - order


def weights_order(w, offsets, x0: float, order: int) -> int:
    """The truncation order of given weights w (sum_k w_k f(offsets_k) for f^(order)(x0)
    dx^order): the smallest q - order whose moment sum_k w_k (offsets_k - x0)^q differs
    from q! [q = order]."""
    d = np.asarray(offsets, dtype=float) - x0
    w = np.asarray(w, dtype=float)
    for q in range(d.size + 4):
        if abs(w @ d**q - (factorial(q) if q == order else 0.0)) > 1e-9:
            return q - order
    return d.size + 4 - order


class Operator:
    """A stencil operator on the first axis: out_r = sum_k W[r, k] f[cols[r, k]] / dx^order.

    Parameters
    ----------
    targets : array
        Where each row's value is taken, in units of dx from x = 0.
    sources : array
        The positions of the points of f (units of dx), increasing.
    order : int
        The derivative (0: interpolation).
    interior : array of int, shape (K,)
        The interior stencil: offsets of the source points from the first source point
        at or above each target minus ``len(interior) // 2``.
    closure : int
        The number of points of a closure, shifted against the end.
    dx : float
    """

    def __init__(self, targets, sources, order: int, width: int, closure: int,
                 dx: float) -> None:
        targets = np.asarray(targets, dtype=float)
        sources = np.asarray(sources, dtype=float)
        self._targets, self._sources, self._order, self._dx = targets, sources, order, dx
        m = sources.size
        rows, W, orders = [], [], []
        K = closure
        for x0 in targets:
            first = int(np.searchsorted(sources, x0 - 1e-9)) - width // 2
            if first < 0 or first + width > m:
                # Against an end: ``closure`` points shifted inwards.
                start = 0 if first < 0 else m - K
                cols = np.arange(start, start + K)
            else:
                cols = np.arange(first, first + width)
            w = stencil_weights(sources[cols], x0, order)
            rows.append(cols)
            W.append(w)
            orders.append(truncation_order(sources[cols], x0, order))
        size = max(len(c) for c in rows)
        self.cols = np.zeros((len(rows), size), dtype=np.int64)
        self.W = np.zeros((len(rows), size))
        #: The entries of ``cols`` and ``W`` that are points of the row's stencil (the
        #: others pad the shorter rows).
        self.used = np.zeros((len(rows), size), dtype=bool)
        for r, (c, w) in enumerate(zip(rows, W, strict=True)):
            self.cols[r, :c.size] = c
            self.W[r, :c.size] = w / dx**order
            self.used[r, :c.size] = True
        self.shape = (len(rows), m)
        #: The truncation order of each row's stencil.
        self.orders = np.array(orders)
        # The interior rows share one stencil, shifted: applied as a sum of slices (the
        # residual's per-step cost); the few closure rows by indexing.
        first = self.cols[:, 0] - np.arange(len(rows))
        inner = np.array([c.size == width for c in rows])
        shift = int(np.median(first[inner]))
        inner &= first == shift
        idx = np.flatnonzero(inner)
        self._lo, self._hi, self._shift = int(idx[0]), int(idx[-1]) + 1, shift
        self._w = self.W[idx[idx.size // 2], :width].copy()
        if not np.allclose(self.W[self._lo:self._hi, :width], self._w, rtol=1e-12, atol=0):
            # A graded grid: every row its own weights, all applied by indexing.
            self._lo = self._hi = 0
        self._edge = np.flatnonzero(~((np.arange(len(rows)) >= self._lo)
                                      & (np.arange(len(rows)) < self._hi)))

    def matrix(self):
        """The operator as a scipy CSR matrix of shape (rows, sources)."""
        rows = np.broadcast_to(np.arange(self.shape[0])[:, None], self.used.shape)
        return scipy.sparse.csr_matrix(
            (self.W[self.used], (rows[self.used], self.cols[self.used])), shape=self.shape)

    def rows(self, start: int, stop: int) -> Operator:
        """The weight tables (``cols``, ``W``, ``used``) of rows start..stop - 1, for the
        Jacobian's chains (:mod:`.stencil_chain`); the copy is not to be applied to f."""
        out = copy.copy(self)
        out.cols, out.W, out.used = (a[start:stop] for a in (self.cols, self.W, self.used))
        out.orders = self.orders[start:stop]
        out.shape = (stop - start, self.shape[1])
        return out

    def with_row(self, r: int, cols, w) -> Operator:
        """A copy whose row r and its mirror (the row r from the other end) are closures
        of the points ``cols`` (source indices; the mirror's are m - 1 - cols, its
        weights those of ``w`` times (-1)^order) with the weights ``w`` (unscaled: they
        are divided by dx^order as the others)."""
        out = copy.copy(self)
        cols, w = np.asarray(cols), np.asarray(w, dtype=float)
        pad = ((0, 0), (0, max(0, cols.size - self.cols.shape[1])))
        out.cols, out.W, out.used = (np.pad(t, pad) for t in (self.cols, self.W, self.used))
        out.orders = self.orders.copy()
        nr, m = self.shape
        sign = -1.0 if self._order % 2 else 1.0
        for row, c, wt in ((r, cols, w), (nr - 1 - r, m - 1 - cols, sign * w)):
            out.cols[row], out.W[row], out.used[row] = 0, 0.0, False
            out.cols[row, :c.size] = c
            out.W[row, :c.size] = wt / self._dx**self._order
            out.used[row, :c.size] = True
            out.orders[row] = weights_order(wt, self._sources[c], self._targets[row],
                                            self._order)
        out._edge = np.union1d(self._edge, [r, nr - 1 - r]).astype(np.int64)
        return out

    def __call__(self, f: np.ndarray) -> np.ndarray:
        lo, hi, c0 = self._lo, self._hi, self._shift
        out = np.empty((self.W.shape[0], *f.shape[1:]), dtype=np.result_type(f, float))
        if hi > lo:
            acc = self._w[0] * f[lo + c0:hi + c0]
            for k in range(1, self._w.size):
                acc += self._w[k] * f[lo + c0 + k:hi + c0 + k]
            out[lo:hi] = acc
        e = self._edge
        W = self.W[e].reshape(self.W[e].shape + (1,) * (f.ndim - 1))
        out[e] = (W * f[self.cols[e]]).sum(axis=1)
        return out


def operators(n: int, dx: float, hoop=None, nodes=None) -> dict[str, Operator]:
    """The layout's stencils on n cells: node positions ``nodes`` (units of dx; default the
    uniform 0..n), midpoints the means of neighbouring nodes (1/2..n - 1/2 on the uniform
    grid).

    Keys: "n2m_d", "n2m_i" (nodes -> the n midpoints), "m2n_d" (midpoints -> the inner
    nodes), "m2n_i" (midpoints -> all n + 1 nodes), "m2n_i_hoop" (the same for the hoop
    tension: ``hoop`` = (midpoints, weights) of its row at node 1, mirrored at n - 1;
    None: the rows of "m2n_i"), "d1", "d2" (nodes -> inner nodes).
    """
    nodes = np.arange(n + 1, dtype=float) if nodes is None else np.asarray(nodes, float)
    mean = node_mean(n, dx, nodes)
    mids = 0.5 * (nodes[1:] + nodes[:-1])
    inner = nodes[1:-1]
    return {
        "n2m_d": Operator(mids, nodes, 1, 4, 5, dx),
        "n2m_i": Operator(mids, nodes, 0, 4, 4, dx),
        "m2n_d": Operator(inner, mids, 1, 4, 5, dx),
        "m2n_i": mean,
        "m2n_i_hoop": mean if hoop is None else mean.with_row(1, *hoop),
        "d1": Operator(inner, nodes, 1, 5, 5, dx),
        "d2": Operator(inner, nodes, 2, 5, 6, dx),
    }


def node_mean(n: int, dx: float, nodes=None) -> Operator:
    """The midpoint -> node mean on n cells, at all n + 1 nodes (the end rows extrapolate);
    ``nodes`` as in :func:`operators`."""
    nodes = np.arange(n + 1, dtype=float) if nodes is None else np.asarray(nodes, float)
    return Operator(nodes, 0.5 * (nodes[1:] + nodes[:-1]), 0, 4, 4, dx)


def closure_orders(n: int = 16) -> dict[str, tuple[int, int]]:
    """(lowest truncation order of a closure row, interior order) of each operator."""
    ops = operators(n, 1.0)
    out = {}
    for name, op in ops.items():
        o = op.orders
        out[name] = (int(o[op._edge].min()), int(o[o.size // 2]))
    return out


class Staggered4Layout(StaggeredLayout):
    """The unknowns of the staggered layout on the graded grid; the nodal velocity a
    fourth-order mean."""

    name = "staggered4"
    #: alpha of the graded grid (:func:`.grid_map.stretched_nodes`): end cells 0.2 dx,
    #: the middle one 1.8 dx (dx = L / n). The smallest of 0.6, 0.7, 0.8, 0.9 with no
    #: growing mode about the static state on c 5..1000, gamma 0..8, every even n
    #: 16..100 but n = 20 at c = 1000 (docs/layouts.md, "The graded
    #: grid"); 0 is the uniform grid of the closure studies.
    stretch: float = STRETCH

    def _node_positions(self) -> np.ndarray:
        return stretched_nodes(self.n, self.L, self.stretch)

    @property
    def nodes_in_dx(self) -> np.ndarray:
        """The node positions in units of dx = L / n (what :func:`operators` takes)."""
        return self.x / self.dx

    @property
    def _mean(self) -> Operator:
        """The midpoint -> node mean (built once: an end condition asks for its end row at
        every residual)."""
        op = self.__dict__.get("_m2n_i")
        if op is None:
            op = self.__dict__["_m2n_i"] = node_mean(self.n, 1.0, self.nodes_in_dx)
        return op

    def nodal_velocity(self, u: np.ndarray) -> np.ndarray:
        """Fourth-order means of the midpoint velocities (4-point closures at the ends)."""
        u = np.asarray(u, dtype=float)
        return np.moveaxis(self._mean(np.moveaxis(u, -1, 0)), 0, -1)

    def end_velocity_weights(self, side: int) -> tuple[np.ndarray, np.ndarray]:
        op = self._mean
        r = 0 if side == 0 else self.n
        return op.cols[r].copy(), op.W[r].copy()


class Staggered4DAE(SemiDiscreteDAE):
    """F(t, y, y') = 0 in the fourth-order staggered layout.

    Every end condition: a prescribed pressure, one that owns the end pressure
    (resistance, Windkessel: fed the flow R_end^2 u_end with u_end the fourth-order
    extrapolation of the midpoint velocities, :meth:`Staggered4Layout.end_velocity_weights`)
    and one that gives the flux (prescribed flow, :meth:`_flux_residual`).
    """

    layout_class = Staggered4Layout
    takes_flux = True
    takes_geometry = False
    #: (midpoints, weights) of the node mean of the hoop tension T2 (its elastic part and
    #: lambda1_t) at node 1 (mirrored at n - 1); None (the layout's): the order-4 closure
    #: of the other node means (midpoints 1/2..7/2).  The study variant of
    #: ``validation/staggered4_closures.py`` sets :data:`HOOP_MEAN_CLOSURE`.
    hoop_mean_closure: tuple | None = None
    #: sigma of the flow-scaled dissipation of (M): + (sigma / h_j) (D4^T diag(|v|) D4 v)_j
    #: at midpoint j (:mod:`.dissipation`, h_j its cell's width), which removes the growth
    #: about a steady flow at gamma = 0; 0: none.  The smallest of 0.01, 0.03, 0.1, 0.3, 1
    #: with no growing mode above 1e-3 about flow in + Windkessel out (c 50, 1000; n 32,
    #: 50, 100) and the relaxation run's start (c 50, 1000; n 32) (docs/layouts.md, "Where
    #: the steady flow's growth comes from").
    flow_dissipation: float = DISSIPATION
    #: The end midpoints (each side) whose (M) has no dissipation (:mod:`.dissipation`).
    dissipation_skip: int = 2
    #: The largest end cell x_1 - x_0 taken, in widths delta of the clamped-end layer
    #: (:func:`.clamp_layer.clamp_layer_width`); a coarser grid is refused (ValueError).
    #: On coarser end cells linear modes grow at gamma = 0 (measured, n 16..40 x c
    #: 100..1000, docs/layouts.md, "Coarse end cells"): about the static state (+8.0 at
    #: n = 20, c = 1000, x_1 = 3.3 delta; +0.60 at c = 838, 3.0 delta), a steady flow
    #: (+85, +2.7 at n = 16, 20, c = 1000; +0.014 at n = 16, c = 278, 2.24 delta, -0.066
    #: at 2.21) and the relaxation run's start (+5.6 at n = 20, c = 1000; +0.77 at c = 774),
    #: faster than the second-order layout's at the same start.  Below 2.2 delta none grew
    #: faster than that, nor at all about the static state (n 16..100, c 5..1000) or the
    #: steady flow; 2.0 leaves a margin (c = 1000: n >= 32, the targeted run's first
    #: pilot).  Measured on the layout's stretch 0.8; None: no limit (the studies of the
    #: growth, and other stretches).
    max_end_cell: float | None = MAX_END_CELL

    def __init__(self, physics, grid, ends) -> None:
        if grid.n < N_MIN:
            raise ValueError(f"n = {grid.n} is too small for layout = 'staggered4'; "
                             f"admissible: even n >= {N_MIN}")
        self._check_end_cell(physics, grid.n)
        self._chains = None
        # sigma and skip as the model is built: its Jacobian pattern depends on them.
        self._sigma, self._skip = float(self.flow_dissipation), int(self.dissipation_skip)
        super().__init__(physics, grid, ends)

    def _check_end_cell(self, physics, n: int) -> None:
        """Refuse a grid whose end cell exceeds :attr:`max_end_cell` layer widths."""
        if self.max_end_cell is None:
            return
        delta = clamp_layer_width(physics)
        limit = self.max_end_cell * delta
        stretch = self.layout_class.stretch
        h = end_cell(n, physics.L, stretch)
        if h > limit:
            n_min = smallest_even_n(physics.L, stretch, limit, n)
            raise ValueError(
                f"n = {n} is too coarse for layout = 'staggered4' on this wall: its end cell "
                f"({h:.3g}) is {h / delta:.2f} widths of the clamped-end layer (delta = "
                f"{delta:.3g}), more than the {self.max_end_cell:g} it takes (its linear modes "
                f"grow on coarser end cells: docs/layouts.md, 'Coarse end cells'); "
                f"admissible: even n >= {n_min}, or layout = 'staggered'")

    def _setup(self) -> None:
        n = self.n
        self._point_sets = {"mid": np.arange(n), "inner": np.arange(1, n),
                            "ends": np.array([0, n])}
        col = (slice(None),) + (None,) * (self._R.ndim - 1)
        self._inv_R_u_mid = self.inv_R_u_mid[col]
        self._inv_R_u_inner = self.inv_R_u_nodes[1:-1][col]
        # R, S, R_t, S_t stacked in one buffer (views of it are the node buffers), so that
        # one sparse product gives every derivative and mean they go through; likewise
        # the midpoint quantities that go to the nodes.
        batch = self._R.shape[1:]
        Z = np.empty((4, n + 1, *batch), dtype=self._R.dtype)
        Z[0], Z[1], Z[2], Z[3] = self._R, self._S, self._Rt, self._St
        self._Z = Z
        self._R, self._S, self._Rt, self._St = Z[0], Z[1], Z[2], Z[3]
        self._mids = np.zeros((5, n, *batch), dtype=self._R.dtype)
        if not hasattr(self, "_stage"):
            self._build_stages()
        #: Weights of the extrapolation from nodes 1..4 to the end node 0 (the grid is
        #: symmetric about L / 2: the same from n - 1..n - 4 to n).
        x = self.layout.nodes_in_dx
        self._end_extrapolation = stencil_weights(x[1:5], x[0], 0)
        self._diss_scale = self._sigma / np.diff(self.layout.x)
        if self._sigma and not hasattr(self, "_diss_ops"):
            self._diss_ops = dissipation_operator(n, self._diss_scale, self._skip)

    def _build_stages(self) -> None:
        """The stencils (:func:`operators`) and the residual's three sparse products."""
        n = self.n
        ops = self._ops = operators(n, self.dx, self.hoop_mean_closure,
                                    self.layout.nodes_in_dx)
        Dnm, Inm, Dmn = (ops[k].matrix() for k in ("n2m_d", "n2m_i", "m2n_d"))
        Imn = ops["m2n_i"].matrix()
        Imn_c = Imn[1:-1]
        Imn_h = ops["m2n_i_hoop"].matrix()[1:-1]
        # Nodes (R, S, R_t, S_t) -> a, b, a_t, b_t, r, r_t at the midpoints, R_x, R_xx inner.
        blocks = scipy.sparse.bmat
        stage1 = blocks([[Dnm, None, None, None], [None, Dnm, None, None],
                         [None, None, Dnm, None], [None, None, None, Dnm],
                         [Inm, None, None, None], [None, None, Inm, None],
                         [ops["d1"].matrix(), None, None, None],
                         [ops["d2"].matrix(), None, None, None]], format="csr")
        # Midpoints (T1, v, T2e, lambda1_t, F = r^2 v) -> T1, ubar, T2e, lambda1_t at the
        # nodes, (T1)_x and F_x at the inner nodes.
        stage2 = blocks([[Imn_c, None, None, None, None], [None, Imn, None, None, None],
                         [None, None, Imn_h, None, None], [None, None, None, Imn_h, None],
                         [Dmn, None, None, None, None], [None, None, None, None, Dmn]],
                        format="csr")
        self._stage = (stage1, stage2, Dnm)

    def end_pressure_guess(self, p_inner: np.ndarray, side: int):
        """The end pressure extrapolated from the four inner nodes next to the end (order 4:
        the neighbouring node's pressure, an O(dx) error in the Windkessel's start P_c,
        made such runs converge at order 1)."""
        w = self._end_extrapolation
        return w @ p_inner[:4] if side == 0 else w @ p_inner[:-5:-1]

    # ------------------------------------------------------------ a flux end
    def _flux_weights(self, side: int) -> tuple[np.ndarray, np.ndarray]:
        """(places in y of the midpoint velocities, weights) of u at the end node (the
        fourth-order extrapolation, the end row of the midpoint -> node mean)."""
        points, w = self.layout.end_velocity_weights(side)
        return self.layout.index("u", points), w

    def _flux_row(self, side: int) -> int:
        # (M) of the end midpoint gives way to the flux condition; the end pressure's row
        # takes the condition's time derivative with (M) substituted.
        return int(self.layout.index("u", [0 if side == 0 else self.n - 1])[0])

    def _flux_residual(self, t, y, yp, out, side, Q, Q_t) -> None:
        """A flux Q at the end: R_end^2 u_end = Q, u_end = sum_j w_j v_j the fourth-order
        extrapolation of the midpoint velocities (order 4, as every closure).

        The condition replaces (M) at the end midpoint (its row; v there is algebraic).
        Its time derivative sum_j w_j v_j' = Q_t / R_end^2, with each v_j' taken from
        (M) at midpoint j, is the equation of the end pressure, which enters (M) at the
        end midpoints through the pressure gradient: Q_t / R_end^2 + sum_j w_j (M_j -
        v_j') = 0, algebraic, so the DAE stays of index 1 (as in the staggered layout,
        whose extrapolation is the single end midpoint).
        """
        cols, w = self._flux_weights(side)
        R2 = self.R_clamp[side] ** 2
        p_at = self.end_pressure_slot(side)
        out[p_at] = Q_t / R2 + w @ (out[cols] - yp[cols])
        out[self._flux_row(side)] = R2 * (w @ y[cols]) - Q

    def _flux_terms(self, t, y, yp, side, Q, Q_t) -> list:
        # The end pressure's row is assembled with (M)'s terms (_build_chains); here the
        # condition's row.
        cols, w = self._flux_weights(side)
        row = np.full(cols.size, self._flux_row(side))
        return [("y", None, row, cols, None, self.R_clamp[side] ** 2 * w)]

    def _load(self, y: np.ndarray, yp: np.ndarray) -> np.ndarray:
        """The node buffers from y, y' (the end pressures from ``_p_ends``); returns the first
        stage: a, b, a_t, b_t, r, r_t at the midpoints (n each), R_x, R_xx at the inner nodes
        (n - 1 each), stacked."""
        load_membrane_nodes(self, y, yp)
        Z = self._Z
        return self._stage[0] @ Z.reshape(Z.shape[0] * Z.shape[1], *Z.shape[2:])

    # --------------------------------------------------------------- residual
    def _core_residual(self, t: float, y: np.ndarray, yp: np.ndarray,
                       out: np.ndarray | None = None) -> np.ndarray:
        """F(t, y, y') on the grid, vectorised (y, yp of shape (size,) or (size, batch))."""
        if out is None:
            out = np.empty(y.shape, dtype=np.result_type(y, yp, float))
        n = self.n
        wall = self.wall
        stage1, stage2, Dnm = self._stage
        w = self._load(y, yp)
        R, p, Rt = self._R, self._p, self._Rt
        v = y[0::4]
        Rc = R[1:-1]
        a, b, at, bt, Rbar, rt = (w[k * n:(k + 1) * n] for k in range(6))
        A, Rxx = w[6 * n:7 * n - 1], w[7 * n - 1:]

        s = np.sqrt(1.0 + a * a)
        l1 = s / b
        mids = self._mids
        mids[0], mids[2] = wall.tensions(l1, Rbar * self._inv_R_u_mid)
        mids[1] = v
        mids[4] = Rbar * Rbar * v
        viscous = wall.viscous
        if viscous:
            l1t = a * at / (b * s) - s * bt / (b * b)
            mids[0] += wall.viscous_T1(l1t, rt * self._inv_R_u_mid)
            mids[3] = l1t
        nodal = stage2 @ mids.reshape(5 * n, *mids.shape[2:])
        m = n - 1
        T1n, ub, T2 = nodal[:m], nodal[m:m + n + 1], nodal[m + n + 1:2 * m + n + 1]
        T1x, G = nodal[3 * m + n + 1:4 * m + n + 1], nodal[4 * m + n + 1:]
        if viscous:
            # The viscous part of T2 at the node, as in the staggered layout.
            T2 = T2 + wall.viscous_T2(nodal[2 * m + n + 1:3 * m + n + 1],
                                      Rt[1:-1] * self._inv_R_u_inner)
        q = 1.0 + A * A
        sq = np.sqrt(q)

        X = A * (T1n - T2) + Rc * T1x
        M = yp[0::4] + Dnm @ (0.5 * ub * ub + p)
        if self.inv_Re:
            X = X + self.friction.k_shear * ub[1:-1] * A
            M = M + self.friction.loss(v, Rbar)
        if self._sigma:
            M = M + apply_operator(self._diss_ops, v)
        out[0::4] = M
        out[1::4] = yp[1::4] + G * 0.5 / Rc
        out[2::4] = X
        out[3::4] = (T2 / Rc - Rxx * T1n / q) / sq - p[1:-1]
        return out

    # --------------------------------------------------------------- Jacobian
    def _build_chains(self) -> None:
        """The index triples of every Jacobian term (:mod:`.stencil_chain`), once."""
        n = self.n
        ops = self._ops
        lay = self.layout
        nodes, mids, inner = np.arange(n + 1), np.arange(n), np.arange(1, n)
        # Sources at the nodes: R, S (and their rates) are unknowns at the inner nodes only.
        node_src = np.where((nodes >= 1) & (nodes <= n - 1), nodes, -1)
        slot = {f: lay.index(f, nodes) for f in ("R", "S", "p")}
        slot["u"] = lay.index("u", mids)
        rows = {"X": lay.index("S", inner), "P": lay.index("p", inner),
                "C": lay.index("R", inner), "M": lay.index("u", mids)}
        # Inner rows from midpoints (derivative and mean on the derivative's points),
        # midpoints from nodes (the same), inner rows from nodes (R_xx and R_x).
        cO, (wDmn, wImn, wImnH) = aligned(ops["m2n_d"], ops["m2n_i"].rows(1, n),
                                          ops["m2n_i_hoop"].rows(1, n))
        cI, (wDnm, wInm) = aligned(ops["n2m_d"], ops["n2m_i"])
        cN, (wD2, wD1) = aligned(ops["d2"], ops["d1"])
        mO, mI, mN = (structure(wDmn, wImn, wImnH), structure(wDnm, wInm),
                      structure(wD2, wD1))
        Imn = ops["m2n_i"]
        ch = {
            "tension": Chain(cO, mO, cI, mI, np.arange(n - 1), node_src),
            "node": Chain(cN, mN, None, None, np.arange(n - 1), node_src),
            "shear": Chain(cO, structure(wImn), None, None, np.arange(n - 1), mids),
            "flux_v": Chain(cO, structure(wDmn), None, None, np.arange(n - 1), mids),
            "flux_R": Chain(cO, structure(wDmn), cI, structure(wInm), np.arange(n - 1),
                            node_src),
            "kinetic": Chain(ops["n2m_d"].cols, ops["n2m_d"].used, Imn.cols, Imn.used,
                             np.arange(n), mids),
            "pressure": Chain(ops["n2m_d"].cols, ops["n2m_d"].used, None, None,
                              np.arange(n), np.where(slot["p"] >= 0, nodes, -1)),
            "friction": Chain(cI, structure(wInm), None, None, np.arange(n), node_src),
        }
        self._w = {"Dmn": wDmn, "Imn": wImn, "ImnH": wImnH, "Dnm": wDnm, "Inm": wInm, "D2": wD2,
                   "D1": wD1, "Imn_all": Imn.W}
        # (kind, rows, cols) of each term, in the order _jacobian_terms gives the values.
        t = ch["tension"]
        rt, ct = t.rows, t.cols
        XP_RS = (np.concatenate([rows["X"][rt], rows["X"][rt], rows["P"][rt], rows["P"][rt]]),
                 np.concatenate([slot["R"][ct], slot["S"][ct], slot["R"][ct], slot["S"][ct]]))
        c = ch["node"]
        R_in, u_all = slot["R"][inner], slot["u"]
        self._places = [
            ("y",) + XP_RS,
            ("yp",) + XP_RS,
            ("y", np.concatenate([rows["X"][c.rows], rows["P"][c.rows]]),
             np.concatenate([slot["R"][c.cols]] * 2)),
            ("y", np.concatenate([rows["X"], rows["P"], rows["C"]]), np.tile(R_in, 3)),
            ("yp", np.concatenate([rows["X"], rows["P"], rows["C"]]), np.tile(R_in, 3)),
            ("y", rows["P"], slot["p"][inner]),
            ("y", rows["X"][ch["shear"].rows], u_all[ch["shear"].cols]),
            ("y", rows["C"][ch["flux_v"].rows], u_all[ch["flux_v"].cols]),
            ("y", rows["C"][ch["flux_R"].rows], slot["R"][ch["flux_R"].cols]),
            ("y", rows["M"][ch["kinetic"].rows], u_all[ch["kinetic"].cols]),
            ("y", rows["M"][ch["pressure"].rows], slot["p"][ch["pressure"].cols]),
            ("y", rows["M"][ch["friction"].rows], slot["R"][ch["friction"].cols]),
            ("y", rows["M"], u_all),
            ("yp", rows["M"], u_all),
        ]
        if self._sigma:
            diss_rows, diss_cols = dissipation_pattern(n, self._skip)
            self._places.append(("y", rows["M"][diss_rows], u_all[diss_cols]))
        # The rows of (M) (by midpoint) of the places that are (M)'s: at a flux end (M)'s
        # row at the end midpoint goes, and sum_j w_j ((M)_j - v_j') is the end pressure's
        # row (_flux_residual).
        self._n_entries = [p[1].size for p in self._places]
        M_of = {9: ch["kinetic"].rows, 10: ch["pressure"].rows, 11: ch["friction"].rows,
                12: mids, 13: None}
        if self._sigma:
            M_of[14] = diss_rows
        self._copies = {}
        if self._flux:
            keep = np.ones(n)
            for side, _, _, _ in self._flux:
                keep[0 if side == 0 else n - 1] = 0.0
            for k, j in M_of.items():
                kind, r_, c_ = self._places[k]
                j = mids if j is None else j
                copies = [(np.arange(j.size), keep[j])]
                if k != 13:  # the v' of sum_j w_j ((M)_j - v_j') cancel
                    for side, _, p_slot, _ in self._flux:
                        points, w = self.layout.end_velocity_weights(side)
                        w_of = np.zeros(n)
                        w_of[points] = w
                        at = np.flatnonzero(np.isin(j, points))
                        copies.append((at, w_of[j[at]]))
                        r_ = np.concatenate([r_, np.full(at.size, p_slot)])
                        c_ = np.concatenate([c_, c_[at]])
                self._places[k] = (kind, r_, c_)
                self._copies[k] = copies
        self._chains = ch
        # The constant values: the pressure gradient's weights.
        self._p_weights = ch["pressure"].values(wDnm[None], np.ones(n + 1))[0]

    def _jacobian_terms(self, t: float, y: np.ndarray, yp: np.ndarray) -> list:
        if self._chains is None:
            self._build_chains()
        ch, w = self._chains, self._w
        n = self.n
        wall = self.wall
        viscous = wall.viscous
        w1 = self._load(y, yp)
        R = self._R
        stage2 = self._stage[1]
        a, b, at, bt, r, rt = (w1[k * n:(k + 1) * n] for k in range(6))
        A, Rxx = w1[6 * n:7 * n - 1], w1[7 * n - 1:]
        v = y[0::4]
        Rc = R[1:-1]
        s = np.sqrt(1.0 + a * a)
        mid = tension_derivatives(wall, self.R_u_mid, a, b, s, s / b, r, at, bt, rt)
        mids = np.stack([mid.T1, v, mid.T2e, mid.l1t, r * r * v])
        nodal = stage2 @ mids.reshape(5 * n)
        m = n - 1
        T1n, ub, T2 = nodal[:m], nodal[m:m + n + 1], nodal[m + n + 1:2 * m + n + 1]
        T1x, G = nodal[3 * m + n + 1:4 * m + n + 1], nodal[4 * m + n + 1:]
        k21, k22 = (wall.dT2v_dlambda1t, wall.dT2v_dlambda2t) if viscous else (0.0, 0.0)
        R_u = self.R_u_nodes[1:-1]
        T2 = T2 + k21 * nodal[2 * m + n + 1:3 * m + n + 1] + k22 * self._Rt[1:-1] / R_u
        q = 1.0 + A * A
        sq = np.sqrt(q)
        ks = self.friction.k_shear

        # Sensitivities of (X) and (P) (rows 0, 1) to T1 at the node, (T1)_x, T2, R_x, R_xx
        # and R at the node.
        dT1n = np.stack([A, -Rxx / (q * sq)])
        dT2 = np.stack([-A, 1.0 / (Rc * sq)])
        dA = np.stack([T1n - T2 + ks * ub[1:-1], A * (3.0 * Rxx * T1n / q - T2 / Rc) / (q * sq)])
        dRc = np.stack([T1x, -T2 / (Rc * Rc * sq)])
        wI, wD = w["Imn"], w["Dmn"]
        # Through the midpoint tensions: T1 (node mean and x-derivative) and T2 (node mean
        # of T2e and of lambda1_t, whose part in T2 is k21 lambda1_t).
        h1 = dT1n[:, None, :, None] * wI
        h1[0, 0] += Rc[:, None] * wD
        h2 = dT2[:, None, :, None] * w["ImnH"]
        Dn, In = w["Dnm"], w["Inm"]
        d1, d2e, dl1t = mid.dT1, mid.dT2e, mid.dl1t
        g1 = np.stack([d1["a"][:, None] * Dn + d1["r"][:, None] * In, d1["b"][:, None] * Dn])
        g2 = np.stack([(d2e["a"] + k21 * dl1t["a"])[:, None] * Dn + d2e["r"][:, None] * In,
                       (d2e["b"] + k21 * dl1t["b"])[:, None] * Dn])
        tc = ch["tension"]
        J_y = (tc.values(h1, g1) + tc.values(h2, g2)).ravel()
        if viscous:
            d1t, dl1 = mid.dT1t, mid.dl1
            g1t = np.stack([d1t["a"][:, None] * Dn + d1t["r"][:, None] * In,
                            d1t["b"][:, None] * Dn])
            g2t = np.stack([(k21 * dl1["a"])[:, None] * Dn, (k21 * dl1["b"])[:, None] * Dn])
            J_yp = (tc.values(h1, g1t) + tc.values(h2, g2t)).ravel()
        else:
            J_yp = np.zeros_like(J_y)
        # Directly on R at the nodes: R_x and R_xx; R at the node itself.
        hN = dA[:, :, None] * w["D1"]
        hN[1] += (-T1n / (q * sq))[:, None] * w["D2"]
        J_node = ch["node"].values(hN, np.ones(n + 1)).ravel()
        J_self = np.concatenate([dRc[0], dRc[1], -0.5 * G / (Rc * Rc)])
        J_self_t = np.concatenate([dT2[0] * k22 / R_u, dT2[1] * k22 / R_u, np.ones(n - 1)])
        # The wall shear k_shear ubar R_x of (X); the flux F = r^2 v of (C).
        J_shear = ch["shear"].values((ks * A)[:, None] * wI, np.ones(n))
        hC = (0.5 / Rc)[:, None] * wD
        J_flux_v = ch["flux_v"].values(hC, r * r)
        J_flux_R = ch["flux_R"].values(hC, (2.0 * r * v)[:, None] * In)
        # (M): the kinetic energy ubar^2 / 2 at the nodes, the pressure, the friction.
        J_kin = ch["kinetic"].values(self._ops["n2m_d"].W,
                                     ub[:, None] * w["Imn_all"])
        df_dv, df_dR = (self.friction.loss_derivatives(v, r) if self.friction.k_force
                        else (np.zeros(n), np.zeros(n)))
        J_fric = ch["friction"].values(df_dR[:, None] * In, np.ones(n + 1))
        values = [J_y, J_yp, J_node, J_self, J_self_t, -np.ones(n - 1), J_shear, J_flux_v,
                  J_flux_R, J_kin, self._p_weights, J_fric, df_dv, np.ones(n)]
        if self._sigma:
            values.append(dissipation_jacobian(v, self._diss_scale, self._skip))
        for k, copies in self._copies.items():
            val = np.broadcast_to(values[k], (self._n_entries[k],))
            values[k] = np.concatenate([val[at] * f for at, f in copies])
        return [(kind, None, r_, c_, None, val) for (kind, r_, c_), val in
                zip(self._places, values, strict=True)]

