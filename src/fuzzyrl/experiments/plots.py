"""Learning-curve plots shared by every reproduction and by ``fuzzyrl results``.

:func:`mean_and_band` gives the mean curve across runs and a percentile-bootstrap confidence
band (resampling runs with replacement, ``n_boot`` times, from a seeded generator);
:func:`plot_curves` draws several labelled curve sets with their bands, optionally smoothed
by a moving average or an exponential moving average, with the x-axis in steps or episodes.
:func:`plot_xy_curves` takes runs whose x values differ (episodes reached at each checkpoint
differ between seeds) and aligns them on a common grid first (:func:`align_runs`);
:func:`plot_metric_runs` draws metric rows as the experiment runner writes them, and
:func:`plot_episode_returns` the learning curve at every episode from each seed's
``episodes.json`` (``curve.png``, ``sweep.png`` and ``fuzzyrl results --plot`` for the return
metric), saying in the axis label how it is smoothed and whether the returns are shaped by a
fuzzy reward.  Every reproduction and ``fuzzyrl results`` draws through these functions.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from fuzzyrl.persistence.store import save_figure


def moving_average(y: np.ndarray, window: int) -> np.ndarray:
    """Trailing moving average along the last axis (the first points average what exists)."""
    y = np.asarray(y, dtype=np.float64)
    if window <= 1:
        return y
    c = np.cumsum(y, axis=-1)
    out = np.empty_like(c)
    w = min(window, y.shape[-1])
    out[..., :w] = c[..., :w] / np.arange(1, w + 1)
    out[..., w:] = (c[..., w:] - c[..., :-w]) / w
    return out


def exponential_average(y: np.ndarray, alpha: float) -> np.ndarray:
    """Exponential moving average along the last axis, ``m_t = α y_t + (1 − α) m_{t−1}``."""
    y = np.asarray(y, dtype=np.float64)
    if not 0.0 < alpha <= 1.0:
        raise ValueError(f"exponential_average: alpha={alpha!r} must be in (0, 1]")
    out = np.empty_like(y)
    if y.shape[-1] == 0:
        return out
    acc = y[..., 0].copy()
    out[..., 0] = acc
    for i in range(1, y.shape[-1]):
        acc = alpha * y[..., i] + (1.0 - alpha) * acc
        out[..., i] = acc
    return out


def smooth_curves(y: np.ndarray, smooth: int = 1, kind: str = "moving") -> np.ndarray:
    """Smooth each curve: ``kind="moving"`` (trailing window ``smooth``) or ``"ema"``
    (``α = 2 / (smooth + 1)``, the span convention); ``smooth <= 1`` leaves it as it is."""
    if smooth <= 1:
        return np.asarray(y, dtype=np.float64)
    if kind == "moving":
        return moving_average(y, smooth)
    if kind == "ema":
        return exponential_average(y, 2.0 / (smooth + 1))
    raise ValueError(f"smooth kind {kind!r} is unknown; use 'moving' or 'ema'")


def align_runs(
    xs: Sequence[Sequence[float] | np.ndarray],
    ys: Sequence[Sequence[float] | np.ndarray],
    n_points: int = 200,
) -> tuple[np.ndarray, np.ndarray]:
    """Put runs with different x values on one grid: ``(grid, runs × points)``.

    When every run has the same x values they are kept as they are; otherwise each run is
    linearly interpolated on ``n_points`` evenly spaced points over the range all runs
    cover.  NaN values of a run are dropped before interpolating.
    """
    xa = [np.asarray(x, dtype=np.float64) for x in xs]
    ya = [np.asarray(y, dtype=np.float64) for y in ys]
    if not xa:
        raise ValueError("align_runs: no runs")
    if all(x.shape == xa[0].shape and np.array_equal(x, xa[0]) for x in xa) and not any(
        np.isnan(y).any() for y in ya
    ):
        return xa[0], np.vstack(ya)
    keep = [(x[~np.isnan(y)], y[~np.isnan(y)]) for x, y in zip(xa, ya, strict=True)]
    keep = [(x, y) for x, y in keep if x.size]
    if not keep:
        return np.empty(0), np.empty((0, 0))
    lo = max(x[0] for x, _ in keep)
    hi = min(x[-1] for x, _ in keep)
    grid = np.linspace(lo, hi, n_points) if hi > lo else np.array([lo])
    return grid, np.vstack([np.interp(grid, x, y) for x, y in keep])


#: points per block of the bootstrap in :func:`mean_and_band` (its resamples of a block stay in cache)
BAND_COLUMNS = 64


def mean_and_band(
    runs: np.ndarray, ci: float = 0.95, n_boot: int = 1000, seed: int = 0
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Mean over axis 0 of ``runs`` (runs × points) and the bootstrap ``ci`` band."""
    data = np.asarray(runs, dtype=np.float64)
    if data.ndim == 1:
        data = data[None, :]
    mean = data.mean(axis=0)
    n = data.shape[0]
    if n < 2:
        return mean, mean.copy(), mean.copy()
    rng = np.random.default_rng(seed)
    idx = rng.integers(0, n, size=(n_boot, n))
    lo, hi = np.empty(data.shape[1]), np.empty(data.shape[1])
    for c in range(0, data.shape[1], BAND_COLUMNS):  # the points are independent: a few at a time
        boots = data[:, c:c + BAND_COLUMNS][idx].mean(axis=1)
        lo[c:c + BAND_COLUMNS], hi[c:c + BAND_COLUMNS] = np.percentile(
            boots, [100 * (1 - ci) / 2, 100 * (1 + ci) / 2], axis=0)
    return mean, lo, hi


def plot_curves(
    curves: Mapping[str, np.ndarray],
    path: str | Path,
    *,
    x: Sequence[float] | np.ndarray | None = None,
    xlabel: str = "episode",
    ylabel: str = "return",
    title: str = "",
    smooth: int = 1,
    ci: float = 0.95,
    ylim: tuple[float, float] | None = None,
    hlines: Mapping[str, float] | None = None,
    log_x: bool = False,
    smooth_kind: str = "moving",
) -> Path:
    """Draw each label's mean curve with its confidence band and save a PNG at ``path``."""
    xy = {}
    for label, runs in curves.items():
        data = np.atleast_2d(np.asarray(runs, dtype=np.float64))
        xs = np.arange(1, data.shape[1] + 1) if x is None else np.asarray(x)[: data.shape[1]]
        xy[label] = (xs, data)
    return _draw(
        xy,
        path,
        xlabel=xlabel,
        ylabel=ylabel,
        title=title,
        smooth=smooth,
        ci=ci,
        ylim=ylim,
        hlines=hlines,
        log_x=log_x,
        smooth_kind=smooth_kind,
    )


def plot_xy_curves(
    curves: Mapping[str, tuple[Sequence[Any], Sequence[Any]]],
    path: str | Path,
    **kwargs: Any,
) -> Path:
    """Like :func:`plot_curves`, but each label gives ``(xs_per_run, ys_per_run)``; runs are
    aligned with :func:`align_runs` first."""
    xy = {label: align_runs(xs, ys) for label, (xs, ys) in curves.items()}
    return _draw(xy, path, **kwargs)


def plot_metric_runs(
    runs: Mapping[str, Sequence[Mapping[str, Sequence[Any]]]],
    path: str | Path,
    *,
    x: str = "timesteps",
    y: str = "mean_return_last_k",
    **kwargs: Any,
) -> Path:
    """Plot metric columns (``{"timesteps": [...], "episodes": [...], y: [...]}`` per seed, as
    the runner's ``metrics.csv`` holds them), one curve set per label, x in steps or episodes."""

    def col(m: Mapping[str, Sequence[Any]], name: str) -> np.ndarray:
        return np.asarray(
            [np.nan if v is None or v == "" else float(v) for v in m[name]], dtype=np.float64
        )

    curves = {
        label: ([col(m, x) for m in ms], [col(m, y) for m in ms])
        for label, ms in runs.items()
        if ms
    }
    kwargs.setdefault("xlabel", x)
    kwargs.setdefault("ylabel", y)
    return plot_xy_curves(curves, path, **kwargs)


#: the most points of a curve a figure draws (about three per pixel of its width): longer
#: curves are drawn at evenly spaced points, after smoothing, mean and band at those points
DRAWN_POINTS = 2000


def drawn_columns(n: int, most: int = DRAWN_POINTS) -> np.ndarray:
    """The points of an ``n``-point curve a figure draws: all of them up to ``most``, else
    ``most`` evenly spaced ones, the first and the last included."""
    if n <= most:
        return np.arange(n)
    return np.unique(np.linspace(0, n - 1, most).round().astype(np.int64))


def _draw(
    xy: Mapping[str, tuple[np.ndarray, np.ndarray]],
    path: str | Path,
    *,
    xlabel: str = "episode",
    ylabel: str = "return",
    title: str = "",
    smooth: int = 1,
    ci: float = 0.95,
    ylim: tuple[float, float] | None = None,
    hlines: Mapping[str, float] | None = None,
    log_x: bool = False,
    smooth_kind: str = "moving",
) -> Path:
    """The one drawing routine: mean line and bootstrap band per label, saved atomically."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 4.2))
    for label, (xs, runs) in xy.items():
        if runs.size == 0:
            continue
        data = smooth_curves(np.atleast_2d(runs), smooth, smooth_kind)
        xs = np.asarray(xs)[: data.shape[1]]
        keep = drawn_columns(data.shape[1])
        data, xs = data[:, keep], xs[keep]
        mean, lo, hi = mean_and_band(data, ci=ci)
        ax.plot(xs[: mean.size], mean, label=f"{label} (n={data.shape[0]})", lw=1.4)
        if data.shape[0] > 1:
            ax.fill_between(xs[: mean.size], lo, hi, alpha=0.25)
    for label, yv in (hlines or {}).items():
        ax.axhline(yv, ls="--", lw=1, color="grey")
        ax.annotate(label, (0.01, yv), xycoords=("axes fraction", "data"), fontsize=8, va="bottom")
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    if title:
        ax.set_title(title)
    if ylim is not None:
        ax.set_ylim(*ylim)
    if log_x:
        ax.set_xscale("log")
    ax.grid(alpha=0.3)
    if ax.get_legend_handles_labels()[1]:  # no legend (and no warning) when nothing has a label
        ax.legend(fontsize=8)
    return save_figure(fig, path)


def figure_axes(**kwargs: Any) -> tuple[Any, Any]:
    """A new headless matplotlib figure and axes."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt.subplots(**kwargs)


# ----------------------------------------------------------------------------- per episode

#: the largest ``episodes.json`` a figure reads (two numbers per episode: ~10⁷ episodes)
EPISODES_MAX_BYTES = 512 * 2**20

#: the metric whose curves are drawn per episode from ``episodes.json`` (the others per row)
PER_EPISODE_METRIC = "mean_return_last_k"


def return_label(reward: Mapping[str, Any] | None) -> str:
    """What a training return is made of, for an axis label: the env's reward, or shaped."""
    r = dict(reward or {})
    if r.get("kind") == "mixed":
        return "training return (shaped in some runs, not in others)"
    if r.get("kind") != "fuzzy":
        return "training return (the env's reward)"
    if r.get("mode", "replace") == "replace":
        return "training return (shaped: the fuzzy reward alone)"
    return f"training return (shaped: env reward + {r.get('weight', 1.0)} × fuzzy reward)"


def episode_series(
    seed_folder: Path, x: str = "episodes", warn: Callable[[str, str], None] | None = None
) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
    """``(x, returns, lengths)`` of one seed's ``episodes.json`` (``x``: episode number, or the
    step at which each episode ended); ``None`` when the file is missing, and ``None`` reported
    to ``warn(folder, reason)`` when it is not a bounded regular file of two equal-length
    numeric lists (the reader of the results store's documents)."""
    from fuzzyrl.errors import SaveFileError
    from fuzzyrl.persistence.savefile import parse_json, read_regular_file

    path = Path(seed_folder) / "episodes.json"
    if not path.exists():
        return None
    try:
        doc = parse_json(read_regular_file(path, EPISODES_MAX_BYTES, "episode record"), str(path))
        if not isinstance(doc, dict):
            raise SaveFileError(f"{path} is not a JSON object")
        returns = np.asarray(doc["returns"], dtype=np.float64)
        lengths = np.asarray(doc["lengths"], dtype=np.float64)
        if returns.ndim != 1 or returns.shape != lengths.shape or not np.isfinite(returns).all():
            raise SaveFileError(f"{path}: 'returns' and 'lengths' are not equal-length lists of finite numbers")
    except (OSError, ValueError, KeyError, TypeError, SaveFileError) as exc:
        if warn is not None:
            warn(Path(seed_folder).as_posix(), str(exc))
        return None
    if returns.size == 0:
        return None
    xs = np.cumsum(lengths) if x == "timesteps" else np.arange(1, returns.size + 1, dtype=np.float64)
    return xs, returns, lengths


def episode_curves(
    seed_folders: Sequence[Path], window: int, x: str = "episodes", max_points: int = 2000,
    warn: Callable[[str, str], None] | None = None,
) -> tuple[np.ndarray, np.ndarray] | None:
    """Each seed's mean return of the last ``window`` episodes at every episode (the runner's
    ``mean_return_last_k``, at every episode rather than at every metric row), aligned on one
    grid of at most ``max_points`` points (:func:`align_runs`); ``None`` without episodes.
    Unreadable seeds are left out and reported to ``warn``."""
    runs = [s for s in (episode_series(f, x, warn) for f in seed_folders) if s is not None]
    if not runs:
        return None
    xs = [r[0] for r in runs]
    ys = [moving_average(r[1], window) for r in runs]
    n = min(max_points, max(len(v) for v in xs))
    return align_runs(xs, ys, n_points=max(n, 2))


def plot_episode_returns(
    curves: Mapping[str, Sequence[Path]],
    path: str | Path,
    *,
    window: int,
    x: str = "episodes",
    reward: Mapping[str, Any] | None = None,
    extra: Mapping[str, tuple[np.ndarray, np.ndarray]] | None = None,
    title: str = "",
    smooth: int = 1,
    warn: Callable[[str, str], None] | None = None,
) -> Path | None:
    """Per-episode learning curves from each seed folder's ``episodes.json``: the mean over
    seeds of the mean return of the last ``window`` episodes, with its bootstrap band; the
    y label says the smoothing and whether the returns are shaped (:func:`return_label`).
    ``extra`` adds curves already on a grid (e.g. the unshaped ``eval_return`` of the metric
    rows).  ``None`` when no seed has episodes."""
    xy: dict[str, tuple[np.ndarray, np.ndarray]] = {}
    for label, folders in curves.items():
        got = episode_curves(folders, window, x, warn=warn)
        if got is not None and got[1].size:
            xy[label] = got
    if not xy:
        return None
    xy.update(extra or {})
    ylabel = f"{return_label(reward)}\nmean of the last {window} episodes, every episode"
    if smooth > 1:
        ylabel += f", then a moving average of {smooth} points"
    return _draw(xy, path, xlabel="episode" if x == "episodes" else "timesteps", ylabel=ylabel, title=title,
                 smooth=smooth)  # fmt: skip


def metric_grid(
    metrics: Sequence[Mapping[str, Sequence[Any]]], x: str, y: str
) -> tuple[np.ndarray, np.ndarray] | None:
    """The metric rows' ``y`` over ``x`` of several seeds on one grid (``None`` if absent)."""

    def col(m: Mapping[str, Sequence[Any]], name: str) -> np.ndarray:
        return np.asarray([np.nan if v is None or v == "" else float(v) for v in m[name]], dtype=np.float64)

    ms = [m for m in metrics if y in m and x in m and any(v is not None and v != "" for v in m[y])]
    if not ms:
        return None
    return align_runs([col(m, x) for m in ms], [col(m, y) for m in ms])
