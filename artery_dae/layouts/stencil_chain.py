"""Jacobian entries of equations built from stencils and pointwise functions, by the chain rule.

A layout whose residual is a chain of fixed linear stencils and pointwise nonlinear
functions (``staggered4``: node values -> midpoint derivatives and means -> tensions
at the midpoints -> node derivatives and means of those -> the equations at the nodes)
has a Jacobian that is a sum of products

    J[r, s] = sum_k O[r, k] g[m(r, k), l(s)],    m(r, k) = the k-th point of row r,

with O the outer stencil's weights times the equation's sensitivities at row r (a
table rows x K_O) and g the inner stencil's weights times the pointwise derivatives
at the intermediate point m (a table points x K_I).  The index triples (row,
intermediate point, source) are fixed by the stencils: :class:`Chain` finds them once,
and each Jacobian evaluation is a few gathers and products on arrays of length
rows x K_O x K_I, with no loop over the grid.
"""

from __future__ import annotations

import numpy as np


def aligned(first, *others) -> tuple[np.ndarray, list[np.ndarray]]:
    """The weight tables of stencil operators on the same rows, on the columns of ``first``.

    Parameters
    ----------
    first, others : Operator-like (attributes ``cols``, ``W`` and, optionally, ``used``,
        the entries that are points of the row's stencil; shape (rows, K))
        Each row's points of ``others`` must be among those of ``first``.

    Returns
    -------
    cols : array, shape (rows, K_first)
    weights : list of arrays, shape (rows, K_first)
        The weights of ``first`` and of each of ``others`` at ``cols`` (0 where an
        operator does not use the point).

    Raises
    ------
    ValueError
        A row of another operator uses a point that ``first``'s row does not.
    """
    cols = first.cols
    # Only the points of each row's stencil: a row shorter than the widest is padded.
    real = getattr(first, "used", np.ones(cols.shape, dtype=bool))
    out = [np.where(real, first.W, 0.0)]
    for op in others:
        W = np.zeros(cols.shape)
        for k in range(op.cols.shape[1]):
            used = getattr(op, "used", op.W != 0.0)[:, k]
            hit = (cols == op.cols[:, k:k + 1]) & real
            if np.any(used & ~hit.any(axis=1)):
                raise ValueError("the stencils' points are not nested; admissible: operators "
                                 "whose rows use points of the first operator's rows")
            W += np.where(hit & used[:, None], op.W[:, k:k + 1], 0.0)
        out.append(W)
    return cols, out


def structure(*weights: np.ndarray) -> np.ndarray:
    """The entries of aligned weight tables that any of them uses (the chain's pattern)."""
    mask = np.zeros(weights[0].shape, dtype=bool)
    for W in weights:
        mask |= W != 0.0
    return mask


class Chain:
    """The index triples of J[r, s] = sum_k O[r, k] g[m(r, k), l] for fixed stencils.

    Parameters
    ----------
    outer_cols : array of int, shape (rows, K_O)
        The intermediate points m(r, k) of each row.
    outer_mask : array of bool, shape (rows, K_O)
        The entries of the outer table that can be nonzero.
    inner_cols : array of int, shape (points, K_I), or None
        The source points of each intermediate point; None: the intermediate points
        are the sources themselves (J[r, m] = sum O[r, k] g[m]).
    inner_mask : array of bool, shape (points, K_I), or None
    row_slots, source_slots : arrays of int
        The places in y of the rows (by row number) and of the sources (by source
        point; -1 where the source is not an unknown, a clamped end: dropped).

    Attributes
    ----------
    rows, cols : arrays of int
        Row and column in y of each triple (repeated entries are summed by the
        model's assembly).
    """

    def __init__(self, outer_cols, outer_mask, inner_cols, inner_mask, row_slots,
                 source_slots) -> None:
        R, KO = outer_cols.shape
        self._inner = inner_cols is not None
        r = np.repeat(np.arange(R), KO)
        k = np.tile(np.arange(KO), R)
        keep = outer_mask[r, k]
        r, k = r[keep], k[keep]
        m = outer_cols[r, k]
        if inner_cols is None:
            self._io, self._ii, src = r * KO + k, m, m
        else:
            KI = inner_cols.shape[1]
            r2 = np.repeat(r, KI)
            io = np.repeat(r * KO + k, KI)
            m2 = np.repeat(m, KI)
            l2 = np.tile(np.arange(KI), r.size)
            keep = inner_mask[m2, l2]
            r, io, m2, l2 = r2[keep], io[keep], m2[keep], l2[keep]
            self._io, self._ii, src = io, m2 * KI + l2, inner_cols[m2, l2]
        cols = np.asarray(source_slots)[src]
        keep = cols >= 0
        self._io, self._ii = self._io[keep], self._ii[keep]
        self.rows = np.asarray(row_slots)[r[keep]]
        self.cols = cols[keep]

    def values(self, outer: np.ndarray, inner: np.ndarray) -> np.ndarray:
        """outer[..., r, k] * inner[..., m, l] at each triple.

        ``outer`` has shape (*a, rows, K_O), ``inner`` (*b, points, K_I), or (*b, points)
        for a chain without an inner stencil; the leading shapes broadcast, and the
        result has shape (*broadcast(a, b), triples).
        """
        # np.take: several times faster than fancy indexing on the last of several axes.
        o = np.take(outer.reshape(*outer.shape[:-2], -1), self._io, axis=-1)
        if self._inner:
            inner = inner.reshape(*inner.shape[:-2], -1)
        return o * np.take(inner, self._ii, axis=-1)
