"""Cherroun & Boumehraz 2012 §III.A, Figs. 4–5: goal seeking with fuzzy Q-learning vs tabular Q-learning.

Three learners on the open field, the same reward (eq. 7), random starts, ε = 0.1,
α = 0.1, γ = 0.9, episodes of at most 300 steps:

* **FQL (the paper's set-up)** — the builtin ``robot_goal_seeking`` premises (Fig. 3 sets,
  15 rules), three candidate steering angles per rule (§III.A: "for each rule, 3 conclusions
  are proposed") centred on our rule base's label, spacing π/16 (``candidates="around"``),
  q initialized at random (Table II, step 2; U(0, 0.01));
* **FQL, no prior** — the same premises, every rule choosing among the five steering labels
  (``candidates="labels"``), q = 0 (our extension, not the paper's set-up);
* **Q-learning** — the tabular learner of Table I, 9 states / 3 actions, q = 0.

After every episode the greedy policy is run from the 32 fixed test starts (each greedy
policy once: it is a function of each rule's best candidate, or each state's best action);
the episodes to learn are the first episode after which it reaches the target from at least
90 % of them.  "FQL learns faster" is a one-sided Mann–Whitney test over the seeds (α = 0.05;
a run that never passes counts as slowest).  Curves: the mean reward per step per episode
(Fig. 5); paths of the FQL robot from test starts (Fig. 4).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import gymnasium
import numpy as np

from fuzzyrl.agents import EpsilonGreedy, FuzzyQLearning, QLearning
from fuzzyrl.agents.compiled.fql import GreedyController
from fuzzyrl.envs.robot.goal_seeking import RobotGoalSeeking, RobotGoalSeekingDiscrete
from fuzzyrl.experiments.plots import plot_curves
from fuzzyrl.reproductions import verdicts
from fuzzyrl.reproductions.base import Comparison, Findings, ReproContext, reproduction, seeds_for
from fuzzyrl.reproductions.intervals import Interval, median_ci
from fuzzyrl.reproductions.robot_common import GOAL_TEST_STARTS, GreedySuccess, path_figure, rollout
from fuzzyrl.reproductions.units import Unit

ALPHA, GAMMA, EPSILON = 0.1, 0.9, 0.1
MAX_STEPS, TEST_STEPS = 300, 150
LEARNED = 0.9
LABELS = {"fql_paper": "FQL, 3 candidates, random q (the paper's set-up)", "fql_labels": "FQL, no prior",
          "qlearning": "Q-learning 9x3"}


def make_learner(kind: str, seed: int) -> Any:
    """A fresh learner of ``kind`` (``fql_paper``, ``fql_labels``, ``qlearning``) with its env."""
    if kind == "qlearning":
        env = gymnasium.make("fuzzyrl/RobotGoalSeekingDiscrete-v0")
        return QLearning(env, alpha=ALPHA, gamma=GAMMA, exploration=EpsilonGreedy(EPSILON), seed=seed)
    env = gymnasium.make("fuzzyrl/RobotGoalSeeking-v0")
    if kind == "fql_paper":
        return FuzzyQLearning(env, "robot_goal_seeking", alpha=ALPHA, gamma=GAMMA, exploration=EpsilonGreedy(EPSILON),
                              candidates="around", n_candidates=3, spread=math.pi / 16, q_init="random", seed=seed)
    return FuzzyQLearning(env, "robot_goal_seeking", alpha=ALPHA, gamma=GAMMA, exploration=EpsilonGreedy(EPSILON),
                          candidates="labels", seed=seed)


def greedy(agent: Any) -> Any:
    if isinstance(agent, QLearning):
        return lambda obs: int(np.argmax(agent.q_table[int(obs)]))
    return GreedyController(agent)


def greedy_key(agent: Any) -> np.ndarray:
    """What the greedy policy is a function of: each state's or each rule's best choice."""
    if isinstance(agent, QLearning):
        return agent.q_table.argmax(axis=1)
    return np.concatenate([q.argmax(axis=1) for q in agent.q])


@dataclass
class GoalRun:
    agent: Any
    episodes_to_learn: float
    success_before: float
    success_final: float


def train(kind: str, seed: int, episodes: int) -> GoalRun:
    """Train ``episodes`` episodes, running the greedy test before and after each until it
    passes, and at the end."""
    agent = make_learner(kind, seed)
    test = GreedySuccess(RobotGoalSeekingDiscrete() if kind == "qlearning" else RobotGoalSeeking(), GOAL_TEST_STARTS,
                         TEST_STEPS)
    before = test(greedy_key(agent), greedy(agent))
    learned = 0.0 if before >= LEARNED else math.inf
    for k in range(1, episodes + 1):
        agent.learn(total_episodes=1)
        if math.isinf(learned) and test.passes(greedy_key(agent), greedy(agent), LEARNED):
            learned = float(k)
    return GoalRun(agent, learned, before, test(greedy_key(agent), greedy(agent)))


def goal_unit(kind: str, seed: int, episodes: int) -> dict[str, Any]:
    """One seed of :func:`train` (a reproduction unit): its figures, per-episode returns and
    lengths, and the learned values (the Q-table, or each rule's candidate q)."""
    r = train(kind, seed, episodes)
    q = r.agent.q_table if kind == "qlearning" else r.agent.q
    return {"episodes_to_learn": r.episodes_to_learn, "success_before": r.success_before,
            "success_final": r.success_final, "returns": list(r.agent.episode_returns),
            "lengths": list(r.agent.episode_lengths), "q": q}  # fmt: skip


def restored(kind: str, seed: int, q: Any) -> Any:
    """A fresh learner of ``kind`` holding the learned values ``q`` of a :func:`goal_unit`."""
    agent = make_learner(kind, seed)
    if kind == "qlearning":
        agent.q_table[...] = np.asarray(q, dtype=np.float64)
    else:
        for dst, src in zip(agent.q, q, strict=True):
            dst[...] = np.asarray(src, dtype=np.float64)
    return agent


def _ci(x: list[float]) -> Interval:
    return float(x[0]), float(x[1]), float(x[2])


def _fmt(ci: Interval) -> str:
    return "never" if math.isinf(ci[0]) else f"{ci[0]:g} [{ci[1]:g}, {ci[2]:g}]"


@reproduction(
    "robot_fql_goal",
    "Robot goal seeking: fuzzy Q-learning vs tabular Q-learning (Figs. 4-5)",
    "cherroun2012",
    "Cherroun & Boumehraz 2012, §III.A, Table II, Figs. 3-5",
    quick_seconds=12,
)
def run(ctx: ReproContext) -> Findings:
    seeds = seeds_for(ctx.budget(30, 30))
    episodes = ctx.budget(40, 1000)
    metrics: dict[str, Any] = {"runs": len(seeds), "episodes": episodes}
    runs: dict[str, list[dict[str, Any]]] = {}
    done = iter(ctx.run_units([Unit(goal_unit, {"kind": k, "seed": s, "episodes": episodes}, ("episodes_to_learn",))
                               for k in LABELS for s in seeds], "learners"))  # fmt: skip
    for kind in LABELS:
        runs[kind] = [next(done) for _ in seeds]
        metrics[f"{kind}_episodes_to_learn"] = [r["episodes_to_learn"] for r in runs[kind]]
        metrics[f"{kind}_episodes_to_learn_median_ci"] = list(median_ci(metrics[f"{kind}_episodes_to_learn"]))
        metrics[f"{kind}_success_before"] = float(np.mean([r["success_before"] for r in runs[kind]]))
        metrics[f"{kind}_success_final"] = float(np.mean([r["success_final"] for r in runs[kind]]))
    reward = {k: np.array([np.asarray(r["returns"]) / np.maximum(r["lengths"], 1)
                           for r in v]) for k, v in runs.items()}
    for k, v in reward.items():
        metrics[f"{k}_reward_per_step_first10"] = float(v[:, :10].mean())
        metrics[f"{k}_reward_per_step_last10"] = float(v[:, -10:].mean())
    ctx.write_curve("reward_per_step.csv", {"episode": np.arange(1, episodes + 1),
                                            **{f"{k}_mean": v.mean(axis=0) for k, v in reward.items()}})
    plot_curves({LABELS[k]: v for k, v in reward.items()}, ctx.figure_path("reward_per_step.png"), smooth=5,
                ylabel="mean reward per step", title="Maximization of the robot rewards (Fig. 5)")
    starts = GOAL_TEST_STARTS[::4]
    env = RobotGoalSeeking()
    fresh = make_learner("fql_paper", 0)
    shown = [(fresh, "FQL (paper's set-up), untrained"),
             (restored("fql_paper", seeds[0], runs["fql_paper"][0]["q"]), f"FQL after {episodes} episodes"),
             (restored("fql_labels", seeds[0], runs["fql_labels"][0]["q"]),
              f"FQL, no prior, after {episodes} episodes")]
    panels = [(env, [rollout(env, greedy(a), p, max_steps=MAX_STEPS) for p in starts], title) for a, title in shown]
    path_figure(panels, ctx.figure_path("paths.png"))
    steer = np.concatenate([np.diff(np.unwrap(np.arctan2(*np.diff(r.path, axis=0).T[::-1]))) for r in panels[1][1]])
    metrics["fql_distinct_steering_angles"] = int(len(np.unique(np.round(steer, 4))))
    ci = {k: _ci(metrics[f"{k}_episodes_to_learn_median_ci"]) for k in LABELS}
    ep = {k: metrics[f"{k}_episodes_to_learn"] for k in LABELS}
    n_test = len(GOAL_TEST_STARTS) * len(seeds)
    reached = round(metrics["fql_paper_success_final"] * n_test)
    note = (f"episodes until the greedy policy reaches ≥90% of the 32 test starts, median [95% bootstrap interval] of "
            f"{len(seeds)} seeds")
    comparisons = [
        Comparison("FQL with the rule-base prior behaves acceptably before learning", "yes (§III: prior knowledge)",
                   f"{metrics['fql_paper_success_before']:.0%} of test starts reached untrained (random q over the "
                   "three candidates around our rule base)",
                   verdict=verdicts.check(metrics["fql_paper_success_before"] >= LEARNED, "≥ 90% of the test starts",
                                          f"{len(seeds)} seeds", f"{metrics['fql_paper_success_before']:.0%}"),
                   note="follows from our rule base (the candidates are centred on it)", kind="sanity"),
        Comparison("FQL (with its prior rule base, the paper's set-up) learns faster than tabular Q-learning", "yes",
                   f"FQL {_fmt(ci['fql_paper'])}, Q-learning {_fmt(ci['qlearning'])} episodes",
                   verdict=verdicts.direction(ep["fql_paper"], ep["qlearning"], higher_is_better=False),
                   note=note + "; the prior is our rule base (robot_goal_seeking.fcl), so FQL may pass untrained"),
        Comparison("our extension: FQL without prior knowledge (five labels, q = 0) learns faster than Q-learning",
                   "— (not the paper's set-up)",
                   f"FQL {_fmt(ci['fql_labels'])}, Q-learning {_fmt(ci['qlearning'])} episodes",
                   verdict=verdicts.direction(ep["fql_labels"], ep["qlearning"], higher_is_better=False),
                   note=note + "; the paper's FQL has a prior rule base", kind="demo"),
        Comparison("FQL reaches the target from any start (Fig. 4)", "yes",
                   f"{metrics['fql_paper_success_final']:.0%} of test starts (paper's set-up; no prior "
                   f"{metrics['fql_labels_success_final']:.0%}), {len(seeds)} seeds × 32 starts",
                   verdict=verdicts.proportion(reached, n_test, LEARNED),
                   note="agrees when more than 90% of the greedy test runs reach the target"),
        Comparison("FQL steers continuously", "yes",
                   f"{metrics['fql_distinct_steering_angles']} distinct heading changes on the shown paths "
                   "(Q-learning: 3)",
                   verdict=verdicts.check(metrics["fql_distinct_steering_angles"] > 5, "more than 5 distinct turns",
                                          "the shown paths", str(metrics["fql_distinct_steering_angles"])),
                   note="true by construction: eq. 10 averages the rules' conclusions", kind="sanity"),
    ]
    notes = ("Both learners get eq. 7's reward every step, which makes goal seeking easy: all reach the target from "
             "nearly every test start within tens of episodes. With the paper's FQL set-up the three candidates of "
             "each rule are centred on our robot_goal_seeking.fcl, already a good controller, so it may pass before "
             "any learning. The paper's claim is for FQL with its prior rule base; the no-prior FQL (five labels, "
             "q = 0) against Q-learning from q = 0 is our extension, shown apart. The paper's curves start lower; its "
             "initial controller is not given.")
    return Findings(metrics, comparisons, notes)
