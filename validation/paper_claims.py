"""Each finding of the paper checked as a number: claim, our figure, holds or not.

The findings are those listed in section 4 of the paper (see
``docs/model.md``, section "What the paper reports"). Every row is measured
on runs of this code (cached with paper_figures.py, see paper_cases.py); a row that
does not hold says so, with the figure. Prints a table and writes
``validation/out/paper_claims.csv`` and ``paper_claims.md``.

Tolerances, stated once: "independent of" means within 1 % (St*, R(1, inf))
or 5 % (decay rate, a smaller and harder-to-measure number); "the same
amplitudes" within 1 %.

Run: ``python -m validation.paper_claims [--n 100]``.
"""

from __future__ import annotations

import argparse
import csv
from pathlib import Path

import numpy as np

from validation.paper_cases import C_VALUES, oscillation, run_cases
from validation.paper_figures import RESONANCE_FACTORS, forced, relaxation

OUT = Path(__file__).parent / "out"


def spread(values) -> float:
    """max/min - 1 of positive values."""
    v = np.asarray(values, dtype=float)
    return float(v.max() / v.min() - 1.0)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=100)
    args = parser.parse_args()
    n = args.n
    OUT.mkdir(parents=True, exist_ok=True)

    base = run_cases([relaxation(c, 2.0, n) for c in C_VALUES])
    g8 = run_cases([relaxation(c, 8.0, n) for c in (10.0, 100.0)])
    dp = run_cases([relaxation(50.0, 2.0, n, dp=d) for d in (0.5, 2.0)])
    soft = run_cases([relaxation(50.0, g, n) for g in (0.0, 0.2)])
    # St*, decay rate and R(1, inf) from each relaxation run's R(1, t).
    for r in [*base, *g8, *dp, *soft]:
        if r["status"] == "ok":
            try:
                o = oscillation(r)
                r["result"].update(St_star=o.St_star, decay_rate=o.decay_rate, R_inf=o.R_inf)
            except ValueError as exc:
                r["result"].update(St_star=None, decay_rate=None, R_inf=None,
                                   oscillation_note=str(exc))
                print(f"  no oscillation fit for {r['label']}: {exc}")
    by_c = {r["case"]["c"]: r for r in base}
    res = lambda r: r["result"]  # noqa: E731
    St = {c: res(r)["St_star"] for c, r in by_c.items()}
    right = run_cases([forced(c, St[c], n) for c in C_VALUES])
    left = run_cases([forced(50.0, St[50.0], n, end="left")])[0]
    resonance = run_cases([forced(50.0, f * St[50.0], n) for f in RESONANCE_FACTORS])

    rows = []

    def row(claim, figure, holds, note=""):
        rows.append({"claim": claim, "our figure": figure,
                     "holds": "yes" if holds else "NO", "note": note})

    # Natural frequency and decay.
    d_g = [abs(res(g)["St_star"] / St[g["case"]["c"]] - 1) for g in g8]
    row("St* does not change with gamma", f"|St*(8)/St*(2) - 1| = {max(d_g):.1e} "
        f"(c = 10, 100)", max(d_g) < 0.01)
    row("St* does not change with the initial data",
        f"|St*(dp)/St*(dp=1) - 1| = "
        f"{max(abs(res(r)['St_star'] / St[50.0] - 1) for r in dp):.1e} (dp = 0.5, 2; c = 50)",
        max(abs(res(r)["St_star"] / St[50.0] - 1) for r in dp) < 0.01)
    St_list = [St[c] for c in C_VALUES]
    row("St* increases with c", "St* = " + ", ".join(f"{s:.3f}" for s in St_list)
        + f" for c = {', '.join(f'{c:g}' for c in C_VALUES)}",
        bool(np.all(np.diff(St_list) > 0)))
    decays = [res(by_c[c])["decay_rate"] for c in C_VALUES]
    row("the attenuation does not depend on c",
        f"decay rate {min(decays):.4f} .. {max(decays):.4f} over c = 5 .. 1000 "
        f"(spread {spread(decays):.1%})", spread(decays) < 0.05,
        "the decay rate falls slowly with c")
    inc = [res(g)["decay_rate"] / res(by_c[g["case"]["c"]])["decay_rate"] for g in g8]
    row("the attenuation grows with gamma", "decay(gamma=8)/decay(gamma=2) = "
        + ", ".join(f"{x:.2f}" for x in inc) + " (c = 10, 100)", min(inc) > 1.0)

    # Steady deformation and flow.
    R_inf = [res(by_c[c])["R_inf"] for c in C_VALUES]
    row("R(1, inf) decreases with c", "R(1,inf) - 1 = "
        + ", ".join(f"{r - 1:.2e}" for r in R_inf), bool(np.all(np.diff(R_inf) < 0)))
    dR_g = max(abs((res(g)["R_inf"] - 1) / (res(by_c[g["case"]["c"]])["R_inf"] - 1) - 1)
               for g in g8)
    row("R(1, inf) does not depend on gamma",
        f"relative change of R(1,inf) - 1: {dR_g:.1e} (c = 10, 100)", dR_g < 0.01)
    dR_dp = max(abs((res(r)["R_inf"] - 1) / (res(by_c[50.0])["R_inf"] - 1) - 1) for r in dp)
    row("R(1, inf) does not depend on the initial data",
        f"relative change of R(1,inf) - 1: {dR_dp:.1e} (dp = 0.5, 2; c = 50)", dR_dp < 0.01,
        "the final flux depends on dp, the deformation only at O(Q^2 / p_ref)")
    Q = [(res(r)["Q_left_final"], res(r)["Q_right_final"]) for r in base]
    rel = max(abs(a - b) / abs(0.5 * (a + b)) for a, b in Q)
    row("final flow rates equal at both ends and positive",
        f"max |Q(0) - Q(L)| / Q = {rel:.1e}; min Q = {min(min(q) for q in Q):.4f}",
        rel < 1e-3 and min(min(q) for q in Q) > 0)
    S_ratio = max(r["max_S_dev"] / r["max_R_dev"] for r in base)
    row("the axial motion S is very small next to the radial one",
        f"max |S - x| / max |R - 1| <= {S_ratio:.2f} over the relaxation runs", S_ratio < 0.2)

    # Forcing.
    amp_r = res(right[C_VALUES.index(50.0)])
    d_left = max(abs(res(left)[k] / amp_r[k] - 1) for k in ("amp_R_mid", "amp_p_mid"))
    row("forcing at the left end gives the same amplitudes",
        f"relative difference {d_left:.1e} (c = 50, St = St*)", d_left < 0.01)
    amps = [res(r)["amp_p_mid"] for r in resonance]
    k_peak = int(np.argmax(amps))
    row("the amplitude peaks at St = St*",
        f"largest p(1,.) amplitude at St/St* = {RESONANCE_FACTORS[k_peak]:g} of "
        + ", ".join(f"{f:g}" for f in RESONANCE_FACTORS), RESONANCE_FACTORS[k_peak] == 1.0)
    mean_shift = []
    for r, c in zip(right, C_VALUES, strict=True):
        # The mean is the constant of C + a cos + b sin fitted over the whole
        # forcing periods of the second half (a plain average over a partial
        # period is biased by the large oscillation).
        s, St_f = r["series"], r["case"]["St"]
        t = np.asarray(s["t"])
        m = int(np.floor(0.5 * (t[-1] - t[0]) * St_f))
        w = t >= t[-1] - m / St_f - 1e-12
        basis = np.column_stack([np.ones(w.sum()), np.cos(2 * np.pi * St_f * t[w]),
                                 np.sin(2 * np.pi * St_f * t[w])])
        mean = np.linalg.lstsq(basis, np.asarray(s["R_mid"])[w], rcond=None)[0][0]
        mean_shift.append(abs(mean - res(by_c[c])["R_inf"]) / (res(by_c[c])["R_inf"] - 1))
    worst = int(np.argmax(mean_shift))
    row("forced oscillations are about the p_ref steady state",
        f"|mean R(1,.) - R(1,inf)| / (R(1,inf) - 1) <= {max(mean_shift):.1e} "
        f"(largest at c = {C_VALUES[worst]:g}; resonant forcing, eps = 1)",
        max(mean_shift) < 0.05)

    # Stretches.
    l1 = max(max(res(r)["max_lambda1"] for r in base), max(res(r)["max_lambda1"] for r in right))
    l2 = max(max(res(r)["max_lambda2"] for r in base), max(res(r)["max_lambda2"] for r in right))
    row("max lambda1 = 1.02 over x and t (paper)", f"{l1:.4f} (all runs here, c = 5..1000)",
        abs(l1 - 1.02) < 0.005, "our stretches are smaller: see docs/paper.md")
    row("max lambda2 = 1.13 over x and t (paper)", f"{l2:.4f} (all runs here, c = 5..1000)",
        abs(l2 - 1.13) < 0.01, "see docs/paper.md")

    # Low wall viscosity.
    def soft_text(r):
        if r["status"] != "ok":
            return f"gamma = {r['case']['gamma']:g}: failed ({r.get('reason', '')})"
        s_ = res(r)
        tail = (f"St* = {s_['St_star']:.4f}, decay {s_['decay_rate']:.4f}"
                if s_.get("St_star") else "no decaying oscillation to fit")
        ptp = np.ptp(np.asarray(r["series"]["R_mid"])[np.asarray(r["series"]["t"]) >= 9.0])
        return (f"gamma = {r['case']['gamma']:g}: completed, {tail}, "
                f"R(1,t) still varies by {ptp:.1e} over t in [9, 10]")

    soft_txt = "; ".join(soft_text(r) for r in soft)
    row("below a critical gamma convergence fails (no steady state as gamma -> 0)",
        soft_txt + " (c = 50, IDA)", any(r["status"] != "ok" for r in soft),
        "the stability study of issue 6 maps this over (gamma, c)")

    width = max(len(r["claim"]) for r in rows)
    print(f"{'claim':{width}}  holds  our figure")
    for r in rows:
        print(f"{r['claim']:{width}}  {r['holds']:5}  {r['our figure']}"
              + (f"  [{r['note']}]" if r["note"] and r["holds"] == "NO" else ""))
    with open(OUT / "paper_claims.csv", "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    md = ["| claim of the paper | our figure | holds |", "|---|---|---|"]
    md += [f"| {r['claim']} | {r['our figure']} | {r['holds']} |"
           for r in ({k: str(v).replace("|", "\\|") for k, v in r.items()} for r in rows)]
    (OUT / "paper_claims.md").write_text("\n".join(md) + "\n")
    print(f"wrote {OUT / 'paper_claims.csv'} and {OUT / 'paper_claims.md'}")


if __name__ == "__main__":
    main()
