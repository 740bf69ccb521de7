"""Every learner declares the arrays it saves (names, dtypes, shapes in its sizes, what the
values must be) and one generic check reads every file against the declarations: a learner
saving an array its declaration omits is caught when it saves, a file holding an array no
declaration names is refused, and a declared array is checked without the learner's code.
The ``state`` entries are declared the same way (``saved_entries``)."""

from __future__ import annotations

from pathlib import Path
from typing import Any, ClassVar

import numpy as np
import pytest
from crafted import LEARNERS, edit, make_env, read_members, trained

from fuzzyrl.agents.q_learning import QLearning
from fuzzyrl.agents.registry import AGENTS
from fuzzyrl.errors import SaveFileError
from fuzzyrl.persistence.loadcheck import SavedArray, declared_names


class _Undeclared(QLearning):
    """Saves a table of its own without declaring it."""

    name: ClassVar[str] = "undeclared_q"

    def _state_arrays(self) -> dict[str, np.ndarray]:
        return {**super()._state_arrays(), "traces": np.zeros(self.n_states)}


class _Declared(_Undeclared):
    """The same table, declared: one count per state."""

    name: ClassVar[str] = "declared_q"
    saved_arrays: ClassVar[dict[str, SavedArray]] = {
        **QLearning.saved_arrays, "traces": SavedArray("float64", ("S",), "finite"),
    }

    def _restore_state(self, chk: Any, state: dict[str, Any], arrays: dict[str, np.ndarray], env: Any) -> None:
        super()._restore_state(chk, state, arrays, env)
        self.restored = arrays["traces"]


@pytest.fixture
def registered():
    for cls in (_Undeclared, _Declared):
        AGENTS[cls.name] = cls
    yield
    for cls in (_Undeclared, _Declared):
        AGENTS.pop(cls.name, None)


def test_a_learner_saving_an_array_its_schema_omits_is_caught(registered, tmp_path: Path) -> None:
    agent = _Undeclared(make_env("q_learning"), seed=0)
    with pytest.raises(AssertionError, match=r"_Undeclared saves the arrays \['traces'\]"):
        agent.save(tmp_path / "a.zip")
    assert not (tmp_path / "a.zip").exists()


def test_a_declared_array_is_checked_by_the_generic_restore(registered, tmp_path: Path) -> None:
    env = make_env("q_learning")
    path = _Declared(env, seed=0).save(tmp_path / "a.zip")
    assert _Declared.load(path, env=env).restored.shape == (48,)
    for bad, match in [
        (np.zeros(47), r"traces has shape \(47,\), expected \(48,\)"),
        (np.zeros(48, dtype=np.int64), "traces has dtype int64, expected float64"),
        (np.full(48, np.nan), r"traces holds .*nan.* at \(0,\); values must be finite"),
    ]:
        with pytest.raises(SaveFileError, match=match):
            _Declared.load(edit(path, tmp_path / "bad.zip", arrays={"traces": bad}), env=env)


@pytest.mark.parametrize("name", sorted(LEARNERS))
def test_every_learner_declares_what_it_saves_and_refuses_an_undeclared_array(name: str, tmp_path: Path) -> None:
    cls, path = trained(name, tmp_path)
    agent = cls.load(path, env=make_env(name))
    saved = {n[: -len(".npy")] for n in read_members(path) if n.endswith(".npy")}
    own = saved - {"episode_returns", "episode_lengths"}
    assert own and own <= declared_names(cls.saved_arrays, agent.saved_sizes())
    with pytest.raises(SaveFileError, match=r"holds the arrays \['junk'\], which this learner does not save"):
        cls.load(edit(path, tmp_path / "junk.zip", arrays={"junk": np.zeros(3)}), env=make_env(name))
    # its state entries are declared too: exactly those are saved, and an undeclared one is refused
    assert set(agent._state_entries()) == set(agent.saved_entries())
    junk = edit(path, tmp_path / "junk.zip", meta=lambda doc: doc["state"].__setitem__("junk", 1))
    with pytest.raises(SaveFileError, match="'state' has the unknown entry 'junk'"):
        cls.load(junk, env=make_env(name))
