"""Every noiseless kick plan of a few kicks, and which plan a reward makes best (fuzzyrl's check).

A reward function is only as good as its optimum.  R-learning maximizes the average reward
per step, so on the kick task (Zhai et al. 2009 §III) a reward "works for" the task when, from each
start, the plan with the best reward per step is a successful kick.  This module lists, for
each start ball, every action sequence of the kick env (:class:`~fuzzyrl.envs.kick.env.RoboCupKickEnv`,
noise off) that ends the episode within ``max_kicks`` kicks — the final kick, or an
intermediate kick that loses the ball — with the env's info at every step; then any reward
``reward(obs, info)`` that works on arrays (the sparse reward, a
:class:`~fuzzyrl.rewards.FuzzyReward`) is scored on all of them at once.

* :func:`enumerate_plans` → :class:`PlanTable`;
* :meth:`PlanTable.step_rewards` — the reward of every step of every plan;
* :meth:`PlanTable.optimum_success` — per start, the plans of the highest mean reward per
  step (ties within ``1e-9``), the share of them that succeed; averaged over the starts;
* :meth:`PlanTable.gain_optimal_success` — the same for the policy that maximizes the
  average reward over the whole stream of episodes (starts equally likely), i.e. R-learning's
  gain-optimal policy: Dinkelbach's iteration, each start choosing the plan that maximizes
  ``total reward − ρ · length``.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from fuzzyrl.envs.kick.env import RoboCupKickEnv, step_info
from fuzzyrl.envs.kick.planner import kick_cycles
from fuzzyrl.validation import check_int

__all__ = ["PlanTable", "enumerate_plans"]

Reward = Callable[[Any, dict[str, Any]], Any]
TIE = 1e-9


@dataclass(frozen=True)
class PlanTable:
    """All plans: ``start[p]`` (index of the start), ``actions[p, k]`` (−1 after the end),
    ``length[p]``, ``success[p]``, and per step ``obs[p, k]`` and ``info[name][p, k]``."""

    n_starts: int
    start: np.ndarray
    actions: np.ndarray
    length: np.ndarray
    success: np.ndarray
    obs: np.ndarray
    info: dict[str, np.ndarray]

    def step_rewards(self, reward: Reward) -> np.ndarray:
        """``reward(obs, info)`` at every step, ``float64[n_plans, max_kicks]`` (0 after the end)."""
        r = np.asarray(reward(self.obs, self.info), dtype=np.float64)
        r = np.broadcast_to(r, self.obs.shape)
        return np.where(self.actions >= 0, r, 0.0)

    def mean_reward(self, reward: Reward) -> np.ndarray:
        """Each plan's average reward per step."""
        return self.step_rewards(reward).sum(axis=1) / self.length

    def optimum_success(self, reward: Reward) -> float:
        """Mean over the starts of the share of successful plans among the best per step."""
        return self._share(self.mean_reward(reward))

    def gain_optimal_success(self, reward: Reward, iterations: int = 100) -> float:
        """The share of starts whose plan under the gain-optimal policy succeeds (see the module
        docstring); ties shared as in :meth:`optimum_success`."""
        total = self.step_rewards(reward).sum(axis=1)
        rho = float(np.max(total / self.length))
        for _ in range(iterations):
            score = total - rho * self.length
            best = self._best(score)
            new = float(sum(total[b].mean() for b in best) / sum(self.length[b].mean() for b in best))
            if abs(new - rho) < 1e-12:
                break
            rho = new
        return self._share(total - rho * self.length)

    def _best(self, score: np.ndarray) -> list[np.ndarray]:
        out = []
        for s in range(self.n_starts):
            idx = np.flatnonzero(self.start == s)
            top = score[idx].max()
            out.append(idx[score[idx] >= top - TIE])
        return out

    def _share(self, score: np.ndarray) -> float:
        return float(np.mean([self.success[b].mean() for b in self._best(score)]))

    def best_plans(self, reward: Reward) -> list[list[tuple[int, ...]]]:
        """Per start, the action sequences of the best plans per step."""
        best = self._best(self.mean_reward(reward))
        return [[tuple(int(a) for a in self.actions[p] if a >= 0) for p in b] for b in best]


def enumerate_plans(env: RoboCupKickEnv, starts: np.ndarray | None = None, max_kicks: int = 3) -> PlanTable:
    """Every plan of at most ``max_kicks`` kicks from each still ball at ``starts`` (default:
    the env's 20 kick points), without noise, with ``env``'s grid, success test and
    parameters.  Plans that neither kick finally nor lose the ball within ``max_kicks`` are
    not listed (the env would go on)."""
    max_kicks = check_int("max_kicks", max_kicks, 1, 6, where="enumerate_plans")
    pts = env.points if starts is None else np.asarray(starts, dtype=np.float64).reshape(-1, 2)
    n_act = env.final_action + 1
    P = env.params.without_noise().vector()
    # frontier: the plans still going, as (start, actions so far, position, velocity, step records)
    start = np.arange(len(pts))
    acts = np.zeros((len(pts), 0), dtype=np.int64)
    pos, vel = pts.copy(), np.zeros_like(pts)
    rec: dict[str, np.ndarray] = {}
    done: list[tuple[np.ndarray, np.ndarray, dict[str, np.ndarray], np.ndarray]] = []
    for depth in range(max_kicks):
        n = len(start)
        a = np.tile(np.arange(n_act), n)
        final = a == env.final_action
        target = env.points[np.where(final, 0, a)]
        p0, v0 = np.repeat(pos, n_act, axis=0), np.repeat(vel, n_act, axis=0)
        p1, v1, move = kick_cycles(P, p0, v0, final, target)
        lost = ~final & (np.hypot(p1[:, 0], p1[:, 1]) > env.params.kickable_area)
        ends = final | lost
        success = final & env.is_success(move)
        info = step_info(np.where(final[:, None], p0, p1), move, success, ~ends, depth + 1, env.params)
        info["obs"] = np.where(ends, env.grid.gone_state, env.grid.state(p1, v1))
        st = np.repeat(start, n_act)
        ac = np.hstack([np.repeat(acts, n_act, axis=0), a[:, None]])
        steps = {k: np.hstack([np.repeat(rec[k], n_act, axis=0), v[:, None]]) if rec else v[:, None]
                 for k, v in info.items()}
        done.append((st[ends], ac[ends], {k: v[ends] for k, v in steps.items()}, success[ends]))
        keep = ~ends
        start, acts, pos, vel = st[keep], ac[keep], p1[keep], v1[keep]
        rec = {k: v[keep] for k, v in steps.items()}
    return _table(len(pts), done, max_kicks)


def _table(n_starts: int, parts: list[tuple[np.ndarray, np.ndarray, dict[str, np.ndarray], np.ndarray]],
           width: int) -> PlanTable:
    def pad(x: np.ndarray, fill: Any = None) -> np.ndarray:
        """Widen to ``width`` columns with ``fill``, or by repeating the last column."""
        extra = np.repeat(x[:, -1:], width - x.shape[1], axis=1)
        if fill is not None:
            extra[:] = fill
        return np.hstack([x, extra])

    start = np.concatenate([p[0] for p in parts])
    actions = np.vstack([pad(p[1], -1) for p in parts])
    info = {k: np.vstack([pad(p[2][k]) for p in parts]) for k in parts[0][2]}
    order = np.lexsort((np.arange(len(start)), start))
    obs = info.pop("obs")[order]
    return PlanTable(n_starts, start[order], actions[order], (actions >= 0).sum(axis=1)[order],
                     np.concatenate([p[3] for p in parts])[order], obs, {k: v[order] for k, v in info.items()})
