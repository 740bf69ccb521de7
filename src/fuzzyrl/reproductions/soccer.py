"""Costello (2007 §4.2.5–4.2.6, Figs. 11–12): an RL player in Simple Soccer.

The red team's four field players share one decision point (their message handler) against
Buckland's scripted blue team.  For each policy we play until a number of goals (both
sides) and report the conceded-to-scored ratio averaged over every 15 goals: a random
decision policy (thesis 6.66), the scripted default against itself (1), Q-learning with 128
actions (3.77) and with 4 actions (1.81), γ = 0.9, α = 1/n(s,a), 10 % exploration; the thesis's
"best possible with 10 % exploration" is (9·1 + 6.66)/10 = 1.57.
"""

from __future__ import annotations

import math
import time
from typing import Any

import numpy as np

from fuzzyrl.agents import QLearning
from fuzzyrl.envs.soccer import decision as dp
from fuzzyrl.envs.soccer.env import SimpleSoccerEnv
from fuzzyrl.envs.soccer.game import SoccerGame
from fuzzyrl.experiments.plots import figure_axes
from fuzzyrl.experiments.store import save_figure
from fuzzyrl.reproductions.base import Comparison, Findings, ReproContext, reproduction

WINDOW = 15
PAPER = {"random": 6.66, "default": 1.0, "learner_128": 3.77, "learner_4": 1.81}
MAX_TICKS_PER_GOAL = 60_000  # ~17 minutes of play; scripted teams score every ~6,000 ticks, random red every ~8,000


def window_ratios(scorers: list[int], team: int = 0, window: int = WINDOW) -> np.ndarray:
    """Conceded / scored in each block of ``window`` consecutive goals (a block without a goal
    of ours counts as conceded / 1)."""
    out = []
    for k in range(0, len(scorers) - window + 1, window):
        block = scorers[k:k + window]
        ours = sum(1 for s in block if s == team)
        out.append((window - ours) / max(ours, 1))
    return np.array(out)


def bootstrap_ratio_interval(scorers: list[int], rng: np.random.Generator, resamples: int = 2000,
                             team: int = 0, window: int = WINDOW) -> tuple[float, float]:  # fmt: skip
    """95 % percentile-bootstrap interval of the mean per-window ratio, resampling the goals
    (each goal's scorer, with replacement; goals treated as independent)."""
    n = len(scorers) - len(scorers) % window
    if n == 0:
        return math.nan, math.nan
    ours = (np.asarray(scorers[:n]) == team)[rng.integers(0, n, size=(resamples, n))]
    per_window = ours.reshape(resamples, n // window, window).sum(axis=2)
    means = ((window - per_window) / np.maximum(per_window, 1)).mean(axis=1)
    lo, hi = np.percentile(means, [2.5, 97.5])
    return float(lo), float(hi)


def expected_window_ratio(p_ours: float = 0.5, window: int = WINDOW) -> float:
    """E[(window − X) / max(X, 1)] for X ~ Binomial(window, p_ours): what the per-window mean
    converges to when our team scores each goal with probability ``p_ours`` (above the ratio of
    the expected counts, by Jensen's inequality)."""
    return sum(math.comb(window, k) * p_ours**k * (1 - p_ours) ** (window - k) * (window - k) / max(k, 1)
               for k in range(window + 1))  # fmt: skip


class ScriptedMatch:
    """Red's field players decide with ``policy`` (None: the scripted default) against the
    scripted blue team; one long match."""

    def __init__(self, policy: dp.Policy | None, seed: int) -> None:
        self.game = SoccerGame(np.random.default_rng(seed), handlers=[policy] * 5 + [None] * 5)

    @property
    def ticks(self) -> int:
        return self.game.tick_count

    def next_goal(self, max_ticks: int) -> int:
        """Play until the next goal (its scorer) or ``max_ticks`` ticks without one (−1)."""
        for _ in range(max_ticks):
            s = self.game.tick()
            if s >= 0:
                return s
        return -1


class LearnerMatch:
    """Q-learning (γ 0.9, α 1/n, ε 0.1) at red's shared decision point, one long match (the
    env's episodes end at red's goals; ``reset()`` continues the match)."""

    def __init__(self, actions: int, seed: int) -> None:
        self.env = SimpleSoccerEnv(actions=actions)
        self.agent = QLearning(self.env, alpha="1/n", gamma=0.9, exploration=0.1, seed=seed)
        self.obs, info = self.env.reset(seed=seed)
        self.last = (info["goals_scored"], info["goals_conceded"])
        self.queued: list[int] = []
        self.decisions = 0

    @property
    def ticks(self) -> int:
        assert self.env.game is not None
        return self.env.game.tick_count

    def next_goal(self, max_ticks: int, max_decisions: int = 200_000) -> int:
        """Learn until the next goal (its scorer) or ``max_ticks`` ticks / ``max_decisions``
        decisions without one (−1).  Every env step is itself capped by ``max_episode_ticks``."""
        start, steps = self.ticks, 0
        while not self.queued and self.ticks - start < max_ticks and steps < max_decisions:
            a = self.agent.select_action(int(self.obs))
            obs2, r, term, trunc, info = self.env.step(a)
            self.agent.update(self.obs, a, r, obs2, term, trunc)
            steps += 1
            now = (info["goals_scored"], info["goals_conceded"])
            self.queued += [1] * (now[1] - self.last[1]) + [0] * (now[0] - self.last[0])
            self.last, self.obs = now, obs2
            if term or trunc:
                self.obs, _ = self.env.reset()
        self.decisions += steps
        return self.queued.pop(0) if self.queued else -1


@reproduction(
    "soccer",
    "Simple Soccer: an RL player against Buckland's scripted team (conceded-to-scored ratios)",
    "costello2007",
    "Costello 2007 §4.2.5–4.2.6, Figs. 11–12; Buckland 2005 ch. 4",
)
def run(ctx: ReproContext) -> Findings:
    goals = {"default": ctx.budget(30, 727), "random": ctx.budget(15, 727),
             "learner_128": ctx.budget(15, 727), "learner_4": ctx.budget(15, 727)}  # fmt: skip
    matches: dict[str, ScriptedMatch | LearnerMatch] = {
        "default": ScriptedMatch(None, seed=1), "random": ScriptedMatch(dp.random_policy, seed=2),
        "learner_128": LearnerMatch(128, seed=3), "learner_4": LearnerMatch(4, seed=3),
    }  # fmt: skip
    # ticks per condition (quick: about 1.1× the expected ticks of its goals, so the whole run stays
    # within ~60 s on a shared core; a condition that runs out reports the goals it reached)
    tick_budget = {k: ctx.budget(q, goals[k] * MAX_TICKS_PER_GOAL) for k, q in
                   (("default", 200_000), ("random", 135_000), ("learner_128", 135_000), ("learner_4", 135_000))}
    conditions = list(goals)
    runs: dict[str, list[int]] = {k: [] for k in conditions}
    seconds = dict.fromkeys(conditions, 0.0)
    stopped: dict[str, str] = {}
    schedule = [k for k in conditions for _ in range(goals[k])]
    for name in ctx.track(schedule, "goals (all conditions)"):
        m = matches[name]
        left = tick_budget[name] - m.ticks
        if name in stopped:
            continue
        if left <= 0:
            stopped[name] = f"tick budget {tick_budget[name]} used after {len(runs[name])} goals"
            continue
        t0 = time.perf_counter()
        scorer = m.next_goal(min(MAX_TICKS_PER_GOAL, left))
        seconds[name] += time.perf_counter() - t0
        if scorer >= 0:
            runs[name].append(scorer)
        elif left > MAX_TICKS_PER_GOAL:
            stopped[name] = f"no goal in {MAX_TICKS_PER_GOAL} ticks after {len(runs[name])} goals"
        else:
            stopped[name] = f"tick budget {tick_budget[name]} used after {len(runs[name])} goals"
        if name in stopped:
            ctx.log(f"{name}: {stopped[name]}; stopping this condition")
    metrics: dict[str, Any] = {"goals_per_condition": goals, "tick_budget": tick_budget,
                               "max_ticks_per_goal": MAX_TICKS_PER_GOAL, "stopped_early": stopped}  # fmt: skip
    ratios = {k: window_ratios(v) for k, v in runs.items()}
    for k, v in runs.items():
        ours = sum(1 for s in v if s == 0)
        ticks = matches[k].ticks
        metrics[f"{k}_ratio_mean_per_15"] = float(ratios[k].mean()) if ratios[k].size else math.nan
        metrics[f"{k}_ratio_all_goals"] = (len(v) - ours) / max(ours, 1) if v else math.nan
        metrics[f"{k}_goals_played"] = len(v)
        metrics[f"{k}_goals_for_against"] = [ours, len(v) - ours]
        metrics[f"{k}_ticks"] = ticks
        metrics[f"{k}_ticks_per_second"] = ticks / max(seconds[k], 1e-9)
        metrics[f"{k}_ticks_per_goal"] = ticks / max(len(v), 1)
    for k in ("learner_128", "learner_4"):
        m = matches[k]
        assert isinstance(m, LearnerMatch)
        metrics[f"{k}_decisions"] = m.decisions
    d = runs["default"]
    d_ours = sum(1 for s in d if s == 0)
    lo, hi = bootstrap_ratio_interval(d, np.random.default_rng(0))
    metrics["default_ratio_mean_per_15_bootstrap95"] = [lo, hi]
    metrics["default_overall_conceded_to_scored"] = (len(d) - d_ours) / max(d_ours, 1)
    metrics["even_teams_expected_ratio_mean_per_15"] = expected_window_ratio(0.5)
    random_ratio = metrics["random_ratio_mean_per_15"] if ratios["random"].size else metrics["random_ratio_all_goals"]
    best = (9 * 1.0 + random_ratio) / 10
    metrics["best_possible_with_exploration"] = best
    n_windows = max(max(r.size for r in ratios.values()), 1)
    ctx.write_curve(
        "ratios.csv",
        {"goals": (np.arange(n_windows) + 1) * WINDOW,
         **{k: np.pad(r, (0, n_windows - r.size), constant_values=np.nan) for k, r in ratios.items()}},
    )  # fmt: skip
    fig, ax = figure_axes(figsize=(7, 4))
    for k, r in ratios.items():
        ax.plot((np.arange(r.size) + 1) * WINDOW, r, marker="o", label=k)
    ax.axhline(best, ls="--", color="grey", label="best possible with exploration")
    ax.set_xlabel("total goals scored (both teams)")
    ax.set_ylabel(f"conceded-to-scored ratio per {WINDOW} goals")
    ax.legend(fontsize=8)
    save_figure(fig, ctx.figure_path("ratios.png"))

    def row(k: str, note: str) -> Comparison:
        v = metrics[f"{k}_ratio_mean_per_15"]
        ours, against = metrics[f"{k}_goals_for_against"]
        note = f"{note}; {ours} scored / {against} conceded in {len(runs[k])} goals"
        if ratios[k].size == 0:  # fewer than 15 goals within the tick budget: the ratio over those
            v = metrics[f"{k}_ratio_all_goals"]
            note += f" (fewer than {WINDOW}: conceded/scored over all of them)"
        return Comparison(f"conceded/scored per {WINDOW} goals, {k}", PAPER[k], round(v, 2), None, note)

    e = metrics["even_teams_expected_ratio_mean_per_15"]
    comparisons = [
        row("random", "red's four field players answer messages with uniformly random 7-bit masks"),
        Comparison(
            f"conceded/scored per {WINDOW} goals, default vs default (95 % bootstrap CI)", 1.0,
            f"{metrics['default_ratio_mean_per_15']:.2f} [{lo:.2f}, {hi:.2f}]", bool(lo <= e <= hi),
            f"red {d_ours} : blue {len(d) - d_ours} goals (overall "
            f"{metrics['default_overall_conceded_to_scored']:.2f});"
            f" evenly scoring teams give a per-window mean of {e:.2f}, not 1 (Jensen), so the CI is checked"
            " against that"),
        row("learner_128", "Q-learning, 128 masks, γ 0.9, α 1/n, ε 0.1, from an empty table"),
        row("learner_4", "Q-learning, the default handler's 4 branches, γ 0.9, α 1/n, ε 0.1"),
        Comparison("best possible with 10 % exploration", 1.57, round(best, 2), None,
                   "(9·1 + random)/10 with our random ratio"),
    ]  # fmt: skip
    notes = (
        f"Quick mode plays {goals['default']} goals for default vs default and {goals['random']} per other "
        "condition, within a tick budget per condition "
        f"({tick_budget}); stopped early: {stopped or 'none'}. One or two 15-goal windows are noise and the "
        "learners have barely started; run --full for the thesis's 727 goals each (docs/SOCCER.md lists "
        "150-goal figures). Each condition is one long seeded match, every goal capped at "
        f"{MAX_TICKS_PER_GOAL} ticks. The thesis's game aimed every shot at the goal's centre line (one side "
        "scored more) and hung after about 200 goals; ours samples shot targets across the goal mouth and "
        "never freezes (a loose ball is always chased, a receiver gives up a ball at rest, no decisions "
        "before the kick-off), so red's scripted remainder keeps playing under random decisions and the "
        "absolute ratios differ. A window in which red scores nothing counts as conceded/1. The thesis's 1 "
        "for default vs default is the even-score ideal; the mean of per-window ratios of two evenly scoring "
        f"teams is {e:.2f} (Jensen), so the interval is checked against that. Reward comes only at goals, so "
        "the learners' credit assignment over hundreds of decisions per goal is slow: early on they can do "
        "worse than random. Speed: "
        + ", ".join(f"{k} {metrics[f'{k}_ticks_per_second']:.0f} ticks/s" for k in conditions)
        + "."
    )
    return Findings(metrics, comparisons, notes)
