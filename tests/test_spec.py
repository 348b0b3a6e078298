"""The run specification: one schema for the API, the CLI, config files and sweeps."""

from __future__ import annotations

import dataclasses
import json
import re

import numpy as np
import pytest

from artery_dae import (
    GridParameters,
    IDAOptions,
    PhysicalParameters,
    Run,
    RunSpec,
    Scenario,
    TrapezoidOptions,
)
from artery_dae.cli.parse import parsers
from artery_dae.config import run_options
from artery_dae.run import build_run, solve_spec
from artery_dae.scenarios import end_parameters
from artery_dae.solvers import (
    COMMON_OPTION_FIELDS,
    METHODS,
    solve_ida,
    solve_trapezoid,
    solver_method,
)
from artery_dae.spec import FIELD_NAMES, GROUPS, field_info


def test_every_field_is_a_flag_and_a_config_key():
    flags = {a.dest for a in parsers()[1]._actions if a.option_strings}
    assert set(FIELD_NAMES) <= flags and set(FIELD_NAMES) <= set(run_options())
    info = field_info()
    assert {f.group for f in info.values()} == set(GROUPS)
    assert info["St"].flag == "--St" and info["St"].aliases == ("st",)
    assert info["method"].choices == ("ida", "trapezoid") and info["n"].kind is int
    for method, entry in METHODS.items():
        assert all(info[name].group == "solver" for name in entry.fields), method


def test_the_method_table_is_the_one_source_of_the_methods_and_their_options():
    """Each method declares its name, display name, own option fields (fields of its options
    class and of RunSpec), options class and solver; the spec builds options from it."""
    assert list(METHODS) == ["ida", "trapezoid"] and field_info()["method"].choices == (
        "ida", "trapezoid")
    own = [name for entry in METHODS.values() for name in entry.fields]
    assert len(own) == len(set(own)) and not set(own) & set(COMMON_OPTION_FIELDS)
    for name, entry in METHODS.items():
        assert entry.name == name and solver_method(name) is entry and entry.display_name
        option_fields = {f.name for f in dataclasses.fields(entry.options_class)}
        assert set(entry.fields + COMMON_OPTION_FIELDS) <= option_fields & set(FIELD_NAMES)
        built = RunSpec(method=name, max_steps=77).options()
        assert type(built) is entry.options_class and built.max_steps == 77
    assert METHODS["ida"].solve is solve_ida and METHODS["trapezoid"].solve is solve_trapezoid
    with pytest.raises(ValueError, match="^method = 'rk4' is not known; admissible: ida, "
                                         "trapezoid$"):
        solver_method("rk4")
    with pytest.raises(ValueError, match="^method = None is not known"):
        solver_method(None)
    # The trapezoid checks its step budget before anything is built; IDA has nothing to check.
    assert METHODS["ida"].check_span is None
    with pytest.raises(ValueError, match="^dt = 0.5 is out of range"):
        METHODS["trapezoid"].check_span(0.1, TrapezoidOptions(dt=0.5))
    with pytest.raises(ValueError, match="^dt = 0.5 is out of range"):
        build_run(RunSpec(method="trapezoid", dt=0.5, t_end=0.1))


def test_build_gives_the_validated_objects():
    spec = RunSpec(c=20.0, gamma=8.0, p_ref=12.0, L=3.0, Re=100.0, n=16, layout="paper",
                   scenario="forced", eps=0.5, St=2.0, end="left", Re_initial=2.0,
                   max_order=3, max_steps=1000, t_end=0.5, dt_out=0.05)
    run = build_run(spec)
    assert isinstance(run, Run)
    assert run.physics == PhysicalParameters(c=20.0, gamma=8.0, p_ref=12.0, L=3.0, Re=100.0)
    assert run.grid == GridParameters(n=16, layout="paper")
    assert run.scenario == Scenario("forced", eps=0.5, St=2.0, end="left", Re_initial=2.0)
    assert run.options == IDAOptions(max_order=3, max_steps=1000)
    assert run.output_times.size == 11 and run.t_end == 0.5
    trapezoid = build_run(RunSpec(method="trapezoid", dt=0.01, max_wall_s=5.0))
    assert trapezoid.options == TrapezoidOptions(dt=0.01, max_wall_s=5.0)


@pytest.mark.parametrize(
    "changes, match",
    [
        ({"c": "50"}, r"^c = '50' is not a number"),
        ({"n": 200.0}, r"^n = 200.0 is not an integer"),
        ({"c": 2000.0}, r"^c = 2000.0 is above the paper's admissible range"),
        ({"layout": "grid"}, r"^layout = 'grid' is not known"),
        ({"scenario": "forced", "eps": 20.0}, r"^eps = 20.0 is out of range.*p_ref"),
        ({"method": "rk4"}, r"^method = 'rk4' is not known"),
        ({"method": "trapezoid", "rtol": 1e-8},
         r"^rtol = 1e-08 is an option of method 'ida', which method 'trapezoid' does not use"),
        ({"method": "ida", "dt": 0.01}, r"^dt = 0.01 is an option of method 'trapezoid'"),
        ({"method": "trapezoid", "max_order": 2}, r"^max_order = 2 is an option of method"),
        ({"method": "trapezoid", "rtol": float("nan")}, r"^rtol = nan is not finite"),
        ({"method": "trapezoid", "dt": 1e-6, "max_steps": 10}, r"^dt = 1e-06 needs"),
        ({"dt_out": 0.0}, r"^dt_out = 0.0 is out of range"),
        ({"t_end": -1.0}, r"^t_end = -1.0 is out of range"),
        ({"n": 1_000_000, "dt_out": 1e-5}, r"^outputs = .* is too large"),
    ],
)
def test_build_refuses_each_bad_field_or_combination(changes, match):
    spec = RunSpec(**{"n": 8, "t_end": 0.1, **changes})  # plain data: nothing is checked yet
    with pytest.raises(ValueError, match=match):
        build_run(spec)


def test_round_trip_through_a_dict_and_json():
    spec = RunSpec(c=np.float64(20.0), n=np.int64(16), St=1.5)
    assert type(spec.c) is float and type(spec.n) is int
    again = RunSpec(**json.loads(json.dumps(spec.to_dict())))
    assert again == spec and again.label() == "c=20,gamma=2,n=16,relaxation,St=1.5"
    assert RunSpec.from_mapping({"st": 2.0, "n": 8}) == RunSpec(St=2.0, n=8)
    with pytest.raises(ValueError, match=r"^Reynolds = 3 is not a run field"):
        RunSpec.from_mapping({"Reynolds": 3})
    assert spec.replace(n=18).n == 18 and spec.n == 16


def test_a_subclass_keeps_its_fields_through_replace():
    @dataclasses.dataclass(frozen=True)
    class Named(RunSpec):
        name: str = ""

    assert Named(name="a", n=8).replace(n=10) == Named(name="a", n=10)


def test_run_refuses_what_simulate_refused():
    with pytest.raises(ValueError, match="^options = TrapezoidOptions"):
        Run(method="ida", options=TrapezoidOptions())
    with pytest.raises(ValueError, match="^dt_out = 0.1 and t_eval are both given"):
        Run(t_end=1.0, t_eval=[0.5, 1.0], dt_out=0.1)
    with pytest.raises(ValueError, match="^physics = 3 is not a PhysicalParameters"):
        Run(physics=3)
    assert Run(t_end=1.0, t_eval=[0.5, 1.0]).output_times.tolist() == [0.5, 1.0]


def test_spec_and_simulate_give_the_same_solution():
    from artery_dae import simulate

    spec = RunSpec(c=20.0, n=8, t_end=0.1, dt_out=0.01)
    a = build_run(spec).solve()
    b = simulate(PhysicalParameters(c=20.0), GridParameters(n=8), t_end=0.1, dt_out=0.01)
    np.testing.assert_array_equal(a.R, b.R)
    assert a.stats["steps"] == b.stats["steps"]
    np.testing.assert_array_equal(solve_spec(spec).R, a.R)


def test_build_run_refuses_what_is_not_a_run_specification():
    with pytest.raises(ValueError, match=r"^spec = dict\(...\) is not a run specification"):
        build_run({"n": 8})


@pytest.mark.parametrize(("changes", "words"), [
    ({"eps": 0.5}, "eps = 0.5 is an option of scenario 'forced', which scenario 'relaxation' "
     "does not use"),
    ({"St": 2.0}, "St = 2.0 is an option of scenario 'forced'"),
    ({"method": "trapezoid", "rtol": 1e-3}, "rtol = 0.001 is an option of method 'ida'"),
])
def test_a_field_the_case_leaves_unread_is_refused(changes, words):
    with pytest.raises(ValueError, match=re.escape(words)):
        build_run(RunSpec(**changes))


def test_unused_fields_follow_the_choices():
    ends = set(end_parameters())
    # beta: the tube law's constant, unread with a membrane.
    assert set(RunSpec().unused_fields()) == {"dt", "eps", "St", "end", "beta"} | ends
    forced = RunSpec(scenario="forced", outflow="resistance", r_out=1.0, end="left")
    assert set(forced.unused_fields()) == {"dt", "beta"} | ends - {"r_out", "p_out"}
    tube = RunSpec(wall="tube", beta=20.0)
    assert {"c", "c1", "c3"} <= set(tube.unused_fields()) and "gamma" not in \
        tube.unused_fields() and "beta" not in tube.unused_fields()
    build_run(forced)  # reads every field it sets
    # p_out is read by two outflows: used by either.
    windkessel = RunSpec(outflow="windkessel", r1=0.5, r2=4.0, compliance=0.2, p_out=9.0)
    assert "p_out" not in windkessel.unused_fields()
    assert windkessel.unused_fields()["r_out"] == ("outflow", "resistance")


def test_the_spec_takes_its_defaults_from_the_components():
    """Each default is written once: RunSpec's equal those its components declare."""
    from dataclasses import fields as dc_fields

    from artery_dae import GridParameters, IDAOptions, PhysicalParameters, Scenario
    from artery_dae.solvers import TrapezoidOptions

    spec = RunSpec()
    for component, renamed in ((PhysicalParameters, {}), (GridParameters, {}),
                               (Scenario, {"kind": "scenario"}), (IDAOptions, {}),
                               (TrapezoidOptions, {"rtol": None, "atol": None})):
        for f in dc_fields(component):
            name = renamed.get(f.name, f.name)
            if name is None or not hasattr(spec, name) or f.name in ("max_steps",):
                continue
            assert getattr(spec, name) == f.default, (component.__name__, f.name)


def test_describe_values_in_flag_and_toml_words():
    from artery_dae.spec import describe_values

    assert describe_values(tuple, None, 2) == "2 numbers"
    assert describe_values(tuple, None, 2, toml=True) == "an array of 2 numbers"
    assert describe_values(tuple, ("c",), toml=True) == "an array of strings from 'c'"
    assert describe_values(tuple, ("c",)) == "a list of names from 'c'"
    assert describe_values(str, ("a", "b")) == "one of 'a', 'b'"
    assert describe_values(float, None) == "a finite number (or integer)"
