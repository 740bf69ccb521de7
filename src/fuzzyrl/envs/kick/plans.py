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
  ``total reward − ρ · length``;
* :meth:`PlanTable.first_kick_informativeness` — whether a reward tells a first kick that can
  still succeed from one that cannot: ``P(r(good) > r(bad))`` (ties count one half) over the
  first kicks of all starts, "good" when some plan beginning with that kick succeeds;
* :meth:`PlanTable.rule_success_shares` and :func:`graded_conclusions` — the procedure that
  builds the default kick reward's rule table from the successful plans (stated in
  ``kick_reward.fcl``'s header).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from fuzzyrl.envs.kick.env import RoboCupKickEnv, step_info
from fuzzyrl.envs.kick.planner import kick_cycles
from fuzzyrl.validation import check_int

__all__ = ["PlanTable", "enumerate_plans", "graded_conclusions"]

Reward = Callable[[Any, dict[str, Any]], Any]
Features = Callable[[Any, dict[str, Any]], dict[str, Any]]
TIE = 1e-9
#: a rule's grade from the share of successful plans through it (see :func:`graded_conclusions`)
HIGH_SHARE = 0.5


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

    def first_kicks(self) -> tuple[np.ndarray, np.ndarray]:
        """One row per (start, first action): the index of a plan beginning with it, and
        whether some plan beginning with it succeeds (it "can still succeed")."""
        key = self.start * (int(self.actions.max()) + 1) + self.actions[:, 0]
        uniq, first, inverse = np.unique(key, return_index=True, return_inverse=True)
        good = np.zeros(len(uniq), dtype=bool)
        np.logical_or.at(good, inverse, self.success)
        return first, good

    def first_kick_informativeness(self, reward: Reward) -> dict[str, float]:
        """``{"p_good_over_bad", "mean_good", "mean_bad", "good", "bad"}``: the probability that
        a first kick that can still succeed earns more than one that cannot (ties one half,
        pooled over the starts), the mean first-kick rewards of both and their counts."""
        rows, good = self.first_kicks()
        r = self.step_rewards(reward)[rows, 0]
        g, b = r[good], r[~good]
        wins = (g[:, None] > b[None, :]).mean() + 0.5 * (g[:, None] == b[None, :]).mean()
        return {"p_good_over_bad": float(wins), "mean_good": float(g.mean()), "mean_bad": float(b.mean()),
                "good": int(g.size), "bad": int(b.size)}

    def rule_success_shares(self, system: Any, features: Features) -> tuple[np.ndarray, float]:
        """Per rule of ``system``, the share of successful plans among the plan steps it fires on,
        weighted by its firing strength at each step's ``features(obs, info)``; and the share
        of successful plans over all steps (each step weighted 1)."""
        from fuzzyrl.fuzzy import infer

        valid = self.actions >= 0
        x = features(self.obs[valid], {k: v[valid] for k, v in self.info.items()})
        _, w = infer(system, {n: np.asarray(x[n], dtype=np.float64) for n in system.input_names},
                     return_strengths=True)
        ok = np.broadcast_to(self.success[:, None], valid.shape)[valid].astype(np.float64)
        weight = w.sum(axis=0)
        shares = np.where(weight > 0.0, (w * ok[:, None]).sum(axis=0) / np.maximum(weight, 1e-300), 0.0)
        return shares, float(ok.mean())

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


def graded_conclusions(plans: PlanTable, system: Any, features: Features) -> list[str]:
    """The build procedure of the default kick reward's rule table (``kick_reward.fcl``): each
    rule of ``system`` (its premises; its conclusions are ignored) is graded by the share ``s``
    of successful plans through it (:meth:`PlanTable.rule_success_shares`) against the share
    ``p`` over all plan steps: ``High`` when ``s ≥ 1/2``, ``Medium`` when ``p ≤ s < 1/2``, else
    ``Low``.  Returns the conclusion label of each rule, in order."""
    shares, base = plans.rule_success_shares(system, features)
    return ["High" if s >= HIGH_SHARE else "Medium" if s >= base else "Low" for s in shares]
