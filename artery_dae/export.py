"""Results users can take elsewhere: an xarray Dataset, a netCDF file, a pandas DataFrame.

xarray and pandas are optional (``pip install 'artery_dae[export]'``). They are imported
inside the functions that need them, and only there, so that ``import artery_dae`` works
and stays fast without them; calling an export function without them raises an
ImportError that names the extra. (The package's own modules are never imported late:
``tests/test_imports.py`` checks that.)

The Dataset (:func:`to_xarray`) has dimensions ``t`` (output times) and ``x`` (nodes),
and ``x_mid`` (cell midpoints) in the staggered layout:

- data variables u, R, S, p (t, x); u_midpoints (t, x_mid) in the staggered layout; the
  rates u_t, R_t, S_t, p_t (and u_midpoints_t) when the solution has them;
- the forward sensitivities, when the solution has them (``Solution.sensitivities``,
  ``docs/sensitivities.md``): one variable ``d_<field>_d_<param>`` per parameter and
  field (``d_R_d_c`` is dR/dc), with the field's dimensions, ``long_name = "dR/dc"``,
  ``units`` the field's units over the parameter's (:func:`sensitivity_units`) and
  ``sensitivity_field``, ``sensitivity_parameter``;
- every variable and coordinate has ``long_name`` and ``units = "nondimensional"`` (the
  paper's scaling, ``docs/model.md``);
- attributes, all netCDF-writable scalars: the parameters flattened with prefixed names
  (``physics_c``, ``grid_n``, ``scenario_kind``, ``options_rtol``, ``stats_steps``, ...),
  ``method``, ``success``, ``message`` and the package versions (``version_numpy``, ...).
  netCDF has no None and no booleans: a None is left out (``physics_Re`` is absent for
  the inviscid fluid) and a boolean is the integer 0 or 1. Those attributes are for
  people and other tools; the exact metadata, types and Nones included, is also kept as
  one JSON string, the attribute ``artery_dae_meta`` (what :meth:`Solution.save` stores
  as ``meta``), which is what :func:`solution_fields` reads back.
"""

from __future__ import annotations

import json
import os
import re
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any, Protocol

import numpy as np

from .checks import shown
from .metadata import solution_metadata
from .outputs import Outputs
from .params import GridParameters
from .provenance import versions as provenance_versions
from .scenarios import sensitivity_parameters

#: How to install the optional dependencies of this module.
INSTALL_HINT = "pip install 'artery_dae[export]'"
#: The fields of a Solution, as in :data:`artery_dae.solution.FIELD_NAMES`.
FIELDS = ("u", "R", "S", "p")
#: The packages whose versions a Dataset records (those of run.json, and the exporters).
#: The exporters' distributions, recorded with the others in an exported Dataset.
EXPORTERS = ("xarray", "pandas")
#: The attribute holding the exact metadata as JSON.
META_ATTR = "artery_dae_meta"
#: Metadata flattened into attributes: the dicts, prefixed with their key.
FLATTENED = ("physics", "grid", "scenario", "options", "stats")
#: Metadata of an accuracy-targeted run, kept only in the JSON attribute (nested lists).
NOT_FLATTENED = ("error_estimate", "chosen")
#: Long names of the variables (docs/model.md, "Unknown fields").
LONG_NAMES = {
    "t": "time",
    "x": "axial position (node)",
    "x_mid": "axial position (cell midpoint)",
    "u": "cross-section mean axial velocity",
    "R": "wall radius",
    "S": "undeformed (Lagrangian) axial coordinate of the wall particle at x",
    "p": "transmural pressure",
    "u_midpoints": "cross-section mean axial velocity at the cell midpoints (the unknowns "
                   "of the staggered layout)",
}
UNITS = "nondimensional"
#: The units of the sensitivity parameters (those of
#: :data:`artery_dae.solvers.sensitivity.SENSITIVITY_PARAMETERS`): all nondimensional in
#: the paper's scaling (docs/model.md, "Parameters").
PARAMETER_UNITS = {name: UNITS for name in sensitivity_parameters()}
#: The units of a sensitivity to a parameter whose units are not known here.
UNKNOWN_SENSITIVITY_UNITS = "field units per parameter unit"
#: The fields a sensitivity variable may hold, and its name: ``d_R_d_c`` for dR/dc.
SENSITIVITY_FIELDS = (*FIELDS, "u_midpoints")
_SENSITIVITY_NAME = re.compile(r"^d_(u_midpoints|u|R|S|p)_d_(\w+)$")
#: How :func:`to_dataframe` picks values at positions between nodes.
X_METHODS = ("nearest", "linear")


class DataVariable(Protocol):
    """What this module reads of a variable of a Dataset (an ``xarray.DataArray`` is one)."""

    values: np.ndarray
    dims: tuple[str, ...]


class Dataset(Protocol):
    """What this module and :mod:`artery_dae.scenes.report` read and write of a Dataset
    (an ``xarray.Dataset`` is one; xarray is optional, imported only where a Dataset is
    made or read)."""

    attrs: dict[str, Any]
    data_vars: Mapping[Any, DataVariable]

    def __getitem__(self, name: str) -> DataVariable:
        """The variable (or coordinate) ``name``."""
        ...

    def to_netcdf(self, path: Any, *, engine: str, format: str | None = None) -> object:
        """Write the Dataset to a netCDF file."""
        ...


def _import(name: str, what: str):
    """The optional module ``name``, or an ImportError saying how to install it."""
    try:
        if name == "xarray":
            import xarray as module  # optional dependency: imported here only
        else:
            import pandas as module  # optional dependency: imported here only
    except ImportError as exc:
        raise ImportError(
            f"{what} needs {name}, an optional dependency of artery_dae; install it with "
            f"{INSTALL_HINT}"
        ) from exc
    return module


def versions() -> dict[str, str]:
    """Python, the package and its dependencies, the platform, and the exporters (xarray,
    pandas): :func:`artery_dae.provenance.versions` with those two added."""
    return provenance_versions(EXPORTERS)

def _attribute(value: Any) -> Any:
    """A netCDF-writable attribute value: booleans as 0/1; None is left out by the caller."""
    if isinstance(value, bool | np.bool_):
        return int(value)
    if isinstance(value, int | float | str | np.integer | np.floating):
        return value
    return json.dumps(value)  # anything else (none today) as its JSON text


def attributes(meta: dict[str, Any]) -> dict[str, Any]:
    """The flat, netCDF-writable attributes of a Solution's metadata (see the module)."""
    attrs: dict[str, Any] = {"title": "artery_dae solution"}
    for key, value in meta.items():
        if key == "version":
            continue  # with the other versions below
        if key in NOT_FLATTENED:
            continue  # nested lists and dicts: in the JSON of META_ATTR only
        if key in FLATTENED:
            for sub, v in value.items():
                if v is not None:
                    attrs[f"{key}_{sub}"] = _attribute(v)
        elif value is not None:
            attrs[key] = _attribute(value)
    for name, version in versions().items():
        attrs[f"version_{name}"] = version
    attrs[META_ATTR] = json.dumps(meta)
    return attrs


def _variable_attrs(name: str) -> dict[str, str]:
    if name.endswith("_t") and name[:-2] in LONG_NAMES:
        return {"long_name": f"time derivative of the {LONG_NAMES[name[:-2]]}", "units": UNITS}
    return {"long_name": LONG_NAMES[name], "units": UNITS}


def sensitivity_variable(param: str, field: str) -> str:
    """The Dataset's name of d(field)/d(param): ``d_R_d_c`` for ("c", "R")."""
    return f"d_{field}_d_{param}"


def sensitivity_units(param: str, field: str) -> str:
    """The units of d(field)/d(param): the field's units over the parameter's.

    "nondimensional" for every field and parameter of the model (all are nondimensional
    in the paper's scaling); :data:`UNKNOWN_SENSITIVITY_UNITS` for a parameter not in
    :data:`PARAMETER_UNITS`.
    """
    if field not in SENSITIVITY_FIELDS:
        raise ValueError(f"field = {field!r} is not known; admissible: "
                         f"{', '.join(SENSITIVITY_FIELDS)}")
    units = PARAMETER_UNITS.get(param)
    if units is None:
        return UNKNOWN_SENSITIVITY_UNITS
    return UNITS if units == UNITS else f"{UNITS} / {units}"


def _sensitivity_attrs(param: str, field: str) -> dict[str, str]:
    return {"long_name": f"d{field}/d{param}",
            "units": sensitivity_units(param, field),
            "description": f"forward sensitivity of the {LONG_NAMES[field]} to the "
                           f"parameter {param} (docs/sensitivities.md)",
            "sensitivity_field": field, "sensitivity_parameter": param}


def to_xarray(sol: Outputs) -> Dataset:
    """The solution as an xarray Dataset (layout, names and attributes: see the module).

    The Dataset holds copies of the arrays: changing one changes not the other.

    Raises
    ------
    ImportError
        xarray is not installed (the message says ``pip install 'artery_dae[export]'``).
    """
    xr = _import("xarray", "Solution.to_xarray")
    coords = {"t": ("t", sol.t.copy(), _variable_attrs("t")),
              "x": ("x", sol.x.copy(), _variable_attrs("x"))}
    data = {k: (("t", "x"), getattr(sol, k).copy(), _variable_attrs(k)) for k in FIELDS}
    if sol.u_midpoints is not None:
        x_mid = 0.5 * (sol.x[1:] + sol.x[:-1])
        coords["x_mid"] = ("x_mid", x_mid, _variable_attrs("x_mid"))
        data["u_midpoints"] = (("t", "x_mid"), sol.u_midpoints.copy(),
                               _variable_attrs("u_midpoints"))
    for name, rate in (sol.rates or {}).items():
        dims = ("t", "x_mid") if name == "u_midpoints" else ("t", "x")
        data[f"{name}_t"] = (dims, rate.copy(), _variable_attrs(f"{name}_t"))
    for param, fields in (sol.sensitivities or {}).items():
        for name, values in fields.items():
            dims = ("t", "x_mid") if name == "u_midpoints" else ("t", "x")
            data[sensitivity_variable(param, name)] = (dims, values.copy(),
                                                       _sensitivity_attrs(param, name))
    return xr.Dataset(data, coords=coords, attrs=attributes(sol.meta()))


def to_netcdf(sol: Outputs, path: str | os.PathLike, engine: str = "scipy") -> Path:
    """Write :func:`to_xarray`'s Dataset to a netCDF file.

    Parameters
    ----------
    path : str or PathLike
        The file (written as given; ``.nc`` is the usual suffix).
    engine : str
        xarray's writer: "scipy" (default, netCDF3 64-bit offset, needs nothing beyond
        scipy), or "netcdf4" / "h5netcdf" (netCDF4, if installed).

    Returns
    -------
    Path
        The file written.
    """
    ds = to_xarray(sol)
    path = Path(path)
    ds.to_netcdf(path, engine=engine, format="NETCDF3_64BIT" if engine == "scipy" else None)
    return path


def open_netcdf(path: str | os.PathLike) -> Dataset:
    """Read a netCDF file into memory (the file is closed on return)."""
    xr = _import("xarray", "Solution.load_netcdf")
    return xr.load_dataset(Path(path))


def solution_fields(ds: Dataset) -> dict[str, Any]:
    """The arguments of :class:`Solution` from a Dataset made by :func:`to_xarray`.

    Raises
    ------
    ValueError
        ``ds`` lacks the metadata attribute, a field, or has dimensions that do not fit.
    """
    admissible = "admissible: a Dataset made by Solution.to_xarray (or its netCDF file)"
    if META_ATTR not in ds.attrs:
        raise ValueError(f"ds has no attribute {META_ATTR!r}; {admissible}")
    meta = json.loads(str(ds.attrs[META_ATTR]))
    # Copies: the Solution shares no memory with the Dataset.
    arrays = {"t": np.array(ds["t"].values, dtype=float), "x": np.array(ds["x"].values,
                                                                        dtype=float)}
    expected = {k: ("t", "x") for k in FIELDS}
    if "u_midpoints" in ds:
        expected["u_midpoints"] = ("t", "x_mid")
    for name in list(expected):
        if f"{name}_t" in ds:
            expected[f"{name}_t"] = expected[name]
    for name, dims in expected.items():
        if name not in ds:
            raise ValueError(f"ds has no variable {name!r}; {admissible}")
        if ds[name].dims != dims:
            raise ValueError(f"ds[{name!r}] has dimensions {ds[name].dims}, not {dims}; "
                             f"{admissible}")
        arrays[name] = np.array(ds[name].values, dtype=float)
    sensitivities: dict[str, dict[str, np.ndarray]] = {}
    for name in ds.data_vars:
        found = _SENSITIVITY_NAME.match(str(name))
        if found is None:
            continue
        field, param = found.groups()
        dims = ("t", "x_mid") if field == "u_midpoints" else ("t", "x")
        if field == "u_midpoints" and "u_midpoints" not in ds:
            raise ValueError(f"ds has {name!r} but no variable 'u_midpoints'; {admissible}")
        if ds[name].dims != dims:
            raise ValueError(f"ds[{name!r}] has dimensions {ds[name].dims}, not {dims}; "
                             f"{admissible}")
        sensitivities.setdefault(param, {})[field] = np.array(ds[name].values, dtype=float)
    grid = GridParameters(**meta["grid"])
    if arrays["x"].shape != (grid.n + 1,):
        raise ValueError(f"ds has {arrays['x'].size} nodes for n = {grid.n}; {admissible}")
    rates = {k[:-2]: arrays.pop(k) for k in list(arrays) if k.endswith("_t") and k != "t"}
    return dict(**arrays, **{**solution_metadata(meta), "grid": grid}, rates=rates or None,
                sensitivities=sensitivities or None)


def to_dataframe(
    sol: Outputs,
    points: Iterable[float] | None = None,
    fields: Iterable[str] = FIELDS,
    x_method: str = "nearest",
) -> Any:
    """Time series of the fields at chosen positions, one column per field and position.

    Parameters
    ----------
    points : iterable of float, optional
        Positions x in [0, L] (nondimensional); default (L/2,), the paper's x = 1.
    fields : iterable of str
        Among "u", "R", "S", "p"; all four by default.
    x_method : {"nearest", "linear"}
        "nearest": the values at the node nearest each position, and the column is named
        after that node (``R(x=0.33)`` for x = 0.333 on a grid of dx = 0.01);
        "linear": interpolated linearly between the two neighbouring nodes, and the
        column is named after the position asked for.

    Returns
    -------
    pandas.DataFrame
        Index ``t`` (the output times); columns ``R(x=1)``, ..., field by field, in the
        order of ``fields`` and then of ``points``.

    Raises
    ------
    ValueError
        A position outside [0, L] or two giving the same column; an unknown field or
        x_method.
    ImportError
        pandas is not installed (the message says ``pip install 'artery_dae[export]'``).
    """
    pd = _import("pandas", "Solution.to_dataframe")
    if x_method not in X_METHODS:
        raise ValueError(f"x_method = {x_method!r} is not known; admissible: "
                         f"{', '.join(X_METHODS)}")
    fields = list(fields)
    for name in fields:
        if name not in FIELDS:
            raise ValueError(f"fields has {name!r}; admissible: {', '.join(FIELDS)}")
    L = float(sol.x[-1])
    points = [L / 2.0] if points is None else list(np.atleast_1d(points))
    for k, xk in enumerate(points):
        if not (isinstance(xk, int | float | np.integer | np.floating)
                and np.isfinite(xk) and 0.0 <= xk <= L):
            raise ValueError(f"points[{k}] = {shown(xk)} is out of range; admissible: "
                             f"positions within [0, L] = [0, {L:g}]")
    columns = {}
    for name in fields:
        f = getattr(sol, name)
        for xk in points:
            if x_method == "nearest":
                i = int(np.argmin(np.abs(sol.x - xk)))
                label, values = f"{name}(x={sol.x[i]:g})", f[:, i]
            else:
                label = f"{name}(x={float(xk):g})"
                values = np.array([np.interp(xk, sol.x, row) for row in f])
            if label in columns:
                raise ValueError(f"points = {[float(p) for p in points]} give the column "
                                 f"{label!r} twice; admissible: positions at different "
                                 "nodes")
            columns[label] = values
    return pd.DataFrame(columns, index=pd.Index(sol.t, name="t"))
