"""Pieces the robot reproductions share (Cherroun & Boumehraz 2012): test starts, greedy rollouts, path pictures."""

from __future__ import annotations

import math
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from fuzzyrl.agents.compiled.fql import GreedyController, greedy_rollout
from fuzzyrl.agents.fuzzy_q_learning import FuzzyQLearning
from fuzzyrl.envs.robot.base import RobotEnv
from fuzzyrl.experiments.plots import figure_axes, moving_average
from fuzzyrl.persistence.store import save_figure
from fuzzyrl.reproductions.base import Comparison

#: fixed test starts of the goal-seeking tasks in the open field (target at (7, 7)): eight
#: places 1.5 m or more from the border, four headings each
GOAL_TEST_STARTS: tuple[tuple[float, float, float], ...] = tuple(
    (x, y, h) for (x, y) in ((1.5, 1.5), (1.5, 8.5), (8.5, 1.5), (5.0, 2.0), (2.0, 5.0), (4.0, 8.5), (8.5, 4.5),
                             (3.0, 3.0))
    for h in (0.0, math.pi / 2, math.pi, -math.pi / 2)
)


@dataclass
class Rollout:
    """One episode: the path, the return, collisions, whether the target was reached and the
    sensor readings after each step (``float64[steps, 3]``: front, right, left)."""

    path: np.ndarray
    ret: float
    steps: int
    collisions: int
    reached: bool
    distances: np.ndarray


def rollout(env: Any, policy: Callable[[Any], Any], pose: Sequence[float] | None = None, seed: int | None = None,
            max_steps: int = 300) -> Rollout:
    """Run ``policy(obs) -> action`` for one episode on ``env`` (unwrapped robot env or a
    wrapper of one) from ``pose`` (or a seeded random start).  A
    :class:`~fuzzyrl.agents.compiled.fql.GreedyController` runs in FQL's compiled loop
    (the same episode)."""
    obs, info = env.reset(seed=seed, options=None if pose is None else {"pose": tuple(pose)})
    u: RobotEnv = env.unwrapped
    if isinstance(policy, GreedyController):
        run = greedy_rollout(policy.agent, env, obs, max_steps, FuzzyQLearning)
        if run is not None:
            return Rollout(u.path, run[0], run[1], int(u.collisions), bool(u.reached), run[2])
    ret, steps, reached = 0.0, 0, False
    seen: list[np.ndarray] = []
    for _ in range(max_steps):
        obs, r, term, trunc, info = env.step(policy(obs))
        ret += float(r)
        steps += 1
        seen.append(u.distances.copy())
        if term or trunc:
            reached = bool(u.reached)
            break
    return Rollout(u.path, ret, steps, int(u.collisions), reached, np.asarray(seen).reshape(-1, 3))


def success_rate(env: Any, policy: Callable[[Any], Any], starts: Sequence[Sequence[float]],
                 max_steps: int = 300) -> float:
    """Fraction of ``starts`` from which ``policy`` reaches the target."""
    return float(np.mean([rollout(env, policy, p, max_steps=max_steps).reached for p in starts]))


class GreedySuccess:
    """:func:`success_rate` of a deterministic policy that is a function of a small key (the
    greedy action of each state, the best conclusion of each rule), evaluated once per key:
    evaluating after every episode costs rollouts only when the greedy policy changed."""

    def __init__(self, env: Any, starts: Sequence[Sequence[float]], max_steps: int = 300) -> None:
        self.env, self.starts, self.max_steps = env, starts, max_steps
        self._rate: dict[bytes, float] = {}
        self._passes: dict[tuple[bytes, float], bool] = {}

    def _reached(self, key: np.ndarray, policy: Callable[[Any], Any]) -> Iterator[bool]:
        """Whether ``policy`` reaches the target from each start, in order, lazily (so
        :meth:`passes` can stop early); a subclass may roll out another way."""
        for p in self.starts:
            yield rollout(self.env, policy, p, max_steps=self.max_steps).reached

    def __call__(self, key: np.ndarray, policy: Callable[[Any], Any]) -> float:
        """The share of the starts from which ``policy`` reaches the target."""
        k = np.ascontiguousarray(key).tobytes()
        if k not in self._rate:
            self._rate[k] = float(np.mean(list(self._reached(key, policy))))
        return self._rate[k]

    def passes(self, key: np.ndarray, policy: Callable[[Any], Any], level: float) -> bool:
        """Whether that share is at least ``level``; stops at the first failure too many."""
        k = np.ascontiguousarray(key).tobytes()
        if k in self._rate:
            return self._rate[k] >= level
        if (k, level) not in self._passes:
            allowed, failed = int(np.floor((1.0 - level) * len(self.starts) + 1e-9)), 0
            for reached in self._reached(key, policy):
                failed += not reached
                if failed > allowed:
                    break
            self._passes[(k, level)] = failed <= allowed
        return self._passes[(k, level)]


def outcomes(rows: Sequence[Comparison]) -> dict[str, str | None]:
    """Each judged row's outcome by its quantity (a beam-sensitivity table's row)."""
    return {r.quantity: None if r.verdict is None else r.verdict.outcome for r in rows if r.kind != "demo"}


def plateau_episode(values: Sequence[float] | np.ndarray, window: int = 20, tolerance: float = 0.05) -> float:
    """The on-policy criterion: the 1-based episode at which the ``window``-episode trailing
    moving average of ``values`` first comes within ``tolerance`` (relative) of its plateau,
    the mean of that moving average over the last fifth of the episodes."""
    avg = moving_average(np.asarray(values, dtype=np.float64), window)
    plateau = float(avg[-max(len(avg) // 5, 1):].mean())
    hit = np.flatnonzero(np.abs(avg - plateau) <= tolerance * abs(plateau) + 1e-12)
    return float(hit[0] + 1) if len(hit) else float("inf")


def draw_world(ax: Any, env: RobotEnv) -> None:
    """Walls, obstacles and target of ``env``'s world on matplotlib axes ``ax``."""
    from matplotlib.patches import Circle

    w = env.world
    for x1, y1, x2, y2 in w.segments:
        ax.plot([x1, x2], [y1, y2], color="black", lw=1.5)
    for cx, cy, r in w.circles:
        ax.add_patch(Circle((cx, cy), r, color="0.6"))
    if w.target is not None:
        ax.add_patch(Circle(w.target, env.target_radius, color="tab:green", alpha=0.5))
        ax.plot(*w.target, marker="*", color="tab:green", ms=12)
    ax.set_xlim(0, w.width)
    ax.set_ylim(0, w.height)
    ax.set_aspect("equal")


def path_figure(panels: Sequence[tuple[RobotEnv, Sequence[Rollout], str]], path: Path, ncols: int | None = None
                ) -> Path:
    """Side-by-side path pictures (Cherroun & Boumehraz 2012 Figs. 1, 4, 7–12): each panel a world and the
    paths of its rollouts (start marked, a red cross where a collision stopped a path)."""
    n = len(panels)
    cols = ncols or n
    rows = -(-n // cols)
    fig, axes = figure_axes(nrows=rows, ncols=cols, figsize=(4.2 * cols, 4.2 * rows))
    flat = np.atleast_1d(axes).ravel()
    for ax, (env, runs, title) in zip(flat, panels, strict=False):
        draw_world(ax, env)
        for r in runs:
            ax.plot(r.path[:, 0], r.path[:, 1], lw=1.0)
            ax.plot(r.path[0, 0], r.path[0, 1], "o", ms=3, color="black")
            if r.collisions:
                ax.plot(r.path[-1, 0], r.path[-1, 1], "x", ms=7, color="red")
        ax.set_title(title, fontsize=9)
    for ax in flat[n:]:
        ax.set_visible(False)
    return save_figure(fig, path)
