"""Writing output files without following links or sharing names by accident.

Every file fuzzyrl writes goes through here or through
:func:`fuzzyrl.persistence.savefile.atomic_write_bytes` (what ``fuzzyrl.persistence.store``'s writers,
agents' ``save`` and the reports use: a new temporary file with a random name,
``O_CREAT | O_EXCL``, renamed over the target, so a link at the target is replaced, never
written through):

* :func:`open_nofollow` opens a file for writing (a lock, an append-only log, an event file)
  with ``O_NOFOLLOW``: a symbolic link planted at its name is refused, so its target is never
  truncated or overwritten;
* :func:`temporary_beside` makes a fresh, uniquely named empty file in the target's folder
  (``tempfile.mkstemp``) for writers that need a path (video encoders), to be renamed into
  place with ``os.replace``;
* :func:`refuse_links` checks a run folder's tree before a command writes into it: a link
  anywhere inside (a planted ``seed-0 -> /elsewhere``) is refused.

A refusal is an :class:`UnsafeOutput` (a ConfigError: one line, exit code 2).
"""

from __future__ import annotations

import errno
import os
import tempfile
from pathlib import Path

from fuzzyrl.errors import ConfigError


class UnsafeOutput(ConfigError):
    """An output path is a symbolic link (or holds one); nothing was written through it."""


def _link_error(path: Path) -> UnsafeOutput:
    return UnsafeOutput(
        f"{path} is a symbolic link; fuzzyrl does not write through links (remove it or choose another --out)"
    )


def open_nofollow(path: str | Path, flags: int, mode: int = 0o666) -> int:
    """``os.open(path, flags | O_NOFOLLOW | O_CLOEXEC, mode)``; a link at ``path`` (or a link
    as its folder) is an :class:`UnsafeOutput`."""
    p = Path(path)
    if p.parent.is_symlink():
        raise _link_error(p.parent)
    try:
        return os.open(p, flags | os.O_NOFOLLOW | getattr(os, "O_CLOEXEC", 0), mode)
    except OSError as exc:
        if exc.errno == errno.ELOOP or (exc.errno == errno.EEXIST and p.is_symlink()):
            raise _link_error(p) from None
        raise


def temporary_beside(path: str | Path, suffix: str = "") -> Path:
    """A new empty file with a unique name in ``path``'s folder (``.NAME.XXXXXXXX.partial``
    plus ``suffix``), created with ``O_EXCL``: write it, then ``os.replace`` it over ``path``."""
    p = Path(path)
    if p.parent.is_symlink():
        raise _link_error(p.parent)
    fd, name = tempfile.mkstemp(prefix=f".{p.name}.", suffix=f".partial{suffix}", dir=p.parent)
    os.close(fd)
    return Path(name)


def refuse_links(folder: str | Path) -> None:
    """Refuse ``folder`` when it, or anything inside it, is a symbolic link (walked without
    following links)."""
    root = Path(folder)
    if root.is_symlink():
        raise _link_error(root)
    if not root.is_dir():
        return
    for here, dirs, files in os.walk(root, followlinks=False):
        for name in dirs + files:
            p = Path(here) / name
            if p.is_symlink():
                raise _link_error(p)

