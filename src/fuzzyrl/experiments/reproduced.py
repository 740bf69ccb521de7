"""What ``fuzzyrl reproduce`` wrote, for ``fuzzyrl results``: every ``NAME/results.json``
under the results root (:func:`fuzzyrl.reproductions.base.run_reproduction` writes them),
listed beside the experiment runs with the study, the budget and the verdicts of its claims.

A results file is read as untrusted input: one that does not parse, or lacks the
``"reproduction"`` table and the ``"paper_vs_fuzzyrl"`` rows, is not listed.
"""

from __future__ import annotations

import collections
import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

RESULTS = "results.json"
MAX_BYTES = 16 * 2**20  # a larger results.json is not read


@dataclass
class Reproduced:
    """One reproduction's results as found on disk."""

    id: str
    path: Path
    meta: dict[str, Any]
    rows: list[dict[str, Any]]
    units: tuple[int, int] | None = None  # (stored, declared) units; None: no manifest

    def outcomes(self) -> collections.Counter[str]:
        """How many claims agree, disagree or are inconclusive; the other rows as ``kind``."""
        out: collections.Counter[str] = collections.Counter()
        for row in self.rows:
            kind = row.get("kind", "claim")
            outcome = row.get("outcome") or {True: "agrees", False: "disagrees", None: "inconclusive"}.get(
                row.get("agrees"), ""
            )  # a row written without a verdict: its "agrees"
            if kind == "claim":
                out[outcome if outcome in ("agrees", "disagrees", "inconclusive") else "no verdict"] += 1
            else:
                out[str(kind)] += 1
        return out


def _read(path: Path) -> Reproduced | None:
    try:
        if path.stat().st_size > MAX_BYTES:
            return None
        doc = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    if not isinstance(doc, dict):
        return None
    meta, rows = doc.get("reproduction"), doc.get("paper_vs_fuzzyrl")
    if not isinstance(meta, dict) or not isinstance(rows, list):
        return None
    return Reproduced("", path.parent, meta, [r for r in rows if isinstance(r, dict)])


def find_reproductions(root: str | Path) -> list[Reproduced]:
    """Every reproduction's results under ``root`` (a missing root: none), sorted by id; a
    folder with stored units and no results yet (a run stopped or still running) is listed
    too, with no rows."""
    from fuzzyrl.reproductions.units import MANIFEST, read_manifest, units_done

    base = Path(root)
    if not base.is_dir():
        return []
    found = []
    for path in sorted({*base.rglob(RESULTS), *(p.parent / RESULTS for p in base.rglob(MANIFEST))}):
        rep = _read(path) if path.is_file() else None
        manifest = read_manifest(path.parent)
        if rep is None and manifest is not None:  # no results yet: what the manifest says
            rep = Reproduced("", path.parent, {"name": manifest["reproduction"], "budget": manifest["budget"]}, [])
        if rep is not None:
            rep.id = path.parent.relative_to(base).as_posix()
            rep.units = units_done(path.parent)
            found.append(rep)
    return sorted(found, key=lambda r: r.id)


def _text(value: Any) -> str:
    return value if isinstance(value, str) else "?"


def reproductions_table(found: list[Reproduced]) -> Any:
    """A rich table: folder, reproduction, study, budget, claims' verdicts, other rows, time."""
    from rich.table import Table

    table = Table(title=f"{len(found)} reproduction(s) (fuzzyrl reproduce)")
    for col in ("folder", "reproduction", "study", "budget", "units done", "claims agree", "disagree",
                "inconclusive", "other rows", "seconds"):  # fmt: skip
        table.add_column(col, overflow="fold")
    for rep in found:
        n = rep.outcomes()
        other = ", ".join(f"{v} {k}" for k, v in sorted(n.items())
                          if k not in ("agrees", "disagrees", "inconclusive"))  # fmt: skip
        secs = rep.meta.get("elapsed_seconds")
        table.add_row(
            rep.id,
            _text(rep.meta.get("title", rep.meta.get("name"))),
            _text(rep.meta.get("study")),
            _text(rep.meta.get("budget")),
            "–" if rep.units is None else f"{rep.units[0]}/{rep.units[1]}",
            str(n["agrees"]),
            str(n["disagrees"]),
            str(n["inconclusive"]),
            other or "–",
            f"{secs:,.0f}" if isinstance(secs, int | float) and not isinstance(secs, bool) else "?",
        )
    return table
