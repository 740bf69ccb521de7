"""The driver behind ``fuzzyrl run`` and ``fuzzyrl sweep``: plan folders, run, aggregate.

Results store layout (``--out``, default ``runs``)::

    OUT/NAME/                      one run folder per experiment (or per sweep point:
      .lock                        OUT/NAME/alpha=0.1,gamma=0.9/ with OUT/NAME/sweep.json)
      experiment.json              (.lock: the run lock, see fuzzyrl.experiments.lock)
      summary.json                 across seeds: mean, std and values of each final metric
      curve.png                    mean curve with a bootstrap band across seeds
      seed-0/
        metrics.csv, metrics.parquet, summary.json, agent.zip, episodes.json, run.json
        checkpoints/               while the run is in progress

``experiment.json`` holds the resolved config, the fuzzyrl version, the git commit of the
source tree (if any), Python/NumPy versions, the seeds and the executor.  Everything is
checked before anything is written (:func:`plan` writes nothing); a plan's folder and
``experiment.json`` are created only when its first run starts (:func:`start_plan`), and a
command that fails before any of a plan's runs reached a checkpoint removes what it wrote
(:func:`discard_unstarted`).  Every file is written atomically.
"""

from __future__ import annotations

import json
import os
import platform
import shutil
import subprocess
import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from fuzzyrl.errors import ConfigError
from fuzzyrl.experiments.config import ExperimentConfig
from fuzzyrl.experiments.frozen import thaw
from fuzzyrl.experiments.runner import METRICS_CSV, RunTask, deliver, log_line
from fuzzyrl.persistence import store

EXPERIMENT = "experiment.json"


def git_info(where: Path | None = None) -> dict[str, Any]:
    """``{"commit", "dirty"}`` of the git checkout holding the fuzzyrl source (or ``where``);
    ``None`` values when it is not a git checkout."""
    import fuzzyrl

    cwd = where or Path(fuzzyrl.__file__).resolve().parent
    try:
        commit = subprocess.run(
            ["git", "rev-parse", "HEAD"], cwd=cwd, capture_output=True, text=True, timeout=5
        )
        if commit.returncode != 0:
            return {"commit": None, "dirty": None}
        status = subprocess.run(
            ["git", "status", "--porcelain"], cwd=cwd, capture_output=True, text=True, timeout=5
        )
        return {"commit": commit.stdout.strip(), "dirty": bool(status.stdout.strip())}
    except (OSError, subprocess.SubprocessError):
        return {"commit": None, "dirty": None}


def provenance() -> dict[str, Any]:
    """Versions and the git commit, for ``experiment.json``."""
    from fuzzyrl import __version__

    git = git_info()
    return {
        "fuzzyrl_version": __version__,
        "git_commit": git["commit"],
        "git_dirty": git["dirty"],
        "python": platform.python_version(),
        "numpy": np.__version__,
        "host": platform.node(),
    }


@dataclass
class Planned:
    """One experiment folder and its seed tasks."""

    cfg: ExperimentConfig
    folder: Path
    tasks: list[RunTask] = field(default_factory=list)
    exists: bool = False

    @property
    def label(self) -> str:
        return self.cfg.name + (f"/{self.cfg.variant_slug}" if self.cfg.variant else "")


def _config_diff(a: Any, b: Any, prefix: str = "") -> list[str]:
    if isinstance(a, dict) and isinstance(b, dict):
        out = []
        for k in sorted(set(a) | set(b)):
            out += _config_diff(a.get(k), b.get(k), f"{prefix}{k}.")
        return out
    return [] if a == b else [prefix.rstrip(".")]


def plan(
    configs: Sequence[ExperimentConfig],
    out_root: Path,
    *,
    resume: bool,
    force: bool,
    quiet: bool,
    sweep_root: bool,
) -> list[Planned]:
    """Check every folder (exists? same config on resume?) and list the tasks; writes nothing."""
    plans = []
    for cfg in configs:
        folder = out_root / cfg.name
        if sweep_root:
            folder = folder / (cfg.variant_slug or "base")
        p = Planned(cfg, folder.resolve(), exists=(folder / EXPERIMENT).is_file())
        if p.exists and not (resume or force):
            raise ConfigError(
                f"{folder} already holds a run; pass --resume to continue it, "
                "--force to start over, "
                "or choose another --out"
            )
        if p.exists and resume:
            try:
                stored = json.loads((folder / EXPERIMENT).read_text(encoding="utf-8"))["config"]
            except (OSError, ValueError, KeyError, TypeError, RecursionError) as exc:
                raise ConfigError(
                    f"{folder / EXPERIMENT} cannot be read ({exc}); start over with --force"
                ) from None
            diff = _config_diff(stored, store.jsonable(cfg.to_dict()))
            if diff:
                raise ConfigError(
                    f"{folder}: the config changed since the run started (keys {', '.join(diff)}); "
                    "resume with the same file, or start over with --force"
                )
        for seed in cfg.seeds:
            p.tasks.append(
                RunTask(
                    cfg,
                    seed,
                    str(p.folder / f"seed-{seed}"),
                    f"{p.label}/seed-{seed}",
                    resume,
                    quiet,
                )
            )
        plans.append(p)
    return plans


def check_output(out_root: Path) -> None:
    """Refuse an output root that cannot be written (before anything is written)."""
    root = Path(out_root)
    probe = root
    while not probe.exists() and probe != probe.parent:
        probe = probe.parent
    if probe.exists() and not probe.is_dir():
        raise ConfigError(f"--out {root}: {probe} is not a folder")
    if not os.access(probe, os.W_OK | os.X_OK):
        raise ConfigError(f"--out {root}: {probe} cannot be written (permission denied or a read-only file system)")


def clear_forced(plans: Sequence[Planned], force: bool) -> None:
    """With ``--force``: delete the existing runs (the run lock file stays, it is held)."""
    from fuzzyrl.experiments.lock import LOCK

    for p in plans:
        if p.exists and force:
            for child in p.folder.iterdir():
                if child.name == LOCK:
                    continue
                if child.is_dir() and not child.is_symlink():
                    shutil.rmtree(child)
                else:
                    child.unlink()
            p.exists = False


def start_plan(p: Planned, executor: str, prov: dict[str, Any]) -> bool:
    """Write ``experiment.json`` of a plan that has none, just before its first run starts
    (folders are created lazily, run by run); returns whether it was written now."""
    if p.exists:
        return False
    doc = {
        "name": p.cfg.name,
        "variant": thaw(p.cfg.variant),
        "config": p.cfg.to_dict(),
        "config_file": p.cfg.source,
        "seeds": list(p.cfg.seeds),
        "executor": executor,
        "created": time.strftime("%Y-%m-%dT%H:%M:%S"),
        **prov,
    }
    store.write_json(p.folder / EXPERIMENT, doc)
    p.exists = True
    return True


def discard_unstarted(plans: Sequence[Planned]) -> None:
    """Remove what a failed command wrote for plans none of whose runs got as far as a
    checkpoint, so a corrected rerun is not blocked by a half-made run."""
    from fuzzyrl.experiments.lock import LOCK

    for p in plans:
        seeds = [p.folder / f"seed-{s}" for s in p.cfg.seeds]
        started = any(
            (f / "summary.json").is_file() or any((f / "checkpoints").glob("ckpt-*")) for f in seeds if f.is_dir()
        )
        if started or not p.folder.is_dir():
            continue
        for child in p.folder.iterdir():
            if child.name != LOCK:
                shutil.rmtree(child) if child.is_dir() and not child.is_symlink() else child.unlink()
        p.exists = False


def read_metrics(path: Path) -> dict[str, list[Any]]:
    """A ``metrics.csv`` as columns (numbers as floats/ints, empty cells as ``None``)."""
    import csv

    with path.open(newline="", encoding="utf-8") as fh:
        rows = list(csv.reader(fh))
    if not rows:
        return {}
    names, body = rows[0], rows[1:]

    def conv(v: str) -> Any:
        if v == "":
            return None
        try:
            return int(v)
        except ValueError:
            return float(v)

    return {n: [conv(r[i]) for r in body] for i, n in enumerate(names)}


def aggregate(p: Planned, payloads: Sequence[dict[str, Any]]) -> dict[str, Any]:
    """The experiment's ``summary.json``: each final metric's mean, std and per-seed values."""
    finals: dict[str, list[Any]] = {}
    for pl in payloads:
        for k, v in pl["summary"]["final"].items():
            finals.setdefault(k, []).append(v)
    stats: dict[str, Any] = {}
    for k, vals in finals.items():
        nums = [float(v) for v in vals if v is not None]
        stats[k] = {
            "mean": float(np.mean(nums)) if nums else None,
            "std": float(np.std(nums, ddof=1)) if len(nums) > 1 else (0.0 if nums else None),
            "values": vals,
        }
    return {
        "name": p.cfg.name,
        "variant": thaw(p.cfg.variant),
        "seeds": [pl["seed"] for pl in payloads],
        "runs": len(payloads),
        "timesteps": [pl["summary"]["timesteps"] for pl in payloads],
        "episodes": [pl["summary"]["episodes"] for pl in payloads],
        "final": stats,
        "q_table_sha256": {str(pl["seed"]): pl["summary"]["q_table_sha256"] for pl in payloads},
    }


def draw_curve(p: Planned) -> Path | None:
    """``curve.png``: the configured metric across seeds, mean and bootstrap band; the return
    metric at every episode (from ``episodes.json``), beside the unshaped ``eval_return`` when
    a fuzzy reward shapes the training returns."""
    from fuzzyrl.experiments.plots import PER_EPISODE_METRIC, metric_grid, plot_episode_returns, plot_metric_runs

    metrics = [read_metrics(Path(t.folder) / METRICS_CSV) for t in p.tasks]
    y = p.cfg.plot.y
    if y == PER_EPISODE_METRIC:
        extra = {}
        ev = metric_grid(metrics, p.cfg.plot.x, "eval_return") if p.cfg.reward.kind == "fuzzy" else None
        if ev is not None:
            extra[f"{p.label}: eval return (the env's own reward)"] = ev
        drawn = plot_episode_returns(
            {f"{p.label}: training" if extra else p.label: [Path(t.folder) for t in p.tasks]},
            p.folder / "curve.png", window=p.cfg.metrics.window, x=p.cfg.plot.x, reward=p.cfg.reward.to_dict(),
            extra=extra, title=p.label, smooth=p.cfg.plot.smooth,
        )  # fmt: skip
        if drawn is not None:
            return drawn
    metrics = [m for m in metrics if y in m and any(v is not None for v in m[y])]
    if not metrics:
        return None
    return plot_metric_runs(
        {p.label: metrics},
        p.folder / "curve.png",
        x=p.cfg.plot.x,
        y=y,
        smooth=p.cfg.plot.smooth,
        title=p.label,
    )


class _Bar:
    """A rich progress bar over all steps of all runs (rate and ETA), or nothing when quiet."""

    def __init__(self, total: int | None, label: str, quiet: bool, completed: int = 0) -> None:
        self.quiet, self.total, self.label, self.completed = quiet, total, label, completed
        self._progress: Any = None

    def __enter__(self) -> _Bar:
        if not self.quiet:
            from rich.console import Console
            from rich.progress import (  # noqa: F401
                BarColumn,
                MofNCompleteColumn,
                Progress,
                TaskProgressColumn,
                TextColumn,
                TimeElapsedColumn,
                TimeRemainingColumn,
                TransferSpeedColumn,
            )

            self._progress = Progress(
                TextColumn("[bold]{task.description}[/bold]"),  # the label is data, not a format
                BarColumn(),
                MofNCompleteColumn(),
                TaskProgressColumn(),
                TextColumn("{task.fields[rate]}"),
                TimeElapsedColumn(),
                TimeRemainingColumn(),
                console=Console(stderr=True),
                transient=False,
            )
            self._progress.__enter__()
            from rich.markup import escape

            self._task = self._progress.add_task(
                escape(self.label), total=self.total, completed=self.completed, rate=""
            )
            self._t0 = time.perf_counter()
            self._done = 0
        return self

    def advance(self, run_id: str, steps: int) -> None:
        if self._progress is not None:
            self._done += steps
            rate = self._done / max(time.perf_counter() - self._t0, 1e-9)
            self._progress.update(self._task, advance=steps, rate=f"{rate:,.0f} steps/s")

    def __exit__(self, *exc: Any) -> None:
        if self._progress is not None:
            self._progress.__exit__(*exc)


def _already_done(tasks: Sequence[RunTask]) -> int:
    """Steps already done by resumed tasks (finished ones and their latest checkpoints)."""
    from fuzzyrl.persistence import checkpoint

    done = 0
    for t in tasks:
        if not t.resume:
            continue
        folder = Path(t.folder)
        summary = folder / "summary.json"
        if summary.is_file():
            try:  # only the progress bar's starting point: a damaged file counts nothing
                done += int(json.loads(summary.read_text(encoding="utf-8")).get("timesteps", 0))
            except (OSError, ValueError, TypeError, AttributeError, RecursionError):
                pass
        else:
            ck = checkpoint.latest(folder)
            done += 0 if ck is None else ck.timesteps
    return done


def execute(
    plans: Sequence[Planned], executor: Any, *, quiet: bool, label: str, created: list[Planned] | None = None
) -> list[dict[str, Any]]:
    """Run every plan's tasks on ``executor``, store the results, aggregate each plan.
    A plan's folder and ``experiment.json`` are written just before its first task starts;
    the plans written by this call are appended to ``created``."""
    tasks = [t for p in plans for t in p.tasks]
    owner = {t.run_id: p for p in plans for t in p.tasks}
    budgets = [
        p.cfg.budget.steps if p.cfg.budget.episodes is None else None
        for p in plans
        for _ in p.tasks
    ]
    steps = [int(b) for b in budgets if b is not None]
    total = sum(steps) if len(steps) == len(budgets) else None
    prov = provenance()
    made = [] if created is None else created

    def before(task: RunTask) -> None:
        p = owner[task.run_id]
        if start_plan(p, executor.name, prov):
            made.append(p)

    log_line(label, f"{len(tasks)} run(s) on the {executor.name} executor", quiet)
    with _Bar(total, label, quiet, completed=_already_done(tasks)) as bar:
        payloads = executor.run(tasks, bar.advance, before)
    by_id = {pl["run_id"]: pl for pl in payloads}
    summaries = []
    for p in plans:
        mine = [by_id[t.run_id] for t in p.tasks]
        for t, pl in zip(p.tasks, mine, strict=True):
            deliver(t, pl)
        summary = aggregate(p, mine)
        store.write_json(p.folder / "summary.json", summary)
        draw_curve(p)
        summaries.append(summary)
    return summaries


def write_sweep_index(
    out_root: Path,
    cfg: ExperimentConfig,
    plans: Sequence[Planned],
    summaries: Sequence[dict[str, Any]],
) -> Path:
    """``OUT/NAME/sweep.json``: the grid and each point's folder and final metrics, plus a
    comparison figure of every point's mean curve."""
    from fuzzyrl.experiments.plots import PER_EPISODE_METRIC, plot_episode_returns, plot_metric_runs

    points = [
        {"variant": thaw(p.cfg.variant), "folder": p.folder.name, "final": s["final"]}
        for p, s in zip(plans, summaries, strict=True)
    ]
    root = out_root / cfg.name
    curves = {
        p.cfg.variant_slug or "base": [read_metrics(Path(t.folder) / METRICS_CSV) for t in p.tasks]
        for p in plans
    }
    by_episode = cfg.plot.y == PER_EPISODE_METRIC and plot_episode_returns(
        {p.cfg.variant_slug or "base": [Path(t.folder) for t in p.tasks] for p in plans},
        root / "sweep.png", window=cfg.metrics.window, x=cfg.plot.x, reward=cfg.reward.to_dict(),
        title=f"{cfg.name}: sweep", smooth=cfg.plot.smooth,
    )  # fmt: skip
    try:
        if not by_episode:
            plot_metric_runs(
                curves,
                root / "sweep.png",
                x=cfg.plot.x,
                y=cfg.plot.y,
                smooth=cfg.plot.smooth,
                title=f"{cfg.name}: sweep",
            )
    except (KeyError, ValueError):
        pass
    return store.write_json(
        root / "sweep.json", {"name": cfg.name, "grid": thaw(cfg.sweep), "points": points}
    )
