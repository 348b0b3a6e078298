"""Quantities read off a Solution: stretches, end flow rates, the run summary."""

from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import Any

import numpy as np

from .dispersion import natural_frequency_estimate
from .solution import Solution


def stretches(sol: Solution) -> tuple[np.ndarray, np.ndarray]:
    """lambda1 = sqrt(1 + R_x^2) / S_x and lambda2 = R / R_u at the midpoints.

    Evaluated as the model does (section 4): differences of the neighbouring
    nodes and their mean, shape (len(t), n).
    """
    dx = np.diff(sol.x)
    Rx = np.diff(sol.R, axis=1) / dx
    Sx = np.diff(sol.S, axis=1) / dx
    lambda1 = np.sqrt(1.0 + Rx * Rx) / Sx
    x_mid = 0.5 * (sol.x[1:] + sol.x[:-1])
    lambda2 = 0.5 * (sol.R[:, 1:] + sol.R[:, :-1]) / sol.physics.geometry.radius(x_mid)
    return lambda1, lambda2


def end_flow_rates(sol: Solution) -> tuple[np.ndarray, np.ndarray]:
    """Q at x = 0 and x = L over time: the flow the end conditions see.

    At a clamped end of the staggered layout (the membrane), the flux Rbar^2 v through
    the end midpoint (Rbar the mean of the end radius and the next node's): the end half
    cell keeps the clamp radius, so its volume is fixed and it passes that flux on
    exactly, where R_end^2 times the extrapolated nodal velocity misses the clamp layer
    (a few per cent of a carotid's flow at n = 100). Elsewhere (the paper's layout, the
    tube law's free end radii) Q = R^2 u at the end node.
    """
    Q = sol.flow_rate
    v = sol.u_midpoints
    if v is None or sol.physics.wall_law.family != "membrane":
        return Q[:, 0], Q[:, -1]
    R = sol.R
    Rbar_0, Rbar_L = 0.5 * (R[:, 0] + R[:, 1]), 0.5 * (R[:, -1] + R[:, -2])
    return Rbar_0**2 * v[:, 0], Rbar_L**2 * v[:, -1]


#: Warn when the transmural pressure falls below this fraction of p_ref anywhere: the
#: hoop tension T2 = p R (eq. 3.5.2, straight wall) is then a tenth of its reference value
#: and the membrane near slack; at p <= 0 a membrane cannot carry the load (the tube would
#: buckle or collapse, which the model does not describe). The paper's runs and the
#: non-resonant ones stay within p_ref -+ 1.1 (default run: 9.32 to 10.99), so only a
#: swing of nine times the forcing amplitude reaches it (resonance: 0.04 at c = 50,
#: St = St*, eps = 1, t = 10).
P_MIN_FRACTION = 0.1
#: Warn above the paper's largest stretches, the small-deformation regime it reports:
#: lambda2 = 1.13 (ours reach 1.096 over the paper's runs, c = 5..1000), and lambda1 =
#: 1.02 plus a quarter of that strain (1.025) as margin, because our resonant run at
#: c = 5 reaches the paper's 1.02 itself (1.0201, docs/paper.md).
LAMBDA1_MAX = 1.025
LAMBDA2_MAX = 1.13


def family(sol: Solution) -> str:
    """The wall family of the run's law (:attr:`WallLaw.family`): "membrane" or "tube"."""
    return getattr(sol.physics.wall_law, "family", "membrane")


def deformation(sol: Solution) -> dict[str, float]:
    """The summary's deformation figures, by wall family.

    The membrane (the paper's model): max_lambda1 and max_lambda2, the largest
    stretches (:func:`stretches`) over the midpoints and the output times. The tube
    law has no axial stretch (S is not an unknown, lambda1 from it is meaningless) and
    no small-deformation regime of the paper: R_min, R_max, p_min and p_max over the
    nodes and the output times.
    """
    if family(sol) == "membrane":
        lambda1, lambda2 = stretches(sol)
        return {"max_lambda1": float(lambda1.max()), "max_lambda2": float(lambda2.max())}
    return {"R_min": float(sol.R.min()), "R_max": float(sol.R.max()),
            "p_min": float(sol.p.min()), "p_max": float(sol.p.max())}


def deformation_line(summary: dict[str, Any]) -> str:
    """The text summary's line of :func:`deformation`'s figures (ending in a newline)."""
    if "max_lambda1" in summary:
        return (f"max lambda1 = {summary['max_lambda1']:.5f}, "
                f"max lambda2 = {summary['max_lambda2']:.5f}\n")
    return (f"R from {summary['R_min']:.6g} to {summary['R_max']:.6g}, "
            f"p from {summary['p_min']:.6g} to {summary['p_max']:.6g}\n")


def regime_warnings(sol: Solution) -> list[str]:
    """Where the run leaves the regime the model and the paper describe, one line each.

    For the membrane: the transmural pressure near zero (min p over x and t below
    :data:`P_MIN_FRACTION` p_ref: the membrane goes slack), and stretches beyond the
    paper's largest (max lambda1 above :data:`LAMBDA1_MAX`, max lambda2 above
    :data:`LAMBDA2_MAX`). None for the tube law: those are membrane quantities (its
    p = p_ref + beta (R / R_u - 1) holds at any p and has no axial stretch). An empty
    list when the run stays inside.

    Parameters
    ----------
    sol : Solution
        Any run, complete or partial (empty: no warning).

    Returns
    -------
    list of str
        The warnings, each naming the value, where and when it occurred, and the
        threshold.
    """
    if sol.t.size == 0 or family(sol) != "membrane":
        return []
    out = []
    p_ref = sol.physics.p_ref
    k, i = np.unravel_index(int(np.argmin(sol.p)), sol.p.shape)
    if sol.p[k, i] < P_MIN_FRACTION * p_ref:
        out.append(
            f"the transmural pressure falls to p = {sol.p[k, i]:.4g} at x = {sol.x[i]:g}, "
            f"t = {sol.t[k]:g}, below {P_MIN_FRACTION:g} p_ref = {P_MIN_FRACTION * p_ref:g}: "
            "the membrane goes slack (at p <= 0 the tube would collapse), which the model "
            "does not describe"
        )
    lambdas = stretches(sol)
    for name, lam, limit in (("lambda1", lambdas[0], LAMBDA1_MAX),
                             ("lambda2", lambdas[1], LAMBDA2_MAX)):
        k, i = np.unravel_index(int(np.argmax(lam)), lam.shape)
        if lam[k, i] > limit:
            x = 0.5 * (sol.x[i] + sol.x[i + 1])
            out.append(
                f"max {name} = {lam[k, i]:.4g} at x = {x:.4g}, t = {sol.t[k]:g} is above "
                f"{limit:g}, the paper's small-deformation regime"
            )
    return out


#: Warn when the output times sample the shortest period of the run (the natural one,
#: and a forced run's forcing) fewer times than this: at c = 1000 (St* = 27) the default
#: dt_out = 0.01 gives 3.7 samples a period and R_mid.png is a zigzag.
MIN_SAMPLES_PER_PERIOD = 8


def sampling_warnings(sol: Solution) -> list[str]:
    """A line when the output step is too coarse for the run's oscillation.

    The natural period is 1 / St* of the linear estimate
    (:func:`artery_dae.dispersion.natural_frequency_estimate`, no eigensolve), a
    forced run's the shorter of that and 1 / St; the output step is the largest
    spacing of the output times. Fewer than :data:`MIN_SAMPLES_PER_PERIOD` samples a
    period: one warning (the figures are jagged, the peaks are missed). An empty
    list otherwise, and for fewer than two output times.
    """
    if sol.t.size < 2:
        return []
    step = float(np.max(np.diff(sol.t)))
    St = natural_frequency_estimate(sol.physics)
    what = f"natural period 1 / St* = {1.0 / St:.3g} (linear estimate)"
    if sol.scenario.kind == "forced" and sol.scenario.St > St:
        St, what = sol.scenario.St, f"forcing period 1 / St = {1.0 / sol.scenario.St:.3g}"
    samples = 1.0 / (St * step)
    if not samples < MIN_SAMPLES_PER_PERIOD:
        return []
    return [f"the output step {step:.3g} gives {samples:.2g} samples per {what}: the "
            "figures are jagged and miss the peaks; dt_out = "
            f"{1.0 / (St * MIN_SAMPLES_PER_PERIOD):.2g} or less gives "
            f"{MIN_SAMPLES_PER_PERIOD}"]


def settled_profile(sol: Solution) -> tuple[np.ndarray, str]:
    """R(x) about which the run ends up moving, and how it was taken.

    The time mean of R over the last whole periods: for a forced run those of
    the forcing in the second half of the run (as :func:`forced_amplitudes`),
    at least the last one; for a relaxation run the last natural period
    (1/St*, :func:`artery_dae.dispersion.natural_frequency_estimate`), which
    averages out what is left of the oscillation. Over the whole run when it
    is shorter than one period.

    Returns
    -------
    (array of shape (n + 1,), str)
        The profile and a short description ("mean over t in [a, b]").
    """
    if sol.t.size == 0:
        raise ValueError("the solution holds no output time; admissible: a run with outputs")
    span = float(sol.t[-1] - sol.t[0])
    if sol.scenario.kind == "forced":
        period = 1.0 / sol.scenario.St
        periods = max(1, int(np.floor(0.5 * span / period)))
    else:
        period = 1.0 / natural_frequency_estimate(sol.physics)
        periods = 1
    window = periods * period if np.isfinite(period) and periods * period <= span else span
    sel = sol.t >= sol.t[-1] - window - 1e-12
    return sol.R[sel].mean(axis=0), f"mean over t in [{sol.t[sel][0]:.4g}, {sol.t[-1]:.4g}]"


def summary(sol: Solution) -> dict[str, Any]:
    """The run summary printed by ``artery-dae run --json``.

    Keys: success, method, t_end, R_mid_final, Q_left_final, Q_right_final, the
    deformation figures of :func:`deformation` (the membrane's max_lambda1,
    max_lambda2; the tube's R_min, R_max, p_min, p_max), steps, cpu_s, the
    parameters that identify the run (the wall's c, or the tube's beta); for relaxation runs
    St_star, decay_rate (and their errors) and R_inf from
    :func:`natural_oscillation`, for forced runs amp_R_mid and amp_p_mid from
    :func:`forced_amplitudes` (None, with ``oscillation_note``, when the run
    is too short to measure them: information, not an error); ``warnings``, the lists
    of :func:`regime_warnings` and :func:`sampling_warnings`; with a resistance
    outflow ``outflow_note`` (:func:`resistance_outflow_note`: where the flow rate
    settles and how fast); for
    an accuracy-targeted run ``error_estimate`` and ``chosen``
    (:mod:`artery_dae.targeted`).
    """
    Q_left, Q_right = end_flow_rates(sol)
    law = sol.physics.wall_law
    # The law's stiffness: c of the membrane's laws, the tube's beta (c is not its own).
    stiffness = {"c": sol.physics.c} if family(sol) == "membrane" else {
        p.name: getattr(law, p.argument) for p in law.PARAMETERS if p.name != "gamma"}
    out = {
        "success": bool(sol.success),
        "method": sol.method,
        "scenario": sol.scenario.kind,
        **stiffness,
        "gamma": sol.physics.gamma,
        "n": sol.grid.n,
        "layout": sol.grid.layout,
        "wall": sol.physics.wall,
        "outflow": sol.scenario.outflow,
        "t_end": float(sol.t[-1]),
        "R_mid_final": float(sol.R_mid[-1]),
        "Q_left_final": float(Q_left[-1]),
        "Q_right_final": float(Q_right[-1]),
        **deformation(sol),
        "steps": int(sol.stats.get("steps", 0)),
        "cpu_s": float(sol.stats.get("cpu_s", float("nan"))),
        "wall_s": float(sol.stats.get("wall_s", float("nan"))),
        "warnings": regime_warnings(sol) + sampling_warnings(sol),
    }
    # an accuracy-targeted run's estimate (R_max, space, time, R_mid per output time, ...)
    # and choice (n, rtol, max_order, why, trials): artery_dae.targeted
    if sol.error_estimate is not None:
        out["error_estimate"] = sol.error_estimate
    if sol.chosen is not None:
        out["chosen"] = sol.chosen
    if sol.scenario.outflow == "resistance":
        out["outflow_note"] = resistance_outflow_note(sol)
    # The oscillation measures need a long enough run: None (with the reason)
    # rather than a failed summary when they cannot be measured.
    if sol.scenario.kind == "relaxation":
        try:
            osc = natural_oscillation(sol)
            out.update(St_star=osc.St_star, St_star_fit_err=osc.St_star_fit_err,
                       decay_rate=osc.decay_rate, decay_rate_fit_err=osc.decay_rate_fit_err,
                       R_inf_fit_err=osc.R_inf_fit_err,
                       R_inf=osc.R_inf)
        except (ValueError, RuntimeError) as exc:
            out.update(St_star=None, decay_rate=None,
                       oscillation_note=_not_measured("St* and the decay rate", exc))
    else:
        try:
            out.update(forced_amplitudes(sol))
        except ValueError as exc:
            out.update(amp_R_mid=None, amp_p_mid=None,
                       oscillation_note=_not_measured("the forced amplitudes", exc))
    return out


def _not_measured(what: str, exc: Exception) -> str:
    """A refused measurement as information: the summary of a good run is no error, so
    "...; admissible: a longer run" becomes "(measurable in a longer run)"."""
    reason, _, needs = str(exc).partition("; admissible: ")
    return f"{what} not measured: {reason}" + (f"; measurable in {needs}" if needs else "")


def resistance_outflow_note(sol: Solution) -> str:
    """Where the flow rate of a resistance-outflow run settles, and how fast.

    The fluid is inviscid after t = 0: with prescribed end pressures its through-flow
    goes on (the paper's positive final flow rate), while the resistance p(L) = p_out +
    r_out Q(L) brakes it. Averaged over the tube, (L / R^2) dQ/dt = p(0) - p_out -
    r_out Q, so Q settles at (p_ref - p_out) / r_out (0 for p_out = p_ref: a settled
    left flow of 0 is right) at the rate r_out R^2 / L (R^2 the mean over the nodes at
    the last output; measured 0.508 at r_out = 1, L = 2 in the default relaxation run
    against 0.508 from this estimate). A forced run oscillates about that value.
    """
    sc, phys = sol.scenario, sol.physics
    p_out = phys.p_ref if sc.p_out is None else sc.p_out
    r_out = float(sc.r_out)
    rate = r_out * float(np.mean(sol.R[-1] ** 2)) / phys.L if sol.t.size else float("nan")
    if r_out == 0:
        return ("resistance outflow with r_out = 0: p(L) = p_out, no braking; the inviscid "
                "through-flow goes on")
    return (f"resistance outflow: the inviscid through-flow settles towards Q = (p_ref - "
            f"p_out) / r_out = {(phys.p_ref - p_out) / r_out:.4g} at the rate r_out R^2 / L "
            f"= {rate:.3g} (e^(-rate t) = {np.exp(-rate * float(sol.t[-1])):.2g} at t = "
            f"{float(sol.t[-1]):g})")


@dataclass(frozen=True)
class Oscillation:
    """Natural oscillation of R(1, t) in a relaxation run (section 4 of the paper).

    Attributes
    ----------
    St_star : float
        Natural frequency, oscillations per unit time (the paper's St*), from
        a least-squares fit of a damped sinusoid; ``St_star_fit_err`` the
        fit's standard error. It is a fit error only: it does not include the
        discretisation and time-integration errors of the run, which are
        typically 10 to 30 times larger (St* at n = 200: 6.138597 with a fit
        error of 9e-6, against the grid-converged 6.138777). A convergence
        study (``artery-dae converge --quantity St_star``) estimates those.
    decay_rate : float
        alpha in A e^(-alpha t) cos(2 pi St* t + phi), 1/time;
        ``decay_rate_fit_err`` its fit standard error (a fit error only, as above).
    St_fft : float
        The spectral estimate (peak of the windowed, zero-padded FFT of
        dR(1, t)/dt) that starts the fit.
    amplitude : float
        A at the start of the fit window.
    R_inf : float
        The constant of the fit: the steady value R(1, inf); ``R_inf_fit_err``
        its fit standard error (a fit error only, as above).
    window : (float, float)
        The fitted time window.
    """

    St_star: float
    St_star_fit_err: float
    decay_rate: float
    decay_rate_fit_err: float
    St_fft: float
    amplitude: float
    R_inf: float
    window: tuple[float, float]
    R_inf_fit_err: float = float("nan")

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)


def two_cell_content(p: np.ndarray, k: int = 10) -> float:
    """Largest |p_(i-1) - 2 p_i + p_(i+1)| / 4 over the k inner nodes nearest each end.

    A two-cell (odd-even) pattern of amplitude a gives a; a smooth profile
    gives dx^2 |p_xx| / 4.  ``p`` holds one field at the nodes, boundary
    values included (they are left out: the end pressures are given).
    """
    inner = np.asarray(p, dtype=float)[1:-1]
    w = np.abs(inner[:-2] - 2.0 * inner[1:-1] + inner[2:]) / 4.0
    return float(max(w[:k].max(), w[-k:].max()))


def _uniform_step(t: np.ndarray) -> float:
    """The spacing of uniform output times (ValueError if they are not uniform)."""
    dt = np.diff(t)
    if dt.size == 0 or np.ptp(dt) > 1e-6 * dt.mean():
        raise ValueError("the output times are not uniform; admissible: a run with dt_out")
    return float(dt.mean())


def spectral_peak(
    t: np.ndarray, x: np.ndarray, *, derivative: bool = False, f_min: float = 0.0
) -> float:
    """Frequency (cycles per unit time) of the largest peak of |FFT(x - mean)|.

    Hann window, zero padding to 16 times the length, and a parabolic fit of
    the log magnitude around the peak. With ``derivative`` the spectrum of
    dx/dt is used: it weights the spectrum by the frequency, so that a slow
    drift or the step of a quickly damped run does not hide the oscillation.
    Frequencies below ``f_min`` are not considered.
    """
    dt = _uniform_step(t)
    if derivative:
        x = np.gradient(x, dt)
    y = (x - x.mean()) * np.hanning(x.size)
    m = 16 * x.size
    mag = np.abs(np.fft.rfft(y, m))
    f = np.fft.rfftfreq(m, dt)
    k0 = max(1, int(np.ceil(f_min / f[1])))
    if k0 >= mag.size:
        raise ValueError(
            f"the record t = {t[0]:g} .. {t[-1]:g} resolves no frequency above f_min = "
            f"{f_min:.4g}; admissible: a longer run"
        )
    k = int(np.argmax(mag[k0:])) + k0
    if 1 <= k < mag.size - 1:
        a, b, c = np.log(mag[k - 1:k + 2] + 1e-300)
        shift = 0.5 * (a - c) / (a - 2 * b + c) if (a - 2 * b + c) != 0 else 0.0
        return float(f[k] + shift * (f[1] - f[0]))
    return float(f[k])


def natural_oscillation(sol: Solution, **kwargs) -> Oscillation:
    """Natural frequency St* and decay rate of the free oscillations of R(1, t).

    :func:`damped_oscillation_fit` on R(L/2, t) of a relaxation run; keyword
    arguments are passed on. A record too short to fit is refused with the
    run length it would need, from the linear estimate of St*
    (:func:`artery_dae.dispersion.natural_frequency_estimate`).
    """
    kwargs.setdefault("St_hint", natural_frequency_estimate(sol.physics))
    return damped_oscillation_fit(sol.t, sol.R_mid, **kwargs)


def damped_oscillation_fit(
    t: np.ndarray, x: np.ndarray, *, t_min: float | None = None, t_max: float | None = None,
    skip_periods: float | None = None, floor: float = 1e-3, St_hint: float | None = None,
) -> Oscillation:
    """Frequency and decay rate of a decaying oscillation x(t) (uniform times).

    The spectral estimate (as the paper did) starts a least-squares fit of
    C + A e^(-alpha (t - t_min)) cos(2 pi St (t - t_min) + phi).

    Parameters
    ----------
    t, x : arrays
        Uniform times and the signal, several periods long.
    t_min : float, optional
        Start of the fit; default t0 + ``skip_periods`` periods, when the
        higher modes (which decay faster) have died out.
    t_max : float, optional
        End of the fit; default where the envelope has fallen to ``floor``
        times the largest deviation of the record from its final value
        (below that the grid-scale ringing and the solver tolerance
        dominate), or the end of the run.
    skip_periods : float, optional
        Default: the first of 5, 3, 2, 1, 0.5 that leaves three periods above
        the floor (a strongly damped run, gamma = 8, needs fewer; the higher
        modes, which decay faster still, then weigh a little more).
    St_hint : float, optional
        An independent estimate of the frequency, used only to say how long a
        run a too-short record would need (the spectral estimate of such a
        record is not reliable).

    Raises
    ------
    ValueError
        Fewer than three periods (of the spectral estimate, and of the fitted
        frequency) in the window, or no oscillation.
    """
    if skip_periods is None and t_min is None:
        for skip in (5.0, 3.0, 2.0, 1.0, 0.5):
            try:
                return damped_oscillation_fit(t, x, t_max=t_max, skip_periods=skip, floor=floor,
                                              St_hint=St_hint)
            except ValueError as exc:
                if "periods" not in str(exc) or skip == 0.5:
                    raise
    skip_periods = 5.0 if skip_periods is None else skip_periods
    from scipy.optimize import curve_fit

    t, x = np.asarray(t, dtype=float), np.asarray(x, dtype=float)
    if t.size < 16 or not t[-1] > t[0]:
        raise ValueError(_too_short(t, t[0], float("nan"), St_hint))
    # The spectrum of the part of the record that still rings: a window over
    # the whole record would weight a quickly damped run's oscillation ~0.
    dev = np.abs(x - x[-1])
    alive = np.flatnonzero(dev >= floor * dev.max()) if dev.max() > 0 else np.array([0])
    end = max(int(alive[-1]) + 1, min(16, x.size))
    # A frequency with fewer than 3 periods in that part could not be fitted.
    f0 = spectral_peak(t[:end], x[:end], derivative=True, f_min=3.0 / (t[end - 1] - t[0]))
    if not np.isfinite(f0) or f0 <= 0:
        raise ValueError("no oscillation found in R(1, t)")
    period = 1.0 / f0
    t_min = t[0] + skip_periods * period if t_min is None else float(t_min)
    if t_min + 3.0 * period > t[-1]:
        raise ValueError(_too_short(t, t_min, f0, St_hint))
    if t_max is None:
        # Where the envelope falls below floor times the largest deviation of
        # the record (not of the window: that may already be in the noise).
        sel = t >= t_min
        dev = np.abs(x[sel] - x[-1])
        per = max(1, int(round(period / (t[1] - t[0]))))
        env = np.array([dev[i:i + per].max() for i in range(0, dev.size, per)])
        below = np.flatnonzero(env < floor * np.abs(x - x[-1]).max())
        t_max = t[sel][min(dev.size - 1, below[0] * per)] if below.size else t[-1]
    w = (t >= t_min) & (t <= t_max)
    tau, xw = t[w] - t_min, x[w]
    if tau.size < 8 or tau[-1] < 3.0 * period:
        raise ValueError(
            f"fit window [{t_min:g}, {t_max:g}] holds fewer than 3 periods of St = {f0:.4g} "
            "above the floor; admissible: a longer or less damped run"
        )
    # Start: the decay from the envelope, then amplitude and phase linearly.
    peaks = [np.abs(xw[(tau >= a) & (tau < a + period)] - x[-1]).max()
             for a in np.arange(0.0, tau[-1] - period, period)]
    alpha0 = -np.polyfit(np.arange(len(peaks)) * period, np.log(peaks), 1)[0]
    e = np.exp(-alpha0 * tau)
    basis = np.column_stack([np.ones_like(tau), e * np.cos(2 * np.pi * f0 * tau),
                             e * np.sin(2 * np.pi * f0 * tau)])
    C0, a0, b0 = np.linalg.lstsq(basis, xw, rcond=None)[0]

    def model(tt, C, A, alpha, f, phi):
        return C + A * np.exp(-alpha * tt) * np.cos(2 * np.pi * f * tt + phi)

    p0 = [C0, np.hypot(a0, b0), alpha0, f0, np.arctan2(-b0, a0)]
    popt, pcov = curve_fit(model, tau, xw, p0=p0, maxfev=20000)
    if tau[-1] * abs(popt[3]) < 3.0:
        # The spectral estimate of a short record can be far off (7.3 for a true 6.14 on
        # t in [0, 0.3]); a fit whose own frequency has fewer than 3 periods is no result.
        if t_max < t[-1]:  # the floor cut the window, not the end of the run
            raise ValueError(
                f"the oscillation falls below {floor:g} of the record's largest deviation "
                f"by t = {t_max:g}, {tau[-1] * abs(popt[3]):.2g} periods of its fitted "
                f"frequency St = {abs(popt[3]):.4g} after t_min = {t_min:g}; admissible: a "
                "less damped run")
        raise ValueError(_too_short(t, t_min, abs(popt[3]), St_hint))
    err = np.sqrt(np.diag(pcov))
    return Oscillation(
        St_star=float(popt[3]), St_star_fit_err=float(err[3]), decay_rate=float(popt[2]),
        decay_rate_fit_err=float(err[2]), St_fft=f0, amplitude=float(abs(popt[1])),
        R_inf_fit_err=float(err[0]),
        R_inf=float(popt[0]), window=(float(t_min), float(t_max)),
    )


def _too_short(t: np.ndarray, t_min: float, f_record: float, St_hint: float | None) -> str:
    """The message for a record with fewer than 3 periods after t_min."""
    head = (f"the run ends at t = {t[-1]:g}, before 3 periods of its oscillation after "
            f"t_min = {t_min:g}")
    if St_hint is None:
        return (f"{head} (the record's own estimate, St ~ {f_record:.3g}, is not reliable on "
                "so short a record); admissible: a longer run")
    shortest, default = t[0] + 3.5 / St_hint, t[0] + 8.0 / St_hint  # skip 0.5 or 5, fit 3
    return (f"{head}; the natural frequency is about St* = {St_hint:.4g} (linear estimate), "
            f"so a fit needs a run to t >= {shortest:.3g} (t >= {default:.3g} to skip the "
            "first 5 periods); admissible: a longer run")


def forced_amplitudes(sol: Solution, *, periods: int | None = None) -> dict[str, float]:
    """Amplitudes of R(1, t) and p(1, t) at the forcing frequency, after the transient.

    Least squares of C + a cos(2 pi St t) + b sin(2 pi St t) over the last
    ``periods`` whole forcing periods (default: those in the second half of
    the run); amplitude sqrt(a^2 + b^2).
    """
    St = sol.scenario.St
    if sol.scenario.kind != "forced":
        raise ValueError(f"scenario = {sol.scenario.kind!r}; admissible: 'forced'")
    span = sol.t[-1] - sol.t[0]
    m = int(np.floor(0.5 * span * St)) if periods is None else int(periods)
    if m < 1 or m / St > span:
        raise ValueError(f"periods = {m} does not fit the run; admissible: 1..{int(span * St)}")
    w = sol.t >= sol.t[-1] - m / St - 1e-12
    tt = sol.t[w]
    basis = np.column_stack([np.ones_like(tt), np.cos(2 * np.pi * St * tt),
                             np.sin(2 * np.pi * St * tt)])
    out = {}
    for name, series in (("R_mid", sol.R_mid), ("p_mid", sol.p_mid)):
        _, a, b = np.linalg.lstsq(basis, series[w], rcond=None)[0]
        out[f"amp_{name}"] = float(np.hypot(a, b))
    return out
