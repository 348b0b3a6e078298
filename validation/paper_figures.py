"""The paper's figures 1-3 and a resonance curve, as PNG and CSV.

* Fig. 1: R(1, t) of relaxation runs for c = 10 and 100, gamma = 2 (thin) and
  gamma = 8 (thick).
* Fig. 2: St* and R(1, inf) against c on [5, 1000] (gamma = 2), from the
  transients (natural_oscillation), with the linear-mode St* as a curve.
* Fig. 3: amplitudes of p(1, .) and R(1, .) against c, forced at the right
  end with eps = 1 at St = St*(c).
* Resonance: amplitudes against St / St* for c = 50.

Runs are cached (see paper_cases.py); default n = 100 (the paper's n = 200
with --n 200: St* changes by 2e-4 between the two). Output:
``validation/out/paper_fig{1,2,3}.png``, ``paper_resonance.png`` and CSVs.

Run: ``python -m validation.paper_figures [--n 100]``.
"""

from __future__ import annotations

import argparse
import csv
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from artery_dae import GridParameters, PhysicalParameters  # noqa: E402
from artery_dae.modes import linear_modes, lowest_oscillatory_mode  # noqa: E402
from artery_dae.sweep import Case  # noqa: E402
from validation.paper_cases import C_VALUES, oscillation, run_cases

OUT = Path(__file__).parent / "out"
RESONANCE_FACTORS = (0.5, 0.7, 0.8, 0.9, 0.95, 1.0, 1.05, 1.1, 1.2, 1.5, 2.0)
#: The reproduction runs the paper's own scheme (docs/layouts.md: the default
#: staggered layout agrees to within the discretisation error).
LAYOUT = "paper"


def relaxation(c: float, gamma: float, n: int, **kw) -> Case:
    return Case(c=c, gamma=gamma, n=n, layout=LAYOUT, t_end=10.0, dt_out=0.005, **kw)


def forced(c: float, St: float, n: int, end: str = "right") -> Case:
    return Case(c=c, gamma=2.0, n=n, layout=LAYOUT, t_end=12.0, dt_out=0.005,
                scenario="forced", eps=1.0, St=St, end=end)


def write_csv(path: Path, rows: list[dict]) -> None:
    with open(path, "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=100)
    args = parser.parse_args()
    n = args.n
    OUT.mkdir(parents=True, exist_ok=True)

    print("relaxation runs (Fig. 1, 2)")
    fig2 = run_cases([relaxation(c, 2.0, n) for c in C_VALUES])
    fig1 = run_cases([relaxation(c, g, n) for c in (10.0, 100.0) for g in (2.0, 8.0)])
    osc2 = [oscillation(r) for r in fig2]
    St_star = {r["case"]["c"]: o.St_star for r, o in zip(fig2, osc2, strict=True)}
    print("forced runs at St* (Fig. 3) and around it (resonance, c = 50)")
    fig3 = run_cases([forced(c, St_star[c], n) for c in C_VALUES])
    res = run_cases([forced(50.0, f * St_star[50.0], n) for f in RESONANCE_FACTORS])

    # Fig. 1
    fig, axes = plt.subplots(2, 1, figsize=(7, 6), layout="constrained")
    for ax, c in zip(axes, (10.0, 100.0), strict=True):
        for r in fig1:
            if r["case"]["c"] == c:
                g = r["case"]["gamma"]
                s = r["series"]
                ax.plot(s["t"], s["R_mid"], lw=0.8 if g == 2.0 else 2.2, label=f"gamma = {g:g}")
        ax.set_title(f"c = {c:g}", fontsize=10)
        ax.set_ylabel("R(1, t)")
        ax.legend()
    axes[-1].set_xlabel("t")
    fig.suptitle("Fig. 1: relaxation, R(1, t)")
    fig.savefig(OUT / "paper_fig1.png", dpi=120)
    plt.close(fig)

    # Fig. 2, with the linear-mode curve
    c_fine = np.geomspace(5.0, 1000.0, 25)
    grid = GridParameters(n=n, layout=LAYOUT)
    St_lin = [lowest_oscillatory_mode(linear_modes(PhysicalParameters(c=c, gamma=2.0), grid)).St
              for c in c_fine]
    rows2 = [{"c": r["case"]["c"], "St_star": o.St_star, "St_star_fit_err": o.St_star_fit_err,
              "decay_rate": o.decay_rate, "decay_rate_fit_err": o.decay_rate_fit_err,
              "R_inf": o.R_inf,
              "R_mid_final": r["result"]["R_mid_final"],
              "Q_left_final": r["result"]["Q_left_final"],
              "Q_right_final": r["result"]["Q_right_final"]}
             for r, o in zip(fig2, osc2, strict=True)]
    write_csv(OUT / "paper_fig2.csv", rows2)
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(10, 4), layout="constrained")
    a1.semilogx([r["c"] for r in rows2], [r["St_star"] for r in rows2], "k*", ms=10,
                label="transients (fit)")
    a1.semilogx(c_fine, St_lin, "-", label="lowest linear mode")
    a1.set_xlabel("c")
    a1.set_ylabel("St*")
    a1.legend()
    a2.loglog([r["c"] for r in rows2], [r["R_inf"] - 1.0 for r in rows2], "k*-", ms=10)
    a2.set_xlabel("c")
    a2.set_ylabel("R(1, inf) - 1")
    fig.suptitle(f"Fig. 2: natural frequency and steady deformation (gamma = 2, n = {n})")
    fig.savefig(OUT / "paper_fig2.png", dpi=120)
    plt.close(fig)

    # Fig. 3
    rows3 = [{"c": r["case"]["c"], "St": r["case"]["St"], "amp_R_mid": r["result"]["amp_R_mid"],
              "amp_p_mid": r["result"]["amp_p_mid"], "max_lambda1": r["result"]["max_lambda1"],
              "max_lambda2": r["result"]["max_lambda2"]} for r in fig3]
    write_csv(OUT / "paper_fig3.csv", rows3)
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(10, 4), layout="constrained")
    a1.semilogx([r["c"] for r in rows3], [r["amp_p_mid"] for r in rows3], "k*-", ms=10)
    a1.set_xlabel("c")
    a1.set_ylabel("amplitude of p(1, .)")
    a2.loglog([r["c"] for r in rows3], [r["amp_R_mid"] for r in rows3], "k*-", ms=10)
    a2.set_xlabel("c")
    a2.set_ylabel("amplitude of R(1, .)")
    fig.suptitle("Fig. 3: forced at the right end, eps = 1, St = St*(c)")
    fig.savefig(OUT / "paper_fig3.png", dpi=120)
    plt.close(fig)

    # Resonance curve
    rows_r = [{"St_over_St_star": f, "St": r["case"]["St"], "amp_R_mid": r["result"]["amp_R_mid"],
               "amp_p_mid": r["result"]["amp_p_mid"]}
              for f, r in zip(RESONANCE_FACTORS, res, strict=True)]
    write_csv(OUT / "paper_resonance.csv", rows_r)
    fig, ax = plt.subplots(figsize=(6, 4), layout="constrained")
    ax.plot([r["St_over_St_star"] for r in rows_r], [r["amp_p_mid"] for r in rows_r], "o-",
            label="p(1, .)")
    ax2 = ax.twinx()
    ax2.plot([r["St_over_St_star"] for r in rows_r], [r["amp_R_mid"] for r in rows_r], "s--",
             color="C1", label="R(1, .)")
    ax.set_xlabel("St / St*")
    ax.set_ylabel("amplitude of p(1, .)")
    ax2.set_ylabel("amplitude of R(1, .)", color="C1")
    ax.set_title(f"resonance, c = 50, St* = {St_star[50.0]:.4f}, eps = 1", fontsize=10)
    fig.savefig(OUT / "paper_resonance.png", dpi=120)
    plt.close(fig)

    print("\nc        St*        decay    R(1,inf)-1   amp p(1,.)  amp R(1,.)")
    for r2, r3 in zip(rows2, rows3, strict=True):
        print(f"{r2['c']:6g}  {r2['St_star']:9.5f}  {r2['decay_rate']:7.4f}  "
              f"{r2['R_inf'] - 1:11.4e}  {r3['amp_p_mid']:10.4f}  {r3['amp_R_mid']:10.4e}")
    print("resonance (c = 50): " + ", ".join(f"{r['St_over_St_star']:g}: {r['amp_p_mid']:.3f}"
                                              for r in rows_r))
    print(f"wrote paper_fig1.png, paper_fig2.png/.csv, paper_fig3.png/.csv, "
          f"paper_resonance.png/.csv into {OUT}")


if __name__ == "__main__":
    main()
