"""Every example experiment in examples/ reads, builds and runs at a small budget, and together
they cover every learner ``fuzzyrl agents`` lists."""

from __future__ import annotations

import json
import tomllib
from pathlib import Path
from typing import Any

import pytest

from fuzzyrl.agents.registry import AGENTS
from fuzzyrl.experiments.config import expand_sweep, parse_config
from fuzzyrl.experiments.runner import RunTask, run_task

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
FILES = sorted(EXAMPLES.glob("*.toml"))


def small(path: Path, steps: int = 120) -> dict[str, Any]:
    """The example's document with one seed, one sweep point and a budget of ``steps``."""
    data = tomllib.loads(path.read_text(encoding="utf-8"))
    data["seeds"] = [0]
    for key, values in data.pop("sweep", {}).items():
        section, name = key.split(".", 1)
        data[section][name] = values[0]
    data["budget"] = {"steps": steps, "checkpoint_every": steps // 2}
    data["eval"] = {**data.get("eval", {}), "every": steps // 2, "episodes": 1, "max_steps": 50}
    return data


def test_one_example_per_learner() -> None:
    named = {tomllib.loads(p.read_text(encoding="utf-8"))["agent"]["name"] for p in FILES}
    assert named == set(AGENTS), f"learners without an example: {sorted(set(AGENTS) - named)}"


@pytest.mark.parametrize("path", FILES, ids=[p.stem for p in FILES])
def test_example_reads_and_runs(path: Path, tmp_path: Path) -> None:
    full = parse_config(tomllib.loads(path.read_text(encoding="utf-8")), str(path), base_dir=EXAMPLES)
    assert len(expand_sweep(full)) >= 1  # the file as shipped is valid (its every grid point)
    cfg = parse_config(small(path), str(path), base_dir=EXAMPLES)
    task = RunTask(cfg, 0, str(tmp_path / "run"), f"{cfg.name}/seed=0", quiet=True)
    payload = run_task(task)
    summary = payload["summary"]
    assert summary["timesteps"] == 120
    rows = (tmp_path / "run" / "metrics.csv").read_text().splitlines()
    assert rows[0].startswith("timesteps,episodes") and len(rows) == 3  # a header and two chunks
    assert json.loads((tmp_path / "run" / "summary.json").read_text())["q_table_sha256"] == summary["q_table_sha256"]
