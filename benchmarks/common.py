"""What every benchmark module shares: result tables, the machine line, timing helpers.

A benchmark module ``benchmarks/bench_NAME.py`` exposes

* ``tables(quick: bool = False) -> list[Table]`` — run the measurements (``quick``: small
  budgets, for a smoke run) and return the tables to print and to write into
  ``docs/BENCHMARKS.md``;
* ``main()`` — the command line (``python benchmarks/bench_NAME.py``), usually
  ``print_tables(tables(...))``.

``benchmarks/run_all.py`` imports every ``bench_*.py``, calls ``tables()`` and replaces, in
``docs/BENCHMARKS.md``, the text between ``<!-- generated: KEY -->`` and
``<!-- end generated: KEY -->`` by each table's Markdown (a table whose key has no markers
yet is appended under its title).  The prose around the markers is written by hand.
"""

from __future__ import annotations

import os
import platform
import re
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from importlib import metadata


@dataclass
class Table:
    """A result table: ``key`` names its place in docs/BENCHMARKS.md."""

    key: str
    title: str
    columns: tuple[str, ...]
    rows: list[tuple[str, ...]] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)

    def add(self, *cells: object) -> None:
        self.rows.append(tuple(_cell(c) for c in cells))

    def markdown(self) -> str:
        align = ["---" if i == 0 else "---:" for i in range(len(self.columns))]
        lines = ["| " + " | ".join(self.columns) + " |", "|" + "|".join(align) + "|"]
        lines += ["| " + " | ".join(r) + " |" for r in self.rows]
        if self.notes:
            lines += [""] + self.notes
        return "\n".join(lines)

    def text(self) -> str:
        widths = [max(len(self.columns[i]), *(len(r[i]) for r in self.rows)) if self.rows else len(self.columns[i])
                  for i in range(len(self.columns))]
        out = [f"== {self.title}", "  ".join(c.ljust(w) for c, w in zip(self.columns, widths, strict=True))]
        out += ["  ".join(c.ljust(w) if i == 0 else c.rjust(w) for i, (c, w) in enumerate(zip(r, widths, strict=True)))
                for r in self.rows]
        return "\n".join(out + [n.replace("**", "") for n in self.notes])


def _cell(v: object) -> str:
    if isinstance(v, float):
        if v >= 1000:
            return f"{v:,.0f}"
        return f"{v:.2f}"
    return str(v)


def ratio_range(values: Sequence[float]) -> str:
    """``a–b`` over several runs (one value: itself)."""
    lo, hi = min(values), max(values)
    return f"{lo:.2f}" if abs(hi - lo) < 0.005 else f"{lo:.2f}–{hi:.2f}"


def verdict(values: Sequence[float], target: float) -> str:
    if min(values) >= target:
        return "**met** in every run"
    if max(values) >= target:
        return "met in some runs"
    return "**not met**"


def rate(fn: Callable[[], object], n: int) -> float:
    """``n`` divided by the wall time of one call of ``fn``."""
    start = time.perf_counter()
    fn()
    return n / (time.perf_counter() - start)


def _version(dist: str) -> str:
    try:
        return metadata.version(dist)
    except metadata.PackageNotFoundError:
        return "not installed"


def _cpu() -> str:
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as f:
            for line in f:
                if line.startswith("model name"):
                    return re.sub(r"\s+", " ", line.split(":", 1)[1]).strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def load() -> str:
    try:
        return "/".join(f"{v:.1f}" for v in os.getloadavg())
    except OSError:
        return "n/a"


def machine() -> str:
    """One line: CPU, cores, versions."""
    libs = ", ".join(f"{d} {_version(d)}" for d in ("numpy", "numba", "gymnasium", "pyfuzzylite"))
    return (f"{_cpu()}, {os.cpu_count()} cores; Python {platform.python_version()}, {libs}")


def print_tables(tables: Sequence[Table]) -> None:
    print(f"machine: {machine()}; load {load()}")
    for t in tables:
        print()
        print(t.text())
