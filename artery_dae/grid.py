"""The staggered grid and the node-interleaved layout of the unknowns.

Nodes x_i = i dx, i = 0..n, carry u, R, S, p; the n midpoints
xi_(i+1/2) = (x_i + x_(i+1)) / 2 carry strains, strain rates and tensions
(section 4 of the paper).  R, S and p are given at the two end nodes, u is
not, so the unknown vector is

    y = [u_0 | u_1 R_1 S_1 p_1 | ... | u_(n-1) R_(n-1) S_(n-1) p_(n-1) | u_n]

of length 4n - 2.  Ordering node by node keeps the Jacobian banded with a
bandwidth independent of n.  Equations use the same order: the row of u_i is
the momentum equation (M) at node i, the row of R_i continuity (C), of S_i the
axial equilibrium (X) and of p_i the radial equilibrium (P).
"""

from __future__ import annotations

import numpy as np

#: Position of each field inside an inner node's block of four unknowns.
FIELDS = ("u", "R", "S", "p")
_OFFSET = {name: k for k, name in enumerate(FIELDS)}


class Layout:
    """Index bookkeeping of the unknown vector on a grid of n cells.

    Parameters
    ----------
    n : int
        Number of cells (n >= 4).
    L : float
        Tube length.
    """

    def __init__(self, n: int, L: float) -> None:
        self.n = int(n)
        self.L = float(L)
        self.dx = self.L / self.n
        self.size = 4 * self.n - 2
        self.x = np.linspace(0.0, self.L, self.n + 1)
        self.x_mid = 0.5 * (self.x[1:] + self.x[:-1])

    def index(self, field: str, nodes) -> np.ndarray:
        """Global indices of ``field`` at ``nodes``; -1 where the value is a boundary datum."""
        i = np.asarray(nodes, dtype=np.int64)
        k = _OFFSET[field]
        inner = 1 + 4 * (i - 1) + k
        if field == "u":
            out = np.where(i == 0, 0, np.where(i == self.n, self.size - 1, inner))
        else:
            out = np.where((i >= 1) & (i <= self.n - 1), inner, -1)
        return np.where((i < 0) | (i > self.n), -1, out)

    def inner_block(self, v: np.ndarray) -> np.ndarray:
        """View of the inner-node part of a state vector as an (n-1, 4) array."""
        return v[1:-1].reshape(self.n - 1, 4)

    def differential_mask(self, gamma: float) -> np.ndarray:
        """True for differential components: u, R, and S when gamma > 0 (p is algebraic)."""
        mask = np.ones(self.size, dtype=bool)
        block = self.inner_block(mask)
        block[:, 3] = False
        if gamma == 0.0:
            block[:, 2] = False
        return mask

    def algebraic_indices(self, gamma: float) -> np.ndarray:
        """Indices of the algebraic components (p; and S when gamma = 0)."""
        return np.flatnonzero(~self.differential_mask(gamma))

    def pack(self, u: np.ndarray, R: np.ndarray, S: np.ndarray, p: np.ndarray) -> np.ndarray:
        """State vector from node fields of length n+1 (their boundary values are dropped)."""
        y = np.empty(self.size)
        y[0] = u[0]
        y[-1] = u[-1]
        block = self.inner_block(y)
        block[:, 0] = u[1:-1]
        block[:, 1] = R[1:-1]
        block[:, 2] = S[1:-1]
        block[:, 3] = p[1:-1]
        return y

    def unpack(self, Y: np.ndarray, R_end: float, S_end: tuple[float, float], p_end) -> dict:
        """Node fields of shape (..., n+1) from state vectors of shape (..., 4n-2).

        Parameters
        ----------
        Y : array, shape (..., 4n-2)
        R_end : float
            R at both ends.
        S_end : (float, float)
            S at x = 0 and x = L.
        p_end : (array, array)
            p at x = 0 and x = L, broadcastable to ``Y.shape[:-1]``.
        """
        Y = np.asarray(Y)
        lead = Y.shape[:-1]
        inner = Y[..., 1:-1].reshape(*lead, self.n - 1, 4)
        out = {name: np.empty((*lead, self.n + 1)) for name in FIELDS}
        out["u"][..., 0] = Y[..., 0]
        out["u"][..., -1] = Y[..., -1]
        out["R"][..., [0, -1]] = R_end
        out["S"][..., 0] = S_end[0]
        out["S"][..., -1] = S_end[1]
        out["p"][..., 0] = p_end[0]
        out["p"][..., -1] = p_end[1]
        for k, name in enumerate(FIELDS):
            out[name][..., 1:-1] = inner[..., k]
        return out
