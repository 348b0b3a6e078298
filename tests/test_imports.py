"""The package's import graph: one way, no cycle, no import hidden inside a function.

Every ``import`` and ``from ... import`` of an artery_dae module in artery_dae/ is read
with ast: at the top of a module, inside functions (which would hide a cycle from
Python) and under ``if TYPE_CHECKING:`` (annotations only, which would hide one from
the reader). An import of a module inside a subpackage also runs that subpackage's
``__init__``, so it is an edge to the subpackage too. The graph must be acyclic;
``pytest -s`` prints its layers, bottom first (a module's layer is one more than the
highest of those it imports).
"""

from __future__ import annotations

import ast
import json
import subprocess
import sys
from pathlib import Path

import artery_dae

PACKAGE = Path(artery_dae.__file__).parent
TOP = "artery_dae"


def _module_name(path: Path) -> str:
    parts = path.relative_to(PACKAGE.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _is_module(dotted: str) -> bool:
    """Whether ``dotted`` names a module or package of the tree (not a name inside one)."""
    path = PACKAGE.parent / dotted.replace(".", "/")
    return path.with_suffix(".py").exists() or path.is_dir()


def _is_type_checking(node: ast.AST) -> bool:
    return isinstance(node, ast.If) and "TYPE_CHECKING" in ast.unparse(node.test)


def _imports(path: Path) -> list[tuple[str, bool, bool]]:
    """(imported artery_dae module, whether the import is inside a function, whether it is
    under ``if TYPE_CHECKING:``) of one file."""
    name = _module_name(path)
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    found = []

    def visit(node: ast.AST, in_function: bool, annotation: bool) -> None:
        for child in ast.iter_child_nodes(node):
            typing_only = annotation or _is_type_checking(child)
            nested = in_function or isinstance(child, (ast.FunctionDef, ast.AsyncFunctionDef))
            if isinstance(child, ast.ImportFrom):
                base = child.module or ""
                if child.level:
                    anchor = package.split(".")
                    anchor = anchor[: len(anchor) - child.level + 1]
                    base = ".".join([*anchor, base] if base else anchor)
                if base.split(".")[0] == TOP:
                    for alias in child.names:
                        sub = f"{base}.{alias.name}"
                        found.append((sub if _is_module(sub) else base, nested, typing_only))
            elif isinstance(child, ast.Import):
                found.extend((a.name, nested, typing_only) for a in child.names
                             if a.name.split(".")[0] == TOP)
            visit(child, nested, typing_only)

    visit(ast.parse(path.read_text()), False, False)
    return found


def _packages_run(importer: str, target: str) -> set[str]:
    """The subpackages whose ``__init__`` importing ``target`` runs (not the top package,
    nor those ``importer`` is inside: they are loading already)."""
    parts = target.split(".")
    outer = {".".join(parts[:k]) for k in range(2, len(parts))}
    return {p for p in outer if not (importer == p or importer.startswith(p + "."))}


def _graph() -> dict[str, set[str]]:
    """Module -> the modules it imports: at the top, in functions, under TYPE_CHECKING."""
    graph = {}
    for path in sorted(PACKAGE.rglob("*.py")):
        name = _module_name(path)
        targets = {t for t, _, _ in _imports(path) if t != name}
        graph[name] = targets | {p for t in targets for p in _packages_run(name, t)}
    return graph


def _cycle(graph: dict[str, set[str]]) -> list[str] | None:
    state: dict[str, int] = {}
    stack: list[str] = []

    def dfs(node: str) -> list[str] | None:
        state[node] = 1
        stack.append(node)
        for nxt in sorted(graph.get(node, ())):
            if state.get(nxt) == 1:
                return stack[stack.index(nxt):] + [nxt]
            if nxt not in state:
                found = dfs(nxt)
                if found:
                    return found
        stack.pop()
        state[node] = 2
        return None

    for node in sorted(graph):
        if node not in state:
            found = dfs(node)
            if found:
                return found
    return None


def _layers(graph: dict[str, set[str]]) -> tuple[list[list[str]], set[str]]:
    """The modules by layer, bottom first: layer 0 imports none of the package, layer k
    imports some module of layer k - 1 and none above; and the modules left over, those
    in a cycle or above one (none when the graph is acyclic)."""
    placed: set[str] = set()
    layers: list[list[str]] = []
    while True:
        layer = sorted(m for m in graph if m not in placed and graph[m] <= placed)
        if not layer:
            return layers, set(graph) - placed
        layers.append(layer)
        placed.update(layer)


def _shown(graph: dict[str, set[str]]) -> str:
    """The layers of ``graph``, a line each, and the modules that no layer holds."""
    layers, rest = _layers(graph)
    lines = [f"{k:2d}: " + ", ".join(m.removeprefix(TOP + ".") for m in mods)
             for k, mods in enumerate(layers)]
    if rest:
        lines.append("in or above a cycle: " + ", ".join(sorted(rest)))
    return "\n".join(lines)


def _closure(graph: dict[str, set[str]], start: str) -> set[str]:
    seen, todo = set(), [start]
    while todo:
        for nxt in graph.get(todo.pop(), ()):
            if nxt not in seen:
                seen.add(nxt)
                todo.append(nxt)
    return seen


def test_the_import_graph_has_no_cycle():
    """No cycle through any import, annotation-only and late ones included; prints the
    layers (``pytest -s``)."""
    graph = _graph()
    assert len(graph) > 25 and "artery_dae.outputs" in graph["artery_dae.interpolation"]
    # The top package imports the public API; no module below it imports it back.
    assert not [m for m, targets in graph.items() if TOP in targets]
    below = {k: v for k, v in graph.items() if k != TOP}
    layers = _shown(below)
    print(f"\nartery_dae's import layers, bottom first ({len(below)} modules):\n{layers}")
    cycle = _cycle(below)
    assert cycle is None, f"import cycle: {' -> '.join(cycle)}; the layers:\n{layers}"


def test_the_bottom_modules_import_nothing_above_them():
    """The parameters know nothing of the layouts (nor of the model); a Solution nothing of
    the problem, its Newton solver or the solvers; a run specification knows nothing of the
    run it becomes (run.py builds it: specification -> run -> driver), and the targeted run
    reads a run through its protocol, not an import."""
    graph = _graph()
    layers = _shown({k: v for k, v in graph.items() if k != TOP})
    params = _closure(graph, "artery_dae.params")
    # The checks, the declarations, the wall laws and the geometries (each registered
    # law or geometry a module of its own).
    assert all(m in ("artery_dae.checks", "artery_dae.declare", "artery_dae.walls")
               or m.startswith(("artery_dae.walls.", "artery_dae.geometry"))
               for m in params), layers
    solution = _closure(graph, "artery_dae.solution")
    assert not {"artery_dae.problem", "artery_dae.newton", "artery_dae.model",
                "artery_dae.layouts", "artery_dae.solvers"} & solution, layers
    assert "artery_dae.run" not in _closure(graph, "artery_dae.targeted"), layers
    spec = _closure(graph, "artery_dae.spec")
    assert not {"artery_dae.run", "artery_dae.runner", "artery_dae.targeted"} & spec, layers
    assert "artery_dae.spec" in graph["artery_dae.run"], layers
    # The command line's run is a library call: the run record and the policy are below
    # the runner, and none of them knows the command line.
    for module in ("runner", "record", "policy"):
        assert not [m for m in _closure(graph, f"artery_dae.{module}")
                    if m == "artery_dae.cli" or m.startswith("artery_dae.cli.")], layers
    assert {"artery_dae.record", "artery_dae.policy"} <= _closure(graph, "artery_dae.runner")


FRESH_IMPORTS = """
import importlib, json, sys
failed = {}
for name in sys.argv[1:]:
    for loaded in [m for m in sys.modules if m == "artery_dae" or m.startswith("artery_dae.")]:
        del sys.modules[loaded]
    try:
        importlib.import_module(name)
    except Exception as exc:
        failed[name] = f"{type(exc).__name__}: {exc}"
print(json.dumps(failed))
"""


def test_each_module_imports_first_in_a_fresh_package():
    """Each module of the package imports on its own, first, with none of the package
    loaded before it (a cycle that the graph misses would fail here, in some order: the
    partly initialised module's names are missing). One interpreter for all of them, the
    package's modules dropped before each (third-party modules stay loaded: quicker);
    the ``__main__`` modules left out (importing one runs the command line)."""
    names = sorted(m for m in _graph() if not m.endswith(".__main__"))
    assert len(names) > 25
    proc = subprocess.run([sys.executable, "-c", FRESH_IMPORTS, *names], capture_output=True,
                          text=True, check=True)
    assert json.loads(proc.stdout.strip().splitlines()[-1]) == {}


def test_the_layers_and_cycle_finder_work_on_small_graphs():
    assert _layers({"a": {"b", "c"}, "b": {"c"}, "c": set()}) == ([["c"], ["b"], ["a"]], set())
    assert _layers({"a": {"b"}, "b": {"a"}, "c": set(), "d": {"a"}}) == ([["c"]], {"a", "b", "d"})
    assert _closure({"a": {"b"}, "b": {"c"}, "c": set()}, "a") == {"b", "c"}
    assert _packages_run("artery_dae.run", "artery_dae.solvers.base") == {"artery_dae.solvers"}
    assert _packages_run("artery_dae.solvers.ida", "artery_dae.solvers.base") == set()


def test_the_cycle_finder_finds_a_cycle():
    assert _cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}}) == ["a", "b", "c", "a"]
    assert _cycle({"a": {"b"}, "b": set()}) is None


#: The only package imports allowed inside a function: the CLI loads the figures (matplotlib)
#: and the eigensolver (scipy.sparse.linalg) only in the code path that needs them, for the
#: start-up time of ``artery-dae run --no-plots`` and ``artery-dae --help``
#: (validation/startup.py). They still count as edges of the graph checked for cycles.
START_UP_IMPORTS = {
    ("artery_dae.runner", "artery_dae.plots"),
    ("artery_dae.cli.modes", "artery_dae.modes"),
    # ``converge`` and ``compare`` only: the studies load matplotlib and scipy.integrate.
    ("artery_dae.cli.converge", "artery_dae.studies"),
    ("artery_dae.cli.compare", "artery_dae.studies"),
    # ``fit`` only: the fit's figure loads matplotlib.
    ("artery_dae.cli.fit", "artery_dae.fitting.charts"),
}


def test_no_package_import_is_hidden_inside_a_function():
    late = {(_module_name(p), t) for p in sorted(PACKAGE.rglob("*.py"))
            for t, nested, _ in _imports(p) if nested}
    assert late - START_UP_IMPORTS == set()
    # Each exception is still in use (a stale one would allow a new late import unseen).
    assert late == START_UP_IMPORTS


def test_no_import_is_for_annotations_only():
    """No module has an ``if TYPE_CHECKING:`` block (of the package's imports or any
    other): an annotation names a class the module imports for its run too, or a protocol
    of what the module reads (``artery_dae/model_inputs.py``, ``TrialSolution`` in
    ``artery_dae/targeted/plan.py``)."""
    guarded = sorted(_module_name(p) for p in PACKAGE.rglob("*.py")
                     if any(_is_type_checking(n) for n in ast.walk(ast.parse(p.read_text()))))
    assert guarded == []


def test_the_late_imports_are_edges_of_the_graph():
    graph = _graph()
    assert all(target in graph[module] for module, target in START_UP_IMPORTS)


LOADED_SCRIPT = """
import json, sys
import artery_dae.cli
loaded = {"import": sorted(m for m in HEAVY if m in sys.modules)}
if len(sys.argv) > 1:
    assert artery_dae.cli.main(sys.argv[1:]) == 0
    loaded["run"] = sorted(m for m in HEAVY if m in sys.modules)
print(json.dumps(loaded))
"""
HEAVY = ("matplotlib", "artery_dae.modes", "artery_dae.plots", "scipy.sparse", "sksundae",
         "scipy.optimize", "scipy.integrate")


def _loaded(*argv: str) -> dict[str, list[str]]:
    script = f"HEAVY = {HEAVY!r}\n{LOADED_SCRIPT}"
    proc = subprocess.run([sys.executable, "-c", script, *argv], capture_output=True,
                          text=True, check=True)
    return json.loads(proc.stdout.strip().splitlines()[-1])


def test_the_cli_loads_no_heavy_module_it_does_not_need(tmp_path):
    """Start-up time: ``artery-dae --help`` needs none of these; a run with --no-plots loads
    scikit-sundae (and with it scipy.sparse and scipy.optimize) but no figure and no
    eigensolver; the trapezoid loads none of scikit-sundae's."""
    ida = _loaded("run", "--no-plots", "--n", "8", "--t-end", "0.05", "--out",
                  str(tmp_path / "ida"))
    assert ida["import"] == []
    assert ida["run"] == ["scipy.optimize", "scipy.sparse", "sksundae"]
    trapezoid = _loaded("run", "--no-plots", "--n", "8", "--t-end", "0.05", "--method",
                        "trapezoid", "--dt", "0.01", "--out", str(tmp_path / "trapezoid"))
    assert "sksundae" not in trapezoid["run"] and "matplotlib" not in trapezoid["run"]
    plotted = _loaded("run", "--n", "8", "--t-end", "0.05", "--out", str(tmp_path / "plots"))
    assert {"matplotlib", "artery_dae.plots"} <= set(plotted["run"])
    assert "artery_dae.modes" not in plotted["run"]



#: The top package's ``__init__`` imports the whole public API (the solvers too): an empty
#: module on the package's path stands in for it here, so that what is loaded is what
#: artery_dae.spec imports (with the ``__init__`` of each subpackage it imports from).
SPEC_LOADS = """
import json, sys, types
package = types.ModuleType("artery_dae")
package.__path__ = [sys.argv[1]]
sys.modules["artery_dae"] = package
import artery_dae.spec
print(json.dumps(sorted(m for m in sys.modules if m.startswith("artery_dae."))))
"""
#: The driver and the steppers: a run specification names a method and checks its options
#: but runs nothing, so it reads the method table's data (artery_dae.solver_options) only.
DRIVER_MODULES = ("artery_dae.solvers", "artery_dae.solvers.base", "artery_dae.solvers.driver",
                  "artery_dae.solvers.stepper", "artery_dae.solvers.ida",
                  "artery_dae.solvers.trapezoid", "artery_dae.solvers.sensitivity")


def test_the_run_specification_loads_no_driver():
    """Importing artery_dae.spec in a fresh interpreter (without the top package's
    ``__init__``) loads none of the solvers' modules, nor the solvers package (whose
    ``__init__`` imports them all), nor the run."""
    proc = subprocess.run([sys.executable, "-c", SPEC_LOADS, str(PACKAGE)], capture_output=True,
                          text=True, check=True)
    loaded = set(json.loads(proc.stdout.strip().splitlines()[-1]))
    assert {"artery_dae.spec", "artery_dae.params", "artery_dae.layouts"} <= loaded
    assert not loaded & {*DRIVER_MODULES, "artery_dae.run", "artery_dae.problem"}, sorted(loaded)
