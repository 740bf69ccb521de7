"""A learner's tables in a file: the act semantics travel with them, bad files are refused,
and the viewer plays them (``soccer replay --red FILE``)."""

from __future__ import annotations

import json
import zipfile
from pathlib import Path

import numpy as np
import pytest

from fuzzyrl.cli import main
from fuzzyrl.envs.soccer import decision as dp
from fuzzyrl.envs.soccer.learned import load_learner_tables, save_learner_tables
from fuzzyrl.envs.soccer.recording import record_match
from fuzzyrl.errors import ConfigError, SaveFileError


def _tables(tmp_path: Path, semantics: str = "thesis", actions: int = 128, n: int = 1) -> Path:
    q = np.random.default_rng(3).random((n, 128, actions))
    return save_learner_tables(tmp_path / f"t_{semantics}_{actions}_{n}.zip", q, actions=actions,
                               act_semantics=semantics, note="test")  # fmt: skip


def test_round_trip_keeps_tables_and_act_semantics(tmp_path: Path) -> None:
    path = _tables(tmp_path, "thesis", 128, 4)
    learner = load_learner_tables(path)
    assert learner.act_semantics == "thesis" and learner.actions == 128 and learner.q_tables.shape == (4, 128, 128)
    q = np.random.default_rng(3).random((4, 128, 128))
    assert np.array_equal(learner.q_tables, q)
    hs = learner.handlers()
    assert [h.masks.tolist() for h in hs] == [np.argmax(q[k], axis=1).tolist() for k in range(4)]
    four = load_learner_tables(_tables(tmp_path, "fuzzyrl", 4))
    greedy = np.argmax(four.q_tables[0], axis=1)
    assert four.handlers()[0].masks.tolist() == dp.masks_from_actions(greedy, 4).tolist()


def _rewrite(path: Path, out: Path, **changes: object) -> Path:
    with zipfile.ZipFile(path) as zf:
        members = {n: zf.read(n) for n in zf.namelist()}
    meta_name = next(n for n in members if n.endswith(".json"))
    doc = json.loads(members[meta_name])
    doc.update(changes)
    members[meta_name] = json.dumps(doc).encode()
    with zipfile.ZipFile(out, "w") as zf:
        for n, data in members.items():
            zf.writestr(n, data)
    return out


@pytest.mark.parametrize(("change", "message"), [
    ({"act_semantics": "book"}, "act_semantics"), ({"actions": 7}, "actions"), ({"team": 2}, "team"),
    ({"macro_actions": [1, 2, 3]}, "macro_actions"), ({"actions": 4}, "q_tables"),
])  # fmt: skip
def test_a_bad_file_is_refused_naming_the_entry(tmp_path: Path, change: dict, message: str) -> None:
    bad = _rewrite(_tables(tmp_path), tmp_path / "bad.zip", **change)
    with pytest.raises(SaveFileError, match=message):
        load_learner_tables(bad)


def test_saving_refuses_what_is_not_a_learner(tmp_path: Path) -> None:
    with pytest.raises(ConfigError, match="act_semantics"):
        save_learner_tables(tmp_path / "x.zip", np.zeros((128, 4)), actions=4, act_semantics="book")
    with pytest.raises(ConfigError, match="shape"):
        save_learner_tables(tmp_path / "x.zip", np.zeros((2, 128, 4)), actions=4, act_semantics="thesis")
    assert not (tmp_path / "x.zip").exists()


def test_record_match_plays_the_tables_under_their_semantics(tmp_path: Path) -> None:
    path = _tables(tmp_path, "thesis", 128)
    rec = record_match(300, seed=1, red=str(path), every=50)
    plain = record_match(300, seed=1, red="default", every=50)
    assert len(rec.frames) == 7 and rec.teams == (str(path), "default")
    assert any(not np.array_equal(a.pos, b.pos) for a, b in zip(rec.frames, plain.frames, strict=True))
    other = _tables(tmp_path, "fuzzyrl", 128)
    with pytest.raises(ConfigError, match="different act semantics"):
        record_match(10, red=str(path), blue=str(other))
    assert record_match(60, red=str(path), blue=str(path), every=60).frames[-1].tick == 60


def test_replay_cli_takes_a_learner_file_for_either_side(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    path = _tables(tmp_path, "thesis", 4)
    out = tmp_path / "m.html"
    assert main(["soccer", "replay", "--blue", str(path), "--ticks", "120", "-o", str(out)]) == 0
    assert out.stat().st_size > 1000
    assert main(["soccer", "replay", "--red", str(tmp_path / "missing.zip"), "--ticks", "10", "-o", str(out)]) == 2
    assert "no such save file" in capsys.readouterr().err


def test_an_agent_trained_on_the_env_is_saved_with_the_envs_act_semantics(tmp_path: Path) -> None:
    from fuzzyrl.agents import QLearning
    from fuzzyrl.envs.soccer.env import SimpleSoccerEnv
    from fuzzyrl.envs.soccer.learned import save_agent_tables
    from fuzzyrl.envs.soccer.params import SoccerParams

    env = SimpleSoccerEnv(actions=4, team=1, params=SoccerParams(act_semantics="thesis"),
                          macro_actions=(64, 16, 8, 2))  # fmt: skip
    agent = QLearning(env, seed=0)
    agent.learn(total_timesteps=30)
    learner = load_learner_tables(save_agent_tables(agent, tmp_path / "a.zip"))
    assert (learner.act_semantics, learner.actions, learner.team, learner.macro_actions) == ("thesis", 4, 1,
                                                                                             (64, 16, 8, 2))
    assert np.array_equal(learner.q_tables[0], np.asarray(agent.q_table))
    assert set(learner.handlers()[0].masks.tolist()) <= {64, 16, 8, 2}
    with pytest.raises(ConfigError, match="SimpleSoccerEnv"):
        import gymnasium

        save_agent_tables(QLearning(gymnasium.make("FrozenLake-v1"), seed=0), tmp_path / "b.zip")
