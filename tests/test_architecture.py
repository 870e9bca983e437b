"""The package's layering (DESIGN.md, issue 10 item 5), read off the source as text.

Every import statement of ``src/rotorrandom`` (module level and inside functions; not
those under ``if TYPE_CHECKING:``, which never run) is an edge of a graph between the
package's modules; the graph must have no cycle, no module may import a ``_private``
module of another package, and the library below the presentation layer must not
import the command line.
"""

from __future__ import annotations

import ast
from pathlib import Path

SRC = Path(__file__).resolve().parents[1] / "src"
PACKAGE = "rotorrandom"


def _modules() -> dict[str, Path]:
    found = {}
    for path in (SRC / PACKAGE).rglob("*.py"):
        parts = list(path.relative_to(SRC).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts = parts[:-1]
        found[".".join(parts)] = path
    return found


MODULES = _modules()


def _target(name: str) -> str | None:
    """The package module an imported dotted name refers to (longest known prefix)."""
    parts = name.split(".")
    while parts:
        candidate = ".".join(parts)
        if candidate in MODULES:
            return candidate
        parts.pop()
    return None


def _imports(module: str) -> set[str]:
    path = MODULES[module]
    tree = ast.parse(path.read_text(), filename=str(path))
    is_package = path.name == "__init__.py"
    found = set()
    for node in _runtime_nodes(tree):
        names: list[str] = []
        if isinstance(node, ast.Import):
            names = [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = module.split(".")
                base = base[: len(base) - node.level + (1 if is_package else 0)]
                stem = ".".join([*base, node.module] if node.module else base)
            else:
                stem = node.module or ""
            names = [f"{stem}.{alias.name}" for alias in node.names] + [stem]
            names = [n for n in names if _target(n) != _target(stem) or n == stem]
        for name in names:
            if name.split(".")[0] == PACKAGE:
                target = _target(name)
                if target and target != module:
                    found.add(target)
    return found


def _runtime_nodes(tree: ast.AST):
    """Every node except those under ``if TYPE_CHECKING:`` (annotations, not imports)."""
    todo = [tree]
    while todo:
        node = todo.pop()
        yield node
        for child in ast.iter_child_nodes(node):
            test = getattr(child, "test", None) if isinstance(child, ast.If) else None
            name = getattr(test, "id", None) or getattr(test, "attr", None)
            if name == "TYPE_CHECKING":
                todo.extend(child.orelse)
                continue
            todo.append(child)


GRAPH = {module: _imports(module) for module in MODULES}


def _cycles() -> list[list[str]]:
    """Strongly connected components with more than one module (Tarjan)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    result: list[list[str]] = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in GRAPH[v]:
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
            if len(component) > 1:
                result.append(sorted(component))

    for v in GRAPH:
        if v not in index:
            visit(v)
    return result


def _is_package_init(module: str) -> bool:
    return MODULES[module].name == "__init__.py"


def test_graph_sees_the_imports():
    """The reader finds known edges (so the checks below cannot pass by reading nothing)."""
    assert "rotorrandom.periodic.system" in GRAPH["rotorrandom.periodic.harmonic"]
    assert "rotorrandom.cases.base" in GRAPH["rotorrandom.cases.gust"]
    assert len(MODULES) > 60


def test_no_import_cycles():
    """No chain of imports leads back to where it started (package ``__init__`` included)."""
    assert _cycles() == []


def test_no_private_module_of_another_package_is_imported():
    offenders = []
    for module, targets in GRAPH.items():
        package = module.rsplit(".", 1)[0] if not _is_package_init(module) else module
        for target in targets:
            private = any(part.startswith("_") for part in target.split(".")[1:])
            if private and not target.startswith(package + "."):
                offenders.append((module, target))
    assert offenders == []


def test_library_does_not_import_the_command_line():
    presentation = ("rotorrandom.cli", "rotorrandom.commands")
    offenders = [
        (m, t)
        for m, targets in GRAPH.items()
        if not m.startswith(presentation)
        for t in targets
        if t.startswith(presentation)
    ]
    assert offenders == []
