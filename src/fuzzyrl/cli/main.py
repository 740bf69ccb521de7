"""The ``fuzzyrl`` command: list worlds and agents, run reproductions and experiments."""

from __future__ import annotations

import argparse
import os
import sys
from collections.abc import Sequence
from pathlib import Path

from fuzzyrl.errors import FuzzyRLError


def _cmd_envs(args: argparse.Namespace) -> int:
    import gymnasium

    from fuzzyrl import registered_ids

    for env_id in registered_ids():
        spec = gymnasium.spec(env_id)
        print(f"{env_id:36s} {spec.entry_point}  max_episode_steps={spec.max_episode_steps}")
    return 0


def _cmd_agents(args: argparse.Namespace) -> int:
    from fuzzyrl.agents import describe_agents

    for name, cls, doc in describe_agents():
        print(f"{name:18s} {cls:16s} {doc}")
    return 0


def _cmd_reproduce(args: argparse.Namespace) -> int:
    from fuzzyrl.reproductions import REPRODUCTIONS, run_reproduction

    if args.list or not args.name:
        for rep in REPRODUCTIONS.values():
            print(f"{rep.name:14s} {rep.title}  [{rep.reference}]")
        return 0 if args.list else 2
    names = list(REPRODUCTIONS) if args.name == "all" else [args.name]
    workers = min(args.workers or (os.cpu_count() or 1), len(names))
    if args.name != "all" or args.executor == "ray" or workers <= 1:
        from fuzzyrl.experiments.executors import make_executor

        # one reproduction: its units on the executor (by default here, or --workers processes)
        here = args.executor == "local" and (args.name == "all" or not args.workers) and args.address is None
        executor = None if here else make_executor(args.executor, args.address, args.workers)
        results = []
        try:
            for name in names:
                results.append(run_reproduction(name, args.out, full=args.full, quiet=args.quiet,
                                                resume=args.resume, executor=executor))  # fmt: skip
                if not args.quiet:
                    _print_table(results[-1])
        finally:
            if executor is not None:
                executor.close()
    else:
        results = _reproduce_in_pool(names, workers, args)
    if args.name == "all":
        from fuzzyrl.reproductions.report import write_report, write_results_md

        path = write_report(results, Path(args.out))
        md = Path(args.results_md) if args.results_md else Path(args.out) / "report" / "RESULTS.md"
        write_results_md(results, md, runs_root=Path(args.out), copy_figures=bool(args.results_md))
        print(f"report: {path}\nsummary: {md}")
    return 0


def _longest_first(names: list[str], out: Path, full: bool = False) -> list[str]:
    """``names`` ordered for a pool, longest first: by the time each took in the last run
    written under ``out`` (its ``results.json``), else (never run there) by its declared
    ``quick_seconds`` (with ``full``: first, since the full budgets' times are not declared)."""
    import json

    from fuzzyrl.reproductions import REPRODUCTIONS

    def last_seconds(name: str) -> float:
        try:
            meta = json.loads((out / name / "results.json").read_text(encoding="utf-8"))["reproduction"]
            return float(meta["elapsed_seconds"])
        except (OSError, ValueError, KeyError, TypeError):
            return float("inf") if full else REPRODUCTIONS[name].quick_seconds

    return sorted(names, key=lambda n: -last_seconds(n))


def _reproduce_in_pool(names: list[str], workers: int, args: argparse.Namespace) -> list[dict]:
    """Run reproductions in ``workers`` fresh processes (each reproduction seeds its own
    generators, so the numbers are the ones of a sequential run); tables are printed as each
    finishes, the results returned in the order of ``names``."""
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor, as_completed

    from fuzzyrl.reproductions import run_reproduction

    done: dict[str, dict] = {}
    ctx = multiprocessing.get_context("spawn")  # no inherited Numba threads or locks
    with ProcessPoolExecutor(max_workers=workers, mp_context=ctx) as pool:
        futures = {pool.submit(run_reproduction, n, args.out, args.full, True, getattr(args, "resume", False)): n
                   for n in _longest_first(names, Path(args.out), args.full)}  # fmt: skip
        for fut in as_completed(futures):
            res = done[futures[fut]] = fut.result()
            if not args.quiet:
                _print_table(res)
    return [done[n] for n in names]


def _print_table(res: dict) -> None:
    from rich.console import Console
    from rich.markup import escape
    from rich.table import Table

    meta = res["reproduction"]
    table = Table(title=f"{meta['name']}: {meta['title']} ({meta['elapsed_seconds']:.1f} s)")
    from fuzzyrl.reproductions.report import row_outcome

    for col in ("quantity", "paper", "fuzzyrl", "outcome", "kind", "n", "estimate"):
        table.add_column(col)
    for row in res["paper_vs_fuzzyrl"]:  # the tests are named in the report and results.json
        kind = str(row.get("kind", "claim"))
        cells = (row["quantity"], row["paper"], row["fuzzyrl"], row_outcome(row) or "n/a", kind, row.get("n", ""))
        table.add_row(*(escape(str(c)) for c in (*cells, row.get("estimate", ""))))
    Console().print(table)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="fuzzyrl", description="Reinforcement learning with fuzzy knowledge: worlds, learners, reproductions."
    )
    from fuzzyrl import __version__
    from fuzzyrl.cli.experiments import positive_int

    parser.add_argument("--version", action="version", version=f"fuzzyrl {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    p = sub.add_parser("envs", help="list the registered worlds", description="List the registered worlds.")
    p.set_defaults(func=_cmd_envs)
    p = sub.add_parser("agents", help="list the registered agents", description="List the registered agents.")
    p.set_defaults(func=_cmd_agents)
    p = sub.add_parser(
        "reproduce",
        help="reproduce a published result",
        description="Run a reproduction (or 'all'); results go to OUT/NAME/results.json with CSV curves and PNGs.",
    )
    p.add_argument("name", nargs="?", help="a reproduction name from --list, or 'all'")
    p.add_argument("--list", action="store_true", help="list the reproductions and exit")
    p.add_argument("--full", action="store_true", help="use the papers' budgets instead of the quick ones")
    p.add_argument("--out", default="runs", help="root folder for results (default: runs)")
    p.add_argument("--quiet", action="store_true", help="no progress bars or tables")
    p.add_argument(
        "--workers", type=positive_int, default=None,
        help="with 'all': processes running reproductions side by side (default: one per CPU; 1 runs them "
             "in this process, with progress bars); with one NAME: processes running its units (default: "
             "this process)",
    )  # fmt: skip
    p.add_argument("--resume", action="store_true",
                   help="reuse the units a previous run stored under OUT/NAME/units (after a kill, or a change "
                        "that altered some of them: only units whose key changed run again)")  # fmt: skip
    p.add_argument("--executor", choices=("local", "ray"), default="local",
                   help="who runs the units: local processes (default) or Ray tasks on a local Ray or a cluster")
    p.add_argument("--address", default=None,
                   help="Ray cluster address: auto, HOST:PORT or ray://HOST:PORT (with --executor ray)")
    p.add_argument(
        "--results-md", metavar="PATH", help="with 'all': also write the markdown summary here (e.g. docs/RESULTS.md)"
    )
    p.set_defaults(func=_cmd_reproduce)
    from fuzzyrl.cli.experiments import add_parsers

    add_parsers(sub)
    from fuzzyrl.cli.fuzzy import add_parser as add_fuzzy

    add_fuzzy(sub)
    from fuzzyrl.cli.soccer import add_parser as add_soccer

    add_soccer(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "func", None):
        parser.print_help()
        return 2
    try:
        return int(args.func(args))
    except FuzzyRLError as exc:
        print(f"fuzzyrl {args.command}: error: {' '.join(str(exc).split())}", file=sys.stderr)
        return 2
    except BrokenPipeError:  # output piped into head and the like
        sys.stderr.close()
        return 0
    except OSError as exc:  # an unwritable, read-only or full output location, a missing file
        from fuzzyrl.cli.experiments import os_error_text

        print(f"fuzzyrl {args.command}: error: {os_error_text(exc)}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
