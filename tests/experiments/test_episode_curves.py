"""Learning curves at every episode (``episodes.json``), not one point per metric row; the
smoothing and whether returns are shaped said on the axis; ``results --compare`` with a
sweep's name."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from fuzzyrl.cli.experiments import main
from fuzzyrl.experiments.plots import episode_curves, moving_average, return_label
from fuzzyrl.experiments.results import get_runs

from .conftest import config_text


@pytest.fixture(scope="module")
def sweep(tmp_path_factory: pytest.TempPathFactory) -> Path:
    tmp = tmp_path_factory.mktemp("sweep")
    path = tmp / "s.toml"
    path.write_text(config_text(name="s", seeds="[0, 1]", steps=3000, every=1000, eval_every=1000)
                    + '\n[sweep]\n"agent.alpha" = [0.1, 0.5]\n')  # fmt: skip
    assert main(["sweep", str(path), "--out", str(tmp / "runs"), "--quiet", "--workers", "1"]) == 0
    return tmp / "runs"


def test_the_curve_has_a_point_per_episode(sweep: Path) -> None:
    """Before: 3 points (one per metric row) for 3000 steps although episodes.json holds every episode."""
    point = next(p for p in sweep.glob("s/*") if p.is_dir())
    seeds = sorted(point.glob("seed-*"))
    eps = [json.loads((s / "episodes.json").read_text()) for s in seeds]
    n = [len(e["returns"]) for e in eps]
    assert min(n) > 3 * 5
    grid, runs = episode_curves(seeds, window=20)
    assert runs.shape == (2, max(n))
    one_x, one = episode_curves(seeds[:1], window=20)
    np.testing.assert_allclose(one[0], moving_average(np.asarray(eps[0]["returns"]), 20))  # mean_return_last_k
    assert one_x.tolist() == list(range(1, n[0] + 1))
    rows = (seeds[0] / "metrics.csv").read_text().splitlines()
    last_k = float(rows[-1].split(",")[rows[0].split(",").index("mean_return_last_k")])
    assert one[0][-1] == pytest.approx(last_k)  # the last point is the runner's own number
    steps_x, _ = episode_curves(seeds[:1], window=20, x="timesteps")
    assert steps_x[-1] == sum(eps[0]["lengths"])
    assert (point / "curve.png").stat().st_size > 1000 and (sweep / "s" / "sweep.png").stat().st_size > 1000


def test_compare_takes_a_sweeps_name(sweep: Path, tmp_path: Path) -> None:
    """Before: "--compare 's': no such run"."""
    runs = get_runs(sweep, ["s"])
    assert sorted(r.id for r in runs) == ["s/alpha=0.1", "s/alpha=0.5"]
    out = tmp_path / "cmp.png"
    assert main(["results", "--root", str(sweep), "--compare", "s", "--plot", str(out)]) == 0
    assert out.stat().st_size > 1000


def test_the_axis_says_whether_returns_are_shaped() -> None:
    assert return_label({"kind": "env"}) == "training return (the env's reward)"
    assert "fuzzy reward alone" in return_label({"kind": "fuzzy", "mode": "replace"})
    assert "env reward + 0.1 × fuzzy reward" in return_label({"kind": "fuzzy", "mode": "add", "weight": 0.1})
