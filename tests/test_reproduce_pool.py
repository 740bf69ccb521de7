"""`fuzzyrl reproduce all` runs reproductions side by side in worker processes: the numbers are
those of a run in this process (each reproduction seeds its own generators)."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from fuzzyrl.cli.main import _longest_first, _reproduce_in_pool
from fuzzyrl.reproductions import run_reproduction


def _without_times(res: dict) -> dict:
    res = json.loads(json.dumps(res))
    res["reproduction"].pop("elapsed_seconds")
    return res


def test_pool_gives_the_numbers_of_a_run_in_this_process(tmp_path: Path) -> None:
    names = ["verification", "maze"]
    alone = [run_reproduction(n, tmp_path / "alone", quiet=True) for n in names]
    args = argparse.Namespace(out=str(tmp_path / "pool"), full=False, quiet=True)
    pooled = _reproduce_in_pool(names, 2, args)
    assert [r["reproduction"]["name"] for r in pooled] == names  # in the order asked for
    assert [_without_times(r) for r in pooled] == [_without_times(r) for r in alone]
    written = json.loads((tmp_path / "pool" / "maze" / "results.json").read_text())
    assert _without_times(written) == _without_times(alone[1])


def test_longest_first_uses_the_last_run_times_else_the_declared_ones(tmp_path: Path) -> None:
    from fuzzyrl.reproductions import REPRODUCTIONS

    for name, seconds in (("cliff", 3.0), ("maze", 300.0)):
        (tmp_path / name).mkdir()
        (tmp_path / name / "results.json").write_text(json.dumps({"reproduction": {"elapsed_seconds": seconds}}))
    (tmp_path / "kick").mkdir()
    (tmp_path / "kick" / "results.json").write_text("{ damaged")
    names = ["cliff", "maze", "kick", "soccer", "verification"]
    declared = {n: REPRODUCTIONS[n].quick_seconds for n in ("kick", "soccer", "verification")}
    assert declared["soccer"] > declared["kick"] > declared["verification"] > 3.0
    assert _longest_first(names, tmp_path) == ["maze", "soccer", "kick", "verification", "cliff"]
    # full budgets: what never ran (or cannot be read) first, in the order given, then the runs
    assert _longest_first(names, tmp_path, full=True) == ["kick", "soccer", "verification", "maze", "cliff"]
