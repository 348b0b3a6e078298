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
one more point is added to a derivative's stencil, so that every closure is of
truncation order 4 as well (:func:`closure_orders`): a one-sided mean of 4
points, a one-sided first derivative of 5 points and a second derivative of 6
points (nodes 0..5).  With no stencil of order below 4 anywhere, the global
error is O(dx^4) wherever the scheme is stable; the convergence study measures
it (``validation/staggered4.py``).

The Jacobian is exact to round-off: the complex step of the residual, all
columns of one colour (columns a band width apart) in one batched evaluation
of the residual on complex work buffers; its pattern is the band the stencils
reach, found once by a probe with a wider colouring.

Only prescribed end pressures (the relaxation and the forcing of the paper) are
taken for now; a condition that gives the flux or owns unknowns (prescribed
flow, resistance, Windkessel) is refused with a ValueError.
"""

from __future__ import annotations

import copy
from math import factorial

import numpy as np

from ..model import SemiDiscreteDAE
from ..model_parameters import COMPLEX_STEP
from .staggered import StaggeredLayout

#: The smallest number of cells the closures fit in (a node's stencils reach six nodes).
N_MIN = 8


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
        for r, (c, w) in enumerate(zip(rows, W, strict=True)):
            self.cols[r, :c.size] = c
            self.W[r, :c.size] = w / dx**order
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
            raise RuntimeError("the interior rows do not share one stencil")
        self._edge = np.flatnonzero(~((np.arange(len(rows)) >= self._lo)
                                      & (np.arange(len(rows)) < self._hi)))

    def __call__(self, f: np.ndarray) -> np.ndarray:
        lo, hi, c0 = self._lo, self._hi, self._shift
        out = np.empty((self.W.shape[0], *f.shape[1:]), dtype=np.result_type(f, float))
        acc = self._w[0] * f[lo + c0:hi + c0]
        for k in range(1, self._w.size):
            acc += self._w[k] * f[lo + c0 + k:hi + c0 + k]
        out[lo:hi] = acc
        e = self._edge
        W = self.W[e].reshape(self.W[e].shape + (1,) * (f.ndim - 1))
        out[e] = (W * f[self.cols[e]]).sum(axis=1)
        return out


def operators(n: int, dx: float) -> dict[str, Operator]:
    """The layout's stencils on n cells: node positions 0..n, midpoints 1/2..n - 1/2.

    Keys: "n2m_d", "n2m_i" (nodes -> the n midpoints), "m2n_d" (midpoints -> the inner
    nodes), "m2n_i" (midpoints -> all n + 1 nodes), "d1", "d2" (nodes -> inner nodes).
    """
    nodes = np.arange(n + 1, dtype=float)
    mids = np.arange(n, dtype=float) + 0.5
    inner = nodes[1:-1]
    return {
        "n2m_d": Operator(mids, nodes, 1, 4, 5, dx),
        "n2m_i": Operator(mids, nodes, 0, 4, 4, dx),
        "m2n_d": Operator(inner, mids, 1, 4, 5, dx),
        "m2n_i": Operator(nodes, mids, 0, 4, 4, dx),
        "d1": Operator(inner, nodes, 1, 5, 5, dx),
        "d2": Operator(inner, nodes, 2, 5, 6, dx),
    }


def closure_orders(n: int = 16) -> dict[str, tuple[int, int]]:
    """(lowest truncation order of a closure row, interior order) of each operator."""
    ops = operators(n, 1.0)
    out = {}
    for name, op in ops.items():
        o = op.orders
        out[name] = (int(min(o[0], o[-1])), int(o[o.size // 2]))
    return out


class Staggered4Layout(StaggeredLayout):
    """The unknowns of the staggered layout; the nodal velocity a fourth-order mean."""

    name = "staggered4"

    def nodal_velocity(self, u: np.ndarray) -> np.ndarray:
        """Fourth-order means of the midpoint velocities (4-point closures at the ends)."""
        u = np.asarray(u, dtype=float)
        op = operators(self.n, 1.0)["m2n_i"]
        return np.moveaxis(op(np.moveaxis(u, -1, 0)), 0, -1)

    def end_velocity_weights(self, side: int) -> tuple[np.ndarray, np.ndarray]:
        op = operators(self.n, 1.0)["m2n_i"]
        r = 0 if side == 0 else self.n
        return op.cols[r].copy(), op.W[r].copy()


class Staggered4DAE(SemiDiscreteDAE):
    """F(t, y, y') = 0 in the fourth-order staggered layout (prescribed end pressures)."""

    layout_class = Staggered4Layout
    takes_flux = False
    takes_geometry = False

    def __init__(self, physics, grid, ends) -> None:
        for side, cond in enumerate((ends.left, ends.right)):
            if cond.gives != "pressure" or cond.size or cond.owns_pressure:
                raise ValueError(
                    f"layout = 'staggered4' does not take the {('inflow', 'outflow')[side]} "
                    f"condition {cond.kind!r} yet; admissible: prescribed end pressures "
                    "(or layout = 'staggered')")
        if grid.n < N_MIN:
            raise ValueError(f"n = {grid.n} is too small for layout = 'staggered4'; "
                             f"admissible: even n >= {N_MIN}")
        self._twin = None
        self._band = None
        self._seeds: dict[int, np.ndarray] = {}
        super().__init__(physics, grid, ends)

    def _setup(self) -> None:
        n = self.n
        self._ops = operators(n, self.dx)
        self._point_sets = {"mid": np.arange(n), "inner": np.arange(1, n),
                            "ends": np.array([0, n])}
        col = (slice(None),) + (None,) * (self._R.ndim - 1)
        self._inv_R_u_mid = self.inv_R_u_mid[col]
        self._inv_R_u_inner = self.inv_R_u_nodes[1:-1][col]

    # --------------------------------------------------------------- residual
    def _core_residual(self, t: float, y: np.ndarray, yp: np.ndarray,
                       out: np.ndarray | None = None) -> np.ndarray:
        """F(t, y, y') on the grid, vectorised (y, yp of shape (size,) or (size, batch))."""
        if out is None:
            out = np.empty(y.shape, dtype=np.result_type(y, yp, float))
        ops = self._ops
        wall = self.wall
        R, S, p, Rt, St = self._R, self._S, self._p, self._Rt, self._St
        R[1:-1] = y[1::4]
        S[1:-1] = y[2::4]
        p[1:-1] = y[3::4]
        p[0], p[-1] = self._p_ends
        Rt[1:-1] = yp[1::4]
        St[1:-1] = yp[2::4]
        v = y[0::4]
        Rc = R[1:-1]

        # The midpoints: R_x, S_x, R and the tensions (2.3). Fields that go through the
        # same stencil are stacked on axis 1: one call per stencil (the per-step cost).
        viscous = wall.viscous
        d = ops["n2m_d"](np.stack((R, S, Rt, St) if viscous else (R, S), axis=1))
        m = ops["n2m_i"](np.stack((R, Rt), axis=1) if viscous else R[:, None])
        a, b, Rbar = d[:, 0], d[:, 1], m[:, 0]
        s = np.sqrt(1.0 + a * a)
        l1 = s / b
        T1, T2e = wall.tensions(l1, Rbar * self._inv_R_u_mid)
        if viscous:
            at, bt = d[:, 2], d[:, 3]
            l1t = a * at / (b * s) - s * bt / (b * b)
            T1 = T1 + wall.viscous_T1(l1t, m[:, 1] * self._inv_R_u_mid)
            nodal = ops["m2n_i"](np.stack((T1, v, T2e, l1t), axis=1))
            # The viscous part of T2 at the node, as in the staggered layout.
            T2 = nodal[1:-1, 2] + wall.viscous_T2(nodal[1:-1, 3],
                                                  Rt[1:-1] * self._inv_R_u_inner)
        else:
            nodal = ops["m2n_i"](np.stack((T1, v, T2e), axis=1))
            T2 = nodal[1:-1, 2]
        T1n, ub = nodal[1:-1, 0], nodal[:, 1]
        grad = ops["m2n_d"](np.stack((T1, Rbar * Rbar * v), axis=1))
        T1x = grad[:, 0]
        A = ops["d1"](R)
        Rxx = ops["d2"](R)
        q = 1.0 + A * A
        sq = np.sqrt(q)

        X = A * (T1n - T2) + Rc * T1x
        M = yp[0::4] + ops["n2m_d"](0.5 * ub * ub + p)
        if self.inv_Re:
            X = X + self.friction.k_shear * ub[1:-1] * A
            M = M + self.friction.loss(v, Rbar)
        out[0::4] = M
        out[1::4] = yp[1::4] + grad[:, 1] * 0.5 / Rc
        out[2::4] = X
        out[3::4] = (T2 / Rc - Rxx * T1n / q) / sq - p[1:-1]
        return out

    # --------------------------------------------------------------- Jacobian
    def _complex_twin(self, batch: int):
        """A copy of the model with complex work buffers of ``batch`` columns."""
        twin = self._twin
        if twin is None or twin._R.shape[1] != batch:
            twin = copy.copy(self)
            twin._twin = None
            twin._allocate(complex, batch=batch)
            self._twin = twin
        # The parameters that set_parameters changes live in the wall and the ends.
        twin.wall, twin._ends, twin._p_ends = self.wall, self._ends, self._p_ends
        return twin

    def _coloured(self, t: float, y: np.ndarray, yp: np.ndarray,
                  colours: int) -> tuple[np.ndarray, np.ndarray]:
        """Columns of dF/dy and dF/dy' summed over each colour (columns k, k + colours, ...),
        shape (size, colours), by the complex step."""
        N = y.size
        twin = self._complex_twin(colours)
        seed = self._seeds.get(colours)
        if seed is None:
            seed = np.zeros((N, colours))
            seed[np.arange(N), np.arange(N) % colours] = COMPLEX_STEP
            self._seeds[colours] = seed
        Yc = y[:, None] + 1j * seed
        YPc = np.repeat(yp[:, None].astype(complex), colours, axis=1)
        out = np.empty((N, colours), dtype=complex)
        Jy = twin._core_residual(t, Yc, YPc, out).imag / COMPLEX_STEP
        Yc = np.repeat(y[:, None].astype(complex), colours, axis=1)
        YPc = yp[:, None] + 1j * seed
        Jyp = twin._core_residual(t, Yc, YPc, out).imag / COMPLEX_STEP
        return Jy, Jyp

    def _find_band(self) -> tuple[int, int]:
        """(lower, upper) band width of the Jacobian: a probe at a generic state with
        colours far enough apart that no two columns of a colour share a row."""
        N = self.size
        colours = min(N, 2 * 4 * 8 + 9)
        rng = np.random.default_rng(0)
        y = self.flat_state()
        # Small against dx, so that lambda1 stays near 1; nonzero, so that no derivative
        # vanishes by a zero velocity.
        y = y + (1e-3 * self.dx) * rng.standard_normal(N)
        yp = 0.1 * rng.standard_normal(N)
        Jy, Jyp = self._coloured(0.0, y, yp, colours)
        lower = upper = 0
        c = np.arange(N)
        for J in (Jy, Jyp):
            for r in range(N):
                cols = c[(np.abs(c - r) < colours // 2 + 1)]
                hit = cols[J[r, cols % colours] != 0.0]
                # A colour's columns in reach of row r: only the nearest can be hit.
                if hit.size:
                    lower = max(lower, r - hit.min())
                    upper = max(upper, hit.max() - r)
        if max(lower, upper) >= colours // 2:
            raise RuntimeError("the staggered4 stencils reach beyond the probe's colouring")
        return int(lower), int(upper)

    def _jacobian_terms(self, t: float, y: np.ndarray, yp: np.ndarray) -> list:
        if self._band is None:
            self._p_ends = self._ends(0.0)
            lower, upper = self._find_band()
            N = self.size
            rows = [np.arange(max(0, -d), min(N, N - d)) for d in range(-lower, upper + 1)]
            cols = [r + d for r, d in zip(rows, range(-lower, upper + 1), strict=True)]
            self._band = (lower, upper, np.concatenate(rows), np.concatenate(cols))
            self._p_ends = self._ends(t)
        lower, upper, rows, cols = self._band
        colours = lower + upper + 1
        Jy, Jyp = self._coloured(t, np.asarray(y, dtype=float), np.asarray(yp, dtype=float),
                                 colours)
        k = cols % colours
        return [("y", None, rows, cols, None, Jy[rows, k]),
                ("yp", None, rows, cols, None, Jyp[rows, k])]
