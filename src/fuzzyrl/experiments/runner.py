"""One run: (config, seed) → a trained agent, its metric rows and a summary, crash-safe.

The loop (:func:`run_task`) trains in chunks with repeated ``agent.learn(chunk)`` (``learn``
continues exactly where it stopped, on the compiled path too).  A chunk ends at the next
multiple of ``budget.checkpoint_every``, of ``eval.every`` or at the budget.  After each
chunk it appends a metric row

    timesteps, episodes, mean_return_last_k, mean_length_last_k, eval_return

(``eval_return``: the greedy policy's mean return over ``eval.episodes`` episodes on a
separate env, reseeded from the run seed and the step count, so evaluation never touches
the learner's or the training env's generators; empty where no evaluation was due), and at
checkpoint boundaries writes a checkpoint (:mod:`fuzzyrl.persistence.checkpoint`).

A resumed run loads the newest complete checkpoint and continues; its final Q-table and
``metrics.csv`` are byte-identical to an uninterrupted run's.  ``summary.json`` is written
last: its presence marks the run finished.

Numbers are checked before anything is written: a NaN or infinite episode return or metric,
or a learned array (Q-table, weights) holding one, stops the run after the chunk with a
:class:`~fuzzyrl.errors.NonFiniteError` naming the step and the source (one
``np.isfinite`` over each array per chunk, not per step), so the last checkpoint on disk
stays loadable.  The fuzzy reward wrapper stops it earlier, at the step itself.

The env and the learner are built by :mod:`fuzzyrl.experiments.build`; the loop drives any
learner through the learner contract (:mod:`fuzzyrl.agents.contract`): ``learn`` in chunks,
``predict`` for evaluation, ``save``/``load`` for checkpoints.
"""

from __future__ import annotations

import hashlib
import math
import os
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from fuzzyrl.errors import NonFiniteError, SaveFileError
from fuzzyrl.experiments.build import build_agent, build_env, learn_options
from fuzzyrl.experiments.config import ExperimentConfig
from fuzzyrl.persistence import checkpoint, store
from fuzzyrl.persistence.gym_checkpoint import at_episode_start

Progress = Callable[[str, int], None]
SUMMARY = "summary.json"
METRICS_CSV = "metrics.csv"
METRICS_PARQUET = "metrics.parquet"
AGENT = "agent.zip"
UNLIMITED = 2**62


def log_line(run_id: str, message: str, quiet: bool = False) -> None:
    """One log line on stderr naming the run: ``fuzzyrl [RUN] message``."""
    if not quiet:
        print(f"fuzzyrl [{run_id}] {message}", file=sys.stderr, flush=True)


# --------------------------------------------------------------------------- metrics
def eval_seed(seed: int, timesteps: int) -> int:
    """The seed of the evaluation at ``timesteps`` of run ``seed`` (independent streams)."""
    return int(np.random.SeedSequence([seed, 0xE7A1, timesteps]).generate_state(1)[0])


def evaluate(agent: Any, env: Any, episodes: int, max_steps: int, seed: int) -> float:
    """Mean return of the greedy policy (lowest index among ties) over ``episodes``."""
    total = 0.0
    for i in range(episodes):
        obs, _ = env.reset(seed=seed if i == 0 else None)
        for _ in range(max_steps):
            action, _ = agent.predict(obs, deterministic=True)
            obs, r, term, trunc, _ = env.step(action)
            total += float(r)
            if term or trunc:
                break
    return total / episodes


def _mean_last(values: list[Any], k: int) -> float | None:
    return float(np.mean(values[-k:])) if values else None


def metrics_row(agent: Any, cfg: ExperimentConfig, eval_return: float | None) -> dict[str, Any]:
    """The metric row after a chunk (``None`` where a value does not exist yet)."""
    k = cfg.metrics.window
    row: dict[str, Any] = {"timesteps": agent.num_timesteps, "episodes": len(agent.episode_returns)}
    values = {
        "mean_return_last_k": _mean_last(agent.episode_returns, k),
        "mean_length_last_k": _mean_last(agent.episode_lengths, k),
        "eval_return": eval_return,
    }
    for name in cfg.metrics.record:
        row[name] = values[name]
    return row


def rows_to_columns(rows: list[dict[str, Any]]) -> dict[str, list[Any]]:
    """Metric rows → columns (CSV/Parquet shape)."""
    names = list(rows[0]) if rows else ["timesteps", "episodes"]
    return {n: [r.get(n) for r in rows] for n in names}


# --------------------------------------------------------------------------- the loop
@dataclass
class RunTask:
    """One (config, seed) run and where it writes.  ``config`` is the checked config itself
    (pickled to a worker process or a Ray task as it is; never re-read or re-checked)."""

    config: ExperimentConfig
    seed: int
    folder: str
    run_id: str
    resume: bool = False
    quiet: bool = False
    parent_pid: int | None = None  # a pool worker stops if this process (the driver) dies


class _Budget:
    def __init__(self, cfg: ExperimentConfig) -> None:
        b = cfg.budget
        self.steps: int | None = b.steps
        self.episodes: int | None = b.episodes
        self.every: int = b.checkpoint_every
        self.eval_every: int = cfg.eval.every

    def done(self, agent: Any) -> bool:
        return (self.steps is not None and agent.num_timesteps >= self.steps) or (
            self.episodes is not None and len(agent.episode_returns) >= self.episodes
        )

    def next_boundary(self, t: int) -> int:
        cands = [(t // self.every + 1) * self.every] if self.every > 0 else [UNLIMITED]
        if self.eval_every > 0:
            cands.append((t // self.eval_every + 1) * self.eval_every)
        if self.steps is not None:
            cands.append(self.steps)
        return min(cands)

    def episodes_left(self, agent: Any) -> int | None:
        return None if self.episodes is None else self.episodes - len(agent.episode_returns)


def run_task(task: RunTask, progress: Progress | None = None) -> dict[str, Any]:
    """Run (or resume, or just collect a finished) run; returns the payload the executors
    hand back: ``{"run_id", "seed", "summary", "files": {name: bytes}}``."""
    folder = Path(task.folder)
    if task.resume and (folder / SUMMARY).is_file():
        log_line(task.run_id, "already finished; nothing to resume", task.quiet)
        return collect(task)
    cfg = task.config
    if task.resume:
        _remove_stale_temporaries(folder)
    start = time.perf_counter()
    env, eval_env = build_env(cfg), build_env(cfg, with_reward=False)
    env.reset(seed=0)
    checkpoint.env_state(env)  # fail now, not at the first checkpoint, if it cannot be saved
    log = checkpoint.RunLog(folder)
    agent = build_agent(cfg, env, task.seed)  # the fresh run, or the parameters a checkpoint must have
    ck = None
    if task.resume:
        ck = checkpoint.resume(
            folder, env, _checkpoint_loader(agent, env, task.seed), log, lambda m: log_line(task.run_id, m, task.quiet)
        )
    if ck is not None:
        agent, rows = ck.agent, ck.rows
        log_line(task.run_id, f"resumed from the checkpoint at step {ck.checkpoint.timesteps:,}", task.quiet)
    else:
        if folder.is_dir():
            log.start()
        rows = []
        log_line(task.run_id, "started", task.quiet)
    resumed_at = None if ck is None else ck.checkpoint.timesteps
    budget = _Budget(cfg)
    if hasattr(env, "reward_fn") and isinstance(getattr(env, "steps", None), int):
        env.steps = agent.num_timesteps  # the fuzzy reward's errors name the run's step
    path_kw = learn_options(agent, cfg)
    events = _event_writer(cfg, folder, resumed_at)
    try:
        _learn_loop(task, cfg, agent, env, eval_env, log, rows, budget, path_kw, events, progress)
    finally:
        if events is not None:
            events.close()
    _finish(task, cfg, agent, rows, time.perf_counter() - start, resumed_at)
    env.close()
    eval_env.close()
    return collect(task)


def _event_writer(cfg: ExperimentConfig, folder: Path, resumed_at: int | None) -> Any:
    """The TensorBoard event file of a run with ``metrics.tensorboard`` (``None`` without);
    a resumed one drops what the killed session wrote past the checkpoint."""
    if not cfg.metrics.tensorboard:
        return None
    from fuzzyrl.training.tensorboard import FOLDER, EventWriter

    return EventWriter(folder / FOLDER, None if resumed_at is None else resumed_at + 1)


def _learn_loop(
    task: RunTask, cfg: ExperimentConfig, agent: Any, env: Any, eval_env: Any, log: Any, rows: list[dict[str, Any]],
    budget: _Budget, path_kw: dict[str, Any], events: Any, progress: Progress | None,
) -> None:  # fmt: skip
    """Learn chunk by chunk to the budget: a metric row after each chunk (evaluated when
    due), a checkpoint every ``checkpoint_every`` steps (none when 0) and at the end.  An env
    that can only be saved between episodes (:mod:`fuzzyrl.persistence.gym_checkpoint`) has
    its checkpoint when the episode in progress ends: the chunk after a due checkpoint also
    stops there (no metric row), the same in a resumed run as in an uninterrupted one."""
    pending = False  # a checkpoint is due, waiting for the episode to end
    while not budget.done(agent):
        t0, n_episodes = agent.num_timesteps, len(agent.episode_returns)
        target = budget.next_boundary(t0)
        episodes_left = budget.episodes_left(agent)
        if pending:
            episodes_left = 1 if episodes_left is None else min(episodes_left, 1)
        agent.learn(total_timesteps=target - t0, total_episodes=episodes_left, **path_kw)
        t = agent.num_timesteps
        check_finite(agent, t0, n_episodes, _reward_source(cfg))
        finished = budget.done(agent)
        if pending and not finished and t != target:  # the episode ended before the boundary: the checkpoint
            checkpoint.save(Path(task.folder), agent, env, log, rows)
            pending = False
            _report(task, progress, t - t0)
            continue
        due = finished or (budget.eval_every > 0 and t % budget.eval_every == 0)
        ev = None
        if due and "eval_return" in cfg.metrics.record:
            ev = evaluate(
                agent,
                eval_env,
                cfg.eval.episodes,
                cfg.eval.max_steps,
                eval_seed(task.seed, t),
            )
        rows.append(metrics_row(agent, cfg, ev))
        _check_row(rows[-1], t)
        if events is not None:
            events.scalars(t, {f"fuzzyrl/{k}": v for k, v in rows[-1].items() if k != "timesteps"})
        if budget.every > 0 and (pending or finished or t % budget.every == 0):
            pending = not at_episode_start(env)
            if not pending:
                checkpoint.save(Path(task.folder), agent, env, log, rows)
        _report(task, progress, t - t0)


def _report(task: RunTask, progress: Progress | None, steps: int) -> None:
    """Report ``steps`` more to ``progress``; stop when the driver died."""
    if progress is not None:
        progress(task.run_id, steps)
    if task.parent_pid is not None and os.getppid() != task.parent_pid:
        os._exit(1)  # the driver died (e.g. kill -9): stop, the checkpoint is on disk


def held_arrays(agent: Any) -> list[tuple[str, np.ndarray]]:
    """Every (non-object) array a learner holds, by attribute name: its own attributes, lists
    of arrays and the arrays of objects it holds (such as a multiple-models block), two
    levels deep; the env is not part of it."""
    found: list[tuple[str, np.ndarray]] = []

    def add(name: str, value: Any, depth: int) -> None:
        if isinstance(value, np.ndarray) and value.dtype != object:
            found.append((name, value))
        elif depth < 2 and isinstance(value, list | tuple):
            for i, v in enumerate(value):
                add(f"{name}[{i}]", v, depth + 1)
        elif depth < 2 and hasattr(value, "__dict__") and not callable(value) and not hasattr(value, "step"):
            for key, v in sorted(vars(value).items()):
                add(f"{name}.{key}", v, depth + 1)

    for key, value in sorted(vars(agent).items()):
        if key != "env":
            add(key, value, 0)
    return found


def _reward_source(cfg: ExperimentConfig) -> str:
    r = cfg.reward
    if r.kind == "fuzzy":
        return (f"the env's reward and the fuzzy reward {Path(str(r.fcl)).name!r} "
                f"(mode {r.mode}, weight {r.weight:g})")
    return f"the rewards of {cfg.env.id}"


def check_finite(agent: Any, t0: int, n_episodes: int = 0, source: str = "the rewards") -> None:
    """Refuse a chunk (steps ``t0``..now) after which an episode return or a learned array
    is NaN or infinite: a NonFiniteError naming the steps, the episode or the array, and
    ``source`` (where the rewards came from)."""
    t = agent.num_timesteps
    returns = np.asarray(agent.episode_returns[n_episodes:], dtype=np.float64)
    if returns.size and not np.isfinite(returns).all():
        i = int(np.flatnonzero(~np.isfinite(returns))[0])
        raise NonFiniteError(
            f"steps {t0:,}..{t:,}: episode {n_episodes + i + 1:,} returned {returns[i]}: "
            f"the sum of {source} overflowed the float range"
        )
    for name, arr in held_arrays(agent):
        if arr.dtype.kind in "fc" and not np.isfinite(arr).all():
            idx = np.unravel_index(int(np.flatnonzero(~np.isfinite(arr))[0]), arr.shape)
            raise NonFiniteError(
                f"steps {t0:,}..{t:,}: the agent's {name}{list(map(int, idx))} is {arr[idx]}: "
                f"its updates from {source} overflowed the float range"
            )


def _check_row(row: dict[str, Any], t: int) -> None:
    for name, value in row.items():
        if isinstance(value, float) and not math.isfinite(value):
            raise NonFiniteError(f"step {t:,}: the metric {name} is {value}")


def _checkpoint_loader(fresh: Any, env: Any, seed: int) -> Callable[[Path], Any]:
    """Load a checkpoint's agent, refusing one whose parameters or seed are not those of
    ``fresh``, the run's agent built from its config (a tampered checkpoint could otherwise
    ask for any amount of work per step)."""
    cls: Any = type(fresh)
    expected = store.jsonable(fresh.get_parameters())

    def load(path: Path) -> Any:
        agent = cls.load(path, env=env)
        if store.jsonable(agent.get_parameters()) != expected or agent.seeds.entropy != seed:
            raise SaveFileError(f"{path}: the agent's parameters or seed are not those of this run's config")
        return agent

    return load


def _remove_stale_temporaries(folder: Path) -> None:
    """Delete temporary files a killed writer left behind (never a finished file)."""
    if folder.is_dir():
        for p in folder.glob(".*.tmp"):
            p.unlink(missing_ok=True)


def q_digest(q_table: np.ndarray) -> str:
    """SHA-256 of the Q-table's bytes (equal digests: bit-identical tables)."""
    return hashlib.sha256(np.ascontiguousarray(q_table, dtype=np.float64).tobytes()).hexdigest()


def state_digest(agent: Any) -> str:
    """SHA-256 of what the agent learned: its Q-table (:func:`q_digest`), or for learners
    without one every array it holds, by attribute name (lists of arrays and the arrays of
    objects it holds, such as a multiple-models block, included)."""
    if isinstance(getattr(agent, "q_table", None), np.ndarray):
        return q_digest(agent.q_table)
    h = hashlib.sha256()
    for name, value in held_arrays(agent):
        h.update(f"{name}:{value.dtype}:{value.shape};".encode())
        h.update(np.ascontiguousarray(value).tobytes())
    return h.hexdigest()


def _summary(task: RunTask, agent: Any, rows: list[dict[str, Any]]) -> dict[str, Any]:
    final: dict[str, Any] = {}
    for name in rows[-1] if rows else []:
        vals = [r[name] for r in rows if r.get(name) is not None]
        final[name] = vals[-1] if vals else None
    evals = [r["eval_return"] for r in rows if r.get("eval_return") is not None]
    returns = agent.episode_returns
    return {
        "run_id": task.run_id,
        "seed": task.seed,
        "timesteps": agent.num_timesteps,
        "episodes": len(returns),
        "final": final,
        "best_eval_return": max(evals) if evals else None,
        "mean_episode_return": float(np.mean(returns)) if returns else None,
        "q_table_sha256": state_digest(agent),
    }


def _finish(
    task: RunTask,
    cfg: ExperimentConfig,
    agent: Any,
    rows: list[dict[str, Any]],
    elapsed: float,
    resumed_at: int | None,
) -> None:
    folder = Path(task.folder)
    columns = rows_to_columns(rows)
    store.write_bytes(folder / METRICS_CSV, store.csv_bytes(columns))
    store.write_parquet(folder / METRICS_PARQUET, columns)
    agent.save(folder / AGENT)
    store.write_json(
        folder / "episodes.json",
        {"returns": agent.episode_returns, "lengths": agent.episode_lengths},
    )
    store.write_json(
        folder / "run.json",
        {
            "run_id": task.run_id,
            "seed": task.seed,
            "elapsed_seconds_last_session": round(elapsed, 3),
            "resumed_at_timesteps": resumed_at,
            "finished_at": time.strftime("%Y-%m-%dT%H:%M:%S"),
        },
    )
    summary = _summary(task, agent, rows)
    store.write_json(folder / SUMMARY, summary)
    checkpoint.remove_all(folder)
    fin = summary["final"]
    shown = ", ".join(
        f"{k}={v:.4g}" for k, v in fin.items() if isinstance(v, float) and math.isfinite(v)
    )
    log_line(
        task.run_id,
        f"finished: {agent.num_timesteps:,} steps, "
        f"{len(agent.episode_returns):,} episodes; {shown}",
        task.quiet,
    )


_FILES = (METRICS_CSV, METRICS_PARQUET, AGENT, "episodes.json", "run.json", SUMMARY)


def collect(task: RunTask) -> dict[str, Any]:
    """The finished run's payload: its summary and the bytes of its result files."""
    from fuzzyrl.persistence.savefile import parse_json

    folder = Path(task.folder)
    files = {n: (folder / n).read_bytes() for n in _FILES if (folder / n).is_file()}
    for p in sorted(folder.glob("tensorboard/events.out.tfevents.*")):  # metrics.tensorboard
        files[f"tensorboard/{p.name}"] = p.read_bytes()
    summary = parse_json(files[SUMMARY], str(folder / SUMMARY))
    if not isinstance(summary, dict) or not isinstance(summary.get("final"), dict):
        raise SaveFileError(f"{folder / SUMMARY} is not a run summary; start over with --force")
    return {"run_id": task.run_id, "seed": task.seed, "summary": summary, "files": files}


def deliver(task: RunTask, payload: dict[str, Any]) -> None:
    """Write a payload's files into the task's folder (a no-op when a worker on this machine
    already wrote them; needed when it ran on another node)."""
    folder = Path(task.folder)
    names = [n for n in payload["files"] if n != SUMMARY] + [SUMMARY]  # summary last: the marker
    for name in names:
        data = payload["files"].get(name)
        path = folder / name
        if data is not None and (not path.is_file() or path.read_bytes() != data):
            store.write_bytes(path, data)
