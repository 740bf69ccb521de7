"""A config is checked once, into typed read-only sections, and handed to the runs as it is:
nothing after the check can change a value, the tasks carry the checked object itself (not a
dict rebuilt on the other side), and it survives the trip to a spawned worker unchanged."""

from __future__ import annotations

import dataclasses
import json
import pickle

import pytest

from fuzzyrl.experiments.config import ExperimentConfig, load_config
from fuzzyrl.experiments.executors import LocalExecutor
from fuzzyrl.experiments.experiment import plan
from fuzzyrl.experiments.frozen import Frozen, thaw
from fuzzyrl.experiments.runner import RunTask, run_task

from .conftest import config_text

SCHEDULE = 'alpha = {kind = "linear", start = 0.5, end = 0.1, duration = 300}\n'


def _scheduled(steps: int = 600, seeds: str = "[0, 1]", extra: str = "") -> str:
    """The small CliffWorld file with a step-size schedule table as ``alpha``."""
    return config_text(seeds=seeds, steps=steps, every=300, eval_every=300, extra=extra).replace(
        "alpha = 0.5\n", SCHEDULE
    )


def test_a_checked_config_cannot_be_changed(write_config):
    cfg = load_config(write_config(_scheduled()))
    with pytest.raises(dataclasses.FrozenInstanceError):
        cfg.budget.steps = 10**9  # type: ignore[misc]
    with pytest.raises(dataclasses.FrozenInstanceError):
        cfg.agent = cfg.agent  # type: ignore[misc]
    alpha = cfg.agent.params["alpha"]
    assert isinstance(alpha, Frozen) and alpha["start"] == 0.5
    with pytest.raises(TypeError):
        alpha["start"] = 5.0  # type: ignore[index]
    with pytest.raises(TypeError):
        cfg.agent.params["gamma"] = 2.0  # type: ignore[index]
    # what a learner is called with is a plain copy: changing it leaves the config as checked
    kwargs = cfg.agent.kwargs()
    kwargs["alpha"]["start"] = 5.0
    assert cfg.agent.params["alpha"]["start"] == 0.5


def test_the_tasks_carry_the_checked_config_and_it_travels_unchanged(write_config, tmp_path):
    extra = '\n[sweep]\n"agent.gamma" = [0.9, 1.0]\n'
    cfg = load_config(write_config(_scheduled(extra=extra)))
    plans = plan(cfg.points, tmp_path / "out", resume=False, force=False, quiet=True, sweep_root=True)
    assert [p.cfg for p in plans] == list(cfg.points)
    for p in plans:
        assert all(t.config is p.cfg for t in p.tasks)  # the checked object, not a copy to re-read
    point = cfg.points[1]
    assert point.agent.params["gamma"] == 1.0 and thaw(point.variant) == {"agent.gamma": 1.0}
    again = pickle.loads(pickle.dumps(point))  # what a spawned worker or a Ray task receives
    assert isinstance(again, ExperimentConfig) and again == point and again.to_dict() == point.to_dict()
    assert json.loads(json.dumps(point.to_dict())) == point.to_dict()  # and what experiment.json holds


def test_a_spawned_worker_runs_the_checked_config_as_the_driver_does(write_config, tmp_path):
    cfg = load_config(write_config(_scheduled(steps=300)))
    here = [RunTask(cfg, s, str(tmp_path / "here" / f"seed-{s}"), f"here/seed-{s}", quiet=True) for s in cfg.seeds]
    there = [dataclasses.replace(t, folder=str(tmp_path / "there" / f"seed-{t.seed}")) for t in here]
    local = [run_task(t) for t in here]
    spawned = LocalExecutor(workers=2).run(there)  # two spawned processes, the config pickled to each
    for a, b in zip(local, spawned, strict=True):
        assert a["summary"]["q_table_sha256"] == b["summary"]["q_table_sha256"]
        assert a["files"]["metrics.csv"] == b["files"]["metrics.csv"]
