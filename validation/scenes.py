"""The physiological scenes' Must-show runs (issue 22, ``docs/scenes.md``), each a table.

``linear``       The single pulse against linear theory: the speed from the crest times at
                 the inlet and the midpoint (c0 = 6.172 m/s), the inlet crest against
                 Z0 Q_max (20.6 Pa), and the viscous crest's attenuation from the inlet to
                 the midpoint against exp(-(zeta + 2) pi mu x / (rho c0 A_d)).
``benchmark``    carotid and thoracic-aorta until periodic: the periodic mean pressure
                 against mean Q (R1 + R2) + P_out, the midpoint's last-cycle extremes
                 against the 3D reference of Boileau et al. (2015), the three-site figures
                 (docs/figures/scene_<name>.png); the cost (CPU s and IDA steps a cycle)
                 and the explicit-scheme step ratio.
``membrane``     carotid-membrane against carotid (same n, until periodic): the three
                 sites' systolic, diastolic and pulse pressure, peak flow and radius change,
                 and the overlaid figure docs/figures/scene_carotid_membrane.png.
``targeted``     the run to 0.5 and 0.05 mmHg (artery_dae.scenes.targeted) against a
                 reference (--n, rtol 1e-8, periodic to 1e-6): the true error.
``tolerances``   each scene of --scenes at --n: two cycles (the same charged start) at
                 rtol 1e-4 .. 1e-7, atol / rtol = 0.01, 1, 10 and IDA's max_order 5 and 2,
                 against rtol 1e-9, atol 1e-11: steps and CPU a cycle, max |dP_mid|
                 (mmHg), max |dQ_mid| over the peak flow and max |ddr_mid| over the peak
                 dr of the second cycle (the scenes' [run] rtol and atol
                 are chosen from it, docs/scenes.md "Tolerances").
``convergence``  carotid: the midpoint pressure of the last of a fixed number of cycles at
                 n, 2n, 4n (rtol fixed) and at rtol, rtol / 10, rtol / 100 (n fixed);
                 max differences and the observed orders.

Run: python -m validation.scenes PART [--n N] [--cycles K] [--rtol R] [--json FILE]
(benchmark: [--scenes ...] [--gamma G]; linear: [--dt-out S]). Each part prints its table
and one JSON line per row (and appends them to FILE). CPU on the shared 2-core machine:
linear 4 s at n = 1000, 30 s at n = 4000; benchmark 90 s at n = 200 (the elastic
carotid 70 s of it); membrane 80 s; convergence 7 min (--n 100) or 2 min (--n 16
--rtol 1e-8). The figures go to docs/figures (benchmark without --gamma, membrane).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from artery_dae.scenes import report
from artery_dae.scenes.cycles import run_cycles
from artery_dae.scenes.scene import load_scene
from artery_dae.scenes.simulate import SceneRun, simulate_scene

FIGURES = Path(__file__).resolve().parent.parent / "docs" / "figures"
MMHG = 133.322387415

#: The 3D reference at the midpoint over the last cycle (Boileau et al. 2015, the CCA and
#: UTA cases, as docs/scenes.md "The reference numbers" gives them with their provenance).
REFERENCE_3D = {
    "carotid": {"P_min_kPa": 10.908, "P_max_kPa": 16.610, "Q_max_mls": 12.26,
                "dr_max_mm": 0.184},
    "thoracic-aorta": {"P_min_kPa": 9.516, "P_max_kPa": 16.406, "Q_max_mls": 489.2,
                       "dr_max_mm": 1.58},
}
#: The six 1D codes' relative RMS errors against the 3D reference at the midpoint (%).
CODES_1D = {
    "carotid": {"P": (0.20, 0.28), "Q": (0.26, 0.39), "dr": (0.96, 1.07)},
    "thoracic-aorta": {"P": (1.08, 1.21), "Q": (2.17, 2.55), "dr": (2.32, 2.90)},
}

_JSON: list[dict] = []


def emit(row: dict) -> None:
    print("JSON " + json.dumps(row), flush=True)
    _JSON.append(row)


def crest(t: np.ndarray, y: np.ndarray) -> tuple[float, float]:
    """The crest (time, value) of a sampled pulse: the parabola through the largest sample
    and its neighbours."""
    k = int(np.argmax(y))
    k = min(max(k, 1), y.size - 2)
    y0, y1, y2 = y[k - 1], y[k], y[k + 1]
    denom = y0 - 2.0 * y1 + y2
    s = 0.5 * (y0 - y2) / denom if denom != 0 else 0.0
    h = t[k + 1] - t[k]
    return float(t[k] + s * h), float(y1 - 0.25 * (y0 - y2) * s)


# -------------------------------------------------------------------- linear theory

def linear(n: int, rtol: float = 1e-6, dt_out_s: float = 5e-4, **changes) -> None:
    print(f"Single pulse against linear theory (n = {n}, rtol = {rtol:g}, outputs every "
          f"{dt_out_s * 1e3:g} ms to 1 s)")
    for name in ("single-pulse", "single-pulse-viscous"):
        scene = load_scene(name)
        sc = scene.scaling
        phys = scene.physical
        dt_out = sc.to_model(dt_out_s, "time")
        t0 = time.process_time()
        with tempfile.TemporaryDirectory() as tmp:
            # To 1 s: the crest reaches the midpoint (5 m) at about 0.86 s.
            run = simulate_scene(scene, tmp, n=n, dt_out=dt_out, rtol=rtol, atol=rtol / 100,
                                 t_end=sc.to_model(1.0, "time"), **changes)
        cpu = time.process_time() - t0
        sol = run.solution
        mid = sol.grid.n // 2
        t = sc.from_model(sol.t, "time")
        P_in, P_mid = (sc.from_model(sol.p[:, k], "pressure") for k in (0, mid))
        (t_in, c_in), (t_mid, c_mid) = crest(t, P_in), crest(t, P_mid)
        x_mid = phys["vessel.length"] / 2
        speed = x_mid / (t_mid - t_in)
        rho, c0, r_d = phys["blood.density"], phys["vessel.wave_speed"], phys["vessel.radius"]
        A_d = math.pi * r_d**2
        Z0 = rho * c0 / A_d
        Q_max = phys["inflow.peak"]
        zeta = scene.fields["zeta"]
        mu = phys["blood.viscosity"]
        attenuation = math.exp(-(zeta + 2) * math.pi * mu * x_mid / (rho * c0 * A_d))
        row = {"part": "linear", "scene": name, "n": n, "rtol": rtol, "speed": speed, "c0": c0,
               "speed_error": speed / c0 - 1, "crest_in_Pa": c_in, "crest_mid_Pa": c_mid,
               "Z0_Qmax_Pa": Z0 * Q_max, "crest_error": c_in / (Z0 * Q_max) - 1,
               "attenuation": c_mid / c_in, "attenuation_theory": attenuation,
               "attenuation_error": (c_mid / c_in) / attenuation - 1,
               "steps": sol.stats["steps"], "cpu_s": cpu}
        print(f"  {name}: speed {speed:.4f} m/s ({row['speed_error']:+.3%} of {c0:.4f}); "
              f"crest at the inlet {c_in:.3f} Pa ({row['crest_error']:+.3%} of Z0 Q_max "
              f"{Z0 * Q_max:.3f}), at the midpoint {c_mid:.3f} Pa; attenuation "
              f"{c_mid / c_in:.5f} against {attenuation:.5f} "
              f"({row['attenuation_error']:+.3%}); {sol.stats['steps']} steps, {cpu:.1f} s")
        emit(row)


# -------------------------------------------------------------------- the benchmark

def explicit_steps(sol, scene, period: float) -> float:
    """Steps a CFL-limited explicit scheme needs a cycle on the same grid at CFL 0.9:
    dt = 0.9 dx / max(|u| + c), c the tube law's sqrt((R / 2) dp/dR) = sqrt(beta R / 2)
    (the membrane: its matched c0 at R = 1 scaled the same way)."""
    dx = sol.physics.L / sol.grid.n
    mask = report.last_cycle(sol, scene)
    R = sol.R[mask]
    beta = scene.fields.get("beta")
    if beta is None:  # the membrane: matched to the tube's c0 (docs/scenes.md)
        beta = load_scene("carotid").fields["beta"]
    c = np.sqrt(0.5 * beta * R)
    speed = float(np.max(np.abs(sol.u[mask]) + c))
    return period / (0.9 * dx / speed)


def periodic(name: str, n: int, **changes) -> tuple[SceneRun, float]:
    scene = load_scene(name)
    t0 = time.process_time()
    with tempfile.TemporaryDirectory() as tmp:
        run = simulate_scene(scene, tmp, n=n, progress=lambda k, c: print(
            f"    {name} n={n} cycle {k}: change {c:.3g} ({time.process_time() - t0:.0f} s)",
            flush=True), **changes)
    return run, time.process_time() - t0


def midpoint_extremes(run: SceneRun) -> dict[str, float]:
    sol, scene = run.solution, run.scene
    sc = scene.scaling
    mask = report.last_cycle(sol, scene)
    mid = sol.grid.n // 2
    P = sc.from_model(sol.p[mask, mid], "pressure") / 1e3
    R = sol.R[mask, mid]
    Q = sc.from_model(R**2 * sol.u[mask, mid], "flow") * 1e6
    r_m = sc.from_model(R, "length") * 1e3
    r_d = scene.physical["vessel.radius"] * 1e3
    return {"P_min_kPa": float(P.min()), "P_max_kPa": float(P.max()),
            "Q_max_mls": float(Q.max()), "dr_max_mm": float(r_m.max() - r_d),
            "dr_range_mm": float(r_m.max() - r_m.min())}


def benchmark(n: int, names=("carotid", "thoracic-aorta"), **changes) -> dict[str, SceneRun]:
    """The benchmark's scenes until periodic; ``changes`` (``gamma=2``: a wall viscosity,
    for the cost) replace the scene's fields, and then no figure is drawn."""
    runs = {}
    for name in names:
        run, cpu = periodic(name, n, **changes)
        runs[name] = run
        sol, scene = run.solution, run.scene
        s = run.summary()
        wk = s["windkessel_mean_pressure"]
        ours = midpoint_extremes(run)
        ref = REFERENCE_3D[name]
        errors = {k: ours[k] / ref[k] - 1 for k in ref}
        cyc = run.cycles
        period = scene.cycles.period
        explicit = explicit_steps(sol, scene, period)
        steps = sol.stats["steps"]
        row = {"part": "benchmark", "scene": name, "n": n, "changes_made": changes,
               "cycles": cyc.cycles,
               "changes": cyc.changes[1:], "periodic": cyc.periodic,
               "mean_P_expected_mmHg": wk["expected"],
               "mean_P_rel": wk["relative_difference"], "ours": ours, "reference_3d": ref,
               "errors": errors, "codes_1d_rms_percent": CODES_1D[name],
               "cpu_s": cpu, "cpu_per_cycle": cyc.cpu_s, "steps": steps,
               "steps_per_cycle": steps / cyc.cycles, "explicit_steps_per_cycle": explicit}
        print(f"  {name} n={n}: {cyc.cycles} cycles, changes "
              f"{', '.join(f'{c:.2g}' for c in cyc.changes[1:])}; mean P vs "
              f"(R1 + R2) mean Q: " + ", ".join(
                  f"{k} {v:+.3%}" for k, v in wk["relative_difference"].items()))
        for k in ref:
            print(f"    {k}: {ours[k]:.4f} against 3D {ref[k]} ({errors[k]:+.2%})")
        print(f"    dr as max - min over the cycle: {ours['dr_range_mm']:.4f} mm")
        print(f"    cost: {cpu:.1f} s CPU, {steps} steps ({steps / cyc.cycles:.0f} a cycle); "
              f"explicit CFL 0.9: {explicit:.0f} a cycle (ratio IDA / explicit "
              f"{steps / cyc.cycles / explicit:.2f})")
        emit(row)
        if not changes:
            FIGURES.mkdir(parents=True, exist_ok=True)
            report.plot_last_cycle(sol, scene, FIGURES / f"scene_{name}.png")
    return runs


# -------------------------------------------------------------------- the membrane

def membrane(n: int) -> None:
    runs = {}
    for name in ("carotid", "carotid-membrane"):
        run, cpu = periodic(name, n)
        runs[name] = run
        s = run.summary()
        row = {"part": "membrane", "scene": name, "n": n, "sites": s["sites"],
               "mean_P_rel": s["windkessel_mean_pressure"]["relative_difference"],
               "cycles": run.cycles.cycles, "steps": run.solution.stats["steps"],
               "cpu_s": cpu}
        emit(row)
        print(f"  {name}: " + "; ".join(
            f"{site}: P {v['systolic']:.2f}/{v['diastolic']:.2f} (pulse {v['pulse']:.2f}) "
            f"mmHg, Q max {v['peak_flow']:.3f} ml/s, dr {v['dr_max']:.4f} mm"
            for site, v in s["sites"].items()))
    overlay(runs, FIGURES / "scene_carotid_membrane.png")


def overlay(runs: dict[str, SceneRun], path: Path) -> None:
    from matplotlib.figure import Figure

    fig = Figure(figsize=(11, 8), layout="constrained")
    axes = fig.subplots(3, 3, sharex=True)
    for name, run in runs.items():
        sol, scene = run.solution, run.scene
        mask = report.last_cycle(sol, scene)
        series = report.site_series(sol, scene)
        t = series["t"][mask] - series["t"][mask][0]
        for i, site in enumerate(report.SITES):
            for j, q in enumerate(("P", "Q", "dr")):
                axes[i, j].plot(t, series[f"{q}_{site}"][mask], label=name)
                axes[i, j].set_title(f"{q} at the {site} site", fontsize=9)
    units = {"P": "mmHg", "Q": "ml/s", "dr": "mm"}
    for j, q in enumerate(("P", "Q", "dr")):
        for i in range(3):
            axes[i, j].set_ylabel(f"{q} [{units[q]}]")
        axes[-1, j].set_xlabel("t in the last cycle [s]")
    axes[0, 0].legend(fontsize=8)
    fig.suptitle("Common carotid: tube law against the exponential membrane (last cycle)")
    fig.savefig(path, dpi=110)


# -------------------------------------------------------------------- convergence

def last_cycle_p(name: str, n: int, rtol: float, cycles: int) -> tuple[np.ndarray, dict]:
    scene = load_scene(name)
    t0 = time.process_time()
    with tempfile.TemporaryDirectory() as tmp:
        spec = scene.run_spec(tmp)
        # The scene's atol / rtol and max_order kept: rtol scales both tolerances.
        spec = spec.replace(n=n, rtol=rtol, atol=rtol * spec.atol / spec.rtol)
        run = run_cycles(spec, scene.cycles.period, count=cycles,
                         samples=scene.cycles.samples)
    sol = run.solution
    mask = report.last_cycle(sol, scene)
    p = scene.scaling.from_model(sol.p[mask, sol.grid.n // 2], "pressure") / MMHG
    return p, {"n": n, "rtol": rtol, "steps": sol.stats["steps"],
               "cpu_s": time.process_time() - t0}


def convergence(n: int, cycles: int, rtol: float = 1e-6, name: str = "carotid") -> None:
    print(f"{name} convergence: {cycles} cycles, midpoint P of the last (mmHg)")
    ps = {}
    for m in (n, 2 * n, 4 * n):
        p, info = last_cycle_p(name, m, rtol, cycles)
        ps[("n", m)] = p
        print(f"    n={m} rtol={rtol:g}: max {p.max():.5f} min {p.min():.5f}; "
              f"{info['steps']} steps, {info['cpu_s']:.0f} s", flush=True)
        emit({"part": "convergence", **info, "P_max": float(p.max()), "P_min": float(p.min())})
    d1 = float(np.max(np.abs(ps[("n", n)] - ps[("n", 2 * n)])))
    d2 = float(np.max(np.abs(ps[("n", 2 * n)] - ps[("n", 4 * n)])))
    print(f"  space: max |P_n - P_2n| = {d1:.3g}, |P_2n - P_4n| = {d2:.3g} mmHg, observed "
          f"order {math.log2(d1 / d2):.2f}")
    emit({"part": "convergence-space", "n": n, "d1": d1, "d2": d2,
          "order": math.log2(d1 / d2)})
    for r in (rtol / 10, rtol / 100):
        p, info = last_cycle_p(name, n, r, cycles)
        ps[("rtol", r)] = p
        print(f"    n={n} rtol={r:g}: max {p.max():.5f} min {p.min():.5f}; "
              f"{info['steps']} steps, {info['cpu_s']:.0f} s", flush=True)
        emit({"part": "convergence", **info, "P_max": float(p.max()), "P_min": float(p.min())})
    e1 = float(np.max(np.abs(ps[("n", n)] - ps[("rtol", rtol / 10)])))
    e2 = float(np.max(np.abs(ps[("rtol", rtol / 10)] - ps[("rtol", rtol / 100)])))
    print(f"  time: max |P(rtol) - P(rtol/10)| = {e1:.3g}, |P(rtol/10) - P(rtol/100)| = "
          f"{e2:.3g} mmHg, observed order in rtol {math.log10(e1 / e2):.2f}")
    emit({"part": "convergence-time", "n": n, "rtol": rtol, "e1": e1, "e2": e2,
          "order": math.log10(e1 / e2)})


# ------------------------------------------------------------------ tolerances

def two_cycles(name: str, n: int, rtol: float, atol: float,
               max_order: int = 5) -> tuple[dict, dict]:
    """P_mid (mmHg), Q_mid (ml/s) and dr_mid (mm) over the second of two cycles from the
    charged start, and the run's steps and CPU a cycle."""
    scene = load_scene(name)
    with tempfile.TemporaryDirectory() as tmp:
        spec = scene.run_spec(tmp).replace(n=n, rtol=rtol, atol=atol, max_order=max_order)
        run = run_cycles(spec, scene.cycles.period, count=2, samples=scene.cycles.samples,
                         mean_flow=scene.inflow.mean)
    sol = run.solution
    series = report.site_series(sol, scene)
    mask = report.last_cycle(sol, scene)
    return ({"P": series["P_mid"][mask], "Q": series["Q_mid"][mask],
             "dr": series["dr_mid"][mask]},
            {"steps": sol.stats["steps"] / 2, "cpu_s": sol.stats["cpu_s"] / 2})


#: The (rtol, atol / rtol, max_order) of the tolerance study.
TOLERANCE_GRID = tuple((r, a, k) for k in (5, 2) for r in (1e-4, 1e-5, 1e-6, 1e-7)
                       for a in (1e-2, 1.0, 10.0))


def tolerances(names, n: int, grid=TOLERANCE_GRID) -> None:
    for name in names:
        ref, info = two_cycles(name, n, 1e-9, 1e-11)
        print(f"{name} n={n}: reference rtol 1e-9, atol 1e-11: {info['steps']:.0f} steps, "
              f"{info['cpu_s']:.1f} s CPU a cycle", flush=True)
        q_peak = float(np.max(np.abs(ref["Q"])))
        dr_peak = float(np.max(ref["dr"]))
        for rtol, ratio, max_order in grid:
            got, info = two_cycles(name, n, rtol, ratio * rtol, max_order)
            dP = float(np.max(np.abs(got["P"] - ref["P"])))
            dQ = float(np.max(np.abs(got["Q"] - ref["Q"]))) / q_peak
            ddr = float(np.max(np.abs(got["dr"] - ref["dr"]))) / dr_peak
            print(f"  rtol {rtol:g} atol {ratio * rtol:g} max_order {max_order}: "
                  f"{info['steps']:.0f} steps, {info['cpu_s']:.2f} s a cycle; max |dP_mid| "
                  f"{dP:.2e} mmHg, max |dQ_mid| / Q_peak {dQ:.1e}, max |ddr_mid| / dr_peak "
                  f"{ddr:.1e}", flush=True)
            emit({"part": "tolerances", "scene": name, "n": n, "rtol": rtol,
                  "atol": ratio * rtol, "max_order": max_order, **info, "dP_mmHg": dP,
                  "dQ_rel": dQ, "ddr_rel": ddr})


# -------------------------------------------------------------------- targeted

def targeted(name: str, targets: tuple[float, ...], n_ref: int) -> None:
    """The run to each target against a reference (n_ref, rtol 1e-8, until periodic to
    1e-6): the true error, max over the last cycle of |P_mid - P_mid,ref| (mmHg)."""
    from artery_dae.scenes.targeted import simulate_scene_to

    scene = load_scene(name)
    t0 = time.process_time()
    ref_scene = load_scene(name)
    import dataclasses
    ref_scene = dataclasses.replace(ref_scene, cycles=dataclasses.replace(
        ref_scene.cycles, tolerance=1e-6))
    with tempfile.TemporaryDirectory() as tmp:
        ref = simulate_scene(ref_scene, tmp, n=n_ref, rtol=1e-8, atol=1e-10)
    p_ref = report.site_series(ref.solution, ref_scene)["P_mid"][
        report.last_cycle(ref.solution, ref_scene)]
    print(f"  reference {name} n={n_ref}: {ref.cycles.cycles} cycles, "
          f"{time.process_time() - t0:.0f} s", flush=True)
    for target in targets:
        t0 = time.process_time()
        with tempfile.TemporaryDirectory() as tmp:
            run = simulate_scene_to(scene, target, tmp)
        cpu = time.process_time() - t0
        p = report.site_series(run.solution, scene)["P_mid"][
            report.last_cycle(run.solution, scene)]
        true = float(np.max(np.abs(p - p_ref)))
        est = run.estimate
        print(f"  {name} target {target:g} mmHg: n = {est['chosen']['n']}, rtol "
              f"{est['chosen']['rtol']:g}, tolerance {est['chosen']['tolerance']:.3g}; "
              f"estimate {est['estimate']:.3g} (space {est['parts']['space']:.2g}, time "
              f"{est['parts']['time']:.2g}, periodic {est['parts']['periodic']:.2g}), true "
              f"{true:.3g}; {cpu:.0f} s CPU", flush=True)
        emit({"part": "targeted", "scene": name, "target": target, "true": true,
              "estimate": est, "cpu_s": cpu, "n_ref": n_ref})


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m validation.scenes")
    parser.add_argument("part", choices=("linear", "benchmark", "membrane", "convergence",
                                         "targeted", "tolerances"))
    parser.add_argument("--n", type=int, default=None)
    parser.add_argument("--cycles", type=int, default=6)
    parser.add_argument("--rtol", type=float, default=1e-6)
    parser.add_argument("--scenes", nargs="+", default=["carotid", "thoracic-aorta"],
                        help="benchmark: the scenes")
    parser.add_argument("--gamma", type=float, default=None,
                        help="benchmark: a wall viscosity (model units) for the cost")
    parser.add_argument("--dt-out", type=float, default=5e-4, help="linear: output step [s]")
    parser.add_argument("--max-order", type=int, default=None,
                        help="linear, benchmark: IDA's max_order for the scenes' own")
    parser.add_argument("--targets", type=float, nargs="+", default=[0.5, 0.05],
                        help="targeted: the targets (the scene's pressure unit)")
    parser.add_argument("--json", default=None)
    args = parser.parse_args(argv)
    order = {} if args.max_order is None else {"max_order": args.max_order}
    if args.part == "linear":
        linear(args.n or 2000, args.rtol, args.dt_out, **order)
    elif args.part == "benchmark":
        extra = {**order, **({} if args.gamma is None else {"gamma": args.gamma})}
        benchmark(args.n or 200, tuple(args.scenes), **extra)
    elif args.part == "membrane":
        membrane(args.n or 200)
    elif args.part == "targeted":
        targeted(args.scenes[0], tuple(args.targets), args.n or 1200)
    elif args.part == "tolerances":
        tolerances(tuple(args.scenes), args.n or 200)
    else:
        convergence(args.n or 100, args.cycles, args.rtol, args.scenes[0])
    if args.json:
        with open(args.json, "a", encoding="utf-8") as f:
            for row in _JSON:
                f.write(json.dumps(row) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
