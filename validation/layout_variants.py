"""The staggered layout's study variants: other placements of the hoop tension T2.

The staggered layout (:class:`artery_dae.layouts.StaggeredDAE`) evaluates
the elastic part of T2 as the mean of its two midpoint values and the
viscous part gamma (lambda2_t + lambda1_t / 2) at the node.  The layout study
(``docs/layouts.md``, "Choosing the second layout, by measurement") measured
the two other placements, which live here, out of the library:

- :class:`VelocityAtMidpointsOnly` ("u-mid"): all of T2 averaged from the
  midpoints, as in the paper's layout; only u moved to the midpoints.
- :class:`WholeT2AtNodes` ("T2-nodes"): all of T2 at the node, its elastic
  part at lambda2 = R_i / R_u and the mean of the two midpoint lambda1
  (mirroring T1, which sees the mean of the nodal lambda2: the cross
  couplings stay transposes of each other).

Both override only the public hook of ``StaggeredDAE``,
:meth:`~artery_dae.layouts.StaggeredDAE.hoop_tension` (the residual) and
:meth:`~artery_dae.layouts.StaggeredDAE.hoop_tension_terms` (its Jacobian
terms).  :data:`VARIANTS` names every model class of the study.

Used by ``validation/spectrum.py`` and ``validation/layouts.py``; the
Jacobians are tested against finite differences in ``tests/test_jacobian.py``.
"""

from __future__ import annotations

import numpy as np

from artery_dae.layouts import PaperDAE, StaggeredDAE
from artery_dae.layouts.tensions import TensionDerivatives, midpoint_chain
from artery_dae.model import SemiDiscreteDAE


class VelocityAtMidpointsOnly(StaggeredDAE):
    """The staggered layout with all of T2 (2.3) averaged from the midpoints ("u-mid")."""

    def hoop_tension(
        self,
        lambda1: np.ndarray,
        T2e: np.ndarray,
        R: np.ndarray,
        R_t: np.ndarray,
        lambda1_t: np.ndarray | None = None,
        lambda2_t: np.ndarray | None = None,
    ) -> np.ndarray:
        """T2 at the inner nodes: the mean of the two midpoint values, viscous part included.

        See :meth:`StaggeredDAE.hoop_tension` for the parameters.
        """
        T2 = 0.5 * (T2e[1:] + T2e[:-1])
        if lambda1_t is not None:
            T2v = self.wall.viscous_T2(lambda1_t, lambda2_t)
            T2 += 0.5 * (T2v[1:] + T2v[:-1])
        return T2

    def hoop_tension_terms(
        self,
        terms: list,
        mid: TensionDerivatives,
        R: np.ndarray,
        R_t: np.ndarray,
        sensitivity: dict[str, np.ndarray],
    ) -> np.ndarray:
        """The Jacobian terms of the averaged T2; see :meth:`StaggeredDAE.hoop_tension_terms`."""
        viscous = self.wall.viscous
        dx = self.dx
        T2 = 0.5 * (mid.T2e[1:] + mid.T2e[:-1])
        if viscous:
            T2v = mid.T2 - mid.T2e
            T2 += 0.5 * (T2v[1:] + T2v[:-1])
        for eq, g2 in sensitivity.items():
            midpoint_chain(terms, eq, "y", 0.5 * g2, 0.5 * g2, mid.dT2, dx)
            if viscous:
                midpoint_chain(terms, eq, "yp", 0.5 * g2, 0.5 * g2, mid.dT2t, dx)
        return T2


class WholeT2AtNodes(StaggeredDAE):
    """The staggered layout with all of T2 (2.3) at the nodes ("T2-nodes")."""

    def hoop_tension(
        self,
        lambda1: np.ndarray,
        T2e: np.ndarray,
        R: np.ndarray,
        R_t: np.ndarray,
        lambda1_t: np.ndarray | None = None,
        lambda2_t: np.ndarray | None = None,
    ) -> np.ndarray:
        """T2 at the inner nodes: lambda2 = R / R_u, lambda1 and lambda1_t the midpoint means.

        See :meth:`StaggeredDAE.hoop_tension` for the parameters.
        """
        wall = self.wall
        inv_R_u = 1.0 / self.physics.R_u
        _, T2 = wall.tensions(0.5 * (lambda1[1:] + lambda1[:-1]), R * inv_R_u)
        if lambda1_t is not None:
            T2 += wall.viscous_T2(0.5 * (lambda1_t[1:] + lambda1_t[:-1]), R_t * inv_R_u)
        return T2

    def hoop_tension_terms(
        self,
        terms: list,
        mid: TensionDerivatives,
        R: np.ndarray,
        R_t: np.ndarray,
        sensitivity: dict[str, np.ndarray],
    ) -> np.ndarray:
        """The Jacobian terms of the nodal T2; see :meth:`StaggeredDAE.hoop_tension_terms`."""
        wall = self.wall
        viscous = wall.viscous
        R_u = self.physics.R_u
        dx = self.dx
        wn = wall.tensions_and_derivatives(0.5 * (mid.l1[1:] + mid.l1[:-1]), R / R_u)
        T2 = wn.T2e.copy()
        if viscous:
            T2 += wall.viscous_T2(0.5 * (mid.l1t[1:] + mid.l1t[:-1]), R_t / R_u)
        for eq, g2 in sensitivity.items():
            # Elastic part: through lambda1 at the two midpoints and R at the node.
            half = 0.5 * g2
            k1 = half * wn.dT2e_dlambda1
            midpoint_chain(terms, eq, "y", k1, k1, mid.dl1, dx)
            terms.append(("y", eq, "inner", "R", 0, g2 * wn.dT2e_dlambda2 / R_u))
            if viscous:
                # Viscous part, as in StaggeredDAE: lambda1_t the midpoint mean.
                k21 = wall.dT2v_dlambda1t * half
                midpoint_chain(terms, eq, "y", k21, k21, mid.dl1t, dx)
                midpoint_chain(terms, eq, "yp", k21, k21, mid.dl1, dx)
                terms.append(("yp", eq, "inner", "R", 0, wall.dT2v_dlambda2t * g2 / R_u))
        return T2


#: The model classes of the layout study, by the names the study's tables use.
VARIANTS: dict[str, type[SemiDiscreteDAE]] = {
    "paper": PaperDAE,
    "staggered": StaggeredDAE,
    "u-mid": VelocityAtMidpointsOnly,
    "T2-nodes": WholeT2AtNodes,
}
