"""The match against trajectories recorded before its two implementations (a Python reference
and a compiled twin, kept equal tick by tick) became one: same seeds, same numbers, with the
kernels compiled and with ``NUMBA_DISABLE_JIT=1`` (the engine run as plain Python)."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from fuzzyrl.envs.soccer.game import SoccerGame

HERE = Path(__file__).parent
sys.path.insert(0, str(HERE))
import golden_cases  # noqa: E402

GOLDEN = json.loads((HERE / "fixtures" / "golden_trajectories.json").read_text())


@pytest.mark.parametrize("name", list(golden_cases.cases()))
def test_the_match_plays_the_recorded_trajectories(name: str) -> None:
    assert golden_cases.play(SoccerGame, name) == GOLDEN[name]


def test_the_engine_runs_as_plain_python_with_the_same_numbers() -> None:
    """A short match of each act semantics with Numba's JIT off, in a subprocess: the recorded
    positions, scores and per-tick hashes of its first 300 ticks."""
    ticks = 300
    code = ("import json, sys; sys.path.insert(0, sys.argv[1]); import golden_cases as gc; "
            "from fuzzyrl.envs.soccer.game import SoccerGame; "
            f"print(json.dumps({{n: gc.play(SoccerGame, n, {ticks})['snapshots'] "
            "for n in ('book_fuzzyrl_random', 'book_thesis_external')}))")  # fmt: skip
    env = {**os.environ, "NUMBA_DISABLE_JIT": "1"}
    out = subprocess.run([sys.executable, "-W", "ignore", "-c", code, str(HERE)], capture_output=True, text=True,
                         env=env, timeout=600)  # fmt: skip
    assert out.returncode == 0, out.stderr[-2000:]
    got = json.loads(out.stdout)
    for name, snaps in got.items():
        assert snaps == [s for s in GOLDEN[name]["snapshots"] if s["tick"] <= ticks], name
