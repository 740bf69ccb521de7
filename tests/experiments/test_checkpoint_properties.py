"""Property test: a resumed run on mutated checkpoints (state.json values, the agent's save
file, the append-only logs) either resumes and finishes or raises SaveFileError; never
another exception, never a crash."""

from __future__ import annotations

import dataclasses
import json
import os
import shutil
import zipfile
from pathlib import Path
from typing import Any

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from fuzzyrl.errors import SaveFileError
from fuzzyrl.experiments.config import load_config
from fuzzyrl.experiments.runner import RunTask, run_task

from .test_runner import Crash, crash_after

EXAMPLES = int(os.environ.get("FUZZYRL_PROPERTY_EXAMPLES", "12"))

VALUES = st.none() | st.booleans() | st.text(max_size=6) | st.sampled_from(
    [0, 1, -1, 3, 47, 48, 60, 2**31, 2**63, 10**12, 0.5, -0.0, 1e308, [], {}, [1, 2], {"a": 1}]
) | st.integers(-(2**66), 2**66)  # fmt: skip


def _paths(node: Any, path: tuple[Any, ...] = ()) -> list[tuple[Any, ...]]:
    out = [path] if path else []
    if isinstance(node, dict):
        for k, v in node.items():
            out += _paths(v, (*path, k))
    elif isinstance(node, list) and len(node) < 20:
        for i, v in enumerate(node):
            out += _paths(v, (*path, i))
    return out


def _set(doc: Any, path: tuple[Any, ...], value: Any) -> None:
    for key in path[:-1]:
        doc = doc[key]
    doc[path[-1]] = value


#: learner -> (env id, its kwargs, the [agent] table's extra keys, steps, checkpoint every)
LEARNERS: dict[str, tuple[str, str, str, int, int]] = {
    "sarsa": ("fuzzyrl/CliffWorld-v0", "{}", "alpha = 0.5\nexploration = 0.1", 1500, 500),
    "dyna_q": ("fuzzyrl/ShortcutMaze-v0", "{max_episode_steps = 200}", "n_planning = 3", 1500, 500),
    "l_ri": ("fuzzyrl/BernoulliBandit-v0", "{probs = [0.2, 0.8]}", "a = 0.05", 1500, 500),
    "larc": ("fuzzyrl/AssociativeBandit-v0", "{}", "alpha = 0.3", 1500, 500),
    "fuzzy_q_learning": ("fuzzyrl/RobotGoalSeeking-v0", "{}", "exploration = 0.2", 300, 100),
    "multiple_models": ("fuzzyrl/SwitchingPlant-v0", "{}", "window = 8", 600, 200),
    "active_perception": ("fuzzyrl/AliasingWorld-v0", "{}", "gamma = 0.9", 1500, 500),
}

CONFIG = """
name = "t"
seeds = [0]
[env]
id = "{env}"
kwargs = {kwargs}
[agent]
name = "{name}"
{agent}
[budget]
steps = {steps}
checkpoint_every = {every}
[eval]
every = {every}
episodes = 1
max_steps = 50
"""

_CRASHED: dict[str, tuple[RunTask, Path]] = {}


def _crashed(name: str, root: Path) -> tuple[RunTask, Path]:
    """A run of ``name`` killed after its second checkpoint (two checkpoints on disk)."""
    if name not in _CRASHED:
        env, kwargs, agent, steps, every = LEARNERS[name]
        folder = root / name
        folder.mkdir()
        (folder / "exp.toml").write_text(CONFIG.format(env=env, kwargs=kwargs, name=name, agent=agent,
                                                       steps=steps, every=every))  # fmt: skip
        cfg = load_config(folder / "exp.toml")
        task = RunTask(cfg, 0, str(folder / "pristine"), "t/seed-0", quiet=True)
        with pytest.raises(Crash):
            run_task(task, crash_after(2 * every))
        _CRASHED[name] = (task, folder)
    return _CRASHED[name]


@pytest.fixture(scope="module")
def root(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return tmp_path_factory.mktemp("ckpt")


@settings(max_examples=EXAMPLES, deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])  # fmt: skip
@pytest.mark.parametrize("name", sorted(LEARNERS))
@given(data=st.data())
def test_mutated_checkpoints_resume_or_raise_save_file_error(name: str, root: Path, data: st.DataObject) -> None:
    task, home = _crashed(name, root)
    folder = home / "mutated"
    shutil.rmtree(folder, ignore_errors=True)
    shutil.copytree(task.folder, folder)
    cks = sorted((folder / "checkpoints").glob("ckpt-*"))
    target = data.draw(st.sampled_from(["state", "agent", "log"]))
    for ck in cks if data.draw(st.booleans()) else cks[-1:]:
        if target == "state":
            doc = json.loads((ck / "state.json").read_text())
            _set(doc, data.draw(st.sampled_from(_paths(doc))), data.draw(VALUES))
            (ck / "state.json").write_text(json.dumps(doc))
        elif target == "agent":
            with zipfile.ZipFile(ck / "agent.zip") as zf:
                members = {n: zf.read(n) for n in zf.namelist()}
            doc = json.loads(members["fuzzyrl.json"])
            _set(doc, data.draw(st.sampled_from(_paths(doc))), data.draw(VALUES))
            members["fuzzyrl.json"] = json.dumps(doc).encode()
            with zipfile.ZipFile(ck / "agent.zip", "w") as zf:
                for n, d in members.items():
                    zf.writestr(n, d)
    if target == "log":
        log = folder / "checkpoints" / data.draw(st.sampled_from(["episodes.bin", "metrics.jsonl"]))
        raw = bytearray(log.read_bytes())
        if raw:
            i = data.draw(st.integers(0, len(raw) - 1))
            if data.draw(st.booleans()):
                del raw[i:]
            else:
                raw[i] ^= data.draw(st.integers(1, 255))
        log.write_bytes(bytes(raw))
    try:
        run_task(dataclasses.replace(task, folder=str(folder), resume=True))
    except SaveFileError:
        return
    assert (folder / "summary.json").is_file()


@pytest.mark.parametrize("name", sorted(LEARNERS))
def test_every_learner_runs_from_a_config_and_resumes_bit_identically(name: str, root: Path) -> None:
    """Before: ``fuzzyrl run`` passed ``fast_path`` to every learner and hashed ``q_table``,
    so only the tabular learners could run from a config at all."""
    from .test_runner import run_outputs

    task, home = _crashed(name, root)
    straight = dataclasses.replace(task, folder=str(home / "straight"))
    run_task(straight)
    resumed = dataclasses.replace(task, folder=str(home / "resumed"))
    shutil.copytree(task.folder, resumed.folder)
    run_task(dataclasses.replace(resumed, resume=True))
    assert run_outputs(Path(resumed.folder)) == run_outputs(Path(straight.folder))
