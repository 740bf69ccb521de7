"""The frame every reproduction runs in: a registry, a context, and ``results.json``.

A reproduction is a short straight function ``run(ctx) -> Findings`` registered with
:func:`reproduction`.  It trains with the package's agents, writes its CSV curves and PNG
figures through ``ctx`` and returns named metrics plus a "paper vs fuzzyrl" table.  The
runner (:func:`run_reproduction`) times it and writes ``runs/NAME/results.json``:

* every metric as a top-level key (e.g. ``sarsa_return_400_500``);
* ``"reproduction"``: name, title, the study (its key in :data:`fuzzyrl.studies.STUDIES`, its
  citation), budget (quick/full), fuzzyrl version, elapsed seconds,
  figures and curves written;
* ``"paper_vs_fuzzyrl"``: rows ``{quantity, paper, fuzzyrl, agrees, note, kind, outcome,
  test, n, margin, estimate}``.

Each row has a *kind*: ``"claim"`` (a statement of the paper that our run could refute),
``"sanity"`` (true by construction of the set-up, e.g. a fixed sensor that cannot see the
object) or ``"demo"`` (shows a behaviour, no verdict on the paper).  Only claims are counted
as agreeing, disagreeing or inconclusive; the report lists the others apart.  A row's
*verdict* (:class:`fuzzyrl.reproductions.verdicts.Verdict`) names its outcome, the test that
decided it, the sample sizes, the margin and the estimate.

Quick budgets are the default; ``full=True`` uses the papers' budgets.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

import numpy as np

from fuzzyrl.errors import ConfigError
from fuzzyrl.persistence import store
from fuzzyrl.reproductions.units import Unit, UnitBook
from fuzzyrl.reproductions.verdicts import Verdict
from fuzzyrl.studies import get_study

ComparisonKind = Literal["claim", "sanity", "demo"]
COMPARISON_KINDS: tuple[str, ...] = ("claim", "sanity", "demo")


@dataclass(frozen=True)
class Comparison:
    """One row of the paper-vs-fuzzyrl table.

    ``kind`` says what the verdict means: ``"claim"`` tests a statement of the paper and can
    fail; ``"sanity"`` holds by construction of our set-up; ``"demo"`` shows a behaviour.
    ``verdict`` (keyword) is the row's test and outcome; ``agrees`` is then derived from it
    (agrees → True, disagrees → False, inconclusive → None).  Rows built with ``agrees`` alone
    and no verdict are read as before (True / False / None, with no test named).
    """

    quantity: str
    paper: Any
    fuzzyrl: Any
    agrees: bool | None = None
    note: str = ""
    kind: ComparisonKind = "claim"
    verdict: Verdict | None = None

    def __post_init__(self) -> None:
        if self.kind not in COMPARISON_KINDS:
            raise ConfigError(
                f"comparison {self.quantity!r}: kind {self.kind!r} is not one of {', '.join(COMPARISON_KINDS)}"
            )
        if self.verdict is not None:
            derived = self.verdict.agrees
            if self.agrees is not None and self.agrees != derived:
                raise ConfigError(
                    f"comparison {self.quantity!r}: agrees={self.agrees!r} contradicts its verdict "
                    f"{self.verdict.outcome!r}; give the verdict alone"
                )
            object.__setattr__(self, "agrees", derived)

    @property
    def outcome(self) -> str:
        """The verdict's outcome (agrees, disagrees, inconclusive); "" for a row without one."""
        if self.verdict is not None:
            return self.verdict.outcome
        return {True: "agrees", False: "disagrees", None: ""}[self.agrees]

    def to_json(self) -> dict[str, Any]:
        """The results.json row: the comparison and its verdict's fields (the verdict's note
        follows the row's)."""
        v = self.verdict
        note = "; ".join(t for t in (self.note, v.note if v else "") if t)
        return {
            "quantity": self.quantity,
            "paper": self.paper,
            "fuzzyrl": self.fuzzyrl,
            "agrees": self.agrees,
            "note": note,
            "kind": self.kind,
            "outcome": self.outcome,
            "test": v.test if v else "",
            "n": v.n if v else "",
            "margin": v.margin if v else "",
            "estimate": v.estimate if v else "",
        }


@dataclass
class Findings:
    """What a reproduction returns: metrics (JSON-ready) and the comparison rows."""

    metrics: dict[str, Any]
    comparisons: list[Comparison] = field(default_factory=list)
    notes: str = ""


@dataclass
class ReproContext:
    """Where a reproduction writes, at which budget, and whether to show progress."""

    name: str
    out_dir: Path
    full: bool = False
    quiet: bool = False
    figures: list[str] = field(default_factory=list)
    curves: list[str] = field(default_factory=list)
    book: UnitBook | None = None  # where units are stored and who runs them (None: here, unstored)

    def run_units(self, units: list[Unit], label: str = "units", workers: int = 1) -> list[Any]:
        """The units' results (decoded JSON), in order: run on the executor of the command
        (``--executor``/``--workers``; by default here, or in ``workers`` local processes), stored
        in ``out_dir/units``, reused with ``--resume`` (:mod:`fuzzyrl.reproductions.units`)."""
        if self.book is None:
            self.book = UnitBook(self.name, self.out_dir, budget="full" if self.full else "quick")
        book, own = self.book, self.book.executor is None and workers > 1
        if own:
            from fuzzyrl.experiments.executors import LocalExecutor

            book.executor = LocalExecutor(workers)
        try:
            return book.run(units, self.track, label)
        finally:
            if own:
                book.executor = None

    def budget(self, quick: Any, full: Any) -> Any:
        """The quick or the full value of a budget parameter."""
        return full if self.full else quick

    def write_curve(self, filename: str, columns: dict[str, Any]) -> Path:
        path = store.write_csv(self.out_dir / filename, columns)
        self.curves.append(filename)
        return path

    def figure_path(self, filename: str) -> Path:
        self.figures.append(filename)
        return self.out_dir / filename

    def log(self, message: str) -> None:
        if not self.quiet:
            from rich.console import Console

            Console(stderr=True).print(f"[bold]{self.name}[/bold]: {message}")

    def track(self, items: list[Any], label: str) -> Iterator[Any]:
        """Iterate ``items`` with a progress bar (rate and ETA) unless quiet."""
        if self.quiet:
            yield from items
            return
        from rich.markup import escape
        from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeRemainingColumn

        # the label is data (it may hold braces or brackets, e.g. a dict of parameters): it goes
        # in as the task's description, never into the column's format string or markup
        with Progress(
            TextColumn(f"[bold]{escape(self.name)}[/bold] {{task.description}}"), BarColumn(),
            MofNCompleteColumn(), TimeRemainingColumn(), transient=False,
        ) as bar:  # fmt: skip
            task = bar.add_task(escape(label), total=len(items))
            for it in items:
                yield it
                bar.advance(task)


@dataclass(frozen=True)
class Reproduction:
    """A registered reproduction: ``study`` is a key of :data:`fuzzyrl.studies.STUDIES`,
    ``reference`` the sections and figures it reproduces."""

    name: str
    title: str
    study: str
    reference: str
    run: Callable[[ReproContext], Findings]
    #: about how long the quick budget takes (seconds, one core of a small machine): orders a
    #: pool of reproductions longest first when no earlier run says how long each took
    quick_seconds: float = 10.0


REPRODUCTIONS: dict[str, Reproduction] = {}


def reproduction(
    name: str, title: str, study: str, reference: str, quick_seconds: float = 10.0
) -> Callable[[Callable[[ReproContext], Findings]], Callable[[ReproContext], Findings]]:
    """Register ``run(ctx) -> Findings`` under ``name``; ``study`` is the key of the study it
    reproduces (an unknown key is refused); ``quick_seconds`` see :class:`Reproduction`."""
    get_study(study)

    def deco(fn: Callable[[ReproContext], Findings]) -> Callable[[ReproContext], Findings]:
        REPRODUCTIONS[name] = Reproduction(name, title, study, reference, fn, float(quick_seconds))
        return fn

    return deco


def registered(name: str) -> Reproduction:
    """The reproduction registered under ``name`` (the package's import registers them all)."""
    if name not in REPRODUCTIONS:
        raise ConfigError(f"unknown reproduction {name!r}; available: {', '.join(sorted(REPRODUCTIONS))}")
    return REPRODUCTIONS[name]


def run_registered(
    name: str, out_root: str | Path = "runs", full: bool = False, quiet: bool = False,
    resume: bool = False, executor: Any = None,
) -> dict[str, Any]:
    """Run one registered reproduction and write ``out_root/NAME/results.json``; returns its
    content (:func:`fuzzyrl.reproductions.run_reproduction` registers them first).  Its units
    run on ``executor`` (None: in this process); ``resume`` reuses the stored ones.  The run
    folder is locked for the run (:class:`~fuzzyrl.experiments.lock.RunLock`)."""
    from fuzzyrl.experiments.lock import RunLock

    rep = registered(name)
    study = get_study(rep.study)
    out_dir = Path(out_root) / name
    with RunLock(out_dir):
        # without resume every unit runs (and overwrites its stored result: same key, same numbers)
        book = UnitBook(name, out_dir, "full" if full else "quick", resume, executor)
        ctx = ReproContext(name, out_dir, full=full, quiet=quiet, book=book)
        start = time.perf_counter()
        findings = rep.run(ctx)
        elapsed = time.perf_counter() - start
        if not quiet and book.keys:
            ctx.log(f"{len(book.keys)} units: {book.reused} reused, {book.ran} run")
        return _write_results(rep, study, ctx, findings, elapsed)


def _write_results(rep: Reproduction, study: Any, ctx: ReproContext, findings: Findings,
                   elapsed: float) -> dict[str, Any]:  # fmt: skip
    name, full, out_dir = rep.name, ctx.full, ctx.out_dir
    from fuzzyrl import __version__

    reserved = {"reproduction", "paper_vs_fuzzyrl"}
    clash = reserved & set(findings.metrics)
    if clash:
        raise ConfigError(f"reproduction {name!r} uses reserved metric names {sorted(clash)}")
    unjudged = [c.quantity for c in findings.comparisons if c.kind == "claim" and c.verdict is None]
    if unjudged:  # a claim names its test, n and margin: an outcome from a bare bool would not
        raise ConfigError(f"reproduction {name!r}: claim rows without a verdict: {unjudged}")
    result: dict[str, Any] = {
        **findings.metrics,
        "reproduction": {
            "name": rep.name,
            "title": rep.title,
            "study": study.key,
            "citation": study.citation,
            "reference": rep.reference,
            "budget": "full" if full else "quick",
            "fuzzyrl_version": __version__,
            "elapsed_seconds": round(elapsed, 3),
            "figures": ctx.figures,
            "curves": ctx.curves,
            "notes": findings.notes,
        },
        "paper_vs_fuzzyrl": [c.to_json() for c in findings.comparisons],
    }
    store.write_json(out_dir / "results.json", result, non_finite="encode")  # censored times: "inf"
    return result


def seeds_for(n: int, base: int = 0) -> list[int]:
    """``n`` run seeds ``base, base+1, …`` (each run's generators derive from its seed)."""
    return list(range(base, base + n))


def stack_curves(curves: list[list[float]] | list[np.ndarray], length: int | None = None) -> np.ndarray:
    """Runs × points array from per-run curves, cut to the shortest (or ``length``)."""
    n = min(len(c) for c in curves) if length is None else length
    return np.asarray([np.asarray(c[:n], dtype=np.float64) for c in curves])
