"""Linear modes of the semi-discrete model about its static steady state.

Perturbations y = y* + v e^(s t) of a steady state y* (F(y*, 0) = 0) satisfy,
to first order,

    (dF/dy + s dF/dy') v = 0,

a generalized eigenproblem in the two Jacobians the solvers already use. An
eigenvalue s = -alpha + i 2 pi St is a mode of frequency St (the paper's
Strouhal number, oscillations per unit time) and decay rate alpha (amplitude
~ e^(-alpha t)). The algebraic components make dF/dy' singular: those
eigenvalues are infinite and never appear.

The steady state is the static membrane under uniform p_ref (u = 0). The
relaxation runs end with a small flux Q (about 0.065 at c = 50), which changes
these frequencies only by O((u / wave speed)^2), about 1e-5 (see
docs/model.md). Only the lowest part of the spectrum is computed, by
shift-invert Arnoldi on K = (A + sigma B)^-1 B (A = dF/dy, B = dF/dy'): an
eigenvalue mu of K gives s = sigma - 1/mu, so the modes nearest the shift
come first. Cost and memory are O(nnz) per iteration, so it works at any n.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import scipy.sparse.linalg as spla

# Re-exported: the continuum's dispersion moved to a light module of its own.
from .dispersion import continuum_dispersion, natural_frequency_estimate  # noqa: F401

# Re-exported: the static state and the grid-scale share are the light module's.
from .grid_modes import grid_scale_fraction, static_state  # noqa: F401
from .params import (
    GridParameters,
    PhysicalParameters,
    check_instance,
    check_int,
    check_range,
)

#: A mode whose R part is below this fraction of its largest component leaves R at rest.
R_AT_REST = 1e-8


@dataclass(frozen=True)
class Mode:
    """One linear mode.

    Attributes
    ----------
    s : complex
        Eigenvalue: the perturbation grows like e^(s t).
    St : float
        Frequency Im(s) / (2 pi), oscillations per unit time (>= 0).
    decay_rate : float
        -Re(s), 1/time; the amplitude decays like e^(-decay_rate t).
    R_mid_weight : float
        |v_R(L/2)| / max_x |v_R|: 0 for a mode antisymmetric about L/2,
        which R(1, t) cannot see, and for a mode that leaves R at rest (its
        R part below :data:`R_AT_REST` of its largest component: the uniform
        through-flow, St = 0).
    R_shape : np.ndarray
        |v_R| at the nodes (boundary zeros included), normalised to max 1;
        zeros for a mode that leaves R at rest. Not shown by ``repr``.
    grid_scale : float
        Fraction of the energy of v_R in the upper half of the grid's
        wavenumbers (sine transform over the inner nodes): near 0 for a
        physical mode, large for the two-cell (odd-even) modes of the layout.
    """

    s: complex
    St: float
    decay_rate: float
    R_mid_weight: float
    R_shape: np.ndarray = field(repr=False)
    grid_scale: float

    @property
    def oscillatory(self) -> bool:
        """Underdamped: the frequency exceeds the decay rate (2 pi St > decay_rate)."""
        return 2.0 * np.pi * self.St > abs(self.decay_rate)

    def to_dict(self) -> dict:
        return {"St": self.St, "decay_rate": self.decay_rate, "s_real": self.s.real,
                "s_imag": self.s.imag, "R_mid_weight": self.R_mid_weight,
                "grid_scale": self.grid_scale, "oscillatory": self.oscillatory}


def linear_modes(
    physics: PhysicalParameters | None = None,
    grid: GridParameters | None = None,
    *,
    k: int = 24,
    sigma: float = 0.5,
) -> list[Mode]:
    """The k eigenvalues nearest ``sigma`` (the lowest part of the spectrum).

    Parameters
    ----------
    physics, grid :
        Defaults as in :func:`artery_dae.simulate`.
    k : int
        Number of modes computed, 2..200 (complex pairs are returned once,
        with St >= 0, so fewer may be returned).
    sigma : float
        Real shift, > 0 (s = 0 is an exact eigenvalue: the uniform-flux mode
        of the inviscid fluid, so A itself is singular).

    Returns
    -------
    list of Mode, sorted by frequency St.

    Raises
    ------
    ValueError
        Arguments of the wrong type, k or sigma out of range.
    InitialStateError
        The static state was not found.
    """
    physics = check_instance("physics", physics, PhysicalParameters) or PhysicalParameters()
    grid = check_instance("grid", grid, GridParameters) or GridParameters()
    k = check_int("k", k, 2, 200)
    sigma = check_range("sigma", sigma, 0.0, low_open=True)
    model, y = static_state(physics, grid)
    zero = np.zeros(model.size)
    J_y, J_yp = model.jacobian_values(0.0, y, zero)
    A = model.to_csc(J_y)
    B = model.to_csc(J_yp)
    lu = spla.splu((A + sigma * B).tocsc())
    K = spla.LinearOperator(A.shape, matvec=lambda v: lu.solve(B @ v), dtype=float)
    k = min(k, model.size - 2)
    # A fixed start vector: ARPACK's random one made identical calls differ in round-off.
    v0 = np.random.default_rng(0).standard_normal(model.size)
    mu, V = spla.eigs(K, k=k, which="LM", tol=1e-12, maxiter=10000, v0=v0)
    s = sigma - 1.0 / mu
    modes = []
    for j in np.flatnonzero(s.imag >= -1e-9 * np.abs(s)):
        v_R = V[model.layout.indices("R"), j]
        R = np.zeros(grid.n + 1)
        R[1:-1] = np.abs(v_R)
        R_max = R.max()
        # A mode that leaves R at rest (the uniform through-flow, St = 0) has only
        # round-off in v_R: its normalised shape would be noise, different at each call.
        at_rest = R_max <= R_AT_REST * np.abs(V[:, j]).max()
        shape = np.zeros_like(R) if at_rest else R / R_max
        modes.append(Mode(
            s=complex(s[j]), St=float(abs(s[j].imag)) / (2.0 * np.pi),
            decay_rate=float(-s[j].real), R_mid_weight=float(shape[grid.n // 2]),
            R_shape=shape, grid_scale=0.0 if at_rest else grid_scale_fraction(v_R),
        ))
    return sorted(modes, key=lambda m: m.St)


def lowest_oscillatory_mode(
    modes: list[Mode], visible_at_mid: bool = True, max_grid_scale: float = 0.1
) -> Mode:
    """The lowest-frequency underdamped physical mode.

    ``visible_at_mid`` keeps modes with R_mid_weight > 0.1: the paper's St*
    is measured on R(1, t), which an antisymmetric mode leaves at rest.
    Modes with more than ``max_grid_scale`` of their energy at grid scale are
    the spurious two-cell modes of the layout (almost undamped; on coarse
    grids some lie below the physical mode) and are skipped.
    """
    for m in modes:
        if (m.oscillatory and m.St > 0.0 and m.grid_scale <= max_grid_scale
                and (not visible_at_mid or m.R_mid_weight > 0.1)):
            return m
    raise ValueError("no oscillatory mode among the computed ones; admissible: raise k")
