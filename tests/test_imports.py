"""The package's import graph: one way, no cycle, no import hidden inside a function.

Every ``import`` and ``from ... import`` of an artery_dae module in artery_dae/ is read
with ast (also those inside functions, which would hide a cycle from Python); imports
under ``if TYPE_CHECKING:`` are for annotations only and are left out.
"""

from __future__ import annotations

import ast
import json
import subprocess
import sys
from pathlib import Path

import artery_dae

PACKAGE = Path(artery_dae.__file__).parent


def _module_name(path: Path) -> str:
    parts = path.relative_to(PACKAGE.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _is_module(dotted: str) -> bool:
    """Whether ``dotted`` names a module or package of the tree (not a name inside one)."""
    path = PACKAGE.parent / dotted.replace(".", "/")
    return path.with_suffix(".py").exists() or path.is_dir()


def _is_type_checking(node: ast.AST) -> bool:
    return isinstance(node, ast.If) and "TYPE_CHECKING" in ast.unparse(node.test)


def _imports(path: Path) -> list[tuple[str, bool]]:
    """(imported artery_dae module, whether the import is inside a function) of one file."""
    name = _module_name(path)
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    found = []

    def visit(node: ast.AST, in_function: bool) -> None:
        for child in ast.iter_child_nodes(node):
            if _is_type_checking(child):
                continue
            nested = in_function or isinstance(child, (ast.FunctionDef, ast.AsyncFunctionDef))
            if isinstance(child, ast.ImportFrom):
                base = child.module or ""
                if child.level:
                    anchor = package.split(".")
                    anchor = anchor[: len(anchor) - child.level + 1]
                    base = ".".join([*anchor, base] if base else anchor)
                if base.split(".")[0] == "artery_dae":
                    for alias in child.names:
                        sub = f"{base}.{alias.name}"
                        found.append((sub if _is_module(sub) else base, nested))
            elif isinstance(child, ast.Import):
                found.extend((a.name, nested) for a in child.names
                             if a.name.split(".")[0] == "artery_dae")
            visit(child, nested)

    visit(ast.parse(path.read_text()), False)
    return found


def _graph() -> dict[str, set[str]]:
    graph = {}
    for path in sorted(PACKAGE.rglob("*.py")):
        name = _module_name(path)
        graph[name] = {t for t, _ in _imports(path) if t != name}
    # Importing a submodule runs its package's __init__ first: a parent package is a
    # dependency of every module below it, except the top package (artery_dae itself
    # imports the public API).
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


def test_the_import_graph_has_no_cycle():
    graph = _graph()
    assert len(graph) > 25 and "artery_dae.layouts" in graph["artery_dae.params"]
    # The top package imports the public API; below it the graph must be acyclic.
    below = {k: {t for t in v if t != "artery_dae"} for k, v in graph.items() if k != "artery_dae"}
    assert _cycle(below) is None, " -> ".join(_cycle(below))


def test_the_cycle_finder_finds_a_cycle():
    assert _cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}}) == ["a", "b", "c", "a"]
    assert _cycle({"a": {"b"}, "b": set()}) is None


#: The only package imports allowed inside a function: the CLI loads the figures (matplotlib)
#: and the eigensolver (scipy.sparse.linalg) only in the code path that needs them, for the
#: start-up time of ``artery-dae run --no-plots`` and ``artery-dae --help``
#: (validation/startup.py). They still count as edges of the graph checked for cycles.
START_UP_IMPORTS = {
    ("artery_dae.cli", "artery_dae.plots"),
    ("artery_dae.cli", "artery_dae.modes"),
    # ``converge`` and ``compare`` only: the studies load matplotlib and scipy.integrate.
    ("artery_dae.cli", "artery_dae.studies"),
    # ``fit`` only: the fit's figure loads matplotlib.
    ("artery_dae.cli", "artery_dae.fitting.charts"),
}


def test_no_package_import_is_hidden_inside_a_function():
    late = {(_module_name(p), t) for p in sorted(PACKAGE.rglob("*.py"))
            for t, nested in _imports(p) if nested}
    assert late - START_UP_IMPORTS == set()
    # Each exception is still in use (a stale one would allow a new late import unseen).
    assert late == START_UP_IMPORTS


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
