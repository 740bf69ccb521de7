"""The learner's logger, in Stable-Baselines3's shape: ``tensorboard_log=`` and ``verbose=``.

Every learner takes ``tensorboard_log=DIR`` and ``verbose=0|1|2`` in its constructor, as SB3's
algorithms do.  After each chunk of ``learn()`` (the whole call, or 1% of it with a progress
bar) in which episodes ended, the learner records SB3's keys — ``rollout/ep_rew_mean`` and
``rollout/ep_len_mean`` (over the last 100 episodes, as SB3's ``stats_window_size``),
``time/episodes``, ``time/fps``, ``time/total_timesteps`` — and one ``rollout/ep_rew`` point
per episode at the step the episode ended, then dumps them: to
``DIR/<ClassName>_<N>/events.out.tfevents.*`` (``N`` one more than the largest already
there, as SB3 numbers its runs) when ``tensorboard_log`` is given, and as a table on stdout
when ``verbose >= 1``.  Callbacks may add their own values with ``self.logger.record(key,
value)``; SB3's ``EvalCallback`` does.  ``tensorboard_log`` needs tensorboardX (the
``tensorboard`` extra).  Neither setting is saved with the learner.
"""

from __future__ import annotations

import math
import re
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from fuzzyrl.errors import ConfigError

STATS_WINDOW = 100


def check_logging(tensorboard_log: Any, verbose: Any, where: str) -> tuple[Path | None, int]:
    """The checked constructor arguments (a ConfigError names a bad one)."""
    if isinstance(verbose, bool) or not isinstance(verbose, int) or verbose not in (0, 1, 2):
        raise ConfigError(f"{where}: verbose={verbose!r} must be 0, 1 or 2")
    if tensorboard_log is None:
        return None, verbose
    if not isinstance(tensorboard_log, str | Path):
        raise ConfigError(f"{where}: tensorboard_log={tensorboard_log!r} must be a folder path or None")
    try:
        import tensorboardX  # noqa: F401
    except ImportError:
        raise ConfigError(
            f"{where}: tensorboard_log={str(tensorboard_log)!r} needs tensorboardX: pip install 'fuzzyrl[tensorboard]'"
        ) from None
    return Path(tensorboard_log), verbose


def _next_run_dir(root: Path, name: str) -> Path:
    """``root/name_N`` with ``N`` one more than the largest already there (SB3's numbering)."""
    pattern = re.compile(rf"^{re.escape(name)}_(\d+)$")
    taken = [int(m.group(1)) for p in root.glob(f"{name}_*") if (m := pattern.match(p.name))] if root.is_dir() else []
    return root / f"{name}_{max(taken, default=0) + 1}"


class Logger:
    """SB3's ``record(key, value, exclude=None)``, ``record_mean``, ``dump(step)`` and
    ``name_to_value``; writes to TensorBoard and stdout as the module docstring says."""

    def __init__(self, tensorboard_log: Path | None, verbose: int, name: str) -> None:
        self.tensorboard_log = tensorboard_log
        self.verbose = verbose
        self.name = name
        self.name_to_value: dict[str, Any] = {}
        self.name_to_excluded: dict[str, tuple[str, ...]] = {}
        self._means: dict[str, tuple[float, int]] = {}
        self._writer: Any = None
        self.dir: Path | None = None
        self._logged_episodes = 0
        self._t0 = time.perf_counter()
        self._steps0 = 0

    def record(self, key: str, value: Any, exclude: str | Sequence[str] | None = None) -> None:
        self.name_to_value[key] = value
        self.name_to_excluded[key] = (exclude,) if isinstance(exclude, str) else tuple(exclude or ())

    def record_mean(self, key: str, value: Any, exclude: str | Sequence[str] | None = None) -> None:
        total, n = self._means.get(key, (0.0, 0))
        self._means[key] = (total + float(value), n + 1)
        self.record(key, (total + float(value)) / (n + 1), exclude)

    def _tb(self) -> Any:
        if self._writer is None and self.tensorboard_log is not None:
            from fuzzyrl.training.tensorboard import EventWriter

            if self.dir is None:  # one folder per learner; each learn() call adds a file to it
                self.dir = _next_run_dir(self.tensorboard_log, self.name)
            self._writer = EventWriter(self.dir)
        return self._writer

    def dump(self, step: int = 0) -> None:
        """Write the recorded values at ``step`` and clear them."""
        tb = self._tb()
        if tb is not None:
            tb.scalars(step, {k: v for k, v in self.name_to_value.items()
                              if "tensorboard" not in self.name_to_excluded.get(k, ())})  # fmt: skip
        if self.verbose >= 1:
            print(self._table())
        self.name_to_value.clear()
        self.name_to_excluded.clear()
        self._means.clear()

    def _table(self) -> str:
        rows = [(k, f"{v:.3g}" if isinstance(v, float) else str(v)) for k, v in sorted(self.name_to_value.items())
                if "stdout" not in self.name_to_excluded.get(k, ())]  # fmt: skip
        if not rows:
            return ""
        w1, w2 = max(len(k) for k, _ in rows), max(len(s) for _, s in rows)
        line = "-" * (w1 + w2 + 7)
        return "\n".join([line, *(f"| {k:<{w1}} | {s:<{w2}} |" for k, s in rows), line])

    def learner_chunk(self, agent: Any) -> None:
        """After a chunk of ``learn()``: the episodes that ended in it, as the module docstring says."""
        returns, lengths = agent.episode_returns, agent.episode_lengths
        new = len(returns) - self._logged_episodes
        if new <= 0:
            return
        tb = self._tb()
        if tb is not None:  # one point per episode, at the step it ended
            end = agent.num_timesteps - agent._ep_len
            ends = []
            for length in reversed(lengths[-new:]):
                ends.append(end)
                end -= length
            for r, t in zip(returns[-new:], reversed(ends), strict=True):
                tb.scalars(t, {"rollout/ep_rew": float(r)})
        self._logged_episodes = len(returns)
        window_r, window_l = returns[-STATS_WINDOW:], lengths[-STATS_WINDOW:]
        elapsed = max(time.perf_counter() - self._t0, 1e-9)
        self.record("rollout/ep_rew_mean", math.fsum(window_r) / len(window_r))
        self.record("rollout/ep_len_mean", sum(window_l) / len(window_l))
        self.record("time/episodes", len(returns), exclude="tensorboard")
        self.record("time/fps", int((agent.num_timesteps - self._steps0) / elapsed))
        self.record("time/total_timesteps", agent.num_timesteps, exclude="tensorboard")
        self.dump(agent.num_timesteps)

    def start(self, agent: Any) -> None:
        """At the start of a ``learn()`` call (for ``time/fps``)."""
        self._t0, self._steps0 = time.perf_counter(), agent.num_timesteps
        self._logged_episodes = min(self._logged_episodes, len(agent.episode_returns))
        self._tb()  # the run's folder exists from the first learn() on, as in SB3

    def close(self) -> None:
        if self._writer is not None:
            self._writer.close()
            self._writer = None
