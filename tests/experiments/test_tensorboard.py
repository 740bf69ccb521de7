"""Metrics streamed to TensorBoard event files (``[metrics] tensorboard = true``), read back
with TensorBoard's own reader: the same steps and values as metrics.csv, after a kill and a
resume too (each step once)."""

from __future__ import annotations

import csv
import random
from pathlib import Path

import pytest

from fuzzyrl.training.tensorboard import FLOAT32_MAX, EventWriter

from .conftest import config_text, run_cli
from .test_kill import _kill_when, _start

event_accumulator = pytest.importorskip("tensorboard.backend.event_processing.event_accumulator")


def _read(folder: Path) -> dict[str, list[tuple[int, float]]]:
    acc = event_accumulator.EventAccumulator(str(folder), size_guidance={"scalars": 0})
    acc.Reload()
    return {tag: [(e.step, e.value) for e in acc.Scalars(tag)] for tag in acc.Tags()["scalars"]}


def _scalars(run: Path) -> dict[str, list[tuple[int, float]]]:
    return _read(run / "tensorboard")


def test_a_new_session_drops_the_old_one_past_its_start(tmp_path: Path) -> None:
    with EventWriter(tmp_path) as w:
        for step in range(1, 6):
            w.scalars(step, {"a": step, "b": None, "c": float("nan"), "d": True})  # only numbers
    with EventWriter(tmp_path, start_step=4) as w:  # resumed after step 3
        for step in range(4, 7):
            w.scalars(step, {"a": 10 * step})
    assert _read(tmp_path) == {"a": [(1, 1.0), (2, 2.0), (3, 3.0), (4, 40.0), (5, 50.0), (6, 60.0)]}


def test_values_beyond_float32_are_clipped_and_counted(tmp_path: Path) -> None:
    """Before: ``struct.error`` (float too large to pack) crashed the run at the first such value."""
    with EventWriter(tmp_path) as w:
        w.scalars(1, {"big": 1e39, "small": -1e300, "ok": 3.0, "inf": float("inf")})
        w.scalars(2, {"big": 2.0})
        assert w.clipped == 2
    assert _read(tmp_path) == {"big": [(1, FLOAT32_MAX), (2, 2.0)], "small": [(1, -FLOAT32_MAX)], "ok": [(1, 3.0)]}


def test_two_writers_in_one_second_write_two_files(tmp_path: Path) -> None:
    for _ in range(2):
        with EventWriter(tmp_path) as w:
            w.scalars(1, {"a": 1.0})
    assert len(list(tmp_path.glob("events.out.tfevents.*"))) == 2


def _csv(run: Path) -> dict[str, list[tuple[int, float]]]:
    with (run / "metrics.csv").open() as fh:
        rows = list(csv.DictReader(fh))
    names = [n for n in rows[0] if n != "timesteps"]
    return {f"fuzzyrl/{n}": [(int(r["timesteps"]), float(r[n])) for r in rows if r[n] not in ("", "None")]
            for n in names}  # fmt: skip


TB = "\ntensorboard = true\n"


def test_event_file_holds_the_metric_rows(write_config, tmp_path: Path) -> None:
    cfg = write_config(config_text(seeds="[0]", steps=3000, every=500, eval_every=1000) + TB)
    assert run_cli("run", str(cfg), "--out", str(tmp_path), "--quiet").returncode == 0
    run = tmp_path / "t" / "seed-0"
    got, want = _scalars(run), _csv(run)
    assert set(got) == set(want) >= {"fuzzyrl/episodes", "fuzzyrl/eval_return", "fuzzyrl/mean_return_last_k"}
    for tag, points in want.items():
        assert [s for s, _ in got[tag]] == [s for s, _ in points]
        assert [v for _, v in got[tag]] == pytest.approx([v for _, v in points], rel=1e-6)  # float32 in the file


def test_not_written_unless_asked(write_config, tmp_path: Path) -> None:
    cfg = write_config(config_text(seeds="[0]", steps=1000, every=500))
    assert run_cli("run", str(cfg), "--out", str(tmp_path), "--quiet").returncode == 0
    assert not (tmp_path / "t" / "seed-0" / "tensorboard").exists()


def test_a_killed_and_resumed_run_shows_each_step_once(write_config, tmp_path: Path) -> None:
    cfg = write_config(config_text(seeds="[0]", steps=20000, every=1000, fast="false", eval_every=2000) + TB)
    ref = tmp_path / "ref"
    assert run_cli("run", str(cfg), "--out", str(ref), "--quiet").returncode == 0
    out = tmp_path / "killed"
    p = _start(cfg, out, "--workers", "1")
    assert _kill_when(p, out, random.Random(3).choice([5000, 8000, 11000]), 0.02, deadline=60)
    assert _start(cfg, out, "--workers", "1", "--resume").wait(timeout=120) == 0
    run = out / "t" / "seed-0"
    assert len(list((run / "tensorboard").iterdir())) == 2  # one file per session
    got = _scalars(run)
    assert got == _scalars(ref / "t" / "seed-0")
    assert [s for s, _ in got["fuzzyrl/episodes"]] == list(range(1000, 20001, 1000))


def test_event_files_sort_in_the_order_they_were_started(tmp_path: Path) -> None:
    """TensorBoard reads a folder's event files in name order: two sessions started in the
    same second must sort as started (their suffix is the clock in zero-padded nanoseconds)."""
    names: list[str] = []
    for _ in range(5):
        before = set(tmp_path.iterdir())
        EventWriter(tmp_path).close()
        (new,) = set(tmp_path.iterdir()) - before
        names.append(new.name)
        assert len(new.name.rsplit(".", 1)[1]) == 20
    assert sorted(names) == names
