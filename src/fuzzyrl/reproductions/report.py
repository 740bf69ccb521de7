"""The report: every reproduction's figures beside the papers' numbers.

:func:`write_report` writes ``OUT/report/index.html``: one section per study (the ``"study"``
key of each results.json's ``"reproduction"`` meta, from :data:`fuzzyrl.studies.STUDIES`),
inside it one subsection per reproduction with its figures (referenced relative, from
``OUT/NAME/``), its "paper vs fuzzyrl" table and its metrics.  :func:`write_results_md`
writes the same content as Markdown (``docs/RESULTS.md``).  :func:`reproduce_all` runs the
reproductions and writes both.
"""

from __future__ import annotations

import html
import os
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from fuzzyrl.persistence import store
from fuzzyrl.studies import STUDIES

_RESERVED = ("reproduction", "paper_vs_fuzzyrl")


def _meta(result: dict[str, Any]) -> dict[str, Any]:
    meta = result.get("reproduction")
    return meta if isinstance(meta, dict) else {}


def study_key(result: dict[str, Any]) -> str:
    """The study a results.json belongs to: its ``"study"`` key."""
    key = _meta(result).get("study")
    return key if isinstance(key, str) and key else "unknown study"


def study_heading(key: str) -> str:
    """The citation of a study key (the key itself when unknown)."""
    study = STUDIES.get(key)
    return study.citation if study is not None else key


def _study_order(key: str) -> tuple[int, str]:
    """Registered studies in their registry's order, unknown keys after them by name."""
    keys = list(STUDIES)
    return (keys.index(key), "") if key in STUDIES else (len(keys), key)


def group_by_study(results: Sequence[dict[str, Any]]) -> list[tuple[str, list[dict[str, Any]]]]:
    """``[(study key, [results…])]`` in the registry's order of studies, then by name."""
    groups: dict[str, list[dict[str, Any]]] = {}
    for r in results:
        groups.setdefault(study_key(r), []).append(r)
    order = sorted(groups, key=_study_order)
    return [(k, sorted(groups[k], key=lambda r: str(_meta(r).get("name", "")))) for k in order]


def row_outcome(row: dict[str, Any]) -> str:
    """A row's outcome: ``agrees``, ``disagrees`` or ``inconclusive`` (its ``"outcome"``; for
    rows written before outcomes existed, read from ``"agrees"``), ``""`` without a verdict."""
    outcome = row.get("outcome")
    if outcome in ("agrees", "disagrees", "inconclusive"):
        return str(outcome)
    agrees = row.get("agrees")
    return "agrees" if agrees is True else "disagrees" if agrees is False else ""


def _verdict(row: dict[str, Any]) -> str:
    return row_outcome(row) or "–"


_CSS_CLASS = {"agrees": "yes", "disagrees": "no", "inconclusive": "open"}
#: the verdict's columns of a row, after quantity, paper, fuzzyrl
_TEST_FIELDS = ("test", "n", "margin", "estimate")


def _value(v: Any) -> str:
    if isinstance(v, float):
        return f"{v:.4g}"
    if isinstance(v, list | tuple):
        return ", ".join(_value(x) for x in v)
    return "–" if v is None else str(v)


def metrics_of(result: dict[str, Any]) -> dict[str, Any]:
    """The top-level metrics of a results.json (everything but the reserved keys)."""
    return {k: v for k, v in result.items() if k not in _RESERVED}


def row_kind(row: dict[str, Any]) -> str:
    """A comparison row's kind (``claim`` for rows written before kinds existed)."""
    return str(row.get("kind", "claim"))


def tally(results: Sequence[dict[str, Any]]) -> dict[str, int]:
    """How many *claim* rows agree, disagree or are inconclusive (``"open"``: rows without a
    verdict, written before verdicts existed); ``sanity`` and ``demo`` rows are counted apart
    (they hold by construction or only show a behaviour)."""
    out = {"agree": 0, "disagree": 0, "inconclusive": 0, "open": 0, "sanity": 0, "demo": 0}
    for r in results:
        for row in r.get("paper_vs_fuzzyrl", []):
            kind = row_kind(row)
            if kind != "claim":
                out[kind if kind in out else "demo"] += 1
                continue
            outcome = row_outcome(row)
            out[{"agrees": "agree", "disagrees": "disagree", "inconclusive": "inconclusive"}.get(outcome, "open")] += 1
    return out


def tally_text(t: dict[str, int]) -> str:
    """The three counts over claims, then the rows counted apart."""
    open_rows = f", {t['open']} without a verdict" if t.get("open") else ""
    return (
        f"claims of the papers: {t['agree']} agree, {t['disagree']} disagree, "
        f"{t['inconclusive']} inconclusive{open_rows}"
    )


def budgets_of(results: Sequence[dict[str, Any]]) -> str:
    """Which budgets the results used ("quick", "full", or both with their counts)."""
    counts: dict[str, int] = {}
    for r in results:
        b = str(_meta(r).get("budget", "?"))
        counts[b] = counts.get(b, 0) + 1
    if len(counts) == 1:
        return f"all at the {next(iter(counts))} budget"
    return ", ".join(f"{n} at the {b} budget" for b, n in sorted(counts.items()))


_CSS = """
body{font-family:system-ui,sans-serif;max-width:1100px;margin:2em auto;padding:0 1em;color:#222}
table{border-collapse:collapse;margin:.6em 0}
td,th{border:1px solid #ccc;padding:.25em .6em;text-align:left}
th{background:#f3f3f3}.yes{color:#176f2c}.no{color:#b00020}.open{color:#8a6d00}figure{display:inline-block;margin:.4em}
img{max-width:520px;border:1px solid #ddd}.meta{color:#666;font-size:.9em}code{background:#f6f6f6}
"""


def _html_section(r: dict[str, Any], report_dir: Path, out_root: Path) -> list[str]:
    e = html.escape
    m = _meta(r)
    name = str(m.get("name", "?"))
    out = [
        f'<section id="{e(name)}"><h3>{e(str(m.get("title", name)))} <code>{e(name)}</code></h3>'
    ]
    out.append(
        f'<p class="meta">{e(str(m.get("reference", "")))} · '
        f"budget {e(str(m.get('budget', '?')))} · "
        f"{e(str(m.get('elapsed_seconds', '?')))} s · "
        f"fuzzyrl {e(str(m.get('fuzzyrl_version', '?')))}</p>"
    )
    for fig in m.get("figures", []):
        rel = os.path.relpath(out_root / name / fig, report_dir)
        out.append(
            f'<figure><img src="{e(Path(rel).as_posix())}" alt="{e(fig)}">'
            f"<figcaption>{e(fig)}</figcaption></figure>"
        )
    rows = r.get("paper_vs_fuzzyrl", [])
    if rows:
        out.append(
            f"<table><caption>paper vs fuzzyrl, {e(str(m.get('budget', '?')))} budget</caption>"
            "<tr><th>quantity</th><th>paper</th><th>fuzzyrl</th><th>outcome</th><th>kind</th>"
            "<th>test</th><th>n</th><th>margin</th><th>estimate</th><th>note</th></tr>"
        )
        for row in rows:
            v = _verdict(row)
            tests = "".join(f"<td>{e(str(row.get(k, '')))}</td>" for k in _TEST_FIELDS)
            out.append(
                f"<tr><td>{e(str(row.get('quantity', '')))}</td>"
                f"<td>{e(_value(row.get('paper')))}</td>"
                f'<td>{e(_value(row.get("fuzzyrl")))}</td><td class="{_CSS_CLASS.get(v, "")}">{v}</td>'
                f"<td>{e(row_kind(row))}</td>{tests}<td>{e(str(row.get('note', '')))}</td></tr>"
            )
        out.append("</table>")
    metrics = metrics_of(r)
    if metrics:
        items = "".join(
            f"<tr><td><code>{e(k)}</code></td><td>{e(_value(v))}</td></tr>"
            for k, v in metrics.items()
        )
        out.append(f"<details><summary>metrics</summary><table>{items}</table></details>")
    if m.get("notes"):
        out.append(f"<p>{e(str(m['notes']))}</p>")
    out.append("</section>")
    return out


def write_report(results: list[dict[str, Any]], out_root: Path) -> Path:
    """Write ``out_root/report/index.html`` (see the module docstring); returns its path."""
    out_root = Path(out_root)
    report_dir = out_root / "report"
    t = tally(results)
    e = html.escape
    parts = [
        "<!doctype html><html><head><meta charset='utf-8'><title>fuzzyrl: paper vs fuzzyrl</title>",
        f"<style>{_CSS}</style></head><body><h1>fuzzyrl reproductions: paper vs fuzzyrl</h1>",
        f"<p class='meta'>{len(results)} reproduction(s), {e(budgets_of(results))}; {e(tally_text(t))}; "
        f"apart from these, {t['sanity']} sanity check(s) and {t['demo']} demonstration(s). "
        f"Generated {e(time.strftime('%Y-%m-%d %H:%M'))}.</p>",
    ]
    groups = group_by_study(results)
    parts.append(
        "<ul>"
        + "".join(f"<li><a href='#study-{e(k)}'>{e(study_heading(k))}</a></li>" for k, _ in groups)
        + "</ul>"
    )
    for key, rs in groups:
        parts.append(f"<h2 id='study-{e(key)}'>{e(study_heading(key))} <code>{e(key)}</code></h2>")
        for r in rs:
            parts += _html_section(r, report_dir, out_root)
    parts.append("</body></html>")
    return store.write_text(report_dir / "index.html", "\n".join(parts) + "\n")


def _md_cell(v: Any) -> str:
    return _value(v).replace("|", "\\|").replace("\n", " ")


def write_results_md(
    results: list[dict[str, Any]], path: Path, runs_root: Path | None = None, copy_figures: bool = False
) -> Path:
    """Write the Markdown twin of the report (``docs/RESULTS.md``).  With ``runs_root`` the
    figures are linked relative to ``path``; with ``copy_figures`` too they are first copied
    beside it (``figures/NAME/``), so a committed summary carries its own pictures;
    otherwise they are listed by name."""
    path = Path(path)
    t = tally(results)
    lines = [
        "# Results: paper vs fuzzyrl",
        "",
        "Generated by `fuzzyrl reproduce all` from each reproduction's `runs/NAME/results.json`; "
        "do not edit by hand.",
        "",
        f"{len(results)} reproduction(s), {budgets_of(results)}; {tally_text(t)}. Counted apart: "
        f"{t['sanity']} sanity check(s) (true by construction of our set-up) and "
        f"{t['demo']} demonstration(s).",
        "",
        "A claim *agrees* when its test shows it, *disagrees* when the test shows the opposite or "
        "the effect absent within the stated margin, and is *inconclusive* when neither is shown "
        "at the budget run (the note then says how many seeds would be needed). Each row names its "
        "test, the sample sizes (n) and the margin.",
        "",
    ]
    for key, rs in group_by_study(results):
        lines += [f"## {study_heading(key)} (`{key}`)", ""]
        for r in rs:
            m = _meta(r)
            name = str(m.get("name", "?"))
            lines += [f"### {m.get('title', name)} (`{name}`)", ""]
            lines += [
                f"{m.get('reference', '')} — budget {m.get('budget', '?')}, "
                f"{m.get('elapsed_seconds', '?')} s.",
                "",
            ]
            figs = m.get("figures", [])
            for fig in figs:
                if runs_root is not None and copy_figures:
                    src = Path(runs_root) / name / fig
                    store.write_bytes(path.parent / "figures" / name / fig, src.read_bytes())
                    lines.append(f"![{fig}](figures/{name}/{fig})")
                elif runs_root is not None:
                    rel = Path(
                        os.path.relpath(Path(runs_root) / name / fig, path.parent)
                    ).as_posix()
                    lines.append(f"![{fig}]({rel})")
                else:
                    lines.append(f"- figure `runs/{name}/{fig}`")
            if figs:
                lines.append("")
            rows = r.get("paper_vs_fuzzyrl", [])
            if rows:
                lines += [
                    f"Paper vs fuzzyrl ({m.get('budget', '?')} budget):",
                    "",
                    "| quantity | paper | fuzzyrl | outcome | kind | test | n | margin | estimate | note |",
                    "|---|---|---|---|---|---|---|---|---|---|",
                ]
                for row in rows:
                    cells = [
                        row.get("quantity"),
                        row.get("paper"),
                        row.get("fuzzyrl"),
                        _verdict(row),
                        row_kind(row),
                        *(row.get(k, "") for k in _TEST_FIELDS),
                        row.get("note", ""),
                    ]
                    lines.append("| " + " | ".join(_md_cell(c) for c in cells) + " |")
                lines.append("")
            if m.get("notes"):
                lines += [str(m["notes"]), ""]
    return store.write_text(path, "\n".join(lines))


def reproduce_all(
    names: Sequence[str] | None = None,
    out_root: str | Path = "runs",
    full: bool = False,
    quiet: bool = False,
    results_md: str | Path | None = None,
) -> Path:
    """Run the named (default: every registered) reproduction, then write the report (and
    ``results_md`` when given); returns the report's path."""
    import fuzzyrl.reproductions  # noqa: F401  (registers them)
    from fuzzyrl.reproductions import REPRODUCTIONS, get_reproduction, run_reproduction

    chosen = sorted(REPRODUCTIONS) if not names else [get_reproduction(n).name for n in names]
    results = [run_reproduction(n, out_root, full=full, quiet=quiet) for n in chosen]
    report = write_report(results, Path(out_root))
    if results_md is not None:
        write_results_md(results, Path(results_md), runs_root=Path(out_root))
    return report
