"""Run every benchmark and rewrite the generated tables of docs/BENCHMARKS.md.

Every ``benchmarks/bench_*.py`` module is imported and its ``tables(quick)`` called (the
interface is described in ``benchmarks/common.py`` and ``benchmarks/README.md``); each
table replaces the text between its ``<!-- generated: KEY -->`` / ``<!-- end generated:
KEY -->`` markers, a ``machine`` block records the machine, the date and the load.

Run: ``PYTHONPATH=src python benchmarks/run_all.py [--quick] [--only tabular,fuzzy]
[--no-write] [--doc docs/BENCHMARKS.md]``
"""

from __future__ import annotations

import argparse
import datetime as dt
import importlib
import re
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

from common import Table, load, machine, print_tables  # noqa: E402


def modules(only: set[str] | None) -> list[str]:
    names = sorted(p.stem for p in HERE.glob("bench_*.py"))
    return [n for n in names if only is None or n.removeprefix("bench_") in only]


def block(key: str, body: str) -> str:
    return f"<!-- generated: {key} -->\n{body}\n<!-- end generated: {key} -->"


def rewrite(doc: str, table: Table) -> str:
    """``doc`` with ``table`` between its markers (appended under its title if it has none)."""
    pattern = re.compile(rf"<!-- generated: {re.escape(table.key)} -->.*?<!-- end generated: "
                         rf"{re.escape(table.key)} -->", re.S)
    new = block(table.key, table.markdown())
    if pattern.search(doc):
        return pattern.sub(lambda _: new, doc)
    return doc.rstrip() + f"\n\n## {table.title}\n\n{new}\n"


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--quick", action="store_true", help="small budgets (a smoke run; do not publish)")
    p.add_argument("--only", help="comma-separated benchmark names (e.g. tabular,fuzzy)")
    p.add_argument("--no-write", action="store_true", help="print only")
    p.add_argument("--doc", type=Path, default=HERE.parent / "docs" / "BENCHMARKS.md")
    args = p.parse_args()
    only = set(args.only.split(",")) if args.only else None
    load_before = load()
    tables: list[Table] = []
    for name in modules(only):
        print(f"-- {name}", flush=True)
        tables += importlib.import_module(name).tables(quick=args.quick)
    when = dt.datetime.now(dt.UTC).strftime("%Y-%m-%d %H:%M UTC")
    info = Table("machine", "Machine", ("", "this run"))
    info.add("machine", machine())
    info.add("measured", f"{when}; load average (1/5/15 min) {load_before} before, {load()} after"
             + ("; quick budgets" if args.quick else ""))
    print_tables(tables)
    if args.no_write:
        return
    doc = args.doc.read_text(encoding="utf-8")
    for t in [info, *tables]:
        doc = rewrite(doc, t)
    args.doc.write_text(doc, encoding="utf-8")
    print(f"\nrewrote {len(tables) + 1} generated blocks of {args.doc}")


if __name__ == "__main__":
    main()
