"""Volume balance: d/dt int R^2 dx = (R^2 u)(0) - (R^2 u)(L) (continuity (3.4) integrated)."""

import numpy as np
import pytest

from artery_dae import GridParameters, IDAOptions, PhysicalParameters, build_problem, solve_ida
from artery_dae.problem import consistent_start

LAYOUTS = ["staggered", "paper"]
TIMES = [0.0, 0.05, 0.1, 0.2, 0.3]


def _volume_rate(model, t, y):
    """d/dt of the trapezoidal volume int R^2 dx (R_t = 0 at the clamped ends), and the state."""
    _, yp = consistent_start(model, t, y)
    f = model.fields(t, y)
    R_t = yp[model.layout.indices("R")]
    return model.dx * np.sum(2.0 * f["R"][1:-1] * R_t), f


def _balance(n, layout):
    pb = build_problem(PhysicalParameters(c=50.0, gamma=2.0), GridParameters(n=n, layout=layout))
    model = pb.model
    sol = solve_ida(pb, TIMES[-1], IDAOptions(rtol=1e-8, atol=1e-10), t_eval=TIMES)
    mismatch, flux, midpoint_mismatch = [], [], []
    for k, t in enumerate(sol.t):
        y = model.layout.pack(sol.velocity_unknowns[k], sol.R[k], sol.S[k], sol.p[k])
        dV_dt, f = _volume_rate(model, t, y)
        Q = sol.flow_rate[k]
        mismatch.append(dV_dt - (Q[0] - Q[-1]))
        flux.append(Q[0] - Q[-1])
        if "u_midpoints" in f:
            # The flux form of (C): the fluxes through the first and last midpoints.
            F = (0.5 * (f["R"][1:] + f["R"][:-1])) ** 2 * f["u_midpoints"]
            midpoint_mismatch.append(dV_dt - (F[0] - F[-1]))
    return np.array(mismatch), np.array(flux), np.array(midpoint_mismatch)


@pytest.fixture(scope="module", params=LAYOUTS)
def balances(request):
    return {n: _balance(n, request.param) for n in (50, 100, 200)}


@pytest.mark.parametrize("layout", LAYOUTS)
def test_volume_balance_on_the_smooth_start_is_second_order(layout):
    # At t = 0 (the steady viscous flow) the balance error is the discretisation
    # error of the end fluxes; the staggered layout extrapolates u to the ends
    # across the clamped-end layer and reaches its asymptotic order later.
    e = []
    for n in (200, 400, 800):
        pb = build_problem(PhysicalParameters(c=50.0, gamma=2.0),
                           GridParameters(n=n, layout=layout))
        dV_dt, f = _volume_rate(pb.model, 0.0, pb.y0)
        Q = f["R"] ** 2 * f["u"]
        e.append(abs(dV_dt - (Q[0] - Q[-1])))
    ratios = np.array(e[:-1]) / np.array(e[1:])
    assert np.all((3.2 <= ratios) & (ratios <= 4.8)), ratios


def test_volume_balance_during_the_transient(balances):
    rel = {n: np.max(np.abs(m)) / np.max(np.abs(f)) for n, (m, f, _) in balances.items()}
    assert rel[100] < 2e-3 and rel[200] < 1e-3
    assert rel[200] < rel[100] < rel[50]


def test_staggered_layout_conserves_volume_through_the_midpoint_fluxes():
    _, flux, midpoint = _balance(20, "staggered")
    assert np.max(np.abs(midpoint)) <= 1e-12 * max(1.0, np.max(np.abs(flux)))
