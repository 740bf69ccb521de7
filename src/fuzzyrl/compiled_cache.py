"""Keep Numba's on-disk cache of fuzzyrl's kernels consistent with their sources.

Numba keys a cached function on its own source file only: a function that calls (or inlines)
kernels of another module, or reads its constants, keeps running their old code after that
module changes (the tabular loops inline :mod:`fuzzyrl.agents.exploration`'s rules, the soccer
match calls its physics, a reproduction's compiled episodes call an env's step).  After an
edit or an upgrade, a stale cache would give other numbers than the code says, silently.

:func:`drop_stale_cache` hashes the sources the kernels are compiled from (every module of the
package that imports Numba, and every ``fuzzyrl`` module those import: constants included)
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

from fuzzyrl.sources import imported_modules, module_file, python_files

__all__ = ["drop_stale_cache", "kernel_sources", "sources_hash"]

HERE = Path(__file__).parent
STAMP = Path("__pycache__") / "numba_sources.sha256"


def _cache_folders(root: Path) -> list[Path]:
    out = []
    for folder, dirs, _ in os.walk(root):
        if "__pycache__" in dirs:
            dirs.remove("__pycache__")
            out.append(Path(folder, "__pycache__"))
    return out


_USES_NUMBA = re.compile(r"^\s*(?:import numba\b|from numba\b)", re.M)


def kernel_sources(root: Path = HERE) -> list[Path]:
    """The package's modules that import Numba, and the ``fuzzyrl`` modules they import
    (:func:`fuzzyrl.sources.imported_modules`), sorted."""
    out: set[Path] = set()
    for f in python_files(root):
        text = f.read_text(encoding="utf-8")
        if _USES_NUMBA.search(text):
            out.add(f)
            out |= {p for p in (module_file(m, root) for m in imported_modules(text, root)) if p is not None}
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
