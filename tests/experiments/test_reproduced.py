"""``fuzzyrl results`` lists what ``fuzzyrl reproduce`` wrote beside the experiment runs."""

from __future__ import annotations

import json

import pytest

from fuzzyrl.cli.experiments import main
from fuzzyrl.errors import ConfigError
from fuzzyrl.experiments.reproduced import find_reproductions
from fuzzyrl.reproductions import verdicts
from fuzzyrl.reproductions.base import REPRODUCTIONS, Comparison, Findings, reproduction, run_registered

from .conftest import config_text


def _tiny(ctx):
    return Findings(
        {"x": 1.0},
        [
            Comparison("a claim that holds", 1, 1, verdict=verdicts.proportion(30, 30, 0.5)),
            Comparison("a claim that fails", 1, 2, verdict=verdicts.proportion(0, 30, 0.5)),
            Comparison("a claim left open", 1, None, verdict=verdicts.proportion(15, 30, 0.5)),
            Comparison("by construction", 0, 0, agrees=True, kind="sanity"),
            Comparison("a behaviour", "-", "-", kind="demo"),
        ],
    )


def test_results_lists_reproductions_beside_runs(tmp_path, capsys, monkeypatch):
    root = tmp_path / "runs"
    exp = tmp_path / "t.toml"
    exp.write_text(config_text(name="cliff-t", seeds="[0]", steps=500, every=500))
    assert main(["run", str(exp), "--out", str(root), "--quiet", "--workers", "1"]) == 0
    reproduction("tiny-test", "A tiny reproduction", "rl_survey", "§0")(_tiny)
    try:
        run_registered("tiny-test", root, quiet=True)  # the writer `fuzzyrl reproduce` uses
    finally:
        REPRODUCTIONS.pop("tiny-test")
    (root / "broken").mkdir()
    (root / "broken" / "results.json").write_text("{not json")  # not listed, no crash
    found = find_reproductions(root)
    assert [r.id for r in found] == ["tiny-test"]
    counts = found[0].outcomes()
    assert (counts["agrees"], counts["disagrees"], counts["inconclusive"]) == (1, 1, 1)
    assert (counts["sanity"], counts["demo"]) == (1, 1)
    monkeypatch.setenv("COLUMNS", "250")
    assert main(["results", "--root", str(root)]) == 0
    out = capsys.readouterr().out
    assert "cliff-t" in out and "complete" in out  # the experiment run
    line = next(ln for ln in out.splitlines() if "tiny-test" in ln)
    cells = [c.strip() for c in line.strip("│ ").split("│")]
    assert cells[:9] == ["tiny-test", "A tiny reproduction", "rl_survey", "quick", "–", "1", "1", "1",
                         "1 demo, 1 sanity"]  # fmt: skip
    assert json.loads((root / "tiny-test" / "results.json").read_text())["reproduction"]["name"] == "tiny-test"


def test_a_claim_without_a_verdict_is_refused(tmp_path):
    def bare(ctx):
        return Findings({"x": 1.0}, [Comparison("a bare bool", 1, 1, agrees=True)])

    reproduction("bare-test", "A claim judged by a bare bool", "rl_survey", "§0")(bare)
    try:
        with pytest.raises(ConfigError, match="claim rows without a verdict: \\['a bare bool'\\]"):
            run_registered("bare-test", tmp_path, quiet=True)
    finally:
        REPRODUCTIONS.pop("bare-test")
    assert not (tmp_path / "bare-test" / "results.json").exists()


def _with_units(ctx):
    from fuzzyrl.reproductions.gridworld import r_learning_unit
    from fuzzyrl.reproductions.units import Unit

    out = ctx.run_units([Unit(r_learning_unit, {"seed": s, "steps": 1000}) for s in range(3)])
    return Findings({"rho": [r["rho"] for r in out]}, [Comparison("a behaviour", "-", "-", kind="demo")])


def test_results_lists_a_reproduction_s_units_done_also_before_it_finished(tmp_path, capsys, monkeypatch):
    from fuzzyrl.reproductions.units import UNITS

    root = tmp_path / "runs"
    reproduction("units-test", "Units", "rl_survey", "§0")(_with_units)
    try:
        run_registered("units-test", root, quiet=True)
    finally:
        REPRODUCTIONS.pop("units-test")
    assert [(r.id, r.units) for r in find_reproductions(root)] == [("units-test", (3, 3))]
    # as a run killed after two units: no results.json yet, one unit missing
    (root / "units-test" / "results.json").unlink()
    next((root / "units-test" / UNITS).glob("*.json")).unlink()
    monkeypatch.setenv("COLUMNS", "250")
    assert main(["results", "--root", str(root)]) == 0
    line = next(ln for ln in capsys.readouterr().out.splitlines() if "units-test" in ln)
    cells = [c.strip() for c in line.strip("│ ").split("│")]
    assert cells[:6] == ["units-test", "units-test", "?", "quick", "2/3", "0"]
