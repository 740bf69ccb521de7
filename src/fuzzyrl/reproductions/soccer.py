"""Costello (2007 §4.2.5–4.2.6, Figs. 11–12, Tables 1–2): an RL player in Simple Soccer.

Red's four field players (the learner, as the thesis's team of ``RLGlobalPlayerState``
players, the keeper excluded) against Buckland's scripted blue team.  Each condition is one
long match per seed, played until a number of goals (both sides), under both act semantics
(:mod:`fuzzyrl.envs.soccer.decision`: ``"thesis"``, the thesis's ``act()`` as its listing
reads; ``"fuzzyrl"``, ours):

* random play by 1 attacker, 1 defender, 2 attackers and all 4 field players (the thesis's
  6.66 is "a player acting at random"), the scripted default against itself (the thesis's 1,
  assumed);
* Q-learning with 128 actions (3.77) and with our 4 macro actions (1.81): γ = 0.9,
  α = 1/n(s,a), ε = 0.1, an empty table, the package's :class:`~fuzzyrl.agents.QLearning`
  through ``SimpleSoccerEnv`` with the thesis's update at the next decision
  (``goal_ends_episode=False``); one table shared by the team and one per player; the learner
  on blue too (our symmetry); two other choices of four macro actions (sensitivity);
* "best possible with 10 % exploration": the thesis's formula (9·1 + 6.66)/10 = 1.57, and
  our measurement (the scripted default with 10 % random decisions);
* the learned greedy tables against the scripted team at ε = 0 and 0.1; the states that
  precede goals and the learned actions there (Tables 1–2).

Ratios: the pooled conceded/scored (total conceded / total scored, the main figure) and the
per-15-goal mean (the thesis's statistic) beside it, intervals on the log scale.  The thesis's
single runs are compared with a prediction interval of one of our runs
(:func:`~fuzzyrl.reproductions.verdicts.single_run`).
"""

from __future__ import annotations

import math
import time
from typing import Any

import numpy as np

from fuzzyrl.agents import QLearning
from fuzzyrl.envs.soccer import decision as dp
from fuzzyrl.envs.soccer.learned import save_learner_tables
from fuzzyrl.envs.soccer.params import SoccerParams
from fuzzyrl.experiments.plots import figure_axes
from fuzzyrl.persistence.store import save_figure
from fuzzyrl.reproductions.base import Comparison, Findings, ReproContext, reproduction, seeds_for
from fuzzyrl.reproductions.units import Unit
from fuzzyrl.reproductions.verdicts import check, direction, equivalence, similar, single_run, t_quantile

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
    team; one long match.  ``players`` (field players 1–4 of red) are the ones that decide
    with ``policy``; the others keep the scripted handler."""

    def __init__(self, policy: dp.TablePolicy | None, seed: int, semantics: str = "fuzzyrl",
                 players: tuple[int, ...] = (1, 2, 3, 4)) -> None:  # fmt: skip
        from fuzzyrl.envs.soccer.game import SoccerGame  # here: the engine's modules stay out of the registry

        handlers: list[Any] = [policy if i in players else None for i in range(5)] + [None] * 5
        self.game = SoccerGame(np.random.default_rng(seed), SoccerParams(act_semantics=semantics), handlers)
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
    """Q-learning (γ 0.9, α 1/n, ε 0.1) at a team's decision point, one long match through
    ``SimpleSoccerEnv`` (compiled, ``goal_ends_episode=False``: the thesis's update at the next
    decision).  Records each goal's scorer (0: the learners' team) and the decision state that
    preceded it.

    ``tables="shared"``: one Q-table and one previous (state, action) for the team (the
    thesis's ``RLGlobalPlayerState`` as one object); ``"per_player"``: one table per field
    player, each updated at that player's next decision with the goals since its own last one
    (one ``RLGlobalPlayerState`` per player, each comparing the score at its own calls of
    ``getReward``).  ``team`` 0 plays red (the left goal), 1 blue."""

    def __init__(self, actions: int, seed: int, semantics: str = "fuzzyrl", tables: str = "shared", team: int = 0,
                 macro_actions: tuple[int, int, int, int] | None = None) -> None:  # fmt: skip
        from fuzzyrl.envs.soccer.env import SimpleSoccerEnv  # here: the engine's modules stay out of the registry

        self.env = SimpleSoccerEnv(actions=actions, goal_ends_episode=False, team=team, macro_actions=macro_actions,
                                   params=SoccerParams(act_semantics=semantics))  # fmt: skip
        n_agents = 1 if tables == "shared" else 4
        self.agents = [QLearning(self.env, alpha="1/n", gamma=0.9, exploration=0.1, seed=seed * 10 + k)
                       for k in range(n_agents)]  # fmt: skip
        self.agent = self.agents[0]
        self.tables = tables
        self.team = team
        self.obs, info = self.env.reset(seed=seed)
        self.last = (info["goals_scored"], info["goals_conceded"])
        self.queued: list[int] = []
        self.scorers: list[int] = []
        self.decisions = 0
        self.preceding = np.zeros((dp.N_STATES, 2), dtype=np.int64)  # [state, scored 0 / conceded 1]
        self._pending: dict[int, list[Any]] = {}  # per player: [state, action, reward since]

    @property
    def ticks(self) -> int:
        assert self.env.game is not None
        return self.env.game.tick_count

    def _decider(self) -> int:
        """Index of the table that decides now (the deciding field player's, per player)."""
        if self.tables == "shared":
            return 0
        assert self.env.game is not None
        first = self.env.game.first_decision()
        return 0 if first is None else first[0] % 5 - 1

    def next_goal(self, max_ticks: int) -> int:
        """Learn until the next goal (its scorer) or ``max_ticks`` ticks without one (−1)."""
        start = self.ticks
        while not self.queued and self.ticks - start < max_ticks:
            s = int(self.obs)
            k = self._decider()
            agent = self.agents[k]
            if self.tables != "shared" and k in self._pending:
                ps, pa, pr = self._pending.pop(k)
                agent.update(ps, pa, pr, s, False, False)
            a = agent.select_action(s)
            obs2, r, term, trunc, info = self.env.step(a)
            if self.tables == "shared":
                agent.update(s, a, r, obs2, term, trunc)
            else:
                for v in self._pending.values():
                    v[2] += r
                self._pending[k] = [s, a, r]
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

    def q_tables(self) -> np.ndarray:
        """The Q-tables, (tables, 128, actions)."""
        return np.array([np.asarray(a.q_table, dtype=np.float64) for a in self.agents])

    def greedy_table(self) -> np.ndarray:
        """argmax_a Q(s, a) of the first table (the lowest action among ties; unvisited states
        give action 0)."""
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


# ---------------------------------------------------------------------- statistics
def pooled_interval(scored: list[int], conceded: list[int], alpha: float = 0.05) -> list[float]:
    """[ratio, lo, hi]: total conceded / total scored over the seeds (the pooled ratio) and its
    (1 − α) interval on the log scale: the ratio estimator's variance with the seeds as
    clusters, Σ(C_j − R·S_j)² · n/(n − 1) / (ΣS)² (delta method), Student t with n − 1 degrees
    of freedom; a ratio's interval is therefore always positive.  Scored 0 counts as 1."""
    c, sc = np.asarray(conceded, dtype=np.float64), np.asarray(scored, dtype=np.float64)
    r = float(c.sum()) / max(float(sc.sum()), 1.0)
    n = c.size
    if n < 2 or r <= 0.0:
        return [r, r, r]
    e = c - r * sc
    se_r = math.sqrt(float((e**2).sum()) * n / (n - 1)) / max(float(sc.sum()), 1.0)
    h = t_quantile(1 - alpha / 2, n - 1) * se_r / r
    return [r, r * math.exp(-h), r * math.exp(h)]


def log_mean_interval(values: list[float], alpha: float = 0.05) -> list[float]:
    """[mean, lo, hi]: the mean of per-seed values (per-15 means) and its (1 − α) interval on the
    log scale (delta method: log m ± t · s/(√n · m)); positive whenever the mean is."""
    v = np.asarray([x for x in values if math.isfinite(x)], dtype=np.float64)
    if v.size == 0:
        return [math.nan] * 3
    m = float(v.mean())
    if v.size < 2 or m <= 0:
        return [m, m, m]
    h = t_quantile(1 - alpha / 2, v.size - 1) * float(v.std(ddof=1)) / math.sqrt(v.size) / m
    return [m, m * math.exp(-h), m * math.exp(h)]


def per15_mean(scorers: list[int], team: int = 0) -> float:
    w = window_ratios(scorers, team)
    return float(w.mean()) if w.size else math.nan


def summary(runs: list[list[int]]) -> dict[str, Any]:
    """A condition's figures: pooled and per-15 ratios with intervals, per seed, goals for : against."""
    scored = [r.count(0) for r in runs]
    conceded = [r.count(1) for r in runs]
    per15 = [per15_mean(r) for r in runs]
    return {"pooled": pooled_interval(scored, conceded), "per15": log_mean_interval(per15),
            "pooled_per_seed": [overall_ratio(r) for r in runs], "per15_per_seed": per15,
            "goals_for_against": [int(sum(scored)), int(sum(conceded))]}  # fmt: skip


# ---------------------------------------------------------------------- conditions
SEMANTICS = ("thesis", "fuzzyrl")
MARGIN = math.log(1.25)  # equivalence margins: within ×/÷ 1.25 on the log scale
MARGIN_TEXT = "×/÷ 1.25"
RANDOM_PLAYERS = {"1_attacker": (1,), "1_defender": (3,), "2_attackers": (1, 2), "4": (1, 2, 3, 4)}
#: the 4-action learner's macro actions: ours and two other choices (component masks, act's order)
MACRO_SETS: dict[str, tuple[int, int, int, int] | None] = {
    "ours": None,  # receive (64|1), support (32|16), wait (8), accept the pass request (8|4|2, guarded)
    "single_components": (dp.A_RECEIVE, dp.A_SUPPORT, dp.A_WAIT, dp.A_PASS),
    "nothing_instead_of_wait": (0, dp.A_RECEIVE | dp.A_GO_RECEIVE, dp.A_STEER_SPOT | dp.A_SUPPORT,
                                dp.A_WAIT | dp.A_FIND_SUPPORT | dp.A_PASS),
}  # fmt: skip
MACRO_TEXT = {
    "ours": "ours: 0 receive (ReceiveBall + go to the receiving position), 1 support (steer to the spot + "
            "SupportAttacker), 2 wait, 3 accept the pass request (pass + Wait + find support, only with no receiver "
            "and the ball kickable)",
    "single_components": "single components: 0 ReceiveBall, 1 SupportAttacker, 2 Wait, 3 pass to the requester",
    "nothing_instead_of_wait": "do nothing instead of wait: 0 nothing, 1 receive, 2 support, 3 pass + Wait + "
                               "find support (unguarded)",
}  # fmt: skip


def _job(sem: str, name: str, seed: int, goals: int) -> dict[str, Any]:
    """One long match of a condition: (semantics, condition, seed, goals) → scorers, ticks and
    (learners) the state counts and tables."""
    t0, c0 = time.perf_counter(), time.process_time()
    m: ScriptedMatch | LearnerMatch
    if name.startswith("random_"):
        m = ScriptedMatch(dp.random_policy, seed, sem, RANDOM_PLAYERS[name[len("random_"):]])
    elif name == "default":
        m = ScriptedMatch(None, seed, sem)
    elif name == "best_with_exploration":
        m = ScriptedMatch(dp.scripted_with_exploration(0.1), seed, sem)
    elif name == "best_with_exploration4":
        m = ScriptedMatch(dp.scripted_with_exploration(0.1, actions=4), seed, sem)
    else:
        actions = 128 if name.startswith("learner128") else 4
        macro = next((MACRO_SETS[k] for k in MACRO_SETS if name.endswith("_" + k)), None)
        m = LearnerMatch(actions, seed, sem, tables="per_player" if name.endswith("per_player") else "shared",
                         team=1 if name.endswith("_blue") else 0, macro_actions=macro)  # fmt: skip
    why = play(m, goals)
    out: dict[str, Any] = {"scorers": m.scorers, "ticks": m.ticks, "stopped": why,
                           "seconds": time.perf_counter() - t0, "cpu": time.process_time() - c0}  # fmt: skip
    if isinstance(m, LearnerMatch):
        out.update(preceding=m.preceding, greedy=m.greedy_table(), decisions=m.decisions, q_tables=m.q_tables())
    return out


def _long_job(seed: int, goals: int) -> dict[str, Any]:
    """The 128-action learner's long run (thesis act semantics)."""
    t0, c0 = time.perf_counter(), time.process_time()
    lm = LearnerMatch(128, seed, "thesis")
    why = play(lm, goals)
    return {"semantics": "thesis", "seed": seed, "goals": len(lm.scorers), "ticks": lm.ticks,
            "decisions": lm.decisions, "seconds": time.perf_counter() - t0, "cpu": time.process_time() - c0,
            "stopped": why, "ratio_all": overall_ratio(lm.scorers), "ratio_last_727": overall_ratio(lm.scorers[-727:]),
            "ratio_first_727": overall_ratio(lm.scorers[:727]),
            "per15_curve": window_ratios(lm.scorers).tolist()}  # fmt: skip


def _eval_job(sem: str, name: str, seed: int, goals: int, table: list[int], eps: float) -> dict[str, Any]:
    """A learned greedy table (ε-exploring) against the scripted team: its goals' scorers."""
    c0 = time.process_time()
    policy = dp.table_policy(np.asarray(table, dtype=np.int64), epsilon=eps, actions=4 if name == "learner4" else 128)
    e = ScriptedMatch(policy, 10_000 + seed, sem)
    play(e, goals)
    return {"scorers": e.scorers, "cpu": time.process_time() - c0}


@reproduction(
    "soccer",
    "Simple Soccer: an RL player against Buckland's scripted team (conceded-to-scored ratios)",
    "costello2007",
    "Costello 2007 §4.2.5–4.2.6, Figs. 11–12, Tables 1–2; Buckland 2005 ch. 4",
    quick_seconds=124,
)
def run(ctx: ReproContext) -> Findings:
    seeds = seeds_for(ctx.budget(3, 10))
    goals = ctx.budget(90, 727)
    eval_goals = ctx.budget(30, 300)
    long_goals = ctx.budget(0, 10_000)  # the 128-action learner's long run (seed 0), --full only
    per_sem = ["random_1_attacker", "random_1_defender", "random_2_attackers", "random_4", "best_with_exploration",
               "learner4", "learner128", "learner4_per_player", "learner4_blue",
               "learner4_single_components", "learner4_nothing_instead_of_wait"]  # fmt: skip
    if ctx.full:
        per_sem.append("best_with_exploration4")
    # the scripted handler never goes through act(): default vs default is the same match under both
    specs = [("fuzzyrl", "default", s, goals) for s in seeds]
    specs += [(sem, name, s, goals) for sem in SEMANTICS for name in per_sem for s in seeds]
    t_start = time.perf_counter()
    workers = ctx.budget(1, 2)  # without --executor/--workers: --full plays two matches at a time
    # each match (and the long run) is a unit: a worker, a node or a stored result gives the same numbers
    units = [Unit(_job, dict(zip(("sem", "name", "seed", "goals"), spec, strict=True)), ("scorers", "stopped"))
             for spec in specs]  # fmt: skip
    if long_goals:
        units.insert(0, Unit(_long_job, {"seed": seeds[0], "goals": long_goals}, ("ratio_all",)))  # longest first
    outs = ctx.run_units(units, f"matches of {goals} goals ({len(seeds)} seeds)", workers)
    long_run: dict[str, Any] = outs.pop(0) if long_goals else {}
    results: dict[tuple[str, str], list[dict[str, Any]]] = {}
    for spec, out in zip(specs, outs, strict=True):
        if out["stopped"]:
            ctx.log(f"{spec[0]}/{spec[1]}, seed {spec[2]}: {out['stopped']}")
        results.setdefault((spec[0], spec[1]), []).append(out)
    for sem in SEMANTICS:
        results[(sem, "default")] = results[("fuzzyrl", "default")]
    evals = [(sem, name, seed, eval_goals, r["greedy"], eps) for sem in SEMANTICS
             for name in ("learner4", "learner128") for eps in (0.0, 0.1)
             for seed, r in zip(seeds, results[(sem, name)], strict=True)]  # fmt: skip
    eval_out = ctx.run_units([Unit(_eval_job, dict(zip(("sem", "name", "seed", "goals", "table", "eps"), e,
                                                       strict=True)), ("scorers",)) for e in evals],
                             f"greedy tables, {eval_goals} goals each", workers)  # fmt: skip
    greedy: dict[str, list[float]] = {}
    for (sem, name, _, _, _, eps), sc in zip(evals, eval_out, strict=True):
        greedy.setdefault(f"{sem}/{name}_greedy_eps{eps:g}", []).append(overall_ratio(sc["scorers"]))
    # the matches' own CPU time, wherever (and whenever, for reused units) they ran
    wall = time.perf_counter() - t_start
    cpu = sum(o["cpu"] for o in [*outs, *eval_out]) + float(long_run.get("cpu", 0.0))

    # ---------------------------------------------------------------- metrics
    stopped = {f"{k[0]}/{k[1]}/{seeds[j]}": r["stopped"] for k, rs in results.items() for j, r in enumerate(rs)
               if r["stopped"]}  # fmt: skip
    metrics: dict[str, Any] = {
        "seeds": seeds, "goals_per_match": goals, "eval_goals": eval_goals, "max_ticks_per_goal": MAX_TICKS_PER_GOAL,
        "stopped_early": stopped, "learner_side": "red (the left goal); side_symmetry also plays it on blue",
        "four_actions": "ours (the thesis does not name its four): " + MACRO_TEXT["ours"],
        "statistics": "pooled = total conceded / total scored over all seeds' goals, 95 % interval on the log scale "
                      "(seeds as clusters, delta method, t); per15 = mean over seeds of each run's mean "
                      "conceded/scored per 15-goal window ((15 − k)/max(k, 1)), 95 % interval on the log scale",
        "wall_seconds": wall, "cpu_seconds": cpu, "by_semantics": {},
    }  # fmt: skip
    by_sem: dict[str, Any] = metrics["by_semantics"]
    for sem in SEMANTICS:
        cond = {name: summary([r["scorers"] for r in results[(sem, name)]]) for name in ["default", *per_sem]}
        for name in cond:
            rs = results[(sem, name)]
            ticks = sum(r["ticks"] for r in rs)
            cond[name]["ticks_per_goal"] = float(ticks / max(sum(len(r["scorers"]) for r in rs), 1))
            cond[name]["ticks_per_second"] = float(ticks / max(sum(r["seconds"] for r in rs), 1e-9))
        b: dict[str, Any] = {"conditions": cond}
        b["random_ratio_by_players"] = {k: cond[f"random_{k}"]["pooled"] for k in RANDOM_PLAYERS}
        b["random_ratio_by_players_per15"] = {k: cond[f"random_{k}"]["per15"] for k in RANDOM_PLAYERS}
        for key, name in (("learner4_ratio", "learner4"), ("learner128_ratio", "learner128"),
                          ("best_with_exploration_ratio", "best_with_exploration"),
                          ("default_vs_default_ratio", "default")):  # fmt: skip
            b[key] = {"pooled": cond[name]["pooled"], "per15": cond[name]["per15"]}
        b["best_with_exploration_thesis_formula"] = {"thesis": 1.57, "formula": "(9 · 1 + 6.66) / 10",
                                                     "with_our_random": (9 + cond["random_4"]["pooled"][0]) / 10}
        b["shared_vs_per_player_tables"] = {
            "actions": 4, "shared": {k: cond["learner4"][k] for k in ("pooled", "per15")},
            "per_player": {k: cond["learner4_per_player"][k] for k in ("pooled", "per15")}}  # fmt: skip
        b["side_symmetry"] = {
            "condition": "the 4-action learner, shared table",
            "red": {k: cond["learner4"][k] for k in ("pooled", "per15")},
            "blue": {k: cond["learner4_blue"][k] for k in ("pooled", "per15")}}  # fmt: skip
        b["four_action_sensitivity"] = {
            k: {"macro_actions": MACRO_TEXT[k], **{q: cond["learner4" if k == "ours" else f"learner4_{k}"][q]
                                                    for q in ("pooled", "per15")}} for k in MACRO_SETS}  # fmt: skip
        for name in ("learner4", "learner128"):
            rs = results[(sem, name)]
            first = [overall_ratio(r["scorers"][: goals // 3]) for r in rs]
            last = [overall_ratio(r["scorers"][-(goals // 3):]) for r in rs]
            b[f"{name}_first_third_per_seed"], b[f"{name}_last_third_per_seed"] = first, last
            b[f"{name}_decisions"] = [r["decisions"] for r in rs]
            for eps in (0.0, 0.1):
                v = greedy[f"{sem}/{name}_greedy_eps{eps:g}"]
                b[f"{name}_greedy_eps{eps:g}"] = {"per_seed": v, "pooled_mean": float(np.mean(v))}
        tables: dict[str, Any] = {}
        for name in ("learner4", "learner128"):
            rs = results[(sem, name)]
            n_act = 4 if name == "learner4" else 128
            pre = sum((r["preceding"] for r in rs), np.zeros((dp.N_STATES, 2), dtype=np.int64))
            order = np.argsort(-pre.sum(axis=1), kind="stable")
            rows = []
            for st in order[:8]:
                if pre[st].sum() == 0:
                    break
                rows.append({"state": int(st), "bits": f"{int(st):07b}", "before_scored": int(pre[st, 0]),
                             "before_conceded": int(pre[st, 1]), "learned_actions": [int(r["greedy"][st]) for r in rs],
                             "default_action": default_mask_or_action(int(st), n_act)})  # fmt: skip
            tables[name] = {"rows": rows, "most_before_scored": int(np.argmax(pre[:, 0]))}
        b["states_preceding_goals"] = tables
        by_sem[sem] = b
    if long_run:
        metrics["learner128_long_run"] = long_run
    metrics["even_teams_expected_ratio_per15"] = expected_window_ratio(0.5)
    # the learners' tables, to watch with `fuzzyrl soccer replay --red FILE`
    for sem in SEMANTICS:
        for name in ("learner4", "learner128"):
            r0 = results[(sem, name)][0]
            save_learner_tables(ctx.out_dir / f"{name}_{sem}_seed{seeds[0]}.zip", np.asarray(r0["q_tables"]),
                                actions=4 if name == "learner4" else 128, act_semantics=sem, team=0,
                                note=f"reproduce soccer: {name}, seed {seeds[0]}, {goals} goals")  # fmt: skip

    # ---------------------------------------------------------------- figures
    runs = {(sem, name): [r["scorers"] for r in rs] for (sem, name), rs in results.items()}
    n_win = min(len(window_ratios(x)) for v in runs.values() for x in v)
    xs = (np.arange(n_win) + 1) * WINDOW
    curves = {k: np.array([window_ratios(x)[:n_win] for x in v]) for k, v in runs.items()}
    ctx.write_curve("ratios.csv", {"goals": xs, **{f"{k[0]}_{k[1]}_seed{seed}": c[j] for k, c in curves.items()
                                                   for j, seed in enumerate(seeds)}})  # fmt: skip
    label = {"default": "default vs default", "random_4": "4 players random", "learner128": "Q-learning, 128 actions",
             "learner4": "Q-learning, 4 actions (ours)", "best_with_exploration": "default + 10 % random (128)"}
    fig, axes = figure_axes(nrows=1, ncols=2, figsize=(12, 4), sharey=True)
    for ax, sem in zip(axes, SEMANTICS, strict=True):
        for k, text in label.items():
            c = curves[(sem, k)]
            ax.plot(xs, c.mean(axis=0), lw=1.2, label=text)
        for level, text in ((6.66, "random 6.66"), (3.77, "128: 3.77"), (1.81, "4: 1.81"), (1.57, "formula 1.57")):
            ax.axhline(level, ls="--", color="grey", lw=0.7)
            ax.text(xs[0], level, f"thesis {text}", fontsize=6, va="bottom")
        ax.set_title(f"act semantics '{sem}': mean of {len(seeds)} seeds", fontsize=9)
        ax.set_xlabel("total goals scored (both teams)")
    axes[0].set_ylabel(f"conceded/scored per {WINDOW} goals")
    axes[0].legend(fontsize=7)
    save_figure(fig, ctx.figure_path("ratios.png"))
    fig, axes = figure_axes(nrows=1, ncols=3, figsize=(13, 3.8), sharey=True)
    for ax, k in zip(axes, ("random_4", "learner128", "learner4"), strict=True):
        for j, seed in enumerate(seeds):
            ax.plot(xs, curves[("thesis", k)][j], lw=0.9, label=f"seed {seed}")
        ax.axhline({"random_4": 6.66, "learner128": 3.77, "learner4": 1.81}[k], ls="--", color="grey", lw=1)
        ax.set_title(f"{label[k]} (thesis act)", fontsize=9)
        ax.set_xlabel("total goals")
    axes[0].set_ylabel(f"conceded/scored per {WINDOW} goals")
    axes[0].legend(fontsize=6)
    save_figure(fig, ctx.figure_path("ratios_per_seed.png"))

    # ---------------------------------------------------------------- paper vs ours
    comparisons: list[Comparison] = []
    n = len(seeds)
    ours4 = "the 4 actions are ours (the thesis does not name its four)"
    for sem in SEMANTICS:
        b, cond = by_sem[sem], by_sem[sem]["conditions"]
        tag = f"[act '{sem}']"

        def both(name: str, c: dict[str, Any] = cond) -> str:
            (m, lo, hi), (q, qlo, qhi) = c[name]["pooled"], c[name]["per15"]
            return f"pooled {m:.2f} [{lo:.2f}, {hi:.2f}]; per 15 goals {q:.2f} [{qlo:.2f}, {qhi:.2f}]"

        def gf(name: str, c: dict[str, Any] = cond) -> str:
            f, a = c[name]["goals_for_against"]
            return f"red {f} : blue {a}" if not name.endswith("_blue") else f"learner (blue) {f} : red {a}"

        for key, paper, what in (("random_4", 6.66, "all 4 field players random"),
                                 ("learner128", 3.77, "Q-learning, 128 actions"),
                                 ("learner4", 1.81, f"Q-learning, 4 actions ({ours4})")):  # fmt: skip
            comparisons.append(Comparison(
                f"{tag} conceded/scored per 15 goals, {what}: the thesis's single run vs our runs",
                paper, both(key),
                verdict=single_run(paper, cond[key]["per15_per_seed"], MARGIN, scale="log", unit="seeds"),
                note=f"the thesis's statistic (per-15 mean of one run); {n} seeds × {goals} goals; {gf(key)}; "
                     "pooled is the main figure, per 15 beside it"))  # fmt: skip
        rb = b["random_ratio_by_players"]
        comparisons.append(Comparison(
            f"{tag} random play by 1, 2 and 4 field players (pooled conceded/scored)",
            "6.66 ('a player acting at random')",
            "; ".join(f"{k.replace('_', ' ')} {v[0]:.2f} [{v[1]:.2f}, {v[2]:.2f}]" for k, v in rb.items()),
            note="where 6.66 falls among the readings of 'random'; per 15 goals: " + "; ".join(
                f"{k.replace('_', ' ')} {v[0]:.2f}" for k, v in b["random_ratio_by_players_per15"].items()),
            kind="demo"))  # fmt: skip
        comparisons.append(Comparison(
            f"{tag} default vs default (pooled conceded/scored)", "1 (assumed by the thesis, not measured)",
            both("default"),
            verdict=equivalence(cond["default"]["pooled_per_seed"], 1.0, MARGIN, scale="log"),
            note=f"{gf('default')}; the scripted handler never goes through act(), so these are the same matches "
                 "under both semantics; a check of our game's symmetry", kind="sanity"))  # fmt: skip
        comparisons.append(Comparison(
            f"{tag} best possible with 10 % exploration: default + 10 % random decisions (measured)",
            "1.57 (the thesis's formula (9·1 + 6.66)/10, not a measurement)", both("best_with_exploration"),
            note=f"no verdict on the formula; the same formula with our pooled random (4 players) gives "
                 f"{b['best_with_exploration_thesis_formula']['with_our_random']:.2f}"
                 + (f"; with the 4 branches as the random choices {both('best_with_exploration4')}"
                    if "best_with_exploration4" in cond else ""), kind="demo"))  # fmt: skip
        lr = {k: cond[k]["pooled_per_seed"] for k in ("learner4", "learner128", "random_4")}
        for a, bb, claim, thesis in (("learner4", "random_4", f"the 4-action learner ({ours4}) concedes less per goal "
                                     "scored than random play", "1.81 < 6.66"),
                                    ("learner128", "random_4", "the 128-action learner concedes less per goal scored "
                                     "than random play", "3.77 < 6.66"),
                                    ("learner4", "learner128", f"4 actions ({ours4}) learn better than 128",
                                     "1.81 < 3.77")):  # fmt: skip
            comparisons.append(Comparison(
                f"{tag} {claim}", thesis, f"pooled {cond[a]['pooled'][0]:.2f} vs {cond[bb]['pooled'][0]:.2f}",
                verdict=direction(lr[a], lr[bb], higher_is_better=False),
                note="per-seed pooled ratios (conceded/scored over each run)"))  # fmt: skip
        comparisons.append(Comparison(
            f"{tag} the 4-action learner ({ours4}) improves over its run", "steep decline in the first 100 goals",
            f"first third {np.mean(b['learner4_first_third_per_seed']):.2f} → last third "
            f"{np.mean(b['learner4_last_third_per_seed']):.2f} (means over seeds)",
            verdict=direction(b["learner4_last_third_per_seed"], b["learner4_first_third_per_seed"],
                              higher_is_better=False, paired=True),
            note=f"conceded/scored over the first and the last third of each run's {goals} goals"))  # fmt: skip
        comparisons.append(Comparison(
            f"{tag} one shared Q-table vs one per field player (4 actions, {ours4})",
            "ambiguous (one RLGlobalPlayerState object, or one per player)",
            f"shared: {both('learner4')}; per player: {both('learner4_per_player')}",
            verdict=similar(cond["learner4"]["pooled_per_seed"], cond["learner4_per_player"]["pooled_per_seed"],
                            MARGIN, scale="log"),
            note="per player: each table updated at its own player's next decision with the goals since its last one",
            kind="demo"))  # fmt: skip
        comparisons.append(Comparison(
            f"{tag} side symmetry: the 4-action learner ({ours4}) on red (left goal) and on blue", "same ratio",
            f"red: {both('learner4')}; blue: {both('learner4_blue')}",
            verdict=similar(cond["learner4"]["pooled_per_seed"], cond["learner4_blue"]["pooled_per_seed"], MARGIN,
                            scale="log"),
            note=f"{gf('learner4_blue')}; a check of our game's symmetry (the book's shot-target defect, fixed here, "
                 "breaks it)", kind="sanity"))  # fmt: skip
        comparisons.append(Comparison(
            f"{tag} sensitivity of the 4-action learner to the choice of four macro actions", "not named in the thesis",
            "; ".join(f"{k.replace('_', ' ')}: {both('learner4' if k == 'ours' else f'learner4_{k}')}"
                      for k in MACRO_SETS),
            note="; ".join(MACRO_TEXT.values()), kind="demo"))  # fmt: skip
        t4 = b["states_preceding_goals"]["learner4"]
        a_row = next((r for r in t4["rows"] if r["state"] == STATE_A), None)
        comparisons.append(Comparison(
            f"{tag} state most often before the learner's goals (Table 1)", f"{STATE_A} (state A)",
            t4["most_before_scored"],
            verdict=check(t4["most_before_scored"] == STATE_A, "the most frequent state before a goal of ours is 36",
                          f"{n} seeds", str(t4["most_before_scored"])),
            note="holds without learning too (the scripted default and random play reach state 36 before most goals); "
                 "4-action learner, all seeds", kind="sanity"))  # fmt: skip
        comparisons.append(Comparison(
            f"{tag} learned action in state A (Table 2)", "0 (≡ the default's 2: already an attacker)",
            "not reached" if a_row is None else f"{a_row['learned_actions']} (default {a_row['default_action']})",
            note=f"{ours4}: 0 receive, 1 support, 2 wait, 3 accept the pass request", kind="demo"))  # fmt: skip
        g4, g128 = b["learner4_greedy_eps0"], b["learner128_greedy_eps0"]
        comparisons.append(Comparison(
            f"{tag} learned greedy tables against the scripted team, ε = 0 (mean of per-seed pooled ratios)",
            "not in the thesis", f"4 actions {g4['pooled_mean']:.2f}; 128 actions {g128['pooled_mean']:.2f}",
            note=f"{eval_goals} goals per seed; at ε = 0.1: 4 actions "
                 f"{b['learner4_greedy_eps0.1']['pooled_mean']:.2f}, "
                 f"128 actions {b['learner128_greedy_eps0.1']['pooled_mean']:.2f}", kind="demo"))  # fmt: skip
    if long_run:
        comparisons.append(Comparison(
            f"[act 'thesis'] 128-action learner, one run of {long_run['goals']} goals: pooled over its first and "
            "last 727",
            "3.77 (per 15 goals, over 727 goals)",
            f"{long_run['ratio_first_727']:.2f} → {long_run['ratio_last_727']:.2f}",
            note=f"seed {seeds[0]}; over all its goals {long_run['ratio_all']:.2f}", kind="demo"))  # fmt: skip
    notes = (
        f"{'Full' if ctx.full else 'Quick'} mode: {n} seeds, {goals} goals per match (both sides), each condition one "
        f"long match per seed, under both act semantics ('thesis': the thesis's act() as listed, toVect without "
        f"leading zeros, ChangeState whenever its bit is set, the pass guarded only by the PassToMe message; "
        f"'fuzzyrl': seven bits, no switch to the current state, the pass only with the ball kickable). The learner "
        f"plays red (the left goal) with its four field players sharing one decision point (one Q-table) unless "
        f"the row says otherwise; blue is Buckland's scripted team. Greedy tables are then played for {eval_goals} "
        f"goals per seed. Stopped early: {stopped or 'none'}. Ratios: pooled = total conceded / total scored (the "
        "main figure) and the per-15 mean (the thesis's statistic; (15 − k)/max(k, 1) caps random play at 15 and "
        "inflates small ratios); intervals on the log scale. The thesis reports single runs: they are compared with "
        f"a 95 % prediction interval of one of our runs (agrees only if that interval lies within {MARGIN_TEXT} of "
        "the thesis's value). The 4 actions are ours. The game is the book's (SoccerParams defaults) with its two "
        "defects fixed (shots across the goal mouth; no freezes), so absolute ratios can differ from the thesis's. "
        f"Time: {wall:.0f} s wall, {cpu:.0f} s CPU."
    )
    return Findings(metrics, comparisons, notes)
