"""Nothing is followed, nothing shared by accident: a symbolic link planted in a run folder
(the lock, a log behind the checkpoints, a seed folder) or at a temporary name beside a
replay or a video is refused or replaced, never written through; a run inside another run's
folder is refused (and so is ``--force`` there)."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from fuzzyrl.errors import ConfigError
from fuzzyrl.experiments.config import load_config
from fuzzyrl.experiments.runner import RunTask, run_task
from fuzzyrl.persistence import checkpoint
from fuzzyrl.persistence.safefs import UnsafeOutput, open_nofollow, temporary_beside

from .conftest import config_text, run_cli
from .test_runner import Crash, crash_after

SECRET = b"precious data\n"


@pytest.fixture
def victim(tmp_path: Path) -> Path:
    p = tmp_path / "elsewhere" / "victim.txt"
    p.parent.mkdir()
    p.write_bytes(SECRET)
    return p


def _one_line_refusal(proc, *needles: str) -> None:  # type: ignore[no-untyped-def]
    err = proc.stderr.strip()
    assert proc.returncode == 2, err[-1500:]
    assert len(err.splitlines()) == 1 and "Traceback" not in err, err
    for n in needles:
        assert n in err, err


def test_a_link_at_the_lock_file_is_refused_not_truncated(write_config, tmp_path, victim):
    out = tmp_path / "runs"
    (out / "t").mkdir(parents=True)
    (out / "t" / ".lock").symlink_to(victim)
    proc = run_cli("run", str(write_config(config_text(seeds="[0]", steps=200, every=100))), "--out", str(out))
    _one_line_refusal(proc, ".lock is a symbolic link")
    assert victim.read_bytes() == SECRET


def _crashed_run(write_config, folder: Path) -> RunTask:  # type: ignore[no-untyped-def]
    cfg = load_config(write_config(config_text(seeds="[0]", steps=2000, every=500)))
    task = RunTask(cfg, 0, str(folder), "t/seed-0", quiet=True)
    with pytest.raises(Crash):
        run_task(task, crash_after(1000))
    return task


@pytest.mark.parametrize("name", [checkpoint.EPISODES, checkpoint.METRICS])
def test_a_link_planted_at_a_log_is_never_written_through(write_config, tmp_path, victim, name):
    task = _crashed_run(write_config, tmp_path / "seed-0")
    log = tmp_path / "seed-0" / "checkpoints" / name
    log.unlink()
    log.symlink_to(victim)
    with pytest.raises(UnsafeOutput, match="is a symbolic link"):
        checkpoint.RunLog(tmp_path / "seed-0").start({k: 0 for k in checkpoint.RunLog._KEYS})
    with pytest.raises(Exception):  # noqa: B017  (the resume refuses the log: it does not match)
        run_task(RunTask(task.config, 0, task.folder, task.run_id, resume=True, quiet=True))
    assert victim.read_bytes() == SECRET


def test_the_cli_refuses_a_run_folder_holding_a_link(write_config, tmp_path, victim):
    path = write_config(config_text(seeds="[0]", steps=2000, every=500))
    out = tmp_path / "runs"
    proc = run_cli("run", str(path), "--out", str(out), "--set", "budget.steps=500")
    assert proc.returncode == 0, proc.stderr
    proc = run_cli("run", str(path), "--out", str(out), "--set", "budget.steps=500", "--force")
    assert proc.returncode == 0, proc.stderr
    (out / "t" / "seed-0" / "agent.zip").unlink()
    (out / "t" / "seed-0" / "agent.zip").symlink_to(victim)
    for flag in ("--resume", "--force"):
        proc = run_cli("run", str(path), "--out", str(out), "--set", "budget.steps=500", flag)
        _one_line_refusal(proc, "agent.zip is a symbolic link")
    assert victim.read_bytes() == SECRET


def test_a_seed_folder_that_is_a_link_is_refused(write_config, tmp_path, victim):
    out = tmp_path / "runs"
    (out / "t").mkdir(parents=True)
    (out / "t" / "seed-0").symlink_to(victim.parent, target_is_directory=True)
    proc = run_cli("run", str(write_config(config_text(seeds="[0]", steps=200, every=100))), "--out", str(out))
    _one_line_refusal(proc, "seed-0 is a symbolic link")
    assert sorted(p.name for p in victim.parent.iterdir()) == ["victim.txt"]


def test_open_nofollow_and_temporary_names(tmp_path, victim):
    link = tmp_path / "out.bin"
    link.symlink_to(victim)
    for flags in (os.O_WRONLY | os.O_CREAT, os.O_WRONLY | os.O_CREAT | os.O_APPEND, os.O_RDWR | os.O_CREAT):
        with pytest.raises(UnsafeOutput):
            open_nofollow(link, flags)
    a, b = temporary_beside(tmp_path / "x.gif", ".gif"), temporary_beside(tmp_path / "x.gif", ".gif")
    assert a != b and a.parent == tmp_path and a.name.startswith(".x.gif.") and a.stat().st_size == 0
    assert victim.read_bytes() == SECRET


def test_a_replay_never_writes_through_the_old_fixed_temporary_name(tmp_path, victim):
    from fuzzyrl.envs.soccer.recording import record_match
    from fuzzyrl.envs.soccer.replay import write_replay

    (tmp_path / ".match.html.partial").symlink_to(victim)
    out = write_replay(record_match(40, seed=1, every=4), tmp_path / "match.html")
    assert out.read_text(encoding="utf-8").startswith("<!") and victim.read_bytes() == SECRET
    assert sorted(p.name for p in tmp_path.iterdir()) == [".match.html.partial", "elsewhere", "match.html"]


def test_a_video_never_writes_through_the_old_fixed_temporary_name(tmp_path, victim):
    pytest.importorskip("imageio")
    from fuzzyrl.envs.soccer.recording import record_match
    from fuzzyrl.envs.soccer.video import write_video

    (tmp_path / ".match.partial.gif").symlink_to(victim)
    write_video(record_match(40, seed=1, every=4), tmp_path / "match.gif")
    assert victim.read_bytes() == SECRET and (tmp_path / "match.gif").stat().st_size > 0
    assert sorted(p.name for p in tmp_path.iterdir()) == [".match.partial.gif", "elsewhere", "match.gif"]


@pytest.mark.parametrize("flag", [[], ["--force"], ["--resume"]])
def test_a_run_inside_another_runs_folder_is_refused(write_config, tmp_path, flag):
    out = tmp_path / "runs"
    path = write_config(config_text(seeds="[0]", steps=500, every=250))
    assert run_cli("run", str(path), "--out", str(out)).returncode == 0
    before = {p: p.read_bytes() for p in (out / "t").rglob("*") if p.is_file()}
    nested = write_config(config_text(name="seed-0", seeds="[0]", steps=500, every=250), "nested.toml")
    for inner in (out / "t", out / "t" / "seed-0"):
        proc = run_cli("run", str(nested), "--out", str(inner), *flag)
        _one_line_refusal(proc, "is inside the run folder")
    assert {p: p.read_bytes() for p in (out / "t").rglob("*") if p.is_file()} == before


def test_a_plain_run_in_a_sweeps_folder_is_refused(write_config, tmp_path):
    out = tmp_path / "runs"
    sweep = write_config(config_text(seeds="[0]", steps=300, every=300, extra='\n[sweep]\n"agent.alpha" = [0.1]\n'))
    assert run_cli("sweep", str(sweep), "--out", str(out), "--workers", "1").returncode == 0
    plain = write_config(config_text(seeds="[0]", steps=300, every=300), "plain.toml")
    proc = run_cli("run", str(plain), "--out", str(out), "--force")
    _one_line_refusal(proc, "is a sweep's folder")
    assert (out / "t" / "sweep.json").is_file()


def test_config_error_is_what_the_refusal_is():
    assert issubclass(UnsafeOutput, ConfigError)
