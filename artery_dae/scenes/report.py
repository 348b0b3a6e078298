"""A scene's outputs in physical units: probes, summary, Dataset and the last cycle's panel.

The sites are the inlet, the midpoint and the outlet (nodes 0, n/2, n). At each:

- P: the transmural pressure p times the pressure scale (docs/units.md: no offset);
- Q: the flow pi r^2 U, i.e. the model's Q = R^2 u times the flow scale pi R0^2 U0 (at
  the inlet and outlet the flow the end conditions see, :func:`artery_dae.analysis.
  end_flow_rates`: a clamped membrane's flux through the end midpoint);
- dr: the radius change from its minimum over the last cycle, as the benchmark reports it
  (R - min over the last cycle of R, times R0).

The last cycle is the last ``period`` of the run (the whole run for a scene without a
period). A nondimensional scene (no scaling) reports in model units, the columns named
without units (``t``, ``P_in``, ...).
"""

from __future__ import annotations

import csv
import os
from pathlib import Path
from typing import Any, Protocol

import numpy as np

from artery_dae.analysis import end_flow_rates
from artery_dae.export import Dataset, _import
from artery_dae.scenes.scene import Scene
from artery_dae.solution import Solution

SITES = ("in", "mid", "out")
#: The suffix of a column in each output unit (``P_mid_mmHg``, ``Q_in_mls``).
_SUFFIX = {"mmHg": "mmHg", "kPa": "kPa", "Pa": "Pa", "ml/s": "mls", "mm": "mm", "s": "s",
           "m^3/s": "m3s", "m": "m", "cm": "cm", "ms": "ms"}


class SavedFigure(Protocol):
    """What this module calls on the figure it draws besides drawing it (a
    ``matplotlib.figure.Figure`` is one; matplotlib is imported only where the figure is
    drawn)."""

    def savefig(self, fname: Any, *, dpi: float) -> None:
        """Write the figure to the file ``fname``."""
        ...


def _suffix(unit: str) -> str:
    return _SUFFIX.get(unit, "".join(ch for ch in unit if ch.isalnum()))


def site_nodes(sol: Solution) -> dict[str, int]:
    """The node of each site: 0, n/2, n."""
    n = sol.grid.n
    return {"in": 0, "mid": n // 2, "out": n}


def last_cycle(sol: Solution, scene: Scene) -> np.ndarray:
    """A boolean mask of the outputs in the last cycle (t >= t_end - period, to round-off)."""
    period = scene.cycles.period
    if period is None:
        return np.ones(sol.t.size, dtype=bool)
    return sol.t >= sol.t[-1] - period * (1.0 + 1e-9)


def _convert(scene: Scene, values: np.ndarray, kind: str) -> np.ndarray:
    """Model values of kind (pressure, flow, length, time) in the scene's output units."""
    if scene.scaling is None:
        return np.asarray(values, dtype=float)
    return scene.output_units.convert(kind, scene.scaling.from_model(values, kind))


def _unit(scene: Scene, kind: str) -> str:
    return "model" if scene.output_units is None else getattr(scene.output_units, kind)


def site_series(sol: Solution, scene: Scene) -> dict[str, np.ndarray]:
    """The probes: ``t`` and, per site, ``P``, ``Q``, ``dr`` in the output units (keys
    ``P_in`` ...), over the whole run."""
    mask = last_cycle(sol, scene)
    out = {"t": _convert(scene, sol.t, "time")}
    # At the ends, the flow the end conditions see (a clamped membrane's: the flux
    # through the end midpoint, not R^2 u with u extrapolated across the clamp layer).
    ends = dict(zip(("in", "out"), end_flow_rates(sol), strict=True))
    for site, k in site_nodes(sol).items():
        R = sol.R[:, k]
        Q = ends[site] if site in ends else R**2 * sol.u[:, k]
        out[f"P_{site}"] = _convert(scene, sol.p[:, k], "pressure")
        out[f"Q_{site}"] = _convert(scene, Q, "flow")
        out[f"dr_{site}"] = _convert(scene, R - R[mask].min(), "length")
    return out


def column_names(scene: Scene) -> dict[str, str]:
    """Each probe's column name: ``t_s``, ``P_mid_mmHg``, ``Q_in_mls``, ``dr_out_mm``
    (without the suffix in a nondimensional scene)."""
    names = {"t": "t"}
    for site in SITES:
        for q in ("P", "Q", "dr"):
            names[f"{q}_{site}"] = f"{q}_{site}"
    if scene.scaling is None:
        return names
    kinds = {"t": "time", "P": "pressure", "Q": "flow", "dr": "length"}
    return {key: f"{name}_{_suffix(_unit(scene, kinds[key.split('_')[0]]))}"
            for key, name in names.items()}


def write_probes(sol: Solution, scene: Scene, path: str | os.PathLike) -> Path:
    """``probes.csv``: t, then P, Q, dr at the sites, over the whole run."""
    series = site_series(sol, scene)
    names = column_names(scene)
    path = Path(path)
    with path.open("w", newline="", encoding="utf-8") as f:
        writer = csv.writer(f)
        writer.writerow([names[k] for k in series])
        for row in np.column_stack(list(series.values())):
            writer.writerow([f"{v:.10g}" for v in row])
    return path


def summary(sol: Solution, scene: Scene, cycles: dict[str, Any] | None = None
            ) -> dict[str, Any]:
    """The last cycle at each site: systolic, diastolic, mean and pulse pressure, peak and
    mean flow, largest radius change; with the units, the cycle log (``CycleRun.log()``)
    and, with a Windkessel, the closed form P_out + (R1 + R2) mean Q_in of the periodic
    mean pressure and each site's mean against it."""
    mask = last_cycle(sol, scene)
    series = site_series(sol, scene)
    t = series["t"][mask]
    span = float(t[-1] - t[0])

    def mean(values):
        return float(np.trapezoid(values[mask], t) / span)

    sites = {}
    for site in SITES:
        P, Q, dr = (series[f"{q}_{site}"] for q in ("P", "Q", "dr"))
        sites[site] = {"systolic": float(P[mask].max()), "diastolic": float(P[mask].min()),
                       "mean": mean(P), "pulse": float(P[mask].max() - P[mask].min()),
                       "peak_flow": float(Q[mask].max()), "mean_flow": mean(Q),
                       "dr_max": float(dr[mask].max())}
    out: dict[str, Any] = {
        "scene": scene.name,
        "units": {"pressure": _unit(scene, "pressure"), "flow": _unit(scene, "flow"),
                  "length": _unit(scene, "length"), "time": _unit(scene, "time")},
        "last_cycle": [float(t[0]), float(t[-1])],
        "sites": sites,
    }
    fields = scene.fields
    if fields.get("outflow") == "windkessel" and scene.inflow is not None:
        expected = fields["p_out"] + (fields["r1"] + fields["r2"]) * scene.inflow.mean
        P_exp = float(_convert(scene, np.asarray(expected), "pressure"))
        out["windkessel_mean_pressure"] = {
            "expected": P_exp,
            "relative_difference": {s: sites[s]["mean"] / P_exp - 1.0 for s in SITES}}
    if cycles is not None:
        out["cycles"] = cycles
    return out


def to_dataset(sol: Solution, scene: Scene) -> Dataset:
    """The run as an xarray Dataset in the output units: P, Q, R, u over (t, x), with
    ``units`` and ``long_name`` attributes, the probes as variables over t, and the
    scene's name, source and provenance as attributes (needs the ``export`` extra)."""
    xr = _import("xarray", "to_dataset")
    if scene.scaling is None:
        u = sol.u
        vel_unit = "model"
    else:
        u = scene.scaling.from_model(sol.u, "velocity")
        vel_unit = "m/s"
    t = _convert(scene, sol.t, "time")
    x = _convert(scene, sol.x, "length")
    data = {
        "P": (("t", "x"), _convert(scene, sol.p, "pressure"),
              {"long_name": "transmural pressure", "units": _unit(scene, "pressure")}),
        "Q": (("t", "x"), _convert(scene, sol.R**2 * sol.u, "flow"),
              {"long_name": "flow rate pi r^2 U", "units": _unit(scene, "flow")}),
        "R": (("t", "x"), _convert(scene, sol.R, "length"),
              {"long_name": "radius", "units": _unit(scene, "length")}),
        "u": (("t", "x"), u, {"long_name": "mean axial velocity", "units": vel_unit}),
    }
    names = column_names(scene)
    long = {"P": "pressure", "Q": "flow rate", "dr": "radius change from the last cycle's "
            "minimum"}
    kinds = {"P": "pressure", "Q": "flow", "dr": "length"}
    for key, values in site_series(sol, scene).items():
        if key == "t":
            continue
        q, site = key.split("_")
        data[names[key]] = ("t", values, {"long_name": f"{long[q]} at the {site} site",
                                          "units": _unit(scene, kinds[q])})
    ds = xr.Dataset(data, coords={
        "t": ("t", t, {"long_name": "time", "units": _unit(scene, "time")}),
        "x": ("x", x, {"long_name": "axial position", "units": _unit(scene, "length")})})
    ds.attrs.update({"scene": scene.name, "scene_title": scene.title,
                     "scene_source": scene.source, "scene_provenance": scene.provenance})
    if scene.scaling is not None:
        ds.attrs.update({"scaling_R0_m": scene.scaling.R0, "scaling_U0_m_per_s":
                         scene.scaling.U0, "scaling_rho_kg_per_m3": scene.scaling.rho})
    return ds


def write_netcdf(sol: Solution, scene: Scene, path: str | os.PathLike) -> Path:
    """:func:`to_dataset` written to netCDF (scipy's engine, no netCDF4 needed)."""
    path = Path(path)
    to_dataset(sol, scene).to_netcdf(path, engine="scipy")
    return path


def plot_last_cycle(sol: Solution, scene: Scene, path: str | os.PathLike | None = None
                    ) -> SavedFigure:
    """The benchmark's panel: P, Q and dr (columns) at the inlet, midpoint and outlet
    (rows) over the last cycle, in the output units; saved to ``path`` if given."""
    from matplotlib.figure import Figure

    mask = last_cycle(sol, scene)
    series = site_series(sol, scene)
    t = series["t"][mask]
    t = t - t[0]
    fig = Figure(figsize=(11, 8), layout="constrained")
    axes = fig.subplots(3, 3, sharex=True)
    labels = {"P": f"P [{_unit(scene, 'pressure')}]", "Q": f"Q [{_unit(scene, 'flow')}]",
              "dr": f"dr [{_unit(scene, 'length')}]"}
    for i, site in enumerate(SITES):
        for j, q in enumerate(("P", "Q", "dr")):
            ax = axes[i, j]
            ax.plot(t, series[f"{q}_{site}"][mask])
            ax.set_ylabel(labels[q])
            ax.set_title(f"{q} at the {site} site", fontsize=9)
    for ax in axes[-1]:
        ax.set_xlabel(f"t in the last cycle [{_unit(scene, 'time')}]")
    fig.suptitle(f"{scene.title}: the last cycle")
    if path is not None:
        fig.savefig(path, dpi=110)
    return fig
