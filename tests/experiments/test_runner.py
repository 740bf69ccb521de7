"""The run loop: chunked learning is exact, schedules survive save/load, resume is exact."""

from __future__ import annotations

import dataclasses
import json
import zipfile
from pathlib import Path

import numpy as np
import pytest

import fuzzyrl
from fuzzyrl.agents import (
    Boltzmann,
    EpsilonGreedy,
    Exponential,
    Linear,
    QLearning,
    Sarsa,
    TabularAgent,
)
from fuzzyrl.experiments.config import load_config
from fuzzyrl.experiments.experiment import read_metrics
from fuzzyrl.experiments.runner import RunTask, run_task
from fuzzyrl.persistence import checkpoint

from .conftest import config_text


def _agent(cls: type, fast: bool, exploration: object, alpha: object = 0.5) -> TabularAgent:
    env = fuzzyrl.make("fuzzyrl/CliffWorld-v0")
    return cls(env, alpha=alpha, gamma=0.99, exploration=exploration, seed=11)


@pytest.mark.parametrize("fast", [True, False], ids=["compiled", "per-step"])
@pytest.mark.parametrize("cls", [QLearning, Sarsa])
def test_learn_in_chunks_equals_one_call(cls, fast):
    whole = _agent(cls, fast, 0.1)
    whole.learn(3000, fast_path=fast)
    parts = _agent(cls, fast, 0.1)
    for n in (1, 499, 1000, 1, 1499):
        parts.learn(n, fast_path=fast)
    assert np.array_equal(whole.q_table, parts.q_table)
    assert whole.episode_returns == parts.episode_returns
    assert whole.rng.bit_generator.state == parts.rng.bit_generator.state


SCHEDULES = {
    "epsilon linear": (EpsilonGreedy(Linear(0.5, 0.01, 2000)), 0.5),
    "temperature exponential": (Boltzmann(Exponential(5.0, 0.1, 0.999)), "1/n"),
    "alpha linear": (EpsilonGreedy(0.1), Linear(0.9, 0.05, 3000)),
}


@pytest.mark.parametrize("fast", [True, False], ids=["compiled", "per-step"])
@pytest.mark.parametrize("name", sorted(SCHEDULES))
def test_schedules_survive_save_load_with_their_state(name, fast, tmp_path):
    exploration, alpha = SCHEDULES[name]
    straight = _agent(QLearning, fast, exploration, alpha)
    straight.learn(2500, fast_path=fast)
    first = _agent(QLearning, fast, exploration, alpha)
    first.learn(1200, fast_path=fast)
    first.save(tmp_path / "a.zip")
    env = fuzzyrl.make("fuzzyrl/CliffWorld-v0")
    env.reset(seed=0)
    state = checkpoint.env_state(first.env)
    resumed = QLearning.load(tmp_path / "a.zip", env=env)
    checkpoint.restore_env_state(env, state)
    assert resumed.exploration.to_dict() == first.exploration.to_dict()
    assert resumed.alpha.to_dict() == first.alpha.to_dict()
    assert resumed.num_timesteps == 1200  # the schedules' clock
    resumed.learn(1300, fast_path=fast)
    assert np.array_equal(straight.q_table, resumed.q_table)
    assert straight.episode_returns == resumed.episode_returns


def run_outputs(folder: Path) -> dict[str, bytes]:
    """A finished run's result files; ``agent.zip`` as its members (zip headers hold times)."""
    out = {
        p.name: p.read_bytes()
        for p in folder.iterdir()
        if p.is_file() and p.name not in ("run.json", "agent.zip")
    }
    with zipfile.ZipFile(folder / "agent.zip") as zf:
        for name in zf.namelist():
            data = zf.read(name)
            if name == "fuzzyrl.json":
                data = json.dumps(json.loads(data), sort_keys=True).encode()
            out[f"agent.zip:{name}"] = data
    return out


class Crash(Exception):
    """Raised from the progress hook: the loop dies right after a chunk (and its checkpoint)."""


def crash_after(k: int):
    def hook(run_id: str, steps: int) -> None:
        hook.t += steps  # type: ignore[attr-defined]
        if hook.t >= k:  # type: ignore[attr-defined]
            raise Crash(k)

    hook.t = 0  # type: ignore[attr-defined]
    return hook


@pytest.mark.parametrize("fast", ['"auto"', "false"], ids=["compiled", "per-step"])
def test_resume_after_a_crash_is_bit_identical(fast, write_config, tmp_path):
    cfg = load_config(
        write_config(config_text(seeds="[5]", steps=3000, every=500, fast=fast, eval_every=1000))
    )
    task = RunTask(cfg, 5, str(tmp_path / "ref"), "t/seed-5", quiet=True)
    run_task(task)
    expected = run_outputs(tmp_path / "ref")
    metrics = read_metrics(tmp_path / "ref" / "metrics.csv")
    assert metrics["timesteps"] == [500, 1000, 1500, 2000, 2500, 3000]
    assert [v is not None for v in metrics["eval_return"]] == [
        False,
        True,
        False,
        True,
        False,
        True,
    ]
    assert not (tmp_path / "ref" / "checkpoints").exists()  # removed once the run finished
    for k in (500, 1500, 2000):
        folder = tmp_path / f"crash{k}"
        crashed = dataclasses.replace(task, folder=str(folder))
        with pytest.raises(Crash):
            run_task(crashed, crash_after(k))
        assert checkpoint.latest(folder).timesteps == k
        assert not (folder / "summary.json").exists()
        run_task(dataclasses.replace(crashed, resume=True))
        assert run_outputs(folder) == expected, f"resumed after step {k}: results differ"


def test_checkpoint_folder_is_atomic_and_pruned(tmp_path):
    env = fuzzyrl.make("fuzzyrl/CliffWorld-v0")
    agent = QLearning(env, alpha=0.5, gamma=1.0, exploration=0.1, seed=1)
    log = checkpoint.RunLog(tmp_path)
    for _ in range(4):
        agent.learn(100)
        checkpoint.save(tmp_path, agent, env, log, [])
    names = sorted(p.name for p in (tmp_path / "checkpoints").iterdir())
    assert names == ["ckpt-000000000300", "ckpt-000000000400", "episodes.bin", "metrics.jsonl"]
    # a torn temporary folder (a writer killed mid-way) is ignored and cleaned up
    (tmp_path / "checkpoints" / ".tmp-ckpt-000000000500-999999").mkdir()
    (tmp_path / "checkpoints" / "ckpt-000000000600").mkdir()  # no files: not complete
    latest = checkpoint.latest(tmp_path)
    assert latest is not None and latest.timesteps == 400
    state = json.loads((latest.path / "state.json").read_text())
    assert state["env"]["s"] == env.unwrapped.s


def test_episode_budget_stops_on_episodes_and_resumes_exactly(write_config, tmp_path):
    text = config_text(seeds="[2]", steps=10**6, every=700, eval_every=0).replace(
        "steps = 1000000", "steps = 1000000\nepisodes = 60"
    )
    cfg = load_config(write_config(text))
    task = RunTask(cfg, 2, str(tmp_path / "ref"), "t/seed-2", quiet=True)
    run_task(task)
    rows = read_metrics(tmp_path / "ref" / "metrics.csv")
    assert rows["episodes"][-1] == 60 and rows["timesteps"][-1] < 10**6
    assert rows["eval_return"][-1] is not None and all(v is None for v in rows["eval_return"][:-1])
    crashed = dataclasses.replace(task, folder=str(tmp_path / "c"))
    with pytest.raises(Crash):
        run_task(crashed, crash_after(1400))
    run_task(dataclasses.replace(crashed, resume=True))
    assert run_outputs(tmp_path / "c") == run_outputs(tmp_path / "ref")


class _Counter:
    """A minimal non-tabular world with get_state()/set_state()."""

    def __init__(self) -> None:
        import gymnasium

        self.unwrapped = self
        self.np_random = np.random.default_rng(0)
        self.n = 0
        self.observation_space = gymnasium.spaces.Discrete(3)

    def get_state(self) -> dict:
        return {"n": self.n}

    def set_state(self, state: dict) -> None:
        self.n = state["n"]

    def reset(self, seed=None):
        return 0, {}


def test_env_state_uses_get_state_and_set_state():
    env = _Counter()
    env.n = 7
    env.np_random.random()
    state = checkpoint.env_state(env)
    other = _Counter()
    checkpoint.restore_env_state(other, json.loads(json.dumps(state)))
    assert other.n == 7 and other.np_random.random() == env.np_random.random()
