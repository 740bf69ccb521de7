"""The package's seams, read from the source: no private name (``_x``) or private module is
imported from another package (a package and its subpackages count as one), and the package
has no import circle (imports inside functions count: a circle there is one refactoring away from an ImportError; those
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
            if theirs == mine or mine.startswith(theirs + ".") or theirs.startswith(mine + "."):
                continue  # a package and its subpackages (agents and agents.compiled) are one
            hidden = [p for p in module.split(".") if _private(p)] + [n for n in names if _private(n)]
            if hidden:
                bad.append(f"{f.relative_to(SRC.parent)}:{line}: {module} {', '.join(hidden)}")
    assert not bad, "private names imported across packages:\n" + "\n".join(bad)


def _exists(module: str) -> bool:
    """Whether ``module`` names a module or a package of the source tree."""
    return _is_module(module) or (SRC.parent / module.replace(".", "/") / "__init__.py").is_file()


def import_graph() -> dict[str, set[str]]:
    """Module → the package modules it imports, read from every file of the package.  ``from
    P import N`` points at ``P.N`` when that is a module, else at ``P`` (its ``__init__``);
    ``import P.M`` at ``P.M``.  The parent packages Python runs first are not edges (every
    submodule would be in a circle with an ``__init__`` that imports it)."""
    graph: dict[str, set[str]] = {}
    for f in FILES:
        src = _module(f)
        deps = graph.setdefault(src, set())
        for module, names, _ in _imports(f):
            if not names:
                deps.add(module)
            for n in names:
                deps.add(f"{module}.{n}" if _exists(f"{module}.{n}") else module)
        deps.discard(src)
    return graph


def import_circles(graph: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected groups of more than one module (Tarjan), each as one circle
    through them, starting at its first module by name."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    groups: list[list[str]] = []

    def connect(v: str) -> None:  # the graph is a few hundred modules: recursion is fine
        index[v] = low[v] = len(index)
        stack.append(v)
        for w in sorted(graph.get(v, ())):
            if w not in index:
                connect(w)
                low[v] = min(low[v], low[w])
            elif w in stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            group = []
            while True:
                w = stack.pop()
                group.append(w)
                if w == v:
                    break
            if len(group) > 1:
                groups.append(sorted(group))

    for v in sorted(graph):
        if v not in index:
            connect(v)
    return [_circle_through(graph, g) for g in sorted(groups)]


def _circle_through(graph: dict[str, set[str]], group: list[str]) -> list[str]:
    """A shortest path from the group's first module back to itself inside the group."""
    members, first = set(group), group[0]
    came: dict[str, str] = {}
    frontier = [first]
    while frontier:
        nxt = []
        for v in frontier:
            for w in sorted(graph[v] & members):
                if w == first:
                    path = [v]
                    while path[-1] != first:
                        path.append(came[path[-1]])
                    return [*reversed(path), first]
                if w not in came:
                    came[w] = v
                    nxt.append(w)
        frontier = nxt
    raise AssertionError(group)  # a strongly connected group always has one


def test_the_circle_scan_finds_a_circle_and_reads_function_imports() -> None:
    graph = {"a": {"b"}, "b": {"c"}, "c": {"a", "d"}, "d": set(), "e": {"e2"}, "e2": {"e"}}
    assert import_circles(graph) == [["a", "b", "c", "a"], ["e", "e2", "e"]]
    real = import_graph()
    assert len(real) > 100 and real["fuzzyrl.experiments.runner"]  # the scan found the modules and their imports
    # a function-level import counts: build_env imports the wrappers inside the function
    assert "fuzzyrl.experiments.env_wrappers" in real["fuzzyrl.experiments.build"]


def test_no_import_circle_in_the_package() -> None:
    circles = import_circles(import_graph())
    assert not circles, "import circles (imports inside functions count):\n" + "\n".join(
        " -> ".join(c) for c in circles
    )


def test_the_cli_and_the_reproductions_registry_do_not_load_the_soccer_engine() -> None:
    # importing the compiled match used to compile a few dozen kernels (a minute on a cold cache;
    # the engine now compiles at its first match): `fuzzyrl --help`, `reproduce --list` and
    # every worker of `reproduce all` paid it
    import subprocess
    import sys

    code = ("import sys, fuzzyrl.cli, fuzzyrl.reproductions, fuzzyrl.envs.soccer as s; "
            "fuzzyrl.cli.build_parser(); assert s.SoccerParams; "
            "print(sorted(m for m in sys.modules if m.endswith(('compiled.fsm', 'soccer.game', 'soccer.env'))))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "[]"
