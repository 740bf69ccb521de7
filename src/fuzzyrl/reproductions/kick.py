"""Zhai et al. 2009 (§III–IV, Figs. 3–5): R-learning with a fuzzy reward on the RoboCup kick.

Setting (the paper is garbled; every choice below is fuzzyrl's where the paper is silent): the
kick task ``fuzzyrl/RoboCupKick-v0`` on rcssserver 19.0.0's ball and kick model, 20 kick points
+ the final kick, the ball starting still on a random point.

* **The reward.** The default fuzzy reward ``kick_reward`` grades the ball's state (its
  distance and angle, three triangular sets each, center average, eq. 3; the sets and how the
  final kick is graded are ours; the rule table is built from the successful noise-free plans
  by the procedure stated in the FCL file's header).  ``kick_reward_hand`` (our earlier
  hand-chosen table) and ``kick_reward_outcome`` (our first reward) are ablations.
  Enumerating every noise-free plan of up to 3 kicks (:mod:`fuzzyrl.envs.kick.plans`) gives,
  for each reward, the share of the 20 starts from which the plan with the best reward per
  step succeeds, and how informative it is about the first kick: ``P(r(good) > r(bad))``
  between first kicks that can still succeed and those that cannot.
* **Fig. 4** — R-learning with the fuzzy reward against Q-learning with the env's sparse
  reward (1 for a final kick of at least 0.9 · ball_speed_max within 10° of +x, else 0),
  with the crossed controls (R-learning + sparse, Q-learning + fuzzy) and the ablation
  reward (R-learning + ``kick_reward_outcome``).  Every ``EVAL_EVERY`` episodes the greedy
  policy is run with noise from each of the 20 points (``EVAL_REPEATS`` times, the same
  draws at every evaluation); "learns faster" is judged on the area under that greedy-success
  curve (its mean over training), "ends better" on its last point, each by a one-sided
  Mann–Whitney test over the seeds (α = 0.05), for the default table, the hand-chosen one and
  the ablation reward.
  Boltzmann exploration with our falling temperature ``T = 0.01 + 0.49 · 0.9995^t``; the
  paper's rising temperature (``T = 0.5 − 0.49 · 0.9995^t``, "gradually increased") is run
  beside it for the Fig. 4 pair.  R-learning α (R) = 0.2, β (ρ) = 0.05; Q-learning α = 0.2,
  γ = 0.95.
* **Fig. 3** — R-learning's ρ per episode and its R-value (the mean over the 20 still-ball
  start states of max_a R(s, a)).
* **Fig. 5** — our reading: a series of :class:`~fuzzyrl.envs.kick.game.KickGame` matches
  in which the learning team's kick table starts as an expert's policy
  (:meth:`~fuzzyrl.envs.kick.expert.ExpertKicker.table`, margin ``EXPERT_MARGIN``) and keeps
  learning (R-learning, fuzzy reward) for ``practice`` episodes after each match; in the
  matches it kicks greedily.  One series against each expert team (one kick, two kicks), each
  starting from that expert's policy; the goal difference per match, early (the first fifth
  of the matches) and late (the last fifth), mean and 95% interval over the seeds.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from fuzzyrl.agents import Boltzmann, Exponential, QLearning
from fuzzyrl.agents.r_learning import RLearning
from fuzzyrl.envs.kick import ExpertKicker, KickGame, RoboCupKickEnv, kick_features, kick_outcome_features
from fuzzyrl.envs.kick.plans import enumerate_plans
from fuzzyrl.experiments.plots import plot_curves
from fuzzyrl.fuzzy import load_builtin
from fuzzyrl.policies import TablePolicy
from fuzzyrl.reproductions import verdicts
from fuzzyrl.reproductions.base import (
    Comparison,
    ComparisonKind,
    Findings,
    ReproContext,
    reproduction,
    seeds_for,
    stack_curves,
)
from fuzzyrl.reproductions.intervals import Interval, fmt_ci, mean_ci
from fuzzyrl.reproductions.kick_episodes import CompiledTraining, compiled_greedy_performance
from fuzzyrl.reproductions.units import Unit
from fuzzyrl.rewards import FuzzyReward, FuzzyRewardWrapper
from fuzzyrl.training.callbacks import BaseCallback

CONFIGS = {  # label: (learner, reward, temperature)
    "rlearning_fuzzy": ("r_learning", "fuzzy", "falling"),
    "qlearning_sparse": ("q_learning", "sparse", "falling"),
    "rlearning_sparse": ("r_learning", "sparse", "falling"),
    "qlearning_fuzzy": ("q_learning", "fuzzy", "falling"),
    "rlearning_outcome": ("r_learning", "outcome", "falling"),
    "rlearning_fuzzy_hand": ("r_learning", "hand", "falling"),
    "rlearning_fuzzy_rising": ("r_learning", "fuzzy", "rising"),
    "qlearning_sparse_rising": ("q_learning", "sparse", "rising"),
}
LABELS = {"rlearning_fuzzy": "R-learning, fuzzy reward", "qlearning_sparse": "Q-learning, sparse reward",
          "rlearning_sparse": "R-learning, sparse reward", "qlearning_fuzzy": "Q-learning, fuzzy reward",
          "rlearning_outcome": "R-learning, ablation reward (kick_reward_outcome)",
          "rlearning_fuzzy_hand": "R-learning, hand-chosen rule table (kick_reward_hand)",
          "rlearning_fuzzy_rising": "R-learning, fuzzy reward, rising T",
          "qlearning_sparse_rising": "Q-learning, sparse reward, rising T"}
REWARDS: dict[str, tuple[str, Any]] = {"fuzzy": ("kick_reward", kick_features),
                                       "hand": ("kick_reward_hand", kick_features),
                                       "outcome": ("kick_reward_outcome", kick_outcome_features)}
#: the R-learning configuration of each reward (Fig. 4 against Q-learning + sparse)
BY_REWARD = {"fuzzy": "rlearning_fuzzy", "hand": "rlearning_fuzzy_hand", "outcome": "rlearning_outcome",
             "sparse": "rlearning_sparse"}
LEVEL = 0.05  # ρ per episode: "levels off" when the change over the last fifth is within ± this
TEMPERATURES = {"falling": Exponential(0.5, 0.01, 0.9995), "rising": Exponential(0.01, 0.5, 0.9995)}
RHO_STEP, R_STEP = 0.05, 0.2
Q_ALPHA, Q_GAMMA = 0.2, 0.95
EVAL_EVERY, EVAL_REPEATS, EVAL_SEED = 100, 2, 10_000
EXPERT_MARGIN = 1.0
SIMILAR = 1.0  # goals per match: "similar" teams differ by less


class KickRecorder(BaseCallback):
    """Per episode: final ball speed (0 without a final kick), success, ρ and the R-value."""

    def __init__(self, env: RoboCupKickEnv) -> None:
        super().__init__()
        self.env = env
        self.start_states = env.grid.state(env.points, np.zeros_like(env.points))
        self.speed: list[float] = []
        self.success: list[float] = []
        self.rho: list[float] = []
        self.r_value: list[float] = []

    def on_step(self, info: dict[str, Any]) -> bool:
        step = info["info"]  # on_step runs after the env's reset: judge the step by its own obs and info
        if info["obs"] == self.env.grid.gone_state or step["kicks"] >= self.env.max_kicks:
            final = info["action"] == self.env.final_action
            self.speed.append(step["ball_speed"] if final else 0.0)
            self.success.append(float(step["success"]))
            self.rho.append(float(getattr(self.agent, "rho", 0.0)))
            self.r_value.append(float(self.agent.q_table[self.start_states].max(axis=1).mean()))
        return True


def make_learner(config: str, seed: int) -> tuple[Any, RoboCupKickEnv]:
    """The learner and its (unwrapped) kick env for one configuration of Fig. 4."""
    learner, reward, temperature = CONFIGS[config]
    base = RoboCupKickEnv()
    env: Any = base
    if reward in REWARDS:
        name, features = REWARDS[reward]
        env = FuzzyRewardWrapper(base, load_builtin(name), features)
    explore = Boltzmann(TEMPERATURES[temperature])
    if learner == "r_learning":
        return RLearning(env, alpha=R_STEP, beta=RHO_STEP, exploration=explore, seed=seed), base
    return QLearning(env, alpha=Q_ALPHA, gamma=Q_GAMMA, exploration=explore, seed=seed), base


def greedy_performance(table: np.ndarray, repeats: int, seed: int) -> tuple[float, float]:
    """Mean final speed and success rate of the greedy policy of ``table`` (ties at random),
    ``repeats`` noisy episodes from each of the 20 points, all draws from ``seed``."""
    env = RoboCupKickEnv()
    policy, rng = TablePolicy(table), np.random.default_rng(seed)
    env.reset(seed=seed)
    speeds, wins = [], []
    for point in np.repeat(env.points, repeats, axis=0):
        obs, _ = env.reset(options={"ball_pos": point})
        while True:
            a = policy.act(obs, env, rng)
            obs, _, term, trunc, info = env.step(a)
            if term or trunc:
                break
        speeds.append(info["ball_speed"] if a == env.final_action else 0.0)
        wins.append(float(info["success"]))
    return float(np.mean(speeds)), float(np.mean(wins))


@dataclass
class Run:
    """One seed of one configuration: the greedy-success curve and the per-episode records."""

    greedy_success: np.ndarray
    greedy_speed: np.ndarray
    recorder: KickRecorder

    @property
    def auc(self) -> float:
        """Area under the greedy-success curve, per episode of training (0…1)."""
        return float(np.mean((self.greedy_success[1:] + self.greedy_success[:-1]) / 2))


def train(config: str, seed: int, episodes: int, compiled: bool = True) -> Run:
    """Train one learner, evaluating its greedy policy every ``EVAL_EVERY`` episodes:
    ``agent.learn`` with a :class:`KickRecorder` and :func:`greedy_performance`, or
    (``compiled``, the same numbers) their compiled loops in :mod:`fuzzyrl.reproductions.kick_episodes`."""
    agent, base = make_learner(config, seed)
    rec: KickRecorder | CompiledTraining
    if compiled:
        rec = CompiledTraining(agent, base)
        greedy = compiled_greedy_performance
    else:
        rec = KickRecorder(base)
        greedy = greedy_performance

    def learn(n: int) -> None:
        if isinstance(rec, CompiledTraining):
            rec.learn(n)
        else:
            agent.learn(total_episodes=n, callback=rec)

    curve = [greedy(agent.q_table, EVAL_REPEATS, EVAL_SEED)]
    for _ in range(episodes // EVAL_EVERY):
        learn(EVAL_EVERY)
        curve.append(greedy(agent.q_table, EVAL_REPEATS, EVAL_SEED))
    return Run(np.array([c[1] for c in curve]), np.array([c[0] for c in curve]), rec)  # type: ignore[arg-type]


def train_unit(config: str, seed: int, episodes: int) -> dict[str, Any]:
    """One seed of one configuration (a reproduction unit): :func:`train`'s curves and records."""
    r = train(config, seed, episodes)
    return {"greedy_success": r.greedy_success, "greedy_speed": r.greedy_speed, "success": r.recorder.success,
            "rho": r.recorder.rho, "r_value": r.recorder.r_value}  # fmt: skip


@dataclass
class Records:
    """A stored unit's per-episode records, as :class:`KickRecorder` names them."""

    success: list[float]
    rho: list[float]
    r_value: list[float]


def _stored_run(d: dict[str, Any]) -> Run:
    return Run(np.asarray(d["greedy_success"], dtype=np.float64), np.asarray(d["greedy_speed"], dtype=np.float64),
               Records(d["success"], d["rho"], d["r_value"]))  # type: ignore[arg-type]  # fmt: skip


def match_series_unit(plan: str, seed: int, matches: int, practice: int) -> list[int]:
    """One seed of :func:`match_series` against the ``plan`` expert (a reproduction unit)."""
    return match_series(ExpertKicker(plan), seed, matches, practice, KickGame())


def match_series(expert: ExpertKicker, seed: int, matches: int, practice: int, game: KickGame) -> list[int]:
    """Fig. 5 (our reading): goal differences of a team whose table starts as ``expert``'s
    policy and learns ``practice`` episodes after each match, against ``expert``."""
    agent, base = make_learner("rlearning_fuzzy", seed)
    agent.q_table[:] = expert.table(base.grid, EXPERT_MARGIN)
    rng = np.random.default_rng(20_000 + seed)
    practise = CompiledTraining(agent, base)  # agent.learn(total_episodes=practice)'s numbers
    out = []
    for _ in range(matches):
        out.append(game.match(TablePolicy(agent.q_table), expert, rng).difference)
        practise.learn(practice)
    return out


def reward_optima() -> dict[str, Any]:
    """Per reward, the share of the 20 starts whose best plan per step (up to 3 kicks, no noise)
    succeeds, the same for the gain-optimal policy, and the first-kick informativeness."""
    plans = enumerate_plans(RoboCupKickEnv(noise=False), max_kicks=3)
    rewards: dict[str, Any] = {"fuzzy": FuzzyReward(load_builtin("kick_reward"), kick_features),
                               "hand": FuzzyReward(load_builtin("kick_reward_hand"), kick_features),
                               "ablation": FuzzyReward(load_builtin("kick_reward_outcome"), kick_outcome_features),
                               "sparse": lambda obs, info: info["success"].astype(np.float64)}
    out: dict[str, Any] = {"first_kick_informativeness": {}, "first_kick_rewards": {}}
    for name, reward in rewards.items():
        out[f"{name}_reward_optimum_success"] = plans.optimum_success(reward)
        out[f"{name}_reward_gain_optimal_success"] = plans.gain_optimal_success(reward)
        out[f"{name}_reward_optimum_single_kick_starts"] = sum(len(b[0]) == 1 for b in plans.best_plans(reward))
        info = plans.first_kick_informativeness(reward)
        out["first_kick_informativeness"][name] = info.pop("p_good_over_bad")
        out["first_kick_rewards"][name] = info
    return out


@reproduction(
    "kick",
    "RoboCup 2D kick: R-learning with a fuzzy reward vs Q-learning (Zhai et al. 2009)",
    "zhai2009",
    "Zhai, Chen, Li, Guo, IMECS 2009, §III–IV, Figs. 3–5",
    quick_seconds=16,
)
def run(ctx: ReproContext) -> Findings:
    episodes = ctx.budget(1500, 10000)
    seeds = seeds_for(ctx.budget(10, 30))
    matches, practice = ctx.budget((30, 20), (100, 50))
    metrics: dict[str, Any] = {"episodes": episodes, "runs": len(seeds), **reward_optima()}
    runs: dict[str, list[Run]] = {}
    trained = iter(ctx.run_units([Unit(train_unit, {"config": c, "seed": s, "episodes": episodes}, ("rho",))
                                  for c in CONFIGS for s in seeds], "training"))  # fmt: skip
    for config in CONFIGS:
        runs[config] = [_stored_run(next(trained)) for _ in seeds]
        metrics[f"kick_auc_{config}"] = list(mean_ci([r.auc for r in runs[config]]))
        metrics[f"kick_auc_{config}_per_seed"] = [r.auc for r in runs[config]]
        metrics[f"kick_final_success_{config}"] = list(mean_ci([r.greedy_success[-1] for r in runs[config]]))
        metrics[f"kick_final_success_{config}_per_seed"] = [float(r.greedy_success[-1]) for r in runs[config]]
        metrics[f"kick_final_speed_{config}"] = float(np.mean([r.greedy_speed[-1] for r in runs[config]]))
    metrics["kick_auc_by_reward"] = {r: metrics[f"kick_auc_{c}"] for r, c in BY_REWARD.items()}
    x = np.arange(0, episodes + 1, EVAL_EVERY)
    greedy = {c: np.array([r.greedy_success for r in rs]) for c, rs in runs.items()}
    ctx.write_curve("fig4_greedy_success.csv", {"episode": x, **{c: g.mean(axis=0) for c, g in greedy.items()}})
    plot_curves({LABELS[c]: g for c, g in greedy.items() if "rising" not in c}, ctx.figure_path("fig4_greedy.png"),
                x=x, xlabel="training episode", ylabel="greedy success rate (20 starts × 2, noise on)",
                title=f"Kick task, falling temperature ({len(seeds)} seeds, 95% bootstrap band)")
    plot_curves({LABELS[c]: greedy[c] for c in ("rlearning_fuzzy_rising", "qlearning_sparse_rising",
                                                "rlearning_fuzzy", "qlearning_sparse")},
                ctx.figure_path("fig4_temperature.png"), x=x, xlabel="training episode",
                ylabel="greedy success rate", title="Kick task: rising (the paper's) vs falling temperature")
    online = {c: stack_curves([r.recorder.success for r in runs[c]], episodes) for c in ("rlearning_fuzzy",
                                                                                       "qlearning_sparse")}
    plot_curves({LABELS[c]: v for c, v in online.items()}, ctx.figure_path("fig4_online_success.png"),
                xlabel="episode", ylabel="success rate while learning", smooth=100,
                title="Kick task: success of the exploring policy (100-episode moving average)")
    rf = runs["rlearning_fuzzy"]
    rho = stack_curves([r.recorder.rho for r in rf], episodes)
    r_value = stack_curves([r.recorder.r_value for r in rf], episodes)
    ctx.write_curve("fig3_r_value.csv", {"episode": np.arange(1, episodes + 1), "rho": rho.mean(axis=0),
                                         "r_value": r_value.mean(axis=0)})
    plot_curves({"ρ (average reward)": rho, "mean max R(s,·) over start states": r_value},
                ctx.figure_path("fig3_r_value.png"), xlabel="episode", ylabel="value",
                title="R-learning with the fuzzy reward: ρ and R-value")
    early = max(episodes // 20, 1)
    metrics["rlearning_fuzzy_rho_at_5pct"] = float(rho[:, early].mean())
    metrics["rlearning_fuzzy_final_rho"] = float(rho[:, -1].mean())
    metrics["rlearning_fuzzy_rho_change_last_fifth"] = float((rho[:, -1] - rho[:, -(episodes // 5)]).mean())
    metrics["rlearning_fuzzy_rho_at_5pct_per_seed"] = rho[:, early].tolist()
    metrics["rlearning_fuzzy_final_rho_per_seed"] = rho[:, -1].tolist()
    metrics["rlearning_fuzzy_rho_change_last_fifth_per_seed"] = (rho[:, -1] - rho[:, -(episodes // 5)]).tolist()
    # Fig. 5: online learning from an expert's policy, against that expert
    game = KickGame()
    fifth = max(matches // 5, 1)
    series = {}
    plans = ["direct", "two_kick"]
    played = iter(ctx.run_units([Unit(match_series_unit, {"plan": p, "seed": s, "matches": matches,
                                                          "practice": practice}) for p in plans for s in seeds],
                                "match series"))  # fmt: skip
    for plan in plans:
        gd = np.array([next(played) for _ in seeds], dtype=np.float64)
        series[plan] = gd
        metrics[f"goal_difference_vs_{plan}_early"] = list(mean_ci(gd[:, :fifth].mean(axis=1)))
        metrics[f"goal_difference_vs_{plan}_late"] = list(mean_ci(gd[:, -fifth:].mean(axis=1)))
        metrics[f"goal_difference_vs_{plan}_gain"] = list(mean_ci(gd[:, -fifth:].mean(axis=1)
                                                                  - gd[:, :fifth].mean(axis=1)))
        metrics[f"goal_difference_vs_{plan}_by_match"] = gd.mean(axis=0).round(3).tolist()
        metrics[f"goal_difference_vs_{plan}_early_per_seed"] = gd[:, :fifth].mean(axis=1).tolist()
        metrics[f"goal_difference_vs_{plan}_late_per_seed"] = gd[:, -fifth:].mean(axis=1).tolist()
    metrics["goal_difference_two_kick_expert_vs_direct_expert"] = game.average_difference(
        ExpertKicker("two_kick"), ExpertKicker("direct"), 200, 999)
    m = np.arange(1, matches + 1)
    ctx.write_curve("fig5_goal_difference.csv", {"match": m, **{f"vs_{p}": g.mean(axis=0) for p, g in series.items()}})
    plot_curves({f"learning team − {p} expert (started as that expert)": g for p, g in series.items()},
                ctx.figure_path("fig5_goal_difference.png"), x=m, xlabel="match", smooth=5,
                ylabel="goal difference per match", hlines={"even": 0.0},
                title=f"Kick game: {game.possessions} attacks a side, {practice} practice episodes between matches")
    metrics["matches"], metrics["practice_episodes"] = matches, practice
    return Findings(metrics, _comparisons(metrics), _notes(metrics))


def _ci(m: dict[str, Any], key: str) -> Interval:
    lo_mid_hi = m[key]
    return float(lo_mid_hi[0]), float(lo_mid_hi[1]), float(lo_mid_hi[2])


def _auc_row(
    m: dict[str, Any], a: str, b: str, quantity: str, kind: ComparisonKind = "claim", note: str = ""
) -> Comparison:
    ia, ib = _ci(m, f"kick_auc_{a}"), _ci(m, f"kick_auc_{b}")
    return Comparison(quantity, "faster", f"area under the greedy-success curve {fmt_ci(ia)} vs {fmt_ci(ib)}",
                      verdict=verdicts.direction(m[f"kick_auc_{a}_per_seed"], m[f"kick_auc_{b}_per_seed"]),
                      note=note or "area per seed, mean and 95% bootstrap interval over seeds", kind=kind)


def _comparisons(m: dict[str, Any]) -> list[Comparison]:
    fin = {c: _ci(m, f"kick_final_success_{c}") for c in CONFIGS}
    info = m["first_kick_informativeness"]
    rows = [
        Comparison("the default fuzzy reward's best plan per step is the task (every noise-free plan of ≤ 3 kicks "
                   "from the 20 starts)", "— (the paper gives no rule table)",
                   f"succeeds from {m['fuzzy_reward_optimum_success']:.0%} of the starts (hand-chosen table "
                   f"{m['hand_reward_optimum_success']:.0%}, ablation reward "
                   f"{m['ablation_reward_optimum_success']:.0%}, sparse {m['sparse_reward_optimum_success']:.0%})",
                   verdict=verdicts.check(m["fuzzy_reward_optimum_success"] >= 0.9, "the best plan succeeds from ≥ 90% "
                                          "of the starts", "20 starts", f"{m['fuzzy_reward_optimum_success']:.0%}"),
                   note="the rule table is built from the successful plans", kind="sanity"),
        Comparison("the default fuzzy reward tells a first kick that can still succeed from one that cannot", "—",
                   f"P(reward of a good first kick > a bad one) {info['fuzzy']:.3f} (hand-chosen table "
                   f"{info['hand']:.3f}, ablation {info['ablation']:.3f}, sparse {info['sparse']:.3f})",
                   verdict=verdicts.check(info["fuzzy"] > 0.5, "P(good > bad) above one half",
                                          f"{m['first_kick_rewards']['fuzzy']['good']} good vs "
                                          f"{m['first_kick_rewards']['fuzzy']['bad']} bad first kicks",
                                          f"{info['fuzzy']:.3f}"),
                   note="every (start, first kick) of the noise-free plans of ≤ 3 kicks; good: some plan beginning "
                        "with it succeeds; ties count one half", kind="sanity"),
        _auc_row(m, "rlearning_fuzzy", "qlearning_sparse",
                 "Fig. 4: R-learning + fuzzy reward learns faster than Q-learning + sparse reward (falling T)"),
        Comparison("Fig. 4: R-learning + fuzzy reward ends better than Q-learning + sparse reward", "better",
                   f"greedy success at the end {fmt_ci(fin['rlearning_fuzzy'])} vs {fmt_ci(fin['qlearning_sparse'])}",
                   verdict=verdicts.direction(m["kick_final_success_rlearning_fuzzy_per_seed"],
                                              m["kick_final_success_qlearning_sparse_per_seed"]),
                   note="the last point of the greedy-success curve per seed"),
        _auc_row(m, "rlearning_fuzzy_rising", "qlearning_sparse_rising",
                 "Fig. 4, the paper's rising temperature: R-learning + fuzzy learns faster than Q-learning + sparse"),
        _auc_row(m, "rlearning_fuzzy_hand", "qlearning_sparse",
                 "Fig. 4 with the hand-chosen rule table (kick_reward_hand): faster than Q-learning + sparse",
                 "demo", "our ablation: the earlier rule table, which grades a ball held behind as Low"),
        _auc_row(m, "rlearning_outcome", "qlearning_sparse",
                 "Fig. 4 with the ablation reward (kick_reward_outcome): faster than Q-learning + sparse",
                 "demo", "our ablation: a reward over each kick's outcome"),
    ]
    for c, why in (("rlearning_sparse", "the learner alone"), ("qlearning_fuzzy", "the reward alone")):
        rows.append(Comparison(f"control: {LABELS[c]} ({why})", "—",
                               f"area {fmt_ci(_ci(m, f'kick_auc_{c}'))}, final success {fmt_ci(fin[c])}",
                               None, note="no statement in the paper", kind="demo"))
    rf = "rlearning_fuzzy"
    early, final = m[f"{rf}_rho_at_5pct_per_seed"], m[f"{rf}_final_rho_per_seed"]
    rows.append(Comparison("Fig. 3: the R-value curve of R-learning rises", "rises",
                           f"ρ {m[f'{rf}_rho_at_5pct']:.3f} at 5% of training → {m[f'{rf}_final_rho']:.3f} at the end",
                           verdict=verdicts.trend(np.array([0.05, 1.0]), np.column_stack([early, final]),
                                                  claim="rises", kind="first_last"),
                           note="ρ per seed at 5% of training and at the end"))
    rows.append(Comparison("Fig. 3: the R-value curve levels off", "flat at the end",
                           f"change of ρ over the last fifth {m[f'{rf}_rho_change_last_fifth']:+.3f}",
                           verdict=verdicts.equivalence(m[f"{rf}_rho_change_last_fifth_per_seed"], 0.0, LEVEL),
                           note=f"equivalence of the change over the last fifth to 0 within ±{LEVEL:g}"))
    for plan, name in (("direct", "one-kick"), ("two_kick", "two-kick")):
        e, late, gain = (_ci(m, f"goal_difference_vs_{plan}_{k}") for k in ("early", "late", "gain"))
        ep, lp = m[f"goal_difference_vs_{plan}_early_per_seed"], m[f"goal_difference_vs_{plan}_late_per_seed"]
        rows.append(Comparison(f"Fig. 5 vs the {name} expert: early in the series the teams are similar",
                               f"similar (|difference| < {SIMILAR:g} goal)",
                               f"{fmt_ci(e)} goals per match, first fifth of the matches",
                               verdict=verdicts.equivalence(ep, 0.0, SIMILAR),
                               note=f"the learning team starts as this expert's policy; margin ±{SIMILAR:g} goal"))
        rows.append(Comparison(f"Fig. 5 vs the {name} expert: the learning team's advantage grows", "grows",
                               f"first fifth {fmt_ci(e)} → last fifth {fmt_ci(late)}; gain {fmt_ci(gain)}",
                               verdict=verdicts.trend(np.array([0.0, 1.0]), np.column_stack([ep, lp]), claim="rises",
                                                      kind="first_last"),
                               note="goal difference per seed, first fifth against last fifth of the matches"))
        rows.append(Comparison(f"Fig. 5 vs the {name} expert: the advantage becomes clearly positive",
                               "clearly positive", f"last fifth {fmt_ci(late)} goals per match",
                               verdict=verdicts.trend(np.array([0.0, 1.0]), np.column_stack([np.zeros(len(lp)), lp]),
                                                      claim="rises", kind="first_last"),
                               note="the last fifth's goal difference per seed against 0"))
    return rows


def _notes(m: dict[str, Any]) -> str:
    auc = {c: m[f"kick_auc_{c}"][0] for c in CONFIGS}
    return (
        "The paper is garbled: its angle grades '(-180, -90, 90, 180)' are read as sector edges (sector centres -135, "
        "-45, 45, 135 degrees). Its fuzzy reward's inputs are the ball's relative distance and angle; the rule table "
        "and what grades the final kick are not given. Ours (kick_reward.fcl) grades each rule by the share of "
        "successful noise-free plans through it (the procedure is in the file's header): a ball held behind the "
        "player, which every successful three-kick plan passes through, is Medium, where our earlier hand-chosen "
        "table (kick_reward_hand) graded it Low. Its reward of a first kick that can still succeed exceeds that of "
        f"one that cannot with probability {m['first_kick_informativeness']['fuzzy']:.2f} (hand-chosen "
        f"{m['first_kick_informativeness']['hand']:.2f}, kick_reward_outcome "
        f"{m['first_kick_informativeness']['ablation']:.2f}); the plan with the best reward per step succeeds from "
        f"{m['fuzzy_reward_optimum_success']:.0%} of the starts (kick_reward_outcome "
        f"{m['ablation_reward_optimum_success']:.0%}, one failing kick being best from "
        f"{m['ablation_reward_optimum_single_kick_starts']} starts). Whatever R-learning + fuzzy gains over Q-learning "
        "+ sparse follows partly from these choices of ours: the crossed controls separate reward and learner "
        f"(area under the greedy-success curve: R+fuzzy {auc['rlearning_fuzzy']:.2f}, R+hand-chosen table "
        f"{auc['rlearning_fuzzy_hand']:.2f}, R+sparse "
        f"{auc['rlearning_sparse']:.2f}, Q+fuzzy {auc['qlearning_fuzzy']:.2f}, Q+sparse {auc['qlearning_sparse']:.2f}; "
        f"R+ablation reward {auc['rlearning_outcome']:.2f}). The paper raises the Boltzmann temperature during "
        "learning (more random over time); we fall, and run the paper's rising schedule beside it (R+fuzzy "
        f"{auc['rlearning_fuzzy_rising']:.2f}, Q+sparse {auc['qlearning_sparse_rising']:.2f}); the greedy policy is "
        "what we evaluate in both. Its team game is a full Soccer Server match; ours is the abstract KickGame (each "
        "attack ends in a shot whose scoring chance grows with the achieved speed and falls with the direction "
        "error), and our Fig. 5 is a reading: the learning team starts as the expert it plays and learns between "
        "matches. The two-kick expert beats the one-kick expert by "
        f"{m['goal_difference_two_kick_expert_vs_direct_expert']:+.2f} goals per match."
    )
