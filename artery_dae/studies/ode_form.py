"""The semi-discrete model as an ODE x' = f(t, x), for scipy.integrate.solve_ivp.

This is the form a Python user would reach for instead of a DAE solver. The
state x is the differential part of y: u, R, and S (gamma > 0 only; with
gamma = 0, S is algebraic and there is no ODE form of this kind). F(t, y, y')
is affine in z = (x', p) jointly: y' enters linearly, and p enters only
through p_x in (M) and -p in (P), with constant coefficients. So, given x,

    F(t, y(x, p), y'(x', 0)) = A(x) z + b(t, x) = 0

is one banded linear solve for z (A: the columns of dF/dy' for the
differential components and of dF/dy for p; b = F at z = 0).

The Jacobian df/dx is, by implicit differentiation,
-A^-1 dF/dx restricted to the x' rows. It is **not sparse**: the viscous
axial equilibrium couples S_t along the whole tube (a tridiagonal system
for S_t), so the inverse fills in (56 % of the entries are non-zero at
n = 20). A ``jac_sparsity`` pattern therefore cannot help solve_ivp.
:meth:`OdeForm.jac` gives it the exact dense Jacobian instead, from the
analytic DAE Jacobians, which is the most favourable set-up for the peer.
"""

from __future__ import annotations

import numpy as np
import scipy.linalg as sl

from ..problem import Problem


class OdeForm:
    """x' = f(t, x) for a problem with gamma > 0.

    Attributes
    ----------
    x0 : array
        Initial state (the differential components of ``problem.y0``).
    rhs_evals, jac_evals : int
        Counters.
    """

    def __init__(self, problem: Problem) -> None:
        model = problem.model
        if problem.physics.gamma == 0.0:
            raise ValueError("gamma = 0.0 has no ODE form in u, R, S; admissible: gamma > 0")
        self.model = model
        self.diff = model.differential
        self.xi = np.flatnonzero(self.diff)
        self.x0 = problem.y0[self.xi].copy()
        self._zero = np.zeros(model.size)
        self._mixed_cols = self.diff[model.cols]
        self.rhs_evals = 0
        self.jac_evals = 0

    def _solve(self, t: float, x: np.ndarray):
        m = self.model
        y = np.zeros(m.size)
        y[self.xi] = x
        J_y, J_yp = m.jacobian_values(t, y, self._zero)
        A = m.to_banded(np.where(self._mixed_cols, J_yp, J_y))
        b = m.residual(t, y, self._zero)
        z = sl.solve_banded((m.lband, m.uband), A, -b, overwrite_ab=False, check_finite=False)
        return y, z, A

    def state(self, t: float, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The full (y, y') of the DAE at (t, x)."""
        y, z, _ = self._solve(t, x)
        y[~self.diff] = z[~self.diff]
        yp = np.where(self.diff, z, 0.0)
        return y, yp

    def f(self, t: float, x: np.ndarray) -> np.ndarray:
        """x' (one banded solve)."""
        self.rhs_evals += 1
        _, z, _ = self._solve(t, x)
        return z[self.xi]

    def jac(self, t: float, x: np.ndarray) -> np.ndarray:
        """df/dx, dense: -A^-1 dF/dx at the consistent (y, y'), x' rows."""
        self.jac_evals += 1
        m = self.model
        y, yp = self.state(t, x)
        J_y, J_yp = m.jacobian_values(t, y, yp)
        A = m.to_banded(np.where(self._mixed_cols, J_yp, J_y))
        dF_dx = m.to_csc(J_y)[:, self.xi].toarray()
        dz = sl.solve_banded((m.lband, m.uband), A, -dF_dx, check_finite=False)
        return dz[self.xi]

    def radius(self, t: np.ndarray, X: np.ndarray) -> np.ndarray:
        """R at the nodes, shape (len(t), n+1), from solve_ivp's states X (shape (dim, len(t)))."""
        m = self.model
        return np.array([m.fields(tk, self.state(tk, x)[0])["R"]
                         for tk, x in zip(t, X.T, strict=True)])
