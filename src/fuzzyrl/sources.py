"""fuzzyrl's own source files and the ``fuzzyrl`` modules each imports.

Two things depend on which code a piece of fuzzyrl runs: Numba's on-disk cache
(:mod:`fuzzyrl.compiled_cache`) and the keys of stored reproduction units
(:mod:`fuzzyrl.reproductions.units`).  Both read the import statements of the package's files,
those inside functions included, with one scanner: a text match of ``import fuzzyrl.x`` and
``from fuzzyrl.x import a, b`` (parenthesised lists across lines too).  An import written in a
docstring counts as well: the scan errs on the side of more sources, never fewer.
"""

from __future__ import annotations

import functools
import os
import re
from pathlib import Path

__all__ = ["PACKAGE_ROOT", "file_imports", "imported_modules", "module_file", "python_files"]

PACKAGE_ROOT = Path(__file__).parent
_IMPORT = re.compile(r"^\s*(?:from\s+(fuzzyrl[\w.]*)\s+import\s+(\([^)]*\)|[^\n]+)|import\s+(fuzzyrl[\w.]*))", re.M)


def python_files(root: Path = PACKAGE_ROOT) -> list[Path]:
    """The ``.py`` files below ``root`` (not descending into caches or hidden folders), sorted."""
    files = []
    for folder, dirs, names in os.walk(root):
        dirs[:] = [d for d in dirs if d != "__pycache__" and not d.startswith(".")]
        files += [Path(folder, n) for n in names if n.endswith(".py")]
    return sorted(files)


def module_file(module: str, root: Path = PACKAGE_ROOT) -> Path | None:
    """The file of ``fuzzyrl`` module ``module`` below ``root`` (the package folder), if any."""
    base = root.parent.joinpath(*module.split("."))
    for f in (base.with_suffix(".py"), base / "__init__.py"):
        if f.is_file():
            return f
    return None


def imported_modules(text: str, root: Path = PACKAGE_ROOT) -> set[str]:
    """The ``fuzzyrl`` modules source ``text`` imports that exist below ``root``: for ``from
    fuzzyrl.x import y`` the module ``fuzzyrl.x`` and, if it is a module, ``fuzzyrl.x.y``."""
    out: set[str] = set()
    for m in _IMPORT.finditer(text):
        module = m.group(1) or m.group(3)
        names = re.sub(r"#[^\n]*", "", m.group(2) or "").strip("() \n")
        for mod in [module, *(f"{module}.{n.split(' as ')[0].strip()}" for n in names.split(",") if n.strip())]:
            if module_file(mod, root) is not None:
                out.add(mod)
    return out


@functools.cache
def file_imports(path: Path, root: Path = PACKAGE_ROOT) -> frozenset[str]:
    """:func:`imported_modules` of the file ``path`` (read once per process)."""
    return frozenset(imported_modules(path.read_text(encoding="utf-8"), root))
