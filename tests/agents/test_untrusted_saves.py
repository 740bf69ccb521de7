"""Save files are untrusted input: crafted files are refused with SaveFileError before anything
runs (indices, counts, probabilities, finiteness), reading them is bounded (zip bombs, declared
sizes), malformed JSON never escapes as another exception, and loading touches no global state.

The memory tests load in a subprocess whose address space is capped (``RLIMIT_AS``), so a loader
that tries to allocate gigabytes fails there with MemoryError instead of taking the machine.
"""

from __future__ import annotations

import json
import re
import subprocess
import sys
import zlib
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from crafted import (
    LEARNERS,
    SRC,
    edit,
    load_limited,
    make_env,
    npy_header,
    raw_zip,
    read_members,
    trained,
    write_members,
    zero_stream,
)

from fuzzyrl.errors import SaveFileError


@pytest.fixture(scope="module")
def saves(tmp_path_factory: pytest.TempPathFactory) -> dict[str, tuple[type, Path]]:
    folder = tmp_path_factory.mktemp("saves")
    return {name: trained(name, folder) for name in LEARNERS}


def _state(key: str, value: Any) -> Any:
    return lambda doc: doc["state"].__setitem__(key, value)


def _refused(cls: type, path: Path, match: str, name: str) -> None:
    with pytest.raises(SaveFileError, match=match):
        cls.load(path, env=make_env(name))


# ---------------------------------------------------------------------- item 1: indices and values
@pytest.mark.parametrize("value", [60, 10**9, -1, 48, True, 2.5, "3"])
def test_state_index_outside_the_world_is_refused(saves, tmp_path, value) -> None:
    cls, good = saves["q_learning"]
    bad = edit(good, tmp_path / "s.zip", meta=_state("state", value))
    _refused(cls, bad, "state.state", "q_learning")


def test_crafted_state_no_longer_segfaults_the_compiled_loop(saves, tmp_path) -> None:
    """Before: ``state = 10**9`` loaded and ``learn()`` died with SIGSEGV in the compiled loop."""
    _, good = saves["q_learning"]
    bad = edit(good, tmp_path / "s.zip", meta=_state("state", 10**9))
    code = (
        f"import sys; sys.path.insert(0, {str(SRC)!r})\n"
        "import gymnasium as gym, fuzzyrl\nfrom fuzzyrl.agents import QLearning\n"
        "try:\n"
        f"    QLearning.load({str(bad)!r}, env=gym.make('fuzzyrl/CliffWorld-v0')).learn(1000)\n"
        "    print('learned')\n"
        "except fuzzyrl.SaveFileError as exc:\n    print('SaveFileError', exc)\n"
    )
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, f"exit {proc.returncode}: {proc.stderr[-500:]}"
    assert proc.stdout.startswith("SaveFileError") and "state.state" in proc.stdout


@pytest.mark.parametrize(
    "name,edit_kw,match",
    [
        ("sarsa", {"meta": _state("pending", 4)}, "state.pending"),
        ("sarsa", {"meta": _state("pending", -2)}, "state.pending"),
        ("q_learning", {"arrays": {"visits": np.full((48, 4), -1, dtype=np.int64)}}, "visits"),
        ("q_learning", {"arrays": {"q_table": np.full((48, 4), np.nan)}}, "q_table"),
        ("q_learning", {"arrays": {"q_table": np.full((48, 4), np.inf)}}, "q_table"),
        ("q_learning", {"meta": _state("num_timesteps", -5)}, "num_timesteps"),
        ("q_learning", {"meta": _state("ep_len", "many")}, "ep_len"),
        ("q_learning", {"arrays": {"episode_lengths": np.array([-3], dtype=np.int64),
                                   "episode_returns": np.array([1.0])}}, "episode_lengths"),
        ("r_learning", {"meta": lambda d: d["state"]["extra"].update(rho="nan")}, "rho"),
        ("dyna_q", {"arrays": {"model_next": np.full((48, 4), 99, dtype=np.int64)}}, "model_next"),
        ("dyna_q", {"arrays": {"planning_pairs": np.full(192, 10**6, dtype=np.int64)}}, "planning_pairs"),
        ("dyna_q_plus", {"arrays": {"model_counters": np.array([10**6, 5], dtype=np.int64)}}, "model_counters"),
        ("l_rp", {"arrays": {"p": np.array([0.5, 0.5, 0.5])}}, "sums to"),
        ("l_ri", {"arrays": {"p": np.array([1.5, -0.25, -0.25])}}, r"\[0.0, 1.0\]"),
        ("interval_estimation", {"arrays": {"trials": np.array([-1, 2, 3], dtype=np.int64)}}, "trials"),
        ("larc", {"arrays": {"w": np.full(4, np.nan)}}, "w holds"),
        ("fuzzy_q_learning", {"arrays": {"q_0": np.full((15, 3), np.nan)}}, "q_0"),
        ("multiple_models", {"meta": _state("working", 7)}, "working"),
        ("multiple_models", {"meta": _state("state", 10**6)}, "state.state"),
        ("multiple_models", {"arrays": {"recent": np.array([[0, 0, 1.0, 10**6]])}}, "recent"),
        ("active_perception", {"arrays": {"visits": np.full((100, 5), -7, dtype=np.int64)}}, "visits"),
        ("active_perception", {"meta": _state("obs", [99, 0, 1, 0, 1, 1, 0])}, "obs"),
        ("fuzzy_q_learning", {"arrays": {"obs": np.full(2, np.inf)}}, "obs"),
    ],
)
def test_every_learner_checks_what_it_restores(saves, tmp_path, name, edit_kw, match) -> None:
    cls, good = saves[name]
    _refused(cls, edit(good, tmp_path / "bad.zip", **edit_kw), match, name)


def test_the_good_files_still_load(saves) -> None:
    for name, (cls, good) in saves.items():
        assert cls.load(good, env=make_env(name)).num_timesteps == LEARNERS[name][2]


# ---------------------------------------------------------------------- item 2: sizes and bombs
def test_zip_bomb_member_is_refused_within_bounded_memory(saves, tmp_path) -> None:
    """A 2 MB file whose q_table.npy inflates to 2 GiB: refused from its declared sizes, with the
    address space capped at 600 MiB above the imports (before: MemoryError, 3.2 GB RSS uncapped)."""
    _, good = saves["q_learning"]
    members = read_members(good)
    mib = 2048
    header = npy_header((mib << 17,))  # float64: 2 GiB
    stream = zlib.compressobj(9, zlib.DEFLATED, -15)
    head = stream.compress(header) + stream.flush(zlib.Z_FULL_FLUSH)
    body = zero_stream(mib)
    doc = json.loads(members["fuzzyrl.json"])
    doc["arrays"]["q_table"] = {"shape": [mib << 17], "dtype": "float64"}
    text = json.dumps(doc).encode()
    entries = [("fuzzyrl.json", _deflate(text), len(text), zlib.crc32(text))]
    entries.append(("q_table.npy", head + body, len(header) + (mib << 20), 0))
    for name in ("visits.npy", "episode_returns.npy", "episode_lengths.npy"):
        data = members[name]
        entries.append((name, _deflate(data), len(data), zlib.crc32(data)))
    bomb = raw_zip(tmp_path / "bomb.zip", entries)
    assert bomb.stat().st_size < 3_000_000
    out = load_limited(f"fuzzyrl.agents.QLearning.load({str(bomb)!r})")
    assert out.startswith("SaveFileError") and "q_table.npy" in out and "LoadLimits.member_bytes" in out, out


def test_member_larger_than_it_declares_is_cut_off(saves, tmp_path) -> None:
    """The zip header claims 200 bytes, the stream inflates to 1 GiB: reading stops at 201."""
    _, good = saves["q_learning"]
    members = read_members(good)
    entries = [(n, _deflate(d), len(d), zlib.crc32(d)) for n, d in members.items() if n != "fuzzyrl.json"]
    entries.insert(0, ("fuzzyrl.json", zero_stream(1024), 200, 0))
    bomb = raw_zip(tmp_path / "liar.zip", entries)
    out = load_limited(f"fuzzyrl.agents.QLearning.load({str(bomb)!r})")
    assert out.startswith("SaveFileError") and "fuzzyrl.json" in out, out


def test_npy_header_declaring_a_huge_array_is_refused(saves, tmp_path) -> None:
    """A .npy member whose header declares 16 GiB in a few bytes (before: numpy allocated it)."""
    _, good = saves["q_learning"]
    members = read_members(good)
    members["visits.npy"] = npy_header((1 << 31,), "<i8") + b"\0" * 64
    doc = json.loads(members["fuzzyrl.json"])
    doc["arrays"]["visits"] = {"shape": [1 << 31], "dtype": "int64"}
    members["fuzzyrl.json"] = json.dumps(doc).encode()
    bad = write_members(tmp_path / "hdr.zip", members)
    out = load_limited(f"fuzzyrl.agents.QLearning.load({str(bad)!r})")
    assert out.startswith("SaveFileError") and "visits.npy" in out, out


@pytest.mark.parametrize(
    "name,key", [("l_ri", "n_actions"), ("q_learning", "n_states"), ("multiple_models", "n_states")]
)
def test_declared_spaces_are_capped_before_allocating(saves, tmp_path, name, key) -> None:
    """``n_actions = 10**10`` in an automaton's save tried to allocate 74.5 GiB."""
    cls, good = saves[name]
    bad = edit(good, tmp_path / "n.zip", meta=lambda d: d["parameters"].__setitem__(key, 10**10))
    imports = "import fuzzyrl.agents.multiple_models"
    out = load_limited(f"registry.agent_class({name!r}).load({str(bad)!r})", imports=imports)
    assert out.startswith("SaveFileError") and "LoadLimits.cells" in out, out


def test_limits_are_the_callers_to_change(saves, tmp_path) -> None:
    from fuzzyrl.persistence.savefile import LoadLimits

    cls, good = saves["q_learning"]
    with pytest.raises(SaveFileError, match=r"'q_table.npy'.*over the limit of 1,500 bytes per member"):
        cls.load(good, limits=LoadLimits(member_bytes=1500))
    with pytest.raises(SaveFileError, match="LoadLimits.total_bytes"):
        cls.load(good, limits=LoadLimits(total_bytes=2000))
    with pytest.raises(SaveFileError, match="LoadLimits.cells"):
        cls.load(good, limits=LoadLimits(cells=100))
    assert cls.load(good, limits=LoadLimits(member_bytes=10**6)).n_states == 48


def _deflate(data: bytes) -> bytes:
    c = zlib.compressobj(6, zlib.DEFLATED, -15)
    return c.compress(data) + c.flush()


# ---------------------------------------------------------------------- item 3: malformed JSON
def _raw_json(good: Path, dst: Path, text: bytes) -> Path:
    members = read_members(good)
    members["fuzzyrl.json"] = text
    return write_members(dst, members)


def _sub(key: str, value: str):  # noqa: ANN202
    return lambda t: re.sub(rf'"{key}": [^,}}]+', f'"{key}": {value}', t, count=1)


@pytest.mark.parametrize(
    "mutate",
    [
        _sub("extra", "[" * 100_000 + "]" * 100_000),
        lambda t: t.replace('"extra": {}', '"extra": {"a": ' + "[" * 40 + "]" * 40 + "}"),
        _sub("ep_return", "Infinity"),
        _sub("ep_return", "-Infinity"),
        _sub("ep_return", "NaN"),
        _sub("ep_return", "1e999"),
        _sub("num_timesteps", '"300"'),
        _sub("num_timesteps", "1" + "0" * 5000),
        _sub("num_timesteps", "1" + "0" * 30),
        _sub("num_timesteps", "3.5"),
        _sub("seed_entropy", "-1"),
        _sub("env_seeded", "1"),
        _sub("format_version", "true"),
        _sub("rng", "7, \"z\": 1"),
        lambda t: t[: len(t) // 2],
        lambda t: t.replace('"q_table": {', '"q_table": {"shape": 3, "x": {', 1),
        lambda t: t.replace('"pending": -1', '"pending": [-1]'),
        lambda t: t[:10] + "\udcff" + t[10:],
    ],
    ids=["deep nesting", "nesting 40", "Infinity", "-Infinity", "NaN", "1e999", "string count", "5000 digits",
         "int64 overflow", "float count", "negative seed", "int flag", "bool version", "rng not an object",
         "truncated", "bad declaration", "list index", "bad utf-8"],
)
def test_malformed_json_is_a_save_file_error(saves, tmp_path, mutate) -> None:
    cls, good = saves["q_learning"]
    text = json.dumps(json.loads(read_members(good)["fuzzyrl.json"]))
    data = mutate(text).encode("utf-8", "surrogateescape")
    with pytest.raises(SaveFileError):
        cls.load(_raw_json(good, tmp_path / "j.zip", data), env=make_env("q_learning"))


@pytest.mark.parametrize("bit_generator", ["seed", "random", "default_rng", "RandomState", "__class__"])
def test_loading_touches_no_global_random_state(saves, tmp_path, bit_generator) -> None:
    """Before: ``bit_generator = "seed"`` called ``np.random.seed()`` and reseeded the global
    generator from the OS."""
    cls, good = saves["q_learning"]

    def rng(doc: dict[str, Any]) -> None:
        doc["state"]["rng"]["state"]["bit_generator"] = bit_generator

    bad = edit(good, tmp_path / "r.zip", meta=rng)
    np.random.seed(12345)  # noqa: NPY002  (the global state is what is tested)
    expected = np.random.random()  # noqa: NPY002
    np.random.seed(12345)  # noqa: NPY002
    with pytest.raises(SaveFileError, match="bit generator"):
        cls.load(bad)
    assert np.random.random() == expected  # noqa: NPY002
