"""FCL reader and writer: builtins, round trips, error positions, fuzzing with hypothesis."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from fuzzyrl.errors import FuzzyRLError
from fuzzyrl.fuzzy import (
    CenterAverageSystem,
    FCLSyntaxError,
    LinguisticVariable,
    MamdaniSystem,
    Rule,
    SugenoSystem,
    Term,
    infer,
    list_builtin,
    load_builtin,
    read_fcl,
    write_fcl,
)
from fuzzyrl.fuzzy.rules import And, Is, Not, Or

TIPPER = """
(* the classic tipper, IEC 61131-7 style *)
FUNCTION_BLOCK tipper
VAR_INPUT
    service : REAL;
    food : REAL;
END_VAR
VAR_OUTPUT
    tip : REAL;
END_VAR
FUZZIFY service
    TERM poor := (0, 1) (4, 0);
    TERM good := (1, 0) (4, 1) (6, 1) (9, 0);
    TERM excellent := (6, 0) (9, 1);
    RANGE := (0 .. 10);
END_FUZZIFY
FUZZIFY food
    TERM rancid := trian 0 0 4;
    TERM delicious := trape 5 8 10 10;
END_FUZZIFY
DEFUZZIFY tip
    TERM cheap := trian 0 5 10;
    TERM average := trian 10 15 20;
    TERM generous := trian 20 25 30;
    METHOD : COG;
    DEFAULT := 0;
    RANGE := (0 .. 30);
END_DEFUZZIFY
RULEBLOCK No1
    AND : MIN;
    ACT : MIN;
    ACCU : MAX;
    RULE 1 : IF service IS poor OR food IS rancid THEN tip IS cheap;
    RULE 2 : IF service IS good THEN tip IS average;
    RULE 3 : IF service IS excellent AND food IS delicious THEN tip IS generous WITH 0.8;
END_RULEBLOCK
END_FUNCTION_BLOCK
"""


def test_builtins_load_round_trip_and_evaluate() -> None:
    assert list_builtin() == ["kick_reward", "kick_reward_hand", "kick_reward_outcome", "robot_goal_seeking",
                              "robot_obstacle_avoidance", "robot_wall_following"]
    for name in list_builtin():
        s = load_builtin(name)
        assert read_fcl(write_fcl(s)) == s
        x = {v.name: 0.5 * (v.low + v.high) for v in s.inputs}
        out = infer(s, x)
        assert set(out) == set(s.output_names) and all(np.isfinite(list(out.values())))
    assert isinstance(load_builtin("kick_reward"), CenterAverageSystem)
    e_ang = load_builtin("robot_goal_seeking").variable("E_ang")
    assert e_ang.term_names == ("NB", "NS", "Z", "PS", "PB")
    assert e_ang.low == pytest.approx(-np.pi) and e_ang.high == pytest.approx(np.pi)
    wf = load_builtin("robot_wall_following")
    near_ahead = infer(wf, {"d_front": 0.1, "d_right": 0.1, "d_left": 1.9})
    assert near_ahead["steering"] > 0 and near_ahead["velocity"] == 0.0
    kick = load_builtin("kick_reward")
    good = infer(kick, {"distance": 3.0, "angle": 0.0})["reward"]
    bad = infer(kick, {"distance": 1.085, "angle": 180.0})["reward"]
    assert good == pytest.approx(1.0) and bad == pytest.approx(-1.0)
    outcome = load_builtin("kick_reward_outcome")
    good = infer(outcome, {"distance": 0.1, "speed_error": 0.0, "direction_error": 0.0})["reward"]
    bad = infer(outcome, {"distance": 1.0, "speed_error": 3.0, "direction_error": 180.0})["reward"]
    assert good == pytest.approx(1.0) and bad == pytest.approx(-1.0)
    with pytest.raises(FuzzyRLError, match="no builtin rule base 'nope'"):
        load_builtin("nope")


def test_reads_standard_text_and_path(tmp_path: Path) -> None:
    s = read_fcl(TIPPER)
    assert isinstance(s, MamdaniSystem)
    assert s.variable("food").low == 0 and s.variable("food").high == 10  # from the terms
    assert str(s.rules[2]) == ("IF service IS excellent AND food IS delicious "
                               "THEN tip IS generous WITH 0.8")
    f = tmp_path / "tipper.fcl"
    f.write_text(TIPPER)
    assert read_fcl(f) == s and read_fcl(str(f)) == s
    assert read_fcl(write_fcl(s)) == s
    two = read_fcl(TIPPER + TIPPER.replace("tipper", "tipper2"))
    assert isinstance(two, dict) and set(two) == {"tipper", "tipper2"}
    assert read_fcl(write_fcl(two)) == two
    with pytest.raises(FCLSyntaxError, match="cannot read"):
        read_fcl(tmp_path / "missing.fcl")


@pytest.mark.parametrize("old,new,line,expected", [
    ("RANGE := (0 .. 10);", "RANGE := (10 .. 0);", 15, "min < max"),
    ("IF service IS good", "IF servic IS good", 34, "one of service, food"),
    ("tip IS average", "tip IS medium", 34, "one of cheap, average, generous"),
    ("FUZZIFY food", "FUZZIFY drink", 17, "declared in VAR_INPUT"),
    ("METHOD : COG;", "METHOD : XYZ;", 25, "COG, COGS"),
    ("TERM rancid := trian 0 0 4;", "TERM rancid := trian 0 4;", 18, "parameter 3 of trian"),
    ("TERM rancid := trian 0 0 4;", "TERM rancid := trian 4 0 1;", 18, "valid term parameters"),
    ("END_FUZZIFY\nDEFUZZIFY", "DEFUZZIFY", 20, "TERM, RANGE or END_FUZZIFY"),
    ("WITH 0.8", "WITH 1.8", 35, "a weight in [0, 1]"),
    ("VAR_OUTPUT", "VAR_OUTPUTS", 8, "VAR_INPUT, VAR_OUTPUT"),
])
def test_errors_name_line_and_expectation(old: str, new: str, line: int, expected: str) -> None:
    assert old in TIPPER
    with pytest.raises(FCLSyntaxError) as info:
        read_fcl(TIPPER.replace(old, new, 1))
    assert info.value.line == line
    assert expected in info.value.expected
    assert info.value.column >= 1
    assert f"line {line}, column" in str(info.value)


# --------------------------------------------------------------------- generated systems

num = st.floats(-50, 50, allow_nan=False).map(lambda v: float(v))


@st.composite
def fuzzy_terms(draw: st.DrawFn, k: int) -> tuple[Term, ...]:
    out = []
    for j in range(k):
        shape = draw(st.sampled_from(["triangle", "trapezoid", "gaussian", "bell", "sigmoid",
                                      "points"]))
        if shape in ("triangle", "trapezoid"):
            n = 3 if shape == "triangle" else 4
            p = tuple(sorted(draw(st.lists(num, min_size=n, max_size=n))))
        elif shape == "gaussian":
            p = (draw(num), draw(st.floats(0.1, 10)))
        elif shape == "bell":
            p = (draw(st.floats(0.1, 10)), draw(st.floats(0.5, 4)), draw(num))
        elif shape == "sigmoid":
            p = (draw(num), draw(st.floats(-5, 5)))
        else:
            xs = sorted(draw(st.lists(num, min_size=1, max_size=4)))
            p = tuple(v for x in xs for v in (x, draw(st.floats(0, 1))))
        out.append(Term(f"t{j}", shape, p))
    return tuple(out)


@st.composite
def systems(draw: st.DrawFn):
    kind = draw(st.sampled_from(["mamdani", "sugeno", "ca"]))
    n_in = draw(st.integers(1, 3))
    inputs = []
    for i in range(n_in):
        lo = draw(st.floats(-100, 99))
        inputs.append(LinguisticVariable(f"in{i}", lo, lo + draw(st.floats(0.5, 100)),
                                         draw(fuzzy_terms(draw(st.integers(1, 3))))))
    outputs = []
    for o in range(draw(st.integers(1, 2))):
        lo = draw(st.floats(-100, 99))
        k = draw(st.integers(1, 3))
        if kind == "sugeno":
            terms = tuple(
                Term(f"c{j}", "singleton", (draw(num),)) if draw(st.booleans())
                else Term(f"c{j}", "linear", tuple(draw(num) for _ in range(n_in + 1)))
                for j in range(k))
        else:
            terms = draw(fuzzy_terms(k))
        outputs.append(LinguisticVariable(f"out{o}", lo, lo + draw(st.floats(0.5, 100)), terms,
                                          draw(st.one_of(st.none(), num))))

    def prop() -> Is:
        v = draw(st.sampled_from(inputs))
        return Is(v.name, draw(st.sampled_from(v.term_names)))

    rules = []
    for _ in range(draw(st.integers(0, 4))):
        e = prop()
        for _ in range(draw(st.integers(0, 2))):
            op = draw(st.sampled_from([And, Or, Not]))
            e = Not(e) if op is Not else op(e, prop())
        ov = draw(st.sampled_from(outputs))
        rules.append(Rule(e, ((ov.name, draw(st.sampled_from(ov.term_names))),),
                          draw(st.one_of(st.just(1.0), st.floats(0, 1)))))
    common = {"inputs": tuple(inputs), "outputs": tuple(outputs), "rules": tuple(rules),
              "name": "gen", "and_method": draw(st.sampled_from(["min", "prod", "bdif"])),
              "or_method": draw(st.sampled_from(["max", "asum", "bsum"]))}
    if kind == "sugeno":
        return SugenoSystem(**common, aggregation=draw(st.sampled_from(["sum", "max"])))
    if kind == "ca":
        return CenterAverageSystem(**common)
    return MamdaniSystem(
        **common, implication=draw(st.sampled_from(["min", "prod"])),
        aggregation=draw(st.sampled_from(["max", "sum", "bsum", "nsum"])),
        defuzzification=draw(st.sampled_from(["centroid", "bisector", "mom", "som", "lom"])),
        resolution=draw(st.sampled_from([201, 11, 57])))


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(systems())
def test_write_read_round_trip(system) -> None:
    text = write_fcl(system)
    assert read_fcl(text) == system


_snippets = ["FUNCTION_BLOCK", "END_VAR", ";", ":=", "(", ")", "..", "TERM", "RULE", "IF",
             "THEN", "IS", "AND", "NOT", "x", "1.5", "-3", ",", "METHOD : COGS;", "RANGE", "\n",
             "(*", "*)", "END_FUNCTION_BLOCK", "DEFUZZIFY tip", "WITH 2", "$", "1e999"]


@st.composite
def mutated(draw: st.DrawFn) -> str:
    text = draw(st.sampled_from([TIPPER, write_fcl(load_builtin("robot_goal_seeking")),
                                 write_fcl(load_builtin("kick_reward"))]))
    for _ in range(draw(st.integers(1, 4))):
        i = draw(st.integers(0, len(text)))
        j = min(len(text), i + draw(st.integers(0, 30)))
        op = draw(st.sampled_from(["delete", "insert", "replace", "truncate"]))
        if op == "truncate":
            text = text[:i]
        elif op == "delete":
            text = text[:i] + text[j:]
        else:
            ins = draw(st.one_of(st.sampled_from(_snippets), st.text(max_size=5)))
            text = text[:i] + ins + (text[j:] if op == "replace" else text[i:])
    return text


@settings(max_examples=400, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(mutated())
def test_mutated_files_only_raise_fcl_syntax_error(text: str) -> None:
    try:
        result = read_fcl(text)
    except FCLSyntaxError as exc:
        assert exc.line >= 1 and exc.column >= 1
        return
    assert result is not None


@settings(max_examples=200, deadline=None)
@given(st.text(max_size=200))
def test_garbage_only_raises_fcl_syntax_error(text: str) -> None:
    with pytest.raises(FCLSyntaxError):
        read_fcl("FUNCTION_BLOCK " + text)


def test_deeply_nested_rule_is_a_syntax_error_not_a_crash() -> None:
    deep = "(" * 5000 + "service IS poor" + ")" * 5000
    with pytest.raises(FCLSyntaxError, match="nested too deeply"):
        read_fcl(TIPPER.replace("service IS poor OR food IS rancid", deep))
