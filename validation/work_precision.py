"""Work-precision diagrams: error against CPU time for every integrator, per case and layout.

Cases (``--cases``; the names say case, layout):

- ``default-staggered``: the default relaxation run (c = 50, gamma = 2, n = 200,
  t in [0, 10]) in the default layout;
- ``stiff-staggered``: c = 1000 (stiffer wall, faster waves: St* = 27), on
  t in [0, 1];
- ``default-paper``, ``stiff-paper``: the same two in the paper's layout, on
  t in [0, 1] (the paper's layout needs ~17 000 IDA steps per unit time at
  n = 200, so its reference at rtol 1e-11 on [0, 10] would take hours).

Methods:

- IDA (this project: analytic banded Jacobian) at rtol = 1e-3 ... 1e-10
  (atol = rtol / 100; down to 10 times the reference's rtol), with
  max_order 5 and with max_order 2;
- the trapezoidal rule at dt = 8e-3 ... 1.25e-4 (halving);
- scipy.integrate.solve_ivp, BDF and Radau, on the same semi-discrete model
  written as an ODE (``artery_dae/studies/ode_form.py``) with its exact dense Jacobian (the ODE
  Jacobian is not sparse, see there), rtol = 1e-3 ... 1e-7, atol = rtol / 100;
  staggered layout only (on the paper's layout a single run would take tens of
  minutes: its stiff undamped modes force ~17 000 steps per unit time).

Reference: IDA at rtol 1e-11 (atol 1e-13) on the same grid; 1e-10 at c = 1000,
where rtol 1e-11 meets the round-off of the residual (tensions of order
c e^Q) and IDA's step collapses (5 million steps to t = 0.69). Checked against
the Richardson extrapolation (4 R_(dt/2) - R_dt) / 3 of the final-time
profiles of the two finest trapezoid runs (printed; ``--no-reference-check``
skips it).

Errors, in R at all nodes, as SciML's work-precision diagrams do with two
measures: the final-time error max_x |R(x, T) - R_ref(x, T)| and the L2 error
over the output times, sqrt(mean over t and x of (R - R_ref)^2), with outputs
every 0.1 (0.01 on [0, 1]). CPU time is ``time.process_time`` of the solve
(the problem set-up excluded), the median of ``--repeat`` runs for runs below
10 s, one run above. Every run,
solve_ivp's too, has a wall limit (``--max-wall``); a run that hits it or
fails is recorded with its reason and drawn as missing.

A thin caller of :func:`artery_dae.studies.work_precision` (the study of
``artery-dae compare``, for any case): each point is appended to
``validation/out/work_precision_{case}.csv`` as soon as it is measured, and
``work_precision_{case}.png`` shows both error measures against CPU time.

Run: ``python -m validation.work_precision [--cases default-staggered ...] [--repeat 3]``.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

from artery_dae import RunSpec, studies
from artery_dae.run import build_run

OUT = Path(__file__).parent / "out"
#: name -> (c, layout, t_end, rtol of the reference)
CASES = {
    "default-staggered": (50.0, "staggered", 10.0, 1e-11),
    "stiff-staggered": (1000.0, "staggered", 1.0, 1e-10),
    "default-paper": (50.0, "paper", 1.0, 1e-11),
    "stiff-paper": (1000.0, "paper", 1.0, 1e-10),
}
IDA_RTOLS = (1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10)
TRAP_DTS = (8e-3, 4e-3, 2e-3, 1e-3, 5e-4, 2.5e-4, 1.25e-4)
IVP_RTOLS = (1e-3, 1e-4, 1e-5, 1e-6, 1e-7)


def case_spec(name: str) -> RunSpec:
    c, layout, t_end, _ = CASES[name]
    return RunSpec(c=c, gamma=2.0, n=200, layout=layout, t_end=t_end,
                   dt_out=0.1 if t_end >= 5 else 0.01)


def methods(name: str) -> list[studies.Method]:
    _, layout, _, ref_rtol = CASES[name]
    rtols = [r for r in IDA_RTOLS if r >= 10 * ref_rtol]
    # solve_ivp on the paper's layout: tens of minutes a run (its undamped stiff modes).
    ivp = IVP_RTOLS if layout == "staggered" else ()
    return studies.default_methods(ida_rtols=rtols, max_orders=(5, 2), dts=TRAP_DTS,
                                   ivp_rtols=ivp)


def check_reference(spec: RunSpec, reference) -> None:
    """The reference's final profile against the Richardson extrapolation of the two
    finest trapezoid runs."""
    result = studies.convergence(spec.replace(method="trapezoid"), ["R_final"],
                                 dts=TRAP_DTS[-2:], expected_order=2.0)
    gap = np.max(np.abs(result.quantities["R_final"].extrapolated - reference.R[-1]))
    print(f"[{spec.label()}] reference against the Richardson-extrapolated trapezoid "
          f"(dt = {TRAP_DTS[-2]:g}, {TRAP_DTS[-1]:g}): final-time max |dR| = {gap:.2e}",
          flush=True)


def run_case(name: str, repeat: int, max_wall: float, reference_check: bool) -> None:
    spec = case_spec(name)
    ref_rtol = CASES[name][3]
    t0 = time.perf_counter()
    reference = build_run(studies.reference_spec(spec, ref_rtol)).solve()
    print(f"[{name}] reference IDA rtol {ref_rtol:g}: {reference.stats['steps']} steps, "
          f"{time.perf_counter() - t0:.0f} s", flush=True)

    def shown(p: dict) -> None:
        if p["status"] != "ok":
            print(f"[{name}] {p['family']} {p['setting']:g}: {p['status']} ({p['reason']})",
                  flush=True)
            return
        print(f"[{name}] {p['family']} {p['setting']:g}: {p['cpu_s']:.2f} s, {p['steps']} "
              f"steps, final error {p['final_error']:.2e}, L2 {p['l2_error']:.2e}",
              flush=True)

    table = OUT / f"work_precision_{name}.csv"
    table.unlink(missing_ok=True)
    result = studies.work_precision(spec, methods(name), reference=reference, out=table,
                                    max_wall_s=max_wall, progress=shown, repeats=repeat,
                                    repeat_below_s=10.0)
    c, layout, t_end, _ = CASES[name]
    studies.plot_work_precision(
        result.points, OUT / f"work_precision_{name}.png", errors=("final_error", "l2_error"),
        title=f"{name}: c = {c:g}, gamma = 2, n = 200, t in [0, {t_end:g}], {layout} layout")
    if reference_check:
        check_reference(spec, reference)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cases", nargs="+", default=list(CASES), choices=list(CASES))
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--max-wall", type=float, default=400.0,
                        help="wall-clock limit of one run, s")
    parser.add_argument("--no-reference-check", action="store_true",
                        help="skip the Richardson check of the reference")
    args = parser.parse_args()
    OUT.mkdir(parents=True, exist_ok=True)
    for name in args.cases:
        run_case(name, args.repeat, args.max_wall, not args.no_reference_check)
    print(f"wrote work_precision_*.csv and work_precision_*.png into {OUT}")


if __name__ == "__main__":
    main()
