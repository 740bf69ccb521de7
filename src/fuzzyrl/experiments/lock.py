"""One process per run folder: an OS file lock held for the life of a run.

``fuzzyrl run`` / ``sweep`` lock ``OUT/NAME/.lock`` (``fcntl.flock``, exclusive, non-blocking)
before they write anything into ``OUT/NAME`` and hold it until they exit; the file records
the holder's pid.  A second process on the same run — a second ``--resume``, a ``--force``
over a live run — gets :class:`RunInUse` (one line naming the holder's pid; the CLI exits
with code 2) and touches nothing.  The kernel drops the lock when its holder dies, however
it dies, so a lock left by a killed process is simply taken over (and said so).
"""

from __future__ import annotations

import errno
import fcntl
import os
from pathlib import Path
from types import TracebackType

from fuzzyrl.errors import ConfigError

LOCK = ".lock"


class RunInUse(ConfigError):
    """Another live process holds the run folder's lock."""


def _pid_alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


class RunLock:
    """The lock of run folder ``folder`` (a context manager; see the module docstring)."""

    def __init__(self, folder: Path) -> None:
        self.folder = Path(folder)
        self.path = self.folder / LOCK
        self._fd: int | None = None
        #: the pid recorded by a previous holder that is gone (``None``: none)
        self.took_over: int | None = None

    def acquire(self) -> RunLock:
        from fuzzyrl.persistence.safefs import open_nofollow, refuse_links

        if self.folder.is_symlink():  # a run folder that is a link: refused, not followed
            refuse_links(self.folder)
        self.folder.mkdir(parents=True, exist_ok=True)
        fd = open_nofollow(self.path, os.O_RDWR | os.O_CREAT)  # a planted link is refused, never truncated
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError as exc:
            holder = _read_pid(fd)
            os.close(fd)
            if exc.errno in (errno.EWOULDBLOCK, errno.EAGAIN, errno.EACCES):
                who = f"process {holder}" if holder else "another process"
                raise RunInUse(
                    f"{self.folder} is in use by {who} (a fuzzyrl run holds {self.path}); "
                    "wait for it to finish or stop it, then try again"
                ) from None
            raise
        previous = _read_pid(fd)
        if previous and previous != os.getpid() and not _pid_alive(previous):
            self.took_over = previous
        os.ftruncate(fd, 0)
        os.pwrite(fd, f"{os.getpid()}\n".encode(), 0)
        self._fd = fd
        return self

    def release(self) -> None:
        """Unlock; the pid is cleared, so only a killed holder leaves one behind."""
        if self._fd is not None:
            os.ftruncate(self._fd, 0)
            fcntl.flock(self._fd, fcntl.LOCK_UN)
            os.close(self._fd)
            self._fd = None

    def __enter__(self) -> RunLock:
        return self.acquire()

    def __exit__(self, kind: type[BaseException] | None, exc: BaseException | None, tb: TracebackType | None) -> None:
        self.release()


def _read_pid(fd: int) -> int | None:
    try:
        text = os.pread(fd, 32, 0).decode("ascii", "replace").strip()
        return int(text) if text.isdigit() else None
    except OSError:
        return None
