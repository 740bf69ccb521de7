"""Cherroun & Boumehraz 2012 Table I and Figs. 1–2: tabular Q-learning goal seeking, episodes to learn.

The robot learns to reach the target of the open field with Q-learning over the sectors of
E_ang × E_pos (:mod:`fuzzyrl.envs.robot.sectors`) for the four state/action sets of Table I:
9/3, 11/3, 13/3, 19/5.  α = 0.1, γ = 0.9, random starts, episodes of at most 300 steps.

Exploration, two versions:

* ``epsilon`` — ε-greedy with ε = 0.1 (eq. 6);
* ``decaying`` — the paper's "random component ... reduced as the table fills" (§II.A), read
  as a per-state ε: ``ε(s) = K / (K + n(s))`` with ``n(s)`` the updates made from state
  ``s`` so far and ``K = DECAY_K`` (10): a random action from a state never tried, ε = 0.5
  after 10 visits, 0.1 after 90.

Both run in the visible loop :func:`run_episode` (the learner's own ``update``).  "Learned"
(the paper does not define it), two criteria:

* **greedy** — after every episode the greedy policy (lowest index among ties) is run from
  the 32 fixed test starts of :data:`~fuzzyrl.reproductions.robot_common.GOAL_TEST_STARTS`
  (at most 150 steps, 30 m of travel; the farthest start is 7.8 m from the target); the
  episodes to learn are the first episode after which it reaches the target from at least
  90 % of them (each greedy policy is rolled out once: :class:`GreedySuccess`);
* **on-policy** — the episode at which the 20-episode moving average of the reward per step
  (Fig. 2) first comes within 5 % of its plateau (the mean over the last fifth).

Medians over the seeds with 95 % bootstrap intervals.  The absolute counts get no verdict
(the paper gives neither its sectors, speed, turn angles nor target size); the ordering
"more state–action pairs take more episodes" holds only when the intervals separate in that
order.  A sensitivity table reruns the greedy criterion with a smaller target, a smaller
turn angle, and eq. 7 given only at the end (+4 target, −3 collision, 0 otherwise).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import gymnasium
import numpy as np

from fuzzyrl.agents import QLearning
from fuzzyrl.agents.exploration import RandomStream, greedy_action
from fuzzyrl.envs.robot.goal_seeking import RobotGoalSeekingDiscrete
from fuzzyrl.experiments.plots import plot_curves
from fuzzyrl.reproductions.base import Comparison, Findings, ReproContext, reproduction, seeds_for
from fuzzyrl.reproductions.intervals import Interval, above, median_ci
from fuzzyrl.reproductions.robot_common import GOAL_TEST_STARTS, GreedySuccess, path_figure, plateau_episode, rollout

SETS = ((9, 3), (11, 3), (13, 3), (19, 5))
PAPER_EPISODES = {(9, 3): 3260, (11, 3): 4100, (13, 3): 6200, (19, 5): 8950}
ALPHA, GAMMA, EPSILON, DECAY_K = 0.1, 0.9, 0.1, 10.0
LEARNED = 0.9
MAX_STEPS, TEST_STEPS = 300, 150
SENSITIVITY: dict[str, dict[str, Any]] = {
    "target 0.2 m": {"target_radius": 0.2},
    "turn π/16": {"turn_angle": math.pi / 16},
    "reward at the end only": {"reward_mode": "end"},
}


def epsilon_of(kind: str, agent: QLearning) -> Callable[[int], float]:
    """ε as a function of the state index for exploration ``kind`` (see the module docstring)."""
    if kind == "epsilon":
        return lambda s: EPSILON
    return lambda s: DECAY_K / (DECAY_K + float(agent.visits[s].sum()))


def explore(q_row: list[float], epsilon: float, rng: RandomStream) -> int:
    """ε-greedy with this step's ε, drawing as :class:`~fuzzyrl.agents.EpsilonGreedy` does."""
    if rng.random() < epsilon:
        return min(int(rng.random() * len(q_row)), len(q_row) - 1)
    return greedy_action(q_row, rng)


def run_episode(agent: QLearning, env: Any, eps: Callable[[int], float]) -> tuple[float, int]:
    """One learning episode; returns its return and length."""
    obs, _ = env.reset()
    ret, steps = 0.0, 0
    while True:
        s = agent.obs_index(obs)
        a = explore(agent.q_table[s].tolist(), eps(s), agent.rng)
        obs2, r, term, trunc, _ = env.step(a)
        agent.update(obs, a, float(r), obs2, bool(term))
        ret, steps = ret + float(r), steps + 1
        if term or trunc:
            return ret, steps
        obs = obs2


@dataclass
class Table1Run:
    """One seed: the episodes until the greedy test passed, the final greedy success, the
    reward per step of every episode."""

    agent: QLearning
    greedy_episodes: float
    final_success: float
    reward_per_step: np.ndarray

    @property
    def on_policy_episodes(self) -> float:
        return plateau_episode(self.reward_per_step)


def train_and_evaluate(n_states: int, n_actions: int, seed: int, episodes: int, exploration: str = "epsilon",
                       until_learned: bool = False, **world: Any) -> Table1Run:
    """Train for ``episodes`` episodes (or ``until_learned``), running the greedy test before
    training and after every episode until it passes, and once more at the end."""
    env = gymnasium.wrappers.TimeLimit(RobotGoalSeekingDiscrete(n_states, n_actions, **world), MAX_STEPS)
    test = GreedySuccess(RobotGoalSeekingDiscrete(n_states, n_actions, **world), GOAL_TEST_STARTS, TEST_STEPS)
    agent = QLearning(env, alpha=ALPHA, gamma=GAMMA, seed=seed)
    env.reset(seed=seed)
    eps = epsilon_of(exploration, agent)

    def passes() -> bool:
        return test.passes(agent.q_table.argmax(axis=1), _greedy(agent), LEARNED)

    learned = 0.0 if passes() else math.inf
    per_step = []
    for k in range(1, episodes + 1):
        ret, steps = run_episode(agent, env, eps)
        per_step.append(ret / steps)
        if math.isinf(learned) and passes():
            learned = float(k)
            if until_learned:
                break
    return Table1Run(agent, learned, test(agent.q_table.argmax(axis=1), _greedy(agent)), np.asarray(per_step))


def _greedy(agent: QLearning) -> Any:
    return lambda obs: int(np.argmax(agent.q_table[int(obs)]))


def _ordered(cis: list[Interval]) -> bool:
    return all(above(b, a) for a, b in zip(cis, cis[1:], strict=False))


def _fmt(ci: Interval) -> str:
    return "never" if math.isinf(ci[0]) else f"{ci[0]:g} [{ci[1]:g}, {ci[2]:g}]"


@reproduction(
    "robot_table1",
    "Robot goal seeking with tabular Q-learning: episodes to learn (Table I)",
    "cherroun2012",
    "Cherroun & Boumehraz 2012, §II.B, eq. 7, Table I, Figs. 1-2",
)
def run(ctx: ReproContext) -> Findings:
    seeds = seeds_for(ctx.budget(20, 30))
    sens_seeds = seeds_for(ctx.budget(10, 20))
    episodes = ctx.budget(100, 2000)
    metrics: dict[str, Any] = {"runs": len(seeds), "episodes": episodes, "decay_k": DECAY_K}
    cis: dict[str, list[Interval]] = {}
    main: dict[str, list[Table1Run]] = {}
    for kind in ("epsilon", "decaying"):
        for ns, na in ctx.track(list(SETS), f"state/action sets, {kind} exploration"):
            runs = [train_and_evaluate(ns, na, s, episodes, kind) for s in seeds]
            if kind == "epsilon":
                main[f"{ns}x{na}"] = runs
            for crit in ("greedy", "on_policy"):
                ci = median_ci([getattr(r, f"{crit}_episodes") for r in runs])
                cis.setdefault(f"{crit}_{kind}", []).append(ci)
                metrics[f"episodes_to_learn_{crit}_{kind}_{ns}x{na}"] = [getattr(r, f"{crit}_episodes") for r in runs]
    sens: dict[str, list[Interval]] = {}
    for label, world in ctx.track(list(SENSITIVITY.items()), "sensitivity"):
        sens[label] = [median_ci([train_and_evaluate(ns, na, s, episodes, "epsilon", True, **world).greedy_episodes
                                  for s in sens_seeds]) for ns, na in SETS]
    greedy = cis["greedy_epsilon"]
    metrics["table1_median_episodes"] = [c[0] for c in greedy]
    metrics["table1_ci95"] = [[c[1], c[2]] for c in greedy]
    for key, vals in cis.items():
        metrics[f"table1_{key}"] = [list(c) for c in vals]
    metrics["table1_sensitivity"] = {k: [list(c) for c in v] for k, v in sens.items()}
    metrics["final_success_9x3"] = float(np.mean([r.final_success for r in main["9x3"]]))
    comparisons = []
    for (ns, na), ci, dec, onp in zip(SETS, greedy, cis["greedy_decaying"], cis["on_policy_epsilon"], strict=True):
        comparisons.append(Comparison(
            f"episodes to learn, {ns} states / {na} actions", PAPER_EPISODES[(ns, na)], _fmt(ci), None,
            f"median [95% interval] of {len(seeds)} seeds, greedy test after every episode (≥90% of 32 starts), "
            f"ε = {EPSILON}; with the decaying random component {_fmt(dec)}, on-policy criterion {_fmt(onp)}; "
            "no verdict: the paper does not define its world; the four layouts are ours"))
    comparisons.append(Comparison(
        "more state-action pairs take more episodes", "yes (3260 < 4100 < 6200 < 8950)",
        "medians " + ", ".join(_fmt(c) for c in greedy) + f"; ordered: {_ordered(greedy)}", None,
        "no verdict: the four layouts are ours (the paper gives only their state and action counts); ordered means "
        "each set's interval lies above the previous one's; with the decaying exploration: "
        f"{_ordered(cis['greedy_decaying'])}, on-policy: {_ordered(cis['on_policy_epsilon'])} "
        f"/ {_ordered(cis['on_policy_decaying'])}", kind="demo"))
    for label, vals in sens.items():
        comparisons.append(Comparison(f"sensitivity: {label}", "—", "medians " + ", ".join(_fmt(c) for c in vals),
                                      None, f"greedy criterion, ε = {EPSILON}, {len(sens_seeds)} seeds; ordering "
                                      f"holds: {_ordered(vals)}", kind="demo"))
    comparisons.append(Comparison(
        "the learned robot reaches the target from every start (Fig. 1)", "yes",
        f"{metrics['final_success_9x3']:.0%} of test starts (9 states / 3 actions, mean of {len(seeds)} seeds)",
        metrics["final_success_9x3"] >= LEARNED))
    labels = [f"{ns}x{na}" for ns, na in SETS]
    ctx.write_curve("table1.csv", {"set": labels, "paper": [PAPER_EPISODES[x] for x in SETS],
                                   **{f"{k}_{j}": [c[i] for c in v] for k, v in cis.items()
                                      for i, j in enumerate(("median", "low", "high"))}})
    ctx.write_curve("sensitivity.csv", {"set": labels, **{f"{k}_{j}": [c[i] for c in v] for k, v in sens.items()
                                                          for i, j in enumerate(("median", "low", "high"))}})
    _pictures(ctx, main, episodes)
    notes = (
        "Our learner needs far fewer episodes than Table I. The paper gives neither its sectors, its speed, turn "
        "angles, target size nor what 'learned' means; with eq. 7's reward given at every step (it says at once "
        "whether the step brought the robot closer and better aligned) the greedy policy is nearly myopic. The "
        "sensitivity rows show how much the counts move with the target size, the turn angle and a reward given "
        "only at the end. We report what our layouts give, without tuning towards the paper."
    )
    return Findings(metrics, comparisons, notes)


def _pictures(ctx: ReproContext, main: dict[str, list[Table1Run]], episodes: int) -> None:
    x = np.arange(0, episodes + 1)
    learned = {k: np.array([[float(r.greedy_episodes <= e) for e in x] for r in v]) for k, v in main.items()}
    reward = {k: np.array([r.reward_per_step for r in v]) for k, v in main.items()}
    ctx.write_curve("learned.csv", {"episode": x, **{f"{k}_learned": v.mean(axis=0) for k, v in learned.items()}})
    ctx.write_curve("reward_per_step.csv",
                    {"episode": x[1:], **{f"{k}_mean": v.mean(axis=0) for k, v in reward.items()}})
    plot_curves(learned, ctx.figure_path("learned.png"), x=x, xlabel="episode",
                ylabel="share of seeds whose greedy policy passed", title="Tabular Q-learning goal seeking (Table I)")
    plot_curves(reward, ctx.figure_path("reward_per_step.png"), x=x[1:], xlabel="episode", smooth=10,
                ylabel="mean reward per step", title="Average reinforcement per episode (Fig. 2)")
    env = RobotGoalSeekingDiscrete(9, 3)
    agent = main["9x3"][0].agent
    runs_after = [rollout(env, _greedy(agent), p, max_steps=MAX_STEPS) for p in GOAL_TEST_STARTS[::4]]
    path_figure([(env, runs_after, f"greedy paths after {episodes} episodes (9 states, 3 actions)")],
                ctx.figure_path("paths.png"))
