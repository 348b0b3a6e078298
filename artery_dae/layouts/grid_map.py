"""A graded grid: the nodes of a smooth map of the uniform one, finer next to the clamped ends.

The clamped ends of the membrane hold boundary layers (the static membrane's R_x falls by
e over delta, about 0.1 at c = 5, 0.035 at c = 50, 0.007 at c = 1000; docs/layouts.md).
A wide fourth-order closure stencil that spans several delta is not in its asymptotic
range: the observed orders overshoot and fall, and at small gamma on stiff walls the
linear modes grow (the fourth-order layout on the uniform grid). The map

    x(xi) = xi - alpha L / (2 pi) sin(2 pi xi / L),     0 <= alpha < 1,

of the uniform xi_i = i L / n gives spacings x'(xi) dxi = (1 - alpha cos(2 pi xi / L)) dxi:
(1 - alpha) dxi at the ends, (1 + alpha) dxi at x = L / 2. It is smooth (every derivative
bounded), odd about L / 2 (x(L / 2) = L / 2 is a node for even n), and nested: the nodes
of n cells are every second node of 2 n, so grids compare node by node as on the uniform
grid. A stencil's weights are taken on the mapped positions themselves (Lagrange), so each
keeps its truncation order; the map only keeps the layer resolved.
"""

from __future__ import annotations

import numpy as np


def check_stretch(alpha: float) -> float:
    """``alpha`` as a float in [0, 1) (the map must stay monotone).

    Raises
    ------
    ValueError
        ``alpha`` not a real number in [0, 1).
    """
    try:
        a = float(alpha)
    except (TypeError, ValueError):
        raise ValueError(f"stretch = {alpha!r} is not a number; admissible: [0, 1)") from None
    if not 0.0 <= a < 1.0:
        raise ValueError(f"stretch = {alpha!r} is out of range; admissible: [0, 1)")
    return a


def stretched_nodes(n: int, L: float, alpha: float) -> np.ndarray:
    """The n + 1 nodes x(xi_i), xi_i = i L / n, of the map of the module docstring.

    Parameters
    ----------
    n : int
        Number of cells.
    L : float
        Tube length (nondimensional).
    alpha : float
        The stretch, in [0, 1); 0 is the uniform grid.

    Returns
    -------
    array, shape (n + 1,)
        Increasing, x_0 = 0 and x_n = L exactly.
    """
    a = check_stretch(alpha)
    xi = np.linspace(0.0, L, n + 1)
    if a == 0.0:
        return xi
    x = _mapped(xi, L, a)
    x[0], x[-1] = 0.0, L
    return x


def _mapped(xi, L: float, a: float):
    """x(xi) of the module docstring."""
    return xi - a * L / (2.0 * np.pi) * np.sin(2.0 * np.pi * xi / L)


def end_cell(n: int, L: float, alpha: float) -> float:
    """The width x_1 - x_0 of the first (and, by symmetry, the last) cell of n."""
    return float(_mapped(L / n, L, check_stretch(alpha)))


def smallest_even_n(L: float, alpha: float, width: float, n_from: int = 2) -> int:
    """The smallest even n >= ``n_from`` whose end cell is at most ``width``.

    The end cell falls with n and is at least (1 - alpha) L / n (x' >= 1 - alpha), so the
    search starts from that bound.
    """
    a = check_stretch(alpha)
    n = max(int(n_from), int(np.ceil((1.0 - a) * L / width)))
    n += n % 2
    while end_cell(n, L, a) > width:
        n += 2
    return n
