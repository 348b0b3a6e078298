"""The width of the clamped-end layers of the static membrane, from the linearisation of (P).

Next to a clamped end the static membrane under p_ref departs from the uniform inflation
R* (T2e(1, R*/R_u) / R* = p_ref) over a layer: R_x falls by e over a width delta. With
lambda1 = 1 and small slopes, (P) is T1 R'' = T2e / R - p_ref, and linearised about R*

    T1e R'' = (d(T2e / R)/dR)(R - R*),   d(T2e / R)/dR = dT2e/dlambda2 / (R_u R*) - T2e / R*^2,

so R - R* ~ exp(-x / delta) with

    delta = sqrt(T1e / (d(T2e / R)/dR))     (at lambda1 = 1, lambda2 = R* / R_u).

On the paper's wall it is 0.077 at c = 5, 0.029 at c = 50 and 0.0065 at c = 1000, roughly
0.2 c^(-1/2); the e-folding of R_x from x = 0 in the BVP of the continuous equations
(:func:`artery_dae.reference.static_membrane`) is 0.099, 0.035 and 0.007: the
linearisation leaves out the axial stretch's coupling and is 8 to 23 % short.  The
fourth-order layout needs its end cells to be a few delta at most (its linear modes grow
on coarser ends: :attr:`artery_dae.layouts.staggered4.Staggered4DAE.max_end_cell`).
"""

from __future__ import annotations

import math

from ..reference import uniform_inflation


def clamp_layer_width(physics) -> float:
    """delta of the module docstring (units of the tube's length, nondimensional).

    Parameters
    ----------
    physics : PhysicalParameters
        The wall law (``physics.wall_law``), R_u and p_ref.

    Returns
    -------
    float
        delta > 0, or inf when the linearisation has no decaying solution (T2e / R not
        increasing in R at the inflation, or T1e <= 0): no layer to resolve.
    """
    try:
        R = uniform_inflation(physics)
    except ValueError:
        # No inflation in (R_u, 3 R_u] under p_ref (p_ref <= 0 or a very soft wall):
        # linearise about the undeformed tube instead.
        R = physics.R_u
    w = physics.wall_law.tensions_and_derivatives(1.0, R / physics.R_u)
    stiffness = float(w.dT2e_dlambda2) / (physics.R_u * R) - float(w.T2e) / R**2
    T1 = float(w.T1e)
    if not (stiffness > 0.0 and T1 > 0.0):
        return math.inf
    return math.sqrt(T1 / stiffness)
