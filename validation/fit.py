"""Fits of the wall (c, gamma) to synthetic records: accuracy, intervals, cost, bias.

Synthetic records are made at a finer grid and a tighter tolerance than the fit
uses (no inverse crime): by default the data at n = 400, IDA rtol 1e-9 (atol
1e-11), t in [0, 10] every 0.01, with Gaussian noise of standard deviation 1 % of
each series' range over the record (fixed seed); the fit at its defaults
(artery_dae.fitting.FIT_DEFAULTS) from the default start (the case's c = 50,
gamma = 2 with c matched to the record's frequency).

Three studies:

- ``--study fits`` (default): for each (c, gamma) pair and each record (R_mid
  alone, p_mid alone, both) one fit with the noise estimated from the residuals;
  a table of truth, estimate, relative error, ci95, covered?, wall time, nfev, runs.
- ``--study bias``: the discretisation bias of the fit's grid and tolerance:
  noiseless records fitted from the truth at several fit grids (``--grids``) and
  tolerances (``--rtols``), with the noise given as 1 % of each range, so that the
  result's std is the noise-induced standard error; a table of bias / std.
- ``--study limits``: records that do not identify everything (3 periods, 3 periods
  with little decay, a late window, c fitted with c1), with the noise 1 % of each
  series' range over the run from t = 0 to the window's end; estimates, relative std,
  correlation, remarks.

Wall times are of one run on a shared, noisy machine (2 cores), one fit at a time.
Writes validation/out/fit_<study>.csv and prints markdown tables.

Run: ``python -m validation.fit [--study fits|bias|limits] [--pairs 10,0.5 50,2 300,5]
[--jacobian fd|sensitivities]``.
"""

from __future__ import annotations

import argparse
import csv
import time
from pathlib import Path
from typing import Any

import numpy as np

import artery_dae as ad
from artery_dae.fitting import FIT_DEFAULTS, Record, fit
from artery_dae.run import build_run

RECORDS = {"R_mid": ("R_mid",), "p_mid": ("p_mid",), "both": ("R_mid", "p_mid")}


def synthetic(c: float, gamma: float, n: int, rtol: float, t_end: float, dt: float,
              noise: float, seed: int, add_noise: bool = True
              ) -> tuple[dict[str, np.ndarray], dict[str, float]]:
    """A record of R_mid and p_mid of the case (c, gamma) with Gaussian noise of standard
    deviation ``noise`` times each series' range (none unless ``add_noise``); and those
    standard deviations."""
    spec = ad.RunSpec(c=c, gamma=gamma, n=n, rtol=rtol, atol=rtol / 100, t_end=t_end,
                      dt_out=dt)
    sol = build_run(spec).solve()
    rng = np.random.default_rng(seed)
    data, sigma = {"t": sol.t}, {}
    for name in ("R_mid", "p_mid"):
        y = getattr(sol, name)
        sigma[name] = noise * float(np.ptp(y))
        data[name] = y + (rng.normal(0.0, sigma[name], y.size) if add_noise else 0.0)
    return data, sigma


def one_fit(data, names, truth, **kwargs) -> dict[str, Any]:
    record = Record(data["t"], {k: data[k] for k in names})
    start = time.perf_counter()
    res = fit(record, ("c", "gamma"), **kwargs)
    wall = time.perf_counter() - start
    row: dict[str, Any] = {"record": "+".join(names), "wall_s": wall, "nfev": res.nfev,
                           "runs": res.runs, "success": res.success,
                           "remarks": " | ".join(res.remarks)}
    for p in ("c", "gamma"):
        lo, hi = res.ci95[p]
        row.update({f"{p}_true": truth[p], f"{p}_est": res.estimates[p],
                    f"{p}_rel_err": res.estimates[p] / truth[p] - 1.0,
                    f"{p}_std": res.std[p], f"{p}_lo": lo, f"{p}_hi": hi,
                    f"{p}_covered": bool(lo <= truth[p] <= hi)})
    row["corr"] = float(res.correlation[0, 1])
    return row


def study_fits(args) -> list[dict[str, Any]]:
    rows = []
    for c, gamma in args.pairs:
        for seed in args.seeds or [args.seed]:
            data, _ = synthetic(c, gamma, args.data_n, args.data_rtol, args.t_end, args.dt,
                                args.noise, seed)
            for key in args.records:
                row = one_fit(data, RECORDS[key], {"c": c, "gamma": gamma},
                              jacobian=args.jacobian, **_fit_case(args))
                row["seed"] = seed
                rows.append(row)
                print(_line(row), flush=True)
    if args.seeds:
        print(coverage(rows))
    return rows


def coverage(rows: list[dict[str, Any]]) -> str:
    """Per pair and record: the errors in units of the std (z-scores) over the seeds: their
    mean and standard deviation (0 and 1 if the covariance is right) and the coverage."""
    lines = ["| c, gamma | record | seeds | c: mean z, std z, covered | gamma: mean z, std z, "
             "covered |", "|---|---|---|---|---|"]
    groups: dict[tuple, list] = {}
    for r in rows:
        groups.setdefault((r["c_true"], r["gamma_true"], r["record"]), []).append(r)
    for (c, gamma, record), rs in groups.items():
        cells = []
        for p in ("c", "gamma"):
            z = np.array([(r[f"{p}_est"] - r[f"{p}_true"]) / r[f"{p}_std"] for r in rs])
            hit = sum(r[f"{p}_covered"] for r in rs)
            cells.append(f"{z.mean():+.2f}, {z.std(ddof=1):.2f}, {hit}/{len(rs)}")
        lines.append(f"| {c:g}, {gamma:g} | {record} | {len(rs)} | {cells[0]} | {cells[1]} |")
    return "\n".join(lines)


def study_bias(args) -> list[dict[str, Any]]:
    rows = []
    for c, gamma in args.pairs:
        data, sigma = synthetic(c, gamma, args.data_n, args.data_rtol, args.t_end, args.dt,
                                args.noise, args.seed, add_noise=False)
        for n in args.grids:
            for rtol in args.rtols:
                for key in args.records:
                    names = RECORDS[key]
                    row = one_fit(data, names, {"c": c, "gamma": gamma},
                                  noise={k: sigma[k] for k in names},
                                  starts=[{"c": c, "gamma": gamma}], n=n, rtol=rtol,
                                  atol=rtol / 100, jacobian=args.jacobian)
                    row.update(n=n, rtol=rtol,
                               c_bias_over_std=(row["c_est"] - c) / row["c_std"],
                               gamma_bias_over_std=(row["gamma_est"] - gamma)
                               / row["gamma_std"])
                    rows.append(row)
                    print(f"n={n} rtol={rtol:g} {_line(row)} bias/std c "
                          f"{row['c_bias_over_std']:+.2f} gamma "
                          f"{row['gamma_bias_over_std']:+.2f}", flush=True)
    return rows


#: Records that do not identify everything: label, truth, parameters fitted, time window.
LIMITS = (
    ("3 periods", {"c": 50.0, "gamma": 2.0}, ("c", "gamma"), (0.0, 0.5)),
    ("3 periods, little decay", {"c": 50.0, "gamma": 0.1}, ("c", "gamma"), (0.0, 0.5)),
    ("late: t in [6, 10]", {"c": 50.0, "gamma": 2.0}, ("c", "gamma"), (6.0, 10.0)),
    ("c with c1", {"c": 50.0, "gamma": 2.0, "c1": 11.82}, ("c", "c1"), (0.0, 10.0)),
)


def study_limits(args) -> list[dict[str, Any]]:
    """Fits from records that cannot identify everything; the noise is 1 % of each series'
    range over the run [0, t_end of the window] (an instrument's noise), whatever the
    window."""
    rows = []
    for label, truth, params, (t0, t1) in LIMITS:
        gamma = truth["gamma"]
        data, sigma = synthetic(truth["c"], gamma, args.data_n, args.data_rtol,
                                t1, args.dt, args.noise, args.seed,
                                add_noise=False)
        rng = np.random.default_rng(args.seed)
        keep = (data["t"] >= t0 - 1e-12) & (data["t"] <= t1 + 1e-12)
        for key in args.records:
            names = RECORDS[key]
            noisy = {"t": data["t"][keep]}
            for k in names:
                y = data[k][keep]
                noisy[k] = y + rng.normal(0.0, sigma[k], y.size)
            record = Record(noisy["t"], {k: noisy[k] for k in names})
            start = time.perf_counter()
            res = fit(record, params, jacobian=args.jacobian,
                      starts=[{p: truth[p] for p in params}])
            row = {"case": label, "record": "+".join(names), "params": " ".join(params),
                   "wall_s": time.perf_counter() - start, "runs": res.runs,
                   "corr": float(res.correlation[0, 1]), "remarks": " | ".join(res.remarks)}
            for p in params:
                row[f"{p}_true"] = truth[p]
                row[f"{p}_est"] = res.estimates[p]
                row[f"{p}_rel_std"] = res.std[p] / abs(res.estimates[p])
                row[f"{p}_covered"] = bool(res.ci95[p][0] <= truth[p] <= res.ci95[p][1])
            rows.append(row)
            print(label, key, {k: v for k, v in row.items() if k not in ("case", "record")},
                  flush=True)
    return rows


def markdown_limits(rows: list[dict[str, Any]]) -> str:
    lines = ["| record | series | fitted | estimates (rel. std) | corr | covered | remarks |",
             "|" + "---|" * 7]
    for r in rows:
        params = r["params"].split()
        est = ", ".join(f"{p} {r[f'{p}_est']:.4g} ({100 * r[f'{p}_rel_std']:.2g} %)"
                        for p in params)
        cov = ", ".join(f"{p} {'yes' if r[f'{p}_covered'] else 'no'}" for p in params)
        lines.append(f"| {r['case']} | {r['record']} | {r['params']} | {est} | "
                     f"{r['corr']:+.3f} | {cov} | {r['remarks'] or '-'} |")
    return "\n".join(lines)


def _fit_case(args) -> dict[str, Any]:
    case = {} if args.fit_n is None else {"n": args.fit_n}
    if args.fit_rtol is not None:
        case.update(rtol=args.fit_rtol, atol=args.fit_rtol / 100)
    if args.sensitivity_atol_factor is not None:
        case["sensitivity_atol_factor"] = args.sensitivity_atol_factor
    return case


def _line(row: dict[str, Any]) -> str:
    return (f"c={row['c_true']:g} gamma={row['gamma_true']:g} {row['record']}: "
            f"c {row['c_est']:.6g} ({100 * row['c_rel_err']:+.3f} %, "
            f"[{row['c_lo']:.6g}, {row['c_hi']:.6g}] {'ok' if row['c_covered'] else 'MISS'}), "
            f"gamma {row['gamma_est']:.6g} ({100 * row['gamma_rel_err']:+.3f} %, "
            f"[{row['gamma_lo']:.6g}, {row['gamma_hi']:.6g}] "
            f"{'ok' if row['gamma_covered'] else 'MISS'}), corr {row['corr']:+.3f}, "
            f"{row['wall_s']:.1f} s, nfev {row['nfev']}, runs {row['runs']}")


def markdown(rows: list[dict[str, Any]]) -> str:
    head = ("| c, gamma | record | c estimate (rel. err) | c ci95 | gamma estimate (rel. "
            "err) | gamma ci95 | covered | corr | wall s | nfev | runs |")
    lines = [head, "|" + "---|" * 11]
    for r in rows:
        cov = ("yes" if r["c_covered"] and r["gamma_covered"] else
               f"c {'yes' if r['c_covered'] else 'no'}, gamma "
               f"{'yes' if r['gamma_covered'] else 'no'}")
        lines.append(
            f"| {r['c_true']:g}, {r['gamma_true']:g} | {r['record']} | {r['c_est']:.5g} "
            f"({100 * r['c_rel_err']:+.3f} %) | [{r['c_lo']:.5g}, {r['c_hi']:.5g}] | "
            f"{r['gamma_est']:.4g} ({100 * r['gamma_rel_err']:+.2f} %) | "
            f"[{r['gamma_lo']:.4g}, {r['gamma_hi']:.4g}] | {cov} | {r['corr']:+.2f} | "
            f"{r['wall_s']:.1f} | {r['nfev']} | {r['runs']} |")
    return "\n".join(lines)


def markdown_bias(rows: list[dict[str, Any]]) -> str:
    lines = ["| c, gamma | fit n | fit rtol | c bias / std | gamma bias / std | c std (rel.) | "
             "gamma std (rel.) | wall s | runs |", "|" + "---|" * 9]
    for r in rows:
        lines.append(
            f"| {r['c_true']:g}, {r['gamma_true']:g} | {r['n']} | {r['rtol']:g} | "
            f"{r['c_bias_over_std']:+.2f} | {r['gamma_bias_over_std']:+.2f} | "
            f"{r['c_std'] / r['c_true']:.2g} | {r['gamma_std'] / r['gamma_true']:.2g} | "
            f"{r['wall_s']:.1f} | {r['runs']} |")
    return "\n".join(lines)


def _pair(text: str) -> tuple[float, float]:
    c, gamma = text.split(",")
    return float(c), float(gamma)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--study", choices=("fits", "bias", "limits"), default="fits")
    parser.add_argument("--pairs", type=_pair, nargs="+",
                        default=[(10.0, 0.5), (50.0, 2.0), (300.0, 5.0)])
    parser.add_argument("--records", nargs="+", choices=tuple(RECORDS),
                        default=list(RECORDS))
    parser.add_argument("--data-n", type=int, default=400)
    parser.add_argument("--data-rtol", type=float, default=1e-9)
    parser.add_argument("--t-end", type=float, default=10.0)
    parser.add_argument("--dt", type=float, default=0.01)
    parser.add_argument("--noise", type=float, default=0.01)
    parser.add_argument("--seed", type=int, default=15)
    parser.add_argument("--seeds", type=int, nargs="+", default=None,
                        help="fits study: repeat each pair over these noise seeds and "
                        "report the z-scores and the coverage")
    parser.add_argument("--fit-n", type=int, default=None,
                        help=f"the fit's grid (default {FIT_DEFAULTS['n']})")
    parser.add_argument("--fit-rtol", type=float, default=None,
                        help=f"the fit's IDA rtol, atol = rtol / 100 (default "
                        f"{FIT_DEFAULTS['rtol']:g})")
    parser.add_argument("--sensitivity-atol-factor", type=float, default=None,
                        help="fits study: IDA's sensitivity_atol_factor in the sensitivity "
                        "Jacobian's runs (default: the fit's)")
    parser.add_argument("--grids", type=int, nargs="+", default=[50, 100, 200])
    parser.add_argument("--rtols", type=float, nargs="+", default=[1e-6, 1e-7])
    parser.add_argument("--jacobian", choices=("fd", "sensitivities"),
                        default="sensitivities")
    parser.add_argument("--out", default=str(Path(__file__).parent / "out"))
    args = parser.parse_args()
    study = {"fits": study_fits, "bias": study_bias, "limits": study_limits}[args.study]
    rows = study(args)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    path = out / f"fit_{args.study}.csv"
    with path.open("w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(dict.fromkeys(k for r in rows for k in r)))
        w.writeheader()
        w.writerows(rows)
    print()
    table = {"fits": markdown, "bias": markdown_bias, "limits": markdown_limits}[args.study]
    print(table(rows))
    print(f"\nwrote {path}")


if __name__ == "__main__":
    main()
