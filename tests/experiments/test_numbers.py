"""Non-finite numbers are caught where they arise, and nothing unloadable is written.

Before: a reward weight of 1e308 overflowed the episode returns silently; ``summary.json``
held the string "-inf", the run crashed printing it and ``fuzzyrl results`` crashed on the
store; an FCL output range of ±1e308 made every Mamdani output NaN and the run ended with
exit 0.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from fuzzyrl.errors import NonFiniteError
from fuzzyrl.experiments.runner import RunTask, check_finite, run_task
from fuzzyrl.fuzzy.fcl import FCLSyntaxError, parse_fcl
from fuzzyrl.persistence import store

from .conftest import config_text, files_under
from .test_hardening import _FCL, _REWARD, _fcl, _inproc, _one_line


def test_overflowing_reward_weight_stops_the_run_before_anything_is_written(write_config, tmp_path, capsys):
    _fcl(tmp_path)
    text = config_text(seeds="[0]", steps=2000, every=1000) + _REWARD.format(expr='"obs % 12"')
    path = write_config(text.replace("weight = 0.5", "weight = 1e308"))
    out = tmp_path / "o"
    err = _one_line(_inproc(capsys, "run", str(path), "--out", str(out), "--quiet"),
                    "returned inf", "fuzzy reward 'r.fcl'", "weight 1e+308", "steps 0..1,000")
    assert "Traceback" not in err
    # nothing non-finite on disk; every JSON file there is strict JSON
    for f in files_under(out):
        if f.suffix == ".json":
            json.loads(f.read_text(), parse_constant=pytest.fail)
            assert '"-inf"' not in f.read_text() and '"inf"' not in f.read_text()
        assert f.name != "summary.json"
    # the store stays listable
    proc = _inproc(capsys, "results", "--root", str(out))
    assert proc.returncode == 0, proc.stderr


def test_fcl_ranges_that_overflow_are_refused_when_read() -> None:
    huge = _FCL.replace("RANGE := (0 .. 1);", "RANGE := (-1e308 .. 1e308);")
    with pytest.raises(FCLSyntaxError, match=r"outside ±1e\+100"):
        parse_fcl(huge)
    with pytest.raises(FCLSyntaxError, match=r"parameter 1e\+200 is outside"):
        parse_fcl(_FCL.replace("TERM some := (0, 0) (1, 1);", "TERM some := (0, 0) (1e200, 1);"))


def test_agent_table_and_episode_returns_are_checked_per_chunk() -> None:
    class Agent:
        num_timesteps = 1234
        episode_returns = [1.0, -math.inf]
        episode_lengths = [3, 4]
        q_table = np.zeros((3, 2))

    check_finite(Agent(), 1000, 2)  # the bad episode is older than the chunk
    with pytest.raises(NonFiniteError, match=r"steps 1,000..1,234: episode 2 returned -inf"):
        check_finite(Agent(), 1000, 0)
    a = Agent()
    a.episode_returns = [1.0]
    a.q_table = np.zeros((3, 2))
    a.q_table[2, 1] = np.nan
    with pytest.raises(NonFiniteError, match=r"the agent's q_table\[2, 1\] is nan"):
        check_finite(a, 1000, 0)


def test_write_json_refuses_non_finite_floats(tmp_path: Path) -> None:
    target = tmp_path / "s.json"
    for bad in ({"final": {"x": -math.inf}}, {"a": [1.0, np.float64("nan")]}, {"q": np.array([0.0, np.inf])}):
        with pytest.raises(NonFiniteError, match="JSON holds finite numbers only"):
            store.write_json(target, bad)
        assert not target.exists() and not list(tmp_path.iterdir())
    with pytest.raises(NonFiniteError, match=r"final\.x is -inf"):
        store.write_json(target, {"final": {"x": -math.inf}})
    store.write_json(target, {"t": [math.inf, math.nan]}, non_finite="encode")
    assert json.loads(target.read_text()) == {"t": ["inf", None]}


def test_a_non_finite_q_value_never_reaches_a_checkpoint(write_config, tmp_path) -> None:
    """A run whose rewards overflow within the first chunk leaves no checkpoint at all."""
    _fcl(tmp_path)
    text = config_text(seeds="[0]", steps=2000, every=1000) + _REWARD.format(expr='"obs % 12"')
    from fuzzyrl.experiments.config import load_config

    cfg = load_config(write_config(text.replace("weight = 0.5", "weight = 1e308")))
    folder = tmp_path / "run"
    with pytest.raises(NonFiniteError):
        run_task(RunTask(cfg, 0, str(folder), "t/seed-0", quiet=True))
    written = files_under(folder) if folder.exists() else []
    assert not [p for p in written if p.suffix in (".zip", ".json")], written
