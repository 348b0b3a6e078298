"""Volume balance: d/dt int R^2 dx = (R^2 u)(0) - (R^2 u)(L) (continuity (3.4) integrated)."""

import numpy as np
import pytest

from artery_dae import GridParameters, IDAOptions, PhysicalParameters, build_problem, solve_ida
from artery_dae.scenarios import consistent_start


def _balance(n, times):
    pb = build_problem(PhysicalParameters(c=50.0, gamma=2.0), GridParameters(n=n))
    model = pb.model
    sol = solve_ida(pb, times[-1], IDAOptions(rtol=1e-8, atol=1e-10), t_eval=times)
    mismatch, flux = [], []
    for k, t in enumerate(sol.t):
        y = model.layout.pack(sol.velocity_unknowns[k], sol.R[k], sol.S[k], sol.p[k])
        _, yp = consistent_start(model, t, y)
        R_t = yp[model.layout.indices("R")]
        # Trapezoidal volume; R_t = 0 at the clamped ends.
        dV_dt = model.dx * np.sum(2.0 * sol.R[k, 1:-1] * R_t)
        Q = sol.flow_rate[k]
        mismatch.append(dV_dt - (Q[0] - Q[-1]))
        flux.append(Q[0] - Q[-1])
    return np.array(mismatch), np.array(flux)


@pytest.fixture(scope="module")
def balances():
    times = [0.0, 0.05, 0.1, 0.2, 0.3]
    return {n: _balance(n, times) for n in (50, 100, 200)}


def test_volume_balance_on_the_smooth_start_is_second_order(balances):
    e = {n: abs(balances[n][0][0]) for n in balances}
    assert 3.0 <= e[50] / e[100] <= 4.8
    assert 3.2 <= e[100] / e[200] <= 4.8


def test_volume_balance_during_the_transient(balances):
    rel = {n: np.max(np.abs(m)) / np.max(np.abs(f)) for n, (m, f) in balances.items()}
    assert rel[100] < 2e-3 and rel[200] < 1e-3
    assert rel[200] < rel[100] < rel[50]
