"""Pieces of the survey and grid-world reproductions at small sizes: the verification
reference, the graded GridWorld measures, the cliff's thesis learner, the maze's γ."""

from __future__ import annotations

import numpy as np
import pytest

from fuzzyrl.agents import ScriptedStream
from fuzzyrl.reproductions import verification as ver


def test_script_is_800_actions_read_four_digits_per_number() -> None:
    assert len(ver.SCRIPT) == 800 and set(ver.SCRIPT) <= set("0123")
    numbers = ver.script_numbers()
    assert len(numbers) == 200 and all(0.0 <= u < 1.0 for u in numbers)
    assert ver.script_numbers("0123", 4) == [0 / 4 + 1 / 16 + 2 / 64 + 3 / 256]
    with pytest.raises(ValueError, match="do not split"):
        ver.script_numbers("012", 2)


def test_reference_reads_the_script_as_the_stream_does() -> None:
    ref = ver.Reference(0.9, 0.1)
    stream = ScriptedStream(ver.script_numbers(), cycle=True)
    assert [ref.number() for _ in range(450)] == [stream.random() for _ in range(450)]


@pytest.mark.parametrize("steps", [1, 37, 400])
def test_fuzzyrl_and_the_reference_agree_and_a_mismatch_shows(steps: int) -> None:
    ours = ver.fuzzyrl_learner("random_start", ScriptedStream(ver.script_numbers(), cycle=True)).learn(steps)
    ref = ver.Reference(ver.GAMMA, ver.EPSILON)
    ref.learn(steps)
    assert np.array_equal(ours.q_table, ref.table())
    if steps == 400:
        assert np.count_nonzero(ref.table()) > 20
        other = ver.Reference(0.8, ver.EPSILON)
        other.learn(steps)
        assert not np.array_equal(ours.q_table, other.table())
        uniform = ver.fuzzyrl_learner("uniform", ScriptedStream(ver.script_numbers(), cycle=True)).learn(steps)
        assert not np.array_equal(uniform.q_table, ref.table())


def test_reference_world_follows_the_thesis() -> None:
    ref = ver.Reference(0.9, 0.1)
    assert ref.act(0) == -1.0 and (ref.x, ref.y) == (0, 0)  # left off the grid
    ref.x, ref.y = 9, 8
    assert ref.act(1) == 10.0 and (ref.x, ref.y) == (0, 0)  # +10 and back to (0,0)
    ref.x, ref.y = 4, 5
    assert ref.act(2) == -5.0 and (ref.x, ref.y) == (5, 5)  # −5 and the move happens


# ---------------------------------------------------------------- Poole's GridWorld, graded
def test_grade_of_the_optimum_and_of_a_spoilt_table() -> None:
    from fuzzyrl.envs.grid.poole import PooleGridWorld
    from fuzzyrl.planning.value_iteration import greedy_policy, value_iteration
    from fuzzyrl.reproductions.gridworld import grade

    for kwargs in ({}, {"noise": 0.0, "random_restarts": False}):
        model = PooleGridWorld(**kwargs)
        v, q = value_iteration(model, 0.9)
        optimal = greedy_policy(q, 1e-6)
        g = grade(model, q, v, optimal)
        assert g["suboptimal_states"] == 0 and g["max_value_loss"] < 1e-7 and g["rows"] == []
        spoilt = q.copy()
        spoilt[0] = spoilt[0, ::-1] if kwargs else spoilt[0] - np.array([0, 0, 5, 5])  # corner (0,0) goes wrong
        g = grade(model, spoilt, v, optimal)
        assert g["suboptimal_states"] == 1 and g["rows"] == [0]
        assert g["max_value_loss"] > 0.01 and g["start_value_loss"] > 0


def test_a_short_q_learning_run_is_graded_worse_than_a_long_one() -> None:
    from fuzzyrl.agents import EpsilonGreedy, QLearning
    from fuzzyrl.envs.grid.poole import PooleGridWorld
    from fuzzyrl.planning.value_iteration import greedy_policy, value_iteration
    from fuzzyrl.reproductions.gridworld import grade

    model = PooleGridWorld()
    v, q = value_iteration(model, 0.9)
    optimal = greedy_policy(q, 1e-6)
    agent = QLearning(PooleGridWorld(), alpha="1/n", gamma=0.9, exploration=EpsilonGreedy(0.1), seed=0)
    short = grade(model, agent.learn(20_000).q_table, v, optimal)
    long = grade(model, agent.learn(1_000_000).q_table, v, optimal)
    assert long["mean_value_loss"] < short["mean_value_loss"]
    assert long["suboptimal_states"] < short["suboptimal_states"]


# ---------------------------------------------------------------- CliffWorld, the thesis's learner
def test_optimal_path_check_and_a_short_thesis_learner_run() -> None:
    from fuzzyrl.envs.grid.cliff import CliffWorld
    from fuzzyrl.planning.value_iteration import value_iteration
    from fuzzyrl.reproductions.cliff import is_optimal_path, thesis_learner_run

    world = CliffWorld()
    _, q = value_iteration(world, 0.9)
    assert is_optimal_path(world.greedy_path(q))
    assert not is_optimal_path(world.greedy_path(np.zeros_like(q)))  # all ties: up, up, ... never arrives
    optimal, first, err = thesis_learner_run(seed=0, gamma=0.9, episodes=2_000)
    assert sorted(optimal) == [1_000, 2_000]
    assert first is None or first in optimal
    # α = 1/n averages in the early, optimistic targets: values above V* after a short run
    assert err > 0


# ---------------------------------------------------------------- active perception's complete-state world
def test_complete_state_tables_follow_the_env_step_for_step() -> None:
    from fuzzyrl.envs.perception import AliasingWorld
    from fuzzyrl.reproductions.active_perception import full_state_tables, reachable_states

    tables, dims = full_state_tables(height=3, width=4)
    env = AliasingWorld(height=3, width=4)
    assert list(dims) == list(env.observation_space.nvec) and tables.n_actions == env.action_space.n
    assert reachable_states(dims) == 12 * 12 * 11 * 2
    assert len(tables.init_states) == 12 * 11 * 10 * 2  # reset: agent and objects on distinct cells
    rng = np.random.default_rng(3)
    obs, _ = env.reset(seed=3)
    grabs = 0
    for _ in range(3000):
        s = int(np.ravel_multi_index(tuple(obs), dims))
        a = int(rng.integers(5))
        obs, r, term, trunc, _ = env.step(a)
        assert tables.next_state[s, a, 0] == np.ravel_multi_index(tuple(obs), dims)
        assert tables.reward[s, a, 0] == r and tables.terminal[s, a, 0] == term
        grabs += term
        if term or trunc:  # a truncated episode needs a reset too before the next step
            obs, _ = env.reset()
    assert grabs > 20


# ---------------------------------------------------------------- the better measures of the verdicts
def test_pulls_off_the_empirically_best_arm() -> None:
    from fuzzyrl.reproductions.automata import off_empirical_best

    # arm 0 pays, arm 1 does not: after both are tried, pulling arm 1 is off the empirical best
    actions = np.array([0, 1, 0, 1, 2, 0])
    rewards = np.array([1.0, 0.0, 1.0, 0.0, 0.0, 1.0])
    assert off_empirical_best(actions, rewards, 3).tolist() == [False, True, False, True, True, False]
    # ties count as on: both arms at mean 0
    assert off_empirical_best(np.array([0, 1, 0]), np.zeros(3), 2).tolist() == [False, True, False]


def test_interval_estimation_stops_exploring_and_epsilon_greedy_does_not() -> None:
    from fuzzyrl.envs.bandits import BernoulliBandit
    from fuzzyrl.reproductions.automata import make_learner, off_empirical_best, record

    share = {}
    for label in ("ie", "eps_greedy"):
        off = []
        for seed in range(4):
            acts: list[int] = []
            _, r = record(make_learner(label, BernoulliBandit((0.8, 0.6)), seed), 1000, lambda i: i["best_arm"], acts)
            off.append(off_empirical_best(np.asarray(acts), r, 2)[-100:].mean())
        share[label] = float(np.mean(off))
    assert share["ie"] < 0.01 < 0.02 < share["eps_greedy"] < 0.1  # ε-greedy keeps ε/2 off the best arm


def test_correct_retrievals_count_returns_to_the_behaviours_own_model() -> None:
    from fuzzyrl.reproductions.multiple_models import SWITCH_EVERY, correct_retrievals

    def seg(behaviour: int, block: int) -> list[tuple[int, int]]:
        return [(behaviour, block)] * SWITCH_EVERY

    # behaviours 0, 1, 2 get blocks 0, 1, 2; the returns: 0 → 0 (right), 1 → 0 (wrong), 2 → 2 (right)
    trace = seg(0, 0) + seg(1, 1) + seg(2, 2) + seg(0, 0) + seg(1, 0) + seg(2, 2)
    assert correct_retrievals(trace, 3) == (2, 3)
    assert correct_retrievals(seg(0, 0) + seg(1, 1), 3) == (0, 0)


def test_learn_to_criterion_on_the_active_learner() -> None:
    import gymnasium

    from fuzzyrl.agents.active_perception import ActivePerception
    from fuzzyrl.reproductions.active_perception import ENV_ID, GAMMA, greedy, learn_to_criterion

    ap = ActivePerception(gymnasium.make(ENV_ID), gamma=GAMMA, exploration=0.1, seed=0)
    first = learn_to_criterion(ap, np.array([10, 20_000]), greedy(ap), seed=5)
    assert first == 20_000 and ap.num_timesteps == 20_000  # not after 10 steps; by 20,000
    never = ActivePerception(gymnasium.make(ENV_ID), gamma=GAMMA, exploration=0.1, seed=0)
    assert learn_to_criterion(never, np.array([5, 10]), greedy(never), seed=5) == np.inf
