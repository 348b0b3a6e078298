"""An independent reference solver of the Boileau et al. (2015) benchmark's 1D equations.

It shares no numerics with ``artery_dae``: numpy only, and of the package it reads only the
inflows' Fourier coefficients (``artery_dae/scenes/data/*_inflow_fourier.csv``, the
benchmark's formulas as transcribed in STARFiSh; provenance in that folder's README). The
other inputs are typed in from the paper's tables (``/work/shared/scenes/SCENES.md``,
Boileau E., Nithiarasu P., Blanco P. J., Mueller L. O., Fossan F. E., Hellevik L. R.,
Donders W. P., Huberts W., Willemet M., Alastruey J., "A benchmark study of numerical
schemes for one-dimensional arterial blood flow modelling", Int. J. Numer. Meth. Biomed.
Eng. 31 (2015) e02732, doi:10.1002/cnm.2732).

The model (every code of the study solves it), unknowns A(x, t) and Q(x, t):

    A_t + Q_x = 0,
    Q_t + (Q^2 / A + beta A^(3/2) / (3 rho))_x = -K Q / A,   K = 2 (zeta + 2) pi mu / rho,
    P = P_d + beta (sqrt(A) - sqrt(A_d)),                   beta = (4/3) sqrt(pi) E h / A_d,

(alpha = 1; the pressure term (A / rho) P_x is the flux's beta A^(3/2) / (3 rho) for a
uniform beta). The scheme: nodes x_j = j dx, j = 0..N, the two-step Lax-Wendroff
(Richtmyer) scheme (or MacCormack, ``--scheme maccormack``) with the source in both steps,
a fixed step dt = T / M at CFL <= 0.9 (checked every step). The ends by characteristics:
the Riemann invariants W1,2 = u +- 4 c, c = sqrt(beta sqrt(A) / (2 rho)), dW/dt = -K u / A
along dx/dt = u +- c; the outgoing one is interpolated at its foot at the old time.
Inlet: Q(0, t) prescribed, A from W2. Outlet: the three-element Windkessel
P(L) = P_c + R1 Q(L), C dP_c/dt = Q(L) - (P_c - P_out) / R2 (trapezoidal in time) with W1;
or (the single pulse) non-reflecting, W2 at its rest value.

Parts (``python -m validation.benchmark_reference PART``):

``linear``     the single pulse (L = 10 m) against linear theory: the crest speed between
               x = 0 and 5 m against c0, the inlet crest against Z0 Q_max, the viscous
               attenuation against exp(-(zeta + 2) pi mu x / (rho c0 A_d)); three grids.
``benchmark``  CCA and UTA until the cycle-to-cycle change of the midpoint pressure is
               below 1e-4 of its pulse pressure, on dx = 2.5, 1.25, 0.625 mm (each finer
               grid starts from the coarser one's periodic state, the coarsest from the
               mean-flow state); the midpoint's P min, P max, Q max, dr max, the inlet's
               and outlet's extremes, and the differences from artery_dae's numbers and
               the 3D reference.
``variants``   the UTA's sensitivity: zeta 2 against 9, the inflow's S = 5e-4 (openBF's)
               against pi 0.0126^2, the scheme (MacCormack), at one grid (--dx).
"""

from __future__ import annotations

import argparse
import math
import re
import time
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

DATA = Path(__file__).resolve().parent.parent / "artery_dae" / "scenes" / "data"

#: artery_dae's midpoint numbers over the last cycle (``python -m validation.scenes
#: benchmark --n 200 --gamma 0``, as the lead's brief gives them): P in kPa, Q in ml/s,
#: dr = max r - r_d in mm (validation/scenes.py's dr_max_mm).
PACKAGE = {
    "CCA": {"P_min": 10.9379, "P_max": 16.5668, "Q_max": 12.1874, "dr_max": 0.1811},
    "UTA": {"P_min": 9.6058, "P_max": 16.3211, "Q_max": 461.78, "dr_max": 1.5423},
}
#: artery_dae's outputs a cycle (the scenes' samples_per_cycle, 5 ms): its extremes are
#: those of these samples, so the comparison also takes this solver's at the same times.
SAMPLES = {"CCA": 220, "UTA": 191}
#: The 3D reference at the midpoint over the last cycle (Boileau et al. 2015; SCENES.md).
REFERENCE_3D = {
    "CCA": {"P_min": 10.908, "P_max": 16.610, "Q_max": 12.26, "dr_max": 0.184},
    "UTA": {"P_min": 9.516, "P_max": 16.406, "Q_max": 489.2, "dr_max": 1.58},
}


@dataclass(frozen=True)
class Case:
    """One vessel of the benchmark, SI units (SCENES.md's table)."""

    name: str
    L: float  # m
    r_d: float  # m
    h: float  # m
    E: float  # Pa
    P_d: float  # Pa
    rho: float  # kg/m^3
    mu: float  # Pa s
    zeta: float
    R1: float = 0.0  # Pa s/m^3; R1 = R2 = C = 0: a non-reflecting outlet
    R2: float = 0.0
    C: float = 0.0  # m^3/Pa
    P_out: float = 0.0
    series: str = ""  # the Fourier inflow's file prefix; "" the single pulse
    S: float | None = None  # overrides the formula file's scale S (m^3/s)

    @property
    def A_d(self) -> float:
        return math.pi * self.r_d**2

    @property
    def beta(self) -> float:
        return 4.0 / 3.0 * math.sqrt(math.pi) * self.E * self.h / self.A_d

    @property
    def c0(self) -> float:
        return math.sqrt(2.0 * self.E * self.h / (3.0 * self.rho * self.r_d))

    @property
    def K(self) -> float:
        return 2.0 * (self.zeta + 2.0) * math.pi * self.mu / self.rho


CCA = Case("CCA", L=0.126, r_d=3.0e-3, h=0.3e-3, E=700e3, P_d=10.933e3, rho=1060.0,
           mu=4e-3, zeta=2.0, R1=2.4875e8, R2=1.8697e9, C=1.7529e-10, series="cca")
UTA = Case("UTA", L=0.24137, r_d=12.0e-3, h=1.2e-3, E=400e3, P_d=2.84e5 / 3.0 * 0.1,
           rho=1060.0, mu=4e-3, zeta=9.0, R1=1.1752e7, R2=1.1167e8, C=1.0163e-8,
           series="uta")
PULSE = Case("pulse", L=10.0, r_d=10e-3, h=1.5e-3, E=400e3, P_d=0.0, rho=1050.0, mu=0.0,
             zeta=9.0)


REFERENCE_CASES = {"CCA": CCA, "UTA": UTA}


class Fourier:
    """Q(t) = S (a0 + sum_k a_k sin(2 pi k t / T + phi_k)) from ``<series>_inflow_fourier.csv``."""

    def __init__(self, series: str, S: float | None = None) -> None:
        path = DATA / f"{series}_inflow_fourier.csv"
        head = path.read_text().splitlines()[0]
        self.T = float(re.search(r"T = ([0-9.eE+-]+) s", head).group(1))
        self.a0 = float(re.search(r"a0 = ([0-9.eE+-]+)", head).group(1))
        s_text = re.search(r"S = ([^;]+);", head).group(1).strip()
        m = re.fullmatch(r"pi\*([0-9.eE+-]+)\*\*2", s_text)
        s_file = math.pi * float(m.group(1)) ** 2 if m else float(s_text)
        self.S = s_file if S is None else S
        k, a, phi = np.loadtxt(path, delimiter=",", skiprows=2, unpack=True)
        self.k, self.a, self.phi = k, a, phi

    def __call__(self, t: np.ndarray) -> np.ndarray:
        t = np.asarray(t, dtype=float)
        arg = 2 * np.pi * np.multiply.outer(t, self.k) / self.T + self.phi
        return self.S * (self.a0 + np.sin(arg) @ self.a)


# ---------------------------------------------------------------------------------------
# The scheme


class Solver:
    """The two-step Lax-Wendroff (or MacCormack) scheme with characteristic ends."""

    def __init__(self, case: Case, n_cells: int, dt: float, scheme: str = "lw") -> None:
        if scheme not in ("lw", "maccormack"):
            raise ValueError(f"scheme = {scheme!r}: admissible 'lw' or 'maccormack'")
        self.case, self.N, self.dt, self.scheme = case, n_cells, dt, scheme
        self.dx = case.L / n_cells
        self.x = np.linspace(0.0, case.L, n_cells + 1)
        self.b3 = case.beta / (3.0 * case.rho)
        self.k = math.sqrt(case.beta / (2.0 * case.rho))  # c = k A^(1/4)
        self.sqAd = math.sqrt(case.A_d)
        self.max_cfl = 0.0

    # tube law and its wave speed
    def pressure(self, A):
        return self.case.P_d + self.case.beta * (np.sqrt(A) - self.sqAd)

    def area(self, P):
        return (self.sqAd + (P - self.case.P_d) / self.case.beta) ** 2

    def speed(self, A):
        return self.k * np.sqrt(np.sqrt(A))

    def _flux2(self, A, Q):
        return Q * Q / A + self.b3 * A * np.sqrt(A)

    def interior(self, A: np.ndarray, Q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """New A, Q at the interior nodes 1..N-1 (the ends are the characteristics')."""
        r, dt, K = self.dt / self.dx, self.dt, self.case.K
        F2 = self._flux2(A, Q)
        s = -K * Q / A
        if self.scheme == "lw":
            Ah = 0.5 * (A[:-1] + A[1:]) - 0.5 * r * (Q[1:] - Q[:-1])
            Qh = (0.5 * (Q[:-1] + Q[1:]) - 0.5 * r * (F2[1:] - F2[:-1])
                  + 0.25 * dt * (s[:-1] + s[1:]))
            F2h = self._flux2(Ah, Qh)
            sh = -K * Qh / Ah
            An = A[1:-1] - r * (Qh[1:] - Qh[:-1])
            Qn = Q[1:-1] - r * (F2h[1:] - F2h[:-1]) + 0.5 * dt * (sh[1:] + sh[:-1])
            return An, Qn
        # MacCormack: forward predictor at 0..N-1, backward corrector at 1..N-1
        Ap = A[:-1] - r * (Q[1:] - Q[:-1])
        Qp = Q[:-1] - r * (F2[1:] - F2[:-1]) + dt * s[:-1]
        F2p = self._flux2(Ap, Qp)
        sp = -K * Qp / Ap
        An = 0.5 * (A[1:-1] + Ap[1:] - r * (Qp[1:] - Qp[:-1]))
        Qn = 0.5 * (Q[1:-1] + Qp[1:] - r * (F2p[1:] - F2p[:-1]) + dt * sp[1:])
        return An, Qn

    def _foot(self, A, Q, end: int) -> float:
        """The outgoing invariant at the end node (0 or N), one step on: its value at the
        characteristic's foot (linear interpolation at the old time) plus the friction."""
        dt, K, k, dx = self.dt, self.case.K, self.k, self.dx
        i, j, sign = (0, 1, -1.0) if end == 0 else (self.N, self.N - 1, 1.0)
        u_i, u_j = Q[i] / A[i], Q[j] / A[j]
        c_i = k * A[i] ** 0.25
        lam = u_i + sign * c_i  # u - c at the inlet (< 0), u + c at the outlet (> 0)
        theta = abs(lam) * dt / dx  # the foot's distance from the end node, in cells
        self.max_cfl = max(self.max_cfl, theta)
        Af = A[i] + theta * (A[j] - A[i])
        uf = u_i + theta * (u_j - u_i)
        return uf + sign * 4.0 * k * Af**0.25 - dt * K * uf / Af

    def inlet(self, A, Q, Q_in: float) -> tuple[float, float]:
        """A at x = 0 from W2 = Q_in / A - 4 k A^(1/4) (decreasing in A: one root)."""
        W2, k = self._foot(A, Q, 0), self.k
        a = A[0]
        for _ in range(30):
            f = Q_in / a - 4.0 * k * a**0.25 - W2
            fp = -Q_in / a**2 - k * a**-0.75
            step = f / fp
            a -= step
            if abs(step) < 1e-14 * a:
                break
        return a, Q_in

    def outlet(self, A, Q, Pc: float) -> tuple[float, float, float]:
        """A, Q and the capacitor's P_c at x = L, one step on."""
        c, k, dt = self.case, self.k, self.dt
        W1 = self._foot(A, Q, 1)
        if c.C == 0.0:  # non-reflecting: W2 at its rest value -4 c(A_d)
            W2 = -4.0 * k * c.A_d**0.25
            a = ((W1 - W2) / (8.0 * k)) ** 4
            return a, 0.5 * (W1 + W2) * a, Pc
        # trapezoidal capacitor: P_c' = p + q Q'
        g = c.C / dt + 0.5 / c.R2
        p = (c.C / dt * Pc + 0.5 * Q[-1] - (0.5 * Pc - c.P_out) / c.R2) / g
        q = 0.5 / g
        a = A[-1]
        for _ in range(30):
            qa = a * (W1 - 4.0 * k * a**0.25)
            dqa = W1 - 5.0 * k * a**0.25
            f = c.P_d + c.beta * (math.sqrt(a) - self.sqAd) - p - (q + c.R1) * qa
            fp = 0.5 * c.beta / math.sqrt(a) - (q + c.R1) * dqa
            step = f / fp
            a -= step
            if abs(step) < 1e-14 * a:
                break
        qa = a * (W1 - 4.0 * k * a**0.25)
        return a, qa, p + q * qa

    def step(self, A, Q, Pc: float, Q_in: float) -> tuple[np.ndarray, np.ndarray, float]:
        An, Qn = self.interior(A, Q)
        a0, q0 = self.inlet(A, Q, Q_in)
        aL, qL, Pc = self.outlet(A, Q, Pc)
        return np.concatenate(([a0], An, [aL])), np.concatenate(([q0], Qn, [qL])), Pc

    def check_cfl(self, A, Q) -> None:
        cfl = float(np.max(np.abs(Q / A) + self.speed(A))) * self.dt / self.dx
        self.max_cfl = max(self.max_cfl, cfl)
        if cfl > 0.95:
            raise RuntimeError(f"CFL {cfl:.3f} > 0.95 (dx {self.dx:g} m, dt {self.dt:g} s)")


# ---------------------------------------------------------------------------------------
# The periodic cases


def periodic(case: Case, dx: float, cfl: float = 0.9, tol: float = 1e-4,
             max_cycles: int = 80, start: dict | None = None, scheme: str = "lw") -> dict:
    """Whole cycles until max |P_mid(cycle) - P_mid(cycle before)| < tol (max - min) P_mid.

    ``start``: a previous result (its final state is interpolated onto this grid), else the
    mean-flow state (Q = mean Q_in, P = (R1 + R2) mean Q_in + P_out, P_c = R2 mean Q_in).
    """
    inflow = Fourier(case.series, case.S)
    T = inflow.T
    n_cells = 2 * max(1, round(case.L / dx / 2))  # even: the midpoint is a node
    dx = case.L / n_cells
    # the largest |u| + c: the inflow's peak speed plus c at 1.8 P_d (a bound, checked)
    q_peak = float(np.max(np.abs(inflow(np.linspace(0, T, 2001)))))
    A_lo = math.pi * (0.9 * case.r_d) ** 2
    beta, rho = case.beta, case.rho
    c_hi = math.sqrt(beta * (math.sqrt(case.A_d) + 0.8 * case.P_d / beta) / (2 * rho))
    M = math.ceil(T / (cfl * dx / (q_peak / A_lo + c_hi)))
    dt = T / M
    sol = Solver(case, n_cells, dt, scheme)
    t_steps = np.arange(M + 1) * dt
    q_in = inflow(t_steps)  # one period; dt divides T, so it repeats exactly
    if start is None:
        qm = inflow.S * inflow.a0
        P0 = case.P_out + (case.R1 + case.R2) * qm
        A = np.full(n_cells + 1, sol.area(P0))
        Q = np.full(n_cells + 1, qm)
        Pc = case.P_out + case.R2 * qm
    else:
        A = np.interp(sol.x, start["x"], start["A"])
        Q = np.interp(sol.x, start["x"], start["Q"])
        Pc = start["Pc"]
    mid = n_cells // 2
    rec = {key: np.empty(M) for key in ("A_in", "A_mid", "Q_mid", "A_out", "Q_out")}
    previous, changes = None, []
    cpu = time.process_time()
    for _cycle in range(max_cycles):
        for m in range(M):
            A, Q, Pc = sol.step(A, Q, Pc, float(q_in[m + 1]))
            rec["A_in"][m], rec["A_mid"][m], rec["Q_mid"][m] = A[0], A[mid], Q[mid]
            rec["A_out"][m], rec["Q_out"][m] = A[-1], Q[-1]
            if m % 64 == 0:
                sol.check_cfl(A, Q)
        P_mid = sol.pressure(rec["A_mid"])
        if previous is not None:
            changes.append(float(np.max(np.abs(P_mid - previous)) / np.ptp(P_mid)))
            if changes[-1] < tol:
                break
        previous = P_mid.copy()
    else:
        raise RuntimeError(f"{case.name}: not periodic after {max_cycles} cycles "
                           f"(changes {changes[-3:]})")
    r_mid = np.sqrt(rec["A_mid"] / math.pi)
    P_in, P_out = sol.pressure(rec["A_in"]), sol.pressure(rec["A_out"])
    return {
        "case": case.name, "dx_mm": dx * 1e3, "n_cells": n_cells, "dt": dt, "M": M,
        "cfl": sol.max_cfl, "cycles": len(changes) + 1, "changes": changes,
        "cpu": time.process_time() - cpu,
        "P_min": float(P_mid.min()) / 1e3, "P_max": float(P_mid.max()) / 1e3,
        "Q_max": float(rec["Q_mid"].max()) * 1e6,
        "dr_max": float(r_mid.max() - case.r_d) * 1e3,
        "dr_range": float(np.ptp(r_mid)) * 1e3,
        "P_mean": float(P_mid.mean()) / 1e3,
        "P_in": (float(P_in.min()) / 1e3, float(P_in.max()) / 1e3),
        "Q_in": (float(q_in[1:].min()) * 1e6, float(q_in[1:].max()) * 1e6),
        "P_out": (float(P_out.min()) / 1e3, float(P_out.max()) / 1e3),
        "Q_out": (float(rec["Q_out"].min()) * 1e6, float(rec["Q_out"].max()) * 1e6),
        "t": (np.arange(M) + 1) * dt, "T": T,
        "P_mid_series": P_mid, "Q_mid_series": rec["Q_mid"].copy(), "r_mid_series": r_mid,
        "x": sol.x, "A": A, "Q": Q, "Pc": Pc,
    }


FAILED: list[str] = []


def _check(ok: bool, what: str) -> None:
    """Print a self-check's outcome; a failed one makes the script exit with status 1."""
    print(f"  check {'passed' if ok else 'FAILED'}: {what}")
    if not ok:
        FAILED.append(what)


def _pct(a: float, b: float) -> str:
    return f"{100.0 * (a - b) / b:+.2f} %"


def print_case(runs: list[dict]) -> None:
    name = runs[0]["case"]
    print(f"\n{name}: midpoint, last cycle (P kPa, Q ml/s, dr = max r - r_d mm)")
    print("max|dP|, max|dQ|: the midpoint waveform's largest difference from the finest grid's "
          "over the cycle (Pa, ml/s)")
    print("| dx (mm) | N | dt (us) | CFL | cycles | last change | CPU s | P min | P max | "
          "Q max | dr max | dr (max - min) | max|dP| | max|dQ| |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    fine = runs[-1]
    errors = []
    for r in runs:
        dP = np.interp(r["t"], fine["t"], fine["P_mid_series"], period=fine["T"])
        dQ = np.interp(r["t"], fine["t"], fine["Q_mid_series"], period=fine["T"])
        eP = float(np.max(np.abs(r["P_mid_series"] - dP)))
        eQ = float(np.max(np.abs(r["Q_mid_series"] - dQ))) * 1e6
        errors.append(eP)
        print(f"| {r['dx_mm']:.4f} | {r['n_cells']} | {r['dt'] * 1e6:.2f} | {r['cfl']:.3f} | "
              f"{r['cycles']} | {r['changes'][-1]:.1e} | {r['cpu']:.0f} | {r['P_min']:.5f} | "
              f"{r['P_max']:.5f} | {r['Q_max']:.4f} | {r['dr_max']:.5f} | "
              f"{r['dr_range']:.5f} | {eP:.3g} | {eQ:.3g} |")
    if len(runs) >= 3:
        # observed order and Richardson extrapolation of each number from the last three
        print("| extrapolated (order) | | | | | | |", end="")
        for key in ("P_min", "P_max", "Q_max", "dr_max", "dr_range"):
            f1, f2, f3 = (runs[-3][key], runs[-2][key], runs[-1][key])
            d1, d2 = f2 - f1, f3 - f2
            p = math.log2(abs(d1 / d2)) if d2 != 0 and d1 != 0 else float("nan")
            ext = f3 + d2 / (2**2 - 1)  # second-order scheme
            print(f" {ext:.5f} ({p:.1f}) |", end="")
        print(" | |")
    if len(runs) >= 3:
        _check(all(b < 0.5 * a for a, b in zip(errors[:-2], errors[1:-1], strict=True)),
               f"{name}: each refinement at least halves the midpoint pressure's distance "
               "from the finest grid's")
    _check(max(r["cfl"] for r in runs) <= 0.9, f"{name}: CFL <= 0.9 on every grid")
    ts = np.arange(SAMPLES[name]) * fine["T"] / SAMPLES[name]
    at = {k: np.interp(ts, fine["t"], fine[f"{k}_mid_series"], period=fine["T"])
          for k in ("P", "Q", "r")}
    sampled = {"P_min": at["P"].min() / 1e3, "P_max": at["P"].max() / 1e3,
               "Q_max": at["Q"].max() * 1e6,
               "dr_max": (at["r"].max() - REFERENCE_CASES[name].r_d) * 1e3}
    print(f"\n{name}, finest grid: differences (5 ms: this solver's waveform at "
          f"artery_dae's {SAMPLES[name]} output times a cycle)")
    print("| | this solver | at 5 ms | artery_dae | this (5 ms) - artery_dae | 3D | "
          "this - 3D | artery_dae - 3D |")
    print("|---|---|---|---|---|---|---|---|")
    for key in ("P_min", "P_max", "Q_max", "dr_max"):
        ours, pkg, ref = fine[key], PACKAGE[name][key], REFERENCE_3D[name][key]
        print(f"| {key} | {ours:.4f} | {sampled[key]:.4f} | {pkg:.4f} | "
              f"{_pct(sampled[key], pkg)} | {ref} | {_pct(ours, ref)} | {_pct(pkg, ref)} |")
    print(f"\n{name}, finest grid: the ends (min, max) and the midpoint's mean pressure "
          f"{fine['P_mean']:.4f} kPa")
    for key, unit in (("P_in", "kPa"), ("Q_in", "ml/s"), ("P_out", "kPa"), ("Q_out", "ml/s")):
        lo, hi = fine[key]
        print(f"  {key}: {lo:.4f} .. {hi:.4f} {unit}")
    print(f"  cycle changes: {', '.join(f'{c:.1e}' for c in fine['changes'])}")


def benchmark(dxs: list[float], cases: list[Case], tol: float = 1e-4) -> dict:
    out = {}
    for case in cases:
        runs, start = [], None
        for dx in dxs:
            r = periodic(case, dx, tol=tol, start=start)
            runs.append(r)
            start = r
            print(f"  {case.name} dx {r['dx_mm']:.4f} mm: {r['cycles']} cycles, "
                  f"{r['cpu']:.0f} s CPU, Q max {r['Q_max']:.3f}", flush=True)
        print_case(runs)
        out[case.name] = runs
    return out


def variants(dx: float, tol: float = 1e-4) -> None:
    """The UTA's midpoint numbers with zeta 2, openBF's S = 5e-4, no friction, openBF's
    zero-pressure tube law, and MacCormack, each from the base run's periodic state."""
    base = periodic(UTA, dx, tol=tol)
    runs = [
        ("as the benchmark (zeta 9, S = pi 0.0126^2, LW)", base),
        ("zeta = 2", periodic(replace(UTA, zeta=2.0), dx, tol=tol, start=base)),
        ("S = 5e-4 (openBF's table)", periodic(replace(UTA, S=5e-4), dx, tol=tol, start=base)),
        ("inviscid (mu = 0)", periodic(replace(UTA, mu=0.0), dx, tol=tol, start=base)),
        # openBF's models/boileau2015/uta/uta.yaml: the tube law from its zero-pressure
        # radius and thickness, R0 = 9.87 mm, h0 = 0.82 mm (r = 11.98 mm at P_d)
        ("openBF's R0 9.87 mm, h0 0.82 mm, P = 0 at R0",
         periodic(replace(UTA, r_d=9.87e-3, h=0.82e-3, P_d=0.0), dx, tol=tol, start=base)),
        ("MacCormack", periodic(UTA, dx, tol=tol, start=base, scheme="maccormack")),
    ]
    print(f"\nUTA variants at dx = {base['dx_mm']:.4f} mm (midpoint, last cycle; dr (max - "
          "min), as openBF's r_d is not 12 mm)")
    print("| variant | P min | P max | Q max | dr (max - min) | Q max vs base |")
    print("|---|---|---|---|---|---|")
    for label, r in runs:
        print(f"| {label} | {r['P_min']:.4f} | {r['P_max']:.4f} | {r['Q_max']:.3f} | "
              f"{r['dr_range']:.4f} | {_pct(r['Q_max'], base['Q_max'])} |")


# ---------------------------------------------------------------------------------------
# Linear theory: the single pulse


def _crest(t: np.ndarray, y: np.ndarray) -> tuple[float, float]:
    """The crest (time, value) from the parabola through the largest sample and neighbours."""
    i = int(np.argmax(y))
    y0, y1, y2 = y[i - 1], y[i], y[i + 1]
    d = y0 - 2 * y1 + y2
    s = 0.5 * (y0 - y2) / d
    return float(t[i] + s * (t[1] - t[0])), float(y1 - 0.25 * (y0 - y2) * s)


def linear(dxs: list[float], t_end: float = 1.0, cfl: float = 0.9) -> None:
    x_probe = 5.0
    print("\nSingle pulse (L = 10 m, non-reflecting outlet): crests at x = 0 and 5 m")
    print("| dx (mm) | mu | speed vs c0 | inlet crest vs Z0 Q_max | attenuation (theory) | "
          "CPU s |")
    print("|---|---|---|---|---|---|")
    for dx in dxs:
        for mu in (0.0, 4e-3):
            case = replace(PULSE, mu=mu)
            n_cells = round(case.L / dx)
            dt = cfl * dx / (1.05 * case.c0)
            M = math.ceil(t_end / dt)
            sol = Solver(case, n_cells, dt)
            j = round(x_probe / sol.dx)
            A = np.full(n_cells + 1, case.A_d)
            Q = np.zeros(n_cells + 1)
            t = np.arange(1, M + 1) * dt
            q_in = 1e-6 * np.exp(-1e4 * (t - 0.05) ** 2)
            p0, p5 = np.empty(M), np.empty(M)
            cpu = time.process_time()
            for m in range(M):
                A, Q, _ = sol.step(A, Q, 0.0, float(q_in[m]))
                p0[m], p5[m] = A[0], A[j]
            cpu = time.process_time() - cpu
            sol.check_cfl(A, Q)
            t0, c0_ = _crest(t, sol.pressure(p0))
            t5, c5_ = _crest(t, sol.pressure(p5))
            speed = sol.x[j] / (t5 - t0)
            Z0q = case.rho * case.c0 / case.A_d * 1e-6
            theory = math.exp(-(case.zeta + 2) * math.pi * mu * sol.x[j]
                              / (case.rho * case.c0 * case.A_d))
            last = (speed / case.c0 - 1, c0_ / Z0q - 1, c5_ / c0_ / theory - 1)
            print(f"| {dx * 1e3:g} | {mu * 1e3:g} mPa s | {speed:.4f} m/s "
                  f"({_pct(speed, case.c0)}) | {c0_:.4f} Pa ({_pct(c0_, Z0q)}) | "
                  f"{c5_ / c0_:.5f} ({theory:.5f}, {_pct(c5_ / c0_, theory)}) | {cpu:.1f} |")
            if dx == min(dxs):
                _check(abs(last[0]) < 2e-3 and abs(last[1]) < 5e-3 and abs(last[2]) < 5e-3,
                       f"dx {dx * 1e3:g} mm, mu {mu * 1e3:g} mPa s: speed within 0.2 % of "
                       "c0, inlet crest and attenuation within 0.5 % of linear theory")
    print(f"c0 = {PULSE.c0:.4f} m/s, Z0 Q_max = "
          f"{PULSE.rho * PULSE.c0 / PULSE.A_d * 1e-6:.4f} Pa; the pulse's own crest speed "
          "exceeds c0 by about (5/4) u_max (u_max / c0 = 5e-4: +0.06 %)")


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("part", choices=("linear", "benchmark", "variants"))
    parser.add_argument("--dx", type=float, nargs="+", default=None,
                        help="grid spacings in mm (benchmark: 2.5 1.25 0.625; linear: "
                             "10 5 2.5; variants: 1.25)")
    parser.add_argument("--cases", nargs="+", default=["CCA", "UTA"], choices=("CCA", "UTA"))
    parser.add_argument("--tol", type=float, default=1e-4,
                        help="periodic when the midpoint pressure's cycle-to-cycle change "
                             "is below tol of its pulse pressure (default 1e-4)")
    args = parser.parse_args(argv)
    if args.part == "linear":
        linear([d * 1e-3 for d in (args.dx or [10.0, 5.0, 2.5])])
    elif args.part == "benchmark":
        cases = [REFERENCE_CASES[c] for c in args.cases]
        benchmark([d * 1e-3 for d in (args.dx or [2.5, 1.25, 0.625])], cases, args.tol)
    else:
        variants((args.dx or [1.25])[0] * 1e-3, args.tol)
    if FAILED:
        raise SystemExit(f"{len(FAILED)} check(s) failed: {'; '.join(FAILED)}")


if __name__ == "__main__":
    main()
