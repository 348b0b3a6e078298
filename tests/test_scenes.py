"""Scene files (issue 22): the schema, the built-in scenes, units, bad input, the inflow
tables, the membrane's c, the cycles to a periodic state and the outputs."""

from __future__ import annotations

import json
import math
import re
import tomllib

import numpy as np
import pytest

from artery_dae.run import build_run
from artery_dae.scaling import Scaling, wave_speed
from artery_dae.scenes import membrane
from artery_dae.scenes.cycles import cycle_change, join, run_cycles
from artery_dae.scenes.inflow import load_inflow
from artery_dae.scenes.report import column_names, site_series, summary
from artery_dae.scenes.scene import BUILTIN, builtin_path, load_scene, scene_from_mapping
from artery_dae.scenes.simulate import simulate_scene, write_outputs
from artery_dae.scenes.sources import (
    GAUSSIAN_FLOOR,
    fourier_inflow,
    gaussian_inflow,
    table_error,
)
from artery_dae.spec import FIELD_NAMES, RunSpec


def carotid_text() -> str:
    return builtin_path("carotid").read_text()


def with_line(text: str, key: str, value: str) -> str:
    """``text`` with its first line ``key = ...`` replaced by ``key = value``."""
    new, count = re.subn(rf"(?m)^{re.escape(key)} = .*$", f"{key} = {value}", text, count=1)
    assert count == 1, key
    return new


def load_text(text: str, tmp_path, name="scene.toml"):
    path = tmp_path / name
    path.write_text(text)
    return load_scene(path)


# ---------------------------------------------------------------- built-in scenes

@pytest.mark.parametrize("name", list(BUILTIN))
def test_every_builtin_scene_loads_and_states_its_units_and_provenance(name):
    scene = load_scene(name)
    raw = tomllib.loads(builtin_path(name).read_text())
    assert raw["scene"]["units"] in ("physical", "model")
    assert len(scene.provenance) > 40
    assert "Units:" in builtin_path(name).read_text()
    assert scene.name == name


def test_the_carotid_in_model_units_is_the_table_of_docs_units():
    scene = load_scene("carotid")
    f = scene.fields
    assert f["L"] == pytest.approx(42.0, rel=1e-12)
    assert f["p_ref"] == pytest.approx(10.0, rel=1e-12)
    assert math.sqrt(f["beta"] / 2) == pytest.approx(6.5333, rel=1e-4)
    assert f["r1"] == pytest.approx(6.5333, rel=1e-4)
    assert f["r2"] == pytest.approx(49.107, rel=1e-4)
    assert f["compliance"] == pytest.approx(2.2593, rel=1e-4)
    assert f["q_in_period"] == pytest.approx(372.38, rel=1e-4)
    assert f["wall"] == "tube" and f["zeta"] == 2.0
    assert set(f) <= set(FIELD_NAMES)  # every field is a run field


def test_the_thoracic_aorta_reads_its_cgs_pressure_and_zeta():
    f = load_scene("thoracic-aorta").fields
    assert f["p_ref"] == pytest.approx(10.0, rel=1e-12)
    assert f["zeta"] == 9.0
    assert f["r2"] == pytest.approx(50.431, rel=1e-4)


def test_the_single_pulse_has_a_matched_resistance_and_no_period():
    scene = load_scene("single-pulse")
    assert scene.cycles.period is None and scene.inflow.period is None
    assert scene.fields["r_out"] == pytest.approx(6.0, rel=1e-12)  # Z0 = c0_model
    assert "Re" not in scene.fields
    assert "Re" in load_scene("single-pulse-viscous").fields


def test_the_pontrelli_scene_is_the_default_run(tmp_path):
    scene = load_scene("pontrelli")
    assert scene.scaling is None and scene.fields == {}
    assert scene.run_spec(tmp_path) == scene.run_spec(tmp_path).__class__()


# ---------------------------------------------------------------- the membrane's c

def test_the_carotid_membrane_wave_speed_at_the_mean_pressure_is_the_tube_laws():
    scene = load_scene("carotid-membrane")
    f = scene.fields
    c0 = scene.scaling.to_model(wave_speed(700e3, 0.3e-3, 3e-3, 1060.0), "velocity")
    p_mean = f["p_out"] + (f["r1"] + f["r2"]) * scene.inflow.mean
    speed = membrane.wave_speed(f["c"], f["c1"], f["c3"], f["R_u"], p_mean)
    assert speed == pytest.approx(c0, rel=1e-6)  # c is stated to 8 digits in the file
    # R_u: the radius at the reference pressure is r_d (R = 1).
    from artery_dae.params import PhysicalParameters
    from artery_dae.reference import uniform_inflation
    ph = PhysicalParameters(c=f["c"], c1=f["c1"], c3=f["c3"], R_u=f["R_u"], gamma=0.0)
    assert uniform_inflation(ph) == pytest.approx(1.0, abs=1e-12)


def test_match_c_finds_the_stated_c_and_refuses_the_papers_c1():
    c, R_u = membrane.match_c(6.533316782285115, 12.594827586206891, 1.182, 0.1182)
    assert c == pytest.approx(16.67587, rel=1e-6)
    assert R_u == pytest.approx(0.84298, rel=1e-5)
    with pytest.raises(ValueError, match=r"out of reach .* admissible: a speed in \[9\.1"):
        membrane.match_c(6.533316782285115, 12.594827586206891, 11.82, 1.18)


# ---------------------------------------------------------------- units

CGS = {"length": '"12.6 cm"', "radius": '"0.30 cm"', "reference_pressure":
       '"109330 dyn/cm^2"', "thickness": '"0.03 cm"', "youngs_modulus": '"7e6 dyn/cm^2"',
       "density": '"1.06 g/cm^3"', "viscosity": '"0.04 P"', "R1": '"2487.5 dyn*s/cm^5"',
       "R2": '"18697 dyn*s/cm^5"', "C": '"1.7529e-5 cm^5/dyn"',
       "P_out": '"0 dyn/cm^2"', "period": '"1100 ms"'}


@pytest.mark.parametrize("name", ["carotid", "carotid-membrane"])
def test_the_same_scene_in_si_and_cgs_is_the_same_case(name, tmp_path):
    text = builtin_path(name).read_text()
    for key, value in CGS.items():
        text = with_line(text, key, value)
    if name == "carotid-membrane":
        text = with_line(text, "c", '"54695.201 dyn/cm"')
    si, cgs = load_scene(name).fields, load_text(text, tmp_path).fields
    assert si.keys() == cgs.keys()
    for key in si:
        if isinstance(si[key], float):
            assert cgs[key] == pytest.approx(si[key], rel=1e-12, abs=1e-300), key
        else:
            assert cgs[key] == si[key], key


# ---------------------------------------------------------------- bad input

@pytest.mark.parametrize("key, value, message", [
    ("radius", '"3 kg"', r"vessel\.radius = '3 kg' has the dimension of mass"),
    ("length", '"-126 mm"', r"vessel\.length = '-126 mm' is not positive"),
    ("R2", '"5 Pa"', r"outflow\.R2 = '5 Pa' has the dimension of"),
    ("law", '"rubber"', r"wall\.law = 'rubber' is not known"),
    ("cycles", '"forever"', r"run\.cycles = 'forever' is not known"),
    ("period", '"1 s"', r"inflow\.period = '1 s' is not the series 'cca'"),
])
def test_bad_values_are_refused_naming_the_key(key, value, message, tmp_path):
    with pytest.raises(ValueError, match=message):
        load_text(with_line(carotid_text(), key, value), tmp_path)


def test_a_missing_field_is_refused(tmp_path):
    text = re.sub(r"(?m)^youngs_modulus = .*\n", "", carotid_text())
    with pytest.raises(ValueError, match=r"vessel\.youngs_modulus is missing; admissible: "
                                         r"an elastic modulus"):
        load_text(text, tmp_path)
    with pytest.raises(ValueError, match=r"\[outflow\] is missing"):
        text = carotid_text()
        load_text(text[:text.index("[outflow]")] + text[text.index("[run]"):], tmp_path)


def test_an_unknown_key_is_refused(tmp_path):
    text = carotid_text().replace('radius = "3.0 mm"', 'radius = "3.0 mm"\nradiu = "3 mm"')
    with pytest.raises(ValueError, match=r"vessel\.radiu is not a key of \[vessel\]"):
        load_text(text, tmp_path)


def _table_scene(tmp_path, rows: str, period: str) -> str:
    (tmp_path / "q.csv").write_text("t,Q\n" + rows)
    text = carotid_text().replace('kind = "fourier"', 'kind = "table"\nfile = "q.csv"\n'
                                  't_unit = "s"\nQ_unit = "ml/s"')
    text = re.sub(r'(?m)^series = .*\n', "", text)
    return with_line(text, "period", period)


def test_an_inflow_table_is_read_in_its_units(tmp_path):
    scene = load_text(_table_scene(tmp_path, "0,5\n0.5,10\n1.0,6\n", '"1.1 s"'), tmp_path)
    sc = scene.scaling
    assert scene.inflow.Q[1] == pytest.approx(10e-6 / sc.flow, rel=1e-12)
    assert scene.inflow.t[-1] == pytest.approx(1.0 / sc.time, rel=1e-12)
    assert scene.inflow.period == pytest.approx(1.1 / sc.time, rel=1e-12)


def test_an_inflow_table_with_t_not_increasing_is_refused(tmp_path):
    with pytest.raises(ValueError, match=r"inflow\.file = 'q\.csv': t does not increase at "
                                         r"row 3 \(t = 0\.5 s after 0\.5 s\)"):
        load_text(_table_scene(tmp_path, "0,5\n0.5,10\n0.5,6\n", '"1.1 s"'), tmp_path)


def test_a_period_shorter_than_the_table_is_refused(tmp_path):
    with pytest.raises(ValueError, match=r"inflow\.period = '0\.9 s' is shorter than the "
                                         r"table 'q\.csv'"):
        load_text(_table_scene(tmp_path, "0,5\n0.5,10\n1.0,6\n", '"0.9 s"'), tmp_path)


def test_unknown_scenes_and_files_are_refused(tmp_path):
    with pytest.raises(ValueError, match=r"scene = 'nowhere\.toml' cannot be read"):
        load_scene("nowhere.toml")
    with pytest.raises(ValueError, match=r"is not a built-in scene"):
        builtin_path("aorta")
    with pytest.raises(ValueError, match=r"\[extra\] is not a table"):
        scene_from_mapping({"extra": {}})


# ---------------------------------------------------------------- inflow tables

@pytest.mark.parametrize("name, r_d, P_d, bound", [
    ("cca", 3e-3, 10933.0, 1e-8), ("uta", 12e-3, 2.84e4 / 3, 2e-7)])
def test_the_sampled_fourier_inflow_is_within_its_stated_error(name, r_d, P_d, bound):
    series = load_inflow(name).to_model(Scaling.for_vessel(r_d, 1060.0, P_d))
    fine = table_error(fourier_inflow(series, name), 20001)
    coarse = table_error(fourier_inflow(series, name, 1024), 20001)
    assert fine < bound
    assert coarse / fine > 30  # third order: 64 for a halving twice... at least 30


def test_the_gaussian_inflow_is_tabulated_then_held():
    g = gaussian_inflow(2.0, 10.0, 1.0)
    table = g.flow_table()
    assert table(10.0) == pytest.approx(2.0, rel=1e-8)  # between rows: the Hermite's error
    assert table(100.0) == pytest.approx(g.Q[-1]) and g.Q[-1] < 1e-27
    assert table_error(g) < 1e-6
    # Below GAUSSIAN_FLOOR of the peak the rows are 0 (a rest start), above it the formula.
    small = np.abs(g.formula(g.t)) < GAUSSIAN_FLOOR * 2.0
    assert g.Q[0] == 0.0 and np.all(g.Q[small] == 0.0) and small.any() and not small.all()
    assert np.array_equal(g.Q[~small], g.formula(g.t)[~small])


def test_the_inflow_table_is_written_for_the_flow_inflow(tmp_path):
    from artery_dae.flow_table import FlowTable
    scene = load_scene("carotid-membrane")
    path = scene.write_inflow(tmp_path / "inflow.csv")
    read = FlowTable.read(path, scene.inflow.period)
    t = np.linspace(0, 2 * scene.inflow.period, 37)
    assert [read(x) for x in t] == [scene.inflow.flow_table()(x) for x in t]


# ---------------------------------------------------------------- cycles and outputs

def test_cycle_change_is_relative_to_the_pulse_pressure():
    p = np.array([10.0, 14.0, 12.0])
    assert cycle_change(p + np.array([0.0, 0.04, 0.0]), p) == pytest.approx(0.01 / 1.01)
    assert cycle_change(p, p) == 0.0


def test_run_cycles_refuses_bad_settings(tmp_path):
    spec = load_scene("carotid-membrane").run_spec(tmp_path)
    with pytest.raises(ValueError, match="method = 'trapezoid'"):
        run_cycles(spec.replace(method="trapezoid"), 1.0)
    with pytest.raises(ValueError, match="count = 0 is out of range"):
        run_cycles(spec, 1.0, count=0)
    with pytest.raises(ValueError, match="period = -1"):
        run_cycles(spec, -1.0)


@pytest.fixture(scope="module")
def membrane_run(tmp_path_factory):
    """Two cycles of the carotid membrane on a coarse grid."""
    scene = load_scene("carotid-membrane")
    folder = tmp_path_factory.mktemp("membrane")
    spec = scene.run_spec(folder).replace(n=40)
    return scene, run_cycles(spec, scene.cycles.period, count=2, samples=60)


def test_two_cycles_join_into_one_solution_restarted_from_the_last_state(membrane_run):
    scene, run = membrane_run
    sol = run.solution
    T = scene.cycles.period
    assert sol.t.size == 121 and sol.t[-1] == pytest.approx(2 * T, rel=1e-14)
    assert np.all(np.diff(sol.t) > 0)
    assert run.cycles == 2 and math.isnan(run.changes[0]) and run.changes[1] > 0
    assert sol.stats["cycles"] == 2 and sol.stats["steps"] > 0
    # The restart continues the state: no jump in R at the cycle boundary.
    k = 60
    jump = np.max(np.abs(sol.R[k + 1] - sol.R[k]))
    steps = np.max(np.abs(np.diff(sol.R, axis=0)), axis=1)
    assert jump < 3 * np.median(steps)


def test_join_of_one_part_is_that_part(membrane_run):
    _, run = membrane_run
    one = join([run.solution])
    assert np.array_equal(one.t, run.solution.t) and np.array_equal(one.p, run.solution.p)
    assert one.stats["steps"] == run.solution.stats["steps"] and one.stats["cycles"] == 1


def test_probes_and_summary_are_in_the_scenes_units(membrane_run, tmp_path):
    scene, run = membrane_run
    sol = run.solution
    names = column_names(scene)
    assert names["t"] == "t_s" and names["P_mid"] == "P_mid_mmHg"
    assert names["Q_in"] == "Q_in_mls" and names["dr_out"] == "dr_out_mm"
    series = site_series(sol, scene)
    mid = sol.grid.n // 2
    sc = scene.scaling
    assert series["P_mid"][5] == pytest.approx(sol.p[5, mid] * sc.pressure / 133.322387415,
                                               rel=1e-9)
    assert series["Q_mid"][5] == pytest.approx(
        sol.R[5, mid] ** 2 * sol.u[5, mid] * sc.flow * 1e6, rel=1e-9)
    # The inlet's flow is the one prescribed (the flux through the clamped end midpoint).
    # Rbar^2 v = Q is an algebraic row, which IDA's Newton iteration meets to its own test
    # (the weighted update norm below 0.33 at rtol 1e-6): a few rtol, not round-off
    # (measured: 1.47e-6 at one of the 121 outputs, numpy 2.4.6, scikit-sundae 1.2.0).
    table = scene.inflow.flow_table()
    prescribed = np.array([table(t) for t in sol.t]) * sc.flow * 1e6
    rtol = scene.run_spec(tmp_path).rtol
    assert series["Q_in"] == pytest.approx(prescribed, rel=5 * rtol,
                                           abs=1e-9 * prescribed.max())
    s = summary(sol, scene, run.log())
    m = s["sites"]["mid"]
    assert m["systolic"] - m["diastolic"] == pytest.approx(m["pulse"])
    assert m["diastolic"] < m["mean"] < m["systolic"]
    assert s["units"]["pressure"] == "mmHg" and s["cycles"]["cycles"] == 2
    assert "windkessel_mean_pressure" in s
    # dr from the last cycle's minimum: 0 at its minimum, 0 at the clamped ends.
    last = sol.t >= sol.t[-1] - scene.cycles.period * (1 + 1e-9)
    assert series["dr_mid"][last].min() == 0.0
    assert np.all(series["dr_in"] == 0.0)
    paths = write_outputs(type("R", (), {"scene": scene, "solution": sol,
                                         "summary": lambda self: s})(), tmp_path)
    header = paths["probes"].read_text().splitlines()[0].split(",")
    assert header[:4] == ["t_s", "P_in_mmHg", "Q_in_mls", "dr_in_mm"]
    assert json.loads(paths["summary"].read_text())["scene"] == "carotid-membrane"
    assert paths["figures"].stat().st_size > 10_000


def test_the_dataset_has_units(membrane_run, tmp_path):
    pytest.importorskip("xarray")
    from artery_dae.scenes.report import to_dataset, write_netcdf
    scene, run = membrane_run
    ds = to_dataset(run.solution, scene)
    assert ds["P"].attrs["units"] == "mmHg" and ds["Q"].attrs["units"] == "ml/s"
    assert ds["t"].attrs["units"] == "s" and ds["x"].attrs["units"] == "mm"
    assert ds["x"].values[-1] == pytest.approx(126.0, rel=1e-12)
    import xarray as xr
    path = write_netcdf(run.solution, scene, tmp_path / "f.nc")
    with xr.open_dataset(path, engine="scipy") as back:
        assert back["P_mid_mmHg"].attrs["units"] == "mmHg"


def test_the_single_pulse_runs_with_p_ref_0_and_its_crest_is_z0_q_max(tmp_path):
    """The tube law with P_d = 0; at the inlet of a simple wave p = Z0 Q (linear theory:
    20.63 Pa; at n = 1000 the grid's dispersion keeps it within 1 %: 0.63 %, and 5 % at
    n = 400; docs/scenes.md)."""
    scene = load_scene("single-pulse")
    assert scene.fields["p_ref"] == 0.0
    sc = scene.scaling
    run = simulate_scene(scene, tmp_path, n=1000, t_end=sc.to_model(0.15, "time"),
                         dt_out=sc.to_model(5e-4, "time"))
    sol = run.solution
    P_in = sc.from_model(sol.p[:, 0], "pressure")
    phys = scene.physical
    Z0 = phys["blood.density"] * phys["vessel.wave_speed"] / (
        math.pi * phys["vessel.radius"] ** 2)
    assert P_in.max() == pytest.approx(Z0 * phys["inflow.peak"], rel=1e-2)
    assert abs(P_in[0]) < 1e-9 * P_in.max()  # the rest start: Q(0) = 0 (GAUSSIAN_FLOOR)
    s = run.summary()
    assert s["units"]["pressure"] == "Pa" and s["sites"]["in"]["systolic"] == \
        pytest.approx(P_in.max(), rel=1e-12)


def test_a_cycle_of_the_thoracic_aorta_carries_the_inflows_mean_flow(tmp_path):
    """One cycle of a tube scene with the Windkessel (coarse): the inlet carries the
    series' mean flow (the table to its stated error), the outlet's P = P_c + R1 Q."""
    scene = load_scene("thoracic-aorta")
    spec = scene.run_spec(tmp_path).replace(n=20, rtol=1e-5, atol=1e-7)
    assert build_run(spec).physics.wall == "tube"
    run = run_cycles(spec, scene.cycles.period, count=1, samples=400)
    sol = run.solution
    Q_in = sol.R[:, 0] ** 2 * sol.u[:, 0]
    mean_in = np.trapezoid(Q_in, sol.t) / scene.cycles.period
    assert mean_in == pytest.approx(scene.inflow.mean, rel=2e-3)
    # From the steady start at P_out + (R1 + R2) Q_in(0) the Windkessel charges.
    series = site_series(sol, scene)
    assert series["P_out"][-1] > 10 * series["P_out"][0]


def test_the_elastic_thoracic_aorta_reaches_a_periodic_state(tmp_path):
    """The benchmark's elastic wall, until periodic at the scene's n and tolerances
    (max_order 2): the change falls below 1e-3 within 14 cycles (measured 12 at n = 200;
    6 s of CPU)."""
    scene = load_scene("thoracic-aorta")
    assert scene.fields.get("gamma", 0.0) == 0.0
    result = simulate_scene(scene, tmp_path)
    assert result.cycles.periodic and result.cycles.cycles <= 14
    assert result.cycles.last_change < 1e-3


@pytest.mark.slow
def test_the_elastic_thoracic_aortas_odd_even_part_does_not_grow_at_order_5(tmp_path):
    """At IDA order 5 (whose steps follow the short waves, so that it adds no damping of
    its own) the odd-even part max |p_i - (p_(i-1) + p_(i+1)) / 2| of three cycles at
    n = 100: measured 1.57e-3, 1.32e-3, 1.56e-3. With the flux end's K_end from the
    extrapolated velocity (before staggered_tube.py took it from Q) it grew 7.8e-3,
    2.9e-2, 1.1e-1."""
    scene = load_scene("thoracic-aorta")
    spec = scene.run_spec(tmp_path).replace(n=100, rtol=1e-6, atol=1e-8, max_order=5)
    run = run_cycles(spec, scene.cycles.period, count=3, samples=scene.cycles.samples,
                     mean_flow=scene.inflow.mean)
    p, k = run.solution.p, scene.cycles.samples
    odd_even = np.abs(p[:, 1:-1] - 0.5 * (p[:, :-2] + p[:, 2:]))
    per_cycle = [odd_even[i * k:(i + 1) * k].max() for i in range(3)]
    assert per_cycle[2] < 1.5 * per_cycle[0]
    assert per_cycle[2] < 5e-3


@pytest.mark.slow
def test_the_carotid_membrane_reaches_a_periodic_state(tmp_path):
    """Until periodic at n = 200: the change falls below 1e-3 within 8 cycles."""
    result = simulate_scene(load_scene("carotid-membrane"), tmp_path)
    assert result.cycles.periodic and result.cycles.cycles <= 8
    assert result.cycles.last_change < 1e-3


def test_the_charged_start_begins_at_the_windkessels_mean_pressure(tmp_path):
    """charged_start: the steady flow of Q_in(0) ending at P_out + (R1 + R2) mean Q, the
    capacitor at that less R1 Q_in(0); the run's own start ends at (R1 + R2) Q_in(0)."""
    from artery_dae.scenes.cycles import charged_start

    scene = load_scene("thoracic-aorta")
    assert scene.cycles.start == "charged"
    f = scene.fields
    run = build_run(scene.run_spec(tmp_path).replace(n=20))
    problem = run.problem()
    charged = charged_start(problem, scene.inflow.mean)
    model = problem.model
    Q0 = scene.inflow.flow_table()(0.0)
    p = model.layout.indices("p")
    expected = f["p_out"] + (f["r1"] + f["r2"]) * scene.inflow.mean
    # To the consistent start, which re-solves the algebraic p(L) = P_c + R1 Q(L) with the
    # run's end flux (by 2e-5 to 5e-5 here, model units, in a mean of 13.4): the level is
    # the point, not the digits.
    assert charged.y0[p][-1] == pytest.approx(expected, abs=1e-4)
    assert problem.y0[p][-1] == pytest.approx(f["p_out"] + (f["r1"] + f["r2"]) * Q0,
                                              abs=1e-4)
    assert abs(problem.y0[p][-1] - expected) > 0.1 * expected  # the two starts differ
    P_c = charged.y0[model.cond_slots[1]][1]
    assert P_c == pytest.approx(expected - f["r1"] * Q0, abs=1e-4)
    assert np.max(np.abs(model.residual(0.0, charged.y0, charged.yp0))) < 1e-8
    with pytest.raises(ValueError, match="start = 'charged' with inflow 'pressure'"):
        charged_start(build_run(RunSpec(n=8, t_end=0.1)).problem(), 1.0)


def test_a_bad_start_is_refused(tmp_path):
    text = carotid_text().replace("tolerance = 1e-3", 'tolerance = 1e-3\nstart = "cold"')
    with pytest.raises(ValueError, match=r"run\.start = 'cold' is not known"):
        load_text(text, tmp_path)
    steady = carotid_text().replace("tolerance = 1e-3", 'tolerance = 1e-3\nstart = "steady"')
    assert load_text(steady, tmp_path).cycles.start == "steady"


def test_the_targets_choices_from_the_estimates():
    from artery_dae.scenes.targeted import RATIO_BOUNDS, periodic_tolerance, space_n

    # d / 3 (2 n_p / n)^2 <= budget: d = 0.3, n_p = 50, budget 0.01 -> n >= 100 sqrt(10).
    n = space_n(0.3, 50, 0.01)
    assert n == 318 and 0.3 / 3 * (100 / n) ** 2 <= 0.01 < 0.3 / 3 * (100 / (n - 2)) ** 2
    assert space_n(1e-9, 50, 0.01) == 50  # never below the pilot
    with pytest.raises(ValueError, match="budget = 0"):
        space_n(0.3, 50, 0)
    tol, r = periodic_tolerance([float("nan"), 0.4, 0.04, 0.004], 40.0, 0.01)
    assert r == pytest.approx(0.1) and tol * 40.0 * r / (1 - r) == pytest.approx(0.01)
    assert periodic_tolerance([float("nan"), 0.5], 40.0, 0.01)[1] == RATIO_BOUNDS[1]


def test_a_scenes_max_order_reaches_the_run_and_is_checked(tmp_path):
    assert load_scene("carotid").fields["max_order"] == 2  # the elastic scenes' choice
    scene = load_text(with_line(carotid_text(), "max_order", "3"), tmp_path)
    assert scene.fields["max_order"] == 3
    assert scene.run_spec(tmp_path).max_order == 3
    for bad in ("6", "0"):
        with pytest.raises(ValueError, match=rf"run\.max_order = {bad} is out of range"):
            load_text(with_line(carotid_text(), "max_order", bad), tmp_path)


def test_a_plain_install_writes_a_scenes_outputs_without_fields_nc(membrane_run, tmp_path,
                                                                   monkeypatch):
    """Without the export extra (xarray), fields.nc is left out with one warning and the
    other outputs are written (it raised ImportError, a traceback from the command line)."""
    from artery_dae.scenes import report

    def no_xarray(*args, **kwargs):
        raise ImportError("to_dataset needs xarray, an optional dependency of artery_dae")

    monkeypatch.setattr(report, "write_netcdf", no_xarray)
    scene, run = membrane_run
    result = type("R", (), {"scene": scene, "solution": run.solution,
                            "summary": lambda self: {"scene": scene.name}})()
    with pytest.warns(UserWarning, match=r"fields\.nc not written: to_dataset needs xarray"):
        paths = write_outputs(result, tmp_path, ("probes", "netcdf", "summary"))
    assert set(paths) == {"probes", "summary"}
    assert not (tmp_path / "fields.nc").exists()
