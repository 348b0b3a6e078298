"""The semi-discrete model F(t, y, y') = 0: what both grid layouts share.

Equations (paper, sections 2-3; notation of ``docs/model.md``, section "Equations"):

    (M)  u_t + u u_x + p_x - f = 0,          f = -8 u / (Re R^2)            (3.1), (3.2)
    (C)  R_t + (R/2) u_x + u R_x = 0                                         (3.4)
    (X)  R_x (T1 - T2) + R (T1)_x - tau R R_x = 0,  tau = -4 u / (Re R)     (3.5.1), (3.3)
    (P)  -R_xx T1 / (1 + R_x^2)^(3/2) + T2 / (R (1 + R_x^2)^(1/2)) - p = 0  (3.5.2)

with T1, T2 the viscoelastic tensions (2.3).  How these are discretised is
the layout's business (:mod:`artery_dae.layouts`); this module holds what the
solvers see of any layout: the residual, the Jacobians dF/dy and dF/dy'
assembled on one fixed sparsity pattern (the union of both), so that the
iteration matrix dF/dy + cj dF/dy' of IDA and of the trapezoidal rule is one
vector of values in canonical CSC order, which maps without search onto
LAPACK band storage, SUNDIALS' band or sparse matrices, or a dense array.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp

from .ends import EndPressures
from .grid import Layout
from .params import GridParameters, PhysicalParameters

#: Which unknown's row holds which equation.
ROW_OF = {"M": "u", "C": "R", "X": "S", "P": "p"}


class SemiDiscreteDAE:
    """The discretised problem F(t, y, y') = 0 on one grid layout.

    Parameters
    ----------
    physics : PhysicalParameters
    grid : GridParameters
    pressures : EndPressures
        p(0, t) and p(L, t).

    Notes
    -----
    Subclasses (one per layout) define ``layout_class``, :meth:`residual`,
    :meth:`_jacobian_terms` and ``_point_sets`` (the point numbers at which
    each family of equations is written).  The residual reuses work buffers
    owned by the instance: one instance must not be evaluated from two
    threads at once.
    """

    layout_class: type[Layout] = Layout

    def __init__(
        self, physics: PhysicalParameters, grid: GridParameters, pressures: EndPressures
    ) -> None:
        self.physics = physics
        #: The wall law: elastic tensions (2.2) and the viscous part of (2.3).
        self.wall = physics.wall_law
        self.grid = grid
        self.pressures = pressures
        self.layout = self.layout_class(grid.n, physics.L)
        self.n = grid.n
        self.dx = self.layout.dx
        self.size = self.layout.size
        # 1/Re, 0 for the inviscid fluid: the friction terms vanish identically.
        self.inv_Re = 0.0 if physics.Re is None else 1.0 / physics.Re
        self.differential = self.layout.differential_mask(physics.gamma)
        self.algebraic_idx = np.flatnonzero(~self.differential)
        n = self.n
        self._R = np.empty(n + 1)
        self._S = np.empty(n + 1)
        self._p = np.empty(n + 1)
        self._Rt = np.zeros(n + 1)
        self._St = np.zeros(n + 1)
        self._R[[0, -1]] = 1.0
        self._S[0] = 0.0
        self._S[-1] = physics.L_u
        self._setup()
        self._build_pattern()

    def _setup(self) -> None:
        """Layout-specific buffers (called before the pattern is built)."""

    # ------------------------------------------------------------------ state
    def fields(self, t: float, y: np.ndarray) -> dict[str, np.ndarray]:
        """Node fields u, R, S, p (length n+1, boundary values included) of one state."""
        p0, pL = self.pressures(t)
        return self.layout.unpack(y, 1.0, (0.0, self.physics.L_u), (p0, pL))

    def flat_state(self) -> np.ndarray:
        """Undeformed tube at rest: R = 1, S = x (L_u / L), u = p = 0."""
        lay = self.layout
        return lay.pack(np.zeros(lay.velocity_points.size), np.ones(self.n + 1),
                        lay.x * (self.physics.L_u / self.physics.L), np.zeros(self.n + 1))

    def residual(
        self, t: float, y: np.ndarray, yp: np.ndarray, out: np.ndarray | None = None
    ) -> np.ndarray:
        """F(t, y, y'), vectorised over the grid (``out`` is filled in place if given)."""
        raise NotImplementedError

    def _jacobian_terms(self, t: float, y: np.ndarray, yp: np.ndarray) -> list:
        """Partial derivatives as (kind, equation, points, unknown, offset, values).

        ``kind`` is "y" (dF/dy) or "yp" (dF/dy'); ``points`` names a key of
        ``_point_sets``; the unknown sits at point ``point + offset`` in the
        numbering of :meth:`Layout.index`.  Terms that land on the same matrix
        entry are summed when the values are assembled.
        """
        raise NotImplementedError

    # --------------------------------------------------------------- Jacobian
    def _build_pattern(self) -> None:
        lay = self.layout
        terms = self._jacobian_terms(0.0, self.flat_state(), np.zeros(self.size))
        rows, cols, kinds, lengths = [], [], [], []
        for kind, eq, where, var, off, _ in terms:
            i = self._point_sets[where]
            rows.append(lay.index(ROW_OF[eq], i))
            cols.append(lay.index(var, i + off))
            kinds.append(np.full(i.size, kind == "y"))
            lengths.append(i.size)
        rows = np.concatenate(rows)
        cols = np.concatenate(cols)
        is_y = np.concatenate(kinds)
        valid = cols >= 0
        N = self.size
        keys = np.unique(cols[valid] * N + rows[valid])
        self.nnz = keys.size
        self.cols = keys // N
        self.rows = keys % N
        pos = np.full(rows.size, self.nnz)
        pos[valid] = np.searchsorted(keys, cols[valid] * N + rows[valid])
        self._lengths = lengths
        self._offsets = np.concatenate([[0], np.cumsum(lengths)])
        self._raw = np.empty(rows.size)
        self._pos_y = np.where(is_y, pos, self.nnz)
        self._pos_yp = np.where(is_y, self.nnz, pos)
        self.lband = int(np.max(self.rows - self.cols))
        self.uband = int(np.max(self.cols - self.rows))
        self.indptr = np.searchsorted(self.cols, np.arange(N + 1)).astype(np.int64)

    def jacobian_values(
        self, t: float, y: np.ndarray, yp: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        """dF/dy and dF/dy' as value vectors on the pattern (``rows``, ``cols``)."""
        terms = self._jacobian_terms(t, y, yp)
        if len(terms) != len(self._lengths):
            raise RuntimeError("the Jacobian terms changed since the pattern was built")
        raw = self._raw
        off = self._offsets
        # Slice assignment broadcasts scalar terms without building arrays for them.
        for k, term in enumerate(terms):
            raw[off[k]:off[k + 1]] = term[5]
        m = self.nnz + 1
        J_y = np.bincount(self._pos_y, raw, minlength=m)[: self.nnz]
        J_yp = np.bincount(self._pos_yp, raw, minlength=m)[: self.nnz]
        return J_y, J_yp

    def iteration_matrix(self, t: float, y: np.ndarray, yp: np.ndarray, cj: float) -> np.ndarray:
        """Values of dF/dy + cj dF/dy' on the pattern."""
        J_y, J_yp = self.jacobian_values(t, y, yp)
        return J_y + cj * J_yp

    # ---------------------------------------------------------- conversions
    def to_banded(self, values: np.ndarray) -> np.ndarray:
        """LAPACK band storage ab[uband + i - j, j] = A[i, j] (scipy.linalg.solve_banded)."""
        ab = np.zeros((self.lband + self.uband + 1, self.size))
        ab[self.uband + self.rows - self.cols, self.cols] = values
        return ab

    def to_csc(self, values: np.ndarray) -> sp.csc_matrix:
        """The matrix as scipy CSC on the fixed pattern (canonical, explicit zeros kept)."""
        return sp.csc_matrix((values, self.rows.copy(), self.indptr.copy()),
                             shape=(self.size, self.size))

    def to_dense(self, values: np.ndarray) -> np.ndarray:
        """The matrix as a dense array."""
        A = np.zeros((self.size, self.size))
        A[self.rows, self.cols] = values
        return A

    def sparsity(self) -> sp.csc_matrix:
        """The structural pattern, ones at every entry (for SUNDIALS' sparse solver)."""
        return self.to_csc(np.ones(self.nnz))


def make_model(
    physics: PhysicalParameters, grid: GridParameters, pressures: EndPressures
) -> SemiDiscreteDAE:
    """The semi-discrete model in the layout that ``grid.layout`` names."""
    from .layouts import LAYOUT_CLASSES

    return LAYOUT_CLASSES[grid.layout][1](physics, grid, pressures)
