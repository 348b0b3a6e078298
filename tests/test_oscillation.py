"""The oscillation measures on signals with known answers."""

import re

import numpy as np
import pytest

from artery_dae import GridParameters, PhysicalParameters, RunSpec, Scenario, Solution, simulate
from artery_dae.analysis import forced_amplitudes, natural_oscillation, spectral_peak, summary
from artery_dae.dispersion import natural_frequency_estimate
from artery_dae.run import build_run


def _solution(t, R_mid, p_mid=None, scenario=None):
    n = 4
    R = np.ones((t.size, n + 1))
    R[:, 1:-1] = R_mid[:, None]
    p = np.full((t.size, n + 1), 10.0)
    if p_mid is not None:
        p[:, 1:-1] = p_mid[:, None]
    S = np.tile(np.linspace(0, 2, n + 1), (t.size, 1))
    return Solution(t=t, x=np.linspace(0, 2, n + 1), u=np.zeros_like(R), R=R, S=S, p=p,
                    physics=PhysicalParameters(), grid=GridParameters(n=n),
                    scenario=scenario or Scenario(), method="ida", stats={"steps": 1})


def test_spectral_peak_of_a_sinusoid():
    t = np.arange(0, 20, 0.01)
    assert spectral_peak(t, np.sin(2 * np.pi * 3.3 * t)) == pytest.approx(3.3, abs=2e-3)


def test_damped_sinusoid_is_recovered():
    t = np.arange(0, 10, 0.005)
    x = 1.0084 + 4e-4 * np.exp(-1.2 * t) * np.cos(2 * np.pi * 6.1 * t + 0.3)
    osc = natural_oscillation(_solution(t, x))
    assert osc.St_star == pytest.approx(6.1, rel=1e-8)
    assert osc.decay_rate == pytest.approx(1.2, rel=1e-8)
    assert osc.R_inf == pytest.approx(1.0084, abs=1e-12)
    assert osc.window[0] == pytest.approx(5 / 6.1, rel=1e-3)


def test_a_faster_higher_mode_biases_the_fit_at_most_by_its_share():
    """A second mode decaying at 10 is 2e-4 e^-8.2 / 1.5e-4 = 3.7e-4 of the signal at t_min."""
    t = np.arange(0, 10, 0.005)
    x = 1.0084 + 4e-4 * np.exp(-1.2 * t) * np.cos(2 * np.pi * 6.1 * t + 0.3)
    x += 2e-4 * np.exp(-10.0 * t) * np.cos(2 * np.pi * 18.5 * t)
    osc = natural_oscillation(_solution(t, x))
    assert osc.St_star == pytest.approx(6.1, rel=3.7e-4)
    assert osc.decay_rate == pytest.approx(1.2, rel=3.7e-4)


def test_too_short_a_run_is_refused():
    t = np.arange(0, 0.5, 0.005)
    with pytest.raises(ValueError, match="longer run"):
        natural_oscillation(_solution(t, 1 + 1e-3 * np.cos(2 * np.pi * 6 * t)))


def test_non_uniform_times_are_refused():
    t = np.sort(np.random.default_rng(0).random(400)) * 10
    with pytest.raises(ValueError, match="not uniform"):
        natural_oscillation(_solution(t, 1 + 1e-3 * np.cos(2 * np.pi * 6 * t)))


def test_forced_amplitudes():
    sc = Scenario(kind="forced", eps=1.0, St=2.5)
    t = np.arange(0, 8, 0.002)
    R = 1.01 + 3e-3 * np.sin(2 * np.pi * 2.5 * t + 1.0) + 1e-3 * np.exp(-3 * t)
    p = 10 + 0.7 * np.cos(2 * np.pi * 2.5 * t)
    amp = forced_amplitudes(_solution(t, R, p, sc))
    assert amp["amp_R_mid"] == pytest.approx(3e-3, rel=1e-4)
    assert amp["amp_p_mid"] == pytest.approx(0.7, rel=1e-6)
    with pytest.raises(ValueError, match="forced"):
        forced_amplitudes(_solution(t, R))


def test_summary_reports_why_an_oscillation_is_missing():
    t = np.arange(0, 0.3, 0.01)
    s = summary(_solution(t, 1 + 1e-3 * np.cos(2 * np.pi * 6 * t)))
    assert s["St_star"] is None and "longer run" in s["oscillation_note"]
    # information, not an error: the run is fine, the measure needs another run
    note = s["oscillation_note"]
    assert note.startswith("St* and the decay rate not measured: the run ends at t = 0.29")
    assert "admissible" not in note and note.endswith("; measurable in a longer run")


def test_an_oscillation_damped_away_is_not_called_a_run_too_short():
    # a resistance r_out = 10 damps R(L/2) within a second of a run 10 long: the fit's
    # window ends where the deviation falls below the floor, not at the end of the run
    sol = build_run(RunSpec(n=16, outflow="resistance", r_out=10.0)).solve()
    with pytest.raises(ValueError, match="the oscillation falls below 0.001 of the record's "
                       "largest deviation by t = 1.2") as info:
        natural_oscillation(sol)
    assert "admissible: a less damped run" in str(info.value)
    assert "the run ends" not in str(info.value)
    assert summary(sol)["oscillation_note"].endswith("; measurable in a less damped run")


def test_strongly_damped_oscillation_after_a_step():
    """gamma = 8-like: the ringing is over within a tenth of the record, after a drop.

    A window over the whole record, or a floor relative to the window, fitted
    the noise here; the fit must find the oscillation.
    """
    t = np.arange(0, 10, 0.005)
    # As in the c = 10, gamma = 8 run: a drop faster than the ringing, smaller than it.
    x = 1.0404 + 3e-4 * np.exp(-40 * t) + 8e-4 * np.exp(-5.0 * t) * np.cos(2 * np.pi * 2.87 * t)
    x += 1e-9 * np.sin(2 * np.pi * 40 * t)  # a trace of grid-scale ringing
    osc = natural_oscillation(_solution(t, x))
    assert osc.St_star == pytest.approx(2.87, rel=1e-3)
    assert osc.decay_rate == pytest.approx(5.0, rel=1e-2)
    assert osc.window[1] < 2.0


@pytest.mark.parametrize("t_end", [0.2, 0.3, 0.4])
def test_a_record_too_short_names_the_true_frequency_and_gives_no_result(t_end):
    """On t in [0, 0.3] the record's own spectral estimate is 7.3 (St* = 6.14); a record of
    0.2 used to give a 'fit' with fewer than 3 periods of its own frequency."""
    sol = simulate(PhysicalParameters(), GridParameters(n=50), t_end=t_end, dt_out=0.01)
    with pytest.raises(ValueError, match="before 3 periods") as info:
        natural_oscillation(sol)
    St = float(re.search(r"St\* = ([0-9.]+)", str(info.value)).group(1))
    assert St == pytest.approx(6.14, rel=0.005)
    assert "admissible: a longer run" in str(info.value)
    assert summary(sol)["St_star"] is None


def test_natural_frequency_estimate_is_within_half_a_percent():
    """Against the transients' St* of docs/paper.md (c = 5, 50, 1000; gamma = 2)."""
    for c, St in ((5.0, 2.310), (50.0, 6.137), (1000.0, 27.152)):
        assert natural_frequency_estimate(PhysicalParameters(c=c)) == pytest.approx(St, rel=5e-3)


def test_the_summary_says_its_error_bars_are_fit_errors_only():
    """St_star_fit_err is the fit's standard error; the run's own discretisation error is
    far larger, which is why the field does not claim to be the error of St*."""
    sol = simulate(PhysicalParameters(), GridParameters(n=50), t_end=3.0, dt_out=0.01)
    s = summary(sol)
    assert "St_star_err" not in s and "decay_rate_err" not in s
    assert 0.0 < s["St_star_fit_err"] < 1e-3 and 0.0 < s["R_inf_fit_err"] < 1e-6
    fine = summary(simulate(PhysicalParameters(), GridParameters(n=200), t_end=3.0,
                            dt_out=0.01))
    # The grid error of St* at n = 50 exceeds the fit error many times over.
    assert abs(s["St_star"] - fine["St_star"]) > 10 * s["St_star_fit_err"]
