"""Independent reference: the steady membrane as a two-point BVP of the continuous equations.

Used to check the discretisation (tests, ``validation/steady_states.py``); it
shares only the wall law with the model.

Steady, inviscid, with a constant flux Q = R^2 u through the tube (Q = 0 is the
static membrane under uniform p_ref).  Bernoulli along the tube gives
p(x) = p_ref + (Q^2 / 2)(1 - 1 / R^4) (R = 1 at both ends).  The unknowns are
R, a = R', S, b = S' on [0, L], with R(0) = R(L) = 1, S(0) = 0, S(L) = L_u:

    (P)  R'' = (1 + a^2) T2 / (R T1) - p (1 + a^2)^(3/2) / T1
    (X)  T1' = -a (T1 - T2) / R,  T1' = dT1/dl1 l1' + dT1/dl2 a / R_u,
         l1' = a R'' / (s b) - s b' / b^2,  s = sqrt(1 + a^2)

solved by scipy.integrate.solve_bvp.  Nothing here uses the grid, the
residual or the Jacobian of artery_dae; only the wall law (tested on its own
against the strain energy).
"""

from __future__ import annotations

import numpy as np

from artery_dae.params import PhysicalParameters


def static_membrane(physics: PhysicalParameters, Q: float = 0.0, tol: float = 1e-8):
    """Solve the steady membrane BVP of the continuous equations.

    Parameters
    ----------
    physics : PhysicalParameters
        Wall and tube; the fluid is taken inviscid.
    Q : float
        Flux R^2 u through the tube (0: the static membrane under p_ref).
    tol : float
        Tolerance of scipy.integrate.solve_bvp.

    Returns
    -------
    scipy's BVP result: ``.sol(x)`` gives (R, R', S, S') at x.

    Raises
    ------
    RuntimeError
        If solve_bvp does not converge.
    """
    # scipy.integrate is imported here, not at the top: the run's start-up (the CLI, the
    # trapezoid's step check via uniform_inflation) must not pay for it.
    from scipy.integrate import solve_bvp

    ph = physics
    wall = ph.wall_law

    def rhs(x, z):
        R, a, S, b = z
        s = np.sqrt(1.0 + a * a)
        l1 = s / b
        w = wall.tensions_and_derivatives(l1, R / ph.R_u)
        p = ph.p_ref + 0.5 * Q * Q * (1.0 - R**-4)
        Rpp = (1.0 + a * a) * w.T2e / (R * w.T1e) - p * s**3 / w.T1e
        T1p = -a * (w.T1e - w.T2e) / R
        bp = (w.dT1e_dlambda1 * a * Rpp / (s * b) + w.dT1e_dlambda2 * a / ph.R_u - T1p) \
            * b * b / (s * w.dT1e_dlambda1)
        return np.vstack([a, Rpp, b, bp])

    def bc(za, zb):
        return np.array([za[0] - 1.0, zb[0] - 1.0, za[2], zb[2] - ph.L_u])

    x = np.linspace(0.0, ph.L, 401)
    # Start from the uniform inflation R* with T2e(1, R*) / R* = p_ref (a
    # plateau) joined to the clamped ends over a short layer.
    Rs = uniform_inflation(ph)
    layer = 1.0 - np.exp(-x / 0.05) - np.exp(-(ph.L - x) / 0.05)
    R = 1.0 + (Rs - 1.0) * np.clip(layer, 0.0, 1.0)
    z0 = np.vstack([R, np.gradient(R, x), x * ph.L_u / ph.L, np.full_like(x, ph.L_u / ph.L)])
    res = solve_bvp(rhs, bc, x, z0, tol=tol, max_nodes=200000)
    if not res.success:
        raise RuntimeError(f"reference BVP failed: {res.message}")
    return res


def uniform_inflation(ph: PhysicalParameters) -> float:
    """Radius of a long tube at lambda1 = 1 under p_ref: T2e(1, R/R_u) / R = p_ref."""
    # Imported here for the start-up time of ``artery-dae --help`` and ``import artery_dae``
    # (scipy.optimize takes about 0.1 s); a run loads it anyway (scikit-sundae, the summary).
    from scipy.optimize import brentq

    wall = ph.wall_law

    def f(R):
        return wall.tensions_and_derivatives(1.0, R / ph.R_u).T2e / R - ph.p_ref

    return brentq(f, ph.R_u * (1.0 + 1e-9), ph.R_u * 3.0)
