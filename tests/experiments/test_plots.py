"""Curves: smoothing, aligning runs with different x, mean and bootstrap band."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from fuzzyrl.experiments.plots import (
    DRAWN_POINTS,
    align_runs,
    drawn_columns,
    exponential_average,
    mean_and_band,
    moving_average,
    plot_curves,
    plot_metric_runs,
    smooth_curves,
)


def test_smoothing():
    y = np.array([[0.0, 2.0, 4.0, 6.0]])
    assert np.allclose(moving_average(y, 2), [[0.0, 1.0, 3.0, 5.0]])
    assert np.allclose(exponential_average(np.array([0.0, 1.0, 1.0]), 0.5), [0.0, 0.5, 0.75])
    assert np.allclose(smooth_curves(y, 3, "ema"), exponential_average(y, 0.5))
    assert np.array_equal(smooth_curves(y, 1), y)


def test_align_runs_keeps_shared_x_and_interpolates_others():
    grid, data = align_runs([[1, 2, 3], [1, 2, 3]], [[1, 2, 3], [3, 4, 5]])
    assert np.array_equal(grid, [1, 2, 3]) and data.shape == (2, 3)
    grid, data = align_runs([[0, 10], [0, 5, 20]], [[0, 10], [0, 5, 20]], n_points=11)
    assert (
        grid[0] == 0
        and grid[-1] == 10
        and np.allclose(data[0], grid)
        and np.allclose(data[1], grid)
    )
    grid, data = align_runs([[1, 2, 3]], [[np.nan, 1.0, 2.0]], n_points=3)
    assert np.allclose(grid, [2, 2.5, 3]) and np.allclose(data, [[1, 1.5, 2]])


def test_band_contains_mean_and_is_seeded():
    runs = np.random.default_rng(0).normal(size=(8, 20))
    mean, lo, hi = mean_and_band(runs)
    assert np.all(lo <= mean) and np.all(mean <= hi)
    assert np.array_equal(lo, mean_and_band(runs)[1])


def test_plots_write_png(tmp_path):
    p = plot_curves({"a": np.ones((3, 10))}, tmp_path / "a.png", smooth=2, smooth_kind="ema")
    assert p.stat().st_size > 1000
    m = {"timesteps": [1, 2, 3], "episodes": [0, 1, 4], "mean_return_last_k": [None, -5.0, -3.0]}
    q = plot_metric_runs({"run": [m, m]}, tmp_path / "b.png", x="episodes")
    assert q.stat().st_size > 1000


@pytest.mark.parametrize("n", [1, 5, DRAWN_POINTS, DRAWN_POINTS + 1, 3 * DRAWN_POINTS + 7, 10**6])
def test_a_figure_draws_at_most_its_points_first_and_last_included(n: int) -> None:
    cols = drawn_columns(n)
    assert cols[0] == 0 and cols[-1] == n - 1 and len(cols) == min(n, DRAWN_POINTS)
    assert np.all(np.diff(cols) > 0)
    if n > DRAWN_POINTS:  # evenly spaced: no gap more than one column wider than another
        gaps = np.diff(cols)
        assert gaps.max() - gaps.min() <= 1


def test_a_long_curve_band_is_the_band_at_the_drawn_points(tmp_path: Path) -> None:
    runs = np.random.default_rng(1).random((4, 5 * DRAWN_POINTS))
    cols = drawn_columns(runs.shape[1])
    mean, lo, hi = mean_and_band(runs[:, cols])
    full = mean_and_band(runs)
    for part, whole in zip((mean, lo, hi), full, strict=True):
        assert np.array_equal(part, whole[cols])
    assert plot_curves({"a": runs}, tmp_path / "long.png").stat().st_size > 0
