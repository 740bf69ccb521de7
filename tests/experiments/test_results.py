"""The results store: what a run folder holds, listing and comparing runs."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest

from fuzzyrl.cli.experiments import main
from fuzzyrl.experiments.experiment import read_metrics
from fuzzyrl.experiments.results import compare_rows, find_runs

from .conftest import config_text


@pytest.fixture(scope="module")
def two_runs(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("results")
    out = tmp / "runs"
    for name, agent in (("a", "q_learning"), ("b", "sarsa")):
        path = tmp / f"{name}.toml"
        path.write_text(config_text(name=name, seeds="[0, 1]", steps=2000, every=1000, agent=agent))
        assert main(["run", str(path), "--out", str(out), "--quiet", "--workers", "1"]) == 0
    return out


def test_run_folder_contents(two_runs):
    run = two_runs / "a"
    exp = json.loads((run / "experiment.json").read_text())
    assert exp["config"]["agent"]["name"] == "q_learning" and exp["seeds"] == [0, 1]
    assert exp["fuzzyrl_version"] and "git_commit" in exp and exp["executor"] == "local"
    summary = json.loads((run / "summary.json").read_text())
    assert summary["runs"] == 2 and set(summary["final"]) >= {"mean_return_last_k", "eval_return"}
    assert (run / "curve.png").stat().st_size > 1000
    for seed in (0, 1):
        sd = run / f"seed-{seed}"
        assert {"metrics.csv", "summary.json", "agent.zip", "episodes.json", "run.json"} <= {
            p.name for p in sd.iterdir()
        }
        rows = read_metrics(sd / "metrics.csv")
        assert rows["timesteps"] == [1000, 2000]
        pq = pytest.importorskip("pyarrow.parquet", reason="pyarrow not installed: CSV only")
        table = pq.read_table(sd / "metrics.parquet").to_pydict()
        assert table == rows


def test_results_lists_and_compares(two_runs, capsys, tmp_path):
    assert main(["results", "--root", str(two_runs)]) == 0
    out = capsys.readouterr().out
    assert "a" in out and "b" in out and "complete" in out
    runs = find_runs(two_runs)
    assert [r.id for r in runs] == ["a", "b"]
    ids, rows = compare_rows(runs)
    keys = [k for k, _ in rows]
    assert (
        ids == ["a", "b"]
        and "agent.name" in keys
        and "name" in keys
        and "final eval_return" in keys
    )
    assert "agent.alpha" not in keys  # equal values are not listed
    png = tmp_path / "cmp.png"
    assert (
        main(
            [
                "results",
                "--root",
                str(two_runs),
                "--compare",
                "a",
                "b",
                "--plot",
                str(png),
                "--x",
                "episodes",
            ]
        )
        == 0
    )
    assert png.stat().st_size > 1000
    assert main(["results", "--root", str(two_runs), "--compare", "a", "nope"]) == 2
    assert "nope" in capsys.readouterr().err


def test_results_marks_partial_runs(two_runs, tmp_path):
    two_runs = Path(shutil.copytree(two_runs, tmp_path / "copy"))
    (two_runs / "b" / "seed-1" / "summary.json").unlink()
    (two_runs / "b" / "summary.json").unlink()
    status = {r.id: r.status for r in find_runs(two_runs)}
    assert status == {"a": "complete", "b": "partial 1/2"}
