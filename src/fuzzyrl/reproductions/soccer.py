"""Costello (2007 §4.2.5–4.2.6, Figs. 11–12, Tables 1–2): an RL player in Simple Soccer.

Red's four field players share one decision point (their message handler) against Buckland's
scripted blue team.  Each condition is one long match per seed, played until a number of goals
(both sides); we report the conceded-to-scored ratio over all goals and averaged over every 15
goals (the thesis's figures), a curve per seed and the mean with a 95 % band:

* random 7-bit decisions (thesis 6.66), the scripted default against itself (1);
* Q-learning with 128 actions (3.77) and with 4 (1.81): γ = 0.9, α = 1/n(s,a), ε = 0.1, an
  empty table, the package's :class:`~fuzzyrl.agents.QLearning` through ``SimpleSoccerEnv``
  with the thesis's bootstrap (``goal_ends_episode=False``: the update after a goal uses the
  next decision);
* "best possible with 10 % exploration": the thesis computes (9·1 + 6.66)/10 = 1.57; we also
  simulate it (the scripted default with 10 % random decisions);
* the learned greedy table against the scripted team at ε = 0 and 0.1;
* the states that precede goals and the learned actions there (Tables 1–2).
"""

from __future__ import annotations

import math
import time
from typing import Any

import numpy as np

from fuzzyrl.agents import QLearning
from fuzzyrl.envs.soccer import decision as dp
from fuzzyrl.envs.soccer.compiled import CompiledMatch
from fuzzyrl.envs.soccer.env import SimpleSoccerEnv
from fuzzyrl.experiments.plots import figure_axes, plot_curves
from fuzzyrl.experiments.store import save_figure
from fuzzyrl.reproductions.base import Comparison, Findings, ReproContext, reproduction, seeds_for

WINDOW = 15
PAPER = {"random": 6.66, "default": 1.0, "learner128": 3.77, "learner4": 1.81, "best": 1.57}
MAX_TICKS_PER_GOAL = 60_000  # a match without a goal for ~17 minutes of play is stopped and reported
STATE_A = 36  # thesis Table 1: not supporting, no receiver, ball not kickable, message SupportAttacker
T_975 = {1: 12.706, 2: 4.303, 3: 3.182, 4: 2.776, 5: 2.571, 6: 2.447, 7: 2.365, 8: 2.306, 9: 2.262}


def window_ratios(scorers: list[int], team: int = 0, window: int = WINDOW) -> np.ndarray:
    """Conceded / scored in each block of ``window`` consecutive goals (a block without a goal
    of ours counts as conceded / 1)."""
    out = []
    for k in range(0, len(scorers) - window + 1, window):
        block = scorers[k:k + window]
        ours = sum(1 for s in block if s == team)
        out.append((window - ours) / max(ours, 1))
    return np.array(out)


def overall_ratio(scorers: list[int], team: int = 0) -> float:
    """Conceded / scored over all the goals (scored 0: conceded / 1)."""
    ours = sum(1 for s in scorers if s == team)
    return (len(scorers) - ours) / max(ours, 1)


def seed_interval(values: list[float]) -> list[float]:
    """[mean, lo, hi]: the mean over seeds and its 95 % t-interval (lo = hi = mean for one seed)."""
    v = np.asarray(values, dtype=np.float64)
    m = float(v.mean())
    if v.size < 2:
        return [m, m, m]
    half = T_975.get(v.size - 1, 1.96) * float(v.std(ddof=1)) / math.sqrt(v.size)
    return [m, m - half, m + half]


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
    """Red's field players decide with ``policy`` (None: Buckland's scripted handler; any
    :class:`~.decision.TablePolicy`, run inside the compiled match) against the scripted blue
    team; one long match."""

    def __init__(self, policy: dp.TablePolicy | None, seed: int) -> None:
        self.game = CompiledMatch(np.random.default_rng(seed), handlers=[policy] * 5 + [None] * 5)
        self.scorers: list[int] = []

    @property
    def ticks(self) -> int:
        return self.game.tick_count

    def next_goal(self, max_ticks: int) -> int:
        """Play until the next goal (its scorer) or ``max_ticks`` ticks without one (−1)."""
        n, scored = self.game.run_until(max_ticks, stop_on_goal=True)
        if scored >= 0:
            self.scorers.append(scored)
        return scored


class LearnerMatch:
    """Q-learning (γ 0.9, α 1/n, ε 0.1) at red's shared decision point, one long match through
    ``SimpleSoccerEnv`` (compiled, ``goal_ends_episode=False``: the thesis's update at the next
    decision).  Records each goal's scorer and the decision state that preceded it."""

    def __init__(self, actions: int, seed: int) -> None:
        self.env = SimpleSoccerEnv(actions=actions, goal_ends_episode=False)
        self.agent = QLearning(self.env, alpha="1/n", gamma=0.9, exploration=0.1, seed=seed)
        self.obs, info = self.env.reset(seed=seed)
        self.last = (info["goals_scored"], info["goals_conceded"])
        self.queued: list[int] = []
        self.scorers: list[int] = []
        self.decisions = 0
        self.preceding = np.zeros((dp.N_STATES, 2), dtype=np.int64)  # [state, scored 0 / conceded 1]

    @property
    def ticks(self) -> int:
        assert self.env.game is not None
        return self.env.game.tick_count

    def next_goal(self, max_ticks: int) -> int:
        """Learn until the next goal (its scorer) or ``max_ticks`` ticks without one (−1)."""
        start = self.ticks
        while not self.queued and self.ticks - start < max_ticks:
            s = int(self.obs)
            a = self.agent.select_action(s)
            obs2, r, term, trunc, info = self.env.step(a)
            self.agent.update(s, a, r, obs2, term, trunc)
            self.agent.num_timesteps += 1
            self.decisions += 1
            now = (info["goals_scored"], info["goals_conceded"])
            conceded, scored = now[1] - self.last[1], now[0] - self.last[0]
            self.preceding[s, 0] += scored
            self.preceding[s, 1] += conceded
            self.queued += [1] * conceded + [0] * scored
            self.last, self.obs = now, obs2
            if term or trunc:
                self.obs, _ = self.env.reset()
        if not self.queued:
            return -1
        scorer = self.queued.pop(0)
        self.scorers.append(scorer)
        return scorer

    def greedy_table(self) -> np.ndarray:
        """argmax_a Q(s, a) (the lowest action among ties; unvisited states give action 0)."""
        return np.argmax(np.asarray(self.agent.q_table), axis=1)


def learned_soak_policies(goals: int = 100, seeds: tuple[int, ...] = (0, 1)) -> dict[str, dp.TablePolicy]:
    """Greedy tables of short Q-learning runs (4 and 128 actions, ``goals`` goals per seed), at
    ε = 0 and 0.1, named for :func:`fuzzyrl.envs.soccer.soak.soak`'s ``learned`` policies."""
    out: dict[str, dp.TablePolicy] = {}
    for actions in (4, 128):
        for seed in seeds:
            m = LearnerMatch(actions, seed)
            play(m, goals)
            for eps in (0.0, 0.1):
                out[f"learned{actions}_s{seed}_eps{eps:g}"] = dp.table_policy(m.greedy_table(), epsilon=eps,
                                                                             actions=actions)  # fmt: skip
    return out


def play(match: ScriptedMatch | LearnerMatch, goals: int) -> str:
    """Play ``match`` to ``goals`` goals; '' or why it stopped early."""
    while len(match.scorers) < goals:
        if match.next_goal(MAX_TICKS_PER_GOAL) < 0:
            return f"no goal in {MAX_TICKS_PER_GOAL} ticks after {len(match.scorers)} goals"
    return ""


def default_mask_or_action(state: int, actions: int) -> int:
    return dp.default_four_action(state) if actions == 4 else int(dp.DEFAULT_ACTIONS[state])


@reproduction(
    "soccer",
    "Simple Soccer: an RL player against Buckland's scripted team (conceded-to-scored ratios)",
    "costello2007",
    "Costello 2007 §4.2.5–4.2.6, Figs. 11–12, Tables 1–2; Buckland 2005 ch. 4",
)
def run(ctx: ReproContext) -> Findings:
    seeds = seeds_for(ctx.budget(3, 5))
    goals = ctx.budget(150, 727)
    eval_goals = ctx.budget(45, 300)
    long_goals = ctx.budget(0, 10_000)  # the 128-action learner's long run (seed 0), --full only
    conditions: dict[str, Any] = {
        "default": None, "random": dp.random_policy, "best_with_exploration": dp.scripted_with_exploration(0.1),
        "learner4": 4, "learner128": 128,
    }  # fmt: skip
    if ctx.full:
        conditions["best_with_exploration4"] = dp.scripted_with_exploration(0.1, actions=4)
    runs: dict[str, list[list[int]]] = {k: [] for k in conditions}
    ticks: dict[str, list[int]] = {k: [] for k in conditions}
    seconds = dict.fromkeys(conditions, 0.0)
    stopped: dict[str, str] = {}
    learners: dict[str, list[LearnerMatch]] = {"learner4": [], "learner128": []}
    jobs = [(name, seed) for name in conditions for seed in seeds]
    for name, seed in ctx.track(jobs, f"matches of {goals} goals ({len(seeds)} seeds)"):
        spec = conditions[name]
        m: ScriptedMatch | LearnerMatch = LearnerMatch(spec, seed) if isinstance(spec, int) else ScriptedMatch(
            spec, seed)  # fmt: skip
        t0 = time.perf_counter()
        why = play(m, goals)
        seconds[name] += time.perf_counter() - t0
        if why:
            stopped[f"{name}/{seed}"] = why
            ctx.log(f"{name}, seed {seed}: {why}")
        runs[name].append(m.scorers)
        ticks[name].append(m.ticks)
        if isinstance(m, LearnerMatch):
            learners[name].append(m)
    # the learned greedy tables against the scripted team, at ε = 0 and 0.1
    greedy: dict[str, list[float]] = {}
    for name, ms in learners.items():
        n_act = 4 if name == "learner4" else 128
        for eps in (0.0, 0.1):
            key = f"{name}_greedy_eps{eps:g}"
            greedy[key] = []
            for m, seed in zip(ms, seeds, strict=True):
                e = ScriptedMatch(dp.table_policy(m.greedy_table(), epsilon=eps, actions=n_act), 10_000 + seed)
                why = play(e, eval_goals)
                if why:
                    stopped[f"{key}/{seed}"] = why
                greedy[key].append(overall_ratio(e.scorers))
    long_run: dict[str, Any] = {}
    if long_goals:
        t0 = time.perf_counter()
        lm = LearnerMatch(128, seeds[0])
        why = play(lm, long_goals)
        long_run = {"goals": len(lm.scorers), "ticks": lm.ticks, "decisions": lm.decisions,
                    "seconds": time.perf_counter() - t0, "stopped": why,
                    "ratio_all": overall_ratio(lm.scorers), "ratio_last_727": overall_ratio(lm.scorers[-727:]),
                    "ratio_first_727": overall_ratio(lm.scorers[:727]),
                    "per15_curve": window_ratios(lm.scorers).tolist()}  # fmt: skip

    # ---------------------------------------------------------------- metrics
    metrics: dict[str, Any] = {"seeds": seeds, "goals_per_match": goals, "eval_goals": eval_goals,
                               "max_ticks_per_goal": MAX_TICKS_PER_GOAL, "stopped_early": stopped}  # fmt: skip
    overall = {k: [overall_ratio(s) for s in v] for k, v in runs.items()}
    per15 = {k: [float(window_ratios(s).mean()) if len(s) >= WINDOW else math.nan for s in v] for k, v in runs.items()}
    for k in conditions:
        metrics[f"{k}_ratio_overall"] = seed_interval(overall[k])
        metrics[f"{k}_ratio_per15"] = seed_interval(per15[k])
        metrics[f"{k}_ratio_overall_per_seed"] = overall[k]
        metrics[f"{k}_goals_for_against"] = [[sum(1 for s in r if s == 0), sum(1 for s in r if s == 1)]
                                             for r in runs[k]]  # fmt: skip
        metrics[f"{k}_ticks_per_goal"] = float(sum(ticks[k]) / max(sum(len(r) for r in runs[k]), 1))
        metrics[f"{k}_ticks_per_second"] = float(sum(ticks[k]) / max(seconds[k], 1e-9))
    for k, v in greedy.items():
        metrics[f"{k}_ratio"] = seed_interval(v)
    # the names
    metrics["random_ratio"] = metrics["random_ratio_overall"]
    metrics["learner4_ratio"] = metrics["learner4_ratio_overall"]
    metrics["learner128_ratio"] = metrics["learner128_ratio_overall"]
    metrics["default_vs_default_ratio"] = metrics["default_ratio_overall"]
    metrics["best_with_exploration_ratio"] = metrics["best_with_exploration_ratio_overall"]
    metrics["greedy_table_ratio_eps0"] = metrics["learner4_greedy_eps0_ratio"]
    random_mean = metrics["random_ratio"][0]
    metrics["best_with_exploration_computed"] = (9 * 1.0 + random_mean) / 10
    metrics["even_teams_expected_ratio_per15"] = expected_window_ratio(0.5)
    for name, ms in learners.items():
        metrics[f"{name}_decisions"] = [m.decisions for m in ms]
        first = [overall_ratio(m.scorers[: goals // 3]) for m in ms]
        last = [overall_ratio(m.scorers[-(goals // 3):]) for m in ms]
        metrics[f"{name}_ratio_first_third"] = seed_interval(first)
        metrics[f"{name}_ratio_last_third"] = seed_interval(last)
    if long_run:
        metrics["learner128_long_run"] = long_run

    # states preceding goals (Tables 1–2), the 4- and 128-action learners summed over seeds
    tables: dict[str, Any] = {}
    for name, ms in learners.items():
        n_act = 4 if name == "learner4" else 128
        pre = sum((m.preceding for m in ms), np.zeros((dp.N_STATES, 2), dtype=np.int64))
        order = np.argsort(-pre.sum(axis=1), kind="stable")
        rows = []
        for s in order[:8]:
            if pre[s].sum() == 0:
                break
            learned = [int(m.greedy_table()[s]) for m in ms]
            rows.append({"state": int(s), "bits": f"{int(s):07b}", "before_scored": int(pre[s, 0]),
                         "before_conceded": int(pre[s, 1]), "learned_actions": learned,
                         "default_action": default_mask_or_action(int(s), n_act)})  # fmt: skip
        tables[name] = {"rows": rows, "most_before_scored": int(np.argmax(pre[:, 0]))}
    metrics["states_preceding_goals"] = tables

    # ---------------------------------------------------------------- curves and figures
    n_win = min(len(window_ratios(s)) for v in runs.values() for s in v)
    xs = (np.arange(n_win) + 1) * WINDOW
    curves = {k: np.array([window_ratios(s)[:n_win] for s in v]) for k, v in runs.items()}
    ctx.write_curve("ratios.csv", {"goals": xs, **{f"{k}_seed{seed}": c[j] for k, c in curves.items()
                                                   for j, seed in enumerate(seeds)}})  # fmt: skip
    label = {"default": "default vs default", "random": "random decisions", "learner128": "Q-learning, 128 actions",
             "learner4": "Q-learning, 4 actions", "best_with_exploration": "default + 10 % random (128)"}
    plot_curves({label[k]: curves[k] for k in label}, ctx.figure_path("ratios.png"), x=xs,
                xlabel="total goals scored (both teams)", ylabel=f"conceded/scored per {WINDOW} goals",
                title=f"Simple Soccer, red vs the scripted team: mean of {len(seeds)} seeds, 95 % band",
                hlines={"thesis: random 6.66": 6.66, "thesis: 4 actions 1.81": 1.81,
                        "thesis: best with exploration 1.57": 1.57})  # fmt: skip
    fig, axes = figure_axes(nrows=1, ncols=3, figsize=(13, 3.8), sharey=True)
    for ax, k in zip(axes, ("random", "learner128", "learner4"), strict=True):
        for j, seed in enumerate(seeds):
            ax.plot(xs, curves[k][j], lw=0.9, label=f"seed {seed}")
        ax.axhline(PAPER[k], ls="--", color="grey", lw=1)
        ax.set_title(label[k], fontsize=9)
        ax.set_xlabel("total goals")
    axes[0].set_ylabel(f"conceded/scored per {WINDOW} goals")
    axes[0].legend(fontsize=7)
    save_figure(fig, ctx.figure_path("ratios_per_seed.png"))

    # ---------------------------------------------------------------- paper vs ours
    def iv(key: str) -> str:
        m, lo, hi = metrics[key]
        return f"{m:.2f} [{lo:.2f}, {hi:.2f}]"

    def within(key: str, value: float) -> bool:
        _, lo, hi = metrics[key]
        return bool(lo <= value <= hi)

    def below(a: str, b: str) -> bool:
        return bool(metrics[a][2] < metrics[b][1])

    n = len(seeds)
    d_for, d_against = (sum(x[i] for x in metrics["default_goals_for_against"]) for i in (0, 1))
    t4 = tables["learner4"]
    rows4 = {r["state"]: r for r in t4["rows"]}
    a_row = rows4.get(STATE_A)
    a_text = "not reached" if a_row is None else f"{a_row['learned_actions']} (default {a_row['default_action']})"
    comparisons = [
        Comparison("conceded/scored per 15 goals, random decisions (mean [95 % CI] over seeds)", 6.66,
                   iv("random_ratio_per15"), within("random_ratio_per15", 6.66),
                   f"{n} seeds × {goals} goals; over all goals {iv('random_ratio')}"),
        Comparison("conceded/scored over all goals, default vs default", 1.0, iv("default_vs_default_ratio"),
                   within("default_vs_default_ratio", 1.0),
                   f"red {d_for} : blue {d_against}; per 15 goals {iv('default_ratio_per15')} (two evenly scoring "
                   f"teams give {metrics['even_teams_expected_ratio_per15']:.2f} per 15 goals, Jensen)"),
        Comparison("conceded/scored per 15 goals, Q-learning 128 actions", 3.77, iv("learner128_ratio_per15"),
                   within("learner128_ratio_per15", 3.77),
                   f"from an empty table, γ 0.9, α 1/n, ε 0.1; over all goals {iv('learner128_ratio')}"),
        Comparison("conceded/scored per 15 goals, Q-learning 4 actions", 1.81, iv("learner4_ratio_per15"),
                   within("learner4_ratio_per15", 1.81),
                   f"over all goals {iv('learner4_ratio')}; first third of the goals "
                   f"{iv('learner4_ratio_first_third')}, last third {iv('learner4_ratio_last_third')}"),
        Comparison("best possible with 10 % exploration (simulated: default + 10 % random decisions)", 1.57,
                   iv("best_with_exploration_ratio"), within("best_with_exploration_ratio", 1.57),
                   f"computed as the thesis does, (9·1 + our random)/10 = "
                   f"{metrics['best_with_exploration_computed']:.2f}"
                   + (f"; with the 4 branches as the random choices {iv('best_with_exploration4_ratio_overall')}"
                      if "best_with_exploration4" in conditions else "")),
        Comparison("the 4-action learner does better than random", "3.77 and 1.81 < 6.66",
                   f"{metrics['learner4_ratio'][0]:.2f} vs {random_mean:.2f}", below("learner4_ratio", "random_ratio"),
                   "upper end of the learner's interval below the lower end of random's"),
        Comparison("the 128-action learner does better than random", "3.77 < 6.66",
                   f"{metrics['learner128_ratio'][0]:.2f} vs {random_mean:.2f}",
                   below("learner128_ratio", "random_ratio"), "as above"),
        Comparison("4 actions learn better than 128", "1.81 < 3.77",
                   f"{metrics['learner4_ratio'][0]:.2f} vs {metrics['learner128_ratio'][0]:.2f}",
                   below("learner4_ratio", "learner128_ratio"), "as above"),
        Comparison("the 4-action learner improves over its run", "steep decline in the first 100 goals",
                   f"{iv('learner4_ratio_first_third')} → {iv('learner4_ratio_last_third')}",
                   below("learner4_ratio_last_third", "learner4_ratio_first_third"),
                   f"conceded/scored over the first and the last third of the {goals} goals"),
        Comparison("learned greedy table (4 actions) against the scripted team, ε = 0, over all goals",
                   "not in the thesis", iv("greedy_table_ratio_eps0"), None,
                   f"{eval_goals} goals per seed; at ε = 0.1 {iv('learner4_greedy_eps0.1_ratio')}; 128 actions: "
                   f"ε = 0 {iv('learner128_greedy_eps0_ratio')}, ε = 0.1 {iv('learner128_greedy_eps0.1_ratio')}; the "
                   "default's own table gives the default-vs-default ratio", kind="demo"),
        Comparison("state most often before the learner's goals (Table 1)", f"{STATE_A} (state A)",
                   t4["most_before_scored"], t4["most_before_scored"] == STATE_A,
                   "4-action learner, all seeds; state bits: supporting, no receiver, kickable, msg ReceiveBall, "
                   "SupportAttacker, Wait, PassToMe"),
        Comparison("learned action in state A (Table 2)", "0 (≡ the default's 2: already an attacker)",
                   a_text, None, "4 actions: 0 receive, 1 support, 2 wait, 3 accept the pass request; our state A "
                   "player is not yet supporting, so 'support' is the default's branch", kind="demo"),
    ]  # fmt: skip
    if long_run:
        comparisons.append(Comparison(
            f"128-action learner, one run of {long_run['goals']} goals: conceded/scored over its first and last 727",
            "3.77 (per 15 goals, over 727 goals)",
            f"{long_run['ratio_first_727']:.2f} → {long_run['ratio_last_727']:.2f}", None,
            f"seed {seeds[0]}; over all its goals {long_run['ratio_all']:.2f}", kind="demo"))  # fmt: skip
    speed = ", ".join(f"{k} {metrics[f'{k}_ticks_per_second']:,.0f} ticks/s" for k in conditions)
    notes = (
        f"{'Full' if ctx.full else 'Quick'} mode: {n} seeds, {goals} goals per match (both sides), each condition "
        f"one long match per seed; the learned greedy tables are then played for {eval_goals} goals per seed"
        + (f"; the 128-action learner also plays one run of {long_goals} goals (seed {seeds[0]})" if long_goals else "")
        + f". Stopped early: {stopped or 'none'}. Ratios: conceded/scored over all goals (the results keys, mean and "
        "95 % t-interval over seeds) and averaged over 15-goal windows as the thesis plots them (a window without a "
        "goal of ours counts conceded/1; small counts inflate this mean). The rows on the thesis's measured figures "
        "(random, the two learners) compare its statistic, the per-15 mean; default vs default (the thesis's 1 is "
        "the symmetry) and best with exploration (computed in the thesis) compare the ratio over all goals. "
        "The game is the book's (SoccerParams "
        "defaults) with its two defects fixed (shots across the goal mouth; no freezes), so the thesis's game, which "
        "aimed every shot at the goal's centre line and hung, is not ours: the absolute ratios can differ. The "
        "learners use the package's QLearning through SimpleSoccerEnv with the thesis's update at the next decision "
        "(goal_ends_episode=False); each action takes effect as if answered on delivery (the tick is replayed), as "
        "the thesis's embedded learner did. Reward only at goals (+1/−1). Speed: " + speed + "."
    )
    return Findings(metrics, comparisons, notes)
