"""Run configuration files (TOML) and the provenance written next to every run.

``artery-dae run --config case.toml`` reads the options of ``artery-dae run``
from a flat TOML file, one ``key = value`` per option, named as the flag
without its dashes, with underscores (``t_end = 5.0``, ``max_steps = 100000``;
``t-end`` is accepted too). Options given on the command line override the
file. Example::

    # case.toml
    c = 20.0
    gamma = 8.0
    n = 100
    t_end = 5.0
    method = "trapezoid"
    dt = 1e-3
    no_plots = true
    sensitivities = ["c", "gamma"]

The accepted keys, their types and their choices are the fields of the run
specification (:class:`artery_dae.spec.RunSpec`) and the options of the run
folder (:data:`FOLDER_OPTIONS`): a new field is a new key and a new flag.
Every run folder gets ``config.toml`` (the resolved options, :func:`dump_toml`,
which reruns the case) and ``run.json`` (with :func:`versions` and the timings).
"""

from __future__ import annotations

import argparse
import datetime
import math
import os
import re
import tomllib
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from .provenance import versions as provenance_versions
from .spec import describe_values, field_info

#: Parser destinations that are not run options (never read from a file).
NOT_OPTIONS = ("help", "config", "command")


@dataclass(frozen=True)
class Option:
    """One option a configuration file may set.

    Attributes
    ----------
    name : str
        The key (the flag's destination: ``t_end`` for ``--t-end``).
    kind : {bool, int, float, str, tuple}
        Its type; an integer is accepted for a float, a bool for nothing else. tuple: a
        list of names (a TOML array of strings, a flag taking one or more values).
    choices : tuple or None
        The admissible values (of each name, for a tuple), if the flag has choices.
    """

    name: str
    kind: type
    choices: tuple | None = None
    #: For a tuple of numbers (``taper``): how many; 0 for a tuple of names.
    count: int = 0

    def describe(self) -> str:
        """The admissible values in words (a tuple is a TOML array)."""
        return describe_values(self.kind, self.choices, self.count, toml=True)


#: Options of ``artery-dae run`` that are not part of the run itself but of its folder:
#: name -> (kind, default, help).
FOLDER_OPTIONS = {
    "out": (str, "artery-dae-out", "output folder"),
    "json": (bool, False, "print one JSON summary on stdout instead of the text summary"),
    "no_plots": (bool, False, "skip the PNG figures"),
}
#: The admissible values of the folder options that have choices (none has).
FOLDER_CHOICES: dict[str, tuple] = {}


def run_options() -> dict[str, Option]:
    """What a config file may set: the fields of the run specification, then the folder's
    options (:data:`FOLDER_OPTIONS`)."""
    options = {name: Option(name, f.kind, f.choices, f.count)
               for name, f in field_info().items()}
    options.update({name: Option(name, kind, FOLDER_CHOICES.get(name))
                    for name, (kind, _, _) in FOLDER_OPTIONS.items()})
    return options


def aliases() -> dict[str, str]:
    """Other accepted names of the keys: ``st`` for ``St``, and every key with dashes."""
    out = {a: f.name for f in field_info().values() for a in f.aliases}
    return out


def options_from_parser(parser: argparse.ArgumentParser) -> dict[str, Option]:
    """The options of an argparse parser, by destination.

    ``store_true``/``store_false`` flags are bool; a flag of one or more strings
    (``nargs="+"``) is tuple; other flags take their ``type`` (int, float, or str when
    none is given) and ``choices``.

    Raises
    ------
    TypeError
        A flag whose type is not one of bool, int, float, str (a programming
        error: such a flag cannot be written in a config file).
    """
    options = {}
    for action in parser._actions:  # argparse has no public list of its actions
        if action.dest in NOT_OPTIONS or not action.option_strings:
            continue
        if isinstance(action, (argparse._StoreTrueAction, argparse._StoreFalseAction)):
            kind = bool
        else:
            kind = action.type or str
        if action.nargs in ("+", "*") and kind is str:
            kind = tuple
        if kind not in (bool, int, float, str, tuple):
            raise TypeError(f"option --{action.dest} has type {kind!r}, not bool/int/float/str "
                            "(or strings, nargs=\"+\")")
        choices = tuple(action.choices) if action.choices is not None else None
        options[action.dest] = Option(action.dest, kind, choices)
    return options


def load_config(
    path: str | os.PathLike, options: Mapping[str, Option] | None = None
) -> dict[str, Any]:
    """Read a run configuration file.

    Parameters
    ----------
    path : path
        A TOML file of flat ``key = value`` lines.
    options : mapping of str to Option, optional
        The admissible keys; default: :func:`run_options`.

    Returns
    -------
    dict
        Option destinations (``t_end``, ``max_steps``, ...) to values of the
        option's type (integers given for floats become floats).

    Raises
    ------
    ValueError
        ``"config file X: ...; admissible: ..."``: a file that cannot be read,
        is not UTF-8 or not TOML (with TOML's line and column), an unknown
        key, a key given twice (``t-end`` and ``t_end``), a table or array, a
        value of the wrong type, a non-finite number, a value not among the
        option's choices.
    """
    if options is None:
        options = run_options()
    other_names = aliases()
    where = f"config file {os.fspath(path)}"
    try:
        raw = Path(path).read_bytes()
    except OSError as exc:
        raise ValueError(
            f"{where}: cannot be read ({exc.strerror or exc}); admissible: a readable TOML file"
        ) from None
    try:
        doc = tomllib.loads(raw.decode("utf-8"))
    except UnicodeDecodeError as exc:
        raise ValueError(
            f"{where}: byte {exc.start} is not UTF-8 text; admissible: a UTF-8 TOML file"
        ) from None
    except tomllib.TOMLDecodeError as exc:
        raise ValueError(
            f"{where}: not valid TOML: {exc}; admissible: TOML lines key = value"
        ) from None
    result: dict[str, Any] = {}
    for key, value in doc.items():
        name = key.replace("-", "_")
        name = other_names.get(name, name)
        if name not in options:
            raise ValueError(
                f"{where}: {key} = {_show(value)} is not a run option; admissible: "
                f"{', '.join(sorted(options))}"
            )
        if name in result:
            raise ValueError(
                f"{where}: {key} = {_show(value)} sets {name} a second time; admissible: "
                "each option once"
            )
        result[name] = _value(where, key, value, options[name])
    return result


def _show(value: Any) -> str:
    """A value as in the file: dates and times as TOML writes them, the rest by repr."""
    if isinstance(value, (datetime.date, datetime.time)):
        return value.isoformat()
    return f"{value!r:.80}"


def _value(where: str, key: str, value: Any, option: Option) -> Any:
    """``value`` as the option's type, or a ValueError naming key, value and admissible."""
    kind = option.kind
    if kind is tuple and option.count:
        if not isinstance(value, list) or len(value) != option.count or not all(
                isinstance(v, int | float) and not isinstance(v, bool) for v in value):
            raise ValueError(f"{where}: {key} = {_show(value)} is not an array of "
                             f"{option.count} numbers; admissible: {option.describe()}")
        return tuple(float(v) for v in value)
    if kind is tuple:
        return _names(where, key, value, option)
    if isinstance(value, bool):
        ok = kind is bool
    elif kind is float:
        ok = isinstance(value, (int, float))
    else:
        ok = isinstance(value, kind)
    if not ok:
        raise ValueError(
            f"{where}: {key} = {_show(value)} is {_toml_type(value)}; admissible: "
            f"{option.describe()}"
        )
    if kind is float:
        value = float(value)
        if not math.isfinite(value):
            raise ValueError(f"{where}: {key} = {value!r} is not finite; admissible: "
                             f"{option.describe()}")
    if option.choices is not None and value not in option.choices:
        raise ValueError(
            f"{where}: {key} = {_show(value)} is not known; admissible: {option.describe()}"
        )
    return value


def _names(where: str, key: str, value: Any, option: Option) -> tuple[str, ...]:
    """An array of strings among the option's choices, as a tuple (the option's kind), or
    a ValueError."""
    if not isinstance(value, list) or not all(isinstance(v, str) for v in value):
        raise ValueError(f"{where}: {key} = {_show(value)} is not an array of strings; "
                         f"admissible: {option.describe()}")
    for v in value:
        if option.choices is not None and v not in option.choices:
            raise ValueError(f"{where}: {key} = {_show(value)} has {v!r}, which is not "
                             f"known; admissible: {option.describe()}")
    return tuple(value)


def _toml_type(value: Any) -> str:
    """The TOML type of a value, with its article ("an integer")."""
    if isinstance(value, bool):
        return "a bool"
    for kind, name in ((int, "an integer"), (float, "a float"), (str, "a string"),
                       (dict, "a table"), (list, "an array")):
        if isinstance(value, kind):
            return name
    return "a date or time"


_BARE_KEY = re.compile(r"[A-Za-z0-9_-]+")


def dump_toml(config: Mapping[str, Any], header: str = "") -> str:
    """Flat scalars (and lists of strings) as TOML text that :mod:`tomllib` reads back to
    the same values (a tuple of strings as a list).

    ``None`` values are left out (TOML has no null: the option keeps its
    default). ``header`` becomes comment lines at the top.

    Raises
    ------
    ValueError
        A value that is not a bool, int, float, str, None, or a list or tuple of strings.
    """
    lines = [f"# {line}".rstrip() for line in header.splitlines()]
    for key, value in config.items():
        if value is None:
            continue
        lines.append(f"{_toml_key(str(key))} = {_toml_value(key, value)}")
    return "\n".join(lines) + "\n"


def _toml_key(key: str) -> str:
    return key if _BARE_KEY.fullmatch(key) else _toml_string(key)


def _toml_value(key: str, value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        if math.isnan(value):
            return "nan"
        if math.isinf(value):
            return "inf" if value > 0 else "-inf"
        return repr(value)
    if isinstance(value, str):
        return _toml_string(value)
    if isinstance(value, list | tuple) and all(isinstance(v, str) for v in value):
        return "[" + ", ".join(_toml_string(v) for v in value) + "]"
    if isinstance(value, list | tuple) and all(isinstance(v, float) for v in value):
        return "[" + ", ".join(_toml_value(key, v) for v in value) + "]"
    raise ValueError(
        f"{key} = {value!r:.80} cannot be written to TOML; admissible: bool, int, float, str, "
        "None, or a list of strings"
    )


def _toml_string(text: str) -> str:
    """A TOML basic string: quote, backslash and control characters escaped."""
    out = []
    for ch in text:
        if ch in '"\\':
            out.append("\\" + ch)
        elif ord(ch) < 0x20 or ord(ch) == 0x7F:
            out.append(f"\\u{ord(ch):04x}")
        else:
            out.append(ch)
    return '"' + "".join(out) + '"'


def versions() -> dict[str, str]:
    """Python, the package and its dependencies, and the platform, for run.json."""
    return provenance_versions()
