"""The grid and the bookkeeping of the unknown vector, shared by both layouts.

Nodes x_i = i dx, i = 0..n, carry R, S, p (given at the two end nodes); the
n midpoints xi_(j+1/2) = (x_j + x_(j+1)) / 2 carry strains, strain rates and
tensions (section 4 of the paper).  Where the velocity u lives is what tells
the two layouts apart:

- ``"paper"`` (:mod:`artery_dae.layouts.paper`): u at the n+1 nodes, as in
  the paper;
- ``"staggered"`` (:mod:`artery_dae.layouts.staggered`): u at the n
  midpoints.

Each layout orders the unknowns node by node, so that the Jacobian is banded
with a bandwidth independent of n, and gives each equation the row of one
unknown: the momentum equation (M) the row of its u, continuity (C) that of
R, the axial equilibrium (X) that of S and the radial equilibrium (P) that
of p.
"""

from __future__ import annotations

import numpy as np

FIELDS = ("u", "R", "S", "p")


class Layout:
    """Index bookkeeping of the unknown vector on a grid of n cells.

    Subclasses define :attr:`name`, :attr:`size`, :meth:`index` (where each
    unknown sits) and :meth:`nodal_velocity` (u at the nodes from the
    unknowns).

    Parameters
    ----------
    n : int
        Number of cells (n >= 4).
    L : float
        Tube length.
    """

    name = ""
    #: True when u is stored at the midpoints rather than at the nodes.
    velocity_at_midpoints = False

    def __init__(self, n: int, L: float) -> None:
        self.n = int(n)
        self.L = float(L)
        self.dx = self.L / self.n
        self.size = self._size()
        self.x = np.linspace(0.0, self.L, self.n + 1)
        self.x_midpoints = 0.5 * (self.x[1:] + self.x[:-1])
        self._indices = {f: self._all_indices(f) for f in FIELDS}

    def _size(self) -> int:
        raise NotImplementedError

    def index(self, field: str, points) -> np.ndarray:
        """Global indices of ``field`` at ``points``; -1 where there is no unknown.

        ``points`` are node numbers (0..n) for R, S, p; for u they are node
        numbers in the paper's layout and midpoint numbers (0..n-1, midpoint
        j lies between nodes j and j+1) in the staggered one.
        """
        raise NotImplementedError

    @property
    def velocity_points(self) -> np.ndarray:
        """Positions of the velocity unknowns."""
        return self.x_midpoints if self.velocity_at_midpoints else self.x

    def _all_indices(self, field: str) -> np.ndarray:
        points = np.arange(self.velocity_points.size if field == "u" else self.n + 1)
        idx = self.index(field, points)
        return idx[idx >= 0]

    def indices(self, field: str) -> np.ndarray:
        """Positions in y of all unknowns of ``field``, in order along the tube."""
        return self._indices[field]

    def differential_mask(self, gamma: float) -> np.ndarray:
        """True for differential components: u, R, and S when gamma > 0 (p is algebraic)."""
        mask = np.ones(self.size, dtype=bool)
        mask[self.indices("p")] = False
        if gamma == 0.0:
            mask[self.indices("S")] = False
        return mask

    def algebraic_indices(self, gamma: float) -> np.ndarray:
        """Indices of the algebraic components (p; and S when gamma = 0)."""
        return np.flatnonzero(~self.differential_mask(gamma))

    def pack(self, u: np.ndarray, R: np.ndarray, S: np.ndarray, p: np.ndarray) -> np.ndarray:
        """State vector from the velocity unknowns and node fields of length n+1.

        ``u`` has one value per velocity point (:attr:`velocity_points`); the
        boundary values of R, S and p are dropped.
        """
        y = np.empty(self.size)
        y[self.indices("u")] = u
        for name, f in (("R", R), ("S", S), ("p", p)):
            y[self.indices(name)] = np.asarray(f)[1:-1]
        return y

    def nodal_velocity(self, u: np.ndarray) -> np.ndarray:
        """u at the n+1 nodes from the velocity unknowns (shape (..., points))."""
        raise NotImplementedError

    def unpack(self, Y: np.ndarray, R_end: float, S_end: tuple[float, float], p_end) -> dict:
        """Node fields of shape (..., n+1) from state vectors of shape (..., size).

        Parameters
        ----------
        Y : array, shape (..., size)
        R_end : float
            R at both ends.
        S_end : (float, float)
            S at x = 0 and x = L.
        p_end : (array, array)
            p at x = 0 and x = L, broadcastable to ``Y.shape[:-1]``.

        Returns
        -------
        dict with "u", "R", "S", "p" at the nodes and, in a layout with the
        velocity at the midpoints, "u_midpoints" (the unknowns themselves).
        """
        Y = np.asarray(Y)
        lead = Y.shape[:-1]
        out = {name: np.empty((*lead, self.n + 1)) for name in ("R", "S", "p")}
        out["R"][..., [0, -1]] = R_end
        out["S"][..., 0] = S_end[0]
        out["S"][..., -1] = S_end[1]
        out["p"][..., 0] = p_end[0]
        out["p"][..., -1] = p_end[1]
        for name in ("R", "S", "p"):
            out[name][..., 1:-1] = Y[..., self.indices(name)]
        u = Y[..., self.indices("u")]
        out["u"] = self.nodal_velocity(u)
        if self.velocity_at_midpoints:
            out["u_midpoints"] = u
        return out


def make_layout(name: str, n: int, L: float) -> Layout:
    """The layout called ``name`` ("staggered" or "paper") on n cells of a tube of length L."""
    from .layouts import LAYOUT_CLASSES

    return LAYOUT_CLASSES[name][0](n, L)
