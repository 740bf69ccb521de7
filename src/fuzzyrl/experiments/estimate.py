"""What a command will cost, estimated before anything starts: runs, steps and disk.

``fuzzyrl run`` / ``sweep`` print the estimate and refuse a config past :class:`WorkLimits`
(1,000 runs, 10⁹ steps of work — training steps, evaluation steps and planning updates —
and 10 GiB on disk by default; an episodes-only budget on a world without an episode step
limit has no bound and is refused too) unless ``--yes`` is given
(``limits=None`` in :func:`fuzzyrl.experiments.config.load_config`).  The run count (grid
points × seeds) is checked before the sweep or the seed list is expanded, so
``seeds.count = 10**8`` is refused at once instead of filling the memory.

The disk figure is an upper bound: per run the final agent file, the :data:`KEEP
<fuzzyrl.persistence.checkpoint.KEEP>` checkpoints (plus one being written), and for every
episode (at most one per step) and metric row the bytes of the logs, ``episodes.json``,
``metrics.csv`` and ``metrics.parquet``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from fuzzyrl.errors import ConfigError

#: bytes per episode over the log (16), episodes.json (~30) and the agent's final file (16)
EPISODE_BYTES = 64
#: bytes per metric row over metrics.jsonl, metrics.csv and metrics.parquet
ROW_BYTES = 400
#: bytes of a run's small files (summary.json, run.json, state.json, zip headers...)
RUN_OVERHEAD = 16_384


@dataclass(frozen=True)
class WorkLimits:
    """The most one command starts without ``--yes``."""

    runs: int = 1000
    steps: int = 10**9
    disk_bytes: int = 10 * 2**30


DEFAULT_WORK_LIMITS = WorkLimits()


@dataclass(frozen=True)
class Estimate:
    """Runs, total training environment steps (``None``: only an episode budget on a world
    with no episode step limit, no bound), an upper bound of the evaluation steps and of the
    planning updates (Dyna's ``n_planning`` per real step), and an upper bound of the bytes
    written.  :attr:`work` — steps, evaluation steps and planning updates — is what
    ``WorkLimits.steps`` bounds."""

    runs: int
    steps: int | None
    disk_bytes: int
    eval_steps: int = 0
    planning: int = 0
    #: why ``steps`` is ``None`` (the config key and the env that leave it unbounded)
    unbounded: str = ""
    #: whether the planning is value-iteration sweeps of a model (else Dyna's updates)
    sweeps: bool = False

    @property
    def work(self) -> int | None:
        return None if self.steps is None else self.steps + self.eval_steps + self.planning

    def describe(self) -> str:
        steps = "an unbounded number of" if self.steps is None else f"{self.steps:,}"
        extra = [f"{n:,} {what}" for n, what in ((self.eval_steps, "evaluation steps"),
                                                  (self.planning, "planning updates")) if n]  # fmt: skip
        more = f" (+ at most {' and '.join(extra)})" if extra else ""
        return f"{self.runs:,} run(s), {steps} environment steps{more}, at most {_size(self.disk_bytes)} on disk"


def _size(n: float) -> str:
    for unit in ("bytes", "KiB", "MiB", "GiB", "TiB"):
        if n < 1024 or unit == "TiB":
            return f"{n:,.0f} {unit}" if unit == "bytes" else f"{n:,.1f} {unit}"
        n /= 1024
    raise AssertionError


def check_runs(n_points: int, n_seeds: int, limits: WorkLimits | None, where: str, key: str) -> None:
    """Refuse ``n_points × n_seeds`` runs past ``limits.runs`` (before anything is expanded)."""
    runs = n_points * n_seeds
    if limits is not None and runs > limits.runs:
        grid = f"{n_points:,} grid points × {n_seeds:,} seeds" if n_points > 1 else f"{n_seeds:,} seeds"
        raise ConfigError(
            f"{where}: {key} makes {runs:,} runs ({grid}), over the limit of {limits.runs:,} runs per "
            "command; pass --yes to start them anyway"
        )


def episode_cap(cfg: Any) -> int | None:
    """The env's episode step limit: ``env.kwargs.max_episode_steps``, else its registration's
    (``None``: none)."""
    cap = cfg.env.kwargs.get("max_episode_steps")
    if cap is None:
        import gymnasium

        from fuzzyrl.envs.registration import NAMESPACE

        for env_id in (cfg.env.id, f"{NAMESPACE}/{cfg.env.id}"):
            if env_id in gymnasium.registry:
                cap = gymnasium.registry[env_id].max_episode_steps
                break
    return None if cap is None else int(cap)


def run_steps(cfg: Any) -> int | None:
    """A run's step bound: ``budget.steps``, else episodes × the env's episode step limit."""
    budget = cfg.budget
    if budget.steps is not None:
        return int(budget.steps)
    cap = episode_cap(cfg)
    return None if cap is None else int(budget.episodes) * cap


def eval_steps(cfg: Any, per_run: int) -> int:
    """An upper bound of one run's evaluation steps: evaluations (one per ``eval.every`` steps
    and one at the end) × ``eval.episodes`` × the episode cap (``eval.max_steps``, or the env's
    limit when smaller); 0 when ``eval_return`` is not recorded."""
    if "eval_return" not in cfg.metrics.record:
        return 0
    every = int(cfg.eval.every)
    n_evals = (per_run // every if every > 0 else 0) + 1
    cap = int(cfg.eval.max_steps)
    env_cap = episode_cap(cfg)
    return n_evals * int(cfg.eval.episodes) * (cap if env_cap is None else min(cap, env_cap))


def _agent_value(cfg: Any, key: str) -> int | None:
    """``[agent] key``, or the learner's default for it (``None``: it has no such parameter)."""
    n = cfg.agent.params.get(key)
    if n is None:
        import inspect

        from fuzzyrl.agents.registry import agent_class

        par = inspect.signature(agent_class(cfg.agent.name)).parameters.get(key)
        n = None if par is None else par.default
    return None if not isinstance(n, int) or isinstance(n, bool) else n


def planning_updates(cfg: Any, per_run: int) -> int:
    """One run's planning updates: Dyna's ``n_planning`` × its real steps, and for learners
    that plan by value-iteration sweeps of a table model (``planning_sweeps``, the multiple
    models) sweeps × S × A × S backup terms per step; 0 for learners that do not plan."""
    n = _agent_value(cfg, "n_planning")
    total = 0 if n is None else n * per_run
    sweeps = _agent_value(cfg, "planning_sweeps")
    n_s, n_a = getattr(cfg, "spaces", (None, None))
    if sweeps is not None and n_s is not None and n_a is not None:
        total += sweeps * n_s * n_a * n_s * per_run
    return total


def agent_bytes(agent: Any) -> int:
    """The bytes of an agent's arrays (what its save file holds, uncompressed)."""
    total = 0
    for value in vars(agent).values():
        if isinstance(value, np.ndarray):
            total += value.nbytes
        elif isinstance(value, list | tuple) and value and all(isinstance(v, np.ndarray) for v in value):
            total += sum(v.nbytes for v in value)
    return total


def estimate(configs: list[Any], agent_size: int) -> Estimate:
    """The estimate of running every config of ``configs`` (grid points) for its seeds."""
    runs, steps, disk, evals, planning = 0, 0, 0, 0, 0
    unbounded = ""
    for cfg in configs:
        n = len(cfg.seeds)
        per_run = run_steps(cfg)
        runs += n
        if per_run is None:
            unbounded = (
                f"budget.episodes = {cfg.budget.episodes:,} without budget.steps, on env.id = {cfg.env.id!r} "
                "which has no episode step limit"
            )
            per_run = int(cfg.budget.episodes) * 100_000  # a guess for the disk figure only
        evals += n * eval_steps(cfg, per_run)
        planning += n * planning_updates(cfg, per_run)
        episodes = per_run if cfg.budget.episodes is None else min(per_run, int(cfg.budget.episodes))
        every = min([e for e in (cfg.budget.checkpoint_every, cfg.eval.every) if e > 0] or [per_run])
        rows = math.ceil(per_run / every) + 1
        steps += n * per_run
        disk += n * (RUN_OVERHEAD + 4 * agent_size + EPISODE_BYTES * episodes + ROW_BYTES * rows)
    sweeps = any(_agent_value(c, "planning_sweeps") is not None for c in configs)
    return Estimate(runs, None if unbounded else steps, disk, evals, planning, unbounded, sweeps)


def check_estimate(est: Estimate, limits: WorkLimits | None, where: str) -> None:
    """Refuse an estimate past ``limits`` (``None``: no limits, ``--yes``)."""
    if limits is None:
        return
    if est.work is None:
        raise ConfigError(
            f"{where}: {est.unbounded}: the work has no bound; give budget.steps or env.kwargs.max_episode_steps, "
            "or pass --yes to start anyway"
        )
    if est.work > limits.steps:
        parts = [f"{est.steps:,} environment steps (budget × seeds)"]
        if est.eval_steps:
            parts.append(f"{est.eval_steps:,} evaluation steps (evaluations × eval.episodes × eval.max_steps)")
        if est.planning:
            how = "agent.planning_sweeps × S × A × S per step" if est.sweeps else "agent.n_planning × steps"
            parts.append(f"{est.planning:,} planning updates ({how})")
        raise ConfigError(
            f"{where}: the config makes {est.work:,} steps of work over {est.runs:,} run(s): {' + '.join(parts)}, "
            f"over the limit of {limits.steps:,}; pass --yes to start them anyway"
        )
    if est.disk_bytes > limits.disk_bytes:
        raise ConfigError(
            f"{where}: the runs may write up to {_size(est.disk_bytes)}, over the limit of "
            f"{_size(limits.disk_bytes)}; pass --yes to start them anyway"
        )
