"""Where does each time integrator fail as the wall viscosity gamma goes to 0?

A map of relaxation runs (the paper's section 3.6 scenario, dp = 1) over the
wall viscosity gamma (down to 0), the wall parameter c, five integrators (IDA
with max_order 5, 2 and 1 at rtol 1e-6; the trapezoidal rule with dt = 1e-3
and 2.5e-4), the grid size n and both grid layouts. Each run has a step
budget and a wall-clock limit and is classified (thresholds in the constants
below and in docs/stability.md):

- ``ok``: it completes and the oscillation of R(1, t) decays: the half
  peak-to-peak amplitude of R(1, t) over the last period of the lowest linear
  mode is below ``RING_RATIO`` times that over the first period, and the
  two-cell content of p decays in the same sense (or stays below
  ``TWO_CELL_FLOOR``);
- ``rings``: it completes, but the last-period amplitude is at least
  ``RING_RATIO`` of the first, or the two-cell content of p over the last
  period is above both ``TWO_CELL_FLOOR`` and ``RING_RATIO`` times its value
  over the first period;
- ``grows``: the amplitude ratio is above ``GROW_RATIO``, or R leaves
  (R_MIN, R_MAX) anywhere (also checked on the partial solution of a failed
  run, which is then "grows" with the failure named);
- ``failed: budget`` (step budget or wall-clock limit), ``failed: Newton``
  (the trapezoid's Newton iteration), ``failed: IDA`` (an IDA error flag),
  ``failed: non-finite``, ``failed: input`` (bad parameters or initial state).

For every (c, method, n, layout) the critical gamma is the largest gamma on
the axis whose run is not ``ok``; below it the runs are mostly not ok either
(the table says where they are). Each row of the CSV also has the IDA or
trapezoid steps, the CPU time, the amplitude ratio, the decay rate measured
from it against the linear decay rate of the lowest mode (so the numerical
damping), the two-cell content of p and of R, the steepening of R (max |R_x|
over the last period against the first) and max |p - p_ref|.

Outputs (``validation/out/``): ``stability.csv`` (one row per run),
``stability.json`` (rows, R(1, t) of the gamma = 0 runs, critical gammas),
``stability_map.png`` (classes), ``stability_evidence.png`` (IDA steps
against n, two-cell content of p against gamma) and ``stability_gamma0.png``
(R(1, t) at gamma = 0, IDA steps against gamma).
The critical-gamma table is printed and written to ``stability_table.md``.

Run: ``python -m validation.stability [--quick] [--workers 2]``, or for a map of
chosen layouts (every c on every grid, IDA q<=5 unless ``--methods``):
``python -m validation.stability --layouts staggered4 staggered --grids 50 100
--gammas 1 0.1 0 --c 5 100 1000 --t-end 1 --max-steps 20000``
(outputs ``stability_staggered4_staggered.*``; only the map is drawn and copied; the
table adds every run with the largest growth rate of the linear modes about the static
state, from ``artery_dae.grid_modes``). The full run
takes about 20 minutes on two (shared) cores; ``--quick`` runs a small subset (a few
minutes) to check the script.
"""

from __future__ import annotations

import argparse
import csv
import dataclasses
import json
import math
import time
from collections.abc import Sequence
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import Any

import numpy as np

from artery_dae import GridParameters, PhysicalParameters  # noqa: E402
from artery_dae.analysis import two_cell_content  # noqa: E402
from artery_dae.grid_modes import finite_modes, grid_scale_fraction, static_state  # noqa: E402
from artery_dae.layouts import LAYOUTS  # noqa: E402
from artery_dae.modes import linear_modes, lowest_oscillatory_mode  # noqa: E402
from artery_dae.problem import InitialStateError  # noqa: E402
from artery_dae.solution import Solution, SolverFailure  # noqa: E402
from artery_dae.sweep import Case, run_sweep, simulate_case  # noqa: E402

OUT = Path(__file__).parent / "out"
DOCS_FIGURES = Path(__file__).parent.parent / "docs" / "figures"

#: The axes of the full run.
GAMMAS = (2.0, 0.5, 0.1, 0.02, 0.0)
C_VALUES = (5.0, 50.0, 1000.0)
#: (layout, n) pairs; the paper's layout at n = 400 (about 4x the steps of
#: n = 200, each twice as dear) does not fit the time budget.
GRIDS = (("staggered", 100), ("staggered", 200), ("staggered", 400),
         ("paper", 100), ("paper", 200))
#: Every c at n = 100; the finer grids (the mesh dependence) at this c only.
C_FINE = 50.0
#: The five integrators: (name, method, max_order, dt).
METHODS = (("IDA q<=5", "ida", 5, None), ("IDA q<=2", "ida", 2, None),
           ("IDA q<=1", "ida", 1, None), ("trap dt=1e-3", "trapezoid", None, 1e-3),
           ("trap dt=2.5e-4", "trapezoid", None, 2.5e-4))
T_END = 1.0
DT_OUT = 0.002
RTOL, ATOL = 1e-6, 1e-8
#: Limits of every run: IDA steps (the binding one, reproducible), and
#: wall-clock seconds of the time stepping (a safety net on a shared machine).
IDA_MAX_STEPS = 40_000
MAX_WALL_S = 90.0

#: Classification thresholds (see the module docstring).
RING_RATIO = 0.9
GROW_RATIO = 1.5
TWO_CELL_FLOOR = 1e-3
R_MIN, R_MAX = 0.5, 2.0


@dataclasses.dataclass(frozen=True)
class StabilityCase(Case):
    """A :class:`Case` with what the maps need to know of its run.

    Parameters
    ----------
    name : str
        The integrator's name on the maps (e.g. ``"IDA q<=2"``).
    period : float
        Period 1/St of the lowest linear mode (the window of the amplitudes).
    decay_linear : float
        Decay rate of the lowest linear mode (the physical decay).
    """

    name: str = ""
    period: float = 0.2
    decay_linear: float = 0.0


def _windows(t: np.ndarray, period: float) -> tuple[np.ndarray, np.ndarray]:
    """Masks of the first and the last period of the output times."""
    first = t <= t[0] + period
    last = t >= t[-1] - period
    return first, last


def _half_ptp(x: np.ndarray) -> float:
    return 0.5 * float(np.ptp(x)) if x.size else math.nan


def measure(sol: Solution, period: float) -> dict[str, Any]:
    """Amplitude ratio, decay, two-cell content, steepening and ranges of a run.

    Parameters
    ----------
    sol : Solution
        A complete run or the partial solution of a failed one.
    period : float
        Period of the lowest linear mode (the amplitude windows).

    Returns
    -------
    dict
        ``amp_first``, ``amp_last`` (half peak-to-peak of R(1, t) over the
        first and the last period), ``amp_ratio``, ``decay_measured`` (from
        the ratio, per unit time), ``two_cell_p_first``/``_last`` and
        ``two_cell_R_last`` (largest over the period's output times, see
        ``analysis.two_cell_content``), ``Rx_first``/``Rx_last`` (largest
        |R_x|), ``ux_last``, ``max_p_dev`` (max |p - p_ref| over the run),
        ``R_min``, ``R_max``, ``t_last``; NaN where the record is too short.
    """
    t = sol.t
    out: dict[str, Any] = {"t_last": float(t[-1]) if t.size else math.nan}
    finite = np.isfinite(sol.R).all(axis=1) & np.isfinite(sol.p).all(axis=1)
    if t.size < 3 or not finite.all():
        keep = np.flatnonzero(~finite)
        stop = int(keep[0]) if keep.size else t.size
        t, R, p, u = t[:stop], sol.R[:stop], sol.p[:stop], sol.u[:stop]
    else:
        R, p, u = sol.R, sol.p, sol.u
    if t.size < 3:
        return out
    out["R_min"], out["R_max"] = float(R.min()), float(R.max())
    out["max_p_dev"] = float(np.abs(p - sol.physics.p_ref).max())
    if t[-1] - t[0] < 2.0 * period:
        return out
    first, last = _windows(t, period)
    mid = sol.mid
    a0, a1 = _half_ptp(R[first, mid]), _half_ptp(R[last, mid])
    span = 0.5 * (t[last][0] + t[last][-1]) - 0.5 * (t[first][0] + t[first][-1])
    dx = np.diff(sol.x)  # each cell's own width (staggered4's grid is graded)
    Rx = np.abs(np.diff(R, axis=1)) / dx
    ux = np.abs(np.diff(u, axis=1)) / dx
    every = max(1, int(round(period / 10.0 / (t[1] - t[0]))))

    def two_cell(field: np.ndarray, mask: np.ndarray) -> float:
        rows = np.flatnonzero(mask)[::every]
        return max(two_cell_content(field[i]) for i in rows)

    out.update(
        amp_first=a0, amp_last=a1, amp_ratio=a1 / a0 if a0 > 0 else math.nan,
        decay_measured=-math.log(a1 / a0) / span if a0 > 0 and a1 > 0 else math.nan,
        two_cell_p_first=two_cell(p, first), two_cell_p_last=two_cell(p, last),
        two_cell_R_last=two_cell(R, last),
        Rx_first=float(Rx[first].max()), Rx_last=float(Rx[last].max()),
        ux_last=float(ux[last].max()),
    )
    return out


def classify(completed: bool, m: dict[str, Any], reason: str | None = None) -> str:
    """The class of a run from its measures (thresholds: module constants)."""
    out_of_range = m.get("R_min", 1.0) <= R_MIN or m.get("R_max", 1.0) >= R_MAX
    ratio = m.get("amp_ratio", math.nan)
    grows = out_of_range or (math.isfinite(ratio) and ratio > GROW_RATIO)
    if not completed:
        kind = _failure_kind(reason or "")
        return f"grows ({kind})" if grows and kind != "budget" else f"failed: {kind}"
    if grows:
        return "grows"
    if not math.isfinite(ratio):
        return "failed: too short"
    cells = m.get("two_cell_p_last", 0.0)
    if ratio >= RING_RATIO or (cells > TWO_CELL_FLOOR
                               and cells >= RING_RATIO * m.get("two_cell_p_first", 0.0)):
        return "rings"
    return "ok"


def _failure_kind(reason: str) -> str:
    text = reason.lower()
    if "budget" in text or "wall-clock" in text or "max_steps" in text:
        return "budget"
    if "non-finite" in text:
        return "non-finite"
    if "trapezoidal" in text or "newton" in text:
        return "Newton"
    if "input" in text:
        return "input"
    return "IDA"


def run_stability(case: StabilityCase) -> dict[str, Any]:
    """Run one case (through :func:`simulate_case`) and measure it; never raises.

    Returns
    -------
    dict
        A sweep record (``status`` "ok" or "failed") with ``metrics`` (the
        measures, ``cls``, ``steps``, ``cpu_s``, ``reason``) and ``series``
        (R(1, t) and max |R_x| every 0.004, for the figures).
    """
    record: dict[str, Any] = {"case": case.to_dict(), "label": case.label()}
    start = time.process_time()
    sol, reason = None, None
    try:
        sol = simulate_case(case)
        status = "ok"
    except SolverFailure as exc:
        sol, reason, status = exc.partial, exc.reason, "failed"
    except (ValueError, InitialStateError) as exc:
        reason, status = f"input: {exc}", "failed"
    cpu = time.process_time() - start
    metrics: dict[str, Any] = {"reason": reason or "", "cpu_s": cpu}
    if sol is not None:
        metrics.update(measure(sol, case.period))
        metrics["steps"] = int(sol.stats.get("steps", 0))
        metrics["t_reached"] = float(sol.stats.get("t_reached", sol.t[-1] if sol.t.size else 0))
        stride = max(1, int(round(0.004 / case.dt_out)))
        Rx = (np.abs(np.diff(sol.R, axis=1)) / np.diff(sol.x)).max(axis=1)
        record["series"] = {"t": sol.t[::stride].tolist(), "R_mid": sol.R_mid[::stride].tolist(),
                            "Rx_max": Rx[::stride].tolist()}
    metrics["cls"] = classify(status == "ok", metrics, reason)
    record.update(status=status, metrics=metrics)
    if status == "failed":
        record.update(error_type="SolverFailure" if sol is not None else "ValueError",
                      reason=reason)
    return record


def linear_reference(c_values: Sequence[float], gammas: Sequence[float]) -> dict:
    """Period and decay rate of the lowest linear mode (staggered, n = 100) per (c, gamma)."""
    ref = {}
    for c in c_values:
        for gamma in gammas:
            mode = lowest_oscillatory_mode(linear_modes(PhysicalParameters(c=c, gamma=gamma),
                                                        GridParameters(n=100)))
            ref[(c, gamma)] = (1.0 / mode.St, max(mode.decay_rate, 0.0))
    return ref


def build_cases(gammas, c_values, grids, methods, t_end: float,
                max_steps: int = IDA_MAX_STEPS,
                c_fine: float | None = C_FINE) -> list[StabilityCase]:
    """Every (layout, n, method, c, gamma); IDA cases get the step budget ``max_steps``.

    With ``c_fine`` set, the grids finer than the coarsest run at that c only
    (the full map's mesh dependence); with ``None``, every c runs on every grid.
    """
    ref = linear_reference(c_values, gammas)
    cases = []
    for layout, n in grids:
        for name, method, order, dt in methods:
            for c in c_values:
                if (c_fine is not None and n != min(g[1] for g in grids) and c != c_fine
                        and len(c_values) > 1):
                    continue
                for gamma in gammas:
                    period, decay = ref[(c, gamma)]
                    cases.append(StabilityCase(
                        c=c, gamma=gamma, n=n, layout=layout, t_end=t_end, method=method,
                        # Each method's own fields only (the spec refuses the others').
                        **({"rtol": RTOL, "atol": ATOL, "max_order": order or 5}
                           if method == "ida" else {"dt": dt}),
                        dt_out=DT_OUT, max_steps=max_steps if method == "ida" else None,
                        max_wall_s=MAX_WALL_S, name=name,
                        period=period, decay_linear=decay,
                    ))
    # The dear ones first, so that the two workers finish together.
    return sorted(cases, key=lambda k: -(k.n * (1 if k.method == "ida" else 1e-3 / k.dt)
                                         * (2 if k.layout == "paper" else 1)))


ROW_FIELDS = ("name", "method", "max_order", "dt", "layout", "n", "c", "gamma", "cls",
              "reason", "steps", "cpu_s", "t_reached", "amp_first", "amp_last", "amp_ratio",
              "decay_measured", "decay_linear", "numerical_damping", "two_cell_p_first",
              "two_cell_p_last", "two_cell_R_last", "Rx_first", "Rx_last", "ux_last",
              "max_p_dev", "R_min", "R_max")


def rows_of(records: list[dict]) -> list[dict[str, Any]]:
    """Flat CSV rows: the case's axes, then its class and measures."""
    rows = []
    for rec in records:
        case, m = rec["case"], rec.get("metrics", {"cls": "failed: lost",
                                                   "reason": rec.get("reason", "")})
        row = {k: case.get(k) for k in ("name", "method", "layout", "n", "c", "gamma",
                                        "decay_linear")}
        row["max_order"] = case["max_order"] if case["method"] == "ida" else ""
        row["dt"] = case["dt"] if case["method"] == "trapezoid" else ""
        row.update({k: v for k, v in m.items() if k in ROW_FIELDS})
        dm = m.get("decay_measured", math.nan)
        row["numerical_damping"] = dm - case["decay_linear"] if dm == dm else math.nan
        rows.append({k: row.get(k, "") for k in ROW_FIELDS})
    return rows


def critical_gammas(rows: list[dict]) -> dict[tuple, dict]:
    """Per (c, method, layout, n): the largest not-ok gamma, its class, and the classes."""
    groups: dict[tuple, list[dict]] = {}
    for r in rows:
        groups.setdefault((r["c"], r["name"], r["layout"], r["n"]), []).append(r)
    out = {}
    for key, group in groups.items():
        group = sorted(group, key=lambda r: -r["gamma"])
        bad = [r for r in group if r["cls"] != "ok"]
        out[key] = {
            "gamma_crit": bad[0]["gamma"] if bad else None,
            "cls": bad[0]["cls"] if bad else "ok",
            "classes": [(r["gamma"], r["cls"]) for r in group],
        }
    return out


def _short(cls: str) -> str:
    return cls.replace("failed: ", "fail:")


def table_markdown(crit: dict, c_values, methods, grids) -> str:
    """The critical-gamma table: rows (c, method), columns (layout, n)."""
    head = "| c | method | " + " | ".join(f"{lay} n={n}" for lay, n in grids) + " |"
    lines = [head, "|" + "---|" * (2 + len(grids))]
    for c in c_values:
        for name, *_ in methods:
            cells = []
            for lay, n in grids:
                entry = crit.get((c, name, lay, n))
                if entry is None:
                    cells.append("-")
                elif entry["gamma_crit"] is None:
                    cells.append("ok to 0")
                else:
                    cells.append(f"{entry['gamma_crit']:g} ({_short(entry['cls'])})")
            lines.append(f"| {c:g} | {name} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def linear_growth(rows: list[dict]) -> dict[tuple, tuple[float, bool]]:
    """Per (layout, n, c, gamma) of the rows: the largest growth rate Re(s) of the linear
    modes about the static state, and whether that mode is grid-scale (more than half of
    the sine-transform energy of its R in the upper half of the wavenumbers)."""
    out = {}
    for lay, n, c, g in sorted({(r["layout"], r["n"], r["c"], r["gamma"]) for r in rows}):
        model, y = static_state(PhysicalParameters(c=c, gamma=g),
                                GridParameters(n=n, layout=lay))
        s, V = finite_modes(model, y)
        j = int(np.argmax(s.real))
        out[(lay, n, c, g)] = (float(s[j].real),
                               grid_scale_fraction(V[model.layout.indices("R"), j]) > 0.5)
    return out


def layouts_markdown(rows: list[dict], growth: dict[tuple, tuple[float, bool]], gammas,
                     method: str = "IDA q<=5") -> str:
    """Every run of one method: rows (layout, n, c), columns gamma (large to 0).

    A cell is the class, the IDA steps (k = 1000), the time reached when the run stopped
    early, and the largest linear growth rate (:func:`linear_growth`) where it is positive
    (above 1e-6: round-off is about 1e-9), marked "grid" when that mode is grid-scale.
    """
    by = {(r["layout"], r["n"], r["c"], r["gamma"]): r for r in rows if r["name"] == method}
    cols = sorted(gammas, reverse=True)
    lines = ["| layout | n | c | " + " | ".join(f"gamma = {g:g}" for g in cols) + " |",
             "|" + "---|" * (3 + len(cols))]
    for lay, n, c in sorted({k[:3] for k in by}, key=lambda k: (k[0] != "staggered4", k[1],
                                                                k[2])):
        cells = []
        for g in cols:
            r = by.get((lay, n, c, g))
            if r is None:
                cells.append("-")
                continue
            text = _short(r["cls"])
            if r["steps"] not in ("", None):
                text += f" {int(r['steps']) / 1000:.1f}k"
            t = r["t_reached"]
            if t not in ("", None) and t < 0.999:
                text += f" (t = {t:.2f})"
            rate, grid = growth.get((lay, n, c, g), (-math.inf, False))
            if rate > 1e-6:
                text += f" **Re s {rate:.3g}{' grid' if grid else ''}**"
            cells.append(text)
        lines.append(f"| {lay} | {n} | {c:g} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


CLASS_COLOURS = {"ok": "#4daf4a", "rings": "#ffd92f", "grows": "#e41a1c",
                 "failed: budget": "#984ea3", "failed: Newton": "#ff7f00",
                 "failed: IDA": "#a65628", "failed: non-finite": "#000000",
                 "other": "#999999"}


def _colour(cls: str) -> str:
    if cls.startswith("grows"):
        return CLASS_COLOURS["grows"]
    return CLASS_COLOURS.get(cls, CLASS_COLOURS["other"])


def plot_map(rows, gammas, c_values, methods, grids, path: Path, t_end: float) -> None:
    """One panel per (method, layout-n): gamma (0 at the left) against c, colour = class."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import Patch

    by = {(r["name"], r["layout"], r["n"], r["c"], r["gamma"]): r for r in rows}
    g_sorted = sorted(gammas)  # 0 first: drawn at the left
    fig, axes = plt.subplots(len(methods), len(grids), figsize=(2.9 * len(grids),
                             1.55 * len(methods) + 0.9), squeeze=False, sharex=True,
                             sharey=True)
    for i, (name, *_) in enumerate(methods):
        for j, (lay, n) in enumerate(grids):
            ax = axes[i, j]
            for a, g in enumerate(g_sorted):
                for b, c in enumerate(c_values):
                    r = by.get((name, lay, n, c, g))
                    if r is None:
                        continue
                    ax.add_patch(plt.Rectangle((a - 0.5, b - 0.5), 1, 1,
                                               color=_colour(r["cls"]), ec="white"))
                    if r["steps"] not in ("", None) and r["method"] == "ida":
                        ax.text(a, b, f"{int(r['steps']) / 1000:.0f}k"
                                if int(r["steps"]) >= 1000 else str(r["steps"]),
                                ha="center", va="center", fontsize=6)
            ax.set_xlim(-0.5, len(g_sorted) - 0.5)
            ax.set_ylim(-0.5, len(c_values) - 0.5)
            ax.set_xticks(range(len(g_sorted)), [f"{g:g}" for g in g_sorted], fontsize=7)
            ax.set_yticks(range(len(c_values)), [f"{c:g}" for c in c_values], fontsize=7)
            if i == 0:
                ax.set_title(f"{lay}, n = {n}", fontsize=9)
            if j == 0:
                ax.set_ylabel(f"{name}\nc", fontsize=8)
            if i == len(methods) - 1:
                ax.set_xlabel("gamma", fontsize=8)
    present = {(_colour(r["cls"]), "grows" if r["cls"].startswith("grows") else r["cls"])
               for r in rows}
    handles = [Patch(color=col, label=lab) for col, lab in sorted(present, key=lambda p: p[1])]
    fig.suptitle(f"Relaxation runs, t in [0, {t_end:g}]: class of each run "
                 "(IDA cells: steps taken)", y=0.995, fontsize=10)
    fig.tight_layout(rect=(0, 0, 1, 0.93))
    fig.legend(handles=handles, loc="upper center", bbox_to_anchor=(0.5, 0.975),
               ncol=len(handles), fontsize=8, frameon=False)
    fig.savefig(path, dpi=110)
    plt.close(fig)


def plot_evidence(rows, path: Path, c: float = 50.0) -> None:
    """IDA steps per unit time against n, and the two-cell content of p against gamma.

    The critical gamma itself does not move with n (see the table); what
    moves is the cost (left) and the trapezoid's grid-scale content (right).
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(11, 4))
    ax = axes[0]
    for m, order in enumerate((5, 2, 1)):
        for gamma, marker in ((2.0, "o"), (0.1, "s"), (0.0, "^")):
            for lay, style in (("staggered", "-"), ("paper", "--")):
                sel = sorted((r for r in rows if r["method"] == "ida"
                              and r["max_order"] == order and r["layout"] == lay
                              and r["c"] == c and r["gamma"] == gamma), key=lambda r: r["n"])
                if len(sel) < 2:
                    continue
                ax.plot([r["n"] for r in sel],
                        [r["steps"] / max(r["t_reached"], 1e-9) for r in sel], style,
                        marker=marker, color=f"C{m}",
                        label=f"q<={order}, gamma={gamma:g}" if lay == "staggered" else None)
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xticks([100, 200, 400], ["100", "200", "400"])
    ax.set_xlabel("n")
    ax.set_ylabel("IDA steps per unit time reached")
    ax.set_title(f"c = {c:g} (solid: staggered, dashed: paper); budget 40 000 steps",
                 fontsize=9)
    ax.legend(fontsize=6, ncol=3)
    ax = axes[1]
    for m, (name, *_) in enumerate(METHODS):
        for (lay, n), style in ((("staggered", 400), "-"), (("paper", 200), "--")):
            sel = sorted((r for r in rows if r["name"] == name and r["layout"] == lay
                          and r["n"] == n and r["c"] == c
                          and r["two_cell_p_last"] not in ("", None)
                          and math.isfinite(r["two_cell_p_last"])),
                         key=lambda r: r["gamma"])
            if sel:
                ax.plot([max(r["gamma"], 3e-3) for r in sel],
                        [r["two_cell_p_last"] for r in sel], style, marker="o",
                        color=f"C{m}", label=name if lay == "staggered" else None)
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("gamma (0 drawn at 3e-3)")
    ax.set_ylabel("two-cell content of p, last period")
    ax.set_title(f"c = {c:g}; solid: staggered n = 400, dashed: paper n = 200", fontsize=9)
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def plot_gamma0(series, rows, path: Path, c: float = 50.0) -> None:
    """R(1, t) at gamma = 0 for the five integrators, and IDA steps against gamma."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 3, figsize=(14, 3.8))
    for lay, ax in zip(("staggered", "paper"), axes[:2], strict=True):
        for rec in series:
            case = rec["case"]
            if (case["c"] == c and case["gamma"] == 0.0 and case["n"] == 100
                    and case["layout"] == lay):
                s = rec["series"]
                ax.plot(s["t"], s["R_mid"], lw=0.8, label=f"{case['name']}: {rec['cls']}")
        ax.set_title(f"R(1, t), c = {c:g}, gamma = 0, {lay}, n = 100", fontsize=9)
        ax.set_xlabel("t")
        ax.legend(fontsize=6)
    ax = axes[2]
    for m, order in enumerate((5, 2, 1)):
        for lay, style in (("staggered", "-"), ("paper", "--")):
            sel = sorted((r for r in rows if r["method"] == "ida" and r["max_order"] == order
                          and r["layout"] == lay and r["n"] == 100 and r["c"] == c),
                         key=lambda r: r["gamma"])
            if not sel:
                continue
            g = [max(r["gamma"], 3e-3) for r in sel]
            per_t = [r["steps"] / max(r["t_reached"], 1e-9) for r in sel]
            ax.plot(g, per_t, style, marker="o", color=f"C{m}",
                    label=f"IDA q<={order}, {lay}")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("gamma (0 drawn at 3e-3)")
    ax.set_ylabel("IDA steps per unit time reached")
    ax.set_title(f"c = {c:g}, n = 100", fontsize=9)
    ax.legend(fontsize=6)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def write_csv(rows: list[dict], path: Path) -> None:
    with path.open("w", newline="") as fh:
        writer = csv.DictWriter(fh, fieldnames=ROW_FIELDS)
        writer.writeheader()
        for r in rows:
            writer.writerow({k: (f"{v:.6g}" if isinstance(v, float) else v)
                             for k, v in r.items()})


def main(argv: Sequence[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true",
                        help="a small subset: gamma 0.2, 0; c = 50; n = 100; t_end = 0.6")
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--replot", action="store_true",
                        help="remake the table and figures from the saved JSON, no runs")
    parser.add_argument("--no-copy", action="store_true",
                        help="do not copy the figures to docs/figures")
    parser.add_argument("--layouts", nargs="+", choices=sorted(LAYOUTS),
                        help="a map of these layouts (e.g. staggered4 staggered) on --grids, "
                             "every c on every grid, written to stability_<layouts>.*")
    parser.add_argument("--grids", type=int, nargs="+", default=[50, 100],
                        help="grid sizes n of the --layouts map")
    parser.add_argument("--gammas", type=float, nargs="+",
                        default=[2.0, 1.0, 0.5, 0.3, 0.1, 0.01, 0.0])
    parser.add_argument("--c", type=float, nargs="+", default=[5.0, 50.0, 100.0, 1000.0])
    parser.add_argument("--methods", nargs="+", default=["IDA q<=5"],
                        choices=[m[0] for m in METHODS])
    parser.add_argument("--t-end", type=float, default=T_END)
    parser.add_argument("--max-steps", type=int, default=IDA_MAX_STEPS,
                        help="IDA step budget of each run")
    args = parser.parse_args(argv)
    gammas, c_values, grids, methods, t_end = GAMMAS, C_VALUES, GRIDS, METHODS, T_END
    max_steps, c_fine = IDA_MAX_STEPS, C_FINE
    stem = "stability"
    if args.quick:
        gammas, c_values, grids, t_end = (0.2, 0.0), (50.0,), (("staggered", 100),
                                                                ("paper", 100)), 0.6
        stem = "stability_quick"
    elif args.layouts:
        gammas, c_values, t_end = tuple(args.gammas), tuple(args.c), args.t_end
        grids = tuple((lay, n) for lay in args.layouts for n in args.grids)
        methods = tuple(m for m in METHODS if m[0] in args.methods)
        max_steps, c_fine = args.max_steps, None
        stem = "stability_" + "_".join(args.layouts)
    OUT.mkdir(parents=True, exist_ok=True)
    if args.replot:
        doc = json.loads((OUT / f"{stem}.json").read_text())
    else:
        doc = run_all(gammas, c_values, grids, methods, t_end, args.workers, max_steps,
                      c_fine)
        (OUT / f"{stem}.json").write_text(json.dumps(doc, indent=1, default=float))
    rows = doc["rows"]
    write_csv(rows, OUT / f"{stem}.csv")
    crit = critical_gammas(rows)
    table = table_markdown(crit, c_values, methods, grids)
    if args.layouts:
        growth = linear_growth(rows)
        for name in {r["name"] for r in rows}:
            table += f"\nEvery run, {name}:\n\n" + layouts_markdown(rows, growth, gammas, name)
    (OUT / f"{stem}_table.md").write_text(table)
    figures = [OUT / f"{stem}_map.png", OUT / f"{stem}_evidence.png",
               OUT / f"{stem}_gamma0.png"]
    plot_map(rows, gammas, c_values, methods, grids, figures[0], doc["t_end"])
    if not args.layouts:  # these two are drawn for the full map's axes
        plot_evidence(rows, figures[1], c=C_FINE)
        plot_gamma0(doc["series"], rows, figures[2], c=C_FINE)
    if not args.quick and not args.no_copy:
        DOCS_FIGURES.mkdir(parents=True, exist_ok=True)
        for f in figures if not args.layouts else figures[:1]:
            (DOCS_FIGURES / f.name).write_bytes(f.read_bytes())
    print(f"\n{doc['summary']}")
    print("\nCritical gamma (largest gamma on the axis whose run is not ok; its class):\n")
    print(table)


def run_all(gammas, c_values, grids, methods, t_end: float, workers: int,
            max_steps: int = IDA_MAX_STEPS, c_fine: float | None = C_FINE) -> dict[str, Any]:
    """Run every case on a pool of ``workers`` processes; the JSON document of the results."""
    start = time.perf_counter()
    cases = build_cases(gammas, c_values, grids, methods, t_end, max_steps, c_fine)
    print(f"{len(cases)} runs, t in [0, {t_end:g}], limits {max_steps} IDA steps, "
          f"{MAX_WALL_S:g} s wall", flush=True)

    def progress(done: int, total: int) -> None:
        if done % 10 == 0 or done == total:
            print(f"  {done}/{total} done ({time.perf_counter() - start:.0f} s)", flush=True)

    with ProcessPoolExecutor(max_workers=workers) as pool:
        result = run_sweep(cases, pool, runner=run_stability, progress=progress)
    records = result.records
    rows = sorted(rows_of(records), key=lambda r: (r["layout"], r["n"], r["name"], r["c"],
                                                   -r["gamma"]))
    series = [{"case": r["case"], "cls": r["metrics"]["cls"], "series": r["series"]}
              for r in records if "series" in r and r["case"]["gamma"] <= 0.02]
    wall = time.perf_counter() - start
    return {"summary": f"{result.summary_line()}; total {wall:.0f} s", "wall_s": wall,
            "t_end": t_end, "rows": rows, "series": series}


if __name__ == "__main__":
    main()
