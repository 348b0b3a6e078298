"""Banded LU and a globalised Newton method for F(z) = 0 with a banded Jacobian."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from scipy.linalg import lapack


class SingularMatrixError(ArithmeticError):
    """The banded iteration matrix is singular (LAPACK dgbtrf info > 0)."""


class BandedLU:
    """LU factorisation of a band matrix given in LAPACK storage ab[upper + i - j, j].

    The matrix is equilibrated first (rows, then columns, scaled by their
    largest entry, as LAPACK's dgbequ suggests): the rows of the model differ
    by up to 1e5 in size (the axial equilibrium carries c / dx^2, momentum
    1/dx), and equilibration lowers the condition number of the iteration
    matrix by about three orders of magnitude (7.7e9 to 3.5e6 at n = 200,
    cj = 1000), which is what limits the accuracy of a Newton correction.

    Parameters
    ----------
    ab : array, shape (lower + upper + 1, N)
    lower, upper : int
        Lower and upper bandwidths.
    """

    def __init__(self, ab: np.ndarray, lower: int, upper: int) -> None:
        N = ab.shape[1]
        a = np.abs(ab)
        row_max = np.zeros(N)
        for k in range(lower + upper + 1):
            shift = k - upper  # entry (k, j) is A[j + shift, j]
            lo, hi = max(0, -shift), min(N, N - shift)
            np.maximum(row_max[lo + shift:hi + shift], a[k, lo:hi],
                       out=row_max[lo + shift:hi + shift])
        if np.any(row_max == 0.0):
            i = int(np.flatnonzero(row_max == 0.0)[0])
            raise SingularMatrixError(f"band matrix is singular (row {i} is zero)")
        r = 1.0 / row_max
        # dgbtrf wants `lower` extra rows on top for the fill-in of pivoting.
        work = np.zeros((2 * lower + upper + 1, N), order="F")
        for k in range(lower + upper + 1):
            shift = k - upper
            lo, hi = max(0, -shift), min(N, N - shift)
            work[lower + k, lo:hi] = ab[k, lo:hi] * r[lo + shift:hi + shift]
        col_max = np.abs(work).max(axis=0)
        if np.any(col_max == 0.0):
            j = int(np.flatnonzero(col_max == 0.0)[0])
            raise SingularMatrixError(f"band matrix is singular (column {j} is zero)")
        c = 1.0 / col_max
        work *= c
        lu, piv, info = lapack.dgbtrf(work, lower, upper, overwrite_ab=1)
        if info > 0:
            raise SingularMatrixError(f"band matrix is singular (zero pivot at row {info - 1})")
        if info < 0:
            raise ValueError(f"dgbtrf: illegal argument {-info}")
        self._lu, self._piv, self._lower, self._upper = lu, piv, lower, upper
        self._r, self._c = r, c

    def solve(self, b: np.ndarray) -> np.ndarray:
        """x with A x = b."""
        x, info = lapack.dgbtrs(self._lu, self._lower, self._upper, self._r * b, self._piv)
        if info != 0:
            raise ValueError(f"dgbtrs: illegal argument {-info}")
        return self._c * x


@dataclass
class NewtonResult:
    """Outcome of :func:`newton`."""

    z: np.ndarray
    converged: bool
    iterations: int
    residual_norm: float
    backtracks: int
    message: str


def newton(
    fun: Callable[[np.ndarray], np.ndarray],
    jac_banded: Callable[[np.ndarray], np.ndarray],
    z0: np.ndarray,
    bands: tuple[int, int],
    *,
    ftol: float = 1e-10,
    xtol: float = 1e-12,
    max_iter: int = 50,
    min_damping: float = 2.0**-12,
) -> NewtonResult:
    """Newton's method with a backtracking (Armijo) line search on 0.5 |F|^2.

    Converged when max|F| <= ftol, or when the full Newton step satisfies
    max|dz| <= xtol (1 + max|z|) (then that step is taken and returned).

    Parameters
    ----------
    fun : z -> F(z)
    jac_banded : z -> dF/dz in LAPACK band storage (see :class:`BandedLU`)
    z0 : initial guess
    bands : (lower, upper) bandwidths
    """
    with np.errstate(all="ignore"):  # trial points may overflow; caught as non-finite
        return _newton(fun, jac_banded, np.array(z0, dtype=float), bands, ftol, xtol,
                       max_iter, min_damping)


def _newton(fun, jac_banded, z, bands, ftol, xtol, max_iter, min_damping) -> NewtonResult:
    F = fun(z)
    fnorm = float(np.max(np.abs(F)))
    backtracks = 0
    for k in range(max_iter):
        if not np.isfinite(fnorm):
            return NewtonResult(z, False, k, fnorm, backtracks, "non-finite residual")
        if fnorm <= ftol:
            return NewtonResult(z, True, k, fnorm, backtracks, "residual below tolerance")
        try:
            dz = BandedLU(jac_banded(z), *bands).solve(-F)
        except SingularMatrixError as exc:
            return NewtonResult(z, False, k, fnorm, backtracks, str(exc))
        if float(np.max(np.abs(dz))) <= xtol * (1.0 + float(np.max(np.abs(z)))):
            # The residual may sit at its round-off floor above ftol (the
            # radial equilibrium cancels O(p_ref) terms); a full Newton step
            # this small means z is converged to xtol.
            z = z + dz
            F = fun(z)
            fnorm = float(np.max(np.abs(F)))
            return NewtonResult(z, bool(np.isfinite(fnorm)), k + 1, fnorm, backtracks,
                                "Newton step below tolerance")
        phi0 = 0.5 * float(F @ F)
        lam = 1.0
        while True:
            z_try = z + lam * dz
            F_try = fun(z_try)
            phi = 0.5 * float(F_try @ F_try)
            # Armijo: the directional derivative of phi along a Newton step is -2 phi0.
            if np.isfinite(phi) and phi <= (1.0 - 1e-4 * lam) * phi0:
                break
            lam *= 0.5
            backtracks += 1
            if lam < min_damping:
                if float(np.max(np.abs(dz))) <= np.sqrt(xtol) * (1.0 + float(np.max(np.abs(z)))):
                    # A Newton direction is a descent direction unless F is at
                    # its round-off floor: with so small a step, z is converged.
                    return NewtonResult(z, True, k, fnorm, backtracks,
                                        "residual at its round-off floor")
                return NewtonResult(z, False, k, fnorm, backtracks, "line search failed")
        z, F = z_try, F_try
        fnorm = float(np.max(np.abs(F)))
    return NewtonResult(z, False, max_iter, fnorm, backtracks, "too many iterations")
