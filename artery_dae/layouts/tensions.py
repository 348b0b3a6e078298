"""The tensions (2.3) at a set of points and their derivatives by the chain rule.

Both layouts evaluate T1, T2 at the midpoints from the two neighbouring
nodes, as functions of a = R_x, b = S_x, r = mean R (the state) and of the
rates a_t, b_t, r_t (the viscous part), through the stretches and strain
rates (2.1)

    lambda1 = s / b,  s = sqrt(1 + a^2),  lambda2 = r / R_u,
    lambda1_t = a a_t / (b s) - s b_t / b^2,  lambda2_t = r_t / R_u.

The Jacobian code of each layout then carries these derivatives on to the
node unknowns (:func:`midpoint_chain` for an equation at the inner nodes).
The wall law (:mod:`artery_dae.walls`) gives the tensions and
their derivatives with respect to the stretches and the rates; nothing here
knows its constants.
"""

from __future__ import annotations

import numpy as np

from ..walls import WallLaw


class TensionDerivatives:
    """T1, T2 (2.3) with their partial derivatives at a set of points.

    Attributes
    ----------
    T1, T2 : arrays
        Viscoelastic tensions (2.3).
    T2e : array
        Elastic part of T2 (2.2).
    l1 : array
        lambda1 (2.1), the stretch the tensions were evaluated at.
    dT1, dT2 : dict of arrays
        Derivatives of T1, T2 with respect to the state, keyed "a" (R_x),
        "b" (S_x), "r" (mean R).
    dT2e : dict of arrays
        The same for the elastic part of T2.
    dT1t, dT2t : dict of arrays or None
        Derivatives of T1, T2 with respect to the rates a_t, b_t, r_t (keys
        "a", "b", "r"); None for an elastic wall (gamma = 0).
    l1t : array
        lambda1_t (zeros for an elastic wall).
    dl1, dl1t : dict of arrays
        Derivatives of lambda1 and of lambda1_t with respect to the state.
        (Those of lambda1_t with respect to the rates a_t, b_t are ``dl1``'s.)
    """

    __slots__ = ("T1", "T2", "T2e", "l1", "dT1", "dT2", "dT2e", "dT1t", "dT2t", "l1t", "dl1",
                 "dl1t")


def tension_derivatives(
    law: WallLaw,
    R_u: float | np.ndarray,
    a: np.ndarray,
    b: np.ndarray,
    s: np.ndarray,
    l1: np.ndarray,
    r: np.ndarray,
    at: np.ndarray,
    bt: np.ndarray,
    rt: np.ndarray,
) -> TensionDerivatives:
    """Viscoelastic tensions (2.3) and their derivatives at points with R_x = a, S_x = b, R = r.

    Parameters
    ----------
    law : WallLaw
        The wall law: elastic tensions (2.2) and the viscous part of (2.3).
    R_u : float or array
        Undeformed radius at the points (lambda2 = r / R_u).
    a, b, r : arrays
        R_x, S_x and R at the points.
    s, l1 : arrays
        sqrt(1 + a^2) and lambda1 = s / b (which the caller has already computed).
    at, bt, rt : arrays
        The rates of a, b, r (1/time); unused for an elastic wall.

    Returns
    -------
    TensionDerivatives
    """
    w = law.tensions_and_derivatives(l1, r / R_u)
    dl1_da = a / (b * s)
    dl1_db = -l1 / b
    out = TensionDerivatives()
    out.T1 = w.T1e.copy()
    out.T2 = w.T2e.copy()
    out.dT1 = {"a": w.dT1e_dlambda1 * dl1_da, "b": w.dT1e_dlambda1 * dl1_db,
               "r": w.dT1e_dlambda2 / R_u}
    out.dT2 = {"a": w.dT2e_dlambda1 * dl1_da, "b": w.dT2e_dlambda1 * dl1_db,
               "r": w.dT2e_dlambda2 / R_u}
    out.T2e = w.T2e
    out.l1 = l1
    out.dT2e = dict(out.dT2)
    out.dT1t = out.dT2t = None
    zero = np.zeros_like(a)
    out.dl1 = {"a": dl1_da, "b": dl1_db, "r": zero}
    out.l1t = zero
    out.dl1t = {"a": zero, "b": zero, "r": zero}
    if law.viscous:
        k11, k12 = law.dT1v_dlambda1t, law.dT1v_dlambda2t
        k21, k22 = law.dT2v_dlambda1t, law.dT2v_dlambda2t
        l1t = a * at / (b * s) - s * bt / (b * b)
        out.l1t = l1t
        law.add_viscous_tensions(out.T1, out.T2, l1t, rt / R_u)
        dl1t_da = at / (b * s**3) - a * bt / (s * b * b)
        dl1t_db = -a * at / (b * b * s) + 2.0 * s * bt / b**3
        out.dl1t = {"a": dl1t_da, "b": dl1t_db, "r": zero}
        out.dT1["a"] = out.dT1["a"] + k11 * dl1t_da
        out.dT1["b"] = out.dT1["b"] + k11 * dl1t_db
        out.dT2["a"] = out.dT2["a"] + k21 * dl1t_da
        out.dT2["b"] = out.dT2["b"] + k21 * dl1t_db
        # d l1t / d at = dl1_da and d l1t / d bt = dl1_db; d l2t / d rt = 1 / R_u.
        out.dT1t = {"a": k11 * dl1_da, "b": k11 * dl1_db, "r": zero + k12 / R_u}
        out.dT2t = {"a": k21 * dl1_da, "b": k21 * dl1_db, "r": zero + k22 / R_u}
    return out


def midpoint_chain(
    terms: list,
    eq: str,
    kind: str,
    gL: np.ndarray | float,
    gR: np.ndarray | float,
    d: dict[str, np.ndarray],
    dx: float,
) -> None:
    """Append the Jacobian terms of an equation at the inner nodes through a midpoint quantity.

    The equation ``eq`` at inner node i depends on a quantity Q evaluated at
    the n midpoints (a tension of (2.3), a stretch, a strain rate), at
    i - 1/2 with sensitivity gL and at i + 1/2 with sensitivity gR.  Q
    depends on a = R_x = (R_(j+1) - R_j) / dx, b = S_x and r = (R_j +
    R_(j+1)) / 2 at its midpoint (or on their rates), so the node equation
    depends on R and S at the nodes i - 1, i, i + 1.

    Parameters
    ----------
    terms : list
        The Jacobian terms (``SemiDiscreteDAE._jacobian_terms``' format);
        six terms are appended: R and S at offsets -1, 0, 1.
    eq : str
        The equation, "X" or "P" (3.5).
    kind : str
        "y" for dF/dy (Q's derivatives with respect to the state), "yp" for
        dF/dy' (with respect to the rates).
    gL, gR : arrays over the inner nodes (or floats)
        dF_eq / dQ at the midpoints i - 1/2 and i + 1/2.
    d : dict of arrays over the midpoints
        dQ / da, dQ / db, dQ / dr under the keys "a", "b", "r" (or the
        derivatives with respect to a_t, b_t, r_t for ``kind = "yp"``).
    dx : float
        Grid spacing.
    """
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
