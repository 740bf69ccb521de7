"""No import circle through the soccer package, counting imports inside functions and under
``TYPE_CHECKING`` (a scan of the sources' syntax trees)."""

from __future__ import annotations

import ast
from pathlib import Path

import fuzzyrl

ROOT = Path(fuzzyrl.__file__).parent


def _module_of(path: Path) -> str:
    parts = ["fuzzyrl", *path.relative_to(ROOT).with_suffix("").parts]
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def import_graph() -> dict[str, set[str]]:
    """Module → the fuzzyrl modules it imports anywhere in its source (``from P import m`` is
    module ``P.m`` when that is a module, else ``P``)."""
    modules = {_module_of(p): p for p in ROOT.rglob("*.py")}
    graph: dict[str, set[str]] = {}
    for name, path in modules.items():
        out: set[str] = set()
        is_pkg = path.name == "__init__.py"
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.Import):
                out.update(a.name for a in node.names if a.name in modules)
            elif isinstance(node, ast.ImportFrom):
                base = node.module or ""
                if node.level:
                    pkg = name.split(".") if is_pkg else name.split(".")[:-1]
                    pkg = pkg[: len(pkg) - node.level + 1]
                    base = ".".join([*pkg, base] if base else pkg)
                for a in node.names:
                    full = f"{base}.{a.name}"
                    out.add(full if full in modules else base)
        graph[name] = {m for m in out if m in modules and m != name}
    return graph


def cycles_through(prefix: str, graph: dict[str, set[str]]) -> list[list[str]]:
    found: list[list[str]] = []
    for start in sorted(m for m in graph if m.startswith(prefix)):
        stack: list[tuple[str, list[str]]] = [(start, [start])]
        seen: set[str] = set()
        while stack:
            node, path = stack.pop()
            for nxt in sorted(graph[node]):
                if nxt == start:
                    found.append([*path, start])
                elif nxt not in seen:
                    seen.add(nxt)
                    stack.append((nxt, [*path, nxt]))
    return found


def test_no_import_circle_through_the_soccer_package() -> None:
    assert cycles_through("fuzzyrl.envs.soccer", import_graph()) == []
