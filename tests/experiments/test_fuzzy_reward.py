"""A reinforcement function from an FCL file, resolved lazily (fuzzyrl.fuzzy / fuzzyrl.rewards)."""

from __future__ import annotations

import importlib.util
import json

import pytest

from fuzzyrl.cli.experiments import main
from fuzzyrl.experiments.config import load_config
from fuzzyrl.experiments.expressions import compile_expression

from .conftest import config_text

FCL = """
FUNCTION_BLOCK cliff_reward
VAR_INPUT
    column : REAL;
END_VAR
VAR_OUTPUT
    reward : REAL;
END_VAR
FUZZIFY column
    RANGE := (0 .. 11);
    TERM near := (0, 1) (11, 0);
    TERM far := (0, 0) (11, 1);
END_FUZZIFY
DEFUZZIFY reward
    RANGE := (-1 .. 1);
    TERM bad := (-1, 1) (0, 0);
    TERM good := (0, 0) (1, 1);
    METHOD : COG;
    DEFAULT := 0;
END_DEFUZZIFY
RULEBLOCK rules
    AND : MIN;
    ACT : MIN;
    ACCU : MAX;
    RULE 1 : IF column IS near THEN reward IS bad;
    RULE 2 : IF column IS far THEN reward IS good;
END_RULEBLOCK
END_FUNCTION_BLOCK
"""

EXTRA = """
[reward]
kind = "fuzzy"
fcl = "cliff.fcl"
inputs = {column = "obs % 12"}
mode = "add"
weight = 0.5
"""


def test_expressions_are_safe_and_evaluate():
    assert compile_expression("abs(obs[0] - obs[1]) / 2")([1.0, 5.0], None) == 2.0
    assert compile_expression("info['d'] * 3")(None, {"d": 2}) == 6
    for bad in ("__import__('os')", "obs.__class__", "open('x')", "lambda: 1", "x + 1"):
        with pytest.raises(Exception, match="not allowed|unknown|only abs"):
            compile_expression(bad)


def test_fuzzy_reward_config_resolves_the_fcl_path(write_config, tmp_path):
    (tmp_path / "cliff.fcl").write_text(FCL)
    if (
        importlib.util.find_spec("fuzzyrl.rewards") is None
        or importlib.util.find_spec("fuzzyrl.fuzzy") is None
    ):
        pytest.skip(
            "fuzzyrl.fuzzy / fuzzyrl.rewards are not in this tree yet "
            "(built in parallel; works after merge)"
        )
    cfg = load_config(write_config(config_text(seeds="[0]", steps=1000, every=500, extra=EXTRA)))
    assert cfg.reward.fcl == str((tmp_path / "cliff.fcl").resolve())
    out = tmp_path / "out"
    assert (
        main(["run", str(tmp_path / "exp.toml"), "--out", str(out), "--quiet", "--workers", "1"])
        == 0
    )
    summary = json.loads((out / "t" / "seed-0" / "summary.json").read_text())
    assert summary["timesteps"] == 1000
