"""Checkpoints of a run: the learner, the env and every generator, written atomically.

A checkpoint is a folder ``checkpoints/ckpt-<timesteps>/`` holding

* ``agent.zip`` — the agent's save file (Q-table, visit counts, step counter, so every
  schedule resumes where it was, the generator's state and the position inside ``learn()``)
  *without* the episode history;
* ``state.json`` — the env's state (see :func:`env_state`) and the committed lengths of the
  run's append-only logs.

The history lives in two append-only logs next to the checkpoints (:class:`RunLog`):
``episodes.bin`` (each finished episode's return and length, 16 bytes) and ``metrics.jsonl``
(one metric row per line).  A checkpoint appends what is new, syncs the logs, then records
their lengths and running CRC-32 checksums, so each checkpoint costs O(agent), not O(run so far), and total checkpoint
I/O grows linearly with the run's length.  On resume the logs are read up to the committed
lengths and cut there (a killed writer may have appended more).

A checkpoint is written into a temporary folder and renamed into place, so a ``kill -9`` at
any moment leaves the previous checkpoints intact and never a half-written one.
:func:`resume` takes the newest checkpoint that loads; when the newest is truncated or
damaged it says so and falls back to the previous one.  Older ones are pruned after a new
one is in place (:data:`KEEP` remain).

The env's state is taken from public attributes: the unwrapped env's ``np_random`` generator
state, its ``s`` (the tabular worlds' current state) and ``lastaction``, and every
``TimeLimit``'s ``_elapsed_steps``.  An env that offers ``get_state() -> dict`` and
``set_state(dict)`` on its unwrapped object is snapshotted through those instead.  Any other
Gymnasium env is checkpointed between episodes only, through its generator
(:mod:`fuzzyrl.persistence.gym_checkpoint`).  A
checkpoint is untrusted input on resume: every value is checked against the env's spaces
(:mod:`fuzzyrl.persistence.loadcheck`) and anything wrong is a SaveFileError.
"""

from __future__ import annotations

import contextlib
import json
import os
import shutil
import struct
import tempfile
import zlib
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from fuzzyrl.errors import ConfigError, FuzzyRLError, SaveFileError
from fuzzyrl.persistence import gym_checkpoint, store
from fuzzyrl.persistence.loadcheck import MAX_COUNT, Loaded
from fuzzyrl.persistence.safefs import open_nofollow
from fuzzyrl.persistence.savefile import DEFAULT_LIMITS, LoadLimits, parse_json

PREFIX = "ckpt-"
KEEP = 2
EPISODES = "episodes.bin"
METRICS = "metrics.jsonl"
_RECORD = struct.Struct("<dq")  # an episode: return (float64), length (int64)


def _time_limits(env: Any) -> list[Any]:
    from gymnasium.wrappers import TimeLimit

    out = []
    e = env
    while e is not None:
        if isinstance(e, TimeLimit):
            out.append(e)
        e = getattr(e, "env", None)
    return out


def env_state(env: Any) -> dict[str, Any]:
    """The state of ``env`` as JSON-ready data (see the module docstring)."""
    u = env.unwrapped
    state: dict[str, Any] = {
        "np_random": u.np_random.bit_generator.state,
        "elapsed_steps": [
            int(t._elapsed_steps) if t._elapsed_steps is not None else None
            for t in _time_limits(env)
        ],
    }
    if hasattr(u, "get_state") and hasattr(u, "set_state"):
        state["custom"] = u.get_state()
    elif hasattr(u, "s"):
        last = getattr(u, "lastaction", None)
        state["s"] = int(u.s)
        state["lastaction"] = None if last is None else int(last)
    elif gym_checkpoint.needs_episode_start(env):  # between episodes only: the reset is repeated
        state.update(gym_checkpoint.episode_state(env))
    else:
        raise ConfigError(
            f"cannot checkpoint env {type(u).__name__}: it has no 's' attribute and no "
            "get_state()/set_state(); add those to checkpoint it"
        )
    return store.jsonable(state)


def restore_env_state(env: Any, state: Any, where: str | Path = "checkpoint") -> None:
    """Put ``env`` in the state :func:`env_state` recorded (resetting it first, so wrappers
    that insist on a reset before a step are satisfied).  Every value is checked against the
    env first; anything wrong is a SaveFileError naming ``where`` and the entry."""
    chk = Loaded(where)
    state = chk.table("env", state)
    env.reset(seed=0)
    u = env.unwrapped
    gen = chk.generator(chk.entry(state, "np_random", "env."), "env.np_random")
    elapsed = chk.entry(state, "elapsed_steps", "env.")
    limits = _time_limits(env)
    if not isinstance(elapsed, list) or len(limits) != len(elapsed):
        raise chk.fail(
            f"'env.elapsed_steps' = {elapsed!r:.60} does not fit the env's {len(limits)} TimeLimit wrapper(s)"
        )
    steps = [chk.integer(f"env.elapsed_steps[{i}]", n) for i, n in enumerate(elapsed)]  # reset: never None
    if "episode_start" in state:
        gym_checkpoint.restore_episode_state(env, state, chk)
        if store.jsonable(u.np_random.bit_generator.state) != store.jsonable(gen.bit_generator.state):
            raise chk.fail("repeating the env's reset does not give the generator state the checkpoint holds")
        return
    if "custom" in state:
        if not hasattr(u, "set_state"):
            raise chk.fail(f"the checkpoint holds a custom env state; {type(u).__name__} has no set_state()")
        try:
            u.set_state(state["custom"])
        except (FuzzyRLError, KeyError, TypeError, ValueError, IndexError, AttributeError, OverflowError) as exc:
            why = str(exc) if isinstance(exc, SaveFileError) else f"{type(exc).__name__}: {exc}"
            raise chk.fail(f"the env refuses the saved state: {why}") from None
    else:
        n_s = _space_size(u.observation_space, "observation")
        n_a = _space_size(u.action_space, "action")
        s = chk.index("env.s", chk.entry(state, "s", "env."), n_s)
        last = chk.index("env.lastaction", chk.entry(state, "lastaction", "env."), n_a, none=True)
        u.s, u.lastaction = s, last
    try:
        u.np_random.bit_generator.state = gen.bit_generator.state
    except (TypeError, ValueError) as exc:
        raise chk.fail(f"'env.np_random' does not fit the env's generator ({exc})") from None
    for lim, n in zip(limits, steps, strict=True):
        lim._elapsed_steps = n


def _space_size(space: Any, what: str) -> int:
    n = getattr(space, "n", None)
    if n is None:
        raise ConfigError(f"cannot checkpoint an env whose {what} space {space} is not Discrete without get_state()")
    return int(n)


# --------------------------------------------------------------------------- the logs
class RunLog:
    """The append-only episode and metric logs of one run folder (see the module docstring).

    A checkpoint commits each log's length and running CRC-32 (updated with the appended
    bytes only), so a resume detects a log that was cut or altered."""

    _KEYS = ("episodes", "episodes_crc", "rows", "rows_bytes", "rows_crc")

    def __init__(self, folder: Path) -> None:
        self.root = Path(folder) / "checkpoints"
        self.state = dict.fromkeys(self._KEYS, 0)

    def committed(self) -> dict[str, int]:
        """The lengths and checksums a checkpoint records."""
        return dict(self.state)

    def start(self, committed: dict[str, int] | None = None) -> None:
        """Cut the logs to ``committed`` (nothing: empty logs) before appending again."""
        c = dict.fromkeys(self._KEYS, 0) if committed is None else dict(committed)
        self.root.mkdir(parents=True, exist_ok=True)
        for name, size in ((EPISODES, c["episodes"] * _RECORD.size), (METRICS, c["rows_bytes"])):
            fd = open_nofollow(self.root / name, os.O_WRONLY | os.O_CREAT)
            try:
                os.ftruncate(fd, size)
                os.fsync(fd)
            finally:
                os.close(fd)
        self.state = c

    def append(self, agent: Any, rows: list[dict[str, Any]]) -> None:
        """Append the episodes and rows not yet logged, and sync both files."""
        self.root.mkdir(parents=True, exist_ok=True)
        st = self.state
        returns, lengths = agent.episode_returns, agent.episode_lengths
        new = b"".join(_RECORD.pack(float(r), int(n)) for r, n in
                       zip(returns[st["episodes"]:], lengths[st["episodes"]:], strict=True))  # fmt: skip
        lines = b"".join(
            (json.dumps(store.jsonable(row), allow_nan=False) + "\n").encode() for row in rows[st["rows"]:]
        )
        for name, data in ((EPISODES, new), (METRICS, lines)):
            with os.fdopen(open_nofollow(self.root / name, os.O_WRONLY | os.O_CREAT | os.O_APPEND), "ab") as fh:
                fh.write(data)
                fh.flush()
                os.fsync(fh.fileno())
        st["episodes"], st["episodes_crc"] = len(returns), zlib.crc32(new, st["episodes_crc"])
        st["rows"], st["rows_bytes"] = len(rows), st["rows_bytes"] + len(lines)
        st["rows_crc"] = zlib.crc32(lines, st["rows_crc"])

    def read(self, committed: Any, chk: Loaded) -> tuple[list[float], list[int], list[dict[str, Any]]]:
        """The committed episodes and rows; a log shorter than committed or whose checksum
        differs is a SaveFileError."""
        c = chk.table("log", committed, set(self._KEYS))
        n = {k: chk.integer(f"log.{k}", c[k], 0, MAX_COUNT) for k in self._KEYS}
        raw = self._head(EPISODES, n["episodes"] * _RECORD.size, n["episodes_crc"], chk)
        records = np.frombuffer(raw, dtype=np.dtype([("r", "<f8"), ("n", "<i8")]))
        chk.finite("episodes.bin (returns)", records["r"])
        chk.counts("episodes.bin (lengths)", records["n"])
        lines = self._head(METRICS, n["rows_bytes"], n["rows_crc"], chk).splitlines()
        if len(lines) != n["rows"]:
            raise chk.fail(f"{METRICS} holds {len(lines)} rows in its committed bytes; expected {n['rows']}")
        rows = [chk.table(f"{METRICS} line {i + 1}", parse_json(line, f"{METRICS} line {i + 1}"))
                for i, line in enumerate(lines)]  # fmt: skip
        return records["r"].tolist(), records["n"].tolist(), rows

    def _head(self, name: str, size: int, crc: int, chk: Loaded) -> bytes:
        path = self.root / name
        have = path.stat().st_size if path.is_file() else 0
        if have < size:
            raise chk.fail(f"the log {name} holds {have:,} bytes, fewer than the {size:,} committed")
        if size > chk.limits.total_bytes:
            raise chk.fail(f"the log {name} is {size:,} bytes, over the limit of {chk.limits.total_bytes:,}")
        with open(path, "rb") as fh:
            data = fh.read(size)
        if zlib.crc32(data) != crc:
            raise chk.fail(f"the log {name} does not match the checksum the checkpoint committed")
        return data


# --------------------------------------------------------------------------- checkpoints
@dataclass
class Checkpoint:
    """A checkpoint found on disk."""

    path: Path
    timesteps: int
    state: dict[str, Any]

    @property
    def agent_path(self) -> Path:
        return self.path / "agent.zip"


@contextlib.contextmanager
def _without_history(agent: Any) -> Iterator[None]:
    """The agent with empty episode lists (its history is in the log) while it is saved."""
    returns, lengths = agent.episode_returns, agent.episode_lengths
    agent.episode_returns, agent.episode_lengths = [], []
    try:
        yield
    finally:
        agent.episode_returns, agent.episode_lengths = returns, lengths


def save(folder: Path, agent: Any, env: Any, log: RunLog, rows: list[dict[str, Any]]) -> Path:
    """Append the new episodes and ``rows`` to ``log``, then write a checkpoint of ``agent``
    and ``env`` under ``folder/checkpoints``; returns its path.  Older checkpoints beyond
    :data:`KEEP` go."""
    root = folder / "checkpoints"
    root.mkdir(parents=True, exist_ok=True)
    log.append(agent, rows)
    name = f"{PREFIX}{agent.num_timesteps:012d}"
    final = root / name
    tmp = Path(tempfile.mkdtemp(prefix=f".tmp-{name}-{os.getpid()}-", dir=root))  # a fresh, unique folder
    with _without_history(agent):
        agent.save(tmp / "agent.zip")
    state = {"timesteps": agent.num_timesteps, "env": env_state(env), "log": log.committed()}
    store.write_json(tmp / "state.json", state)
    _fsync_dir(tmp)
    if final.exists():  # the same step again (a resumed run re-reaching it): replace
        old = Path(tempfile.mkdtemp(prefix=f".old-{name}-{os.getpid()}-", dir=root))
        os.replace(final, old)  # renames the old checkpoint (or a link planted there) over the empty folder
        os.replace(tmp, final)
        shutil.rmtree(old, ignore_errors=True)
    else:
        os.replace(tmp, final)
    _fsync_dir(root)
    _prune(root)
    return final


def _fsync_dir(path: Path) -> None:
    fd = os.open(path, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


def _complete(root: Path) -> list[Path]:
    if not root.is_dir():
        return []
    return sorted(p for p in root.iterdir() if p.is_dir() and p.name.startswith(PREFIX))


def _prune(root: Path) -> None:
    for p in _complete(root)[:-KEEP]:
        shutil.rmtree(p, ignore_errors=True)
    for p in root.iterdir():
        if p.name.startswith((".tmp-", ".old-")) and f"-{os.getpid()}-" not in p.name:
            if p.is_symlink():
                p.unlink()
            else:
                shutil.rmtree(p, ignore_errors=True)


def _read_state(path: Path, limits: LoadLimits) -> dict[str, Any]:
    """A checkpoint's ``state.json``, checked (SaveFileError when missing or malformed)."""
    where = path / "state.json"
    chk = Loaded(where, limits)
    try:
        size = where.stat().st_size
        if size > limits.member_bytes:
            raise chk.fail(f"is {size:,} bytes, over the limit of {limits.member_bytes:,} (LoadLimits.member_bytes)")
        raw = where.read_bytes()
    except OSError as exc:
        raise chk.fail(f"cannot be read ({exc.strerror or exc})") from None
    state = chk.table("state.json", parse_json(raw, str(where), limits))
    chk.integer("timesteps", chk.entry(state, "timesteps"), 0, MAX_COUNT)
    if not (path / "agent.zip").is_file():
        raise chk.fail("the checkpoint has no agent.zip")
    return state


def latest(folder: Path) -> Checkpoint | None:
    """The newest checkpoint under ``folder/checkpoints`` whose state reads back, or ``None``."""
    for path in reversed(_complete(folder / "checkpoints")):
        try:
            state = _read_state(path, DEFAULT_LIMITS)
        except SaveFileError:
            continue
        return Checkpoint(path, int(state["timesteps"]), state)
    return None


@dataclass
class Resumed:
    """What :func:`resume` hands back: the agent, the metric rows and the checkpoint used."""

    agent: Any
    rows: list[dict[str, Any]]
    checkpoint: Checkpoint


def resume(
    folder: Path,
    env: Any,
    load: Callable[[Path], Any],
    log: RunLog,
    say: Callable[[str], None] = print,
    limits: LoadLimits | None = None,
) -> Resumed | None:
    """Load the newest usable checkpoint of ``folder`` (``load(agent_zip)`` builds the agent
    on ``env``), put ``env`` back in its state and cut ``log`` to its committed lengths.
    A checkpoint that cannot be used (truncated, damaged, tampered) is reported through
    ``say`` and the previous one is tried.  ``None`` when there is no checkpoint; a
    SaveFileError when none of them can be used."""
    lim = DEFAULT_LIMITS if limits is None else limits
    found = list(reversed(_complete(folder / "checkpoints")))
    errors = []
    for path in found:
        try:
            state = _read_state(path, lim)
            chk = Loaded(path / "state.json", lim)
            agent = load(path / "agent.zip")
            restore_env_state(env, chk.entry(state, "env"), path / "state.json")
            returns, lengths, rows = log.read(chk.entry(state, "log"), chk)
            if agent.num_timesteps != state["timesteps"] or agent.episode_returns:
                raise chk.fail("the checkpoint's agent does not match its state.json")
        except SaveFileError as exc:
            errors.append(str(exc))
            later = "; trying the previous one" if path != found[-1] else ""
            say(f"checkpoint {path.name} cannot be used ({exc}){later}")
            continue
        agent.episode_returns, agent.episode_lengths = returns, lengths
        log.start(state["log"])
        return Resumed(agent, rows, Checkpoint(path, int(state["timesteps"]), state))
    if found:
        raise SaveFileError(f"{folder}: no checkpoint can be used ({errors[0]}); start over with --force")
    return None


def remove_all(folder: Path) -> None:
    """Delete the checkpoints (and logs) of a finished run."""
    shutil.rmtree(folder / "checkpoints", ignore_errors=True)
