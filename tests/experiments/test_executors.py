"""The same seeds give the same results on every executor."""

from __future__ import annotations

import time
from pathlib import Path

import pytest

from fuzzyrl.cli.experiments import main

from .conftest import config_text
from .test_runner import run_outputs


def _outputs(out: Path, seeds: list[int], name: str = "t") -> dict[int, dict[str, bytes]]:
    return {s: run_outputs(out / name / f"seed-{s}") for s in seeds}


def test_process_pool_equals_in_process(write_config, tmp_path):
    cfg = write_config(config_text(seeds="[0, 1, 2]", steps=3000, every=1000))
    assert main(["run", str(cfg), "--out", str(tmp_path / "one"), "--workers", "1", "--quiet"]) == 0
    assert (
        main(["run", str(cfg), "--out", str(tmp_path / "pool"), "--workers", "2", "--quiet"]) == 0
    )
    assert _outputs(tmp_path / "one", [0, 1, 2]) == _outputs(tmp_path / "pool", [0, 1, 2])
    # different seeds give different runs
    one = _outputs(tmp_path / "one", [0, 1])
    assert one[0]["agent.zip:q_table.npy"] != one[1]["agent.zip:q_table.npy"]


def test_sweep_writes_each_point_and_an_index(write_config, tmp_path):
    extra = '\n[sweep]\n"agent.alpha" = [0.1, 0.5]\n"agent.name" = ["q_learning", "sarsa"]\n'
    cfg = write_config(config_text(seeds="[0, 1]", steps=2000, every=1000, extra=extra))
    out = tmp_path / "out"
    assert main(["sweep", str(cfg), "--out", str(out), "--workers", "2", "--quiet"]) == 0
    import json

    index = json.loads((out / "t" / "sweep.json").read_text())
    assert len(index["points"]) == 4
    for point in index["points"]:
        folder = out / "t" / point["folder"]
        assert (folder / "experiment.json").is_file() and (folder / "summary.json").is_file()
        assert (folder / "seed-0" / "metrics.csv").is_file() and (
            folder / "seed-1" / "metrics.csv"
        ).is_file()
    assert (out / "t" / "sweep.png").is_file()
    # a sweep point equals the same settings run on their own
    single = write_config(
        config_text(seeds="[0, 1]", steps=2000, every=1000, agent="sarsa").replace(
            "alpha = 0.5", "alpha = 0.1"
        ),
        "single.toml",
    )
    assert main(["run", str(single), "--out", str(tmp_path / "single"), "--quiet"]) == 0
    point = out / "t" / "alpha=0.1,name=sarsa"
    a, b = run_outputs(point / "seed-1"), run_outputs(tmp_path / "single" / "t" / "seed-1")
    sa, sb = json.loads(a.pop("summary.json")), json.loads(b.pop("summary.json"))
    assert a == b
    assert {**sa, "run_id": ""} == {**sb, "run_id": ""}


def test_ray_gives_the_same_results_as_local(write_config, tmp_path):
    ray = pytest.importorskip("ray", reason="ray is not installed (optional extra fuzzyrl[ray])")
    cfg = write_config(config_text(seeds="[0, 1]", steps=3000, every=1000))
    assert (
        main(["run", str(cfg), "--out", str(tmp_path / "local"), "--workers", "2", "--quiet"]) == 0
    )
    t0 = time.perf_counter()
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
    try:
        started = time.perf_counter() - t0
        code = main(
            ["run", str(cfg), "--out", str(tmp_path / "ray"), "--executor", "ray", "--quiet"]
        )
        assert code == 0
    finally:
        ray.shutdown()
    print(f"ray: init {started:.1f} s, total {time.perf_counter() - t0:.1f} s")
    assert _outputs(tmp_path / "ray", [0, 1]) == _outputs(tmp_path / "local", [0, 1])
    import json

    assert json.loads((tmp_path / "ray" / "t" / "experiment.json").read_text())["executor"] == "ray"
