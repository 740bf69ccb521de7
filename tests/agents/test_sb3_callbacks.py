"""Stable-Baselines3's callback interface in a fuzzyrl ``learn()``, without SB3: a callback class
written here the way SB3's ``BaseCallback`` behaves (``stable_baselines3/common/callbacks.py``:
``init_callback(model)``; ``training_env`` and ``logger`` read ``model.get_env()`` and
``model.logger``; ``on_training_start(locals_, globals_)`` keeps the dicts by reference;
``on_step()`` counts ``n_calls``, copies ``model.num_timesteps`` and returns ``_on_step()``;
``update_locals`` merges into ``self.locals``), SB3's locals names and shapes, vector envs
refused, and ``tensorboard_log=`` / ``verbose=`` in every constructor."""

from __future__ import annotations

import inspect
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import pytest
from crafted import LEARNERS, make_env

import fuzzyrl  # noqa: F401
from fuzzyrl.agents import FuzzyQLearning, QLearning
from fuzzyrl.agents.registry import agent_class
from fuzzyrl.errors import ConfigError


class SB3LikeCallback:
    """SB3's ``BaseCallback`` as its source behaves (no SB3 import)."""

    def __init__(self, verbose: int = 0) -> None:
        self.model: Any = None
        self.n_calls = 0
        self.num_timesteps = 0
        self.verbose = verbose
        self.locals: dict[str, Any] = {}
        self.globals: dict[str, Any] = {}
        self.parent: Any = None
        self.events: list[str] = []

    @property
    def training_env(self) -> Any:
        return self.model.get_env()

    @property
    def logger(self) -> Any:
        return self.model.logger

    def init_callback(self, model: Any) -> None:
        self.model = model
        self.events.append("init")
        self._init_callback()

    def _init_callback(self) -> None:
        pass

    def on_training_start(self, locals_: dict[str, Any], globals_: dict[str, Any]) -> None:
        self.locals = locals_
        self.globals = globals_
        self.num_timesteps = self.model.num_timesteps
        self.events.append("training_start")

    def on_rollout_start(self) -> None:
        self.events.append("rollout_start")

    def on_step(self) -> bool:
        self.n_calls += 1
        self.num_timesteps = self.model.num_timesteps
        return self._on_step()

    def _on_step(self) -> bool:
        return True

    def on_rollout_end(self) -> None:
        self.events.append("rollout_end")

    def on_training_end(self) -> None:
        self.events.append("training_end")

    def update_locals(self, locals_: dict[str, Any]) -> None:
        self.locals.update(locals_)


class Recorder(SB3LikeCallback):
    """Checks SB3's locals after every step; stops after ``stop_after`` calls."""

    def __init__(self, stop_after: int | None = None) -> None:
        super().__init__()
        self.stop_after = stop_after
        self.steps: list[dict[str, Any]] = []

    def _on_step(self) -> bool:
        loc = self.locals
        assert self.num_timesteps == self.model.num_timesteps == self.n_calls
        assert self.training_env.num_envs == 1 and loc["self"] is self.model.learner
        assert loc["rewards"].dtype == np.float32 and loc["rewards"].shape == (1,)
        assert loc["dones"].dtype == np.bool_ and loc["dones"].shape == (1,)
        assert isinstance(loc["infos"], list) and len(loc["infos"]) == 1
        assert loc["new_obs"].shape == (1, *np.shape(loc["obs"]))
        assert loc["actions"].shape == (1, *np.shape(loc["action"]))
        assert float(loc["rewards"][0]) == np.float32(loc["reward"])
        self.steps.append({k: loc[k] for k in ("obs", "new_obs", "dones", "infos")})
        return self.stop_after is None or self.n_calls < self.stop_after


class StopAfterEpisodes(SB3LikeCallback):
    """As SB3's ``StopTrainingOnMaxEpisodes``: counts ``dones`` over ``training_env.num_envs``."""

    def __init__(self, max_episodes: int) -> None:
        super().__init__()
        self.max_episodes, self.n_episodes = max_episodes, 0

    def _init_callback(self) -> None:
        self._total_max_episodes = self.max_episodes * self.training_env.num_envs

    def _on_step(self) -> bool:
        self.n_episodes += int(np.sum(self.locals["dones"]).item())
        return self.n_episodes < self._total_max_episodes


def _cliff() -> QLearning:
    return QLearning(gym.make("fuzzyrl/CliffWorld-v0", max_episode_steps=40), seed=0)


def test_an_sb3_callback_is_driven_in_sb3s_order_with_sb3s_locals() -> None:
    """Before: refused with "is not a BaseCallback"."""
    agent, cb = _cliff(), Recorder()
    agent.learn(300, callback=cb)
    assert cb.events == ["init", "training_start", "rollout_start", "rollout_end", "training_end"]
    assert cb.n_calls == 300 and cb.num_timesteps == 300 and cb.locals["total_timesteps"] == 300
    dones = [bool(s["dones"][0]) for s in cb.steps]
    assert sum(dones) == len(agent.episode_returns) >= 5
    for s, done in zip(cb.steps, dones, strict=True):
        if done:  # as SB3's DummyVecEnv: the next episode's first obs, the last one in infos
            assert s["infos"][0]["terminal_observation"] == s["obs"]
            assert int(s["new_obs"][0]) == 36  # CliffWorld's start
        else:
            assert "terminal_observation" not in s["infos"][0] and int(s["new_obs"][0]) == int(s["obs"])
    agent.learn(50, callback=cb)  # a second call goes on counting from the model
    assert cb.num_timesteps == 350


def test_on_step_returning_false_stops_and_skips_rollout_end() -> None:
    agent, cb = _cliff(), Recorder(stop_after=23)
    agent.learn(1000, callback=cb)
    assert agent.num_timesteps == 23 and cb.n_calls == 23
    assert cb.events == ["init", "training_start", "rollout_start", "training_end"]


def test_stop_on_max_episodes_reads_num_envs_and_dones() -> None:
    agent = _cliff()
    agent.learn(10_000, callback=StopAfterEpisodes(4))
    assert len(agent.episode_returns) == 4 and agent.num_timesteps == sum(agent.episode_lengths)


def test_a_list_mixes_sb3_callbacks_functions_and_ours() -> None:
    from fuzzyrl.agents import BaseCallback

    seen: list[str] = []

    class Ours(BaseCallback):
        def _on_step(self) -> bool:  # SB3's names beside ours in our own callbacks too
            names = {"obs", "action", "reward", "info", "agent", "new_obs", "rewards", "dones", "infos"}
            assert names <= set(self.locals)
            seen.append("ours")
            return True

    rec = Recorder()
    _cliff().learn(30, callback=[rec, Ours(), lambda loc: seen.append("fn")])
    assert rec.n_calls == 30 and seen.count("ours") == 30 and seen.count("fn") == 30


def test_the_compiled_fuzzy_q_learning_path_steps_aside_for_an_sb3_callback() -> None:
    agent = FuzzyQLearning(gym.make("fuzzyrl/RobotGoalSeeking-v0"), seed=0)
    cb = Recorder(stop_after=40)
    agent.learn(200, callback=cb)
    assert agent.num_timesteps == 40 and cb.steps[0]["new_obs"].shape == (1, *agent.env.observation_space.shape)


def test_something_else_is_refused_naming_what_it_lacks() -> None:
    class Half:
        def init_callback(self, model: Any) -> None: ...
        def on_step(self) -> bool:
            return True

    with pytest.raises(TypeError, match=r"lacks on_training_start, on_rollout_start, on_rollout_end, on_training_end"):
        _cliff().learn(10, callback=Half())


class DuckVecEnv:
    """What an SB3 ``VecEnv`` looks like from outside."""

    num_envs = 4
    observation_space = gym.spaces.Discrete(48)
    action_space = gym.spaces.Discrete(4)

    def step_async(self, actions: Any) -> None: ...
    def step_wait(self) -> Any: ...


def test_vector_envs_are_refused_at_construction_and_in_set_env() -> None:
    """Before: a Gymnasium VectorEnv got a space error, a VecEnv was taken and failed on the first step."""
    vec = gym.make_vec("fuzzyrl/CliffWorld-v0", num_envs=2, vectorization_mode="sync")
    with pytest.raises(ConfigError, match=r"QLearning: env SyncVectorEnv is a vector env \(2 copies\)"):
        QLearning(vec, seed=0)
    with pytest.raises(ConfigError, match=r"DuckVecEnv is a vector env \(4 copies\).*gymnasium.make"):
        QLearning(DuckVecEnv(), seed=0)
    with pytest.raises(ConfigError, match=r"QLearning.set_env: env DuckVecEnv is a vector env"):
        _cliff().set_env(DuckVecEnv())
    with pytest.raises(ConfigError, match="vector env"):
        FuzzyQLearning(DuckVecEnv(), seed=0)


@pytest.mark.parametrize("name", sorted(LEARNERS))
def test_every_constructor_takes_tensorboard_log_and_verbose(name: str, tmp_path: Path) -> None:
    """Before: TypeError, unexpected keyword argument."""
    _, kwargs, steps = LEARNERS[name]
    cls = agent_class(name)
    params = inspect.signature(cls).parameters
    assert params["tensorboard_log"].default is None and params["verbose"].default == 0
    agent = cls(make_env(name), seed=1, tensorboard_log=tmp_path, verbose=0, **kwargs)
    assert agent.tensorboard_log == tmp_path and agent.verbose == 0
    with pytest.raises(ConfigError, match=r"verbose=3 must be 0, 1 or 2"):
        cls(make_env(name), seed=1, verbose=3, **kwargs)


event_accumulator = pytest.importorskip("tensorboard.backend.event_processing.event_accumulator")


def _read(folder: Path) -> dict[str, list[tuple[int, float]]]:
    acc = event_accumulator.EventAccumulator(str(folder), size_guidance={"scalars": 0})
    acc.Reload()
    return {tag: [(e.step, e.value) for e in acc.Scalars(tag)] for tag in acc.Tags()["scalars"]}


class LogsSomething(SB3LikeCallback):
    def _on_step(self) -> bool:
        self.logger.record("custom/n_calls", self.n_calls)
        return True


def test_tensorboard_log_writes_each_episode_and_sb3s_means(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    agent = QLearning(gym.make("fuzzyrl/CliffWorld-v0", max_episode_steps=40), seed=0,
                      tensorboard_log=tmp_path, verbose=1)  # fmt: skip
    agent.learn(400, callback=LogsSomething())
    agent.learn(200)  # the compiled path, no callback: the same folder goes on
    out = capsys.readouterr().out
    assert "rollout/ep_rew_mean" in out and "time/total_timesteps" in out
    got = _read(tmp_path / "QLearning_1")
    ends = np.cumsum(agent.episode_lengths).tolist()
    assert got["rollout/ep_rew"] == [(int(t), float(r)) for t, r in zip(ends, agent.episode_returns, strict=True)]
    means = got["rollout/ep_rew_mean"]
    assert [t for t, _ in means] == [400, 600]
    assert means[-1][1] == pytest.approx(np.mean(agent.episode_returns[-100:]), rel=1e-6)
    assert got["custom/n_calls"] == [(400, 400.0)]
    QLearning(gym.make("fuzzyrl/CliffWorld-v0"), seed=0, tensorboard_log=tmp_path).learn(50)
    assert (tmp_path / "QLearning_2").is_dir()  # SB3's run numbering


def test_the_compiled_fuzzy_q_learning_path_logs_too(tmp_path: Path) -> None:
    agent = FuzzyQLearning(gym.make("fuzzyrl/RobotGoalSeeking-v0"), seed=0, tensorboard_log=str(tmp_path))
    agent.learn(300)
    got = _read(tmp_path / "FuzzyQLearning_1")
    assert len(got["rollout/ep_rew"]) == len(agent.episode_returns) >= 1


def test_save_without_a_suffix_adds_zip_as_sb3_does(tmp_path: Path) -> None:
    """Before: ``save("best_model")`` (SB3's EvalCallback) wrote a file without ``.zip``."""
    agent = _cliff().learn(100)
    assert agent.save(tmp_path / "best_model") == tmp_path / "best_model.zip"
    assert QLearning.load(tmp_path / "best_model").num_timesteps == 100
