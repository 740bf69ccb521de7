"""Reading the results store: list runs, compare them, as tables.

A run is any folder holding ``experiment.json`` (see :mod:`fuzzyrl.experiments.experiment`);
its id is its path relative to the root (``cliff-sarsa`` or ``grid/alpha=0.1``).

The store's files are read as untrusted input: each ``experiment.json`` and ``summary.json``
must be a regular file of at most :data:`MAX_DOC_BYTES` bytes holding strict JSON (no
``NaN``/``Infinity``, nesting at most 32 levels: :func:`fuzzyrl.persistence.savefile.parse_json`) whose
entries have the types the tables use.  A folder whose files fail this is skipped with one
warning line on stderr naming it and the reason (``fuzzyrl results: skipping RUN: ...``);
the other runs are listed and the command exits 0.
"""

from __future__ import annotations

import sys
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from fuzzyrl.errors import ConfigError, SaveFileError
from fuzzyrl.persistence.savefile import parse_json, read_regular_file

EXPERIMENT = "experiment.json"
SUMMARY = "summary.json"
#: The largest ``experiment.json`` or ``summary.json`` the reader accepts.
MAX_DOC_BYTES = 16 * 2**20
#: The most seeds an ``experiment.json`` may list.
MAX_SEEDS = 100_000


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


def _is_number(v: Any) -> bool:
    return isinstance(v, int | float) and not isinstance(v, bool)


def _doc(path: Path) -> dict[str, Any]:
    """``path`` read as a bounded, strict JSON object (SaveFileError otherwise)."""
    try:
        data = read_regular_file(path, MAX_DOC_BYTES, "document")
    except OSError as exc:
        raise SaveFileError(f"{path}: cannot be read ({exc.strerror or exc})") from None
    doc = parse_json(data, str(path))
    if not isinstance(doc, dict):
        raise SaveFileError(f"{path} holds a JSON {type(doc).__name__}, not an object")
    return doc


def _need(path: Path, doc: dict[str, Any], key: str, kinds: Any, what: str, optional: bool = True) -> Any:
    if key not in doc and optional:
        return None
    value = doc.get(key)
    if not isinstance(value, kinds) or (isinstance(value, bool) and kinds is not bool):
        raise SaveFileError(f"{path}: {key!r} is {type(value).__name__}, not {what}")
    return value


def read_experiment(path: Path) -> dict[str, Any]:
    """A run's ``experiment.json``, its entries checked against the types the tables use."""
    doc = _doc(path)
    cfg = _need(path, doc, "config", dict, "an object")
    seeds = _need(path, doc, "seeds", list, "a list")
    if seeds is not None:
        if len(seeds) > MAX_SEEDS:
            raise SaveFileError(f"{path}: lists {len(seeds):,} seeds, more than the limit of {MAX_SEEDS:,}")
        if not all(isinstance(s, int) and not isinstance(s, bool) and s >= 0 for s in seeds):
            raise SaveFileError(f"{path}: 'seeds' must hold non-negative integers")
    for key in ("git_commit", "created"):
        _need(path, doc, key, (str, type(None)), "a string")
    for key in ("env", "agent", "budget"):
        if cfg is not None:
            _need(path, cfg, key, dict, "an object")
    budget = (cfg or {}).get("budget") or {}
    for key in ("steps", "episodes"):
        _need(path, budget, key, (int, type(None)), "an integer")
    return doc


def read_summary(path: Path) -> dict[str, Any]:
    """A run's ``summary.json``: ``final`` maps metric names to ``{mean, std, ...}`` numbers."""
    doc = _doc(path)
    final = _need(path, doc, "final", dict, "an object")
    for name, stat in (final or {}).items():
        if not isinstance(stat, dict):
            raise SaveFileError(f"{path}: final.{name} is {type(stat).__name__}, not an object")
        for key in ("mean", "std"):
            v = stat.get(key)
            if v is not None and not _is_number(v):
                raise SaveFileError(f"{path}: final.{name}.{key} is {type(v).__name__}, not a number")
    return doc


def warn_skipped(run_id: str, reason: str) -> None:
    """The default report of a damaged run folder: one line on stderr."""
    print(f"fuzzyrl results: skipping {run_id}: {' '.join(reason.split())}", file=sys.stderr, flush=True)


def _load(folder: Path, run_id: str) -> RunInfo:
    summary = folder / SUMMARY
    return RunInfo(run_id, folder, read_experiment(folder / EXPERIMENT),
                   read_summary(summary) if summary.exists() or summary.is_symlink() else None)


def find_runs(root: str | Path, warn: Callable[[str, str], None] | None = warn_skipped) -> list[RunInfo]:
    """Every run under ``root``, sorted by id.  A folder whose ``experiment.json`` or
    ``summary.json`` is damaged is skipped and reported to ``warn(run id, reason)``."""
    base = Path(root)
    if not base.is_dir():
        raise ConfigError(f"--root {str(root)!r}: no such folder")
    runs = []
    for exp in sorted(base.rglob(EXPERIMENT)):
        folder = exp.parent
        run_id = folder.relative_to(base).as_posix()
        try:
            runs.append(_load(folder, run_id))
        except SaveFileError as exc:
            if warn is not None:
                warn(run_id, str(exc))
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
        for folder in (Path(root) / rid, p):
            if (folder / EXPERIMENT).exists():
                try:
                    out.append(_load(folder, rid))
                except SaveFileError as exc:
                    raise ConfigError(f"--compare {rid!r}: {exc}") from None
                break
        else:
            raise ConfigError(
                f"--compare {rid!r}: no such run under {root}; runs: {', '.join(known) or 'none'}"
            )
    return out


def _fmt(stat: Any) -> str:
    if not isinstance(stat, dict) or not _is_number(stat.get("mean")):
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


def _metrics(path: Path, read: Callable[[Path], dict[str, list[Any]]],
             warn: Callable[[str, str], None] | None = warn_skipped) -> dict[str, list[Any]] | None:
    """A seed's ``metrics.csv`` for a figure, or ``None`` (reported to ``warn``) when it is not
    a regular file of at most :data:`MAX_DOC_BYTES` bytes of equal-length numeric columns."""
    import csv
    import math
    import stat

    try:
        st = path.stat()
        if not stat.S_ISREG(st.st_mode) or st.st_size > MAX_DOC_BYTES:
            raise SaveFileError(f"{path} is not a regular file of at most {MAX_DOC_BYTES:,} bytes")
        cols = read(path)
        lengths = {len(v) for v in cols.values()}
        bad = [n for n, v in cols.items() if not all(x is None or (_is_number(x) and math.isfinite(x)) for x in v)]
        if len(lengths) > 1 or bad:
            raise SaveFileError(f"{path} has columns of different lengths or non-finite values ({', '.join(bad)})")
    except (OSError, ValueError, IndexError, csv.Error, SaveFileError) as exc:  # UnicodeDecodeError: a ValueError
        if warn is not None:
            warn(path.parent.as_posix(), str(exc))
        return None
    return cols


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
        drawn = plot_episode_returns(seeds, path, window=window, x=x, reward=reward, title="comparison",
                                     smooth=smooth, warn=warn_skipped)
        if drawn is not None:
            return drawn
    curves = {}
    for r in runs:
        ms = [m for m in (_metrics(p, read_metrics) for p in sorted(r.path.glob("seed-*/metrics.csv"))) if m]
        curves[r.id] = [m for m in ms if y in m]
    if not any(curves.values()):
        raise ConfigError(f"none of the runs has finished seeds with metric {y!r} to plot")
    return plot_metric_runs(curves, path, x=x, y=y, smooth=smooth, title="comparison")
