"""Linear waves of the tube law: a small flow pulse's speed, its impedance, and the
reflection coefficient of a resistance outflow (issue 21).

Linearised about R = R_u = 1, u = 0, p = p_ref, the inviscid (M), (C) with the elastic
tube law p = p_ref + beta (R - 1) give

    u_t + p_x = 0,   R_t + u_x / 2 = 0,   p_t = beta R_t   =>   p_tt = (beta / 2) p_xx,

so c0 = sqrt(beta / 2); a right-going wave has u = p / c0, and since Q = R^2 u = u to
first order, p' = c0 Q' (the characteristic impedance c0 in the model's units). At a
resistance outflow p(L) - p_ref = R_T Q(L): with p = p_i + p_r and Q = (p_i - p_r) / c0,
the reflected over the incident pressure is Gamma = (R_T - c0) / (R_T + c0).

The run: a Gaussian pulse Q_in(t) = A exp(-(t - t0)^2 / (2 sigma^2)) at x = 0 (a
:class:`~artery_dae.flow_table.FlowTable`, written as CSV for the scenario's
q_in_file), a tube of length L = 20 (the pulse, about 10 sigma c0 = 6.3 long, separates
from its reflection at x = 16), beta = 20 (c0 = sqrt(10)), gamma = 0, Re None,
A = 1e-4 (the nonlinear corrections, u / c0 and R - 1, are 3e-5 and 2e-5: A = 1e-3 shifts
the crest speed by +3.5e-4), IDA at rtol 1e-9, atol 1e-9 A.

Measured (``python -m validation.tube_waves``; sigma = 0.2, crest times by parabolic
interpolation of the outputs every sigma / 20): the crest speed between x = 4 and x = 12
and the crest ratio p' / (c0 Q') at x = 4 converge at second order, as the staggered
grid's dispersion (group speed c0 cos(k dx / 2): -(dx / sigma_x)^2 / 8 at the pulse's
width sigma_x = c0 sigma) and the nodal mean of the midpoint velocities (+(dx /
sigma_x)^2 / 8 at the crest) predict:

    n     speed error   p'/(c0 Q') - 1
    100   -1.14e-2      1.30e-2
    200   -3.11e-3      3.14e-3
    400   -7.44e-4      7.56e-4
    800   -1.56e-4      1.68e-4

and the reflection coefficient at x = 16 (n = 200; n = 400 in brackets) is within 5e-3
(1.3e-3) of the theory for R_T / c0 in {0.5, 1, 2, 10}.
"""

from __future__ import annotations

import argparse
import os
from dataclasses import dataclass

import numpy as np

import artery_dae as ad

BETA = 20.0
C0 = float(np.sqrt(BETA / 2.0))
L = 20.0
P_REF = 10.0
#: The points of the speed (crest times) and of the reflection.
X_A, X_B, X_REFLECT = 4.0, 12.0, 16.0


@dataclass(frozen=True)
class Pulse:
    """The inflow Q_in(t) = amplitude exp(-(t - t0)^2 / (2 sigma^2)), t0 = 5 sigma."""

    amplitude: float = 1e-4
    sigma: float = 0.2

    @property
    def t0(self) -> float:
        return 5.0 * self.sigma

    def write(self, path: str | os.PathLike) -> str:
        """The table on [0, 12 sigma], 241 rows, as a CSV file (held after its end).

        The first row is 0, not A exp(-12.5): the start is then the tube at rest (the
        steady flow of a Q_in(0) of 1e-14 fails in ``problem.steady_flow``'s secant
        steps, a division by a zero change of the flow).
        """
        t = np.linspace(0.0, 12.0 * self.sigma, 241)
        Q = self.amplitude * np.exp(-0.5 * ((t - self.t0) / self.sigma) ** 2)
        Q[0] = 0.0
        np.savetxt(path, np.c_[t, Q], delimiter=",", header="t,Q", comments="")
        return os.fspath(path)


def pulse_run(n: int, r_out: float, table: str, pulse: Pulse, t_end: float | None = None,
              beta: float = BETA) -> ad.Solution:
    """The tube (length L, elastic, inviscid) under the pulse with a resistance r_out at
    p_out = p_ref, to ``t_end`` (default: the reflection's crest has passed x = 16)."""
    c0 = np.sqrt(beta / 2.0)
    physics = ad.PhysicalParameters(wall="tube", beta=beta, gamma=0.0, L=L, p_ref=P_REF)
    scenario = ad.Scenario(inflow="flow", q_in_file=table, outflow="resistance",
                           r_out=r_out, p_out=P_REF)
    if t_end is None:
        t_end = pulse.t0 + (2.0 * L - X_REFLECT) / c0 + 5.0 * pulse.sigma
    options = ad.IDAOptions(rtol=1e-9, atol=1e-9 * pulse.amplitude)
    return ad.simulate(physics, ad.GridParameters(n=n), scenario, t_end=t_end,
                       dt_out=pulse.sigma / 20.0, options=options)


def node(sol: ad.Solution, x: float) -> int:
    """The node at x (ValueError when x is not a node of the grid)."""
    k = int(np.argmin(np.abs(sol.x - x)))
    if abs(sol.x[k] - x) > 1e-9 * L:
        raise ValueError(f"x = {x!r} is not a node of the grid n = {sol.grid.n}")
    return k


def crest(t: np.ndarray, signal: np.ndarray) -> tuple[float, float]:
    """(time, value) of the extreme of |signal|, by the parabola through the sample of
    largest |signal| and its two neighbours (uniform t)."""
    i = int(np.argmax(np.abs(signal)))
    if i in (0, len(signal) - 1):
        raise ValueError(f"the extreme of the signal is its sample {i}, at an end of the "
                         f"window of {len(signal)}; admissible: an extreme inside it")
    a, b, c = signal[i - 1:i + 2]
    d = 0.5 * (a - c) / (a - 2.0 * b + c)
    return float(t[i] + d * (t[1] - t[0])), float(b - 0.25 * (a - c) * d)


def incident_window(sol: ad.Solution, x: float, pulse: Pulse) -> np.ndarray:
    """The output times before the pulse's reflection reaches x: its crest comes back at
    t0 + (2 L - x) / c0, its front 5 sigma earlier."""
    return sol.t < pulse.t0 + (2.0 * L - x) / C0 - 5.0 * pulse.sigma


def speed(sol: ad.Solution, pulse: Pulse) -> float:
    """The crest speed of p - p_ref between x = X_A and x = X_B."""
    ka, kb = node(sol, X_A), node(sol, X_B)
    w = incident_window(sol, X_B, pulse)
    ta, _ = crest(sol.t[w], sol.p[w, ka] - P_REF)
    tb, _ = crest(sol.t[w], sol.p[w, kb] - P_REF)
    return float((sol.x[kb] - sol.x[ka]) / (tb - ta))


def impedance(sol: ad.Solution, pulse: Pulse, x: float = X_A) -> tuple[float, float]:
    """(crest of p' over c0 crest of Q' at x, crest of p' at x over c0 A): both 1 in the
    linear theory."""
    k = node(sol, x)
    w = incident_window(sol, x, pulse)
    _, p_crest = crest(sol.t[w], sol.p[w, k] - P_REF)
    _, Q_crest = crest(sol.t[w], sol.flow_rate[w, k])
    return p_crest / (C0 * Q_crest), p_crest / (C0 * pulse.amplitude)


def reflection(sol: ad.Solution, pulse: Pulse, x: float = X_REFLECT) -> float:
    """The reflected over the incident crest of p - p_ref at x (signed), split at the time
    the incident crest reaches the outlet."""
    k = node(sol, x)
    s = sol.p[:, k] - P_REF
    split = sol.t < pulse.t0 + L / C0
    _, incident = crest(sol.t[split], s[split])
    _, reflected = crest(sol.t[~split], s[~split])
    return reflected / incident


def theory(r_out: float) -> float:
    """Gamma = (R_T - c0) / (R_T + c0)."""
    return (r_out - C0) / (r_out + C0)


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, nargs="+", default=[100, 200, 400])
    parser.add_argument("--amplitude", type=float, default=1e-4)
    parser.add_argument("--table", default="tube_pulse.csv")
    args = parser.parse_args(argv)
    pulse = Pulse(args.amplitude)
    table = pulse.write(args.table)
    print(f"c0 = {C0:.6f}; A = {pulse.amplitude:g}, sigma = {pulse.sigma:g}")
    print("n      speed/c0-1   p'/(c0 Q')-1  p'/(c0 A)-1  R_T/c0  Gamma     theory    error")
    for n in args.n:
        for ratio in (0.5, 1.0, 2.0, 10.0):
            sol = pulse_run(n, ratio * C0, table, pulse)
            G = reflection(sol, pulse)
            head = f"{n:<6d} " + (" " * 38 if ratio != 1.0 else
                                   f"{speed(sol, pulse) / C0 - 1:+.3e}   "
                                   + "  ".join(f"{r - 1:+.3e}" for r in
                                               impedance(sol, pulse)))
            print(f"{head}  {ratio:<6g}  {G:+.5f}  {theory(ratio * C0):+.5f}  "
                  f"{G - theory(ratio * C0):+.1e}")


if __name__ == "__main__":
    main()
