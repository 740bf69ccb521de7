"""A reproduction's units: stored, reused with --resume, rerun when their key changes or
their file is damaged; a reproduction killed with SIGKILL and resumed gives the results of
an uninterrupted run."""

from __future__ import annotations

import json
import math
import os
import signal
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import fuzzyrl
from fuzzyrl.reproductions.gridworld import r_learning_unit
from fuzzyrl.reproductions.units import UNITS, Unit, UnitBook, decode, encode, unit_key, units_done

SRC = Path(fuzzyrl.__file__).resolve().parents[1]


def _units(steps: tuple[int, ...] = (1500, 1500, 1500)) -> list[Unit]:
    return [Unit(r_learning_unit, {"seed": seed, "steps": n}, ("rho", "gain")) for seed, n in enumerate(steps)]


def test_encode_keeps_non_finite_floats_and_turns_arrays_into_lists() -> None:
    value = {"a": np.arange(3), "b": (math.inf, -math.inf), "c": np.float64(0.1), "d": [None, True, "x"]}
    text = json.dumps(encode(value), allow_nan=False)
    back = decode(json.loads(text))
    assert back == {"a": [0, 1, 2], "b": [math.inf, -math.inf], "c": 0.1, "d": [None, True, "x"]}
    assert math.isnan(decode(json.loads(json.dumps(encode(math.nan), allow_nan=False))))
    with pytest.raises(TypeError, match="JSON data"):
        encode({"x": object()})


def test_a_second_run_reuses_every_unit_and_a_changed_kwarg_reruns_only_its_unit(tmp_path: Path) -> None:
    first = UnitBook("t", tmp_path)
    fresh = first.run(_units())
    assert (first.ran, first.reused) == (3, 0)
    again = UnitBook("t", tmp_path, resume=True)
    assert again.run(_units()) == fresh and (again.ran, again.reused) == (0, 3)
    changed = UnitBook("t", tmp_path, resume=True)
    out = changed.run(_units((1500, 1500, 2500)))
    assert (changed.ran, changed.reused) == (1, 2)
    assert out[:2] == fresh[:2] and out[2] != fresh[2]
    assert out[2] == r_learning_unit(seed=2, steps=2500)  # a stored result is the function's own
    assert units_done(tmp_path) == (3, 3)
    # without --resume every unit runs again
    fresh_book = UnitBook("t", tmp_path)
    assert fresh_book.run(_units()) == fresh and (fresh_book.ran, fresh_book.reused) == (3, 0)


def test_the_key_depends_on_the_reproduction_the_function_and_the_kwargs() -> None:
    u = _units()[0]
    assert unit_key("t", u) == unit_key("t", Unit(r_learning_unit, {"steps": 1500, "seed": 0}))
    assert len({unit_key("t", u), unit_key("other", u), unit_key("t", _units((7,))[0])}) == 3


@pytest.mark.parametrize("damage", ["truncated", "not json", "other key", "edited result", "missing key", "a folder"])
def test_a_damaged_unit_is_run_again_with_a_warning(tmp_path: Path, damage: str, capsys: Any) -> None:
    units = _units()
    fresh = UnitBook("t", tmp_path).run(units)
    path = tmp_path / UNITS / f"{unit_key('t', units[1])}.json"
    doc = json.loads(path.read_text())
    if damage == "truncated":
        path.write_bytes(path.read_bytes()[:40])
    elif damage == "not json":
        path.write_text("NaN")
    elif damage == "other key":
        path.write_text(json.dumps({**doc, "key": unit_key("t", units[0])}))
    elif damage == "edited result":
        path.write_text(json.dumps({**doc, "result": {**doc["result"], "rho": 12.5}}))
    elif damage == "missing key":  # a consistent file whose result lacks a declared key
        other = UnitBook("t", tmp_path / "x").run([Unit(r_learning_unit, {"seed": 1, "steps": 1500})])
        del other[0]["gain"]
        import hashlib

        digest = hashlib.sha256(json.dumps(other[0], separators=(",", ":")).encode()).hexdigest()
        path.write_text(json.dumps({**doc, "result": other[0], "digest": digest}))
    else:
        path.unlink()
        path.mkdir()
    capsys.readouterr()
    if damage == "a folder":  # cannot be replaced by a file: refused, one line naming it
        with pytest.raises(OSError):
            UnitBook("t", tmp_path, resume=True).run(units)
        assert unit_key("t", units[1]) in capsys.readouterr().err
        return
    book = UnitBook("t", tmp_path, resume=True)
    assert book.run(units) == fresh
    assert (book.ran, book.reused) == (1, 2)
    err = capsys.readouterr().err
    assert f"stored unit {unit_key('t', units[1])} is damaged, running it again" in err and len(err.splitlines()) == 1


def _without_timings(doc: Any) -> Any:
    import re

    if isinstance(doc, dict):
        return {k: _without_timings(v) for k, v in doc.items() if not re.search("seconds|per_second", k)}
    if isinstance(doc, list):
        return [_without_timings(v) for v in doc]
    return doc


def _reproduce(out: Path, *extra: str) -> subprocess.Popen[bytes]:
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(p for p in (str(SRC), os.environ.get("PYTHONPATH")) if p)}
    return subprocess.Popen([sys.executable, "-m", "fuzzyrl", "reproduce", "maze", "--out", str(out), "--quiet",
                             *extra], env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE)  # fmt: skip


def test_a_reproduction_killed_and_resumed_gives_the_results_of_an_uninterrupted_run(tmp_path: Path) -> None:
    whole = _reproduce(tmp_path / "whole")
    killed = _reproduce(tmp_path / "killed")
    units = tmp_path / "killed" / "maze" / UNITS
    end = time.monotonic() + 600
    while killed.poll() is None and len(list(units.glob("*.json"))) < 30 and time.monotonic() < end:
        time.sleep(0.05)
    assert killed.poll() is None, "the run ended before it could be killed"
    killed.send_signal(signal.SIGKILL)
    killed.wait()
    stored = len(list(units.glob("*.json")))
    assert 30 <= stored < 100 and not (tmp_path / "killed" / "maze" / "results.json").exists()
    assert units_done(tmp_path / "killed" / "maze") == (stored, 100)
    assert whole.wait(timeout=600) == 0, whole.stderr.read() if whole.stderr else ""
    resumed = _reproduce(tmp_path / "killed", "--resume")
    out, err = resumed.communicate(timeout=600)
    assert resumed.returncode == 0, err.decode()[-2000:]
    a = json.loads((tmp_path / "whole" / "maze" / "results.json").read_text())
    b = json.loads((tmp_path / "killed" / "maze" / "results.json").read_text())
    assert _without_timings(a) == _without_timings(b)
    assert units_done(tmp_path / "killed" / "maze") == (100, 100)


def test_reproduce_refuses_an_address_without_ray(tmp_path: Path, capsys: Any) -> None:
    from fuzzyrl.cli import main

    assert main(["reproduce", "maze", "--out", str(tmp_path), "--address", "127.0.0.1:1"]) == 2
    assert "--address is only used with --executor ray" in capsys.readouterr().err
    assert not (tmp_path / "maze").exists()


def test_any_bytes_in_a_unit_file_are_refused_or_are_the_unit_itself(tmp_path: Path) -> None:
    from hypothesis import given, settings
    from hypothesis import strategies as st

    from fuzzyrl.errors import SaveFileError
    from fuzzyrl.reproductions.units import UnitTask, _document, read_unit, write_unit

    task = UnitTask("m", "f", {"seed": 1}, "k1")
    good = tmp_path / "good.json"
    write_unit(good, _document(task, {"rho": 0.25, "curve": [1, 2, {"__float__": "inf"}]}))
    original = good.read_bytes()

    @settings(max_examples=300, deadline=None)
    @given(st.one_of(st.binary(max_size=300), st.integers(0, len(original) - 1).map(lambda n: original[:n]),
                     st.tuples(st.integers(0, len(original) - 1), st.integers(0, 255)).map(
                         lambda t: original[:t[0]] + bytes([t[1]]) + original[t[0] + 1:])))  # fmt: skip
    def check(data: bytes) -> None:
        path = tmp_path / "unit.json"
        path.write_bytes(data)
        try:
            result = read_unit(path, "k1", ("rho",))
        except SaveFileError:
            return
        assert result == {"rho": 0.25, "curve": [1, 2, math.inf]}

    check()


def test_a_unit_key_covers_the_code_it_runs_not_only_its_own_module() -> None:
    # Before: only the reproduction module's source was hashed, so an edit to the robot
    # world or to the compiled tabular loop reused stale units under --resume.
    from fuzzyrl.reproductions.units import source_files

    files = source_files("fuzzyrl.reproductions.robot_table1")
    names = {str(p).replace("\\", "/").split("/fuzzyrl/", 1)[1] for p in files}
    assert "reproductions/robot_table1.py" in names
    assert {"envs/robot/base.py", "agents/compiled/tabular.py", "reproductions/verdicts.py"} <= names
    assert "cli/main.py" not in names  # what it imports, not the whole package
