"""Shared helpers: small experiment files on CliffWorld and a CLI runner."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

import fuzzyrl

#: the source tree of the fuzzyrl under test (subprocesses import the same one)
SRC = Path(fuzzyrl.__file__).resolve().parents[1]

BASE = """
name = "{name}"
seeds = {seeds}

[env]
id = "fuzzyrl/CliffWorld-v0"

[agent]
name = "{agent}"
alpha = 0.5
gamma = 1.0
exploration = 0.1

[budget]
steps = {steps}
checkpoint_every = {every}
fast_path = {fast}

[eval]
every = {eval_every}
episodes = 2
max_steps = 100

[metrics]
window = 20
"""


def config_text(
    name: str = "t",
    seeds: str = "[0, 1]",
    agent: str = "q_learning",
    steps: int = 4000,
    every: int = 1000,
    fast: str = '"auto"',
    eval_every: int = 2000,
    extra: str = "",
) -> str:
    """A small valid experiment file's text (``extra`` is appended)."""
    return (
        BASE.format(
            name=name,
            seeds=seeds,
            agent=agent,
            steps=steps,
            every=every,
            fast=fast,
            eval_every=eval_every,
        )
        + extra
    )


@pytest.fixture
def write_config(tmp_path: Path):
    """``write_config(text, filename="exp.toml") -> Path``."""

    def write(text: str, filename: str = "exp.toml") -> Path:
        p = tmp_path / filename
        p.write_text(text, encoding="utf-8")
        return p

    return write


def cli_env() -> dict[str, str]:
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(p for p in (str(SRC), env.get("PYTHONPATH", "")) if p)
    return env


def run_cli(*args: str, timeout: float = 120, file_size: int | None = None) -> subprocess.CompletedProcess[str]:
    """``python -m fuzzyrl.cli.experiments ARGS`` in a subprocess; ``file_size`` caps the
    files it may write (``RLIMIT_FSIZE``: writes past it fail as on a full disk)."""

    def limit() -> None:
        import resource
        import signal

        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
        resource.setrlimit(resource.RLIMIT_FSIZE, (file_size, file_size))

    return subprocess.run(
        [sys.executable, "-m", "fuzzyrl.cli.experiments", *args],
        capture_output=True,
        text=True,
        env=cli_env(),
        timeout=timeout,
        preexec_fn=None if file_size is None else limit,
    )


def files_under(root: Path) -> list[Path]:
    return sorted(p for p in root.rglob("*") if p.is_file())


@pytest.fixture
def read_only_dir(tmp_path: Path):
    """A folder nothing can be written into (chmod for users, ``chattr +i`` for root)."""
    folder = tmp_path / "read-only"
    folder.mkdir()
    if os.geteuid() != 0:
        folder.chmod(0o555)
        yield folder
        folder.chmod(0o755)
        return
    try:
        made = subprocess.run(["chattr", "+i", str(folder)], capture_output=True).returncode == 0
    except OSError:
        made = False
    if not made:
        pytest.skip("cannot make a read-only folder here (root without chattr)")
    yield folder
    subprocess.run(["chattr", "-i", str(folder)], check=True)

