"""Dyna-Q / Dyna-Q+: model and τ bookkeeping by hand, planning counts and draws, the bonus,
golden trajectories of both paths, Q* of a corridor solved by hand, refusals of subclasses
and step sizes the compiled update cannot make, save/load resume, bad parameters."""

from __future__ import annotations

import math

import golden_runs
import gymnasium as gym
import numpy as np
import pytest

import fuzzyrl  # noqa: F401
from fuzzyrl.agents import (
    Boltzmann,
    DynaQ,
    DynaQPlus,
    Linear,
    QLearning,
    ScriptedStream,
    agent_class,
)
from fuzzyrl.envs.grid.changing_maze import BlockingMaze, ShortcutMaze
from fuzzyrl.envs.grid.maze import MazeWorld
from fuzzyrl.errors import ConfigError
from fuzzyrl.persistence.checkpoint import env_state, restore_env_state

UP, DOWN, RIGHT, LEFT = 0, 1, 2, 3


def test_registered_by_name() -> None:
    assert agent_class("dyna_q") is DynaQ and agent_class("dyna_q_plus") is DynaQPlus


def test_model_and_tau_by_hand_on_a_tiny_maze() -> None:
    # the corridor "S.D": states 0, 1, 2 (D); driven through update(), no planning
    agent = DynaQ(None, n_states=3, n_actions=4, n_planning=0, seed=0)
    agent.update(0, RIGHT, 0.0, 1, False)
    agent.update(1, LEFT, 0.0, 0, False)
    agent.update(0, RIGHT, 0.0, 1, False)
    agent.update(1, RIGHT, 1.0, 2, True)
    assert agent.model_steps == 4 and agent.n_model_pairs == 3
    assert agent.planning_pairs[:3].tolist() == [0 * 4 + RIGHT, 1 * 4 + LEFT, 1 * 4 + RIGHT]
    assert agent.model_next[0, RIGHT] == 1 and agent.model_next[1, RIGHT] == 2 and agent.model_next[0, UP] == -1
    assert agent.model_terminal[1, RIGHT] and agent.model_reward[1, RIGHT] == 1.0
    assert agent.last_tried[0, RIGHT] == 3 and agent.last_tried[1, LEFT] == 2 and agent.last_tried[1, RIGHT] == 4
    assert agent.tau()[0, RIGHT] == 1 and agent.tau()[1, LEFT] == 2 and agent.tau()[1, RIGHT] == 0
    # a world that changes: trying the pair again overwrites its model entry
    agent.update(0, RIGHT, 0.0, 0, False)
    assert agent.model_next[0, RIGHT] == 0 and agent.n_model_pairs == 3


def test_dyna_q_plus_plans_the_untried_actions_of_visited_states() -> None:
    agent = DynaQPlus(None, n_states=3, n_actions=4, n_planning=0, seed=0)
    agent.update(0, RIGHT, 0.0, 1, False)
    assert agent.n_model_pairs == 4 and agent.planning_pairs[:4].tolist() == [0, 1, 2, 3]
    assert agent.model_next[0].tolist() == [0, 0, 1, 0] and agent.model_reward[0].tolist() == [0.0] * 4
    agent.update(1, LEFT, 0.0, 0, False)
    assert agent.n_model_pairs == 8 and agent.model_next[1].tolist() == [1, 1, 1, 0]
    assert agent.tau()[0].tolist() == [2, 2, 1, 2]  # never tried: counted from step 0


def test_planning_update_counts_and_draws() -> None:
    env = MazeWorld(map="dyna", goal_mode="terminate")
    agent = DynaQ(env, exploration="greedy", n_planning=7, seed=1)
    agent.update(env.state(2, 0), UP, 0.0, env.state(1, 0), False)
    agent.update(env.state(1, 0), UP, 0.0, env.state(0, 0), False)
    assert agent.visits.sum() == 2 * (1 + 7)
    ref = np.random.Generator(np.random.PCG64(np.random.SeedSequence(1).spawn(2)[0]))
    ref.random(14)  # one draw per planning update, nothing else (update() selects no action)
    assert agent.rng.random() == ref.random()


def test_the_bonus_enters_planning_as_kappa_sqrt_tau() -> None:
    kappa = 0.01
    agent = DynaQPlus(None, n_states=2, n_actions=1, alpha=1.0, gamma=0.0, n_planning=1, kappa=kappa, seed=0)
    agent.rng = ScriptedStream([0.0], cycle=True)  # planning always takes the first pair, (0, 0)
    agent.update(0, 0, 0.5, 1, True)
    assert agent.q_table[0, 0] == 0.5  # τ = 0 right after the real step
    for k in range(2, 6):
        agent.update(1, 0, 0.0, 0, True)
        assert agent.q_table[0, 0] == 0.5 + kappa * math.sqrt(k - 1)
    plain = DynaQ(None, n_states=2, n_actions=1, alpha=1.0, gamma=0.0, n_planning=1, seed=0)
    plain.rng = ScriptedStream([0.0], cycle=True)
    plain.update(0, 0, 0.5, 1, True)
    plain.update(1, 0, 0.0, 0, True)
    assert plain.q_table[0, 0] == 0.5  # Dyna-Q: no bonus


def test_no_planning_is_q_learning_bit_for_bit() -> None:
    dyna = DynaQ(gym.make("fuzzyrl/CliffWorld-v0"), alpha=0.5, gamma=0.99, n_planning=0, seed=4).learn(4000)
    q = QLearning(gym.make("fuzzyrl/CliffWorld-v0"), alpha=0.5, gamma=0.99, seed=4).learn(4000)
    assert np.array_equal(dyna.q_table, q.q_table) and dyna.episode_returns == q.episode_returns


CASES = golden_runs.DYNA_CASES


def _without_lastaction(state: dict) -> dict:
    """The env's cell, clock, layout and generator (the compiled loops, like fast.py's, leave
    ``lastaction``, which only the renderer reads, as it was)."""
    state = {k: v for k, v in state.items() if k != "lastaction"}
    if "custom" in state:
        state["custom"] = {k: v for k, v in state["custom"].items() if k != "lastaction"}
    return state


@pytest.mark.parametrize("fast_path", [True, False])
@pytest.mark.parametrize("case", range(len(CASES)))
def test_learn_gives_the_golden_trajectory(case, fast_path) -> None:
    """Short seeded runs on the built-in worlds, the compiled loop and the per-step path, give
    the Q-table, counts, model, episodes and generator position pinned in golden_runs.npz."""
    golden_runs.assert_golden(f"dyna_learn_{case}", golden_runs.dyna_learn(case, fast_path))


def test_per_step_paths_give_the_golden_trajectory() -> None:
    """A Gymnasium env that is not a built-in world, update() with a 1/n step size (its TD
    errors too) and learn() with a callback: the pinned numbers."""
    golden_runs.assert_golden("dyna_frozen_lake", golden_runs.dyna_frozen_lake())
    golden_runs.assert_golden("dyna_update", golden_runs.dyna_update())
    cls, env_id, env_kw, expl, alpha = CASES[2]
    agent = cls(gym.make(env_id, **env_kw), alpha=alpha, exploration=expl, n_planning=6, kappa=1e-3, seed=9)
    steps: list[int] = []
    agent.learn(2000, callback=lambda info: steps.append(1))
    assert len(steps) == 2000
    golden_runs.assert_golden("dyna_learn_2", golden_runs._dyna_out(agent))


def test_both_paths_leave_the_env_and_generators_alike() -> None:
    """The env's cell, clock, layout and generator after the compiled loop and the per-step path."""
    cls, env_id, env_kw, expl, alpha = CASES[1]

    def make():
        return cls(gym.make(env_id, **env_kw), alpha=alpha, exploration=expl, n_planning=6, kappa=1e-3, seed=9)

    fast, slow = make().learn(2000, fast_path=True), make().learn(2000, fast_path=False)
    assert _without_lastaction(env_state(fast.env)) == _without_lastaction(env_state(slow.env))


def test_planning_converges_to_the_optimal_values_solved_by_hand() -> None:
    """Each transition of the corridor ``0 - 1 - D`` (RIGHT moves on, LEFT moves back, the
    left wall bounces, reward 1 on reaching D, γ = 0.9) seen once, then planning alone, α = 1:
    Q = Q*, which by hand is Q*(1, R) = 1, Q*(0, R) = γ, Q*(1, L) = Q*(0, L) = γ²."""
    gamma = 0.9
    agent = DynaQ(None, n_states=3, n_actions=2, alpha=1.0, gamma=gamma, n_planning=0, seed=0)
    for s, a, r, s2, term in [(0, 0, 0.0, 0, False), (0, 1, 0.0, 1, False), (1, 0, 0.0, 0, False),
                              (1, 1, 1.0, 2, True)]:  # fmt: skip
        agent.update(s, a, r, s2, term)
    agent.n_planning = 4000
    agent.update(1, 1, 1.0, 2, True)
    assert agent.q_table[:2].tolist() == [[gamma**2, gamma], [gamma**2, 1.0]]


def test_a_subclass_that_overrides_the_bootstrap_is_refused() -> None:
    class DynaSarsa(DynaQ):
        def _bootstrap(self, s2: int, next_action: int | None) -> float:
            return 0.0

    with pytest.raises(ConfigError, match="DynaSarsa: overrides _bootstrap"):
        DynaSarsa(BlockingMaze(), seed=0)


def test_a_step_size_the_compiled_update_cannot_evaluate_is_refused() -> None:
    class Halving(Linear):
        def value(self, t: int) -> float:
            return 0.5 ** (t + 1)

    with pytest.raises(ConfigError, match="alpha .*Halving.*has no compiled form"):
        DynaQ(BlockingMaze(), alpha=Halving(0.5, 0.1, 100), seed=0)


def test_a_subclass_that_overrides_the_update_runs_per_step_with_its_update() -> None:
    class Counting(DynaQPlus):
        calls = 0

        def _update_index(self, s, a, r, s2, terminated, next_action):
            type(self).calls += 1
            return super()._update_index(s, a, r, s2, terminated, next_action)

    agent = Counting(BlockingMaze(), seed=0)
    with pytest.raises(ConfigError, match="overrides _update_index"):
        agent.learn(10, fast_path=True)
    agent = Counting(BlockingMaze(), seed=0)
    agent.learn(300)
    assert Counting.calls == 300 and agent.visits.sum() == 300 * (1 + agent.n_planning)


@pytest.mark.parametrize("work", [1, 7, 50])
@pytest.mark.parametrize(("cls", "env_id", "env_kw", "expl", "alpha"), CASES[:3] + CASES[-1:])
def test_the_compiled_loop_split_into_small_calls_gives_the_same_numbers(monkeypatch, work, cls, env_id, env_kw,
                                                                          expl, alpha) -> None:  # fmt: skip
    """The kernel returns to Python after ``WORK_PER_CALL`` steps and planning updates (a
    step's planning split across calls): the numbers of one long call, bit for bit."""
    from fuzzyrl.agents.compiled import dyna as dyna_fast

    def run(limit: int):
        monkeypatch.setattr(dyna_fast, "WORK_PER_CALL", limit)
        agent = cls(gym.make(env_id, **env_kw), alpha=alpha, exploration=expl, n_planning=6, kappa=1e-3, seed=9)
        return agent.learn(1500, fast_path=True).learn(500, total_episodes=3, fast_path=True)

    long, split = run(1 << 40), run(work)
    for name in ("q_table", "visits", "model_next", "last_tried", "planning_pairs", "model_counters"):
        assert np.array_equal(getattr(long, name), getattr(split, name)), name
    assert long.episode_lengths == split.episode_lengths and long.num_timesteps == split.num_timesteps
    assert _without_lastaction(env_state(long.env)) == _without_lastaction(env_state(split.env))
    assert long.rng.random() == split.rng.random()


def test_compiled_path_is_taken_on_the_changing_mazes() -> None:
    from fuzzyrl.agents import dyna
    from fuzzyrl.training import loops

    agent = DynaQPlus(BlockingMaze(), seed=0)
    assert loops.pick(agent, None, None)[0].run is dyna._learn_world


@pytest.mark.parametrize("cls", [DynaQ, DynaQPlus])
def test_save_load_continues_identically(tmp_path, cls) -> None:
    def make(env=None):
        return cls(env or ShortcutMaze(change_step=1500), alpha=0.5, n_planning=5, kappa=1e-3, seed=2)

    straight = make().learn(3000)
    first = make().learn(1200)
    snapshot = env_state(first.env)
    path = first.save(tmp_path / "dyna.zip")
    env = ShortcutMaze(change_step=1500)
    restore_env_state(env, snapshot)
    resumed = cls.load(path, env=env)
    assert (resumed.n_planning, resumed.kappa, resumed.plan_untried) == (
        first.n_planning,
        first.kappa,
        first.plan_untried,
    )
    assert np.array_equal(resumed.last_tried, first.last_tried) and resumed.model_steps == 1200
    resumed.learn(1800)
    assert np.array_equal(resumed.q_table, straight.q_table)
    assert np.array_equal(resumed.model_next, straight.model_next)
    assert resumed.episode_lengths == straight.episode_lengths and env.layout == 1


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [({"n_planning": -1}, "n_planning"), ({"n_planning": 2.5}, "n_planning"), ({"kappa": -0.1}, "kappa"),
     ({"kappa": float("nan")}, "kappa"), ({"plan_untried": "yes"}, "plan_untried")],
)  # fmt: skip
def test_bad_parameters_raise_config_error(kwargs, match) -> None:
    with pytest.raises(ConfigError, match=match):
        DynaQPlus(BlockingMaze(), **kwargs)


def test_boltzmann_dyna_q_learns_the_dyna_maze() -> None:
    # The survey's Dyna-Q+ selects by Boltzmann (RL survey §4.3); with T small against Q (≤ 1)
    # Dyna-Q still finds the 14-step path within a few episodes, as with ε-greedy.
    late = []
    for seed in range(3):
        env = MazeWorld(map="dyna", goal_mode="terminate")
        agent = DynaQ(env, alpha=0.1, gamma=0.95, exploration=Boltzmann(0.01), n_planning=50, seed=seed)
        agent.learn(total_episodes=30)
        late.append(np.mean(agent.episode_lengths[20:]))
    assert max(late) < 25


def test_boltzmann_choice_grows_uniform_as_values_shrink() -> None:
    # Why Boltzmann helps Dyna-Q after the blocking maze changes: the same gaps, scaled down
    # (values decaying by γ per planning sweep), give an ever flatter distribution at fixed T.
    rule = Boltzmann(0.01)
    row = np.array([0.5, 0.47, 0.45, 0.47])
    p_big, p_small = rule.probabilities(row, 0), rule.probabilities(0.01 * row, 0)
    assert p_big.max() > 0.8
    assert p_small.max() - p_small.min() < 0.02


def test_the_compiled_functions_run_as_plain_python_with_the_same_numbers() -> None:
    """Under ``NUMBA_DISABLE_JIT=1`` (debugging) the one implementation runs as Python: the
    update()-driven Dyna-Q+ and L_RP runs give the pinned numbers."""
    import os
    import subprocess
    import sys
    from pathlib import Path

    here = Path(__file__).parent
    code = ("import golden_runs as g\n"
            "for name in ('dyna_update', 'automaton_update'):\n"
            "    g.assert_golden(name, g.RUNS[name]())\n")  # fmt: skip
    path = os.pathsep.join([str(here), os.environ.get("PYTHONPATH", "")])
    env = {**os.environ, "NUMBA_DISABLE_JIT": "1", "PYTHONPATH": path}
    done = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr[-2000:]


def test_env_step_after_a_compiled_dyna_run_truncates_at_the_right_step_and_no_private_attribute_is_written():
    """Behind a TimeLimit the compiled Dyna loop stops at an episode's end and leaves the reset
    and the rest of the budget to the wrappers: the user's env.step() after learn() truncates
    where it does after the per-step loop, and only Gymnasium writes its step count (before,
    the Dyna loop wrote ``TimeLimit._elapsed_steps`` itself)."""
    from crafted import WatchedTimeLimit as Watched

    left = []
    for kw in ({"fast_path": True}, {"callback": lambda _locals: True}):
        env = Watched(BlockingMaze(), 37)
        agent = DynaQPlus(env, alpha=0.5, exploration=0.3, n_planning=5, seed=3).learn(1000, **kw)
        steps = 0
        while True:
            steps += 1
            _, _, term, trunc, _ = env.step(3)  # LEFT: never into the destination (the right column)
            if term or trunc:
                break
        left.append((steps, trunc, agent._ep_len, agent.q_table.tobytes(), agent.model_next.tobytes()))
    assert left[0] == left[1]
    assert left[0][0] == 37 - left[0][2] and left[0][1]
    assert Watched.writers == []
