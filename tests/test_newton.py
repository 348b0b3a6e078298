import numpy as np
import pytest

from artery_dae.newton import BandedLU, SingularMatrixError, newton


def _band_storage(A, lower, upper):
    N = A.shape[0]
    ab = np.zeros((lower + upper + 1, N))
    for i in range(N):
        for j in range(max(0, i - lower), min(N, i + upper + 1)):
            ab[upper + i - j, j] = A[i, j]
    return ab


def test_banded_lu_solves_like_dense():
    rng = np.random.default_rng(0)
    N, lower, upper = 30, 3, 2
    A = np.triu(np.tril(rng.standard_normal((N, N)), upper), -lower) + 4 * np.eye(N)
    b = rng.standard_normal(N)
    x = BandedLU(_band_storage(A, lower, upper), lower, upper).solve(b)
    np.testing.assert_allclose(A @ x, b, atol=1e-12)


def test_banded_lu_reports_singular_matrix():
    A = np.diag([1.0, 0.0, 2.0])
    with pytest.raises(SingularMatrixError):
        BandedLU(_band_storage(A, 1, 1), 1, 1)


def _bratu(N, lam):
    """Discrete Bratu problem -z'' = lam e^z, z(0) = z(1) = 0: a tridiagonal F(z) = 0."""
    h = 1.0 / (N + 1)

    def fun(z):
        zz = np.concatenate([[0.0], z, [0.0]])
        return -(zz[2:] - 2 * zz[1:-1] + zz[:-2]) / h**2 - lam * np.exp(z)

    def jac(z):
        ab = np.zeros((3, N))
        ab[0, 1:] = -1 / h**2
        ab[1] = 2 / h**2 - lam * np.exp(z)
        ab[2, :-1] = -1 / h**2
        return ab

    return fun, jac


def test_newton_converges_quadratically_on_bratu():
    fun, jac = _bratu(50, 1.0)
    res = newton(fun, jac, np.zeros(50), (1, 1), ftol=1e-12)
    assert res.converged and res.iterations <= 6
    assert np.max(np.abs(fun(res.z))) <= 1e-10


def _arctan_chain(N):
    """F_i = arctan(z_i) + 0.1 (2 z_i - z_(i-1) - z_(i+1)): root z = 0; a full Newton
    step from |z| >~ 1.4 overshoots further and further (the arctan classic)."""

    def fun(z):
        zz = np.concatenate([[0.0], z, [0.0]])
        return np.arctan(z) + 0.1 * (2 * zz[1:-1] - zz[:-2] - zz[2:])

    def jac(z):
        ab = np.zeros((3, N))
        ab[0, 1:] = -0.1
        ab[1] = 1.0 / (1.0 + z * z) + 0.2
        ab[2, :-1] = -0.1
        return ab

    return fun, jac


def test_line_search_rescues_a_poor_guess():
    fun, jac = _arctan_chain(20)
    z0 = np.full(20, 4.0)
    plain = newton(fun, jac, z0, (1, 1), min_damping=1.0)  # no backtracking allowed
    assert not plain.converged
    res = newton(fun, jac, z0, (1, 1), ftol=1e-12)
    assert res.converged and res.backtracks > 0
    assert np.max(np.abs(res.z)) < 1e-10


def test_newton_reports_failure_without_a_solution():
    """Bratu has no solution for lam > 3.51: Newton must say it failed, not return junk."""
    fun, jac = _bratu(30, 5.0)
    res = newton(fun, jac, np.zeros(30), (1, 1), max_iter=40)
    assert not res.converged
    assert res.message
