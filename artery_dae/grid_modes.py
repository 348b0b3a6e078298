"""Growing grid-scale modes of a layout's model: its whole linear spectrum about the
static state.

The dense generalized eigenproblem (dF/dy + s dF/dy') v = 0 about the static state under
uniform p_ref (:func:`static_state`, which :mod:`artery_dae.modes` uses too;
``validation/spectrum.py`` takes :func:`finite_modes`): a mode grows when Re(s) > 0, and
is grid scale when more than half of the sine-transform energy of its R component is in
the upper half of the wavenumbers (:func:`grid_scale_fraction`). The targeted run's
layout competition (:mod:`artery_dae.targeted`) leaves out a layout whose
discretisation grows for the case's wall (measured, staggered4 on the uniform grid of
n = 32: +83 at c = 100, gamma = 0, +65 at gamma = 0.1, +15 at 0.3, none at gamma >= 0.5
or c = 20; on its graded grid none on c 5..1000, gamma 0..8; docs/layouts.md). About
0.2 s at n = 32. Light on purpose (numpy only, no eigen-solver module):
:mod:`artery_dae.targeted` imports it at the command line's start-up.
"""

from __future__ import annotations

import numpy as np

from .ends import EndPressures
from .layouts import make_model
from .params import GridParameters, PhysicalParameters
from .problem import steady_state

#: A growth rate Re(s) above this grows (the undamped spectrum's round-off is ~1e-10 at
#: n = 32; it grows with max |s|: up to 1e-7 at n = 100 and 7e-7 at n = 200 on
#: staggered4's graded grid, docs/layouts.md "Spectrum over gamma and c").
GROWING = 1e-6


def static_state(physics: PhysicalParameters, grid: GridParameters):
    """The model under uniform p_ref and its static steady state (u = 0)."""
    pressures = EndPressures(physics.p_ref, physics.p_ref)
    # Friction on only to make the steady Newton problem regular in u (u = 0
    # either way); the modes are those of the run's own (inviscid) physics.
    _, y = steady_state(physics.replace(Re=1.0), grid, pressures)
    return make_model(physics, grid, pressures), y


def grid_scale_fraction(v: np.ndarray) -> float:
    """Energy fraction of v (inner nodes, Dirichlet ends) in the upper half of the
    wavenumbers: its sine transform (DST-I, by the FFT of the odd extension)."""
    m = v.size
    odd = np.concatenate([[0.0], v, [0.0], -v[::-1]])
    c = np.abs(np.fft.fft(odd)[1:m + 1]) ** 2
    total = c.sum()
    return float(c[m // 2:].sum() / total) if total > 0 else 0.0


def finite_modes(model, y: np.ndarray, sigma: float = 0.5,
                 yp: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Every finite eigenvalue s, and its eigenvector (a column), of ``model`` about ``y``.

    The eigenvalues mu of (A + sigma B)^-1 B (A = dF/dy, B = dF/dy', dense, at (y, yp);
    yp = 0 by default, a steady state), s = sigma - 1/mu; the algebraic components give
    mu = 0 and drop out. A ``yp`` other than 0 gives the frozen spectrum about a state that
    is not steady for the model (a run's consistent start).
    """
    yp = np.zeros(model.size) if yp is None else yp
    J_y, J_yp = model.jacobian_values(0.0, y, yp)
    A, B = model.to_dense(J_y), model.to_dense(J_yp)
    mu, V = np.linalg.eig(np.linalg.solve(A + sigma * B, B))
    finite = np.abs(mu) > 1e-13 * np.abs(mu).max()
    return sigma - 1.0 / mu[finite], V[:, finite]


def growth_rate(model, y: np.ndarray, yp: np.ndarray | None = None) -> float:
    """The largest Re(s) of the frozen linear spectrum of ``model`` about (y, yp)
    (:func:`finite_modes`; -inf when it has no finite mode)."""
    s, _ = finite_modes(model, y, yp=yp)
    return float(s.real.max()) if s.size else -np.inf


def growing_grid_modes(layout: str, physics: PhysicalParameters, n: int = 32) -> float:
    """The largest growth rate Re(s) of the grid-scale modes of ``layout``'s model on n
    cells about the static state of ``physics`` (-inf when it has none).

    Raises
    ------
    ValueError
        A layout or n that :class:`~artery_dae.params.GridParameters` refuses, or physics
        the layout's model does not take.
    InitialStateError
        No static state.
    """
    model, s, V = _static_modes(layout, physics, n)
    R_idx = model.layout.indices("R")
    return max((float(s[j].real) for j in range(s.size)
                if grid_scale_fraction(V[R_idx, j]) > 0.5), default=-np.inf)


def largest_growth_rate(layout: str, physics: PhysicalParameters, n: int = 32) -> float:
    """The largest growth rate Re(s) over every finite mode of ``layout``'s model on n
    cells about the static state of ``physics``, grid-scale or not (the continuum's modes
    about it decay or, at gamma = 0, are neutral: a rate above :data:`GROWING` is the
    discretisation's).

    Raises
    ------
    ValueError, InitialStateError
        As :func:`growing_grid_modes`.
    """
    model, y = static_state(physics, GridParameters(n=n, layout=layout))
    return growth_rate(model, y)


def _static_modes(layout: str, physics: PhysicalParameters, n: int):
    """(model, s, V): ``layout``'s model on n cells and its finite modes about the static
    state of ``physics``."""
    model, y = static_state(physics, GridParameters(n=n, layout=layout))
    s, V = finite_modes(model, y)
    return model, s, V
