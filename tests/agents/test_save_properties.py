"""Property test: every learner's ``load`` on mutated save files either succeeds (and the
agent then learns without error) or raises SaveFileError; never another exception, never a
crash.  Mutations: one JSON value replaced, one array replaced, bytes of the zip flipped or cut.
"""

from __future__ import annotations

import json
import math
import os
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from crafted import LEARNERS, META, make_env, npy_bytes, read_members, trained, write_members
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from fuzzyrl.errors import SaveFileError

_SAVES: dict[str, tuple[type, Path]] = {}
#: examples per learner; FUZZYRL_PROPERTY_EXAMPLES=400 hunts harder (the default run stays fast)
EXAMPLES = int(os.environ.get("FUZZYRL_PROPERTY_EXAMPLES", "25"))


@pytest.fixture(scope="module")
def folder(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return tmp_path_factory.mktemp("mutated")


def _saved(name: str, folder: Path) -> tuple[type, Path]:
    if name not in _SAVES:
        _SAVES[name] = trained(name, folder)
    return _SAVES[name]


def _leaves(node: Any, path: tuple[Any, ...] = ()) -> list[tuple[Any, ...]]:
    """Every path into the JSON document (containers too, so whole tables get replaced)."""
    out = [path] if path else []
    if isinstance(node, dict):
        for k, v in node.items():
            out += _leaves(v, (*path, k))
    elif isinstance(node, list) and len(node) < 50:
        for i, v in enumerate(node):
            out += _leaves(v, (*path, i))
    return out


def _set(doc: Any, path: tuple[Any, ...], value: Any) -> None:
    for key in path[:-1]:
        doc = doc[key]
    doc[path[-1]] = value


JSON_VALUES = st.recursive(
    st.none() | st.booleans() | st.text(max_size=8)
    | st.integers(min_value=-(2**70), max_value=2**70)
    | st.sampled_from([0, 1, -1, 2, 47, 48, 60, 2**31, 2**63, 10**10, -(2**63) - 1])
    | st.floats(allow_nan=False, allow_infinity=False) | st.sampled_from([0.5, -0.0, 1e308, 1.5, -1e-300]),
    lambda children: st.lists(children, max_size=3) | st.dictionaries(st.text(max_size=4), children, max_size=3),
    max_leaves=6,
)  # fmt: skip

ARRAY_FILLS = st.sampled_from([0, 1, -1, 2**40, -(2**62), 0.5, -0.5, 1.5, np.nan, np.inf, -np.inf, 1e300])


@st.composite
def mutations(draw: st.DrawFn, members: dict[str, bytes]) -> tuple[str, Any]:
    doc = json.loads(members[META])
    kind = draw(st.sampled_from(["json", "json", "array", "bytes"]))
    if kind == "json":
        path = draw(st.sampled_from(_leaves(doc)))
        return "json", (path, draw(JSON_VALUES))
    if kind == "array":
        name = draw(st.sampled_from(sorted(doc["arrays"])))
        shape = tuple(doc["arrays"][name]["shape"])
        if draw(st.booleans()):
            shape = tuple(draw(st.lists(st.integers(0, 6), min_size=0, max_size=3)))
        dtype = draw(st.sampled_from([doc["arrays"][name]["dtype"], "float64", "int64", "bool", "int32"]))
        fill = draw(ARRAY_FILLS)
        where = draw(st.integers(0, 2**16))
        return "array", (name, shape, dtype, fill, where)
    data = draw(st.sampled_from(sorted(members)))
    return "bytes", (data, draw(st.integers(0, 2**20)), draw(st.integers(1, 255)), draw(st.booleans()))


def _apply(members: dict[str, bytes], mutation: tuple[str, Any], out: Path) -> Path:
    kind, spec = mutation
    members = dict(members)
    if kind == "json":
        doc = json.loads(members[META])
        _set(doc, *spec)
        members[META] = json.dumps(doc).encode()
    elif kind == "array":
        name, shape, dtype, fill, where = spec
        arr = np.zeros(shape, dtype=np.float64)
        doc = json.loads(members[META])
        old = members[f"{name}.npy"]
        if arr.size:
            import io

            base = np.load(io.BytesIO(old), allow_pickle=False)
            if base.shape == arr.shape:
                arr = base.astype(np.float64)
            arr.reshape(-1)[where % arr.size] = fill
        with np.errstate(invalid="ignore", over="ignore"):
            typed = arr.astype(dtype) if math.isfinite(fill) or dtype == "float64" else arr
        members[f"{name}.npy"] = npy_bytes(typed)
        doc["arrays"][name] = {"shape": list(typed.shape), "dtype": str(typed.dtype)}
        members[META] = json.dumps(doc).encode()
    else:
        return _flip(members, spec, out)
    return write_members(out, members)


def _flip(members: dict[str, bytes], spec: tuple[Any, ...], out: Path) -> Path:
    """Flip one byte of the written zip, or cut it there."""
    _, at, xor, cut = spec
    path = write_members(out, members)
    raw = bytearray(path.read_bytes())
    i = at % len(raw)
    if cut:
        del raw[i:]
    else:
        raw[i] ^= xor
    path.write_bytes(bytes(raw))
    return path


@pytest.mark.parametrize("name", sorted(LEARNERS))
@settings(max_examples=EXAMPLES, deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])  # fmt: skip
@given(data=st.data())
def test_mutated_save_files_load_or_raise_save_file_error(name: str, folder: Path, data: st.DataObject) -> None:
    cls, good = _saved(name, folder)
    members = read_members(good)
    mutation = data.draw(mutations(members))
    bad = _apply(members, mutation, folder / f"{name}-mutated.zip")
    env = make_env(name)
    env.reset(seed=0)  # a loaded agent continues its episode: the env must have been reset
    try:
        agent = cls.load(bad, env=env)
    except SaveFileError:
        return
    agent.learn(25)  # whatever loads must also run: no IndexError, no crash in a compiled loop
