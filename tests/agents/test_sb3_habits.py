"""Habits Stable-Baselines3 users bring: ``_on_step`` callbacks, a progress bar for an episode
budget, every learner listed by ``fuzzyrl agents``, and TOML step sizes read as documented."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import gymnasium as gym
import pytest

import fuzzyrl  # noqa: F401
from fuzzyrl.agents import BaseCallback, FuzzyQLearning, Linear, LinearRewardInaction, QLearning, Sarsa
from fuzzyrl.cli import main
from fuzzyrl.errors import ConfigError


class StopAfter(BaseCallback):
    """SB3's documented way: override ``_on_step``; stop after ``n`` calls."""

    def __init__(self, n: int) -> None:
        super().__init__()
        self.n = n
        self.rewards: list[float] = []
        self.started = self.ended = 0

    def _on_training_start(self) -> None:
        self.started += 1

    def _on_step(self) -> bool:
        self.rewards.append(float(self.locals["reward"]))
        assert self.model is self.locals["agent"] and self.training_env is self.model.env
        return self.n_calls < self.n

    def _on_training_end(self) -> None:
        self.ended += 1


@pytest.mark.parametrize(
    "make",
    [
        lambda: QLearning(gym.make("fuzzyrl/CliffWorld-v0"), seed=0),
        lambda: Sarsa(gym.make("fuzzyrl/CliffWorld-v0"), seed=0),
        lambda: LinearRewardInaction(gym.make("fuzzyrl/BernoulliBandit-v0", probs=[0.2, 0.8]), seed=0),
        lambda: FuzzyQLearning(gym.make("fuzzyrl/RobotGoalSeeking-v0"), seed=0),
    ],
    ids=["q_learning", "sarsa", "l_ri", "fuzzy_q_learning"],
)
def test_a_callback_overriding_on_step_is_called_and_can_stop(make: Any) -> None:
    """Before: ``_on_step`` was never called, so training ran its whole budget."""
    agent = make()
    cb = StopAfter(37)
    agent.learn(1000, callback=cb)
    assert cb.n_calls == 37 and len(cb.rewards) == 37 and agent.num_timesteps == 37
    assert (cb.started, cb.ended) == (1, 1)


def test_progress_bar_with_only_an_episode_budget(capsys: pytest.CaptureFixture[str]) -> None:
    """Before: ``progress_bar=True`` with ``total_episodes`` alone showed nothing."""
    agent = QLearning(gym.make("fuzzyrl/CliffWorld-v0", max_episode_steps=50), seed=0)
    agent.learn(total_episodes=20, progress_bar=True)
    out = capsys.readouterr().out
    assert "QLearning" in out and "20/20" in out and "episodes/s" in out
    assert len(agent.episode_returns) == 20


def test_episode_bar_stops_on_the_callback_too(capsys: pytest.CaptureFixture[str]) -> None:
    agent = QLearning(gym.make("fuzzyrl/CliffWorld-v0", max_episode_steps=50), seed=0)
    agent.learn(total_episodes=20, progress_bar=True, callback=StopAfter(120))
    assert agent.num_timesteps == 120 and len(agent.episode_returns) == 2
    capsys.readouterr()


def test_fuzzyrl_agents_lists_every_learner(capsys: pytest.CaptureFixture[str]) -> None:
    """Before: MultipleModels and ActivePerception were missing."""
    assert main(["agents"]) == 0
    names = {line.split()[0] for line in capsys.readouterr().out.splitlines()}
    assert {"multiple_models", "active_perception", "q_learning", "fuzzy_q_learning"} <= names


AGENT = """
name = "t"
[env]
id = "fuzzyrl/CliffWorld-v0"
[agent]
name = "q_learning"
alpha = {alpha}
[budget]
steps = 100
"""


def _load(tmp_path: Path, alpha: str) -> Any:
    from fuzzyrl.experiments.build import build_agent, build_env
    from fuzzyrl.experiments.config import load_config

    path = tmp_path / "a.toml"
    path.write_text(AGENT.format(alpha=alpha))
    cfg = load_config(path)
    return build_agent(cfg, build_env(cfg), 0)


def test_toml_alpha_true_is_refused(tmp_path: Path) -> None:
    """Before: ``alpha = true`` was read as 1.0."""
    with pytest.raises(ConfigError, match=r"alpha=True is a boolean"):
        _load(tmp_path, "true")


def test_documented_schedule_table_for_alpha_is_accepted(tmp_path: Path) -> None:
    """Before: ``alpha = {kind = "linear", ...}`` was refused ("not a step size")."""
    agent = _load(tmp_path, '{kind = "linear", start = 0.5, end = 0.05, duration = 1000}')
    assert agent.alpha.schedule == Linear(0.5, 0.05, 1000)
    assert agent.alpha.value(500, 1) == pytest.approx(0.275)
    agent = _load(tmp_path, '{kind = "exponential", start = 0.9, end = 0.1, decay = 0.99}')
    assert agent.alpha.value(0, 1) == pytest.approx(0.9)
    with pytest.raises(ConfigError, match="kinds are"):
        _load(tmp_path, '{kind = "cosine"}')
