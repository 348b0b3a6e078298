"""The shared chain rule of both layouts (artery_dae/layouts/tensions.py) against differences."""

import numpy as np
import pytest

from artery_dae import PhysicalParameters
from artery_dae.layouts.tensions import tension_derivatives
from artery_dae.walls import WALL_LAWS

#: The membrane family's laws (the tube law has no tensions: tests/test_tube.py).
MEMBRANES = sorted(n for n, cls in WALL_LAWS.items() if cls.family == "membrane")


def evaluate(law, R_u, a, b, r, at, bt, rt):
    s = np.sqrt(1.0 + a * a)
    return tension_derivatives(law, R_u, a, b, s, s / b, r, at, bt, rt)


@pytest.mark.parametrize("wall", MEMBRANES)
@pytest.mark.parametrize("gamma", [0.0, 2.0, 8.0])
@pytest.mark.parametrize("R_u", [1.0, 1.1])
def test_tension_derivatives_against_finite_differences(wall, gamma, R_u):
    rng = np.random.default_rng(11)
    m = 30
    args = {"a": 0.3 * rng.standard_normal(m), "b": 1.0 + 0.05 * rng.standard_normal(m),
            "r": 1.0 + 0.08 * rng.random(m), "at": rng.standard_normal(m),
            "bt": 0.2 * rng.standard_normal(m), "rt": rng.standard_normal(m)}
    law = PhysicalParameters(gamma=gamma, R_u=R_u, wall=wall).wall_law
    d = evaluate(law, R_u, **args)
    # T1, T2 themselves: elastic part of the law plus its viscous part.
    s = np.sqrt(1.0 + args["a"] ** 2)
    T1e, T2e = law.tensions(s / args["b"], args["r"] / R_u)
    np.testing.assert_allclose(d.T2e, T2e, rtol=1e-13)
    if gamma == 0.0:
        assert d.dT1t is None and d.dT2t is None
        np.testing.assert_allclose(d.T1, T1e, rtol=1e-13)
        np.testing.assert_allclose(d.T2, T2e, rtol=1e-13)
    h = 1e-6
    for var in ("a", "b", "r", "at", "bt", "rt"):
        plus = evaluate(law, R_u, **{**args, var: args[var] + h})
        minus = evaluate(law, R_u, **{**args, var: args[var] - h})
        rate = var.endswith("t")
        key = var[0]
        for name, analytic_state, analytic_rate in (("T1", d.dT1, d.dT1t),
                                                    ("T2", d.dT2, d.dT2t)):
            fd = (getattr(plus, name) - getattr(minus, name)) / (2 * h)
            if rate and gamma == 0.0:
                assert np.abs(fd).max() == 0.0
                continue
            analytic = (analytic_rate if rate else analytic_state)[key]
            scale = max(1.0, np.abs(fd).max())
            assert np.abs(analytic - fd).max() <= 1e-7 * scale, (name, var)
        if not rate:
            fd = (plus.l1t - minus.l1t) / (2 * h)
            assert np.abs(d.dl1t[key] - fd).max() <= 1e-7 * max(1.0, np.abs(fd).max())
