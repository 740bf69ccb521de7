"""FCL read from other tools means what IEC 61131-7 says: AND/OR go pair-wise (De Morgan), a
RANGE declared in VAR_INPUT is honoured, unsupported constructs are named, and errors from
a file name it as ``path:line:column``."""

from __future__ import annotations

from pathlib import Path

import pytest

from fuzzyrl.fuzzy import FCLSyntaxError, infer, read_fcl

OUTPUT = """DEFUZZIFY y
    TERM one := 1;
    METHOD : COGS;
    RANGE := (0 .. 1);
END_DEFUZZIFY
"""

BLOCK = """FUNCTION_BLOCK t
VAR_INPUT
    a : REAL;
    b : REAL;
END_VAR
VAR_OUTPUT
    y : REAL;
END_VAR
FUZZIFY a
    TERM hi := (0, 0) (1, 1);
END_FUZZIFY
FUZZIFY b
    TERM hi := (0, 0) (1, 1);
END_FUZZIFY
{output}RULEBLOCK r
{ops}
    RULE 1 : IF a IS hi OR b IS hi THEN y IS one;
    RULE 2 : IF a IS hi AND b IS hi THEN y IS one;
END_RULEBLOCK
END_FUNCTION_BLOCK
""".replace("{output}", OUTPUT)


@pytest.mark.parametrize(
    "ops,and_method,or_method",
    [
        ("    AND : PROD;", "prod", "asum"),
        ("    AND : BDIF;", "bdif", "bsum"),
        ("    AND : MIN;", "min", "max"),
        ("    OR : ASUM;", "prod", "asum"),
        ("    OR : BSUM;", "bdif", "bsum"),
        ("    AND : PROD;\n    OR : MAX;", "prod", "max"),  # both given: as written
        ("", "min", "max"),
    ],
)
def test_an_and_algorithm_alone_implies_its_de_morgan_partner(ops, and_method, or_method) -> None:
    """Before: ``AND : PROD;`` alone kept OR = MAX."""
    system = read_fcl(BLOCK.format(ops=ops))
    assert (system.and_method, system.or_method) == (and_method, or_method)


def test_the_partner_is_what_inference_uses() -> None:
    """By hand: rule 1 ``a OR b`` fires ``0.5 + 0.4 − 0.2 = 0.7`` (probabilistic sum), rule 2
    ``a IS lo`` fires 0.5; COGS over singletons 1 and 0 gives 0.7 / 1.2 (MAX would give 0.5)."""
    text = BLOCK.format(ops="    AND : PROD;")
    text = text.replace("    TERM hi := (0, 0) (1, 1);\nEND_FUZZIFY\nFUZZIFY b",
                        "    TERM hi := (0, 0) (1, 1);\n    TERM lo := (0, 1) (1, 0);\nEND_FUZZIFY\nFUZZIFY b")
    text = text.replace("    TERM one := 1;", "    TERM one := 1;\n    TERM zero := 0;")
    text = text.replace("RULE 2 : IF a IS hi AND b IS hi THEN y IS one;", "RULE 2 : IF a IS lo THEN y IS zero;")
    system = read_fcl(text)
    assert infer(system, {"a": 0.5, "b": 0.4})["y"] == pytest.approx(0.7 / 1.2)
    explicit = read_fcl(text.replace("    AND : PROD;", "    AND : PROD;\n    OR : MAX;"))
    assert infer(explicit, {"a": 0.5, "b": 0.4})["y"] == pytest.approx(0.5)


RANGED = """FUNCTION_BLOCK t
VAR_INPUT
    x : REAL RANGE := (0 .. 10);
END_VAR
VAR_OUTPUT
    y : REAL;
END_VAR
FUZZIFY x
    TERM lo := (2, 1) (4, 0);
    TERM hi := (3, 0) (5, 1);
{fuzzify_range}END_FUZZIFY
{output}RULEBLOCK r
    RULE 1 : IF x IS hi THEN y IS one;
END_RULEBLOCK
END_FUNCTION_BLOCK
""".replace("{output}", OUTPUT)


def test_a_range_declared_in_var_input_is_honoured() -> None:
    """Before: ``x : REAL RANGE := (0 .. 10);`` was read and ignored (the range became 2..5)."""
    x = read_fcl(RANGED.format(fuzzify_range="")).inputs[0]
    assert (x.low, x.high) == (0.0, 10.0)
    same = read_fcl(RANGED.format(fuzzify_range="    RANGE := (0 .. 10);\n")).inputs[0]
    assert (same.low, same.high) == (0.0, 10.0)


def test_two_different_ranges_for_one_variable_are_refused() -> None:
    with pytest.raises(FCLSyntaxError, match=r"'x' has RANGE \(0.0, 10.0\) where it is declared and \(0.0, 8.0\)"):
        read_fcl(RANGED.format(fuzzify_range="    RANGE := (0 .. 8);\n"))


_A_TERM = "    TERM hi := (0, 0) (1, 1);\nEND_FUZZIFY\nFUZZIFY b"


@pytest.mark.parametrize(
    "old,new,match",
    [
        ("IF a IS hi OR", "IF a IS very hi OR", "hedges such as VERY are not supported"),
        ("THEN y IS one;\n    RULE 2", "THEN y IS somewhat one;\n    RULE 2", "hedges such as SOMEWHAT"),
        (_A_TERM, "    TERM hi := cosine 1 0.5;\nEND_FUZZIFY\nFUZZIFY b", "the cosine membership function is not"),
        (_A_TERM, "    TERM hi := dsigm 1 2 3 4;\nEND_FUZZIFY\nFUZZIFY b", "difference-of-sigmoids .* .dsigm. is not"),
        ("VAR_OUTPUT", "VAR\n    z : REAL;\nEND_VAR\nVAR_OUTPUT", "a VAR block .local variables. is not supported"),
        ("RULEBLOCK r", "OPTION\nEND_OPTION\nRULEBLOCK r", "an OPTION block is not supported"),
        ("    a : REAL;", "    a : INT;", "variable type 'INT' is not supported"),
    ],
)
def test_unsupported_constructs_are_named(old: str, new: str, match: str) -> None:
    """Before: a hedge read as "expected THEN", an unknown shape as "expected points ..."."""
    text = BLOCK.format(ops="")
    assert old in text
    with pytest.raises(FCLSyntaxError, match=match):
        read_fcl(text.replace(old, new, 1))


def test_errors_from_a_file_name_it_as_path_line_column(tmp_path: Path) -> None:
    path = tmp_path / "bad.fcl"
    path.write_text(BLOCK.format(ops="").replace("    b : REAL;", "    b REAL;"))
    with pytest.raises(FCLSyntaxError) as info:
        read_fcl(path)
    assert str(info.value).startswith(f"{path}:4:7: expected ':'")
    assert (info.value.line, info.value.column, info.value.source) == (4, 7, str(path))
    with pytest.raises(FCLSyntaxError, match=r"^line 4, column 7: "):  # text has no file to name
        read_fcl(BLOCK.format(ops="").replace("    b : REAL;", "    b REAL;"))
