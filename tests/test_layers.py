"""The package's layers: imports run one way, with no cycle (docs/architecture.md).

The import graph is built from the source with :mod:`ast`, counting every import:
at module level, inside functions, and under ``TYPE_CHECKING``.  Importing
``serpentail.a.b`` also runs the package ``serpentail.a``, so that edge counts too
(except into a package that contains the importing module, which is already running).
"""

from __future__ import annotations

import ast
import textwrap
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parents[1] / "src" / "serpentail"

#: The layers, lowest first.  A module may import its own layer and the layers before
#: it, never a later one.  The same table is in docs/architecture.md.
LAYERS: tuple[tuple[str, ...], ...] = (
    ("_version", "errors", "fileio", "progress"),
    ("design",),
    ("model",),
    ("kernels",),
    ("statics",),
    ("sweep", "studies"),
    ("inverse",),
    ("plotting",),
    ("reproduce",),
    ("mujoco",),
    ("viewer",),
    ("cli", "bench"),
)
LAYER_OF = {name: i for i, names in enumerate(LAYERS) for name in names}
#: The package's ``__init__`` is the façade over every layer.
FACADE = "serpentail"
#: A module or subpackage may not exceed this many lines, a function this many.
MAX_MODULE_LINES = 600
MAX_FUNCTION_LINES = 120


def module_name(path: Path, root: Path) -> tuple[str, bool]:
    """Dotted name of a source file, and whether it is a package ``__init__``."""
    parts = list(path.relative_to(root.parent).with_suffix("").parts)
    is_package = parts[-1] == "__init__"
    if is_package:
        parts = parts[:-1]
    return ".".join(parts), is_package


def import_graph(root: Path) -> dict[str, set[str]]:
    """Every module of the package under ``root`` and the package modules it imports."""
    modules = {}
    for path in sorted(root.rglob("*.py")):
        name, is_package = module_name(path, root)
        modules[name] = (path, is_package)
    top = root.name
    graph: dict[str, set[str]] = {}
    for name, (path, is_package) in modules.items():
        here = name.split(".") if is_package else name.split(".")[:-1]
        targets: set[str] = set()
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.Import):
                targets.update(a.name for a in node.names if a.name.split(".")[0] == top)
            elif isinstance(node, ast.ImportFrom):
                if node.level:
                    base = here[: len(here) - (node.level - 1)]
                    mod = ".".join(base + ([node.module] if node.module else []))
                else:
                    mod = node.module or ""
                if mod.split(".")[0] != top:
                    continue
                targets.add(mod)
                # ``from pkg import sub``: sub may be a module
                targets.update(
                    f"{mod}.{a.name}" for a in node.names if f"{mod}.{a.name}" in modules
                )
        edges = set()
        for target in targets:
            parts = target.split(".")
            for k in range(1, len(parts) + 1):
                prefix = ".".join(parts[:k])
                inside = name == prefix or name.startswith(prefix + ".")
                if prefix in modules and prefix != name and not inside:
                    edges.add(prefix)
        graph[name] = edges
    return graph


def layer(module: str) -> int | None:
    """Layer index of a module (``None`` for the façade)."""
    parts = module.split(".")
    if len(parts) == 1:
        return None
    return LAYER_OF[parts[1]]


def cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """Strongly connected components with more than one module (Tarjan), or self-loops."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    found: list[list[str]] = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in graph.get(v, ()):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                component.append(w)
                if w == v:
                    break
            if len(component) > 1 or v in graph.get(v, ()):
                found.append(sorted(component))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return found


def layer_violations(graph: dict[str, set[str]]) -> list[str]:
    """Every import that runs against the layer order (or into the façade)."""
    bad = []
    for module, targets in sorted(graph.items()):
        mine = layer(module)
        for target in sorted(targets):
            theirs = layer(target)
            if mine is None:
                continue
            if theirs is None or theirs > mine:
                bad.append(f"{module} -> {target}")
    return bad


GRAPH = import_graph(SRC)


def test_every_module_has_a_layer():
    unknown = {m.split(".")[1] for m in GRAPH if m != FACADE} - set(LAYER_OF)
    assert not unknown, f"modules outside every layer: {sorted(unknown)}"


def test_no_import_cycle():
    assert cycles(GRAPH) == []


def test_imports_follow_the_layer_order():
    assert layer_violations(GRAPH) == []


def test_the_graph_sees_imports_inside_functions():
    """The CLI imports ``reproduce`` inside a function; the graph must see that edge."""
    assert any(t.startswith("serpentail.reproduce") for t in GRAPH["serpentail.cli.reproduce"])


def _write_package(root: Path, files: dict[str, str]) -> Path:
    pkg = root / "serpentail"
    for rel, text in files.items():
        path = pkg / rel
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(textwrap.dedent(text), encoding="utf-8")
    return pkg


def test_a_cycle_through_a_function_level_import_is_caught(tmp_path):
    pkg = _write_package(
        tmp_path,
        {
            "__init__.py": "",
            "model/__init__.py": "",
            "model/a.py": "from .b import f\n",
            "model/b.py": "def f():\n    from .a import g\n",
        },
    )
    assert cycles(import_graph(pkg)) == [["serpentail.model.a", "serpentail.model.b"]]


def test_an_upward_import_is_caught(tmp_path):
    pkg = _write_package(
        tmp_path,
        {
            "__init__.py": "",
            "model/__init__.py": "",
            "model/cables.py": "from ..statics.solver import solve_statics\n",
            "statics/__init__.py": "",
            "statics/solver.py": "from ..model import cables\n",
        },
    )
    graph = import_graph(pkg)
    assert layer_violations(graph) == [
        "serpentail.model.cables -> serpentail.statics",
        "serpentail.model.cables -> serpentail.statics.solver",
    ]
    assert cycles(graph) == [["serpentail.model.cables", "serpentail.statics.solver"]]


def test_the_architecture_page_states_the_same_layers():
    page = (SRC.parents[1] / "docs" / "architecture.md").read_text(encoding="utf-8")
    rule = " | ".join(", ".join(names) for names in LAYERS)
    assert rule in page


@pytest.mark.parametrize("path", sorted(SRC.rglob("*.py")), ids=lambda p: str(p.relative_to(SRC)))
def test_modules_and_functions_are_short(path):
    text = path.read_text(encoding="utf-8")
    n_lines = len(text.splitlines())
    assert n_lines <= MAX_MODULE_LINES, f"{n_lines} lines"
    long = [
        f"{node.name} ({node.end_lineno - node.lineno + 1} lines)"
        for node in ast.walk(ast.parse(text))
        if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef)
        and node.end_lineno - node.lineno + 1 > MAX_FUNCTION_LINES
    ]
    assert long == []


def test_the_architecture_page_has_a_line_for_every_module():
    page = (SRC.parents[1] / "docs" / "architecture.md").read_text(encoding="utf-8")
    missing = [
        str(path.relative_to(SRC))
        for path in sorted(SRC.rglob("*.py"))
        if path.name not in ("__init__.py", "__main__.py")
        and f"`{path.relative_to(SRC).as_posix()}`" not in page
    ]
    assert missing == []
