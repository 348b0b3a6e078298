"""Run configuration files: loading, type checks, fuzzing, TOML writing, provenance."""

from __future__ import annotations

import argparse
import datetime as dt
import json
import math
import tomllib

import pytest
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st

from artery_dae.cli import main
from artery_dae.cli.parse import parsers
from artery_dae.config import (
    Option,
    dump_toml,
    load_config,
    options_from_parser,
    run_options,
    versions,
)
from artery_dae.scenarios import end_parameters

OPTIONS = run_options()
#: Bad configuration files: (TOML text, words the message must contain).
BAD_FILES = [
    ('c = "fifty"', 'c = \'fifty\' is a string; admissible: a finite number'),
    ("n = 200.0", "n = 200.0 is a float; admissible: an integer"),
    ("gamma = true", "gamma = True is a bool; admissible: a finite number"),
    ("no_plots = 1", "no_plots = 1 is an integer; admissible: true or false"),
    ('json = "yes"', "json = 'yes' is a string; admissible: true or false"),
    ("c = [50, 100]", "c = [50, 100] is an array"),
    ("c = {value = 50}", "is a table"),
    ("t_end = 1979-05-27", "t_end = 1979-05-27 is a date or time"),
    ('method = "rk4"', "method = 'rk4' is not known; admissible: one of 'ida', 'trapezoid'"),
    ('scenario = "pulse"', "admissible: one of 'relaxation', 'forced'"),
    ('end = "middle"', "end = 'middle' is not known"),
    ("c = nan", "c = nan is not finite"),
    ("t_end = inf", "t_end = inf is not finite"),
    ("t_end = 1.0\nt-end = 2.0", "t-end = 2.0 sets t_end a second time"),
    ("layer = 3", "layer = 3 is not a run option; admissible: L, L_u, R_u, Re, Re_initial, St, "
     "allow_inadmissible_c, atol, beta, c"),
    ('config = "other.toml"', "config = 'other.toml' is not a run option"),
    ("out = 3", "out = 3 is an integer; admissible: a string"),
    ("[run]\nc = 50", "run = {'c': 50} is not a run option"),
    ('c = "50', "not valid TOML: "),
    ("c = \nn = 8\n", "not valid TOML: Invalid value (at line 1, column 5)"),
    ("c = 50\nc = 60\n", "not valid TOML: Cannot overwrite a value (at line 2, column 7)"),
    ("= 50", "not valid TOML"),
]


def write(tmp_path, text: str | bytes, name: str = "case.toml"):
    path = tmp_path / name
    path.write_bytes(text if isinstance(text, bytes) else text.encode())
    return path


def test_the_keys_are_the_run_flags():
    # --config and --scene name the case's file: no key of a config file.
    flags = {a.dest for a in parsers()[1]._actions if a.option_strings} - {
        "help", "config", "scene"}
    assert set(OPTIONS) == flags
    assert OPTIONS["n"] == Option("n", int) and OPTIONS["c"].kind is float
    assert OPTIONS["method"].choices == ("ida", "trapezoid") and OPTIONS["json"].kind is bool
    assert OPTIONS["out"].kind is str and OPTIONS["max_wall_s"].kind is float


def test_a_new_flag_becomes_a_config_key(tmp_path):
    parser = argparse.ArgumentParser()
    parser.add_argument("--layout", choices=("staggered", "paper"), default="staggered")
    parser.add_argument("--n", type=int)
    options = options_from_parser(parser)
    assert load_config(write(tmp_path, 'layout = "paper"\nn = 8'), options) == {
        "layout": "paper", "n": 8}
    with pytest.raises(ValueError, match="layout = 'grid' is not known"):
        load_config(write(tmp_path, 'layout = "grid"'), options)
    parser.add_argument("--f", type=complex)
    with pytest.raises(TypeError, match="--f"):
        options_from_parser(parser)


def test_load_a_good_file(tmp_path):
    text = ('c = 20\ngamma = 8.5\nn = 16\nt-end = 0.5\nmethod = "trapezoid"\nno_plots = true\n'
            'max_wall_s = 30\nout = "runs/a"\n')
    config = load_config(write(tmp_path, text))
    assert config == {"c": 20.0, "gamma": 8.5, "n": 16, "t_end": 0.5, "method": "trapezoid",
                      "no_plots": True, "max_wall_s": 30.0, "out": "runs/a"}
    assert type(config["c"]) is float and type(config["n"]) is int
    assert load_config(write(tmp_path, "# nothing\n")) == {}


@pytest.mark.parametrize(("text", "words"), BAD_FILES)
def test_bad_files_are_value_errors_naming_the_file(tmp_path, text, words):
    path = write(tmp_path, text)
    with pytest.raises(ValueError) as info:
        load_config(path)
    message = str(info.value)
    assert message.startswith(f"config file {path}: ") and "admissible" in message, message
    assert words in message, message
    assert "\n" not in message


def test_unreadable_files(tmp_path):
    with pytest.raises(ValueError, match="cannot be read .No such file"):
        load_config(tmp_path / "missing.toml")
    with pytest.raises(ValueError, match="cannot be read .Is a directory"):
        load_config(tmp_path)
    with pytest.raises(ValueError, match="byte 4 is not UTF-8 text"):
        load_config(write(tmp_path, b"c = \xff\xfe"))


# --- fuzzing ---------------------------------------------------------------------------

#: Every example overwrites the same file in tmp_path: sharing the fixture is fine.
TMP_PATH_OK = HealthCheck.function_scoped_fixture
_KEYS = st.sampled_from([*OPTIONS, "t-end", "max-steps", "bogus", "C", "n n", ""])


def _toml_literal(value) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (int, float, dt.date, dt.time)):
        text = repr(value) if isinstance(value, float) else str(value)
        return {"nan": "nan", "inf": "inf", "-inf": "-inf"}.get(text, text).replace(" ", "T")
    if isinstance(value, str):
        return json.dumps(value)
    if isinstance(value, list):
        return "[" + ", ".join(_toml_literal(v) for v in value) + "]"
    return "{" + ", ".join(f"{json.dumps(k)} = {_toml_literal(v)}" for k, v in value.items()) + "}"


_SCALARS = (st.booleans() | st.integers(-2**63, 2**63 - 1) | st.floats() | st.text(max_size=8)
            | st.sampled_from(["ida", "trapezoid", "forced", "relaxation", "left", "right"])
            | st.dates() | st.times())
_VALUES = _SCALARS | st.lists(_SCALARS, max_size=3) | st.dictionaries(
    st.text(min_size=1, max_size=3), _SCALARS, max_size=2)


def _check_result(config: dict) -> None:
    for key, value in config.items():
        option = OPTIONS[key]
        assert type(value) is option.kind, (key, value)
        # An array's choices are those of each name.
        items = value if option.kind is tuple else (value,)
        assert option.choices is None or all(v in option.choices for v in items)
        if option.kind is float:
            assert math.isfinite(value)


@settings(max_examples=150, deadline=None, suppress_health_check=[TMP_PATH_OK])
@given(entries=st.lists(st.tuples(_KEYS, _VALUES), max_size=5))
def test_fuzz_typed_values(tmp_path, entries):
    text = "\n".join(f"{json.dumps(k)} = {_toml_literal(v)}" for k, v in entries)
    path = write(tmp_path, text, "fuzz.toml")
    try:
        config = load_config(path)
    except ValueError as exc:
        assert str(exc).startswith(f"config file {path}: ") and "admissible" in str(exc)
        return
    _check_result(config)
    assert len(config) == len({k.replace("-", "_") for k, _ in entries})


_FRAGMENTS = st.sampled_from(['c = ', '50', '"', "'", '[', ']', '{', '}', '=', '\n', '#', 'n',
                              ' ', '.', 'e', '-', '_', 'true', 'inf', 'nan', '1979-05-27',
                              '[run]', '\\', '"""', 'method', 'ida', ',', 'x'])


@settings(max_examples=300, deadline=None, suppress_health_check=[TMP_PATH_OK])
@given(text=st.lists(_FRAGMENTS, max_size=12).map("".join) | st.text(max_size=40)
       | st.binary(max_size=30))
def test_fuzz_malformed_text(tmp_path, text):
    path = write(tmp_path, text, "fuzz.toml")
    try:
        config = load_config(path)
    except ValueError as exc:
        assert str(exc).startswith(f"config file {path}: ") and "admissible" in str(exc)
        return
    _check_result(config)


_WRITABLE = st.dictionaries(
    st.text(min_size=1, max_size=6),
    st.none() | st.booleans() | st.integers(-2**63, 2**63 - 1) | st.floats() | st.text(),
    max_size=6,
)


@settings(max_examples=200, deadline=None)
@given(config=_WRITABLE)
# Found by this test: a key ending in a newline passed the bare-key check ($ matches
# before a final newline) and was written unquoted.
@example(config={"0\n": False})
def test_dump_toml_reads_back(config):
    back = tomllib.loads(dump_toml(config, header="a header\nsecond line"))
    expected = {k: v for k, v in config.items() if v is not None}
    assert back.keys() == expected.keys()
    for key, value in expected.items():
        if isinstance(value, float) and math.isnan(value):
            assert math.isnan(back[key])
        else:
            assert back[key] == value and type(back[key]) is type(value)


def test_dump_toml_refuses_what_toml_cannot_hold():
    with pytest.raises(ValueError, match=r"^x = \[1\] cannot be written to TOML"):
        dump_toml({"x": [1]})


def test_versions_name_the_dependencies():
    found = versions()
    for name in ("python", "artery_dae", "numpy", "scipy", "scikit-sundae", "matplotlib",
                 "threadpoolctl", "platform"):
        assert found[name] and found[name] != "not installed", name


# --- the CLI with a config file ---------------------------------------------------------

QUICK = ["--n", "8", "--t-end", "0.1", "--no-plots"]


def _run_json(out) -> dict:
    return json.loads((out / "run.json").read_text())


def test_flags_override_the_file_even_when_equal_to_the_default(tmp_path, capsys):
    path = write(tmp_path, 'gamma = 8.0\nc = 20\nmethod = "trapezoid"\ndt = 0.01\nn = 8\n'
                 "t_end = 0.1\nno_plots = true")
    out = tmp_path / "o"
    assert main(["run", "--config", str(path), "--gamma", "2", "--out", str(out)]) == 0
    config = _run_json(out)["config"]
    assert config["gamma"] == 2.0  # the flag, although 2 is also the built-in default
    assert config["c"] == 20.0 and config["method"] == "trapezoid" and config["dt"] == 0.01
    assert _run_json(out)["config_file"] == str(path)
    assert "The trapezoidal rule reached t = 0.1 in 10 steps" in capsys.readouterr().out


def test_run_folder_records_config_versions_and_timings(tmp_path, capsys):
    out = tmp_path / "o"
    assert main(["run", *QUICK, "--c", "30", "--out", str(out)]) == 0
    record = _run_json(out)
    assert record["status"] == "ok" and record["exit_code"] == 0
    assert record["command"] == ["artery-dae", "run", *QUICK, "--c", "30", "--out", str(out)]
    # Every option but those the case leaves unread: the trapezoid's dt, the forcing's
    # (a relaxation run), the resistance's (a prescribed outflow pressure), the tube law's
    # beta (a membrane).
    unread = {"dt", "eps", "St", "end", "beta", *end_parameters()}
    assert set(record["config"]) == set(OPTIONS) - unread and record["config"]["c"] == 30.0
    assert record["versions"]["scikit-sundae"] == versions()["scikit-sundae"]
    timings = record["timings"]
    assert set(timings) == {"build_s", "solve_s", "write_s", "total_s"}
    assert all(v >= 0 for v in timings.values())
    assert timings["total_s"] >= timings["build_s"] + timings["solve_s"] + timings["write_s"]
    assert tomllib.loads((out / "config.toml").read_text()) == {
        k: v for k, v in record["config"].items() if v is not None}
    assert set(json.loads((out / "summary.json").read_text())["files"]) == {
        "solution", "summary", "run", "config"}


def test_rerunning_from_the_written_config_gives_the_same_summary(tmp_path, capsys):
    first, second = tmp_path / "first", tmp_path / "second"
    argv = ["run", "--n", "12", "--t-end", "0.2", "--c", "75", "--gamma", "4",
            "--scenario", "forced", "--st", "2.5", "--eps", "0.5", "--rtol", "1e-7",
            "--no-plots", "--out", str(first)]
    assert main(argv) == 0
    assert main(["run", "--config", str(first / "config.toml"), "--out", str(second)]) == 0
    a, b = (json.loads((d / "summary.json").read_text()) for d in (first, second))
    volatile = ("cpu_s", "wall_s", "files")
    assert {k: v for k, v in a.items() if k not in volatile} == {
        k: v for k, v in b.items() if k not in volatile}
    assert a["steps"] > 0 and a["scenario"] == "forced"
    ca, cb = _run_json(first)["config"], _run_json(second)["config"]
    assert {**ca, "out": None} == {**cb, "out": None}


@pytest.mark.parametrize(
    "argv, words",
    [
        (["--method", "trapezoid", "--rtol", "1e-8"],
         "rtol = 1e-08 is an option of --method ida, which --method trapezoid does not use; "
         "admissible: leave out --rtol, or --method ida"),
        (["--method", "trapezoid", "--atol=1e-9"], "atol = 1e-09 is an option of --method ida"),
        (["--dt", "1e-3"], "dt = 0.001 is an option of --method trapezoid, which --method ida"),
    ],
)
def test_a_flag_of_the_other_method_is_refused(tmp_path, capsys, argv, words):
    """Even when equal to its default: it would be ignored without a word."""
    assert main(["run", *argv, "--out", str(tmp_path)]) == 2
    out, err = capsys.readouterr()
    assert out == "" and err.startswith(f"artery-dae: error: {words}") and err.count("\n") == 1
    assert not any(tmp_path.iterdir())


def test_an_option_of_the_other_method_in_a_file_is_a_warning(tmp_path, capsys):
    """Config files written before run.json left them out hold both methods' options."""
    path = tmp_path / "case.toml"
    path.write_text('method = "trapezoid"\ndt = 0.01\nrtol = 1e-8\n')
    out = tmp_path / "o"
    assert main(["run", "--config", str(path), *QUICK, "--out", str(out)]) == 0
    # Only the package's lines: a progress line joins them when the run lasts over 2 s.
    err = [line for line in capsys.readouterr().err.splitlines()
           if line.startswith("artery-dae: ")]
    assert err == [f"artery-dae: warning: config file {path}: rtol = 1e-08 is an option of "
                   "--method ida, which --method trapezoid does not use; it is ignored"]
    written = tomllib.loads((out / "config.toml").read_text())
    assert "rtol" not in written and "atol" not in written and written["dt"] == 0.01


def test_one_list_of_versions_for_run_json_and_exports():
    from artery_dae import provenance

    found = provenance.versions(("xarray",))
    assert set(provenance.DEPENDENCIES) <= set(found) and "xarray" in found
    assert {k: v for k, v in found.items() if k != "xarray"} == versions()
    assert provenance.versions(("no-such-distribution",))["no-such-distribution"] == \
        "not installed"


def test_a_list_of_names_is_a_toml_array_of_strings(tmp_path):
    parser = argparse.ArgumentParser()
    parser.add_argument("--names", nargs="+", choices=("a", "b"))
    options = options_from_parser(parser)
    assert options["names"] == Option("names", tuple, ("a", "b"))
    assert options["names"].describe() == "an array of strings from 'a', 'b'"
    text = dump_toml({"names": ("a", "b"), "other": ["x\"y"]})
    assert tomllib.loads(text) == {"names": ["a", "b"], "other": ["x\"y"]}
    assert load_config(write(tmp_path, 'names = ["b", "a"]'), options) == {"names": ("b", "a")}
    with pytest.raises(ValueError, match=r"names = \['a', 'c'\] has 'c', which is not known; "
                       "admissible: an array of strings from 'a', 'b'"):
        load_config(write(tmp_path, 'names = ["a", "c"]'), options)
    with pytest.raises(ValueError, match="names = 'a' is not an array of strings"):
        load_config(write(tmp_path, 'names = "a"'), options)
    with pytest.raises(ValueError, match=r"^x = \['a', 1\] cannot be written to TOML"):
        dump_toml({"x": ["a", 1]})
    assert OPTIONS["sensitivities"] == Option("sensitivities", tuple, (
        "c", "c1", "c3", "gamma", "beta", "dp", "eps", "St", "q_in", "r_out", "r1", "r2",
        "compliance"))


@pytest.mark.parametrize("text", ["sensitivities = []", 'sensitivities = ["c", "gamma"]'])
def test_an_array_option_is_read_as_its_kind_a_tuple(tmp_path, text):
    """Found by test_fuzz_typed_values (rarely drawn): the array came back as a list."""
    config = load_config(write(tmp_path, text))
    assert type(config["sensitivities"]) is tuple
