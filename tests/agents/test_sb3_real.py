"""Stable-Baselines3's own callbacks in a fuzzyrl ``learn()``: ``EvalCallback``,
``StopTrainingOnMaxEpisodes``, ``CheckpointCallback`` and ``CallbackList``.  Opt in with
``pytest -m sb3`` (SB3 pulls in PyTorch; docs/API.md gives the install steps)."""

from __future__ import annotations

import warnings
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

import fuzzyrl  # noqa: F401
from fuzzyrl.agents import QLearning

pytestmark = pytest.mark.sb3
callbacks = pytest.importorskip("stable_baselines3.common.callbacks")


def _env() -> gym.Env:
    return gym.make("fuzzyrl/CliffWorld-v0", max_episode_steps=60)


def test_sb3s_own_callbacks_in_a_list(tmp_path: Path) -> None:
    agent = QLearning(_env(), seed=0)
    eval_cb = callbacks.EvalCallback(_env(), n_eval_episodes=2, eval_freq=100, log_path=str(tmp_path / "eval"),
                                     best_model_save_path=str(tmp_path / "best"), verbose=0, warn=False)  # fmt: skip
    ckpt = callbacks.CheckpointCallback(save_freq=150, save_path=str(tmp_path / "ckpt"), name_prefix="q")
    stop = callbacks.StopTrainingOnMaxEpisodes(max_episodes=12)
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message="Training and eval env are not of the same type")
        agent.learn(100_000, callback=callbacks.CallbackList([eval_cb, ckpt, stop]))
    assert len(agent.episode_returns) == 12  # StopTrainingOnMaxEpisodes stopped it
    n = agent.num_timesteps
    assert n == sum(agent.episode_lengths)
    saved = sorted(p.name for p in (tmp_path / "ckpt").iterdir())
    assert saved == sorted(f"q_{t}_steps.zip" for t in range(150, n + 1, 150))
    QLearning.load(tmp_path / "ckpt" / saved[0])  # a fuzzyrl save file
    evals = np.load(tmp_path / "eval" / "evaluations.npz")
    assert evals["timesteps"].tolist() == list(range(100, n + 1, 100))
    assert evals["results"].shape == (n // 100, 2)
    assert (tmp_path / "best" / "best_model.zip").is_file()
    assert eval_cb.n_calls == n and np.isfinite(eval_cb.last_mean_reward)


def test_sb3s_callback_can_stop_on_its_own_after_max_episodes() -> None:
    agent = QLearning(_env(), seed=1)
    agent.learn(100_000, callback=callbacks.StopTrainingOnMaxEpisodes(max_episodes=3))
    assert len(agent.episode_returns) == 3


def test_sb3s_progress_bar_reads_total_timesteps_from_locals(capsys: pytest.CaptureFixture[str]) -> None:
    pytest.importorskip("tqdm")
    agent = QLearning(_env(), seed=2)
    agent.learn(500, callback=callbacks.ProgressBarCallback())
    assert agent.num_timesteps == 500
    capsys.readouterr()
