"""The paper's layout: u, R, S, p at the nodes, tensions at the midpoints.

Unknowns (section 4 of the paper), ordered node by node:

    y = [u_0 | u_1 R_1 S_1 p_1 | ... | u_(n-1) R_(n-1) S_(n-1) p_(n-1) | u_n]

of length 4n - 2.  T1, T2 (2.3) are evaluated at the midpoints from the two
neighbouring nodes; (M), (C), (X), (P) are centred at the n-1 inner nodes,
with T1 and T2 averaged onto the nodes.  The velocities at the two end nodes
are closed by (M) with second-order one-sided differences: choice (a) of
``docs/model.md``, section "The velocity at the two ends: choices (a) and
(b)", which says why.

This layout has almost undamped two-cell (odd-even) modes: centred u_x and
p_x at the same nodes do not see a two-cell wiggle of u or p, and the
averaged T2 does not see one of R (``docs/layouts.md``).
"""

from __future__ import annotations

import numpy as np

from ..grid import Layout
from ..model import SemiDiscreteDAE
from .tensions import tension_derivatives

#: Position of each field inside an inner node's block of four unknowns.
_OFFSET = {"u": 0, "R": 1, "S": 2, "p": 3}


class PaperLayout(Layout):
    """u at the n+1 nodes; y = [u_0 | u_i R_i S_i p_i (i = 1..n-1) | u_n]."""

    name = "paper"

    def _core_size(self) -> int:
        return 4 * self.n - 2

    def _core_index(self, field: str, points) -> np.ndarray:
        i = np.asarray(points, dtype=np.int64)
        inner = 1 + 4 * (i - 1) + _OFFSET[field]
        if field == "u":
            out = np.where(i == 0, 0, np.where(i == self.n, self.core_size - 1, inner))
        else:
            out = np.where((i >= 1) & (i <= self.n - 1), inner, -1)
        return np.where((i < 0) | (i > self.n), -1, out)

    def nodal_velocity(self, u: np.ndarray) -> np.ndarray:
        return np.array(u, dtype=float)


    def end_velocity_weights(self, side: int) -> tuple[np.ndarray, np.ndarray]:
        return np.array([0 if side == 0 else self.n]), np.array([1.0])

class PaperDAE(SemiDiscreteDAE):
    """F(t, y, y') = 0 in the paper's layout.

    The velocities at the end nodes are closed by (M) with second-order
    one-sided differences.
    """

    layout_class = PaperLayout

    def _setup(self) -> None:
        n = self.n
        self._u = np.empty_like(self._R)
        self._ut = np.empty_like(self._R)
        self._point_sets = {"inner": np.arange(1, n), "left": np.array([0]),
                            "right": np.array([n])}
        # Views of the node buffers used by the residual (they follow the
        # buffers, which are only ever written in place).
        self._R_hi, self._R_lo = self._R[1:], self._R[:-1]
        self._S_hi, self._S_lo = self._S[1:], self._S[:-1]
        self._Rt_hi, self._Rt_lo = self._Rt[1:], self._Rt[:-1]
        self._St_hi, self._St_lo = self._St[1:], self._St[:-1]
        self._u_hi2, self._u_lo2 = self._u[2:], self._u[:-2]
        self._p_hi2, self._p_lo2 = self._p[2:], self._p[:-2]

    # ------------------------------------------------------------------ state
    def _load(self, t: float, y: np.ndarray, yp: np.ndarray) -> None:
        """Copy y, y' into node arrays that include the boundary data."""
        block = y[1:-1].reshape(self.n - 1, 4)
        u, R, S, p = self._u, self._R, self._S, self._p
        u[0] = y[0]
        u[-1] = y[-1]
        u[1:-1] = block[:, 0]
        R[1:-1] = block[:, 1]
        S[1:-1] = block[:, 2]
        p[1:-1] = block[:, 3]
        p[0], p[-1] = self._p_ends
        bp = yp[1:-1].reshape(self.n - 1, 4)
        self._ut[0] = yp[0]
        self._ut[-1] = yp[-1]
        self._ut[1:-1] = bp[:, 0]
        self._Rt[1:-1] = bp[:, 1]
        self._St[1:-1] = bp[:, 2]

    # --------------------------------------------------------------- residual
    def _core_residual(
        self, t: float, y: np.ndarray, yp: np.ndarray, out: np.ndarray | None = None
    ) -> np.ndarray:
        """F(t, y, y'), vectorised over the nodes.

        Parameters
        ----------
        t : float
        y, yp : arrays of length 4n-2
        out : array of length 4n-2, optional
            Filled in place (IDA's ``res``).

        Notes
        -----
        This is the hot path of every solver: it works on differences of
        neighbouring nodes (dR = dx R_x at the midpoints) and on views made
        once in ``__init__`` to keep the number of numpy calls low.  The
        Jacobian code spells the same formulas out term by term.
        """
        if out is None:
            out = np.empty(self.size)
        ph = self.physics
        wall = self.wall
        n = self.n
        dx = self.dx
        u, R, S, p, ut = self._u, self._R, self._S, self._p, self._ut
        blk = y[1:-1].reshape(n - 1, 4)
        u[0] = y[0]
        u[-1] = y[-1]
        u[1:-1] = blk[:, 0]
        R[1:-1] = blk[:, 1]
        S[1:-1] = blk[:, 2]
        p[1:-1] = blk[:, 3]
        p[0], p[-1] = self._p_ends
        bp = yp[1:-1].reshape(n - 1, 4)
        ut[0] = yp[0]
        ut[-1] = yp[-1]

        # Midpoints: stretches and tensions (2.3); dR = dx R_x, dS = dx S_x.
        dR = self._R_hi - self._R_lo
        dS = self._S_hi - self._S_lo
        s = np.sqrt(dR * dR * (1.0 / (dx * dx)) + 1.0)
        l1 = (s / dS) * dx
        l2 = (self._R_hi + self._R_lo) * (0.5 / ph.R_u)
        T1, T2 = wall.tensions(l1, l2)
        if wall.viscous:
            Rt = self._Rt
            Rt[1:-1] = bp[:, 1]
            self._St[1:-1] = bp[:, 2]
            dRt = self._Rt_hi - self._Rt_lo
            l1t = (dR * dRt / (s * dx) - (s * dx) * (self._St_hi - self._St_lo) / dS) / dS
            l2t = (self._Rt_hi + self._Rt_lo) * (0.5 / ph.R_u)
            wall.add_viscous_tensions(T1, T2, l1t, l2t)
        else:
            Rt = None

        # Inner nodes.
        uc = u[1:-1]
        Rc = R[1:-1]
        h2 = 0.5 / dx
        dR_hi = dR[1:]
        dR_lo = dR[:-1]
        Rxc = (dR_hi + dR_lo) * h2
        Rxx = (dR_hi - dR_lo) * (1.0 / (dx * dx))
        T1_hi = T1[1:]
        T1_lo = T1[:-1]
        T1n = (T1_hi + T1_lo) * 0.5
        T2n = (T2[1:] + T2[:-1]) * 0.5
        uxc = (self._u_hi2 - self._u_lo2) * h2
        q = Rxc * Rxc + 1.0

        block = out[1:-1].reshape(n - 1, 4)
        inv_Re = self.inv_Re
        k_force = self.friction.k_force
        M = bp[:, 0] + uc * uxc + (self._p_hi2 - self._p_lo2) * h2
        X = Rxc * (T1n - T2n) + Rc * (T1_hi - T1_lo) * (1.0 / dx)
        if inv_Re:
            M += self.friction.loss(uc, Rc)
            X += self.friction.k_shear * uc * Rxc
        block[:, 0] = M
        block[:, 1] = 0.5 * Rc * uxc + uc * Rxc
        if Rt is None:
            block[:, 1] += bp[:, 1]
        else:
            block[:, 1] += Rt[1:-1]
        block[:, 2] = X
        block[:, 3] = (T2n / Rc - Rxx * T1n / q) / np.sqrt(q) - p[1:-1]

        # End nodes: (M) with second-order one-sided differences, R = 1 there.
        u0, u1, u2 = u[0], u[1], u[2]
        out[0] = (
            ut[0]
            + (u0 * (-3.0 * u0 + 4.0 * u1 - u2) + (-3.0 * p[0] + 4.0 * p[1] - p[2])) * h2
            + k_force * u0
        )
        un, un1, un2 = u[-1], u[-2], u[-3]
        out[-1] = (
            ut[-1]
            + (un * (3.0 * un - 4.0 * un1 + un2) + (3.0 * p[-1] - 4.0 * p[-2] + p[-3])) * h2
            + k_force * un
        )
        return out

    # --------------------------------------------------------------- Jacobian
    def _jacobian_terms(self, t: float, y: np.ndarray, yp: np.ndarray):
        """Partial derivatives as (kind, equation, nodes, unknown, offset, values).

        ``kind`` is "y" (dF/dy) or "yp" (dF/dy'); ``nodes`` names the node set
        of the equation ("inner", "left", "right"); the unknown sits at node
        ``node + offset``.  Terms that land on the same matrix entry are summed
        when the values are assembled.
        """
        self._load(t, y, yp)
        ph = self.physics
        dx = self.dx
        u, R, S = self._u, self._R, self._S
        Rt, St = self._Rt, self._St

        # Midpoints: T1, T2 and their derivatives with respect to a = R_x,
        # b = S_x, r = mean R and (viscous part) their rates.
        a = np.diff(R) / dx
        b = np.diff(S) / dx
        s = np.sqrt(1.0 + a * a)
        mid = tension_derivatives(self.wall, ph.R_u, a, b, s, s / b, 0.5 * (R[1:] + R[:-1]),
                                  np.diff(Rt) / dx, np.diff(St) / dx, 0.5 * (Rt[1:] + Rt[:-1]))
        T1, T2 = mid.T1, mid.T2
        dT1, dT2, dT1t, dT2t = mid.dT1, mid.dT2, mid.dT1t, mid.dT2t

        uc = u[1:-1]
        Rc = R[1:-1]
        h2 = 0.5 / dx
        uxc = (u[2:] - u[:-2]) * h2
        Rxc = (R[2:] - R[:-2]) * h2
        Rxx = (R[2:] - 2.0 * Rc + R[:-2]) / (dx * dx)
        T1n = 0.5 * (T1[1:] + T1[:-1])
        T2n = 0.5 * (T2[1:] + T2[:-1])
        dT1dx = np.diff(T1) / dx
        q = 1.0 + Rxc * Rxc
        sq = np.sqrt(q)
        terms = []

        def midpoint_chain(eq, kind, g1L, g1R, g2L, g2R, d1, d2):
            # Node equation -> tensions at its two midpoints -> nodes i-1, i, i+1.
            h = {}
            for key in ("a", "b", "r"):
                h["L" + key] = g1L * d1[key][:-1] + g2L * d2[key][:-1]
                h["R" + key] = g1R * d1[key][1:] + g2R * d2[key][1:]
            terms.extend([
                (kind, eq, "inner", "R", -1, -h["La"] / dx + 0.5 * h["Lr"]),
                (kind, eq, "inner", "R", 0,
                 (h["La"] - h["Ra"]) / dx + 0.5 * (h["Lr"] + h["Rr"])),
                (kind, eq, "inner", "R", 1, h["Ra"] / dx + 0.5 * h["Rr"]),
                (kind, eq, "inner", "S", -1, -h["Lb"] / dx),
                (kind, eq, "inner", "S", 0, (h["Lb"] - h["Rb"]) / dx),
                (kind, eq, "inner", "S", 1, h["Rb"] / dx),
            ])

        # (X): sensitivities to T1, T2 at the left and right midpoints.
        half_Rxc = 0.5 * Rxc
        gX = (half_Rxc - Rc / dx, half_Rxc + Rc / dx, -half_Rxc, -half_Rxc)
        # (P)
        gP1 = -0.5 * Rxx / (q * sq)
        gP2 = 0.5 / (Rc * sq)
        gP = (gP1, gP1, gP2, gP2)
        for eq, gg in (("X", gX), ("P", gP)):
            midpoint_chain(eq, "y", *gg, dT1, dT2)
            if dT1t is not None:
                midpoint_chain(eq, "yp", *gg, dT1t, dT2t)

        k_force, k_shear = self.friction.k_force, self.friction.k_shear
        dX_dRxc = T1n - T2n + k_shear * uc
        dP_dRxx = -T1n / (q * sq)
        dP_dRxc = Rxc * (3.0 * Rxx * T1n / q - T2n / Rc) / (q * sq)
        inv_dx2 = 1.0 / (dx * dx)
        terms.extend([
            ("y", "X", "inner", "R", -1, -dX_dRxc * h2),
            ("y", "X", "inner", "R", 0, dT1dx),
            ("y", "X", "inner", "R", 1, dX_dRxc * h2),
            ("y", "X", "inner", "u", 0, k_shear * Rxc),
            ("y", "P", "inner", "R", -1, dP_dRxx * inv_dx2 - dP_dRxc * h2),
            ("y", "P", "inner", "R", 0, -2.0 * dP_dRxx * inv_dx2 - T2n / (Rc * Rc * sq)),
            ("y", "P", "inner", "R", 1, dP_dRxx * inv_dx2 + dP_dRxc * h2),
            ("y", "P", "inner", "p", 0, -1.0),
            # (M)
            ("y", "M", "inner", "u", -1, -uc * h2),
            ("y", "M", "inner", "u", 0, uxc + k_force / (Rc * Rc)),
            ("y", "M", "inner", "u", 1, uc * h2),
            ("y", "M", "inner", "p", -1, -h2),
            ("y", "M", "inner", "p", 1, h2),
            ("y", "M", "inner", "R", 0, -2.0 * k_force * uc / (Rc * Rc * Rc)),
            ("yp", "M", "inner", "u", 0, 1.0),
            # (C)
            ("y", "C", "inner", "R", -1, -uc * h2),
            ("y", "C", "inner", "R", 0, 0.5 * uxc),
            ("y", "C", "inner", "R", 1, uc * h2),
            ("y", "C", "inner", "u", -1, -0.5 * Rc * h2),
            ("y", "C", "inner", "u", 0, Rxc),
            ("y", "C", "inner", "u", 1, 0.5 * Rc * h2),
            ("yp", "C", "inner", "R", 0, 1.0),
        ])
        # End closures.
        u0, u1, u2 = u[0], u[1], u[2]
        un, un1, un2 = u[-1], u[-2], u[-3]
        terms.extend([
            ("y", "M", "left", "u", 0, (-3.0 * u0 + 4.0 * u1 - u2) * h2 - 3.0 * u0 * h2
             + k_force),
            ("y", "M", "left", "u", 1, 4.0 * u0 * h2),
            ("y", "M", "left", "u", 2, -u0 * h2),
            ("y", "M", "left", "p", 1, 4.0 * h2),
            ("y", "M", "left", "p", 2, -h2),
            # p at the end node: an unknown only when the end condition owns it.
            ("y", "M", "left", "p", 0, -3.0 * h2),
            ("yp", "M", "left", "u", 0, 1.0),
            ("y", "M", "right", "u", 0, (3.0 * un - 4.0 * un1 + un2) * h2 + 3.0 * un * h2
             + k_force),
            ("y", "M", "right", "u", -1, -4.0 * un * h2),
            ("y", "M", "right", "u", -2, un * h2),
            ("y", "M", "right", "p", -1, -4.0 * h2),
            ("y", "M", "right", "p", -2, h2),
            ("y", "M", "right", "p", 0, 3.0 * h2),
            ("yp", "M", "right", "u", 0, 1.0),
        ])
        if dT1t is None:
            # gamma = 0: S_t does not enter, but keep the pattern of dF/dy'
            # the same for every gamma so that one structure serves all.
            for eq in ("X", "P"):
                for var in ("R", "S"):
                    for off in (-1, 0, 1):
                        terms.append(("yp", eq, "inner", var, off, 0.0))
        return terms
