"""``kill -9`` at random moments, then ``--resume``: the results equal an uninterrupted run's."""

from __future__ import annotations

import json
import os
import random
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from .conftest import cli_env, config_text, files_under, run_cli
from .test_runner import run_outputs


def _start(cfg: Path, out: Path, *extra: str) -> subprocess.Popen[bytes]:
    return subprocess.Popen(
        [
            sys.executable,
            "-m",
            "fuzzyrl.cli.experiments",
            "run",
            str(cfg),
            "--out",
            str(out),
            "--quiet",
            *extra,
        ],
        env=cli_env(),
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        start_new_session=True,
    )


def _assert_nothing_half_written(out: Path) -> None:
    for p in files_under(out):
        if p.name.startswith("."):
            continue  # a killed writer's temporary file; never read, removed on resume
        if p.suffix == ".json":
            json.loads(p.read_text())  # parses: complete
        if p.suffix == ".zip":
            import zipfile

            with zipfile.ZipFile(p) as zf:
                assert zf.testzip() is None


def _progress(out: Path) -> int:
    """The newest checkpoint's step count across the run's seeds (0 before the first)."""
    best = 0
    for ck in out.glob("t/seed-*/checkpoints/ckpt-*"):
        try:
            best = max(best, int(ck.name.split("-")[1]))
        except ValueError:
            pass
    return best


def _kill_when(
    p: subprocess.Popen[bytes], out: Path, target: int, jitter: float, deadline: float
) -> bool:
    """SIGKILL the job once a checkpoint at ``target`` steps exists (plus ``jitter`` s, so the
    kill lands anywhere in the next chunk, checkpoint writes included); False if it ended."""
    end = time.monotonic() + deadline
    while p.poll() is None and _progress(out) < target and time.monotonic() < end:
        time.sleep(0.005)
    time.sleep(jitter)
    if p.poll() is not None:
        return False
    os.killpg(p.pid, signal.SIGKILL)  # the whole job, pool workers included
    p.wait()
    return True


FQL = """
name = "t"
seeds = [0]

[env]
id = "fuzzyrl/RobotWallFollowing-v0"

[agent]
name = "fuzzy_q_learning"
system = "robot_wall_following"
exploration = 0.2

[budget]
steps = {steps}
checkpoint_every = {every}
fast_path = false

[eval]
every = {eval_every}
episodes = 1
max_steps = 100
"""


def _config(learner: str, workers: int) -> tuple[str, int, int]:
    """``(config text, steps, checkpoint interval)``: Q-learning per step on CliffWorld, or
    fuzzy Q-learning per step on the wall-following world with the shipped rule base (fewer
    steps: a step costs ~50× more; per step, so the run lasts long enough for the kills to
    land — the compiled path gives the same numbers, tests/agents/test_fql_compiled.py)."""
    if learner == "fuzzy_q_learning":
        return FQL.format(steps=4000, every=250, eval_every=1000), 4000, 250
    seeds = "[0]" if workers == 1 else "[0, 1]"
    return config_text(seeds=seeds, steps=30000, every=1000, fast="false", eval_every=4000), 30000, 1000


@pytest.mark.parametrize(
    ("learner", "workers"), [("q_learning", 1), ("q_learning", 2), ("fuzzy_q_learning", 1)]
)
def test_kill_9_at_random_points_then_resume(learner, workers, write_config, tmp_path):
    text, steps, every = _config(learner, workers)
    cfg = write_config(text)
    ref = tmp_path / "ref"
    t0 = time.perf_counter()
    proc = run_cli("run", str(cfg), "--out", str(ref), "--quiet", "--workers", str(workers))
    full_time = time.perf_counter() - t0
    assert proc.returncode == 0, proc.stderr
    out = tmp_path / "killed"
    rng = random.Random(1234 + workers)
    # one kill during start-up, before any checkpoint; then at random points of the run
    targets = [0, *sorted(rng.sample(range(every, steps - 2 * every, every), 3))]
    kills = 0
    for i, target in enumerate(targets):
        p = _start(cfg, out, "--workers", str(workers), *(["--resume"] if i else []))
        jitter = rng.uniform(0.0, 0.05) if target else rng.uniform(0.1, 1.0)
        kills += _kill_when(p, out, target, jitter, deadline=60)
        _assert_nothing_half_written(out)
    final = _start(cfg, out, "--workers", str(workers), "--resume")
    assert final.wait(timeout=120) == 0
    assert kills == len(targets), f"only {kills} of {len(targets)} kills landed"
    for seed in (0,) if workers == 1 else (0, 1):
        assert run_outputs(out / "t" / f"seed-{seed}") == run_outputs(ref / "t" / f"seed-{seed}")
    assert json.loads((out / "t" / "summary.json").read_text()) == json.loads(
        (ref / "t" / "summary.json").read_text()
    )
    print(
        f"{learner}, workers={workers}: uninterrupted {full_time:.1f} s; killed at {targets} steps (+jitter)"
    )
