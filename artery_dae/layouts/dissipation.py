"""A flow-scaled fourth-difference dissipation: s_j (D4^T diag(|f_(r+2)|) D4 f)_j.

D4 is the undivided fourth difference in the point index, one row r over every five
consecutive points (f_r - 4 f_(r+1) + 6 f_(r+2) - 4 f_(r+3) + f_(r+4)), weighted by
the modulus of f at the row's centre r + 2; s_j is a scale per point (sigma / h_j for
the velocity at the midpoints of :mod:`.staggered4`, h_j the cell's width), and the
rows j of the first and last ``skip`` points are left out (on staggered4's graded grid
the dissipation there makes end-cell modes grow at c = 1000: docs/layouts.md, "Where
the steady flow's growth comes from").  Added to the residual of f' + ... = 0 it damps
grid-scale oscillations: D4^T diag(w) D4 is symmetric and positive semidefinite.  Its
truncation error is O(h^8) / h in the interior and O(h^4) / h where D4^T has fewer than
five rows (the points next to the skipped ones); it is of second order in f and
vanishes with f, so a state at rest and its linear spectrum are unchanged.
"""

from __future__ import annotations

import numpy as np
import scipy

#: The undivided fourth difference.
FOURTH = np.array([1.0, -4.0, 6.0, -4.0, 1.0])


def _fourth(f: np.ndarray) -> np.ndarray:
    m = f.shape[0]
    return sum(FOURTH[k] * f[k:m - 4 + k] for k in range(5))


def dissipation(f: np.ndarray, scale: np.ndarray, skip: int = 0) -> np.ndarray:
    """s_j (D4^T diag(|f_(r+2)|) D4 f)_j along the first axis of f (shape (m, ...), m >= 5),
    zero at the first and last ``skip`` points; ``scale`` s of shape (m,). (A model builds
    the operators once, :func:`dissipation_operator`, and applies them,
    :func:`apply_operator`.)"""
    return apply_operator(dissipation_operator(f.shape[0], scale, skip), f)


def dissipation_operator(m: int, scale: np.ndarray, skip: int = 0):
    """(D4, diag(s) D4^T with the skipped rows zero) as scipy CSR matrices, so that
    :func:`dissipation` is ``T @ (|f_c| * (D4 @ f))`` with f_c = f[2:-2]: two sparse
    products in place of the slices (the residual's per-step cost)."""
    D4 = scipy.sparse.diags([np.full(m - 4, w) for w in FOURTH], range(5), shape=(m - 4, m),
                  format="csr")
    s = np.where((np.arange(m) >= skip) & (np.arange(m) < m - skip), scale, 0.0)
    return D4, (scipy.sparse.diags(s) @ D4.T).tocsr()


def apply_operator(ops, f: np.ndarray) -> np.ndarray:
    """:func:`dissipation` with the matrices of :func:`dissipation_operator`."""
    D4, T = ops
    c = f[2:-2]
    # |f| as f sign(Re f): analytic in f, so the complex step of the parameter
    # derivatives goes through it.
    return T @ (c * np.sign(c.real) * (D4 @ f))


def _entries(m: int, skip: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    r = np.arange(m - 4)[:, None, None]
    a = np.arange(5)[None, :, None]
    b = np.arange(5)[None, None, :]
    rows = np.broadcast_to(r + a, (m - 4, 5, 5)).ravel()
    cols = np.broadcast_to(r + b, (m - 4, 5, 5)).ravel()
    return rows, cols, (rows >= skip) & (rows < m - skip)


def dissipation_pattern(m: int, skip: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """(rows j, columns l) of the entries of :func:`dissipation_jacobian` on m points (with
    repeats, which are summed): r + a, r + b for rows r of D4 and a, b in 0..4, the rows
    of the skipped points left out."""
    rows, cols, kept = _entries(m, skip)
    return rows[kept], cols[kept]


def dissipation_jacobian(f: np.ndarray, scale: np.ndarray, skip: int = 0) -> np.ndarray:
    """The values of d(dissipation)/df at :func:`dissipation_pattern` (f of shape (m,)):
    s_(r+a) c_a (|f_(r+2)| c_b + [b = 2] sign(f_(r+2)) (D4 f)_r), the second term the
    weight's derivative."""
    m = f.size
    c = f[2:-2]
    inner = np.abs(c)[:, None] * FOURTH[None, :]
    inner[:, 2] += np.sign(c) * _fourth(f)
    s = np.stack([scale[a:m - 4 + a] for a in range(5)], axis=1) * FOURTH[None, :]
    return (s[:, :, None] * inner[:, None, :]).ravel()[_entries(m, skip)[2]]
