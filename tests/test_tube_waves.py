"""Linear waves of the tube law (issue 21): a small flow pulse travels at c0 = sqrt(beta /
2) with p' = c0 Q', and a resistance R_T reflects (R_T - c0) / (R_T + c0) of it
(``validation/tube_waves.py``: the derivation, the runs and the measured convergence)."""

from __future__ import annotations

import numpy as np
import pytest

from validation.tube_waves import (
    C0,
    Pulse,
    crest,
    impedance,
    pulse_run,
    reflection,
    speed,
    theory,
)

#: n = 200 (dx = 0.1, 0.16 of the pulse's width c0 sigma): the speed and impedance errors
#: are 3.1e-3 (measured; second order: 1.1e-2, 3.1e-3, 7.4e-4 on n = 100, 200, 400) and
#: the reflection's at most 4.9e-3 (2.1e-2, 4.9e-3, 1.2e-3), inside the issue's 0.5 % and
#: 0.01.
N = 200
PULSE = Pulse()


@pytest.fixture(scope="module")
def table(tmp_path_factory):
    return PULSE.write(tmp_path_factory.mktemp("pulse") / "pulse.csv")


@pytest.fixture(scope="module")
def matched(table):
    """The run with R_T = c0: no reflection in the theory."""
    return pulse_run(N, C0, table, PULSE)


def test_crest_is_the_parabola_vertex():
    t = np.linspace(0.0, 1.0, 101)
    for t_peak in (0.4321, 0.5, 0.6049):
        t_got, v = crest(t, -3.0 * (1.0 - (t - t_peak) ** 2))
        assert t_got == pytest.approx(t_peak, abs=1e-12) and v == pytest.approx(-3.0)
    with pytest.raises(ValueError, match="at an end of the window"):
        crest(t, t)


def test_a_small_pulse_travels_at_c0(matched):
    assert matched.success
    assert abs(speed(matched, PULSE) / C0 - 1.0) <= 5e-3


def test_the_pulse_pressure_is_c0_times_its_flow(matched):
    at_x, of_inflow = impedance(matched, PULSE)
    assert abs(at_x - 1.0) <= 5e-3
    assert abs(of_inflow - 1.0) <= 5e-3


@pytest.mark.parametrize("ratio", [0.5, 1.0, 2.0, 10.0])
def test_the_resistance_reflects_as_the_characteristic_impedance_says(ratio, table, matched):
    sol = matched if ratio == 1.0 else pulse_run(N, ratio * C0, table, PULSE)
    assert abs(reflection(sol, PULSE) - theory(ratio * C0)) <= 0.01


@pytest.mark.slow
def test_the_speed_and_reflection_errors_converge_at_second_order(table):
    grids = (100, 200, 400)
    runs = [pulse_run(n, 0.5 * C0, table, PULSE) for n in grids]
    speed_err = [abs(speed(s, PULSE) / C0 - 1.0) for s in runs]
    refl_err = [abs(reflection(s, PULSE) - theory(0.5 * C0)) for s in runs]
    for err in (speed_err, refl_err):
        orders = np.log2(np.array(err[:-1]) / np.array(err[1:]))
        # Measured: 1.87, 2.06 (speed), 2.1, 2.2 (reflection).
        assert np.all((orders > 1.7) & (orders < 2.5)), orders
    assert speed_err[-1] < 1e-3 and refl_err[-1] < 2e-3
