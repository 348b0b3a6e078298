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

    Subclasses define :attr:`name`, :meth:`_core_size`, :meth:`_core_index`
    (where each unknown of the grid sits) and :meth:`nodal_velocity` (u at the
    nodes from the unknowns). End conditions that own unknowns
    (:mod:`artery_dae.ends`) get ``end_sizes`` = (left, right) places at the
    two ends of y, before and after the grid's unknowns, so the Jacobian
    stays banded; an end condition that owns the end pressure makes p at
    node 0 (or n) an unknown at its first place.

    Parameters
    ----------
    n : int
        Number of cells (n >= 4).
    L : float
        Tube length.
    end_sizes : (int, int)
        Unknowns owned by the left and the right end condition.
    end_pressures : (bool, bool)
        Whether the left / right end condition owns the end pressure.
    """

    name = ""
    #: True when u is stored at the midpoints rather than at the nodes.
    velocity_at_midpoints = False

    def __init__(self, n: int, L: float, end_sizes: tuple[int, int] = (0, 0),
                 end_pressures: tuple[bool, bool] = (False, False)) -> None:
        self.n = int(n)
        self.L = float(L)
        self.dx = self.L / self.n
        self.n_left, self.n_right = (int(k) for k in end_sizes)
        self.core_size = self._core_size()
        #: Where the grid's unknowns sit in y.
        self.core = slice(self.n_left, self.n_left + self.core_size)
        self.size = self.core_size + self.n_left + self.n_right
        #: Positions in y of each end condition's own unknowns.
        self.end_slots = (np.arange(self.n_left),
                          self.n_left + self.core_size + np.arange(self.n_right))
        self._p_end = tuple(slots[0] if owns else None
                            for slots, owns in zip(self.end_slots, end_pressures, strict=True))
        self.x = self._node_positions()
        self.x_midpoints = 0.5 * (self.x[1:] + self.x[:-1])
        self._points = {f: self._all_points(f) for f in FIELDS}
        self._indices = {f: self.index(f, self._points[f]) for f in FIELDS}

    def _node_positions(self) -> np.ndarray:
        """The n + 1 node positions: uniform, x_i = i dx (a layout on a graded grid
        overrides it; the midpoints are the means of neighbouring nodes either way)."""
        return np.linspace(0.0, self.L, self.n + 1)

    def _core_size(self) -> int:
        raise NotImplementedError

    def _core_index(self, field: str, points) -> np.ndarray:
        """Indices among the grid's own unknowns (-1 where there is none)."""
        raise NotImplementedError

    def index(self, field: str, points) -> np.ndarray:
        """Global indices of ``field`` at ``points``; -1 where there is no unknown.

        ``points`` are node numbers (0..n) for R, S, p; for u they are node
        numbers in the paper's layout and midpoint numbers (0..n-1, midpoint
        j lies between nodes j and j+1) in the staggered one. p at node 0 or n
        is an unknown only when that end's condition owns it.
        """
        k = np.asarray(points, dtype=np.int64)
        idx = self._core_index(field, k)
        idx = np.where(idx >= 0, idx + self.n_left, -1)
        if field == "p":
            for node, place in ((0, self._p_end[0]), (self.n, self._p_end[1])):
                if place is not None:
                    idx = np.where(k == node, place, idx)
        return idx

    @property
    def velocity_points(self) -> np.ndarray:
        """Positions of the velocity unknowns."""
        return self.x_midpoints if self.velocity_at_midpoints else self.x

    def _all_points(self, field: str) -> np.ndarray:
        """The points at which ``field`` is one of the grid's own unknowns, in order."""
        if field == "u":
            return np.arange(self.velocity_points.size)
        points = np.arange(0, self.n + 1)
        return points[self._core_index(field, points) >= 0]

    def points(self, field: str) -> np.ndarray:
        """The node numbers (velocity points for u) of the grid's unknowns of ``field``:
        the inner nodes for a membrane's R, S, p; all nodes for a free end radius."""
        return self._points[field]

    def indices(self, field: str) -> np.ndarray:
        """Positions in y of the grid's unknowns of ``field``, in order along the tube (the
        end conditions' own unknowns are in :attr:`end_slots`)."""
        return self._indices[field]

    def end_velocity_weights(self, side: int) -> tuple[np.ndarray, np.ndarray]:
        """(velocity points, weights) whose weighted sum is u at end ``side`` (0: x = 0,
        1: x = L), as :meth:`nodal_velocity` gives it."""
        raise NotImplementedError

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
        y = np.zeros(self.size)  # the end conditions' own unknowns: 0 (see the model)
        y[self.indices("u")] = u
        for name, f in (("R", R), ("S", S), ("p", p)):
            y[self.indices(name)] = np.asarray(f)[self.points(name)]
        return y

    def nodal_velocity(self, u: np.ndarray) -> np.ndarray:
        """u at the n+1 nodes from the velocity unknowns (shape (..., points))."""
        raise NotImplementedError

    def unpack(self, Y: np.ndarray, R_end: tuple[float, float], S_end: tuple[float, float],
               p_end, rates: bool = False) -> dict:
        """Node fields of shape (..., n+1) from state vectors of shape (..., size).

        Parameters
        ----------
        Y : array, shape (..., size)
        R_end : (float, float) or float
            R at x = 0 and x = L where the wall is clamped (one float: both; a free end
            radius is an unknown of Y).
        S_end : (float, float)
            S at x = 0 and x = L.
        p_end : (array, array)
            p at x = 0 and x = L, broadcastable to ``Y.shape[:-1]``.
        rates : bool
            Y holds rates: a family without S gets S_t = 0, not the undeformed S.

        Returns
        -------
        dict with "u", "R", "S", "p" at the nodes and, in a layout with the
        velocity at the midpoints, "u_midpoints" (the unknowns themselves).
        """
        Y = np.asarray(Y)
        lead = Y.shape[:-1]
        out = {name: np.empty((*lead, self.n + 1)) for name in ("R", "S", "p")}
        R_end = (R_end, R_end) if np.ndim(R_end) == 0 else R_end
        out["R"][..., 0] = R_end[0]
        out["R"][..., -1] = R_end[1]
        out["S"][..., 0] = S_end[0]
        out["S"][..., -1] = S_end[1]
        out["p"][..., 0] = p_end[0]
        out["p"][..., -1] = p_end[1]
        if not self.points("S").size:
            # A wall without S (a tube law): the wall particles do not move axially.
            out["S"][...] = 0.0 if rates else \
                S_end[0] + (S_end[1] - S_end[0]) * (self.x / self.L)
        for name in ("R", "S", "p"):
            out[name][..., self.points(name)] = Y[..., self.indices(name)]
        u = Y[..., self.indices("u")]
        out["u"] = self.nodal_velocity(u)
        if self.velocity_at_midpoints:
            out["u_midpoints"] = u
        return out
