"""scaling.py: the map between SI values and model units, round trips, and the benchmark's
common-carotid (CCA) and upper-thoracic-aorta (UTA) numbers (Boileau et al. 2015)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from artery_dae.scaling import (
    KINDS,
    P_REF,
    Scaling,
    characteristic_impedance,
    tube_law_beta,
    wave_speed,
)

# The benchmark's inputs (SI).
CCA = dict(L=0.126, r_d=3.0e-3, h=0.3e-3, E=700e3, P_d=10.933e3, rho=1060.0, mu=4e-3,
           zeta=2.0, R1=2.4875e8, R2=1.8697e9, C=1.7529e-10, T=1.1, Q_mean=6.50e-6)
UTA = dict(L=0.24137, r_d=12.0e-3, h=1.2e-3, E=400e3, P_d=2.84e5 / 3 * 0.1, rho=1060.0,
           mu=4e-3, zeta=9.0, R1=1.1752e7, R2=1.1167e8, C=1.0163e-8, T=0.955,
           Q_mean=102.83e-6)


def _scaling(case):
    return Scaling.for_vessel(case["r_d"], case["rho"], case["P_d"])


positive = st.floats(1e-4, 1e4)


# Values away from the subnormal range, where a quotient loses digits whatever the code.
values = st.floats(-1e12, 1e12).filter(lambda v: v == 0 or abs(v) > 1e-200)


@given(R0=positive, U0=positive, rho=positive, value=values)
def test_every_kind_round_trips(R0, U0, rho, value):
    s = Scaling(R0, U0, rho)
    for kind in KINDS:
        assert s.from_model(s.to_model(value, kind), kind) == pytest.approx(value, rel=1e-12,
                                                                             abs=0.0)


def test_the_scales_are_consistent():
    """Each derived scale is the product the equations ask for."""
    s = Scaling(R0=2e-3, U0=0.7, rho=1050.0)
    assert s.time == pytest.approx(2e-3 / 0.7, rel=1e-15)
    assert s.pressure == pytest.approx(1050 * 0.49, rel=1e-15)
    assert s.flow == pytest.approx(math.pi * 4e-6 * 0.7, rel=1e-15)
    # p = R Q and C dp/dt = Q in both unit systems.
    assert s.resistance * s.flow == pytest.approx(s.pressure, rel=1e-15)
    assert s.compliance * s.pressure / s.time == pytest.approx(s.flow, rel=1e-15)
    assert s.tension == pytest.approx(s.pressure * 2e-3, rel=1e-15)
    assert s.viscosity == pytest.approx(1050 * 0.7 * 2e-3, rel=1e-15)
    # Arrays convert elementwise.
    np.testing.assert_allclose(s.to_model(np.array([1.0, 2.0]), "pressure"),
                               np.array([1.0, 2.0]) / s.pressure, rtol=1e-15)
    with pytest.raises(ValueError, match="kind = 'area' is not known"):
        s.to_model(1.0, "area")


def test_bad_scales_are_refused():
    with pytest.raises(ValueError, match=r"R0 = 0.0 is out of range"):
        Scaling(0.0, 1.0, 1060.0)
    with pytest.raises(ValueError, match=r"U0 = nan is not finite"):
        Scaling(1e-3, float("nan"), 1060.0)
    with pytest.raises(ValueError, match=r"P_d = 0.0 is out of range; .*for_wave_speed"):
        Scaling.for_vessel(1e-2, 1050.0, 0.0)
    with pytest.raises(ValueError, match=r"P_d = inf is not finite"):
        Scaling.for_vessel(1e-2, 1050.0, math.inf)
    with pytest.raises(ValueError, match=r"c0 = -1.0 is out of range"):
        Scaling.for_wave_speed(1e-2, 1050.0, -1.0)
    with pytest.raises(ValueError, match=r"mu = -0.001 is out of range"):
        Scaling(1e-3, 1.0, 1060.0).reynolds(-1e-3)


@pytest.mark.parametrize(("case", "c0_published", "Z0_published", "R2C_published"), [
    (CCA, 6.635, 2.4875e8, 0.328),
    (UTA, 5.016, 1.1752e7, 1.135),
])
def test_the_benchmark_s_derived_numbers(case, c0_published, Z0_published, R2C_published):
    c0 = wave_speed(case["E"], case["h"], case["r_d"], case["rho"])
    assert c0 == pytest.approx(c0_published, abs=5e-4)
    # c0 = sqrt(beta sqrt(A_d) / (2 rho)) with the benchmark's beta.
    beta = tube_law_beta(case["E"], case["h"], case["r_d"])
    assert c0 == pytest.approx(math.sqrt(beta * math.sqrt(math.pi) * case["r_d"]
                                         / (2 * case["rho"])), rel=1e-14)
    Z0 = characteristic_impedance(case["rho"], c0, case["r_d"])
    assert Z0 == pytest.approx(Z0_published, rel=5e-5)
    assert case["R1"] == pytest.approx(Z0, rel=5e-5)       # R1 = Z0: no reflection at R1
    assert case["R2"] * case["C"] == pytest.approx(R2C_published, abs=5e-4)


@pytest.mark.parametrize("case", [CCA, UTA])
def test_the_scaling_of_a_vessel(case):
    s = _scaling(case)
    assert s.R0 == case["r_d"]
    # P_d is the paper's p_ref = 10, without offset: P = 0 is p = 0.
    assert s.to_model(case["P_d"], "pressure") == pytest.approx(P_REF, rel=1e-14)
    assert s.to_model(0.0, "pressure") == 0.0
    # The model's tube law has the benchmark's wave speed: sqrt(beta / 2) U0 = c0.
    beta = s.beta(case["E"], case["h"], case["r_d"])
    c0 = wave_speed(case["E"], case["h"], case["r_d"], case["rho"])
    assert math.sqrt(beta / 2) * s.U0 == pytest.approx(c0, rel=1e-14)
    assert s.from_model(math.sqrt(beta / 2), "velocity") == pytest.approx(c0, rel=1e-14)
    # ... and its characteristic impedance is c0 in model units (Q = R^2 u, R_u = 1).
    Z0 = characteristic_impedance(case["rho"], c0, case["r_d"])
    assert s.to_model(Z0, "resistance") == pytest.approx(math.sqrt(beta / 2), rel=1e-14)


def test_the_cca_in_model_units_and_back():
    s = _scaling(CCA)
    c0 = wave_speed(CCA["E"], CCA["h"], CCA["r_d"], CCA["rho"])
    Z0 = characteristic_impedance(CCA["rho"], c0, CCA["r_d"])
    R1, R2, C = (s.to_model(CCA[k], kind) for k, kind in
                 (("R1", "resistance"), ("R2", "resistance"), ("C", "compliance")))
    Q = s.to_model(CCA["Q_mean"], "flow")
    # The model's numbers, each from its own formula (not from the class).
    U0 = math.sqrt(CCA["P_d"] / (CCA["rho"] * 10))
    assert R1 == pytest.approx(CCA["R1"] * math.pi * CCA["r_d"] ** 2 / (CCA["rho"] * U0))
    assert C == pytest.approx(CCA["C"] * CCA["rho"] * U0**2 / (math.pi * CCA["r_d"] ** 3))
    # The Windkessel's time constant R2 C = 0.328 s is R2 C in model time.
    assert R2 * C == pytest.approx(s.to_model(CCA["R2"] * CCA["C"], "time"), rel=1e-13)
    assert s.from_model(R2 * C, "time") == pytest.approx(0.328, abs=5e-4)
    # Z0 = 2.4875e8 Pa s m^-3 there and back.
    assert s.from_model(s.to_model(Z0, "resistance"), "resistance") == pytest.approx(
        2.4875e8, rel=5e-5)
    # The mean pressure mean Q (R1 + R2) = 13.77 kPa: the same product in model units.
    p_mean = Q * (R1 + R2)
    assert s.from_model(p_mean, "pressure") == pytest.approx(13.77e3, abs=5.0)
    assert p_mean == pytest.approx(s.to_model(CCA["Q_mean"] * (CCA["R1"] + CCA["R2"]),
                                              "pressure"), rel=1e-13)
    # The model's numbers are in the solver's range: p O(10), wave speed O(1-10).
    assert 10 < p_mean < 15 and 5 < math.sqrt(s.beta(CCA["E"], CCA["h"], CCA["r_d"]) / 2) < 8


def test_the_uta_mean_pressure():
    """12.69 kPa from the formula's mean flow 102.83 ml/s; the 12.72 kPa quoted with the
    benchmark's numbers is openBF's table's 103.08 ml/s (tests/test_inflow.py)."""
    s = _scaling(UTA)
    p = s.to_model(UTA["Q_mean"], "flow") * (s.to_model(UTA["R1"], "resistance")
                                              + s.to_model(UTA["R2"], "resistance"))
    assert s.from_model(p, "pressure") == pytest.approx(12.69e3, abs=5.0)
    assert s.from_model(s.to_model(103.08e-6, "flow") * (s.to_model(UTA["R1"], "resistance")
                        + s.to_model(UTA["R2"], "resistance")), "pressure") == pytest.approx(
        12.72e3, abs=5.0)


def test_reynolds_number_and_the_profile_exponent():
    """The benchmark's friction -2 (zeta + 2) pi mu Q / (rho A) in model units is the
    model's -8 u / (Re R^2) with the Re reynolds() returns."""
    s = _scaling(CCA)
    mu, rho = CCA["mu"], CCA["rho"]
    assert s.reynolds(mu) == pytest.approx(rho * s.U0 * s.R0 / mu, rel=1e-14)
    assert s.reynolds(0.0) is None                           # inviscid
    # The friction term, physical then scaled, at some radius and velocity.
    r, U = 1.1 * s.R0, 0.3                                   # m, m/s
    A, Q = math.pi * r**2, math.pi * r**2 * U
    for zeta in (2.0, 9.0):
        dQdt = -2 * (zeta + 2) * math.pi * mu * Q / (rho * A)   # Q_t from friction [m^3/s^2]
        dudt = dQdt / A                                         # at fixed A: U_t [m/s^2]
        model = -8 * s.to_model(U, "velocity") / (s.reynolds(mu, zeta) * 1.1**2)
        assert model == pytest.approx(dudt / (s.U0 / s.time), rel=1e-13)


def test_wall_viscosity():
    s = Scaling(3e-3, 1.0, 1060.0)
    # Gamma (dr/dt) / r_d [Pa] in model units is gamma dR/dt / R_u.
    Gamma, drdt = 50.0, 0.01
    physical = Gamma * drdt / s.R0
    model = s.wall_viscosity(Gamma) * s.to_model(drdt, "velocity") / 1.0
    assert model == pytest.approx(s.to_model(physical, "pressure"), rel=1e-14)


def test_for_wave_speed():
    c0 = wave_speed(400e3, 1.5e-3, 10e-3, 1050.0)      # the single pulse: P_d = 0
    assert c0 == pytest.approx(6.172, abs=5e-4)
    s = Scaling.for_wave_speed(10e-3, 1050.0, c0)
    assert s.to_model(c0, "velocity") == pytest.approx(6.0, rel=1e-14)
    assert math.sqrt(s.beta(400e3, 1.5e-3, 10e-3) / 2) == pytest.approx(6.0, rel=1e-14)
    assert Scaling.for_wave_speed(10e-3, 1050.0, c0, c0_model=2.0).U0 == pytest.approx(c0 / 2)
