"""The report and RESULTS.md from reproductions' results.json documents."""

from __future__ import annotations

import html.parser
from pathlib import Path

import numpy as np

from fuzzyrl.experiments.plots import plot_curves
from fuzzyrl.reproductions.report import write_report, write_results_md


def _result(name: str, study: str, agrees: bool | None, figures: list[str]) -> dict:
    return {
        "sarsa_return": -17.5,
        "reproduction": {
            "name": name,
            "title": f"Title of {name}",
            "study": study,
            "reference": "Fig. 3",
            "budget": "quick",
            "fuzzyrl_version": "0.1.0",
            "elapsed_seconds": 1.5,
            "figures": figures,
            "curves": [],
            "notes": "a <note>",
        },
        "paper_vs_fuzzyrl": [
            {
                "quantity": "return | late",
                "paper": -17,
                "fuzzyrl": -17.5,
                "agrees": agrees,
                "note": "±1",
            },
        ],
    }


class _Collect(html.parser.HTMLParser):
    def __init__(self) -> None:
        super().__init__()
        self.imgs: list[str] = []
        self.h2: int = 0

    def handle_starttag(self, tag, attrs):
        if tag == "img":
            self.imgs.append(dict(attrs)["src"])
        self.h2 += tag == "h2"


def test_report_groups_by_source_and_links_figures(tmp_path: Path):
    runs = tmp_path / "runs"
    plot_curves({"x": np.ones((2, 5))}, runs / "cliff" / "curve.png")
    results = [
        _result("cliff", "costello2007", True, ["curve.png"]),
        _result("grid", "costello2007", False, []),
        _result("maze", "rl_survey", None, []),
    ]
    index = write_report(results, runs)
    assert index == runs / "report" / "index.html"
    text = index.read_text()
    parser = _Collect()
    parser.feed(text)
    assert parser.h2 == 2  # two studies
    assert parser.imgs == ["../cliff/curve.png"]
    assert (index.parent / parser.imgs[0]).resolve().is_file()
    assert "Costello" in text and "1 agree, 1 disagree, 0 inconclusive, 1 without a verdict" in text
    assert "all at the quick budget" in text and "paper vs fuzzyrl, quick budget" in text
    assert "a &lt;note&gt;" in text  # escaped
    md = write_results_md(results, tmp_path / "docs" / "RESULTS.md", runs_root=runs)
    body = md.read_text()
    assert body.count("\n## ") == 2 and "![curve.png](../runs/cliff/curve.png)" in body
    assert "return \\| late" in body and "| agrees |" in body and "| disagrees |" in body
    assert "Paper vs fuzzyrl (quick budget):" in body
    # headings cite the study; the project's internal document names never reach the reader
    assert "## Costello" in body and ".txt" not in body and ".txt" not in text


def test_tally_counts_claims_only_and_kinds_apart():
    from fuzzyrl.reproductions.report import tally

    r = _result("a", "s", True, [])
    r["paper_vs_fuzzyrl"] += [
        {"quantity": "q2", "paper": 1, "fuzzyrl": 1, "agrees": True, "note": "", "kind": "sanity"},
        {"quantity": "q3", "paper": 1, "fuzzyrl": 2, "agrees": False, "note": "", "kind": "claim"},
        {"quantity": "q4", "paper": 1, "fuzzyrl": 1, "agrees": None, "note": "", "kind": "demo"},
    ]
    assert tally([r]) == {"agree": 1, "disagree": 1, "inconclusive": 0, "open": 0, "sanity": 1, "demo": 1}


def test_rows_with_verdicts_show_their_test_and_count_three_outcomes(tmp_path: Path):
    from fuzzyrl.reproductions import verdicts
    from fuzzyrl.reproductions.base import Comparison
    from fuzzyrl.reproductions.report import tally

    r = _result("a", "s", None, [])
    r["reproduction"]["budget"] = "full"
    rows = [
        Comparison("faster", 1, 2, verdict=verdicts.direction([3, 4, 5, 6, 7], [0, 1, 0, 1, 0])),
        Comparison("similar", 1, 2, verdict=verdicts.equivalence([1.0, 1.2, 0.8], 1.0, 0.01)),
        Comparison("rate", 1, 2, verdict=verdicts.proportion(1, 30, 0.5), note="own note"),
        Comparison("built in", 1, 1, kind="sanity", verdict=verdicts.check(True, "identity")),
    ]
    r["paper_vs_fuzzyrl"] = [c.to_json() for c in rows]
    assert tally([r]) == {"agree": 1, "disagree": 1, "inconclusive": 1, "open": 0, "sanity": 1, "demo": 0}
    body = write_results_md([r], tmp_path / "RESULTS.md").read_text()
    assert "1 agree, 1 disagree, 1 inconclusive." in body and "all at the full budget" in body
    line = next(x for x in body.splitlines() if x.startswith("| faster "))
    assert "| agrees | claim | one-sided Mann–Whitney U" in line and "| 5 vs 5 seeds |" in line
    line = next(x for x in body.splitlines() if x.startswith("| similar "))
    assert "| inconclusive |" in line and "| ±0.01 |" in line and "ours − target" in line
    line = next(x for x in body.splitlines() if x.startswith("| rate "))
    assert "| disagrees |" in line and "own note; the rate is shown" in line
    html_text = write_report([r], tmp_path).read_text()
    assert "<th>margin</th>" in html_text and 'class="open">inconclusive' in html_text


def test_comparison_kind_is_checked():
    import pytest

    from fuzzyrl.errors import ConfigError
    from fuzzyrl.reproductions.base import Comparison

    assert Comparison("q", 1, 1, True).kind == "claim"
    with pytest.raises(ConfigError, match="kind 'proof'"):
        Comparison("q", 1, 1, True, kind="proof")  # type: ignore[arg-type]


def test_progress_labels_are_data_not_format_strings(tmp_path, capsys) -> None:  # type: ignore[no-untyped-def]
    # a label holding a dict's braces and markup brackets once crashed `reproduce gridworld`
    # (KeyError "'noise'") whenever the bars were shown, i.e. without --quiet
    from fuzzyrl.reproductions.base import ReproContext

    ctx = ReproContext("grid[1]", tmp_path, quiet=False)
    label = "runs of 1e+07 steps ({'noise': 0.3, 'restarts': True}) [bold]"
    assert list(ctx.track([1, 2, 3], label)) == [1, 2, 3]
    shown = "".join(capsys.readouterr())
    assert "{'noise': 0.3, 'restarts': True}" in shown and "[bold]" in shown and "grid[1]" in shown


def test_the_run_progress_bar_shows_a_label_with_braces(capsys) -> None:  # type: ignore[no-untyped-def]
    from fuzzyrl.experiments import experiment

    with experiment._Bar(10, "sweep {alpha}[0.5]", quiet=False) as bar:
        bar.advance("seed-0", 10)
    shown = "".join(capsys.readouterr())
    assert "sweep {alpha}[0.5]" in shown
