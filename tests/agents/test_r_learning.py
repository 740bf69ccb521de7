"""R-learning (Zhai et al. 2009 eqs. 5–6): hand-checked updates, the gain it finds, both paths equal."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

from fuzzyrl.agents import Boltzmann, EpsilonGreedy, Exponential, RLearning
from fuzzyrl.envs.tabular import TabularEnv, TransitionTables
from fuzzyrl.errors import ConfigError


def two_state_env() -> TabularEnv:
    """A: stay (+1) or go to B (0); B: back to A (+3) or stay (0).  The best average reward is
    1.5 per step (A→B→A…), staying in A earns 1."""
    outcomes = [
        [[(1.0, 0, 1.0, False)], [(1.0, 1, 0.0, False)]],
        [[(1.0, 0, 3.0, False)], [(1.0, 1, 0.0, False)]],
    ]
    return TabularEnv(TransitionTables.from_outcomes(outcomes, [1.0, 0.0]))


def test_updates_by_hand():
    agent = RLearning(n_states=2, n_actions=2, alpha=0.25, beta=0.5, exploration="greedy", seed=0)
    # greedy action (all zero, a tie counts as greedy): R(0,1) = 0 + .25(0 - 0 + 0 - 0) = 0; ρ += .5(0 + 0 - 0 - 0)
    agent.update(0, 1, 0.0, 1, terminated=False)
    assert agent.q_table[0, 1] == 0.0 and agent.rho == 0.0
    # R(1,0) = 0 + .25(3 - 0 + max R(0) - 0) = 0.75; ρ = 0 + .5(3 + 0 - max R(1) - 0) = .5(3 - .75) = 1.125
    agent.update(1, 0, 3.0, 0, terminated=False)
    assert agent.q_table[1, 0] == 0.75
    assert agent.rho == pytest.approx(1.125, abs=1e-15)
    # a non-greedy action (R(1,1)=0 < R(1,0)=0.75): R changes, ρ does not
    agent.update(1, 1, 0.0, 1, terminated=False)
    assert agent.q_table[1, 1] == pytest.approx(0.25 * (0.0 - 1.125 + 0.75 - 0.0))
    assert agent.rho == pytest.approx(1.125, abs=1e-15)
    # terminal transitions bootstrap from 0
    agent.update(0, 0, 1.0, 1, terminated=True)
    assert agent.q_table[0, 0] == pytest.approx(0.25 * (1.0 - 1.125))


def test_finds_the_gain_optimal_policy():
    agent = RLearning(two_state_env(), alpha=0.1, beta=0.01, exploration=EpsilonGreedy(0.05), seed=1)
    agent.learn(30_000)
    assert int(np.argmax(agent.q_table[0])) == 1 and int(np.argmax(agent.q_table[1])) == 0
    assert 1.35 < agent.rho < 1.55  # 1.5 for the greedy policy, a little less while exploring


@pytest.mark.parametrize(
    "expl", [Boltzmann(Exponential(5.0, 0.2, 0.9995)), EpsilonGreedy(0.2)], ids=["boltzmann", "egreedy"]
)
@pytest.mark.parametrize("env_id", ["fuzzyrl/CliffWorld-v0", "fuzzyrl/PooleGridWorld-v0", "two-state"])
def test_fast_equals_generic(expl, env_id):
    runs = []
    for fast in (True, False):
        env = two_state_env() if env_id == "two-state" else gym.make(env_id)
        agent = RLearning(env, alpha="1/n", beta=Exponential(0.1, 0.001, 0.999), exploration=expl, seed=4)
        runs.append(agent.learn(5000, fast_path=fast))
    assert np.array_equal(runs[0].q_table, runs[1].q_table)
    assert runs[0].rho == runs[1].rho
    assert runs[0].episode_returns == runs[1].episode_returns


def test_save_load_keeps_rho_and_continues(tmp_path):
    env = two_state_env()
    straight = RLearning(two_state_env(), alpha=0.2, beta=0.05, seed=3).learn(3000)
    first = RLearning(env, alpha=0.2, beta=0.05, seed=3).learn(1000)
    path = first.save(tmp_path / "r.zip")
    back = RLearning.load(path, env=env)  # the same env object, left where the run stopped
    assert back.rho == first.rho and back.rho_step == first.rho_step
    back.learn(2000)
    assert np.array_equal(back.q_table, straight.q_table) and back.rho == straight.rho


def test_bad_parameters():
    with pytest.raises(ConfigError, match="beta"):
        RLearning(n_states=2, n_actions=2, beta=0.0)
    with pytest.raises(ConfigError, match="alpha"):
        RLearning(n_states=2, n_actions=2, alpha=float("nan"))
    with pytest.raises(ConfigError, match="rho_init"):
        RLearning(n_states=2, n_actions=2, rho_init=float("inf"))


def test_format_1_files_load_with_their_names_swapped(tmp_path):
    """fuzzyrl 0.1 (save format 1) called ρ's step size ``alpha`` and the values' ``beta``."""
    import json
    import zipfile

    agent = RLearning(two_state_env(), alpha=0.2, beta=Exponential(0.1, 0.001, 0.999), seed=3).learn(500)
    path = agent.save(tmp_path / "v2.zip")
    old = tmp_path / "v1.zip"
    with zipfile.ZipFile(path) as zin, zipfile.ZipFile(old, "w") as zout:
        for name in zin.namelist():
            data = zin.read(name)
            if name == "fuzzyrl.json":
                doc = json.loads(data)
                params = doc["parameters"]
                doc["format_version"] = 1
                params["alpha"], params["beta"] = params["beta"], params["alpha"]
                data = json.dumps(doc).encode()
            zout.writestr(name, data)
    back = RLearning.load(old, env=two_state_env())
    assert back.get_parameters() == agent.get_parameters()
    assert back.beta == agent.beta and back.rho == agent.rho


def test_step_sizes_by_position_are_refused():
    with pytest.raises(ConfigError, match="by keyword: alpha is the step size of R"):
        RLearning(two_state_env(), 0.01, 0.1)
