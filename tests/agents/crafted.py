"""Crafting bad save files for the hardening tests: edit a good file, or build a zip by hand.

``edit`` rewrites a good save file with its JSON document changed by a function and some
arrays replaced (their declarations follow, so only the loader's own checks can refuse them);
``raw_zip`` writes members given as raw DEFLATE streams, so a zip bomb of gigabytes costs a
few megabytes and milliseconds (:func:`zero_stream`).
"""

from __future__ import annotations

import io
import json
import os
import struct
import subprocess
import sys
import zipfile
import zlib
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
from gymnasium.wrappers import TimeLimit

import fuzzyrl

#: the source tree of the fuzzyrl under test (the subprocesses import the same one)
SRC = Path(fuzzyrl.__file__).resolve().parents[1]
META = "fuzzyrl.json"


def npy_bytes(arr: np.ndarray) -> bytes:
    buf = io.BytesIO()
    np.save(buf, arr, allow_pickle=False)
    return buf.getvalue()


def read_members(path: Path) -> dict[str, bytes]:
    with zipfile.ZipFile(path) as zf:
        return {n: zf.read(n) for n in zf.namelist()}


def write_members(path: Path, members: dict[str, bytes]) -> Path:
    with zipfile.ZipFile(path, "w", compression=zipfile.ZIP_DEFLATED) as zf:
        for name, data in members.items():
            zf.writestr(name, data)
    return path


def edit(
    src: Path,
    dst: Path,
    meta: Callable[[dict[str, Any]], None] | None = None,
    arrays: dict[str, np.ndarray] | None = None,
) -> Path:
    """``src`` with its JSON changed by ``meta(doc)`` and ``arrays`` replaced (declared too)."""
    members = read_members(src)
    doc = json.loads(members[META])
    for name, arr in (arrays or {}).items():
        members[f"{name}.npy"] = npy_bytes(arr)
        doc["arrays"][name] = {"shape": list(arr.shape), "dtype": str(arr.dtype)}
    if meta is not None:
        meta(doc)
    members[META] = json.dumps(doc).encode()
    return write_members(dst, members)


def zero_stream(mib: int) -> bytes:
    """A raw DEFLATE stream of ``mib`` MiB of zero bytes (about 1 KB per MiB)."""
    c = zlib.compressobj(9, zlib.DEFLATED, -15)
    chunk = b"\0" * (1 << 20)
    first = c.compress(chunk) + c.flush(zlib.Z_FULL_FLUSH)
    block = c.compress(chunk) + c.flush(zlib.Z_FULL_FLUSH)
    return first + block * (mib - 1) + c.flush()


def raw_zip(path: Path, members: list[tuple[str, bytes, int, int]]) -> Path:
    """A zip of ``(name, raw deflate data, uncompressed size, crc32)`` members; sizes up to
    4 GiB (no zip64).  The CRC may be wrong on purpose: a reader must stop long before it."""
    out = io.BytesIO()
    central = []
    for name, data, size, crc in members:
        offset = out.tell()
        fn = name.encode()
        out.write(struct.pack("<IHHHHHIIIHH", 0x04034B50, 20, 0, 8, 0, 0x21, crc, len(data), size, len(fn), 0))
        out.write(fn)
        out.write(data)
        central.append(
            struct.pack("<IHHHHHHIIIHHHHHII", 0x02014B50, 20, 20, 0, 8, 0, 0x21, crc, len(data), size, len(fn),
                        0, 0, 0, 0, 0, offset) + fn  # fmt: skip
        )
    start = out.tell()
    for entry in central:
        out.write(entry)
    size_cd = out.tell() - start
    out.write(struct.pack("<IHHHHIIH", 0x06054B50, 0, 0, len(central), len(central), size_cd, start, 0))
    path.write_bytes(out.getvalue())
    return path


def npy_header(shape: tuple[int, ...], dtype: str = "<f8") -> bytes:
    """The bytes of a version 1.0 ``.npy`` header declaring ``shape`` and ``dtype``."""
    buf = io.BytesIO()
    np.lib.format.write_array_header_1_0(buf, {"descr": dtype, "fortran_order": False, "shape": shape})
    return buf.getvalue()


LIMITED_LOAD = """
import os, resource, sys
sys.path.insert(0, {src!r})
import fuzzyrl, fuzzyrl.agents
from fuzzyrl.agents import registry
{imports}
with open("/proc/self/status") as fh:
    vm = next(int(line.split()[1]) * 1024 for line in fh if line.startswith("VmSize"))
resource.setrlimit(resource.RLIMIT_AS, (vm + {headroom}, vm + {headroom}))
try:
    {call}
    print("LOADED")
except fuzzyrl.SaveFileError as exc:
    print("SaveFileError:", exc)
except MemoryError:
    print("MemoryError")
"""


def load_limited(call: str, headroom_mib: int = 600, imports: str = "", timeout: float = 120) -> str:
    """Run ``call`` (a load) in a fresh Python whose address space may grow by only
    ``headroom_mib`` MiB beyond what the imports took; returns its last output line."""
    code = LIMITED_LOAD.format(src=str(SRC), imports=imports, headroom=headroom_mib << 20, call=call)
    env = {**os.environ, "OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1", "NUMBA_NUM_THREADS": "1"}
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=timeout, env=env)
    lines = (proc.stdout.strip() or f"rc={proc.returncode} {proc.stderr.strip()[-300:]}").splitlines()
    return lines[-1]


# ---------------------------------------------------------------------- every learner
def _envs() -> dict[str, Callable[[], Any]]:
    import gymnasium as gym

    import fuzzyrl  # noqa: F401
    from fuzzyrl.envs.plant import SwitchingPlant

    return {
        "cliff": lambda: gym.make("fuzzyrl/CliffWorld-v0"),
        "bandit": lambda: gym.make("fuzzyrl/BernoulliBandit-v0", probs=[0.2, 0.5, 0.8]),
        "associative": lambda: gym.make("fuzzyrl/AssociativeBandit-v0"),
        "robot": lambda: gym.make("fuzzyrl/RobotGoalSeeking-v0"),
        "plant": lambda: SwitchingPlant(switch_every=150),
        "aliasing": lambda: gym.make("fuzzyrl/AliasingWorld-v0"),
    }


#: registered name -> (env kind, constructor keywords, steps to learn before saving)
LEARNERS: dict[str, tuple[str, dict[str, Any], int]] = {
    "q_learning": ("cliff", {}, 300),
    "sarsa": ("cliff", {}, 300),
    "expected_sarsa": ("cliff", {}, 300),
    "r_learning": ("cliff", {}, 300),
    "dyna_q": ("cliff", {"n_planning": 3}, 300),
    "dyna_q_plus": ("cliff", {"n_planning": 3}, 300),
    "l_rp": ("bandit", {}, 200),
    "l_ri": ("bandit", {}, 200),
    "interval_estimation": ("bandit", {}, 200),
    "larc": ("associative", {}, 200),
    "fuzzy_q_learning": ("robot", {}, 60),
    "multiple_models": ("plant", {}, 200),
    "active_perception": ("aliasing", {}, 200),
}


def make_env(name: str) -> Any:
    return _envs()[LEARNERS[name][0]]()


def trained(name: str, folder: Path) -> tuple[type, Path]:
    """The class of learner ``name`` and a save file of it after a short seeded run."""
    import fuzzyrl.agents.active_perception  # noqa: F401  (registers them)
    import fuzzyrl.agents.multiple_models  # noqa: F401
    from fuzzyrl.agents.registry import agent_class

    cls = agent_class(name)
    _, kwargs, steps = LEARNERS[name]
    agent = cls(make_env(name), seed=3, **kwargs).learn(steps)
    return cls, agent.save(folder / f"{name}.zip")


class WatchedTimeLimit(TimeLimit):
    """A ``TimeLimit`` that records every writer of its step count other than Gymnasium."""

    writers: list[str] = []

    @property
    def _elapsed_steps(self):
        return self.__dict__["_n"]

    @_elapsed_steps.setter
    def _elapsed_steps(self, value):
        caller = sys._getframe(1).f_code.co_filename
        if "gymnasium" not in caller:
            WatchedTimeLimit.writers.append(caller)
        self.__dict__["_n"] = value
