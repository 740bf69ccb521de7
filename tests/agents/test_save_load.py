"""Save files: zip of JSON + .npy, no pickle, exact resume, clear errors for bad files."""

from __future__ import annotations

import io
import json
import zipfile

import gymnasium as gym
import numpy as np
import pytest

from fuzzyrl.agents import Boltzmann, EpsilonGreedy, Exponential, Linear, QLearning, Sarsa, ScriptedStream
from fuzzyrl.errors import SaveFileError


def _agent(cls=QLearning, **kw):
    return cls(
        gym.make("fuzzyrl/CliffWorld-v0"), alpha=Linear(0.9, 0.1, 5000),
        exploration=EpsilonGreedy(Exponential(1.0, 0.05, 0.999)), seed=7, **kw,
    )  # fmt: skip


def test_round_trip_keeps_everything(tmp_path):
    agent = _agent().learn(3000)
    path = agent.save(tmp_path / "a.zip")
    back = QLearning.load(path, env=gym.make("fuzzyrl/CliffWorld-v0"))
    assert np.array_equal(back.q_table, agent.q_table)
    assert np.array_equal(back.visits, agent.visits)
    assert back.num_timesteps == 3000
    assert back.exploration == agent.exploration and back.alpha == agent.alpha
    assert back.exploration.epsilon.value(back.num_timesteps) == agent.exploration.epsilon.value(3000)
    assert back.rng.bit_generator.state == agent.rng.bit_generator.state
    assert back.episode_returns == agent.episode_returns


@pytest.mark.parametrize("cls", [QLearning, Sarsa])
def test_resume_after_load_is_bit_identical(tmp_path, cls):
    from fuzzyrl.persistence.checkpoint import env_state, restore_env_state

    straight = _agent(cls).learn(6000)
    first = _agent(cls).learn(2500)
    snapshot = env_state(first.env)
    first.save(tmp_path / "a.zip")
    env = gym.make("fuzzyrl/CliffWorld-v0")
    restore_env_state(env, snapshot)
    resumed = cls.load(tmp_path / "a.zip", env=env)
    resumed.learn(3500)
    assert np.array_equal(resumed.q_table, straight.q_table)
    assert resumed.episode_returns == straight.episode_returns


def test_same_agent_same_bytes(tmp_path):
    a = _agent().learn(700).save(tmp_path / "a.zip")
    b = _agent().learn(700).save(tmp_path / "b.zip")
    assert a.read_bytes() == b.read_bytes()


def test_no_pickle_inside(tmp_path):
    path = _agent().learn(100).save(tmp_path / "a.zip")
    with zipfile.ZipFile(path) as zf:
        names = zf.namelist()
        assert "fuzzyrl.json" in names and all(n.endswith((".npy", ".json")) for n in names)
        for n in names:
            if n.endswith(".npy"):
                np.load(io.BytesIO(zf.read(n)), allow_pickle=False)
        meta = json.loads(zf.read("fuzzyrl.json"))
    assert meta["format"] == "fuzzyrl" and meta["kind"] == "agent" and meta["format_version"] == 2


def test_boltzmann_and_scripted_streams_survive(tmp_path):
    agent = QLearning(gym.make("fuzzyrl/CliffWorld-v0"), exploration=Boltzmann(Linear(5, 1, 100)), seed=1)
    agent.rng = ScriptedStream([0.1, 0.7, 0.3], cycle=True)
    agent.learn(10)
    back = QLearning.load(agent.save(tmp_path / "b.zip"))
    assert isinstance(back.rng, ScriptedStream) and back.rng.position == agent.rng.position
    assert back.exploration == agent.exploration


def _rewrite(src, dst, edit_meta=None, drop=None, replace=None):
    with zipfile.ZipFile(src) as zin, zipfile.ZipFile(dst, "w") as zout:
        for name in zin.namelist():
            if name == drop:
                continue
            data = zin.read(name)
            if name == "fuzzyrl.json" and edit_meta:
                meta = json.loads(data)
                edit_meta(meta)
                data = json.dumps(meta).encode()
            if replace and name in replace:
                data = replace[name]
            zout.writestr(name, data)
    return dst


@pytest.fixture
def saved(tmp_path):
    return _agent().learn(500).save(tmp_path / "good.zip")


def test_truncated_file(saved, tmp_path):
    bad = tmp_path / "cut.zip"
    bad.write_bytes(saved.read_bytes()[: saved.stat().st_size // 2])
    with pytest.raises(SaveFileError, match="truncated"):
        QLearning.load(bad)


def test_not_a_zip(tmp_path):
    bad = tmp_path / "x.zip"
    bad.write_text("hello")
    with pytest.raises(SaveFileError, match="not a zip archive"):
        QLearning.load(bad)


def test_zip_not_written_by_fuzzyrl(tmp_path):
    bad = tmp_path / "other.zip"
    with zipfile.ZipFile(bad, "w") as zf:
        zf.writestr("data.pkl", b"\x80\x04K\x01.")
    with pytest.raises(SaveFileError, match="not a fuzzyrl save file"):
        QLearning.load(bad)


def test_foreign_format_marker(saved, tmp_path):
    bad = _rewrite(saved, tmp_path / "f.zip", edit_meta=lambda m: m.update(format="sb3"))
    with pytest.raises(SaveFileError, match="not written by fuzzyrl"):
        QLearning.load(bad)


def test_newer_format_version(saved, tmp_path):
    bad = _rewrite(saved, tmp_path / "v.zip", edit_meta=lambda m: m.update(format_version=99))
    with pytest.raises(SaveFileError, match="format_version 99 is not supported"):
        QLearning.load(bad)


def test_unknown_keys(saved, tmp_path):
    bad = _rewrite(saved, tmp_path / "k.zip", edit_meta=lambda m: m.update(surprise=1))
    with pytest.raises(SaveFileError, match=r"unknown entries \['surprise'\]"):
        QLearning.load(bad)


def test_unknown_member(saved, tmp_path):
    bad = _rewrite(saved, tmp_path / "m.zip", replace=None)
    with zipfile.ZipFile(bad, "a") as zf:
        zf.writestr("extra.npy", b"")
    with pytest.raises(SaveFileError, match=r"unknown members \['extra.npy'\]"):
        QLearning.load(bad)


def test_wrong_shape(saved, tmp_path):
    buf = io.BytesIO()
    np.save(buf, np.zeros((3, 3)))

    def fix(meta):
        meta["arrays"]["q_table"]["shape"] = [3, 3]

    bad = _rewrite(saved, tmp_path / "s.zip", edit_meta=fix, replace={"q_table.npy": buf.getvalue()})
    with pytest.raises(SaveFileError, match=r"q_table has shape \(3, 3\)"):
        QLearning.load(bad)


def test_declared_shape_mismatch(saved, tmp_path):
    buf = io.BytesIO()
    np.save(buf, np.zeros((3, 3)))
    bad = _rewrite(saved, tmp_path / "d.zip", replace={"q_table.npy": buf.getvalue()})
    with pytest.raises(SaveFileError, match=r"array 'q_table' has shape \[3, 3\]"):
        QLearning.load(bad)


def test_pickled_array_refused(saved, tmp_path):
    buf = io.BytesIO()
    np.save(buf, np.array([{"a": 1}], dtype=object), allow_pickle=True)
    bad = _rewrite(saved, tmp_path / "p.zip", replace={"visits.npy": buf.getvalue()})
    with pytest.raises(SaveFileError, match="visits"):
        QLearning.load(bad)


def test_wrong_class_and_env_mismatch(saved):
    with pytest.raises(Exception, match="holds a QLearning, not a Sarsa"):
        Sarsa.load(saved)
    with pytest.raises(SaveFileError, match="48 states"):
        QLearning.load(saved, env=gym.make("FrozenLake-v1"))


def test_missing_file(tmp_path):
    with pytest.raises(SaveFileError, match="no such save file"):
        QLearning.load(tmp_path / "nope.zip")
