"""Keep Numba's on-disk cache of the soccer kernels consistent with their sources.

Numba keys a cached function on its own source file only, so a function that calls kernels of
another module keeps running their old code after that module changes (say ``compiled/physics.py``
under ``compiled/fsm.py``).  :func:`drop_stale_cache` hashes this package's sources and,
when the hash differs from the one stored next to the cache, deletes the package's cache
files so that everything compiles afresh (once; about a minute).  It runs when the package is imported,
before any kernel loads; a read-only or redirected cache (``NUMBA_CACHE_DIR``) is left alone.
"""

from __future__ import annotations

import hashlib
import os
from pathlib import Path

HERE = Path(__file__).parent
STAMP = "soccer_sources.sha256"
# the modules whose code or constants the compiled kernels hold
KERNEL_SOURCES = ("codes.py", "decision.py", "compiled/physics.py", "compiled/tactics.py", "compiled/layout.py",
                  "compiled/fsm.py", "compiled/match.py")  # fmt: skip
CACHE = Path("compiled") / "__pycache__"  # where Numba caches the kernels of this package


def sources_hash(folder: Path = HERE) -> str:
    """SHA-256 of the kernels' sources (:data:`KERNEL_SOURCES`), in that order."""
    h = hashlib.sha256()
    for name in KERNEL_SOURCES:
        h.update(name.encode())
        h.update((folder / name).read_bytes())
    return h.hexdigest()


def drop_stale_cache(folder: Path = HERE) -> bool:
    """Delete the package's Numba cache files when its sources changed; True if it did."""
    if os.environ.get("NUMBA_CACHE_DIR") or os.environ.get("NUMBA_DISABLE_JIT"):
        return False
    cache = folder / CACHE
    digest = sources_hash(folder)
    stamp = cache / STAMP
    try:
        if stamp.exists() and stamp.read_text().strip() == digest:
            return False
        cache.mkdir(exist_ok=True)
        dropped = False
        for f in list(cache.glob("*.nbi")) + list(cache.glob("*.nbc")):
            f.unlink(missing_ok=True)
            dropped = True
        stamp.write_text(digest)
        return dropped
    except OSError:  # a read-only install: Numba then compiles in memory or uses its own cache dir
        return False
