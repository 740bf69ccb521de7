"""A reproduction's units of work: declared, run by the platform's executors, stored, reused.

A reproduction declares its work as :class:`Unit` values — a module-level function and a
JSON-able keyword dict (a seed, a condition, a budget) — and hands them to
:meth:`fuzzyrl.reproductions.base.ReproContext.run_units`; what it does with the results
(tables, verdicts, figures) is its analysis.  Each unit seeds its own generators from its
keywords, so its result does not depend on the process, the node or the order it ran in.

Each finished unit is written atomically to ``OUT/NAME/units/KEY.json``, ``KEY`` a hash of
the reproduction, the function, its keywords, the unit format, the fuzzyrl version and the
source the function can run (its module and every fuzzyrl module it imports, transitively,
with their data files).  ``fuzzyrl reproduce NAME --resume`` reuses every stored
unit whose key is still wanted (after ``kill -9``, or after a change that altered some
keywords: only the units whose key changed run again); without ``--resume`` every unit runs
and overwrites its stored result.
A stored unit is untrusted input: it must be a bounded regular file of strict JSON holding
its own key, a digest of its result that matches, and the keys the unit declared
(``expect``); one that fails is run again with a warning naming it.

Results reach the analysis as decoded JSON (lists for arrays, floats for NumPy scalars;
non-finite floats kept), whether fresh or reused, so both give the same ``results.json``.
``OUT/NAME/units.json`` lists the keys declared so far (``fuzzyrl results`` counts them).
"""

from __future__ import annotations

import functools
import hashlib
import importlib
import json
import sys
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from fuzzyrl.errors import SaveFileError
from fuzzyrl.persistence.savefile import atomic_write_bytes, parse_json, read_regular_file
from fuzzyrl.persistence.store import jsonable
from fuzzyrl.sources import PACKAGE_ROOT, file_imports, module_file

#: bump when a unit file's layout or the encoding of results changes
UNIT_FORMAT = 1
UNITS = "units"
MANIFEST = "units.json"
#: the largest stored unit the reader accepts
MAX_UNIT_BYTES = 256 * 2**20


@dataclass(frozen=True)
class Unit:
    """One unit of work: ``fn(**kwargs)``; ``fn`` must be a module-level function (a worker
    imports it by name); ``expect`` names keys its (dict) result must hold."""

    fn: Callable[..., Any]
    kwargs: Mapping[str, Any]
    expect: tuple[str, ...] = ()


@dataclass(frozen=True)
class UnitTask:
    """What a worker receives: the function by name, the encoded keywords, where to write."""

    module: str
    function: str
    kwargs: dict[str, Any]
    key: str
    path: str | None = None
    parent_pid: int | None = None  # a pool worker stops if the driver dies (see the executors)
    run_id: str = ""


def _refuse(obj: Any) -> Any:
    raise TypeError(f"a unit's keywords and result must be JSON data; got a {type(obj).__name__}")


def encode(obj: Any) -> Any:
    """``obj`` as JSON data: arrays and tuples as lists, NumPy scalars as Python numbers,
    non-finite floats as ``{"__float__": "inf"}`` (decoded back by :func:`decode`)."""
    return jsonable(obj, nonfinite=lambda x: {"__float__": repr(x)}, other=_refuse)


def decode(obj: Any) -> Any:
    """The inverse of :func:`encode` (lists stay lists)."""
    if isinstance(obj, dict):
        if obj.keys() == {"__float__"} and obj["__float__"] in ("inf", "-inf", "nan"):
            return float(obj["__float__"])
        return {k: decode(v) for k, v in obj.items()}
    if isinstance(obj, list):  # numbers and strings are themselves: only containers need a call
        return [decode(v) if type(v) is dict or type(v) is list else v for v in obj]
    return obj


def _dumps(obj: Any, sort: bool = False) -> str:
    """Compact strict JSON; a result keeps its keys' order (the analysis may iterate them)."""
    return json.dumps(obj, sort_keys=sort, separators=(",", ":"), allow_nan=False)


@functools.cache
def source_files(module: str) -> tuple[Path, ...]:
    """The source a unit's function can run: its module and every ``fuzzyrl`` module it
    imports, transitively (the engine, the learner, the kernels), with the data files (FCL,
    maps) beside them, sorted.  Package ``__init__`` files count, and ``fuzzyrl.envs`` imports
    every world, so in practice an edit anywhere below the CLI changes every key: the safe side
    (a unit is never reused over changed code); a change of keywords reruns only its units."""
    root = PACKAGE_ROOT.resolve()
    seen: set[str] = set()
    todo = [module]
    while todo:
        m = todo.pop()
        path = module_file(m, root)
        if m in seen or path is None:
            continue
        seen.add(m)
        parts = m.split(".")
        todo += [".".join(parts[:i]) for i in range(2, len(parts))]  # the packages it sits in
        todo += sorted(file_imports(path, root) - seen)
    files = {p for p in (module_file(m, root) for m in seen) if p is not None}
    files |= {d for folder in {f.parent for f in files} for d in folder.iterdir()
              if d.is_file() and d.suffix in (".fcl", ".fll", ".txt", ".json", ".toml")}  # fmt: skip
    return tuple(sorted(files))


@functools.cache
def _source_digest(module: str) -> str:
    """A digest of :func:`source_files`: an edit to any of them changes the keys of the units
    (read once per process: a run's units are keyed by the code it started with)."""
    root = PACKAGE_ROOT.resolve()
    h = hashlib.sha256()
    for f in source_files(module):
        h.update(str(f.relative_to(root)).encode() + b"\0" + f.read_bytes() + b"\0")
    return h.hexdigest()


def unit_key(reproduction: str, unit: Unit) -> str:
    """The hash a unit is stored and reused under."""
    from fuzzyrl import __version__

    fn = unit.fn
    doc = {"reproduction": reproduction, "function": f"{fn.__module__}:{fn.__qualname__}",
           "kwargs": encode(unit.kwargs), "format": UNIT_FORMAT, "version": __version__,
           "source": _source_digest(fn.__module__)}  # fmt: skip
    return hashlib.sha256(_dumps(doc, sort=True).encode()).hexdigest()[:32]


def _document(task: UnitTask, result: Any) -> dict[str, Any]:
    text = _dumps(result)
    return {"format": UNIT_FORMAT, "key": task.key, "function": f"{task.module}:{task.function}",
            "kwargs": task.kwargs, "digest": hashlib.sha256(text.encode()).hexdigest(), "result": result}  # fmt: skip


def write_unit(path: str | Path, doc: dict[str, Any]) -> None:
    atomic_write_bytes(path, (_dumps(doc) + "\n").encode())


def run_unit(task: UnitTask, progress: Any = None) -> dict[str, Any]:
    """Run one unit (in any process) and, given a path, store it; returns the stored document."""
    fn = getattr(importlib.import_module(task.module), task.function)
    doc = _document(task, encode(fn(**decode(task.kwargs))))
    if task.path is not None:
        write_unit(task.path, doc)
    return doc


def read_unit(path: Path, key: str, expect: Sequence[str] = ()) -> Any:
    """The decoded result stored at ``path`` for ``key``; SaveFileError if the file is damaged,
    holds another key, or lacks the declared keys.  A missing file is FileNotFoundError."""
    doc = parse_json(read_regular_file(path, MAX_UNIT_BYTES, "unit result"), str(path))
    if not isinstance(doc, dict) or doc.get("format") != UNIT_FORMAT:
        raise SaveFileError(f"{path}: not a unit result of format {UNIT_FORMAT}")
    if doc.get("key") != key:
        raise SaveFileError(f"{path}: holds key {doc.get('key')!r}, not {key!r}")
    if "result" not in doc or doc.get("digest") != hashlib.sha256(_dumps(doc["result"]).encode()).hexdigest():
        raise SaveFileError(f"{path}: the result does not match its digest")
    result = doc["result"]
    missing = [k for k in expect if not isinstance(result, dict) or k not in result]
    if missing:
        raise SaveFileError(f"{path}: the result lacks {missing}")
    return decode(result)


@dataclass
class UnitBook:
    """The units of one reproduction run: where they are stored, which are reused, counts."""

    name: str
    folder: Path
    budget: str = "quick"
    resume: bool = False
    executor: Any = None  # a fuzzyrl.experiments.executors executor; None: this process
    keys: list[str] = field(default_factory=list)
    reused: int = 0
    ran: int = 0

    def run(self, units: Sequence[Unit], track: Callable[[list[Any], str], Any] | None = None,
            label: str = "units") -> list[Any]:  # fmt: skip
        """Every unit's decoded result, in order: stored ones reused (with ``resume``), the
        others run on the executor (or here) and stored as each finishes."""
        store = self.folder / UNITS
        tasks: list[UnitTask] = []
        out: list[Any] = [None] * len(units)
        todo: list[int] = []
        for i, u in enumerate(units):
            key = unit_key(self.name, u)
            self.keys.append(key)
            path = store / f"{key}.json"
            if self.resume and (path.exists() or path.is_symlink()):
                try:
                    out[i] = read_unit(path, key, u.expect)
                    self.reused += 1
                    continue
                except (OSError, SaveFileError) as exc:
                    print(f"fuzzyrl reproduce {self.name}: stored unit {key} is damaged, running it again: {exc}",
                          file=sys.stderr, flush=True)  # fmt: skip
            todo.append(i)
            tasks.append(UnitTask(u.fn.__module__, u.fn.__qualname__, encode(u.kwargs), key, str(path),
                                  run_id=f"{self.name}/{key}"))  # fmt: skip
        self.write_manifest()
        if tasks:
            store.mkdir(parents=True, exist_ok=True)
            if self.executor is None:
                items = track(tasks, label) if track is not None else tasks
                docs = [run_unit(t) for t in items]
            else:
                docs = self.executor.run(tasks, call=run_unit)
            for i, t, doc in zip(todo, tasks, docs, strict=True):
                write_unit(t.path or "", doc)  # a worker on another node wrote to its own disk
                out[i] = decode(doc["result"])
            self.ran += len(tasks)
        return out

    def write_manifest(self) -> None:
        from fuzzyrl.persistence import store

        store.write_json(self.folder / MANIFEST, {"reproduction": self.name, "budget": self.budget,
                                                   "format": UNIT_FORMAT, "keys": self.keys})  # fmt: skip


def read_manifest(folder: Path) -> dict[str, Any] | None:
    """``folder``'s checked ``units.json`` (reproduction, budget, keys); None if missing or damaged."""
    try:
        doc = parse_json(read_regular_file(folder / MANIFEST, MAX_UNIT_BYTES, "manifest"), str(folder / MANIFEST))
    except (OSError, SaveFileError):
        return None
    if not isinstance(doc, dict) or not isinstance(doc.get("reproduction"), str) or not isinstance(
            doc.get("budget"), str):  # fmt: skip
        return None
    keys = doc.get("keys")
    if not isinstance(keys, list) or not all(isinstance(k, str) and k.isalnum() for k in keys):
        return None
    return doc


def units_done(folder: Path) -> tuple[int, int] | None:
    """(stored, declared) units of the run in ``folder``; None without a readable manifest."""
    doc = read_manifest(folder)
    if doc is None:
        return None
    keys = set(doc["keys"])
    return sum(1 for k in keys if (folder / UNITS / f"{k}.json").is_file()), len(keys)
