"""The learner contract (fuzzyrl.agents.contract), one suite over every learner ``fuzzyrl
agents`` lists: learn a little, predict, save, load, continue learning — the same numbers as
a learner that never stopped; the update signature of its family; set_env / get_env;
get_parameters; a world it cannot handle refused, naming the learner, the space and what it
accepts."""

from __future__ import annotations

import inspect
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from crafted import LEARNERS, make_env
from gymnasium import spaces
from gymnasium.wrappers import TimeLimit

import fuzzyrl.agents  # noqa: F401  (registers every learner)
import fuzzyrl.agents.active_perception  # noqa: F401
import fuzzyrl.agents.multiple_models  # noqa: F401
from fuzzyrl.agents.contract import UPDATE_SIGNATURES, Learner
from fuzzyrl.agents.registry import AGENTS, agent_class
from fuzzyrl.errors import ConfigError
from fuzzyrl.experiments.runner import state_digest
from fuzzyrl.training.interaction import CompiledLoopAgent

NAMES = sorted(AGENTS)


def _build(name: str, env: Any = None) -> Any:
    _, kwargs, _ = LEARNERS[name]
    return agent_class(name)(make_env(name) if env is None else env, seed=5, **kwargs)


def _observations(agent: Any, n: int = 5) -> list[Any]:
    space = agent.get_env().observation_space
    space.seed(9)
    return [space.sample() for _ in range(n)]


def _numbers(agent: Any) -> tuple[Any, ...]:
    """Everything a learner's future depends on: what it learned, its counters and statistics,
    its generator, its greedy actions."""
    acts = [np.asarray(agent.predict(o, deterministic=True)[0]).tolist() for o in _observations(agent)]
    rng = agent.rng.bit_generator.state if isinstance(agent.rng, np.random.Generator) else None
    return (state_digest(agent), agent.num_timesteps, list(agent.episode_returns), list(agent.episode_lengths),
            rng, acts)  # fmt: skip


def test_every_registered_learner_is_in_the_suite() -> None:
    assert set(NAMES) == set(LEARNERS)


@pytest.mark.parametrize("name", NAMES)
def test_learn_save_load_continue_equals_never_stopping(name: str, tmp_path: Path) -> None:
    steps = LEARNERS[name][2]
    straight = _build(name)
    straight.learn(total_timesteps=2 * steps)

    first = _build(name)
    first.learn(total_timesteps=steps)
    first.predict(_observations(first)[0], deterministic=True)  # predicting draws nothing
    path = first.save(tmp_path / f"{name}.zip")
    env = first.get_env()  # in its saved state: the loaded learner continues the episode
    loaded = agent_class(name).load(path, env=env)
    assert isinstance(loaded, Learner)
    assert loaded.get_env() is env
    assert loaded.get_parameters() == first.get_parameters()
    loaded.learn(total_timesteps=steps)
    assert _numbers(loaded) == _numbers(straight)


@pytest.mark.parametrize("per_step", [False, True])
@pytest.mark.parametrize("name", NAMES)
def test_load_with_a_fresh_env_then_learn_starts_a_fresh_episode(name: str, per_step: bool, tmp_path: Path) -> None:
    """The README's ``Agent.load(path, env=gym.make(...))`` then ``learn()``: the fresh env is
    taken as ``set_env`` takes it (the episode in progress dropped, a reset seeded from the
    learner's seed).  Before: ResetNeeded for most learners, a TypeError for FQL."""
    cls = agent_class(name)
    if per_step and not issubclass(cls, CompiledLoopAgent):
        pytest.skip("one loop only")
    kw = {"fast_path": False} if per_step else {}
    steps = LEARNERS[name][2]
    first = _build(name)
    first.learn(total_timesteps=steps + 7, **kw)  # stopped inside an episode
    path = first.save(tmp_path / f"{name}.zip")
    loaded = cls.load(path, env=make_env(name))
    loaded.learn(total_timesteps=steps, **kw)
    first.set_env(make_env(name))
    first.learn(total_timesteps=steps, **kw)
    assert loaded.num_timesteps == 2 * steps + 7
    assert _numbers(loaded) == _numbers(first)


@pytest.mark.parametrize("name", NAMES)
def test_update_follows_its_family_signature(name: str) -> None:
    cls = agent_class(name)
    assert cls.family in UPDATE_SIGNATURES, f"{name}: family {cls.family!r}"
    params = [p for p in inspect.signature(cls.update).parameters if p != "self"]
    assert tuple(params) == UPDATE_SIGNATURES[cls.family][0]


@pytest.mark.parametrize("name", NAMES)
def test_set_env_then_learn_is_a_fresh_seeded_start(name: str) -> None:
    a, b = _build(name), _build(name)
    a.learn(total_timesteps=20)
    b.learn(total_timesteps=20)
    a.set_env(make_env(name))  # the episode in progress is dropped; the new env's reset is seeded
    b.set_env(make_env(name))
    a.learn(total_timesteps=30)
    b.learn(total_timesteps=30)
    assert _numbers(a) == _numbers(b)
    assert a.num_timesteps == 50


@pytest.mark.parametrize("name", NAMES)
def test_episode_budget_counts_episodes_of_this_call(name: str) -> None:
    agent = _build(name, TimeLimit(make_env(name), 40))  # the plant has no time limit of its own
    agent.learn(total_timesteps=10**6, total_episodes=2)
    assert len(agent.episode_returns) == 2
    agent.learn(total_timesteps=10**6, total_episodes=1)
    assert len(agent.episode_returns) == 3
    assert sum(agent.episode_lengths) == agent.num_timesteps


def _refused_world(name: str) -> tuple[Any, Any, str]:
    """A pair of spaces learner ``name`` cannot handle and the space the error must name."""
    cls = agent_class(name)
    box = spaces.Box(-1.0, 1.0, (2,))
    if cls.family == "fuzzy":
        return spaces.Discrete(4), box, "Discrete(4)"
    if name == "larc":
        return box, spaces.Box(-1.0, 1.0, (1,)), "Box(-1.0, 1.0, (1,)"
    if cls.family in ("immediate", "perception"):  # observations are not looked at / perceived
        return spaces.Discrete(1), box, "Box(-1.0, 1.0, (2,)"
    return box, spaces.Discrete(3), "Box(-1.0, 1.0, (2,)"


@pytest.mark.parametrize("name", NAMES)
def test_a_world_it_cannot_handle_is_refused_naming_learner_space_and_what_it_accepts(name: str) -> None:
    cls = agent_class(name)
    obs_space, act_space, shown = _refused_world(name)
    with pytest.raises(ConfigError) as err:
        cls.check_spaces(obs_space, act_space, "here")
    text = str(err.value)
    assert name in text and shown in text and cls.accepts in text, text
