"""Keep Numba's on-disk cache of fuzzyrl's kernels consistent with their sources.

Numba keys a cached function on its own source file only: a function that calls (or inlines)
kernels of another module, or reads its constants, keeps running their old code after that
module changes (the tabular loops inline :mod:`fuzzyrl.agents.exploration`'s rules, the soccer
match calls its physics, a reproduction's compiled episodes call an env's step).  After an
edit or an upgrade, a stale cache would give other numbers than the code says, silently.

:func:`drop_stale_cache` hashes the sources the kernels are compiled from (every module of the
package that mentions Numba, and every ``fuzzyrl`` module those import: constants included)
and, when the hash differs from the one stored with the cache, deletes the package's cache
files (``*.nbi``, ``*.nbc`` in its ``__pycache__`` folders) so that every kernel compiles
afresh, once.  ``import fuzzyrl`` runs it before any kernel loads (a few milliseconds); a
redirected cache (``NUMBA_CACHE_DIR``), a run without the JIT or a read-only install is left
alone.  The fuzzy systems' generated kernels carry their own fingerprint
(:mod:`fuzzyrl.fuzzy.compiled.specialised`).
"""

from __future__ import annotations

import hashlib
import os
import re
from pathlib import Path

__all__ = ["drop_stale_cache", "kernel_sources", "sources_hash"]

HERE = Path(__file__).parent
STAMP = Path("__pycache__") / "numba_sources.sha256"
_IMPORT = re.compile(r"^\s*(?:from\s+(fuzzyrl[\w.]*)\s+import\s+(\([^)]*\)|[^\n]+)|import\s+(fuzzyrl[\w.]*))", re.M)


def _module_file(root: Path, module: str) -> Path | None:
    base = root.parent.joinpath(*module.split("."))
    for f in (base.with_suffix(".py"), base / "__init__.py"):
        if f.is_file():
            return f
    return None


def _python_files(root: Path) -> list[Path]:
    """The package's ``.py`` files (not descending into caches)."""
    files = []
    for folder, dirs, names in os.walk(root):
        dirs[:] = [d for d in dirs if d != "__pycache__" and not d.startswith(".")]
        files += [Path(folder, n) for n in names if n.endswith(".py")]
    return files


def _cache_folders(root: Path) -> list[Path]:
    out = []
    for folder, dirs, _ in os.walk(root):
        if "__pycache__" in dirs:
            dirs.remove("__pycache__")
            out.append(Path(folder, "__pycache__"))
    return out


def kernel_sources(root: Path = HERE) -> list[Path]:
    """The package's modules that mention Numba, and the ``fuzzyrl`` modules they import
    (``from fuzzyrl.x import y`` counts ``fuzzyrl.x`` and, if it is one, the module ``fuzzyrl.x.y``), sorted."""
    out: set[Path] = set()
    for f in _python_files(root):
        text = f.read_text(encoding="utf-8")
        if "numba" not in text:
            continue
        out.add(f)
        for m in _IMPORT.finditer(text):
            module = m.group(1) or m.group(3)
            names = re.sub(r"#[^\n]*", "", m.group(2) or "").strip("() \n")
            for mod in [module, *(f"{module}.{n.split(' as ')[0].strip()}" for n in names.split(",") if n.strip())]:
                path = _module_file(root, mod)
                if path is not None:
                    out.add(path)
    return sorted(out)


def sources_hash(root: Path = HERE) -> str:
    """SHA-256 of :func:`kernel_sources` (their paths below ``root`` and their bytes)."""
    h = hashlib.sha256()
    for f in kernel_sources(root):
        h.update(f.relative_to(root).as_posix().encode() + b"\0" + f.read_bytes() + b"\0")
    return h.hexdigest()


def drop_stale_cache(root: Path = HERE) -> bool:
    """Delete the package's Numba cache files when the kernels' sources changed since they were
    cached (or no stamp says what they were compiled from); True if it deleted any."""
    if os.environ.get("NUMBA_CACHE_DIR") or os.environ.get("NUMBA_DISABLE_JIT", "0") not in ("", "0"):
        return False
    try:
        digest = sources_hash(root)
        stamp = root / STAMP
        if stamp.is_file() and stamp.read_text().strip() == digest:
            return False
        dropped = False
        for folder in _cache_folders(root):
            for f in [*folder.glob("*.nbi"), *folder.glob("*.nbc")]:
                f.unlink(missing_ok=True)
                dropped = True
        stamp.parent.mkdir(exist_ok=True)
        tmp = stamp.with_name(f"{stamp.name}.{os.getpid()}.tmp")
        tmp.write_text(digest)
        os.replace(tmp, stamp)  # another process may be writing the same stamp
        return dropped
    except OSError:  # a read-only install: Numba then compiles in memory or caches elsewhere
        return False
