"""Why IDA takes more steps with sensitivities in its error test: the measurements.

The default case (c = 50, gamma = 2, n = 200, relaxation from dp = 1). Prints

1. the weighted time derivatives: for the state's u, R, S and the sensitivities to c and
   gamma (as IDA weighs them: w = rtol |y| + atol, atol / |theta| for s; rtol 1e-6, atol
   1e-8), the median over t in [0.1, T] of the weighted RMS over the grid of
   d^k y / dt^k / w for k = 2, 3, 4 (the local error of a BDF step of order k - 1 is
   proportional to it), the same with w from max_t |y| (no zero crossings), and the share
   of the upper half of the wavenumbers in d^k y / dt^k (grid-scale content). From a
   trapezoid run at dt = 2e-4 with outputs at every step (smooth time differences);
2. the steady part: RMS over space and time of y and of y minus its time mean;
3. the linearised spectrum at t = 5 (the generalised eigenvalues of F_y + lambda F_y'),
   and for BDF orders 3, 4, 5 the step sizes h at which some of its damped oscillatory
   modes lie outside the method's region of absolute stability;
4. IDA's steps over [0, T] for p = 0, 1 (c), 3 (c, gamma, dp) at max_order 5, 4, 3 and
   rtol 1e-6, 1e-7 (CPU time too, single runs).

Run: ``python -m validation.sensitivity_steps [--t-end 1]`` (about 1 min).
"""

from __future__ import annotations

import argparse
import time

import numpy as np
import scipy.linalg as sl
from numpy.polynomial import polynomial as P

import artery_dae as ad
from artery_dae.problem import build_problem
from artery_dae.solvers.ida import IDAStepper

PHYSICS = ad.PhysicalParameters(c=50.0, gamma=2.0)
GRID = ad.GridParameters(n=200)
SCENARIO = ad.Scenario("relaxation", dp=1.0)
RTOL, ATOL = 1e-6, 1e-8


def weighted_derivatives(t_end: float) -> None:
    dt = 2e-4
    sol = ad.simulate(PHYSICS, GRID, SCENARIO, t_end=t_end, method="trapezoid",
                      options=ad.TrapezoidOptions(dt=dt), dt_out=dt,
                      sensitivities=("c", "gamma"))
    inner = slice(1, -1)
    groups = [("u", sol.u_midpoints, 1.0), ("R", sol.R[:, inner], 1.0),
              ("S", sol.S[:, inner], 1.0)]
    for name in ("c", "gamma"):
        theta = getattr(PHYSICS, name)
        groups += [(f"du/d{name}", sol.sensitivity(name, "u_midpoints"), theta),
                   (f"dR/d{name}", sol.sensitivity(name, "R")[:, inner], theta),
                   (f"dS/d{name}", sol.sensitivity(name, "S")[:, inner], theta)]
    t = sol.t
    print(f"1. weighted time derivatives (median over t in [0.1, {t_end:g}]): "
          "RMS_x(|d^k y/dt^k| / w), w = rtol |y| + atol/theta | w = rtol max_t|y| + "
          "atol/theta | upper-half-wavenumber share")
    for k in (2, 3, 4):
        print(f"  k = {k}")
        for label, y, theta in groups:
            d = y
            for _ in range(k):
                d = np.diff(d, axis=0) / dt
            mid = y[k // 2:k // 2 + d.shape[0]]
            late = t[k // 2:k // 2 + d.shape[0]] > 0.1
            w = RTOL * np.abs(mid) + ATOL / theta
            w_max = RTOL * np.abs(y).max(axis=0) + ATOL / theta
            r = np.sqrt(np.mean((d / w) ** 2, axis=1))
            r_max = np.sqrt(np.mean((d / w_max) ** 2, axis=1))
            spec = np.abs(np.fft.rfft(d - d.mean(axis=1, keepdims=True), axis=1)) ** 2
            high = spec[:, spec.shape[1] // 2:].sum(axis=1) / spec.sum(axis=1)
            print(f"    {label:10s} {np.median(r[late]):10.2e} {np.median(r_max[late]):10.2e}"
                  f"   {np.median(high[late]):.3f}")
    print("2. steady part (t > 0.1): RMS of y, RMS of y minus its time mean, their ratio")
    late = t > 0.1
    for label, y, _ in groups:
        y = y[late]
        rms = np.sqrt(np.mean(y ** 2))
        osc = np.sqrt(np.mean((y - y.mean(axis=0)) ** 2))
        print(f"    {label:10s} {rms:.3e} {osc:.3e} {osc / rms:.3f}")


def _bdf_unstable(k: int, z: complex) -> bool:
    """Whether h lambda = z lies outside BDF-k's region of absolute stability: the roots w
    = 1/zeta of sum_j (1 - w)^j / j = z must all have |w| >= 1."""
    c = np.zeros(k + 1, dtype=complex)
    c[0] = -z
    for j in range(1, k + 1):
        c[:j + 1] += P.polypow([1.0, -1.0], j) / j
    return bool(np.any(np.abs(np.roots(c[::-1])) < 1.0 - 1e-12))


def spectrum() -> None:
    problem = build_problem(PHYSICS, GRID, SCENARIO)
    model = problem.model
    state = {}
    advance = IDAStepper._advance_impl

    def keep(self, t_out):
        y, yp = advance(self, t_out)
        state["y"], state["yp"] = np.array(y), np.array(yp)
        return y, yp

    IDAStepper._advance_impl = keep
    try:
        ad.simulate(PHYSICS, GRID, SCENARIO, t_end=5.0, dt_out=0.5)
    finally:
        IDAStepper._advance_impl = advance
    J_y, J_yp = model.jacobian_values(5.0, state["y"], state["yp"])
    A = np.zeros((model.size, model.size))
    B = np.zeros_like(A)
    np.add.at(A, (model.rows, model.cols), J_y)
    np.add.at(B, (model.rows, model.cols), J_yp)
    lam = sl.eig(-A, B, right=False)
    lam = lam[np.isfinite(lam) & (np.abs(lam) < 1e12)]
    osc = np.sort_complex(lam[lam.imag > 1e-8])
    osc = osc[np.argsort(np.abs(osc))]
    angle = np.degrees(np.arctan2(osc.imag, -osc.real))
    print(f"3. spectrum at t = 5: {lam.size} finite eigenvalues, {osc.size} oscillatory pairs, "
          f"max Re {lam.real.max():.1e}")
    for i in (0, 1, 2, 5, 10, 20, 50, 100, osc.size - 1):
        if i < osc.size:
            print(f"    |lambda| {abs(osc[i]):9.3e}  damping ratio "
                  f"{-osc[i].real / abs(osc[i]):.2f}  angle from the negative real axis "
                  f"{angle[i]:.1f} deg")
    hs = np.geomspace(1e-5, 3e-2, 200)
    for k in (3, 4, 5):
        bad = [h for h in hs if any(_bdf_unstable(k, h * z) for z in osc[:60])]
        span = f"{min(bad):.2e} .. {max(bad):.2e}" if bad else "none"
        counts = ", ".join(f"h = {h:.1e}: {sum(_bdf_unstable(k, h * z) for z in osc)}"
                           for h in (7e-4, 1.4e-3, 2e-3, 3.5e-3))
        print(f"    BDF{k}: h with an unstable mode (60 slowest pairs, h in [1e-5, 3e-2]): "
              f"{span}; unstable pairs: {counts}")


def step_table(t_end: float) -> None:
    print(f"4. IDA's steps over [0, {t_end:g}] (single runs; CPU s of the time stepping)")
    for max_order in (5, 4, 3):
        for rtol in (1e-6, 1e-7):
            cells = []
            for names in ((), ("c",), ("c", "gamma", "dp")):
                t0 = time.process_time()
                sol = ad.simulate(PHYSICS, GRID, SCENARIO, t_end=t_end, dt_out=0.01,
                                  options=ad.IDAOptions(rtol=rtol, atol=ATOL,
                                                        max_order=max_order),
                                  sensitivities=names)
                cells.append(f"p = {len(names)}: {sol.stats['steps']:6d} steps "
                             f"{time.process_time() - t0:6.2f} s")
            print(f"    max_order {max_order}, rtol {rtol:g}: " + "; ".join(cells), flush=True)


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--t-end", type=float, default=1.0,
                        help="end of the runs of parts 1, 2 and 4 (default 1)")
    args = parser.parse_args(argv)
    weighted_derivatives(args.t_end)
    spectrum()
    step_table(args.t_end)


if __name__ == "__main__":
    main()
