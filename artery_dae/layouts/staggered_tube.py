"""The tube-law family on the staggered grid: unknowns R and p at the nodes, u at the
midpoints, free end radii.

    y = [R_0 | v_0 | R_1 p_1 v_1 | ... | R_(n-1) p_(n-1) v_(n-1) | R_n]

of length 3n (plus the end conditions' unknowns). The fluid's (M) at the midpoints and
(C) at the inner nodes are the membrane's (:class:`~.staggered.StaggeredDAE`); the
wall is the law p = p_ref + beta (R / R_u - 1) + gamma R_t / R_u
(:class:`~artery_dae.walls.tube.TubeLaw`), written at every node with the nodal
R_u(x) (``docs/model.md``, "The tube law on the staggered grid"):

- (P) at the inner nodes, in p_i's row: law(R_i, R_i') - p_i = 0;
- (E) at an end node with a given or owned end pressure, in R_end's row:
  law(R_end, R_end') - p_end = 0 (the end radius follows the law);
- at an end whose condition gives the flux Q, the layout owns p_end: (E) moves to
  p_end's row, and R_end's row takes the end half cell's mass balance
  R_0 R_0' dx = Q - F_(1/2) (left), R_n R_n' dx = F_(n-1/2) - Q (right); (M) at the end
  midpoint takes the end node's kinetic energy from the given flux,
  K_end = (Q / R_end^2)^2 / 2, in place of the extrapolated velocity's.

Why the flux's K_end: with the extrapolation 1.5 v_0 - 0.5 v_1 at a flux end, the
frozen spectrum about a steady flow has growing grid-scale modes (the thoracic aorta at
n = 100, about its peak flow: growth rate 0.039 in model time; the elastic run's
odd-even part grew 3.7 times a cycle), and elastic scenes found no periodic state; with
K_end from Q every mode there decays (rate -0.0025 and below; ``docs/layouts.md``, "The
flux end's kinetic energy").
"""

from __future__ import annotations

import numpy as np

from .staggered import StaggeredDAE, StaggeredLayout


class StaggeredTubeLayout(StaggeredLayout):
    """u at the midpoints, R and p at the inner nodes, R at the end nodes as well."""

    NODE_FIELDS = ("R", "p")
    END_FIELDS = ("R",)


class StaggeredTubeDAE(StaggeredDAE):
    """F(t, y, y') = 0 of the tube law on the staggered grid (see the module)."""

    layout_class = StaggeredTubeLayout
    rest_pressure_of_p_ref = True

    def __init__(self, physics, grid, ends) -> None:
        super().__init__(physics, grid, ends)
        # An end radius is differential where R' enters its row: the law with gamma > 0,
        # or the half cell's mass balance at a flux end.
        flux_sides = {side for side, _, _, _ in self._flux}
        for side in (0, 1):
            self.differential[self.end_radius_slot(side)] = (
                side in flux_sides or self.wall.viscous)
        self.algebraic_idx = np.flatnonzero(~self.differential)

    def _load(self, t: float, y: np.ndarray, yp: np.ndarray) -> np.ndarray:
        R, Rt = self._R, self._Rt
        R[0], R[-1] = y[0], y[-1]
        R[1:-1] = y[2:-1:3]
        Rt[0], Rt[-1] = yp[0], yp[-1]
        Rt[1:-1] = yp[2:-1:3]
        self._p[1:-1] = y[3::3]
        self._p[0], self._p[-1] = self._p_ends
        return self._load_velocity(y[1::3])

    def _core_residual(self, t, y, yp, out=None):
        if out is None:
            out = np.empty(self.size)
        v = self._load(t, y, yp)
        R, p, Rt, ub = self._R, self._p, self._Rt, self._ubar
        Rbar = 0.5 * (R[1:] + R[:-1])
        law_p = self.wall.pressure(R, Rt, self.inv_R_u_nodes)
        out[1::3] = self._momentum(yp[1::3], v, ub, p, Rbar)
        out[2:-1:3] = self._continuity(yp[2:-1:3], v, Rbar, R[1:-1])
        out[3::3] = law_p[1:-1] - p[1:-1]
        out[0] = law_p[0] - p[0]
        out[-1] = law_p[-1] - p[-1]
        return out

    def _jacobian_terms(self, t, y, yp) -> list:
        v = self._load(t, y, yp)
        dp_dR, dp_dRt = self.wall.pressure_derivatives(self.inv_R_u_nodes)
        dRt = np.broadcast_to(dp_dRt, dp_dR.shape)
        terms = []
        for eq, where, k in (("P", "inner", slice(1, -1)), ("E", "ends", [0, -1])):
            terms.extend([
                ("y", eq, where, "R", 0, dp_dR[k]),
                ("yp", eq, where, "R", 0, dRt[k]),
                ("y", eq, where, "p", 0, -1.0),
            ])
        self._fluid_terms(terms, v, self._ubar.copy(), self._R)
        return terms

    # ------------------------------------------------------------ a flux end
    def _flux_places(self, side: int) -> tuple[int, int, int, float]:
        """(R_end's place, R's place at the inner neighbour, the end midpoint's velocity's
        place, the sign of the half cell's outflow F - Q)."""
        lay = self.layout
        node, inner, mid, sign = (0, 1, 0, 1.0) if side == 0 else \
            (self.n, self.n - 1, self.n - 1, -1.0)
        return (int(lay.index("R", [node])[0]), int(lay.index("R", [inner])[0]),
                int(lay.index("u", [mid])[0]), sign)

    def _next_velocity_place(self, side: int) -> int:
        """The place of the velocity at the midpoint next to the end midpoint."""
        return int(self.layout.index("u", [1 if side == 0 else self.n - 2])[0])

    def _flux_row(self, side: int) -> int:
        # The end law moves to the end pressure's row; R_end's row takes the half cell.
        return self.end_radius_slot(side)

    def _flux_residual(self, t, y, yp, out, side, Q, Q_t) -> None:
        """A flux Q at the end: the end half cell's mass balance (``docs/model.md``)."""
        R_at, Ri_at, v_at, sign = self._flux_places(side)
        p_at = self.end_pressure_slot(side)
        out[p_at] = out[R_at]
        Rend = y[R_at]
        Rbar = 0.5 * (Rend + y[Ri_at])
        out[R_at] = yp[R_at] + sign * (Rbar * Rbar * y[v_at] - Q) / (Rend * self.dx)
        # (M) of the end midpoint: K_end of the flux for the extrapolated one, which the
        # core residual used (it enters (M) as -K_0 / dx on the left, +K_n / dx on the right).
        u_ex = 1.5 * y[v_at] - 0.5 * y[self._next_velocity_place(side)]
        u_Q = Q / (Rend * Rend)
        out[v_at] += sign * 0.5 * (u_ex * u_ex - u_Q * u_Q) / self.dx

    def _flux_terms(self, t, y, yp, side, Q, Q_t) -> list:
        R_at, Ri_at, v_at, sign = self._flux_places(side)
        Rend, v = y[R_at], y[v_at]
        Rbar = 0.5 * (Rend + y[Ri_at])
        c = sign / (Rend * self.dx)
        G = Rbar * Rbar * v - Q
        row, v_row = np.array([R_at]), np.array([v_at])
        # K_end of the flux in (M): its derivative in R_end, less the extrapolated
        # velocity's in the two velocities it weighs (the core's terms of K_end).
        v_in = self._next_velocity_place(side)
        u_ex = 1.5 * v - 0.5 * y[v_in]
        u_Q = Q / (Rend * Rend)

        def col(at):
            return np.array([at])

        return [
            ("yp", None, row, col(R_at), None, np.array([1.0])),
            ("y", None, row, col(R_at), None, np.array([c * Rbar * v - c * G / Rend])),
            ("y", None, row, col(Ri_at), None, np.array([c * Rbar * v])),
            ("y", None, row, col(v_at), None, np.array([c * Rbar * Rbar])),
            ("y", None, v_row, col(R_at), None,
             np.array([sign * 2.0 * u_Q * u_Q / (Rend * self.dx)])),
            ("y", None, v_row, col(v_at), None, np.array([sign * 1.5 * u_ex / self.dx])),
            ("y", None, v_row, col(v_in), None, np.array([-sign * 0.5 * u_ex / self.dx])),
        ]
