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

Both run compiled (:class:`CompiledEpisodes`: the robot's kernels, the tabular learner's
choice and update), with the visible loop :func:`run_episode` (the learner's own ``update``)
as the per-step path that gives the same numbers.  "Learned"
(the paper does not define it), two criteria:

* **greedy** — after every episode the greedy policy (lowest index among ties) is run from
  the 32 fixed test starts of :data:`~fuzzyrl.reproductions.robot_common.GOAL_TEST_STARTS`
  (at most 150 steps, 30 m of travel; the farthest start is 7.8 m from the target); the
  episodes to learn are the first episode after which it reaches the target from at least
  90 % of them (each greedy policy is rolled out once: :class:`GreedySuccess`);
* **on-policy** — the episode at which the 20-episode moving average of the reward per step
  (Fig. 2) first comes within 5 % of its plateau (the mean over the last fifth).

Medians over the seeds with 95 % bootstrap intervals.  The absolute counts are demonstration
rows without a verdict (the paper gives neither its sectors, speed, turn angles nor target
size, so our counts cannot test its numbers); the ordering
"more state–action pairs take more episodes" holds only when the intervals separate in that
order.  A sensitivity table reruns the greedy criterion with a smaller target, a smaller
turn angle, and eq. 7 given only at the end (+4 target, −3 collision, 0 otherwise).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from typing import Any

import gymnasium
import numba
import numpy as np

from fuzzyrl.agents import QLearning
from fuzzyrl.agents.compiled import tabular as _fast
from fuzzyrl.agents.exploration import EPSILON_GREEDY, RandomStream, greedy_action
from fuzzyrl.envs.robot import compiled as rk
from fuzzyrl.envs.robot.goal_seeking import RobotGoalSeekingDiscrete
from fuzzyrl.envs.robot.sectors import sector_index
from fuzzyrl.experiments.plots import plot_curves
from fuzzyrl.reproductions import verdicts
from fuzzyrl.reproductions.base import Comparison, Findings, ReproContext, reproduction, seeds_for
from fuzzyrl.reproductions.intervals import Interval, above, median_ci
from fuzzyrl.reproductions.robot_common import GOAL_TEST_STARTS, GreedySuccess, path_figure, plateau_episode, rollout
from fuzzyrl.reproductions.units import Unit
from fuzzyrl.runtime_args import runtime_int
from fuzzyrl.training.streams import UniformBlock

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


@numba.njit(cache=True, nogil=True)
def _compiled_episode(task: Any, st: Any, pose: Any, path: Any, seg: Any, circ: Any, offsets: Any, scratch: Any,
                      obs: Any, turns: Any, grid: Any, q: Any, visits: Any, p: Any, t0: int, decaying: bool,
                      reset: bool, env_u: Any, agent_u: Any,
                      max_steps: int) -> tuple[float, int, int, int]:  # pragma: no cover - compiled
    """:func:`run_episode` compiled: the reset (``reset``: from the env's uniforms ``env_u``,
    :func:`~fuzzyrl.envs.robot.compiled.reset_one_box`), then ε-greedy steps of the robot
    (:func:`~fuzzyrl.envs.robot.compiled.robot_step`) with the tabular learner's choice and
    Q-learning update (:mod:`fuzzyrl.agents.compiled.tabular`), the agent's draws read from ``agent_u``,
    until the episode ends or ``max_steps`` steps.  Returns ``(return, steps, env uniforms
    used, agent uniforms used)``; steps −1: the reset found no start (nothing changed)."""
    prm = _fast.unpack_parameters(p)
    pe = 0
    if reset:
        pe = rk.reset_one_box(task, st, pose, path, seg, circ, offsets, scratch, env_u, runtime_int(0), obs)
        if pe < 0:
            return 0.0, -1, 0, 0
    ring_edges, angle_edges, angle_start, state_off = grid
    s = sector_index(ring_edges, angle_edges, angle_start, state_off, obs[0], obs[1])
    pa = 0
    ret = 0.0
    steps = 0
    while True:
        if decaying:
            n = 0
            for j in range(visits.shape[1]):
                n += visits[s, j]
            eps = DECAY_K / (DECAY_K + float(n))
        else:
            eps = EPSILON
        a, pa = _fast.choose_in_block(q, s, EPSILON_GREEDY, eps, agent_u, pa)
        r, term = rk.robot_step(task, st, pose, path, turns[a], task[rk.TK_MAX_SPEED], seg, circ, offsets,
                                scratch, obs)
        s2 = sector_index(ring_edges, angle_edges, angle_start, state_off, obs[0], obs[1])
        _fast.q_learning_td(q, visits, s, a, r, s2, term, t0 + steps, prm)
        ret = ret + r
        steps += 1
        if term or steps >= max_steps:
            return ret, steps, pe, pa
        s = s2


class CompiledEpisodes:
    """:func:`run_episode` for a Q-learner on a time-limited :class:`RobotGoalSeekingDiscrete`,
    by :func:`_compiled_episode`: the same draws from the env's and the agent's generators, in
    the same order, so the same numbers as the per-step loop (tested); a reset that finds no
    start within the uniforms given is done by the env itself."""

    def __init__(self, agent: QLearning, env: Any, exploration: str) -> None:
        self.agent, self.env, self.raw = agent, env, env.unwrapped
        self.decaying = exploration != "epsilon"
        self.task = rk.task_vector(self.raw, rk.GOAL)
        self.arrays = rk.episode_arrays(self.raw)
        self.scratch = np.empty(2 * self.arrays[4].shape[0] + 3)
        self.obs = np.empty(rk.OBS_SIZE[rk.GOAL])
        self.turns = np.asarray(self.raw.turns, dtype=np.float64)
        self.max_steps = int(env._max_episode_steps)
        assert isinstance(agent.rng, np.random.Generator)
        self.env_u = UniformBlock(self.raw.np_random, 3 * rk.RESET_ATTEMPTS)
        self.agent_u = UniformBlock(agent.rng, _fast.AGENT_DRAWS * self.max_steps)

    def __call__(self) -> tuple[float, int]:
        """One learning episode; returns its return and length."""
        agent, raw = self.agent, self.raw
        st = rk.read_state(raw)
        pose, path, seg, circ, offsets = self.arrays
        for reset in (True, False):
            if not reset:  # no start within the uniforms given: the env's own reset
                self.env.reset()
                st = rk.read_state(raw)
                rk.observe(rk.GOAL, st, self.obs)
            ret, steps, pe, pa = _compiled_episode(
                self.task, st, pose, path, seg, circ, offsets, self.scratch, self.obs, self.turns,
                raw.grid.arrays, agent.q_table, agent.visits, agent.packed_parameters(), agent.num_timesteps,
                self.decaying, reset, self.env_u.draw(self.env_u.buf.size, reset),
                self.agent_u.draw(self.agent_u.buf.size), self.max_steps)  # fmt: skip
            self.env_u.settle(pe)
            if steps >= 0:
                break
        self.agent_u.settle(pa)
        rk.write_state(raw, st)
        agent.num_timesteps += steps
        return ret, steps


@numba.njit(cache=True, nogil=True)
def _greedy_reached(task: Any, st: Any, pose: Any, path: Any, seg: Any, circ: Any, offsets: Any, scratch: Any,
                    obs: Any, turns: Any, grid: Any, actions: Any, start: Any,
                    max_steps: int) -> bool:  # pragma: no cover - compiled
    """:func:`~fuzzyrl.reproductions.robot_common.rollout` of the greedy policy ``actions``
    (one per state) from the pose ``start`` on the env whose arrays these are: whether the
    target is reached within ``max_steps`` steps."""
    pose[0] = start[0]
    pose[1] = start[1]
    pose[2] = rk.wrap(start[2])
    st[rk.ST_STEPS] = 0.0
    st[rk.ST_COLLISIONS] = 0.0
    st[rk.ST_COLLIDED] = 0.0
    st[rk.ST_REACHED] = 0.0
    path[0, 0] = pose[0]
    path[0, 1] = pose[1]
    st[rk.ST_PATH_LEN] = 1.0
    rk.measure(task, st, pose, seg, circ, offsets, scratch)
    rk.observe(rk.GOAL, st, obs)
    ring_edges, angle_edges, angle_start, state_off = grid
    for _ in range(max_steps):
        s = sector_index(ring_edges, angle_edges, angle_start, state_off, obs[0], obs[1])
        _, term = rk.robot_step(task, st, pose, path, turns[actions[s]], task[rk.TK_MAX_SPEED], seg, circ, offsets,
                                scratch, obs)
        if term:
            return st[rk.ST_REACHED] != 0.0
    return False


class CompiledGreedySuccess(GreedySuccess):
    """:class:`~fuzzyrl.reproductions.robot_common.GreedySuccess` for the greedy policy of a
    Q-table (its key: the first maximum of each row), each rollout by :func:`_greedy_reached`."""

    def __init__(self, env: RobotGoalSeekingDiscrete, starts: Any, max_steps: int) -> None:
        super().__init__(env, starts, max_steps)
        for p in starts:  # the env's own check of every start pose, once
            env.reset(options={"pose": tuple(p)})
        self._starts = np.asarray(starts, dtype=np.float64)
        self._task = rk.task_vector(env, rk.GOAL)
        self._arrays = rk.episode_arrays(env)
        self._scratch = np.empty(2 * self._arrays[4].shape[0] + 3)
        self._obs = np.empty(rk.OBS_SIZE[rk.GOAL])
        self._turns = np.asarray(env.turns, dtype=np.float64)

    def _reached(self, key: np.ndarray, policy: Callable[[Any], Any]) -> Iterator[bool]:
        actions = np.ascontiguousarray(key, dtype=np.int64)
        st = rk.read_state(self.env)
        try:
            for start in self._starts:
                yield bool(_greedy_reached(self._task, st, *self._arrays, self._scratch, self._obs,  # type: ignore[call-arg,arg-type]
                                           self._turns, self.env.grid.arrays, actions, start, self.max_steps))
        finally:  # also when passes() stops early
            rk.write_state(self.env, st)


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
                       until_learned: bool = False, compiled: bool = True, **world: Any) -> Table1Run:
    """Train for ``episodes`` episodes (or ``until_learned``), running the greedy test before
    training and after every episode until it passes, and once more at the end.  The episodes
    run compiled (:class:`CompiledEpisodes`), or with ``compiled=False`` in the per-step loop
    :func:`run_episode`: the same numbers."""
    env = gymnasium.wrappers.TimeLimit(RobotGoalSeekingDiscrete(n_states, n_actions, **world), MAX_STEPS)
    test = (CompiledGreedySuccess if compiled else GreedySuccess)(
        RobotGoalSeekingDiscrete(n_states, n_actions, **world), GOAL_TEST_STARTS, TEST_STEPS)
    agent = QLearning(env, alpha=ALPHA, gamma=GAMMA, seed=seed)
    env.reset(seed=seed)
    eps = epsilon_of(exploration, agent)
    episode = CompiledEpisodes(agent, env, exploration) if compiled else lambda: run_episode(agent, env, eps)

    def passes() -> bool:
        return test.passes(agent.q_table.argmax(axis=1), _greedy(agent), LEARNED)

    learned = 0.0 if passes() else math.inf
    per_step = []
    for k in range(1, episodes + 1):
        ret, steps = episode()
        per_step.append(ret / steps)
        if math.isinf(learned) and passes():
            learned = float(k)
            if until_learned:
                break
    return Table1Run(agent, learned, test(agent.q_table.argmax(axis=1), _greedy(agent)), np.asarray(per_step))


def table1_unit(n_states: int, n_actions: int, seed: int, episodes: int, exploration: str = "epsilon",
                until_learned: bool = False, world: dict[str, Any] | None = None) -> dict[str, Any]:
    """One seed of :func:`train_and_evaluate` as a reproduction unit: its figures and Q-table."""
    r = train_and_evaluate(n_states, n_actions, seed, episodes, exploration, until_learned, **(world or {}))
    return {"greedy_episodes": r.greedy_episodes, "final_success": r.final_success,
            "reward_per_step": r.reward_per_step, "q_table": r.agent.q_table}  # fmt: skip


@dataclass
class StoredRun:
    """A :func:`table1_unit`'s result, as the analysis reads it."""

    greedy_episodes: float
    final_success: float
    reward_per_step: np.ndarray
    q_table: np.ndarray

    @classmethod
    def of(cls, d: dict[str, Any]) -> StoredRun:
        arr = np.asarray
        return cls(float(d["greedy_episodes"]), float(d["final_success"]),
                   arr(d["reward_per_step"], dtype=np.float64), arr(d["q_table"], dtype=np.float64))  # fmt: skip

    @property
    def on_policy_episodes(self) -> float:
        return plateau_episode(self.reward_per_step)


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
    quick_seconds=16,
)
def run(ctx: ReproContext) -> Findings:
    seeds = seeds_for(ctx.budget(20, 30))
    sens_seeds = seeds_for(ctx.budget(10, 20))
    episodes = ctx.budget(100, 2000)
    metrics: dict[str, Any] = {"runs": len(seeds), "episodes": episodes, "decay_k": DECAY_K}
    cis: dict[str, list[Interval]] = {}
    main: dict[str, list[StoredRun]] = {}
    grid = [(kind, ns, na) for kind in ("epsilon", "decaying") for ns, na in SETS]
    sens_grid = [(label, ns, na) for label in SENSITIVITY for ns, na in SETS]
    units = [Unit(table1_unit, {"n_states": ns, "n_actions": na, "seed": s, "episodes": episodes,
                                "exploration": kind}, ("greedy_episodes",)) for kind, ns, na in grid for s in seeds]
    units += [Unit(table1_unit, {"n_states": ns, "n_actions": na, "seed": s, "episodes": episodes,
                                 "exploration": "epsilon", "until_learned": True, "world": SENSITIVITY[label]},
                   ("greedy_episodes",)) for label, ns, na in sens_grid for s in sens_seeds]  # fmt: skip
    done = iter([StoredRun.of(d) for d in ctx.run_units(units, "seeds of the state/action sets")])
    for kind, ns, na in grid:
        runs = [next(done) for _ in seeds]
        if kind == "epsilon":
            main[f"{ns}x{na}"] = runs
        for crit in ("greedy", "on_policy"):
            ci = median_ci([getattr(r, f"{crit}_episodes") for r in runs])
            cis.setdefault(f"{crit}_{kind}", []).append(ci)
            metrics[f"episodes_to_learn_{crit}_{kind}_{ns}x{na}"] = [getattr(r, f"{crit}_episodes") for r in runs]
    sens: dict[str, list[Interval]] = {}
    for label, _, _ in sens_grid:
        sens.setdefault(label, []).append(median_ci([next(done).greedy_episodes for _ in sens_seeds]))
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
            "no verdict: the paper does not define its world; the four layouts are ours", kind="demo"))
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
    n_starts = len(GOAL_TEST_STARTS)
    reached = int(round(sum(r.final_success * n_starts for r in main["9x3"])))
    n_greedy = n_starts * len(main["9x3"])
    comparisons.append(Comparison(
        "the learned robot reaches the target from every start (Fig. 1)", "yes",
        f"{metrics['final_success_9x3']:.0%} of test starts (9 states / 3 actions, mean of {len(seeds)} seeds)",
        verdict=verdicts.proportion(reached, n_greedy, LEARNED, unit="greedy runs (seeds × starts)"),
        note=f"the final greedy policy from each of the {n_starts} test starts of every seed; the claim is read as "
             f"a success rate of at least {LEARNED:.0%} (Fig. 1 shows paths from a few starts)"))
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


def _pictures(ctx: ReproContext, main: dict[str, list[StoredRun]], episodes: int) -> None:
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
    q = main["9x3"][0].q_table
    runs_after = [rollout(env, lambda obs: int(np.argmax(q[int(obs)])), p, max_steps=MAX_STEPS)
                  for p in GOAL_TEST_STARTS[::4]]
    path_figure([(env, runs_after, f"greedy paths after {episodes} episodes (9 states, 3 actions)")],
                ctx.figure_path("paths.png"))
