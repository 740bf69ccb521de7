"""What a command will cost, estimated before anything starts: runs, steps and disk.

``fuzzyrl run`` / ``sweep`` print the estimate and refuse a config past :class:`WorkLimits`
(1,000 runs, 10⁹ environment steps, 10 GiB on disk by default) unless ``--yes`` is given
(``limits=None`` in :func:`fuzzyrl.experiments.config.load_config`).  The run count (grid
points × seeds) is checked before the sweep or the seed list is expanded, so
``seeds.count = 10**8`` is refused at once instead of filling the memory.

The disk figure is an upper bound: per run the final agent file, the :data:`KEEP
<fuzzyrl.experiments.checkpoint.KEEP>` checkpoints (plus one being written), and for every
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
    """Runs, total environment steps (``None``: only an episode budget, no step bound) and
    an upper bound of the bytes written."""

    runs: int
    steps: int | None
    disk_bytes: int

    def describe(self) -> str:
        steps = "an unbounded number of" if self.steps is None else f"{self.steps:,}"
        return f"{self.runs:,} run(s), {steps} environment steps, at most {_size(self.disk_bytes)} on disk"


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


def run_steps(cfg: Any) -> int | None:
    """A run's step bound: ``budget.steps``, else episodes × the env's episode step limit."""
    budget = cfg.budget
    if budget["steps"] is not None:
        return int(budget["steps"])
    cap = cfg.env["kwargs"].get("max_episode_steps")
    if cap is None:
        import gymnasium

        try:
            cap = gymnasium.spec(cfg.env["id"]).max_episode_steps
        except gymnasium.error.Error:
            cap = None
    return None if cap is None else int(budget["episodes"]) * int(cap)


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
    runs, steps, disk = 0, 0, 0
    unbounded = False
    for cfg in configs:
        n = len(cfg.seeds)
        per_run = run_steps(cfg)
        runs += n
        if per_run is None:
            unbounded = True
            per_run = int(cfg.budget["episodes"]) * 100_000  # a guess for the disk figure only
        episodes = per_run if cfg.budget["episodes"] is None else min(per_run, int(cfg.budget["episodes"]))
        every = min(cfg.budget["checkpoint_every"], cfg.eval["every"] or cfg.budget["checkpoint_every"])
        rows = math.ceil(per_run / every) + 1
        steps += n * per_run
        disk += n * (RUN_OVERHEAD + 4 * agent_size + EPISODE_BYTES * episodes + ROW_BYTES * rows)
    return Estimate(runs, None if unbounded else steps, disk)


def check_estimate(est: Estimate, limits: WorkLimits | None, where: str) -> None:
    """Refuse an estimate past ``limits`` (``None``: no limits, ``--yes``)."""
    if limits is None:
        return
    if est.steps is not None and est.steps > limits.steps:
        raise ConfigError(
            f"{where}: the budget makes {est.steps:,} environment steps over {est.runs:,} run(s) (budget.steps "
            f"× seeds), over the limit of {limits.steps:,}; pass --yes to start them anyway"
        )
    if est.disk_bytes > limits.disk_bytes:
        raise ConfigError(
            f"{where}: the runs may write up to {_size(est.disk_bytes)}, over the limit of "
            f"{_size(limits.disk_bytes)}; pass --yes to start them anyway"
        )
