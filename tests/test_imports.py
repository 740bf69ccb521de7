"""The package's seams, read from the source: no private name (``_x``) or private module is
imported from another package, and ``fuzzyrl.experiments`` has no import circle (imports
inside functions count: a circle there is one refactoring away from an ImportError; those
under ``if TYPE_CHECKING:`` do not run and are left out)."""

from __future__ import annotations

import ast
from pathlib import Path

import fuzzyrl

SRC = Path(fuzzyrl.__file__).resolve().parent


def _module(path: Path) -> str:
    parts = path.relative_to(SRC.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _package(path: Path) -> str:
    """The package a file belongs to (its folder)."""
    return ".".join(path.relative_to(SRC.parent).parent.parts)


def _imports(path: Path) -> list[tuple[str, list[str], int]]:
    """``(module, names, line)`` of every ``fuzzyrl`` import in a file (relative ones resolved)."""
    tree = ast.parse(path.read_text(encoding="utf-8"), str(path))
    here = _module(path).split(".")
    if path.name != "__init__.py":
        here = here[:-1]
    for node in ast.walk(tree):  # type-checking-only imports never run
        if isinstance(node, ast.If) and ast.unparse(node.test) in ("TYPE_CHECKING", "typing.TYPE_CHECKING"):
            node.body = []
    out = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            out += [(a.name, [], node.lineno) for a in node.names if a.name.split(".")[0] == "fuzzyrl"]
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                base = ".".join(here[: len(here) - node.level + 1] + ([base] if base else []))
            if base.split(".")[0] == "fuzzyrl":
                out.append((base, [a.name for a in node.names], node.lineno))
    return out


def _private(name: str) -> bool:
    return name.startswith("_") and not name.startswith("__")


def _package_of(module: str) -> str:
    """The package holding ``module`` (a package is its own)."""
    path = SRC.parent.joinpath(*module.split("."))
    return module if path.is_dir() else module.rsplit(".", 1)[0]


def _is_module(name: str) -> bool:
    return (SRC.parent / (name.replace(".", "/") + ".py")).is_file()


FILES = sorted(SRC.rglob("*.py"))


def test_the_scan_sees_the_package() -> None:
    assert len(FILES) > 100
    assert any(m == "fuzzyrl.training.interaction" for f in FILES for m, _, _ in _imports(f))


def test_no_private_name_is_imported_across_packages() -> None:
    bad = []
    for f in FILES:
        mine = _package(f)
        for module, names, line in _imports(f):
            theirs = _package_of(module)
            if theirs == mine:
                continue
            hidden = [p for p in module.split(".") if _private(p)] + [n for n in names if _private(n)]
            if hidden:
                bad.append(f"{f.relative_to(SRC.parent)}:{line}: {module} {', '.join(hidden)}")
    assert not bad, "private names imported across packages:\n" + "\n".join(bad)


def test_no_import_circle_in_experiments() -> None:
    pkg = "fuzzyrl.experiments"
    graph: dict[str, set[str]] = {}
    for f in sorted((SRC / "experiments").glob("*.py")):
        src = _module(f)
        deps = graph.setdefault(src, set())
        for module, names, _ in _imports(f):
            targets = [module] + [f"{module}.{n}" for n in names]
            deps |= {t for t in targets if t.startswith(pkg + ".") and _is_module(t)}
            deps.discard(src)
    assert len(graph) >= 10 and graph[f"{pkg}.runner"], graph  # the scan found the modules and their imports
    cycles = []
    state: dict[str, int] = {}  # 1: on the path, 2: done

    def visit(node: str, path: list[str]) -> None:
        state[node] = 1
        for nxt in sorted(graph.get(node, ())):
            if state.get(nxt) == 1:
                cycles.append(" -> ".join([*path[path.index(nxt):], nxt]))
            elif nxt not in state:
                visit(nxt, [*path, nxt])
        state[node] = 2

    for node in sorted(graph):
        if node not in state:
            visit(node, [node])
    assert not cycles, "import circles in experiments/:\n" + "\n".join(cycles)


def test_the_cli_and_the_reproductions_registry_do_not_compile_the_soccer_engine() -> None:
    # importing the compiled match compiles a few dozen kernels (minutes on a cold cache):
    # `fuzzyrl --help`, `reproduce --list` and every worker of `reproduce all` used to pay it
    import subprocess
    import sys

    code = ("import sys, fuzzyrl.cli, fuzzyrl.reproductions, fuzzyrl.envs.soccer as s; "
            "fuzzyrl.cli.build_parser(); assert s.SoccerParams; "
            "print(sorted(m for m in sys.modules if m.endswith(('compiled.fsm', 'soccer.game', 'soccer.env'))))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "[]"
