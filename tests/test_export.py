"""Solution.to_xarray, to_netcdf / load_netcdf, from_xarray, to_dataframe (the export
extra), and the message when xarray or pandas is missing."""

from __future__ import annotations

import dataclasses
import json
import sys

import numpy as np
import pytest

from artery_dae import (
    GridParameters,
    PhysicalParameters,
    Scenario,
    Solution,
    TrapezoidOptions,
    export,
    simulate,
)
from artery_dae.config import versions as run_versions
from artery_dae.solvers.sensitivity import SENSITIVITY_PARAMETERS

xr = pytest.importorskip("xarray")
pd = pytest.importorskip("pandas")


@pytest.fixture(scope="module")
def sol():
    return simulate(PhysicalParameters(c=20.0, gamma=3.0), GridParameters(n=16),
                    Scenario(dp=2.0), t_end=0.3, dt_out=0.05)


@pytest.fixture(scope="module")
def paper():
    return simulate(PhysicalParameters(), GridParameters(n=8, layout="paper"),
                    Scenario("forced", eps=0.5, St=2.0), t_end=0.1, dt_out=0.05,
                    method="trapezoid", options=TrapezoidOptions(dt=0.01))


def test_the_dataset_layout(sol):
    ds = sol.to_xarray()
    assert dict(ds.sizes) == {"t": 7, "x": 17, "x_mid": 16}
    for name in ("u", "R", "S", "p", "R_t", "p_t"):
        assert ds[name].dims == ("t", "x")
        assert ds[name].attrs["units"] == "nondimensional" and ds[name].attrs["long_name"]
    assert ds["u_midpoints"].dims == ("t", "x_mid") and ds["u_midpoints_t"].dims == ("t", "x_mid")
    np.testing.assert_array_equal(ds["x_mid"], 0.5 * (sol.x[1:] + sol.x[:-1]))
    np.testing.assert_array_equal(ds.R.sel(x=1.0), sol.R_mid)
    np.testing.assert_array_equal(ds["p_t"], sol.rates["p"])
    assert ds["R"].attrs["long_name"] == "wall radius"
    assert ds["R_t"].attrs["long_name"] == "time derivative of the wall radius"


def test_the_attributes_are_flat_scalars(sol):
    attrs = sol.to_xarray().attrs
    assert attrs["physics_c"] == 20.0 and attrs["grid_n"] == 16 and attrs["grid_layout"] == \
        "staggered"
    assert attrs["scenario_dp"] == 2.0 and attrs["method"] == "ida"
    assert attrs["options_rtol"] == 1e-6 and attrs["stats_steps"] == sol.stats["steps"]
    assert attrs["success"] == 1 and attrs["message"] == "final time reached"
    assert attrs["physics_allow_inadmissible_c"] == 0  # booleans as 0/1
    assert "physics_Re" not in attrs and "scenario_r_out" not in attrs  # None: left out
    assert "stats_backtracks" not in attrs
    assert attrs["version_xarray"] == xr.__version__ and attrs["version_pandas"] == pd.__version__
    shared = run_versions()
    assert all(attrs[f"version_{k}"] == v for k, v in shared.items())
    for value in attrs.values():
        assert isinstance(value, int | float | str), value
    assert json.loads(attrs["artery_dae_meta"]) == json.loads(json.dumps(sol.meta()))


def test_netcdf_round_trip(sol, paper, tmp_path):
    for s, name in ((sol, "staggered.nc"), (paper, "paper.nc")):
        path = s.to_netcdf(tmp_path / name)
        assert path == tmp_path / name and path.read_bytes()[:3] == b"CDF"
        back = Solution.load_netcdf(path)
        assert back == s
        assert back.rates is not None and back.physics == s.physics
    assert Solution.load_netcdf(tmp_path / "paper.nc").u_midpoints is None
    assert "x_mid" not in xr.load_dataset(tmp_path / "paper.nc").dims
    # A change is seen (== is not trivially true), and the Dataset holds copies.
    ds = sol.to_xarray()
    ds["R"].values[2, 3] += 1e-9
    assert Solution.from_xarray(ds) != sol and sol.R[2, 3] != ds["R"].values[2, 3]
    back = Solution.from_xarray(ds)
    back.p[0, 0] = -1.0
    assert ds["p"].values[0, 0] != -1.0


def test_from_xarray_without_rates_and_refusals(sol):
    bare = dataclasses.replace(sol, rates=None)
    ds = bare.to_xarray()
    assert "R_t" not in ds and Solution.from_xarray(ds) == bare
    with pytest.raises(ValueError, match="ds has no attribute 'artery_dae_meta'; admissible"):
        Solution.from_xarray(xr.Dataset({"R": (("t", "x"), sol.R)}))
    with pytest.raises(ValueError, match="ds has no variable 'p'"):
        Solution.from_xarray(ds.drop_vars("p"))
    with pytest.raises(ValueError, match=r"ds\['R'\] has dimensions \('x', 't'\)"):
        Solution.from_xarray(ds.assign(R=ds.R.transpose()))


def test_the_dataframe_at_the_nearest_nodes(sol):
    df = sol.to_dataframe()
    assert list(df.columns) == ["u(x=1)", "R(x=1)", "S(x=1)", "p(x=1)"]
    assert df.index.name == "t"
    np.testing.assert_array_equal(df.index.to_numpy(), sol.t)
    np.testing.assert_array_equal(df["R(x=1)"].to_numpy(), sol.R_mid)
    df = sol.to_dataframe(points=[0.3, 2.0], fields=["p"])
    assert list(df.columns) == ["p(x=0.25)", "p(x=2)"]  # dx = 0.125: 0.3 is nearest 0.25
    np.testing.assert_array_equal(df["p(x=0.25)"].to_numpy(), sol.p[:, 2])


def test_the_dataframe_interpolated_in_x(sol):
    df = sol.to_dataframe(points=[0.3], fields=["R"], x_method="linear")
    assert list(df.columns) == ["R(x=0.3)"]
    expected = sol.R[:, 2] + (0.3 - 0.25) / 0.125 * (sol.R[:, 3] - sol.R[:, 2])
    np.testing.assert_allclose(df["R(x=0.3)"].to_numpy(), expected, rtol=1e-14)


def test_the_dataframe_refuses_bad_input(sol):
    with pytest.raises(ValueError, match=r"^points\[1\] = 2.5 is out of range; admissible: "
                       r"positions within \[0, L\] = \[0, 2\]$"):
        sol.to_dataframe(points=[1.0, 2.5])
    with pytest.raises(ValueError, match=r"points\[0\] = 'one' is out of range"):
        sol.to_dataframe(points=["one"])
    with pytest.raises(ValueError, match="fields has 'Q'; admissible: u, R, S, p"):
        sol.to_dataframe(fields=["Q"])
    with pytest.raises(ValueError, match="x_method = 'cubic' is not known"):
        sol.to_dataframe(x_method="cubic")
    with pytest.raises(ValueError, match="give the column 'R\\(x=1\\)' twice"):
        sol.to_dataframe(points=[1.0, 1.01], fields=["R"])


@pytest.mark.parametrize("module, call", [
    ("xarray", lambda s, p: s.to_xarray()),
    ("xarray", lambda s, p: s.to_netcdf(p / "x.nc")),
    ("xarray", lambda s, p: Solution.load_netcdf(p / "x.nc")),
    ("pandas", lambda s, p: s.to_dataframe()),
])
def test_a_missing_optional_dependency_says_how_to_install_it(sol, tmp_path, monkeypatch,
                                                              module, call):
    monkeypatch.setitem(sys.modules, module, None)  # import xarray/pandas now fails
    with pytest.raises(ImportError, match=rf"needs {module}, an optional dependency of "
                       r"artery_dae; install it with pip install 'artery_dae\[export\]'"):
        call(sol, tmp_path)


def test_importing_artery_dae_imports_neither_xarray_nor_pandas():
    import subprocess

    code = ("import sys, artery_dae, artery_dae.export; "
            "print(any(m in sys.modules for m in ('xarray', 'pandas')))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True).stdout
    assert out.strip() == "False"


def test_versions_agree_with_the_run_record():
    mine, theirs = export.versions(), run_versions()
    assert {k: mine[k] for k in theirs} == theirs
    assert mine["xarray"] == xr.__version__


def test_a_targeted_runs_estimate_is_in_the_json_attribute_not_flattened(sol, tmp_path):
    targeted = dataclasses.replace(sol, error_estimate={"R_max": 1e-6, "R_mid": [1e-6, 2e-6]},
                                   chosen={"n": 16, "rtol": 1e-6, "trials": [{"n": 8}]})
    attrs = export.attributes(targeted.meta())
    assert not any(k.startswith(("error_estimate", "chosen")) for k in attrs)
    assert json.loads(attrs[export.META_ATTR])["chosen"] == targeted.chosen
    again = Solution.load_netcdf(targeted.to_netcdf(tmp_path / "targeted.nc"))
    assert again == targeted and again.error_estimate == targeted.error_estimate


@pytest.fixture(scope="module")
def with_sens():
    return simulate(PhysicalParameters(c=20.0, gamma=3.0), GridParameters(n=16),
                    Scenario(dp=2.0), t_end=0.3, dt_out=0.05, sensitivities=("c", "gamma"))


@pytest.fixture(scope="module")
def paper_with_sens():
    return simulate(PhysicalParameters(), GridParameters(n=8, layout="paper"),
                    Scenario("forced", eps=0.5, St=2.0), t_end=0.1, dt_out=0.05,
                    method="trapezoid", options=TrapezoidOptions(dt=0.01),
                    sensitivities=("St",))


def test_the_sensitivities_are_variables_named_and_described(with_sens):
    ds = with_sens.to_xarray()
    names = {f"d_{f}_d_{p}" for p in ("c", "gamma") for f in ("u", "R", "S", "p",
                                                                "u_midpoints")}
    assert {k for k in ds.data_vars if k.startswith("d_")} == names
    for param in ("c", "gamma"):
        for field in ("u", "R", "S", "p", "u_midpoints"):
            var = ds[export.sensitivity_variable(param, field)]
            assert var.dims == (("t", "x_mid") if field == "u_midpoints" else ("t", "x"))
            np.testing.assert_array_equal(var.values, with_sens.sensitivity(param, field))
            assert var.attrs["long_name"] == f"d{field}/d{param}"
            assert var.attrs["units"] == "nondimensional"
            assert var.attrs["sensitivity_field"] == field
            assert var.attrs["sensitivity_parameter"] == param
    assert ds["d_R_d_c"].attrs["long_name"] == "dR/dc"
    assert "wall radius to the parameter c" in ds["d_R_d_c"].attrs["description"]
    np.testing.assert_array_equal(ds["d_R_d_gamma"].sel(x=1.0),
                                  with_sens.sensitivity("gamma", "R_mid"))
    assert np.abs(ds["d_R_d_c"].values).max() > 0  # not trivially zero


def test_sensitivities_survive_a_netcdf_round_trip(with_sens, paper_with_sens, tmp_path):
    for s, name in ((with_sens, "staggered.nc"), (paper_with_sens, "paper.nc")):
        back = Solution.load_netcdf(s.to_netcdf(tmp_path / name))
        assert back == s and back.sensitivities is not None
        assert list(back.sensitivities) == list(s.sensitivities)
        for param, fields in s.sensitivities.items():
            assert back.sensitivities[param].keys() == fields.keys()
            for field, values in fields.items():
                np.testing.assert_array_equal(back.sensitivities[param][field], values)
    assert set(Solution.load_netcdf(tmp_path / "paper.nc").sensitivities["St"]) == {
        "u", "R", "S", "p"}
    # A changed sensitivity is seen (== compares them), and a dropped one too.
    ds = with_sens.to_xarray()
    ds["d_p_d_gamma"].values[3, 4] += 1e-9
    assert Solution.from_xarray(ds) != with_sens
    assert Solution.from_xarray(with_sens.to_xarray().drop_vars("d_S_d_c")) != with_sens


def test_a_solution_without_sensitivities_writes_none(sol, tmp_path):
    assert sol.sensitivities is None
    ds = sol.to_xarray()
    assert not any(str(k).startswith("d_") for k in ds.data_vars)
    assert not any("sensitivity_field" in ds[k].attrs for k in ds.data_vars)
    back = Solution.load_netcdf(sol.to_netcdf(tmp_path / "plain.nc"))
    assert back.sensitivities is None and back == sol


def test_sensitivity_variables_that_do_not_fit_are_refused(with_sens, paper):
    ds = with_sens.to_xarray()
    with pytest.raises(ValueError, match=r"ds\['d_R_d_c'\] has dimensions \('x', 't'\)"):
        Solution.from_xarray(ds.assign(d_R_d_c=ds.d_R_d_c.transpose()))
    bare = paper.to_xarray()
    bare["d_u_midpoints_d_c"] = (("t", "x_mid"), np.zeros((bare.sizes["t"], 8)))
    with pytest.raises(ValueError, match="ds has 'd_u_midpoints_d_c' but no variable "
                       "'u_midpoints'"):
        Solution.from_xarray(bare)


def test_sensitivity_names_and_units():
    assert tuple(export.PARAMETER_UNITS) == SENSITIVITY_PARAMETERS
    assert export.sensitivity_variable("gamma", "u_midpoints") == "d_u_midpoints_d_gamma"
    assert export.sensitivity_units("St", "p") == "nondimensional"
    assert export.sensitivity_units("mu", "R") == "field units per parameter unit"
    with pytest.raises(ValueError, match="field = 'Q' is not known; admissible: u, R, S, p, "
                       "u_midpoints"):
        export.sensitivity_units("c", "Q")
