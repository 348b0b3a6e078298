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
from .tensions import TensionDerivatives, midpoint_chain, tension_derivatives


def load_membrane_nodes(model: SemiDiscreteDAE, y: np.ndarray, yp: np.ndarray) -> None:
    """The membrane's node buffers of ``model`` from y, y' in the staggered order
    [v_0 | R_i S_i p_i v_i]: R, S, p, R_t, S_t at the inner nodes, p at the ends from its
    ``_p_ends`` (the layouts ``staggered`` and ``staggered4`` share the order)."""
    model._R[1:-1] = y[1::4]
    model._S[1:-1] = y[2::4]
    model._p[1:-1] = y[3::4]
    model._p[0], model._p[-1] = model._p_ends
    model._Rt[1:-1] = yp[1::4]
    model._St[1:-1] = yp[2::4]


class StaggeredLayout(Layout):
    """u at the n midpoints; y = [v_0 | R_i S_i p_i v_i (i = 1..n-1)] for the membrane.

    The wall family's fields set the blocks (:attr:`NODE_FIELDS` at the inner nodes
    before v_i, :attr:`END_FIELDS` unknowns at the end nodes as well, first and last):

        y = [END_FIELDS(0) | v_0 | NODE_FIELDS(i) v_i (i = 1..n-1) | END_FIELDS(n)]
    """

    name = "staggered"
    velocity_at_midpoints = True
    #: The fields at each inner node, in their order before its v_i.
    NODE_FIELDS: tuple[str, ...] = ("R", "S", "p")
    #: The fields that are unknowns at the two end nodes as well (a free end radius).
    END_FIELDS: tuple[str, ...] = ()

    def _core_size(self) -> int:
        e, m = len(self.END_FIELDS), len(self.NODE_FIELDS) + 1
        return 2 * e + 1 + m * (self.n - 1)

    def _core_index(self, field: str, points) -> np.ndarray:
        k = np.asarray(points, dtype=np.int64)
        n, e, m = self.n, len(self.END_FIELDS), len(self.NODE_FIELDS) + 1
        if field == "u":
            return np.where((k >= 0) & (k <= n - 1), e + m * k, -1)
        out = np.full(k.shape, -1, dtype=np.int64)
        if field in self.NODE_FIELDS:
            inner = e + 1 + m * (k - 1) + self.NODE_FIELDS.index(field)
            out = np.where((k >= 1) & (k <= n - 1), inner, out)
        if field in self.END_FIELDS:
            at = self.END_FIELDS.index(field)
            out = np.where(k == 0, at, np.where(k == n, e + 1 + m * (n - 1) + at, out))
        return out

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
    Where the hoop tension T2 of (X) and (P) (3.5) is evaluated is one hook,
    :meth:`hoop_tension` (the residual) and :meth:`hoop_tension_terms` (its
    Jacobian terms).  This layout evaluates the elastic part of T2 as the
    mean of the two midpoint values and the viscous part at the node.  A
    subclass overriding both places T2 differently; the layout study does so
    (``validation/layout_variants.py``).
    """

    layout_class = StaggeredLayout
    takes_flux = True
    takes_geometry = True

    # ------------------------------------------------------------ a flux end
    def _flux_end(self, side: int) -> tuple[int, int]:
        """(place of the end midpoint's velocity, place of R at its inner node)."""
        j, i = (0, 1) if side == 0 else (self.n - 1, self.n - 1)
        lay = self.layout
        return int(lay.index("u", [j])[0]), int(lay.index("R", [i])[0])

    def end_pressure_guess(self, p_inner: np.ndarray, side: int):
        """The end pressure linearly extrapolated from the two inner nodes next to the end,
        2 p_1 - p_2 (second order): the neighbouring node's p_1, the base class's, is an
        O(dx) error in the Windkessel's start P_c, a differential unknown, which made such
        runs converge at first order (``docs/layouts.md``, "The end conditions' start")."""
        if side == 0:
            return 2.0 * p_inner[0] - p_inner[1]
        return 2.0 * p_inner[-1] - p_inner[-2]

    def end_flow_gradient(self, y: np.ndarray, side: int):
        """The flow an end condition is fed at a clamped end: the flux Rbar^2 v through the
        end midpoint, which the continuity of the inner node next to it passes on. The end
        half cell has the clamp radius, so its volume does not change: the flux it passes
        to the condition is that one, exactly, where R_end^2 times an extrapolated
        velocity misses the clamp layer (3.5 % of the flow of a carotid at n = 100). A
        free end radius (the tube law) keeps the nodal form of the base class."""
        if self.end_radius_slot(side) is not None:
            return super().end_flow_gradient(y, side)
        v_at, R_at = self._flux_end(side)
        Rbar = 0.5 * (self.R_clamp[side] + y[R_at])
        v = y[v_at]
        return (Rbar * Rbar * v, np.array([v_at, R_at]),
                np.array([Rbar * Rbar, Rbar * v]))

    def _flux_row(self, side: int) -> int:
        # (M) of the end midpoint moves to the end pressure's row; the velocity's row
        # takes the end cell's mass balance.
        return self._flux_end(side)[0]

    def _flux_residual(self, t, y, yp, out, side, Q, Q_t) -> None:
        """A flux Q at the end (``docs/model.md``, "A prescribed flux on the staggered grid").

        The half cell between the end node and the end midpoint has the clamped radius
        R_end, so its volume does not change and its mass balance is Rbar^2 v = Q, with
        v the end midpoint's velocity and Rbar the mean of R_end and R at the inner node:
        that row replaces (M) of the end midpoint, which (with v' = d/dt (Q / Rbar^2)
        along the constraint) becomes the equation of the end pressure. Both v and the
        end pressure are algebraic, and the DAE stays of index 1.
        """
        v_at, R_at = self._flux_end(side)
        p_at = self.end_pressure_slot(side)
        v = y[v_at]
        Rbar = 0.5 * (self.R_clamp[side] + y[R_at])
        Rbar_t = 0.5 * yp[R_at]
        out[p_at] = out[v_at] - yp[v_at] + (Q_t - 2.0 * Rbar * Rbar_t * v) / (Rbar * Rbar)
        out[v_at] = Rbar * Rbar * v - Q

    def _flux_terms(self, t, y, yp, side, Q, Q_t) -> list:
        v_at, R_at = self._flux_end(side)
        p_at = self.end_pressure_slot(side)
        v = y[v_at]
        Rbar = 0.5 * (self.R_clamp[side] + y[R_at])
        Rbar_t = 0.5 * yp[R_at]
        one = np.ones(1, dtype=int)
        p_row, v_row, v_col, R_col = p_at * one, v_at * one, v_at * one, R_at * one
        return [
            # The end pressure's row: (M) moved there, less v', plus d/dt (Q / Rbar^2).
            ("yp", None, p_row, v_col, None, np.array([-1.0])),
            ("y", None, p_row, v_col, None, np.array([-2.0 * Rbar_t / Rbar])),
            ("y", None, p_row, R_col, None,
             np.array([-Q_t / Rbar**3 + Rbar_t * v / (Rbar * Rbar)])),
            ("yp", None, p_row, R_col, None, np.array([-v / Rbar])),
            # The velocity's row: the half cell's mass balance Rbar^2 v - Q.
            ("y", None, v_row, v_col, None, np.array([Rbar * Rbar])),
            ("y", None, v_row, R_col, None, np.array([Rbar * v])),
        ]

    def _setup(self) -> None:
        n = self.n
        self._point_sets = {"mid": np.arange(n), "inner": np.arange(1, n),
                            "ends": np.array([0, n])}
        self._ubar = np.empty_like(self._R)
        # The weights of ubar = W v in (M)'s Jacobian (means inside, extrapolation at the
        # ends), fixed by n: d ubar_(j+1)/d v_j, d ubar_j/d v_j, d ubar_(j+1)/d v_(j-1),
        # d ubar_j/d v_(j+1).
        j = np.arange(n)
        self._ubar_weights = (np.where(j == n - 1, 1.5, 0.5), np.where(j == 0, 1.5, 0.5),
                              np.where(j == n - 1, -0.5, 0.0), np.where(j == 0, -0.5, 0.0))
        # 1 / R_u and 0.5 / R_u for the residual, as columns when it evaluates a batch of
        # states (shape (size, batch), the complex-step sensitivities).
        col = (slice(None),) + (None,) * (self._R.ndim - 1)
        self._inv_R_u_mid = self.inv_R_u_mid[col]
        self._half_inv_R_u_mid = (0.5 / self.R_u_mid)[col]
        self._inv_R_u_inner = self.inv_R_u_nodes[1:-1][col]

    def _load(self, t: float, y: np.ndarray, yp: np.ndarray) -> np.ndarray:
        """Node buffers from y, y' (boundary data included); returns the midpoint velocities."""
        load_membrane_nodes(self, y, yp)
        return self._load_velocity(y[0::4])

    def _load_velocity(self, v: np.ndarray) -> np.ndarray:
        """ubar at the nodes from the midpoint velocities v (means inside, second-order
        extrapolation at the ends, as :meth:`StaggeredLayout.nodal_velocity`); returns v."""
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
        T1, T2m = wall.tensions(l1, Rbar * self._inv_R_u_mid)
        A = (R[2:] - R[:-2]) * h2
        q = A * A + 1.0
        sq = np.sqrt(q)
        if wall.viscous:
            dRt = Rt[1:] - Rt[:-1]
            l1t = (dR * dRt / (s * dx) - (s * dx) * (St[1:] - St[:-1]) / dS) / dS
            l2t = (Rt[1:] + Rt[:-1]) * self._half_inv_R_u_mid
            T1 += wall.viscous_T1(l1t, l2t)
            T2 = self.hoop_tension(l1, T2m, Rc, Rt[1:-1], l1t, l2t)
        else:
            T2 = self.hoop_tension(l1, T2m, Rc, Rt[1:-1])

        T1n = 0.5 * (T1[1:] + T1[:-1])
        Rxx = (dR[1:] - dR[:-1]) * (1.0 / (dx * dx))

        X = A * (T1n - T2) + Rc * (T1[1:] - T1[:-1]) * (1.0 / dx)
        if self.inv_Re:
            # The wall shear tau R R_x of (3.5.1), tau = -k_shear u / R (3.3).
            X += self.friction.k_shear * ub[1:-1] * A
        out[0::4] = self._momentum(yp[0::4], v, ub, p, Rbar)
        out[1::4] = self._continuity(yp[1::4], v, Rbar, Rc)
        out[2::4] = X
        out[3::4] = (T2 / Rc - Rxx * T1n / q) / sq - p[1:-1]
        return out

    # ------------------------------------------------------------ the fluid
    def _momentum(self, v_t: np.ndarray, v: np.ndarray, ub: np.ndarray, p: np.ndarray,
                  Rbar: np.ndarray) -> np.ndarray:
        """(M) (3.1) at the n midpoints: v_t + (K_(j+1) - K_j + p_(j+1) - p_j) / dx - f,
        K = ubar^2 / 2 at the nodes, f the friction (3.2) at the midpoint radius Rbar."""
        K = 0.5 * ub * ub
        M = v_t + (K[1:] - K[:-1] + p[1:] - p[:-1]) * (1.0 / self.dx)
        if self.inv_Re:
            M += self.friction.loss(v, Rbar)
        return M

    def _continuity(self, R_t: np.ndarray, v: np.ndarray, Rbar: np.ndarray,
                    Rc: np.ndarray) -> np.ndarray:
        """(C) (3.4) at the inner nodes in flux form: R_t + (F_(i+1/2) - F_(i-1/2)) /
        (2 R_i dx), F = Rbar^2 v."""
        F = Rbar * Rbar * v
        return R_t + (F[1:] - F[:-1]) * (0.5 / self.dx) / Rc

    def _fluid_terms(self, terms: list, v: np.ndarray, ub: np.ndarray, R: np.ndarray) -> None:
        """Append the Jacobian terms of (C) at the inner nodes and (M) at the midpoints
        (R at the n+1 nodes; the terms on a clamped end radius fall outside y)."""
        dx = self.dx
        h2 = 0.5 / dx
        Rc = R[1:-1]
        Rbar = 0.5 * (R[1:] + R[:-1])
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
        W_next_same, W_same, W_next_prev, W_next = self._ubar_weights
        W_prev = 0.5                                   # d ubar_j / d v_(j-1), j >= 1
        W_next_next = 0.5                              # d ubar_(j+1) / d v_(j+1), j <= n-2
        u_hi, u_lo = ub[1:], ub[:-1]
        # Inviscid (the paper's runs): the friction's derivatives are 0, not computed.
        df_dv, df_dR = (self.friction.loss_derivatives(v, Rbar) if self.friction.k_force
                        else (0.0, 0.0))
        terms.extend([
            ("yp", "M", "mid", "u", 0, 1.0),
            ("y", "M", "mid", "u", 0, (u_hi * W_next_same - u_lo * W_same) / dx + df_dv),
            ("y", "M", "mid", "u", -1, (u_hi * W_next_prev - u_lo * W_prev) / dx),
            ("y", "M", "mid", "u", 1, (u_hi * W_next_next - u_lo * W_next) / dx),
            ("y", "M", "mid", "p", 1, 1.0 / dx),
            ("y", "M", "mid", "p", 0, -1.0 / dx),
            ("y", "M", "mid", "R", 0, 0.5 * df_dR),
            ("y", "M", "mid", "R", 1, 0.5 * df_dR),
        ])

    # ------------------------------------------------------------ T2 hook
    def hoop_tension(
        self,
        lambda1: np.ndarray,
        T2e: np.ndarray,
        R: np.ndarray,
        R_t: np.ndarray,
        lambda1_t: np.ndarray | None = None,
        lambda2_t: np.ndarray | None = None,
    ) -> np.ndarray:
        """The hoop tension T2 (2.3) at the inner nodes, for (X) and (P) (3.5) in the residual.

        The hook through which a subclass places T2 differently (with
        :meth:`hoop_tension_terms`, its Jacobian).  This layout: the elastic
        part is the mean of the two midpoint values, the viscous part
        gamma (lambda2_t + lambda1_t / 2) is evaluated at the node with
        lambda2_t = R_t / R_u and lambda1_t the mean of the two midpoint
        rates (``docs/layouts.md``).

        Parameters
        ----------
        lambda1 : array, shape (n,)
            Axial stretch (2.1) at the midpoints x_(j+1/2), j = 0..n-1.
        T2e : array, shape (n,)
            Elastic hoop tension (2.2) at the midpoints, at lambda1 and
            lambda2 = Rbar / R_u (Rbar the mean of the two nodal radii).
        R, R_t : arrays, shape (n-1,)
            Radius and its time derivative (1/time) at the inner nodes
            x_1..x_(n-1).
        lambda1_t, lambda2_t : arrays, shape (n,), or None
            Strain rates (1/time) at the midpoints; None for an elastic wall
            (gamma = 0), whose T2 has no viscous part.

        Returns
        -------
        array, shape (n-1,)
            T2 at the inner nodes (a tension, in the units of the wall law's
            c); not a view of an input.
        """
        T2 = 0.5 * (T2e[1:] + T2e[:-1])
        if lambda1_t is not None:
            T2 += self.wall.viscous_T2(0.5 * (lambda1_t[1:] + lambda1_t[:-1]),
                                       R_t * self._inv_R_u_inner)
        return T2

    def hoop_tension_terms(
        self,
        terms: list,
        mid: TensionDerivatives,
        R: np.ndarray,
        R_t: np.ndarray,
        sensitivity: dict[str, np.ndarray],
    ) -> np.ndarray:
        """T2 (2.3) at the inner nodes for the Jacobian, and its terms of dF/dy, dF/dy'.

        The Jacobian half of the hook :meth:`hoop_tension`: a subclass that
        overrides one overrides both, with the same placement of T2.

        Parameters
        ----------
        terms : list
            The Jacobian terms so far, tuples (kind, eq, "inner", field,
            offset, values) as ``SemiDiscreteDAE._jacobian_terms`` returns
            them.  Appended to: for each equation of ``sensitivity``, the
            derivatives of sensitivity[eq] * T2 with respect to the unknowns
            (R and S at the nodes i-1, i, i+1, through the midpoint
            quantities: :func:`~artery_dae.layouts.tensions.midpoint_chain`),
            in y (kind "y") and, for a viscous wall, in y' (kind "yp").  The
            number and places of the terms must not depend on the state:
            they fix the sparsity pattern.
        mid : TensionDerivatives
            The tensions (2.3), lambda1, lambda1_t and their derivatives with
            respect to a = R_x, b = S_x, r = Rbar and their rates at the n
            midpoints.
        R, R_t : arrays, shape (n-1,)
            Radius and its time derivative (1/time) at the inner nodes.
        sensitivity : dict of arrays, shape (n-1,)
            dF_eq / dT2 at the inner nodes for the equations "X" and "P" (3.5).

        Returns
        -------
        array, shape (n-1,)
            T2 at the inner nodes: the value :meth:`hoop_tension` gives,
            computed from the Jacobian's midpoint quantities ``mid``.
        """
        wall = self.wall
        viscous = wall.viscous
        R_u = self.R_u_nodes[1:-1]
        dx = self.dx
        T2 = 0.5 * (mid.T2e[1:] + mid.T2e[:-1])
        if viscous:
            T2 += wall.viscous_T2(0.5 * (mid.l1t[1:] + mid.l1t[:-1]), R_t / R_u)
        for eq, g2 in sensitivity.items():
            # Elastic part: the mean of the two midpoint values.
            half = 0.5 * g2
            midpoint_chain(terms, eq, "y", half, half, mid.dT2e, dx)
            if viscous:
                # Viscous part at the node: lambda1_t the mean of the two
                # midpoint rates (d l1t / d at = dl1_da, d l1t / d bt = dl1_db),
                # lambda2_t = R_t / R_u.
                k21 = wall.dT2v_dlambda1t * half
                midpoint_chain(terms, eq, "y", k21, k21, mid.dl1t, dx)
                midpoint_chain(terms, eq, "yp", k21, k21, mid.dl1, dx)
                terms.append(("yp", eq, "inner", "R", 0, wall.dT2v_dlambda2t * g2 / R_u))
        return T2

    # --------------------------------------------------------------- Jacobian
    def _jacobian_terms(self, t: float, y: np.ndarray, yp: np.ndarray) -> list:
        wall = self.wall
        viscous = wall.viscous
        dx = self.dx
        h2 = 0.5 / dx
        v = self._load(t, y, yp)  # a view of y, which nothing here writes
        R, S, Rt, St, ub = self._R, self._S, self._Rt, self._St, self._ubar.copy()
        Rc = R[1:-1]

        # Midpoints: T1 and T2 with their derivatives with respect to
        # a = R_x, b = S_x, r = mean R and their rates.
        a = np.diff(R) / dx
        b = np.diff(S) / dx
        s = np.sqrt(1.0 + a * a)
        l1 = s / b
        Rbar = 0.5 * (R[1:] + R[:-1])
        mid = tension_derivatives(wall, self.R_u_mid, a, b, s, l1, Rbar, np.diff(Rt) / dx,
                                  np.diff(St) / dx, 0.5 * (Rt[1:] + Rt[:-1]))
        A = (R[2:] - R[:-2]) * h2
        q = 1.0 + A * A
        sq = np.sqrt(q)
        T1 = mid.T1
        T1n = 0.5 * (T1[1:] + T1[:-1])
        dT1dx = np.diff(T1) / dx
        Rxx = (R[2:] - 2.0 * Rc + R[:-2]) / (dx * dx)
        terms = []

        # (X) and (P) through T1 at the two midpoints of node i: the
        # sensitivities to T1 at i-1/2 and i+1/2 ...
        gP1 = -0.5 * Rxx / (q * sq)
        kinds = [("y", "dT1")] + ([("yp", "dT1t")] if viscous else [])
        for eq, gL, gR in (("X", 0.5 * A - Rc / dx, 0.5 * A + Rc / dx), ("P", gP1, gP1)):
            for kind, key in kinds:
                midpoint_chain(terms, eq, kind, gL, gR, getattr(mid, key), dx)
        # ... and through T2 at the node, with the sensitivities dX/dT2, dP/dT2.
        T2 = self.hoop_tension_terms(terms, mid, Rc, Rt[1:-1], {"X": -A, "P": 1.0 / (Rc * sq)})

        k_shear = self.friction.k_shear
        dX_dA = T1n - T2 + k_shear * ub[1:-1]
        dP_dRxx = -T1n / (q * sq)
        dP_dA = A * (3.0 * Rxx * T1n / q - T2 / Rc) / (q * sq)
        inv_dx2 = 1.0 / (dx * dx)
        terms.extend([
            ("y", "X", "inner", "R", -1, -dX_dA * h2),
            ("y", "X", "inner", "R", 0, dT1dx),
            ("y", "X", "inner", "R", 1, dX_dA * h2),
            ("y", "X", "inner", "u", -1, 0.5 * k_shear * A),
            ("y", "X", "inner", "u", 0, 0.5 * k_shear * A),
            ("y", "P", "inner", "R", -1, dP_dRxx * inv_dx2 - dP_dA * h2),
            ("y", "P", "inner", "R", 0, -2.0 * dP_dRxx * inv_dx2 - T2 / (Rc * Rc * sq)),
            ("y", "P", "inner", "R", 1, dP_dRxx * inv_dx2 + dP_dA * h2),
            ("y", "P", "inner", "p", 0, -1.0),
        ])

        self._fluid_terms(terms, v, ub, R)
        if not viscous:
            # S_t does not enter, but keep the pattern of dF/dy' the same for
            # every gamma so that one structure serves all.
            for eq in ("X", "P"):
                for var in ("R", "S"):
                    for off in (-1, 0, 1):
                        terms.append(("yp", eq, "inner", var, off, 0.0))
        return terms

