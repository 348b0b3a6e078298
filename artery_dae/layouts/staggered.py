"""The staggered layout: u at the midpoints, R, S, p at the nodes.

Unknowns, ordered node by node (u_(j+1/2) written v_j, j = 0..n-1):

    y = [v_0 | R_1 S_1 p_1 v_1 | ... | R_(n-1) S_(n-1) p_(n-1) v_(n-1)]

of length 4n - 3.  The equations:

- (M) at the n midpoints, with the compact p_x = (p_(j+1) - p_j) / dx and the
  advection written as (u^2 / 2)_x, the difference of the kinetic energy
  K = ubar^2 / 2 at the two neighbouring nodes (ubar: mean of the two
  neighbouring midpoint velocities; second-order extrapolation at the end
  nodes).  The momentum equation needs no closure at the ends.
- (C) at the inner nodes in flux form, R_t + (F_(i+1/2) - F_(i-1/2)) /
  (2 R_i dx) = 0 with F = Rbar^2 v (Rbar the midpoint mean): (C) times 2R is
  (R^2)_t + (R^2 u)_x = 0, so the discrete tube volume changes exactly by the
  fluxes through the first and last midpoints.
- (X) and (P) at the inner nodes as in the paper (T1 from the midpoints, its
  x-derivative compact and its value at the node the mean; the elastic part
  of T2 the mean of the two midpoint values), except for the viscous part of
  T2, gamma (lambda2_t + lambda1_t / 2), which is evaluated at the node with
  lambda2_t = R_t(x_i) / R_u and lambda1_t the mean of the midpoint rates.

Why: in the paper's layout the centred u_x and p_x do not see a two-cell
wiggle of u or p, and the averaged T2 does not see a two-cell wiggle of R, so
those modes are almost undamped.  Here the compact differences couple every
wiggle of u and p to the wall, and the nodal viscous T2 gives a wiggle of R
the hoop damping gamma R_t / R_u of the continuum.  Keeping the elastic T2
averaged keeps the static state of the paper's layout (and its accuracy);
evaluating it at the nodes as well cost a 40 times larger error of the static
R(1) (``docs/layouts.md``).
"""

from __future__ import annotations

import numpy as np

from ..grid import Layout
from ..model import SemiDiscreteDAE
from .tensions import tension_derivatives

#: Position of each field inside node i's block [R_i S_i p_i v_i] (v_0 comes first, alone).
_OFFSET = {"R": -3, "S": -2, "p": -1}


class StaggeredLayout(Layout):
    """u at the n midpoints; y = [v_0 | R_i S_i p_i v_i (i = 1..n-1)]."""

    name = "staggered"
    velocity_at_midpoints = True

    def _core_size(self) -> int:
        return 4 * self.n - 3

    def _core_index(self, field: str, points) -> np.ndarray:
        k = np.asarray(points, dtype=np.int64)
        if field == "u":
            return np.where((k >= 0) & (k <= self.n - 1), 4 * k, -1)
        return np.where((k >= 1) & (k <= self.n - 1), 4 * k + _OFFSET[field], -1)

    def nodal_velocity(self, u: np.ndarray) -> np.ndarray:
        """Means of neighbouring midpoints; second-order extrapolation at the end nodes."""
        u = np.asarray(u, dtype=float)
        out = np.empty((*u.shape[:-1], self.n + 1))
        out[..., 1:-1] = 0.5 * (u[..., 1:] + u[..., :-1])
        out[..., 0] = 1.5 * u[..., 0] - 0.5 * u[..., 1]
        out[..., -1] = 1.5 * u[..., -1] - 0.5 * u[..., -2]
        return out


    def end_velocity_weights(self, side: int) -> tuple[np.ndarray, np.ndarray]:
        # The second-order extrapolation of nodal_velocity.
        points = np.array([0, 1]) if side == 0 else np.array([self.n - 1, self.n - 2])
        return points, np.array([1.5, -0.5])

class StaggeredDAE(SemiDiscreteDAE):
    """F(t, y, y') = 0 in the staggered layout (velocity at the midpoints).

    Notes
    -----
    ``_t2`` says where T2 is evaluated: "nodes" (this layout), "viscous"
    (its elastic part averaged from the midpoints as in the paper, its
    viscous part at the nodes) or "midpoints" (all of it averaged, as in the
    paper).  The other two exist only for the layout study
    (``validation/layouts.py``), which measures what each choice does.
    """

    layout_class = StaggeredLayout
    _t2 = "viscous"

    def _setup(self) -> None:
        n = self.n
        self._point_sets = {"mid": np.arange(n), "inner": np.arange(1, n)}
        self._ubar = np.empty(n + 1)

    def _load(self, t: float, y: np.ndarray, yp: np.ndarray) -> np.ndarray:
        """Node buffers from y, y' (boundary data included); returns the midpoint velocities."""
        self._R[1:-1] = y[1::4]
        self._S[1:-1] = y[2::4]
        self._p[1:-1] = y[3::4]
        self._p[0], self._p[-1] = self._p_ends
        self._Rt[1:-1] = yp[1::4]
        self._St[1:-1] = yp[2::4]
        v = y[0::4]
        ub = self._ubar
        ub[1:-1] = 0.5 * (v[1:] + v[:-1])
        ub[0] = 1.5 * v[0] - 0.5 * v[1]
        ub[-1] = 1.5 * v[-1] - 0.5 * v[-2]
        return v

    # --------------------------------------------------------------- residual
    def _core_residual(
        self, t: float, y: np.ndarray, yp: np.ndarray, out: np.ndarray | None = None
    ) -> np.ndarray:
        """F(t, y, y'), vectorised over the grid.

        Parameters
        ----------
        t : float
        y, yp : arrays of length 4n-3
        out : array of length 4n-3, optional
            Filled in place (IDA's ``res``).
        """
        if out is None:
            out = np.empty(self.size)
        ph = self.physics
        wall = self.wall
        dx = self.dx
        h2 = 0.5 / dx
        v = self._load(t, y, yp)
        R, S, p, Rt, St, ub = self._R, self._S, self._p, self._Rt, self._St, self._ubar
        Rc = R[1:-1]

        # Midpoints: T1 (2.3) from the two neighbouring nodes; dR = dx R_x.
        dR = R[1:] - R[:-1]
        dS = S[1:] - S[:-1]
        s = np.sqrt(dR * dR * (1.0 / (dx * dx)) + 1.0)
        Rbar = 0.5 * (R[1:] + R[:-1])
        l1 = (s / dS) * dx
        T1, T2m = wall.tensions(l1, Rbar * (1.0 / ph.R_u))
        A = (R[2:] - R[:-2]) * h2
        q = A * A + 1.0
        sq = np.sqrt(q)
        if self._t2 == "nodes":
            # Nodes: T2 from lambda2 = R_i / R_u and the mean of the two
            # midpoint lambda1 (mirroring T1, which sees the mean of the nodal
            # lambda2): the cross couplings stay transposes of each other.
            _, T2 = wall.tensions(0.5 * (l1[1:] + l1[:-1]), Rc * (1.0 / ph.R_u))
        else:
            T2 = 0.5 * (T2m[1:] + T2m[:-1])
        if wall.viscous:
            dRt = Rt[1:] - Rt[:-1]
            l1t = (dR * dRt / (s * dx) - (s * dx) * (St[1:] - St[:-1]) / dS) / dS
            l2t = (Rt[1:] + Rt[:-1]) * (0.5 / ph.R_u)
            T1 += wall.viscous_T1(l1t, l2t)
            if self._t2 == "midpoints":
                T2v = wall.viscous_T2(l1t, l2t)
                T2 += 0.5 * (T2v[1:] + T2v[:-1])
            else:
                # At the nodes: lambda2_t = R_t / R_u, lambda1_t the midpoint mean.
                T2 += wall.viscous_T2(0.5 * (l1t[1:] + l1t[:-1]), Rt[1:-1] * (1.0 / ph.R_u))

        T1n = 0.5 * (T1[1:] + T1[:-1])
        Rxx = (dR[1:] - dR[:-1]) * (1.0 / (dx * dx))
        F = Rbar * Rbar * v
        inv_Re = self.inv_Re

        K = 0.5 * ub * ub
        M = yp[0::4] + (K[1:] - K[:-1] + p[1:] - p[:-1]) * (1.0 / dx)
        X = A * (T1n - T2) + Rc * (T1[1:] - T1[:-1]) * (1.0 / dx)
        if inv_Re:
            M += (8.0 * inv_Re) * v / (Rbar * Rbar)
            X += (4.0 * inv_Re) * ub[1:-1] * A
        out[0::4] = M
        out[1::4] = yp[1::4] + (F[1:] - F[:-1]) * h2 / Rc
        out[2::4] = X
        out[3::4] = (T2 / Rc - Rxx * T1n / q) / sq - p[1:-1]
        return out

    # --------------------------------------------------------------- Jacobian
    def _jacobian_terms(self, t: float, y: np.ndarray, yp: np.ndarray) -> list:
        ph = self.physics
        wall = self.wall
        viscous = wall.viscous
        dx = self.dx
        h2 = 0.5 / dx
        inv_Re = self.inv_Re
        v = self._load(t, y, yp)  # a view of y, which nothing here writes
        R, S, Rt, St, ub = self._R, self._S, self._Rt, self._St, self._ubar.copy()
        n = self.n
        Rc = R[1:-1]

        # Midpoints: T1, and T2 for the averaged variant, with their
        # derivatives with respect to a = R_x, b = S_x, r = mean R and rates.
        a = np.diff(R) / dx
        b = np.diff(S) / dx
        s = np.sqrt(1.0 + a * a)
        l1 = s / b
        Rbar = 0.5 * (R[1:] + R[:-1])
        mid = tension_derivatives(wall, ph.R_u, a, b, s, l1, Rbar, np.diff(Rt) / dx,
                                  np.diff(St) / dx, 0.5 * (Rt[1:] + Rt[:-1]))
        A = (R[2:] - R[:-2]) * h2
        q = 1.0 + A * A
        sq = np.sqrt(q)
        if self._t2 == "nodes":
            # T2 at the nodes from lambda2 = R_i / R_u and the midpoint mean of lambda1.
            l1_node = 0.5 * (l1[1:] + l1[:-1])
            wn = wall.tensions_and_derivatives(l1_node, Rc / ph.R_u)
            T2 = wn.T2e.copy()
        else:
            T2 = 0.5 * (mid.T2e[1:] + mid.T2e[:-1])
        if viscous:
            if self._t2 == "midpoints":
                T2v = mid.T2 - mid.T2e
                T2 += 0.5 * (T2v[1:] + T2v[:-1])
            else:
                T2 += wall.viscous_T2(0.5 * (mid.l1t[1:] + mid.l1t[:-1]), Rt[1:-1] / ph.R_u)
        T1 = mid.T1
        T1n = 0.5 * (T1[1:] + T1[:-1])
        dT1dx = np.diff(T1) / dx
        Rxx = (R[2:] - 2.0 * Rc + R[:-2]) / (dx * dx)
        terms = []

        def midpoint_chain(eq, kind, gL, gR, d):
            # Node equation -> a tension at its two midpoints -> nodes i-1, i, i+1.
            hL = {k: gL * d[k][:-1] for k in ("a", "b", "r")}
            hR = {k: gR * d[k][1:] for k in ("a", "b", "r")}
            terms.extend([
                (kind, eq, "inner", "R", -1, -hL["a"] / dx + 0.5 * hL["r"]),
                (kind, eq, "inner", "R", 0, (hL["a"] - hR["a"]) / dx + 0.5 * (hL["r"] + hR["r"])),
                (kind, eq, "inner", "R", 1, hR["a"] / dx + 0.5 * hR["r"]),
                (kind, eq, "inner", "S", -1, -hL["b"] / dx),
                (kind, eq, "inner", "S", 0, (hL["b"] - hR["b"]) / dx),
                (kind, eq, "inner", "S", 1, hR["b"] / dx),
            ])

        def nodal_t2_chain(eq, g2):
            # Node equation -> T2 (elastic part at the node or averaged, viscous
            # part at the node) -> lambda1 at midpoints i-1/2, i+1/2 and R_i.
            half = 0.5 * g2
            if self._t2 == "nodes":
                midpoint_chain(eq, "y", half * wn.dT2e_dlambda1, half * wn.dT2e_dlambda1,
                               mid.dl1)
                terms.append(("y", eq, "inner", "R", 0, g2 * wn.dT2e_dlambda2 / ph.R_u))
            else:
                midpoint_chain(eq, "y", half, half, mid.dT2e)
            if viscous:
                # T2v at the node: lambda1_t the mean of the two midpoint rates.
                k21 = wall.dT2v_dlambda1t * half
                midpoint_chain(eq, "y", k21, k21, mid.dl1t)
                # d l1t / d at = dl1_da and d l1t / d bt = dl1_db.
                midpoint_chain(eq, "yp", k21, k21, mid.dl1)
                terms.append(("yp", eq, "inner", "R", 0, wall.dT2v_dlambda2t * g2 / ph.R_u))

        def tension_chain(eq, gL, gR, g2):
            # gL, gR: sensitivities of the equation to T1 at midpoints i-1/2, i+1/2; g2 to T2.
            kinds = [("y", "dT1", "dT2")] + ([("yp", "dT1t", "dT2t")] if viscous else [])
            for kind, k1, k2 in kinds:
                midpoint_chain(eq, kind, gL, gR, getattr(mid, k1))
                if self._t2 == "midpoints":
                    midpoint_chain(eq, kind, 0.5 * g2, 0.5 * g2, getattr(mid, k2))
            if self._t2 != "midpoints":
                nodal_t2_chain(eq, g2)

        # (X): sensitivities to T1 at the two midpoints and to T2.
        tension_chain("X", 0.5 * A - Rc / dx, 0.5 * A + Rc / dx, -A)
        # (P)
        gP1 = -0.5 * Rxx / (q * sq)
        tension_chain("P", gP1, gP1, 1.0 / (Rc * sq))

        dX_dA = T1n - T2 + 4.0 * inv_Re * ub[1:-1]
        dP_dRxx = -T1n / (q * sq)
        dP_dA = A * (3.0 * Rxx * T1n / q - T2 / Rc) / (q * sq)
        inv_dx2 = 1.0 / (dx * dx)
        terms.extend([
            ("y", "X", "inner", "R", -1, -dX_dA * h2),
            ("y", "X", "inner", "R", 0, dT1dx),
            ("y", "X", "inner", "R", 1, dX_dA * h2),
            ("y", "X", "inner", "u", -1, 2.0 * inv_Re * A),
            ("y", "X", "inner", "u", 0, 2.0 * inv_Re * A),
            ("y", "P", "inner", "R", -1, dP_dRxx * inv_dx2 - dP_dA * h2),
            ("y", "P", "inner", "R", 0, -2.0 * dP_dRxx * inv_dx2 - T2 / (Rc * Rc * sq)),
            ("y", "P", "inner", "R", 1, dP_dRxx * inv_dx2 + dP_dA * h2),
            ("y", "P", "inner", "p", 0, -1.0),
        ])

        # (C) in flux form: R_t + (F_(i+1/2) - F_(i-1/2)) / (2 R_i dx), F = Rbar^2 v.
        Rb_hi, Rb_lo = Rbar[1:], Rbar[:-1]
        v_hi, v_lo = v[1:], v[:-1]
        w = h2 / Rc
        F = Rbar * Rbar * v
        terms.extend([
            ("y", "C", "inner", "u", 0, Rb_hi * Rb_hi * w),
            ("y", "C", "inner", "u", -1, -Rb_lo * Rb_lo * w),
            ("y", "C", "inner", "R", 1, Rb_hi * v_hi * w),
            ("y", "C", "inner", "R", -1, -Rb_lo * v_lo * w),
            ("y", "C", "inner", "R", 0, (Rb_hi * v_hi - Rb_lo * v_lo) * w
             - (F[1:] - F[:-1]) * w / Rc),
            ("yp", "C", "inner", "R", 0, 1.0),
        ])

        # (M) at midpoint j: v_t + (K_(j+1) - K_j + p_(j+1) - p_j) / dx + friction,
        # K = ubar^2 / 2 with ubar = W v (W: means inside, extrapolation at the ends).
        j = np.arange(n)
        W_next_same = np.where(j == n - 1, 1.5, 0.5)   # d ubar_(j+1) / d v_j
        W_same = np.where(j == 0, 1.5, 0.5)            # d ubar_j / d v_j
        W_next_prev = np.where(j == n - 1, -0.5, 0.0)  # d ubar_(j+1) / d v_(j-1)
        W_prev = 0.5                                   # d ubar_j / d v_(j-1), j >= 1
        W_next_next = 0.5                              # d ubar_(j+1) / d v_(j+1), j <= n-2
        W_next = np.where(j == 0, -0.5, 0.0)           # d ubar_j / d v_(j+1)
        u_hi, u_lo = ub[1:], ub[:-1]
        terms.extend([
            ("yp", "M", "mid", "u", 0, 1.0),
            ("y", "M", "mid", "u", 0, (u_hi * W_next_same - u_lo * W_same) / dx
             + 8.0 * inv_Re / (Rbar * Rbar)),
            ("y", "M", "mid", "u", -1, (u_hi * W_next_prev - u_lo * W_prev) / dx),
            ("y", "M", "mid", "u", 1, (u_hi * W_next_next - u_lo * W_next) / dx),
            ("y", "M", "mid", "p", 1, 1.0 / dx),
            ("y", "M", "mid", "p", 0, -1.0 / dx),
            ("y", "M", "mid", "R", 0, -8.0 * inv_Re * v / Rbar**3),
            ("y", "M", "mid", "R", 1, -8.0 * inv_Re * v / Rbar**3),
        ])
        if not viscous:
            # S_t does not enter, but keep the pattern of dF/dy' the same for
            # every gamma so that one structure serves all.
            for eq in ("X", "P"):
                for var in ("R", "S"):
                    for off in (-1, 0, 1):
                        terms.append(("yp", eq, "inner", var, off, 0.0))
        return terms

