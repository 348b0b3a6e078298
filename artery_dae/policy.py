"""The policy of a case's options: which combinations are refused and which only warned.

The command line, the config files and the library share one rule: an option the user
set explicitly (a flag, a keyword) that the case would ignore is refused (ValueError);
the same option read from a configuration file (a run's config.toml, perhaps written
by an earlier release) is only a warning, and is put back to its default. Each check
takes the :class:`~artery_dae.spec.RunSpec`, the names of the fields set explicitly
(``given``) and of those read from a file (``from_file``, named by ``config``), and
returns the checked value with the warnings as strings (one line each); nothing is
printed here. :func:`check_run` applies them in order for ``artery-dae run``.
"""

from __future__ import annotations

from collections.abc import Callable, Collection
from dataclasses import dataclass, field
from typing import Any

from .params import shown
from .run import Run, build_run
from .solvers.sensitivity import check_sensitivities
from .spec import RunSpec, field_info
from .targeted import check_layouts, check_target_error

#: The fields that ``target_error`` chooses (a flag for them would be ignored).
TARGET_CHOOSES = ("n", "rtol", "atol")

#: The options of ``run`` only, refused by ``converge``, ``compare`` and ``fit``: why, and
#: how the warning from a config file names what is ignored.
RUN_ONLY = {"target_error": ("sets its own grids and tolerances", "it is"),
            "target_layouts": ("sets its own grids and tolerances", "they are"),
            "sensitivities": ("saves no solution to carry them", "they are")}


def _flag(name: str) -> str:
    return "--" + name.replace("_", "-")


def _listed(value: Any) -> Any:
    """A tuple of names shown as the command line and the config file give it (a list)."""
    return list(value) if isinstance(value, tuple) else value


def unused_options(spec: RunSpec, given: Collection[str] = (),
                   from_file: Collection[str] = (), config: str | None = None,
                   ) -> tuple[RunSpec, list[str]]:
    """Refuse an option that the case's choices leave unread (``eps`` without a forced
    scenario, ``dt`` with IDA, ``r_out`` without a resistance outflow): it would be ignored.
    From a config file it is only a warning, and the default is put back.

    Returns
    -------
    (RunSpec, list of str)
        The spec (with such options from the file at their defaults) and the warnings.

    Raises
    ------
    ValueError
        An option in ``given``: one line naming the flag, the choice that would read it
        and the one made.
    """
    defaults = {name: info.default for name, info in field_info().items()}
    lines, reset = [], {}
    for name, (chooser, choice) in spec.unused_fields().items():
        value = getattr(spec, name)
        text = (f"{name} = {shown(value)} is an option of --{chooser} {choice}, "
                f"which --{chooser} {getattr(spec, chooser)} does not use")
        if name in given:
            raise ValueError(f"{text}; admissible: leave out {_flag(name)}, or --{chooser} "
                             f"{choice}")
        if name in from_file and value != defaults[name]:
            lines.append(f"config file {config}: {text}; it is ignored")
            reset[name] = defaults[name]
    return (spec.replace(**reset) if reset else spec), lines


def target_error(spec: RunSpec, given: Collection[str] = ()) -> float | None:
    """The spec's ``target_error``, checked against the options it would override.

    Raises ValueError for the trapezoid (its dt is not chosen), for a target that is not a
    positive finite number, and for n, rtol or atol in ``given``; from a config file they
    are replaced silently, since a rerun of a targeted run's config.toml holds them.
    """
    target = spec.target_error
    if target is None:
        return None
    if spec.method != "ida":
        raise ValueError(
            f"target_error = {shown(target)} with --method {spec.method}: the trapezoid's dt "
            "is not chosen for a target error; admissible: --method ida, or leave out "
            "--target-error")
    check_target_error(target)
    chosen = [name for name in TARGET_CHOOSES if name in given]
    if chosen:
        raise ValueError(
            f"--{chosen[0]} with --target-error, which chooses n, rtol and atol itself; "
            f"admissible: leave out --{chosen[0]}, or --target-error")
    return target


def target_layouts(spec: RunSpec, given: Collection[str] = ()) -> tuple[str, ...] | None:
    """The spec's ``target_layouts`` (the layout competition of the targeted run), checked:
    ValueError without ``target_error``, with ``layout`` in ``given`` (the run would not
    keep it), or for names :func:`artery_dae.targeted.check_layouts` refuses."""
    names = spec.target_layouts
    if names is None:
        return None
    if spec.target_error is None:
        raise ValueError(
            f"--target-layouts {' '.join(names)} without --target-error: the layouts are "
            "chosen for a target error; admissible: --target-error, or leave out "
            "--target-layouts")
    if "layout" in given:
        raise ValueError(
            f"--layout {spec.layout} with --target-layouts {' '.join(names)}, which chooses "
            "the layout; admissible: leave out --layout, or --target-layouts")
    return check_layouts(names)


def sensitivities(spec: RunSpec, run: Run) -> tuple[str, ...]:
    """The spec's ``sensitivities``, checked for the built ``run`` (ValueError: with
    ``target_error``, an unknown or repeated name, eps or St in a relaxation run, gamma at
    gamma = 0)."""
    names = tuple(spec.sensitivities or ())
    if names and spec.target_error is not None:
        raise ValueError(
            f"--sensitivities {' '.join(names)} with --target-error, which chooses n and "
            "rtol for R, not for its sensitivities; admissible: leave out --sensitivities, "
            "or --target-error")
    return check_sensitivities(names, run.physics, run.scenario)


def refuse_run_only(spec: RunSpec, command: str, given: Collection[str] = (),
                    config: str | None = None) -> tuple[RunSpec, list[str]]:
    """``converge``, ``compare`` and ``fit`` choose their own grids and tolerances and save
    no solution: ``target_error`` and ``sensitivities`` in ``given`` are refused
    (ValueError); otherwise (from a config file, a run's config.toml) they are a warning
    and are put back to None in the spec returned."""
    lines, reset = [], {}
    for name, (why, ignored) in RUN_ONLY.items():
        value = getattr(spec, name)
        if value is None:
            continue
        text = (f"{name} = {shown(_listed(value))} is an option of artery-dae run only; "
                f"{command} {why}")
        if name in given:
            raise ValueError(f"{text}; admissible: leave out {_flag(name)}, or artery-dae run "
                             f"{_flag(name)}")
        lines.append(f"config file {config}: {text}; {ignored} ignored")
        reset[name] = None
    return (spec.replace(**reset) if reset else spec), lines


@dataclass(frozen=True)
class CheckedRun:
    """A run specification that passed :func:`check_run`, and what it resolved to.

    Attributes
    ----------
    spec : RunSpec
        The spec, with the options a config file set but the case ignores at their defaults.
    run : Run
        ``build_run(spec)``.
    target_error : float or None
    sensitivities : tuple of str
    warnings : list of str
        One line each (a config file's options that are ignored).
    target_layouts : tuple of str or None
        The layouts a targeted run chooses between (``--target-layouts``); None: the
        spec's own alone (:func:`artery_dae.targeted.candidate_layouts`).
    """

    spec: RunSpec
    run: Run
    target_error: float | None
    sensitivities: tuple[str, ...]
    warnings: list[str] = field(default_factory=list)
    target_layouts: tuple[str, ...] | None = None


def check_run(spec: RunSpec, given: Collection[str] = (), from_file: Collection[str] = (),
              config: str | None = None, warn: Callable[[str], None] | None = None
              ) -> CheckedRun:
    """Every check of ``artery-dae run``, in its order: the unused options, the build of
    the run (every field and combination), the target error, the sensitivities.

    Parameters
    ----------
    spec : RunSpec
    given, from_file : collections of str
        The fields set explicitly (refused if the case would ignore them) and those read
        from the config file ``config`` (a warning).
    warn : callable(str), optional
        Called with each warning as it arises (before a later check may raise).

    Raises
    ------
    ValueError
        The first refused option or bad value, in one line.
    """
    spec, lines = unused_options(spec, given, from_file, config)
    for line in lines:
        if warn is not None:
            warn(line)
    run = build_run(spec)
    target = target_error(spec, given)
    names = sensitivities(spec, run)
    layouts = target_layouts(spec, given)
    return CheckedRun(spec, run, target, names, lines, layouts)
