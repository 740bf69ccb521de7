"""Reading the results store: list runs, compare them, as tables.

A run is any folder holding ``experiment.json`` (see :mod:`fuzzyrl.experiments.experiment`);
its id is its path relative to the root (``cliff-sarsa`` or ``grid/alpha=0.1``).
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from fuzzyrl.errors import ConfigError

EXPERIMENT = "experiment.json"


@dataclass
class RunInfo:
    """One run folder as found on disk."""

    id: str
    path: Path
    experiment: dict[str, Any]
    summary: dict[str, Any] | None

    @property
    def config(self) -> dict[str, Any]:
        return dict(self.experiment.get("config", {}))

    def seeds_done(self) -> int:
        return sum(
            1
            for s in self.experiment.get("seeds", [])
            if (self.path / f"seed-{s}" / "summary.json").is_file()
        )

    @property
    def status(self) -> str:
        n = len(self.experiment.get("seeds", []))
        done = self.seeds_done()
        return "complete" if done == n and self.summary is not None else f"partial {done}/{n}"


def _read(path: Path) -> dict[str, Any] | None:
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    return data if isinstance(data, dict) else None


def find_runs(root: str | Path) -> list[RunInfo]:
    """Every run under ``root``, sorted by id."""
    base = Path(root)
    if not base.is_dir():
        raise ConfigError(f"--root {str(root)!r}: no such folder")
    runs = []
    for exp in sorted(base.rglob(EXPERIMENT)):
        doc = _read(exp)
        if doc is None:
            continue
        folder = exp.parent
        runs.append(
            RunInfo(
                folder.relative_to(base).as_posix(), folder, doc, _read(folder / "summary.json")
            )
        )
    return runs


def get_runs(root: str | Path, ids: list[str]) -> list[RunInfo]:
    """The runs named by ``ids`` (ids relative to ``root`` or paths); unknown ids listed."""
    known = {r.id: r for r in find_runs(root)}
    out = []
    for rid in ids:
        if rid in known:
            out.append(known[rid])
            continue
        points = [r for k, r in known.items() if k.startswith(rid.rstrip("/") + "/")]
        if points:  # a sweep's name: every point of it
            out.extend(points)
            continue
        p = Path(rid)
        doc = _read(p / EXPERIMENT)
        if doc is None:
            raise ConfigError(
                f"--compare {rid!r}: no such run under {root}; runs: {', '.join(known) or 'none'}"
            )
        out.append(RunInfo(rid, p, doc, _read(p / "summary.json")))
    return out


def _fmt(stat: Any) -> str:
    if not isinstance(stat, dict) or stat.get("mean") is None:
        return "–"
    mean, std = stat["mean"], stat.get("std") or 0.0
    return f"{mean:.4g} ± {std:.2g}"


def _budget(cfg: dict[str, Any]) -> str:
    b = cfg.get("budget", {})
    parts = [
        f"{b['steps']:,} steps" if b.get("steps") else "",
        f"{b['episodes']:,} ep" if b.get("episodes") else "",
    ]
    return " / ".join(p for p in parts if p)


def list_table(runs: list[RunInfo]) -> Any:
    """A rich table of runs: id, env, agent, seeds, budget, status, final metrics."""
    from rich.table import Table

    table = Table(title=f"{len(runs)} run(s)")
    cols = ("run", "env", "agent", "seeds", "budget", "status", "return (last k)", "eval return")
    for col in cols:
        table.add_column(col, overflow="fold")
    for r in runs:
        cfg = r.config
        final = (r.summary or {}).get("final", {})
        env_id = str(cfg.get("env", {}).get("id", "?")).removeprefix("fuzzyrl/")
        table.add_row(
            r.id,
            env_id,
            str(cfg.get("agent", {}).get("name", "?")),
            str(len(r.experiment.get("seeds", []))),
            _budget(cfg),
            r.status,
            _fmt(final.get("mean_return_last_k")),
            _fmt(final.get("eval_return")),
        )
    return table


def _flatten(d: Any, prefix: str = "") -> dict[str, Any]:
    if isinstance(d, dict):
        out: dict[str, Any] = {}
        for k, v in d.items():
            out.update(_flatten(v, f"{prefix}{k}."))
        return out
    return {prefix.rstrip("."): d}


def compare_rows(runs: list[RunInfo]) -> tuple[list[str], list[tuple[str, list[str]]]]:
    """``(run ids, rows)``: the config keys whose values differ, then every final metric."""
    flat = [
        _flatten(
            {k: v for k, v in r.config.items() if k not in ("sweep", "variant", "description")}
        )
        for r in runs
    ]
    keys = sorted(set().union(*flat)) if flat else []
    rows: list[tuple[str, list[str]]] = []
    for k in keys:
        vals = [repr(f.get(k)) if not isinstance(f.get(k), str) else str(f.get(k)) for f in flat]
        if len(set(vals)) > 1:
            rows.append((k, vals))
    metrics = (
        sorted(set().union(*[((r.summary or {}).get("final", {})).keys() for r in runs]))
        if runs
        else []
    )
    for m in metrics:
        rows.append((f"final {m}", [_fmt((r.summary or {}).get("final", {}).get(m)) for r in runs]))
    rows.append(("status", [r.status for r in runs]))
    rows.append(("git commit", [str(r.experiment.get("git_commit") or "–")[:10] for r in runs]))
    rows.append(("created", [str(r.experiment.get("created", "–")) for r in runs]))
    return [r.id for r in runs], rows


def console(stderr: bool = False) -> Any:
    """A rich console; wide when the output is not a terminal (files, pipes, tests)."""
    import sys

    from rich.console import Console

    stream = sys.stderr if stderr else sys.stdout
    return Console(stderr=stderr, width=None if stream.isatty() else 140)


def compare_table(runs: list[RunInfo]) -> Any:
    """A rich table comparing runs side by side (differing config keys, final metrics)."""
    from rich.table import Table

    ids, rows = compare_rows(runs)
    table = Table(title="comparison")
    table.add_column("")
    for rid in ids:
        table.add_column(rid)
    for key, vals in rows:
        table.add_row(key, *vals)
    return table


def plot_compare(
    runs: list[RunInfo],
    path: Path,
    x: str = "timesteps",
    y: str = "mean_return_last_k",
    smooth: int = 1,
) -> Path:
    """One figure with each run's mean curve and band across its seeds."""
    from fuzzyrl.experiments.experiment import read_metrics
    from fuzzyrl.experiments.plots import PER_EPISODE_METRIC, plot_episode_returns, plot_metric_runs

    if y == PER_EPISODE_METRIC:  # at every episode, from each seed's episodes.json
        cfgs = [r.config for r in runs]
        window = int(cfgs[0].get("metrics", {}).get("window", 100)) if cfgs else 100
        kinds = {str(c.get("reward", {}).get("kind", "env")) for c in cfgs}
        reward = cfgs[0].get("reward") if len(kinds) == 1 else {"kind": "mixed"}
        seeds = {r.id: sorted(p for p in r.path.glob("seed-*") if p.is_dir()) for r in runs}
        drawn = plot_episode_returns(seeds, path, window=window, x=x, reward=reward, title="comparison", smooth=smooth)
        if drawn is not None:
            return drawn
    curves = {}
    for r in runs:
        ms = [read_metrics(p) for p in sorted(r.path.glob("seed-*/metrics.csv"))]
        curves[r.id] = [m for m in ms if y in m]
    if not any(curves.values()):
        raise ConfigError(f"none of the runs has finished seeds with metric {y!r} to plot")
    return plot_metric_runs(curves, path, x=x, y=y, smooth=smooth, title="comparison")
