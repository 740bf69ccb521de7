"""FCL as other tools write it: jFuzzyLogic puts ``ACCU`` inside ``DEFUZZIFY``; ``DEFAULT := NC``."""

from __future__ import annotations

import pytest

from fuzzyrl.fuzzy import FCLSyntaxError, MamdaniSystem, infer, read_fcl

JFUZZYLOGIC = """FUNCTION_BLOCK tipper
VAR_INPUT
    service : REAL;
END_VAR
VAR_OUTPUT
    tip : REAL;
END_VAR
FUZZIFY service
    TERM poor := (0, 1) (4, 0) ;
    TERM good := (1, 0) (4,1) (6,1) (9,0);
    RANGE := (0 .. 10);
END_FUZZIFY
DEFUZZIFY tip
    TERM cheap := (0,0) (5,1) (10,0);
    TERM generous := (5,0) (15,1) (20,0);
    METHOD : COG;
    ACCU : {accu};
    DEFAULT := NC;
    RANGE := (0 .. 30);
END_DEFUZZIFY
RULEBLOCK No1
    AND : MIN;
    ACT : MIN;
    {block_accu}
    RULE 1 : IF service IS poor THEN tip IS cheap;
    RULE 2 : IF service IS good THEN tip IS generous;
END_RULEBLOCK
END_FUNCTION_BLOCK
"""


def test_accu_inside_defuzzify_is_the_systems_aggregation() -> None:
    """Before: "expected TERM, METHOD, DEFAULT, RANGE or END_DEFUZZIFY, found 'ACCU'"."""
    s = read_fcl(JFUZZYLOGIC.format(accu="SUM", block_accu=""))
    assert isinstance(s, MamdaniSystem) and s.aggregation == "sum"
    assert s.outputs[0].default == 15.0  # DEFAULT := NC: the range's midpoint
    s_max = read_fcl(JFUZZYLOGIC.format(accu="MAX", block_accu=""))
    assert s_max.aggregation == "max"
    both = {"service": 2.5}  # both rules fire: SUM and MAX give different centroids
    assert infer(s, both)["tip"] != pytest.approx(infer(s_max, both)["tip"], abs=1e-6)
    assert read_fcl(JFUZZYLOGIC.format(accu="SUM", block_accu="ACCU : SUM;")) == s


def test_accu_in_two_places_must_agree() -> None:
    with pytest.raises(FCLSyntaxError, match=r"line 13, column 1.*DEFUZZIFY tip: ACCU SUM disagrees with ACCU MAX"):
        read_fcl(JFUZZYLOGIC.format(accu="SUM", block_accu="ACCU : MAX;"))
    with pytest.raises(FCLSyntaxError, match=r"unknown ACCU method 'PROBOR'"):
        read_fcl(JFUZZYLOGIC.format(accu="PROBOR", block_accu=""))
