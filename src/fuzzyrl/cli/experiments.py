"""The experiment commands: ``run``, ``sweep`` and ``results``.

:func:`add_parsers` registers them on the main CLI's subparsers (each sets ``func``, which
returns the exit code); :func:`main` is a standalone entry
(``python -m fuzzyrl.cli.experiments run FILE``).

Exit codes: 0 done; 2 bad input (config, file, address, existing run, a run in use by
another process, an unwritable or full output location) with one line on stderr and nothing
half-written; 1 an unexpected failure; 130 interrupted (resume with ``--resume``).
"""

from __future__ import annotations

import argparse
import os
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any

from fuzzyrl.errors import ConfigError, FuzzyRLError

Command = Callable[[argparse.Namespace], int]


def os_error_text(exc: OSError) -> str:
    """An OSError as one line: the file and the system's reason."""
    reason = exc.strerror or str(exc) or type(exc).__name__
    where = exc.filename if exc.filename is not None else ""
    return f"{where}: {reason}" if where else reason


def _error(cmd: str, message: str) -> None:
    print(f"fuzzyrl {cmd}: error: {' '.join(str(message).split())}", file=sys.stderr)


def _guard(cmd: str, fn: Command) -> Command:
    def wrapped(args: argparse.Namespace) -> int:
        try:
            return fn(args)
        except FuzzyRLError as exc:
            _error(cmd, str(exc))
            return 2
        except OSError as exc:
            _error(cmd, os_error_text(exc))
            return 2
        except KeyboardInterrupt:
            _error(cmd, "interrupted; continue with --resume")
            return 130

    return wrapped


def positive_int(text: str) -> int:
    """An argparse type: an integer of at least 1 (the CLI's counts: workers, seeds, windows)."""
    try:
        n = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not an integer") from None
    if n < 1:
        raise argparse.ArgumentTypeError(f"{text!r} must be at least 1")
    return n


def _execution_options(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "file", metavar="FILE", help="the experiment file (TOML; see docs/EXPERIMENTS.md)"
    )
    p.add_argument(
        "--resume",
        action="store_true",
        help="continue an interrupted run from its latest checkpoints",
    )
    p.add_argument(
        "--force",
        action="store_true",
        help="delete an existing run of the same name and start over",
    )
    p.add_argument(
        "--executor",
        choices=("local", "ray"),
        default="local",
        help="local: a process pool (default); ray: Ray tasks on a local Ray or a cluster",
    )
    p.add_argument(
        "--address",
        default=None,
        help="Ray cluster address: auto, HOST:PORT or ray://HOST:PORT (with --executor ray)",
    )
    p.add_argument(
        "--workers",
        type=positive_int,
        default=None,
        help=f"worker processes (default: every core, {os.cpu_count()} here)",
    )
    p.add_argument("--out", type=Path, default=Path("runs"), help="results root (default: runs)")
    p.add_argument("--quiet", action="store_true", help="no progress bar and no log lines")
    p.add_argument(
        "--yes",
        action="store_true",
        help="start even past the work limits (1,000 runs, 10^9 steps, 10 GiB; see docs/EXPERIMENTS.md)",
    )
    p.add_argument(
        "--set",
        dest="overrides",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="override one key of the file, e.g. --set budget.steps=20000 --set agent.alpha=0.1 "
        "(VALUE is a TOML value, or a bare word as a string; checked like the file); repeatable",
    )
    p.add_argument(
        "--seeds", type=positive_int, default=None, metavar="N", help="run seeds 0 … N−1 instead of the file's seeds"
    )
    p.add_argument(
        "--dry-run",
        action="store_true",
        help="check everything, print the resolved config (TOML) and the work estimate, write nothing",
    )


def cmd_run(args: argparse.Namespace, sweep: bool = False) -> int:
    """``fuzzyrl run FILE`` / ``fuzzyrl sweep FILE``."""
    from fuzzyrl.experiments import experiment as ex
    from fuzzyrl.experiments.config import DEFAULT_WORK_LIMITS, expand_sweep, load_config
    from fuzzyrl.experiments.executors import make_executor
    from fuzzyrl.experiments.lock import RunLock
    from fuzzyrl.experiments.runner import log_line
    from fuzzyrl.persistence.safefs import refuse_links

    if args.resume and args.force:
        raise ConfigError("--resume and --force contradict each other; give one")
    cfg = load_config(
        args.file,
        limits=None if args.yes else DEFAULT_WORK_LIMITS,
        overrides=getattr(args, "overrides", []),
        seeds=getattr(args, "seeds", None),
    )
    if not sweep and cfg.sweep:
        raise ConfigError(
            f"{args.file} has a [sweep] table; run the grid with `fuzzyrl sweep {args.file}`"
        )
    configs = expand_sweep(cfg) if sweep else [cfg]
    if getattr(args, "dry_run", False):
        return _dry_run(cfg, configs, args)
    ex.check_output(args.out)
    check_not_nested(args.out / cfg.name, sweep)
    options = {"resume": args.resume, "force": args.force, "quiet": args.quiet, "sweep_root": sweep}
    ex.plan(configs, args.out, **options)  # every check, before the first write
    executor = make_executor(args.executor, args.address, args.workers)
    created: list[ex.Planned] = []
    try:
        with RunLock(args.out / cfg.name) as lock:
            refuse_links(args.out / cfg.name)  # nothing inside is followed for writing
            if lock.took_over is not None:
                log_line(cfg.name, f"took over the lock left by process {lock.took_over}, which is gone", args.quiet)
            plans = ex.plan(configs, args.out, **options)  # again, now that no one else can write
            if cfg.estimate is not None:
                log_line(cfg.name, f"plan: {cfg.estimate.describe()}", args.quiet)
            try:
                ex.clear_forced(plans, args.force)
                summaries = ex.execute(plans, executor, quiet=args.quiet, label=cfg.name, created=created)
                if sweep:
                    ex.write_sweep_index(args.out, cfg, plans, summaries)
            except Exception:
                ex.discard_unstarted(created)
                _remove_if_only_lock(args.out / cfg.name)  # still holding the lock: nobody else's
                raise
    finally:
        executor.close()
    if not args.quiet:
        from fuzzyrl.experiments.results import console, find_runs, list_table

        ids = {p.folder.relative_to(args.out.resolve()).as_posix() for p in plans}
        console(stderr=True).print(list_table([r for r in find_runs(args.out) if r.id in ids]))
    return 0


#: files that mark a folder as one of fuzzyrl's run folders (the experiment record, a sweep's
#: index, a finished seed's record)
RUN_MARKERS = ("experiment.json", "sweep.json", "run.json")


def check_not_nested(folder: Path, sweep: bool) -> None:
    """Refuse a run folder inside another run's folder (``--out runs/exp`` with ``name =
    "seed-0"`` would overwrite that run's files, and ``--force`` delete them), and a plain
    run in a sweep's folder or a sweep in a plain run's."""
    target = Path(folder).resolve()
    for parent in target.parents:
        marks = [m for m in RUN_MARKERS if (parent / m).exists() or (parent / m).is_symlink()]
        if marks:
            raise ConfigError(
                f"{folder} is inside the run folder {parent} (it holds {marks[0]}); a run may not be written "
                "inside another run's folder: choose another --out or name"
            )
    other = "experiment.json" if sweep else "sweep.json"
    if (target / other).is_file():
        kind = "a plain run's" if sweep else "a sweep's"
        raise ConfigError(
            f"{folder} is {kind} folder (it holds {other}); use `fuzzyrl {'run' if sweep else 'sweep'}` for it, "
            "or choose another name"
        )


def _dry_run(cfg: Any, configs: list[Any], args: argparse.Namespace) -> int:
    """``--dry-run``: the resolved config as TOML on stdout, the folders and the estimate as
    comments; nothing is written."""
    from fuzzyrl.experiments.config import to_toml

    print(to_toml(cfg), end="")
    folders = [args.out / cfg.name / c.variant_slug if c.variant else args.out / cfg.name for c in configs]
    print(f"\n# run folder(s): {', '.join(str(f) for f in folders[:5])}{' …' if len(folders) > 5 else ''}")
    if cfg.estimate is not None:
        print(f"# estimate: {cfg.estimate.describe()}")
    print("# dry run: nothing was written")
    return 0


def _remove_if_only_lock(folder: Path) -> None:
    """A run folder left with nothing but its lock file (a failed first run) goes."""
    from fuzzyrl.experiments.lock import LOCK

    try:
        if folder.is_dir() and [p.name for p in folder.iterdir()] == [LOCK]:
            (folder / LOCK).unlink()
            folder.rmdir()
    except OSError:
        pass


def cmd_sweep(args: argparse.Namespace) -> int:
    return cmd_run(args, sweep=True)


def cmd_results(args: argparse.Namespace) -> int:
    """``fuzzyrl results``: list runs, or compare some."""
    from fuzzyrl.experiments import results as res

    out = res.console()
    if args.compare:
        runs = res.get_runs(args.root, args.compare)
        out.print(res.compare_table(runs))
        if args.plot is not None:
            path = res.plot_compare(runs, args.plot, x=args.x, y=args.y, smooth=args.smooth)
            out.print(f"figure: {path}")
        return 0
    from fuzzyrl.experiments.reproduced import find_reproductions, reproductions_table

    runs, reproduced = res.find_runs(args.root), find_reproductions(args.root)
    if runs or not reproduced:
        out.print(res.list_table(runs))
    if reproduced:  # what `fuzzyrl reproduce` wrote: NAME/results.json
        out.print(reproductions_table(reproduced))
    return 0


def add_parsers(subparsers: Any) -> None:
    """Register ``run``, ``sweep`` and ``results`` on an ``argparse`` subparsers object."""
    run = subparsers.add_parser(
        "run",
        help="run an experiment file (config × seeds)",
        description=(
            "Train the configured agent for every seed, checkpointing as it goes; "
            "write the run folder."
        ),
    )
    _execution_options(run)
    run.set_defaults(func=_guard("run", cmd_run))
    sweep = subparsers.add_parser(
        "sweep",
        help="run the [sweep] grid of an experiment file (parameters × seeds)",
        description="Run every combination of the [sweep] values, each for every seed.",
    )
    _execution_options(sweep)
    sweep.set_defaults(func=_guard("sweep", cmd_sweep))
    res = subparsers.add_parser(
        "results",
        help="list runs in the results store (and what fuzzyrl reproduce wrote there), or compare some",
        description="List the runs under --root, or compare runs side by side with --compare.",
    )
    res.add_argument("--root", type=Path, default=Path("runs"), help="results root (default: runs)")
    res.add_argument(
        "--compare", nargs="+", metavar="RUN", help="run ids (as listed) or folders to compare"
    )
    res.add_argument(
        "--plot", type=Path, default=None, help="with --compare: write a PNG of their curves here"
    )
    res.add_argument(
        "--x", choices=("timesteps", "episodes"), default="timesteps", help="x-axis of --plot"
    )
    res.add_argument(
        "--y", default="mean_return_last_k", help="metric of --plot (default mean_return_last_k)"
    )
    res.add_argument(
        "--smooth", type=positive_int, default=1, help="moving-average window of --plot"
    )
    res.set_defaults(func=_guard("results", cmd_results))


def main(argv: list[str] | None = None) -> int:
    """Standalone entry: ``python -m fuzzyrl.cli.experiments {run,sweep,results} …``."""
    parser = argparse.ArgumentParser(prog="fuzzyrl", description="fuzzyrl experiments")
    add_parsers(parser.add_subparsers(dest="command", required=True))
    args = parser.parse_args(argv)
    return int(args.func(args))


if __name__ == "__main__":
    raise SystemExit(main())
