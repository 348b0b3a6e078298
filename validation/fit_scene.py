"""Fitting the carotid's Windkessel to a record of its periodic state (issue 22, item 7).

A record of the carotid's periodic midpoint pressure in mmHg (``t [s]``, ``P_mid [mmHg]``,
t = 0 the start of a cycle, every 5 ms) is made with R2 and C changed from the scene's
(+20 %, -15 %) on a finer grid than the fit's (``--record-n``, default 100, against the
fit's n = 16: the record holds the fit grid's discretisation error, 2e-3 mmHg), optionally
with Gaussian noise; R2 and C are fitted back from the scene's values
(``fit_scene``, state "periodic"). Printed: estimates, truth, errors, 95 % intervals,
evaluations, runs, cycles and CPU time; then the rules of thumb users apply to the same
record: R_T = mean P / mean Q (P_out = 0) split with R1 = Z0 (the scene's R1) or a fixed
R1 = 0.1 R_T or 0.05 R_T, and C from the stroke volume over the pulse pressure.

    python validation/fit_scene.py [--noise 0.5] [--cycles 1] [--seed 1] [--json out.json]

Its numbers: docs/fitting.md, "Fitting a scene's periodic state".
"""

from __future__ import annotations

import argparse
import json
import tempfile
import time
from pathlib import Path

import numpy as np

from artery_dae import units
from artery_dae.fitting.periodic import PERIODIC_FIT_DEFAULTS
from artery_dae.fitting.physical import write_physical_record
from artery_dae.fitting.record import Record
from artery_dae.fitting.scene_fit import fit_scene
from artery_dae.scenes.cycles import run_cycles
from artery_dae.scenes.scene import load_scene

#: The truth: the scene's values times these.
CHANGE = {"r2": 1.2, "compliance": 0.85}
#: The record's sampling: 5 ms, the scene's own outputs.
SAMPLES = 220


def make_record(scene, true: dict[str, float], n: int, cycles: int, noise_mmhg: float,
                seed: int, folder: Path) -> tuple[Path, Record]:
    """The periodic state at ``true`` on n cells, ``cycles`` copies of its last cycle
    (t = 0 the start of a cycle), with N(0, noise) mmHg added; written in s and mmHg."""
    spec = scene.run_spec(folder).replace(**PERIODIC_FIT_DEFAULTS).replace(n=n, **true)
    run = run_cycles(spec, scene.cycles.period, tolerance=1e-6, samples=SAMPLES,
                     mean_flow=scene.inflow.mean)
    T = scene.cycles.period
    p = np.tile(run.solution.p_mid[-SAMPLES - 1:-1], cycles)
    t = T * np.arange(p.size) / SAMPLES
    if noise_mmhg > 0:
        rng = np.random.default_rng(seed)
        pa = units.to_si(noise_mmhg, "pressure", "mmHg")
        p = p + rng.normal(0.0, scene.scaling.to_model(pa, "pressure"), p.size)
    rec = Record(t, {"p_mid": p})
    print(f"record: n = {n}, {run.cycles} cycles to the periodic state (change "
          f"{run.last_change:.2g}), {cycles} cycle(s) of {SAMPLES} samples, noise "
          f"{noise_mmhg:g} mmHg")
    return write_physical_record(rec, folder / "record.csv", scene.scaling), rec


def rules_of_thumb(scene, rec: Record) -> dict[str, float]:
    """R2 and C by the rules users apply, in model units."""
    mean_q = scene.inflow.mean
    T = scene.cycles.period
    dt = rec.t[1] - rec.t[0]
    cycles = max(round((rec.t[-1] - rec.t[0] + dt) / T), 1)
    whole = rec.t < rec.t[0] + cycles * T - 0.5 * dt  # whole cycles: their mean is P's
    p = rec.series["p_mid"][whole]
    r_total = float(np.mean(p)) / mean_q  # P_out = 0
    r1 = scene.fields["r1"]
    stroke = mean_q * T
    return {"r2 (R_T - Z0)": r_total - r1, "r2 (0.9 R_T)": 0.9 * r_total,
            "r2 (0.95 R_T)": 0.95 * r_total, "compliance (SV / PP)": stroke / float(np.ptp(p))}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--noise", type=float, default=0.0, help="noise sigma [mmHg]")
    parser.add_argument("--cycles", type=int, default=1, help="cycles in the record")
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--record-n", type=int, default=100)
    parser.add_argument("--n", type=int, default=PERIODIC_FIT_DEFAULTS["n"],
                        help="the fit's grid")
    parser.add_argument("--json", default=None)
    args = parser.parse_args(argv)
    scene = load_scene("carotid")
    start = {p: scene.fields[p] for p in CHANGE}
    true = {p: v * CHANGE[p] for p, v in start.items()}
    with tempfile.TemporaryDirectory() as tmp:
        path, rec = make_record(scene, true, args.record_n, args.cycles, args.noise,
                                args.seed, Path(tmp))
        clock = time.process_time()
        done = fit_scene(path, scene, list(CHANGE), changes={"n": args.n})
        cpu = time.process_time() - clock
    res = done.result
    print(f"fit at n = {args.n}: {res.nfev} evaluations, {res.njev} Jacobians, {res.runs} "
          f"periodic runs, {done.cycles['cycles_run']} cycles, CPU {cpu:.1f} s; the "
          f"estimate periodic after {done.cycles['cycles']} cycles")
    print("| parameter | start | true | estimate | error | 95 % interval | clinical |")
    print("|---|---|---|---|---|---|---|")
    rows = {}
    for p in CHANGE:
        est, (lo, hi) = res.estimates[p], res.ci95[p]
        clin = done.physical[p]
        err = est / true[p] - 1.0
        rows[p] = {"start": start[p], "true": true[p], "estimate": est, "error": err,
                   "ci95": [lo, hi], "clinical": clin["clinical"],
                   "clinical_unit": clin["clinical_unit"], "covers": lo <= true[p] <= hi}
        print(f"| {p} | {start[p]:.5g} | {true[p]:.5g} | {est:.5g} | {100 * err:+.3f} % | "
              f"[{lo:.5g}, {hi:.5g}] | {clin['clinical']:.5g} {clin['clinical_unit']} |")
    print(f"correlation r2, C: {res.correlation[0, 1]:+.3f}; noise estimated "
          f"{scene.scaling.from_model(res.noise['p_mid'], 'pressure') / 133.322387415:.3g} mmHg")
    thumb = rules_of_thumb(scene, rec)
    print("| rule of thumb | value | true | error |")
    print("|---|---|---|---|")
    for name, v in thumb.items():
        p = name.split()[0]
        print(f"| {name} | {v:.5g} | {true[p]:.5g} | {100 * (v / true[p] - 1):+.1f} % |")
    for r in res.remarks:
        print("remark:", r)
    if args.json:
        Path(args.json).write_text(json.dumps(
            {"args": vars(args), "fit": rows, "nfev": res.nfev, "njev": res.njev,
             "runs": res.runs, "cycles": done.cycles, "cpu_s": cpu,
             "thumb": thumb, "remarks": res.remarks}, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
