"""Active perception on a world with perceptual aliasing (RL survey §5, Whitehead & Ballard).

The survey's claims (qualitative; no numbers): under a fixed indexical representation
perceptual aliasing confuses the learner ("local maxima in the evaluation function"); a
perceptual cycle that picks an unambiguous representation solves tasks "at which the
general algorithms ... failed", and the agent "learns to focus its attention on the
objects which are relevant".  On :class:`~fuzzyrl.envs.perception.AliasingWorld` we train
the Lion-algorithm learner and Q-learning through one fixed marker configuration (a learner
that cannot choose what it perceives), plus Q-learning on the complete world state (the
large input space active perception avoids), and measure greedy success rate and steps to
the goal on fresh episodes.  The complete-state learner runs twice: with the same steps,
and with steps in proportion to its state count (30,000 reachable world states against the
active learner's 100 internal ones, so 300 times as many).  It learns on the world's
transition tables (:func:`full_state_world`, built from the env's own ``step``), so that the
compiled loop can take the long budget.

The fixed sensor's failure holds by construction (its marker is on R, it cannot see B), and
so does most of the "active vs fixed" gap: those rows are sanity checks; the claims are that
the active learner succeeds, attends to the target and, with its compact input space, learns
in fewer steps: the steps until its greedy policy first succeeds in ≥ 90% of
``CRITERION_EPISODES`` fresh episodes (checked at ``CHECKS`` points), against the
complete-state learner's (checked on a geometric grid up to its proportional budget).  At the
same small budget the complete-state learner has not visited most of its states, so "the
compact space wins at 20,000 steps" holds by construction and is shown only as a demo.
"""

from __future__ import annotations

import dataclasses
import functools
import math
from collections.abc import Callable
from typing import Any

import gymnasium
import numpy as np
from gymnasium.wrappers import TimeLimit

from fuzzyrl.agents import EpsilonGreedy, QLearning
from fuzzyrl.agents.active_perception import ActivePerception
from fuzzyrl.envs.perception import AliasingWorld, FixedPerception
from fuzzyrl.envs.tabular import TabularEnv, TransitionTables
from fuzzyrl.experiments.plots import plot_curves
from fuzzyrl.reproductions import verdicts
from fuzzyrl.reproductions.base import Comparison, Findings, ReproContext, reproduction, seeds_for, stack_curves
from fuzzyrl.reproductions.units import Unit

ENV_ID = "fuzzyrl/AliasingWorld-v0"
GAMMA, EPSILON, Q_ALPHA = 0.9, 0.1, 0.1
EVAL_EPISODES = 200
EVAL_SEED = 10_000
#: steps to criterion: the greedy policy succeeds in ≥ CRITERION of CRITERION_EPISODES episodes
CRITERION, CRITERION_EPISODES = 0.9, 50
CHECKS = 20  # checkpoints of the active learner (every steps / CHECKS) and of the complete-state one


def evaluate(policy: Callable[[Any], int], seed: int, episodes: int = EVAL_EPISODES) -> tuple[float, float]:
    """Greedy success rate and mean steps per episode over ``episodes`` fresh episodes
    (an episode that fails counts its steps too, at most 50)."""
    env = gymnasium.make(ENV_ID)
    obs, _ = env.reset(seed=seed)
    wins, steps = 0, []
    for _ in range(episodes):
        k = 0
        while True:
            obs, r, term, trunc, _ = env.step(policy(obs))
            k += 1
            if term or trunc:
                wins += float(r) > 0
                steps.append(k)
                obs, _ = env.reset()
                break
    return wins / episodes, float(np.mean(steps))


def learn_to_criterion(
    agent: Any, checkpoints: np.ndarray, policy: Callable[[Any], int], seed: int, **learn: Any
) -> float:
    """Train ``agent`` through ``checkpoints`` (cumulative steps; a later ``learn`` call
    continues the earlier one) and return the first checkpoint at which ``policy`` succeeds
    in ≥ :data:`CRITERION` of :data:`CRITERION_EPISODES` fresh episodes (``inf``: not within
    the last checkpoint; training then stops at the last one)."""
    done, first = 0, math.inf
    for cp in checkpoints:
        agent.learn(int(cp) - done, **learn)
        done = int(cp)
        if math.isinf(first) and evaluate(policy, seed, CRITERION_EPISODES)[0] >= CRITERION:
            first = float(cp)
    return first


def full_state_tables(height: int = 5, width: int = 5) -> tuple[TransitionTables, np.ndarray]:
    """:func:`build_full_state_tables`, built once per process and size (about 7 s of ``step``
    calls for the 5 × 5 world, the same for every seed); each call gets its own copy."""
    tables, dims = _full_state_tables(height, width)
    fields = {f.name: getattr(tables, f.name).copy() for f in dataclasses.fields(tables)}
    return TransitionTables(**fields), dims.copy()


@functools.lru_cache(maxsize=2)
def _full_state_tables(height: int, width: int) -> tuple[TransitionTables, np.ndarray]:
    return build_full_state_tables(height, width)


def build_full_state_tables(height: int = 5, width: int = 5) -> tuple[TransitionTables, np.ndarray]:
    """The AliasingWorld as transition tables over its complete state (the flat index of the
    MultiDiscrete observation), each outcome found by putting the env in the state and calling
    its ``step``.  The agent may stand on an object (it must, to grab it); codes with two
    objects on one cell never occur and are self-loops.  Episodes start uniformly over the
    states with the agent and the objects on distinct cells, as ``reset`` does.  Returns the
    tables and the observation radices (``np.ravel_multi_index`` of an observation gives its
    state).  The state is set on the env's attributes: ``set_state`` refuses an agent on an
    object."""
    world = AliasingWorld(height=height, width=width)
    world.reset(seed=0)  # a step needs a reset first; every state below is then set by hand
    dims = np.asarray([world.height, world.width] * (world.n_objects + 1) + [world.n_objects])
    n_s, n_a = int(np.prod(dims)), 5  # north, east, south, west, grab
    nxt = np.repeat(np.arange(n_s, dtype=np.int64)[:, None, None], n_a, axis=1)
    rew = np.zeros((n_s, n_a, 1))
    term = np.zeros((n_s, n_a, 1), dtype=np.bool_)
    starts = []
    for s in range(n_s):
        o = np.unravel_index(s, dims)
        cells = [(int(o[i]), int(o[i + 1])) for i in range(0, len(o) - 1, 2)]
        if len(set(cells[1:])) != len(cells) - 1:
            continue
        if cells[0] not in cells[1:]:
            starts.append(s)
        for a in range(n_a):
            world.agent, world.objects, world.target = cells[0], cells[1:], int(o[-1])
            obs, r, done, _, _ = world.step(a)
            nxt[s, a, 0], rew[s, a, 0], term[s, a, 0] = np.ravel_multi_index(tuple(obs), dims), r, done
    ones = np.ones((n_s, n_a, 1))
    start = np.asarray(starts, dtype=np.int64)
    init_cum = np.arange(1, len(start) + 1) / len(start)
    init_cum[-1] = 1.0
    tables = TransitionTables(np.ones((n_s, n_a), np.int64), nxt, ones, ones.copy(), rew, term, start, init_cum)
    return tables, dims


def reachable_states(dims: np.ndarray) -> int:
    """World states that can occur: objects on distinct cells, the agent anywhere, any light."""
    cells, n_obj = int(dims[0] * dims[1]), len(dims) // 2 - 1
    return cells * math.perm(cells, n_obj) * int(dims[-1])


def full_state_env(tables: TransitionTables) -> TimeLimit:
    """A Gymnasium env on :func:`full_state_tables` with the registered 50-step limit."""
    return TimeLimit(TabularEnv(tables), max_episode_steps=50)


def greedy(agent: Any, view: FixedPerception | None = None) -> Callable[[Any], int]:
    """The agent's deterministic policy on world states (seen through ``view`` if given)."""

    def policy(obs: Any) -> int:
        return int(agent.predict(obs if view is None else view.observation(obs))[0])

    return policy


def greedy_full_state(agent: QLearning, dims: np.ndarray) -> Callable[[Any], int]:
    """The complete-state learner's greedy policy on world observations."""

    strides = np.array([int(np.prod(dims[i + 1:])) for i in range(len(dims))], dtype=np.int64)  # C order

    def policy(obs: Any) -> int:  # np.ravel_multi_index's index, then the row's first maximum
        return int(agent.q_table[int(np.asarray(obs, dtype=np.int64) @ strides)].argmax())

    return policy


def attention_on_target(agent: ActivePerception, seed: int, n: int = 500) -> float:
    """Fraction of random world states where the greedy perceptual cycle's lion is the
    marker on the target (the one unambiguous configuration)."""
    env = gymnasium.make(ENV_ID)
    hits = 0
    for i in range(n):
        obs, info = env.reset(seed=seed + i)
        cands = agent.candidates(obs)
        lion = cands[int(np.argmax([agent.q_table[s].max() for s in cands]))]
        hits += lion // agent.n_views == info["target"]
    return hits / n


def seed_unit(seed: int, steps: int) -> dict[str, Any]:
    """One seed of the three learners (a reproduction unit): each one's (success rate, steps per
    episode), episode returns and steps to the criterion, the active learner's attention on the
    target and its number of internal states."""
    results: dict[str, Any] = {}
    returns: dict[str, Any] = {}
    to_criterion: dict[str, float] = {}
    tables, dims = full_state_tables()
    reachable = reachable_states(dims)
    active_checks = np.arange(1, CHECKS + 1) * (steps // CHECKS)
    ap = ActivePerception(gymnasium.make(ENV_ID), gamma=GAMMA, exploration=EPSILON, seed=seed)
    to_criterion["active"] = learn_to_criterion(ap, active_checks, greedy(ap), EVAL_SEED + 7 * seed)
    results["active"] = evaluate(greedy(ap), EVAL_SEED + seed)
    returns["active"] = list(ap.episode_returns)
    attention = attention_on_target(ap, EVAL_SEED + 1000 * seed)
    view = FixedPerception(gymnasium.make(ENV_ID), config=0)
    fx = QLearning(view, alpha=Q_ALPHA, gamma=GAMMA, exploration=EpsilonGreedy(EPSILON), seed=seed)
    fx.learn(steps, fast_path=False)
    results["fixed"] = evaluate(greedy(fx, view), EVAL_SEED + seed)
    returns["fixed"] = list(fx.episode_returns)
    internal = ap.q_table.shape[0]
    # one complete-state run, checked on a geometric grid; its state at ``steps`` is the
    # same-steps learner (a later learn() continues the earlier one)
    budget = steps * reachable // internal
    full = QLearning(full_state_env(tables), alpha=Q_ALPHA, gamma=GAMMA, exploration=EpsilonGreedy(EPSILON),
                     seed=seed)  # fmt: skip
    grid = np.unique(np.round(np.geomspace(steps // CHECKS, budget, 2 * CHECKS)).astype(np.int64))
    first_part = grid[grid <= steps]
    policy = greedy_full_state(full, dims)
    reached = learn_to_criterion(full, first_part, policy, EVAL_SEED + 7 * seed, fast_path=True)
    if first_part[-1] < steps:
        full.learn(steps - int(first_part[-1]), fast_path=True)
    results["full_state"] = evaluate(policy, EVAL_SEED + seed)
    returns["full_state"] = list(full.episode_returns)
    rest = learn_to_criterion(full, grid[grid > steps] - steps, policy, EVAL_SEED + 7 * seed, fast_path=True)
    to_criterion["full_state"] = reached if math.isfinite(reached) else rest + steps
    results["full_state_proportional"] = evaluate(policy, EVAL_SEED + seed)
    # the same learner continued: its first episodes are the same-steps run's, and the curves are
    # cut to the shortest run's episodes, so the million or so after those are not kept
    returns["full_state_proportional"] = list(full.episode_returns)[: len(returns["full_state"])]
    return {"results": results, "returns": returns, "attention": attention, "to_criterion": to_criterion,
            "internal": internal}


@reproduction(
    "active_perception",
    "Active perception vs a fixed sensor on a world with perceptual aliasing (RL survey §5)",
    "rl_survey",
    "RL survey §5, Fig. 6; Whitehead & Ballard 1991 (Lion algorithm)",
    quick_seconds=53,
)
def run(ctx: ReproContext) -> Findings:
    n_runs = ctx.budget(5, 20)
    steps = ctx.budget(20_000, 100_000)
    seeds = seeds_for(n_runs)
    results: dict[str, list[tuple[float, float]]] = {"active": [], "fixed": [], "full_state": [],
                                                     "full_state_proportional": []}  # fmt: skip
    returns: dict[str, list[list[float]]] = {k: [] for k in results}
    attention: list[float] = []
    to_criterion: dict[str, list[float]] = {"active": [], "full_state": []}
    _, dims = full_state_tables()
    reachable = reachable_states(dims)
    internal = None
    workers = ctx.budget(1, 2)  # without --executor/--workers: --full runs two seeds at a time
    for u in ctx.run_units([Unit(seed_unit, {"seed": s, "steps": steps}, ("results", "returns")) for s in seeds],
                           "seeds", workers):
        for k in results:
            results[k].append(tuple(u["results"][k]))
            returns[k].append(u["returns"][k])
        attention.append(u["attention"])
        for k in to_criterion:
            to_criterion[k].append(u["to_criterion"][k])
        internal = u["internal"]
    metrics: dict[str, Any] = {"runs": n_runs, "steps": steps, "eval_episodes": EVAL_EPISODES,
                               "active_internal_states": internal, "full_state_reachable_states": reachable,
                               "full_state_proportional_steps": steps * reachable // (internal or 1)}  # fmt: skip
    for k, rows in results.items():
        metrics[f"{k}_success_rate"] = float(np.mean([r[0] for r in rows]))
        metrics[f"{k}_steps_per_episode"] = float(np.mean([r[1] for r in rows]))
    metrics["active_attention_on_target"] = float(np.mean(attention))
    metrics["active_attention_on_target_per_run"] = attention
    for k, rows in results.items():
        metrics[f"{k}_success_rate_per_run"] = [r[0] for r in rows]
    for k, v in to_criterion.items():
        metrics[f"{k}_steps_to_criterion"] = [None if math.isinf(x) else x for x in v]
    curves = {k: stack_curves(v) for k, v in returns.items()}
    n_ep = min(c.shape[1] for c in curves.values())
    ctx.write_curve("success.csv", {"episode": np.arange(1, n_ep + 1),
                                    **{f"{k}_mean": c[:, :n_ep].mean(0) for k, c in curves.items()}})  # fmt: skip
    plot_curves(
        {"active perception (Lion)": curves["active"][:, :n_ep], "fixed sensor, Q-learning": curves["fixed"][:, :n_ep],
         "complete state, Q-learning": curves["full_state"][:, :n_ep]},
        ctx.figure_path("success.png"), xlabel="episode", ylabel="success (online, exploring)", smooth=50,
        ylim=(0, 1.05), title=f"Aliasing world, {steps} steps per run ({n_runs} runs, 50-episode average)",
    )  # fmt: skip
    a, f, u = (metrics[f"{k}_success_rate"] for k in ("active", "fixed", "full_state"))
    up = metrics["full_state_proportional_success_rate"]
    att = metrics["active_attention_on_target"]
    ratio = metrics["full_state_proportional_steps"] // steps
    rates = {k: np.asarray(metrics[f"{k}_success_rate_per_run"]) for k in results}
    crit = {k: np.asarray(v) for k, v in to_criterion.items()}

    def med(x: np.ndarray) -> str:
        return "∞" if math.isinf(float(np.median(x))) else f"{np.median(x):,.0f}"

    crit_txt = (
        f"median steps {med(crit['active'])} vs {med(crit['full_state'])} (runs reaching it: "
        f"{int(np.isfinite(crit['active']).sum())} and {int(np.isfinite(crit['full_state']).sum())} of {n_runs})"
    )
    comparisons = [
        Comparison("active perception completes the task (greedy success rate within 0.1 of 1)",
                   "tasks the general algorithms failed were completed", f"{a:.2f}",
                   verdict=verdicts.equivalence(rates["active"], 1.0, 0.1, unit="runs"),
                   note=f"per run over {EVAL_EPISODES} fresh episodes"),
        Comparison("greedy success rate: active perception vs fixed sensor",
                   "active succeeds where fixed-representation learners fail", f"{a:.2f} vs {f:.2f}",
                   verdict=verdicts.direction(rates["active"], rates["fixed"], unit="runs"),
                   note="the fixed marker cannot see B: it can be right only when R is the target", kind="sanity"),
        Comparison("steps per episode: active vs fixed sensor", "not stated",
                   f"{metrics['active_steps_per_episode']:.1f} vs {metrics['fixed_steps_per_episode']:.1f}",
                   kind="demo"),
        Comparison("the agent learns to attend to the relevant object (lion on the target within 0.1 of always)",
                   "yes", f"lion on the target in {att:.0%} of states",
                   verdict=verdicts.equivalence(attention, 1.0, 0.1, unit="runs")),
        Comparison(f"compact internal space learns in fewer steps than the complete state (steps until the greedy "
                   f"policy succeeds in ≥ {CRITERION:.0%} of {CRITERION_EPISODES} episodes)",
                   "implied (\"a more compact input space\")", crit_txt,
                   verdict=verdicts.direction(crit["active"], crit["full_state"], higher_is_better=False, unit="runs"),
                   note=f"∞: not within the budget ({steps:,} steps active, {ratio}× that for the complete state)"),
        Comparison("compact internal space vs the complete state at the same steps (greedy success rate)",
                   "true by construction at this budget", f"{a:.2f} vs {u:.2f} after {steps:,} steps", kind="demo"),
        Comparison(f"complete state with steps in proportion to its states ({ratio}× the steps)",
                   "not stated (the cost the compact space avoids)",
                   f"{up:.2f} after {metrics['full_state_proportional_steps']:,} steps vs active {a:.2f} after "
                   f"{steps:,}", kind="demo"),
    ]  # fmt: skip
    notes = (
        "The survey describes the architecture only; the world (a torus with two coloured objects and a light "
        "naming the target), the Lion algorithm's details (suppression of over-estimates, W&B 1991) and the "
        "budgets are our choices. The fixed-sensor learner attends to object R always: it is right in the "
        "episodes where R is the target (about half) and can only find B by chance. Q-learning on the "
        "complete world state has 30,000 reachable states (31,250 observation codes) and, within the same "
        "steps, has not visited most of them; with steps in proportion to its state count it is given the "
        "same number of steps per state as the active learner has per internal state. The complete-state "
        "learner runs on the world's transition tables (the compiled loop), built by stepping the env itself; "
        "its episodes start uniformly over the reachable states as the env's reset does, from its own "
        "generator's draws, so its runs are not the same trajectories as a run on the env. The figure shows "
        "the same-steps runs; the proportional-budget learner is the same-steps run of its seed, continued."
    )
    return Findings(metrics, comparisons, notes)
