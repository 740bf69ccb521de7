"""Executors: who runs the (config, seed) tasks.

* :class:`LocalExecutor` (the default): a pool of worker processes, one per core
  (``workers=1`` runs in this process).
* :class:`RayExecutor`: Ray tasks, on a local Ray or a cluster (``address="auto"``,
  ``"HOST:PORT"`` or ``"ray://HOST:PORT"``).  Ray is an optional extra
  (``pip install "fuzzyrl[ray]"``).

A run's numbers depend only on its config and seed, never on the executor or on which
worker ran it: each run seeds its own generators (tested: local vs Ray give identical
files).  Every executor returns the runs' payloads (:func:`fuzzyrl.experiments.runner.run_task`)
in task order; the driver writes them into the results store, so a worker on another node
needs no shared disk for the results (checkpoints for ``--resume`` do: put ``--out`` on a
shared filesystem when running on a cluster).
"""

from __future__ import annotations

import concurrent.futures as cf
import dataclasses
import multiprocessing as mp
import os
import queue
import socket
import threading
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any, Protocol
from urllib.parse import urlparse

from fuzzyrl.errors import ConfigError
from fuzzyrl.experiments.runner import Progress, RunTask, run_task

Before = Callable[[RunTask], None]
#: what runs one task in a worker (default :func:`~fuzzyrl.experiments.runner.run_task`; a
#: reproduction's units use :func:`fuzzyrl.reproductions.units.run_unit`): a module-level
#: function of (task, progress) returning the task's JSON-able payload
Call = Callable[[Any, Progress | None], dict[str, Any]]


class Executor(Protocol):
    """Runs tasks; ``progress(run_id, steps)`` is called as they advance and, in this
    process, ``before(task)`` just before a task is handed out (the driver creates the
    task's run folder then: folders appear as the runs start, not all at once)."""

    name: str

    def run(
        self, tasks: Sequence[Any], progress: Progress | None = None, before: Before | None = None,
        call: Call | None = None,
    ) -> list[dict[str, Any]]: ...

    def close(self) -> None: ...


_SINK: Any = None  # a worker process's progress queue, set by the pool's initializer


def _init_worker(q: Any, parent: int | None = None) -> None:
    global _SINK
    _SINK = q
    if parent is not None:
        threading.Thread(target=_watch_parent, args=(parent,), name="fuzzyrl-watch-driver", daemon=True).start()


def _watch_parent(parent: int) -> None:
    """Stop this worker within a quarter second of its driver's death (``kill -9``, SIGTERM),
    even inside a long compiled loop (the loops release the GIL or return to Python often):
    the run's last checkpoint is on disk for ``--resume``."""
    while True:
        time.sleep(0.25)
        if os.getppid() != parent:
            os._exit(1)


def _report(run_id: str, steps: int) -> None:
    if _SINK is not None:
        _SINK.put((run_id, steps))


def _pool_run(task: RunTask, call: Call = run_task) -> dict[str, Any]:
    """Run a task in a pool worker, reporting progress on the inherited queue."""
    return call(task, _report)


def _drain(q: Any, progress: Progress | None) -> None:
    while True:
        try:
            run_id, steps = q.get_nowait()
        except queue.Empty:
            return
        if progress is not None:
            progress(run_id, steps)


class LocalExecutor:
    """A process pool of ``workers`` processes (default: every core)."""

    name = "local"

    def __init__(self, workers: int | None = None) -> None:
        n = (os.cpu_count() or 1) if workers is None else workers
        if isinstance(n, bool) or not isinstance(n, int) or n < 1:
            raise ConfigError(f"--workers {workers!r} is not allowed; use an integer ≥ 1")
        self.workers = n

    def run(
        self, tasks: Sequence[Any], progress: Progress | None = None, before: Before | None = None,
        call: Call | None = None,
    ) -> list[dict[str, Any]]:
        call = call or run_task
        if self.workers == 1 or len(tasks) == 1:
            out = []
            for t in tasks:
                if before is not None:
                    before(t)
                out.append(call(t, progress))
            return out
        ctx = mp.get_context("spawn")
        q = ctx.Queue()  # handed to the workers at start-up (no manager process to orphan)
        mine = [dataclasses.replace(t, parent_pid=os.getpid()) for t in tasks]
        n = min(self.workers, len(tasks))
        pool_args: dict[str, Any] = {"mp_context": ctx, "initializer": _init_worker}
        results: list[dict[str, Any] | None] = [None] * len(mine)
        with cf.ProcessPoolExecutor(n, initargs=(q, os.getpid()), **pool_args) as pool:
            index: dict[cf.Future[dict[str, Any]], int] = {}
            todo = iter(enumerate(mine))

            pending: set[cf.Future[dict[str, Any]]] = set()

            def submit_next() -> None:  # at most 2n tasks handed out ahead of the results
                item = next(todo, None)
                if item is not None:
                    if before is not None:
                        before(item[1])
                    future = pool.submit(_pool_run, item[1], call)
                    index[future] = item[0]
                    pending.add(future)

            for _ in range(2 * n):
                submit_next()
            try:
                while pending:
                    done, _ = cf.wait(pending, timeout=0.2, return_when=cf.FIRST_COMPLETED)
                    _drain(q, progress)
                    for f in done:
                        pending.discard(f)
                        results[index[f]] = f.result()
                        submit_next()
                return [r for r in results if r is not None]
            except BaseException:
                for f in index:
                    f.cancel()
                raise
            finally:
                _drain(q, progress)

    def close(self) -> None:
        """Nothing to release: the pool lives only inside :meth:`run`."""


def _source_root() -> str | None:
    """The folder holding the ``fuzzyrl`` package when it is not installed (a source tree)."""
    from importlib.metadata import PackageNotFoundError, distribution

    try:
        distribution("fuzzyrl")
        return None
    except PackageNotFoundError:
        import fuzzyrl

        return str(Path(fuzzyrl.__file__).resolve().parent.parent)


def check_reachable(address: str, timeout: float = 3.0) -> None:
    """Raise a one-line ConfigError if the Ray address cannot be reached within ``timeout``."""
    if address in ("auto", "local"):
        return
    url = urlparse(address if "://" in address else f"tcp://{address}")
    if url.scheme not in ("ray", "tcp") or not url.hostname:
        raise ConfigError(
            f"--address {address!r} is not understood; use auto, HOST:PORT or ray://HOST:PORT"
        )
    port = url.port or (10001 if url.scheme == "ray" else 6379)
    try:
        with socket.create_connection((url.hostname, port), timeout=timeout):
            pass
    except OSError as exc:
        raise ConfigError(
            f"cannot reach the Ray cluster at {address} ({exc.strerror or exc})"
        ) from None


class RayExecutor:
    """Ray tasks (one CPU each).  Uses an already initialized Ray if there is one; otherwise
    connects to ``address`` (``None``: start a local Ray with ``workers`` CPUs)."""

    name = "ray"

    def __init__(
        self, address: str | None = None, workers: int | None = None, timeout: float = 3.0
    ) -> None:
        try:
            import ray
        except ImportError:
            raise ConfigError(
                '--executor ray needs Ray; install it with pip install "fuzzyrl[ray]"'
            ) from None
        self._ray = ray
        self._owned = False
        if not ray.is_initialized():
            if address is not None:
                check_reachable(address, timeout)
            kwargs: dict[str, Any] = {"include_dashboard": False, "log_to_driver": True}
            if address is None:
                kwargs["num_cpus"] = workers or os.cpu_count() or 1
            else:
                kwargs["address"] = address
            try:
                ray.init(**kwargs)
            except (ConnectionError, RuntimeError, TimeoutError, ValueError) as exc:
                first = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
                raise ConfigError(
                    f"cannot connect to Ray at {address or 'a new local instance'}: {first}"
                ) from None
            self._owned = True
        root = _source_root()
        self._options: dict[str, Any] = {"num_cpus": 1}
        if root is not None:  # running from a source tree: ship the package to the workers
            env = {
                "PYTHONPATH": os.pathsep.join(
                    p for p in (root, os.environ.get("PYTHONPATH", "")) if p
                )
            }
            self._options["runtime_env"] = {"env_vars": env}
            if address is not None and address.startswith("ray://"):
                self._options["runtime_env"] = {"py_modules": [str(Path(root) / "fuzzyrl")]}
        self._remote = ray.remote(run_task)

    def run(
        self, tasks: Sequence[Any], progress: Progress | None = None, before: Before | None = None,
        call: Call | None = None,
    ) -> list[dict[str, Any]]:
        ray = self._ray
        remote = self._remote if call is None else ray.remote(call)
        ahead = 2 * max(1, int(ray.cluster_resources().get("CPU", 1)))
        todo = iter(enumerate(tasks))
        index: dict[Any, int] = {}

        def submit_next() -> None:  # at most two tasks per cluster CPU handed out ahead
            item = next(todo, None)
            if item is not None:
                if before is not None:
                    before(item[1])
                index[remote.options(**self._options).remote(item[1])] = item[0]

        for _ in range(ahead):
            submit_next()
        out: list[dict[str, Any] | None] = [None] * len(tasks)
        pending = list(index)
        try:
            while pending:
                done, pending = ray.wait(pending, num_returns=1, timeout=0.5)
                for ref in done:
                    payload = ray.get(ref)
                    out[index[ref]] = payload
                    if progress is not None and "summary" in payload:
                        progress(payload["run_id"], int(payload["summary"]["timesteps"]))
                    known = set(index)
                    submit_next()
                    pending += [r for r in index if r not in known]
        except BaseException:
            for ref in pending:
                ray.cancel(ref, force=True)
            raise
        return [p for p in out if p is not None]

    def close(self) -> None:
        """Shut Ray down if this executor started it."""
        if self._owned:
            self._ray.shutdown()
            self._owned = False


def make_executor(kind: str, address: str | None = None, workers: int | None = None) -> Executor:
    """``"local"`` or ``"ray"``; a bad name or an unreachable address raises ConfigError."""
    if kind == "local":
        if address is not None:
            raise ConfigError("--address is only used with --executor ray")
        return LocalExecutor(workers)
    if kind == "ray":
        return RayExecutor(address, workers)
    raise ConfigError(f"--executor {kind!r} is not allowed; choose local or ray")
