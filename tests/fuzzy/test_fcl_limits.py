"""Sizes of fuzzy systems are bounded as products when the FCL file is read; FCL files are
read only if they are regular files of bounded size; an unclosed comment says where it opened.

Before: RESOLUTION × output terms was unbounded (30 terms at 10⁶ took 1.8 GB and 8 s per
call, 300 terms exhausted memory in ``run`` and in ``fuzzy show``); ``fuzzy show /dev/zero``
raised MemoryError and on a FIFO it hung; an unclosed ``(*`` read "unexpected character '*'".
"""

from __future__ import annotations

import os
import subprocess
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fuzzyrl.fuzzy import systems
from fuzzyrl.fuzzy.fcl import MAX_FCL_BYTES, FCLSyntaxError, parse_fcl, read_fcl
from fuzzyrl.fuzzy.variables import MAX_TERMS


def _mamdani(n_terms: int, resolution: int, n_inputs: int = 1) -> str:
    ins = "".join(f"    x{i} : REAL;\n" for i in range(n_inputs))
    fuzz = "".join(f"FUZZIFY x{i}\n    RANGE := (0 .. 1);\n    TERM lo := (0, 1) (1, 0);\nEND_FUZZIFY\n"
                   for i in range(n_inputs))
    terms = "".join(f"    TERM t{i} := ({i}, 0) ({i}.5, 1) ({i + 1}, 0);\n" for i in range(n_terms))
    rules = "".join(f"    RULE {i + 1} : IF x0 IS lo THEN y IS t{i};\n" for i in range(n_terms))
    return (f"FUNCTION_BLOCK big\nVAR_INPUT\n{ins}END_VAR\nVAR_OUTPUT\n    y : REAL;\nEND_VAR\n{fuzz}"
            f"DEFUZZIFY y\n    RANGE := (0 .. {n_terms + 1});\n{terms}    METHOD : COG;\n"
            f"    RESOLUTION := {resolution};\nEND_DEFUZZIFY\nRULEBLOCK rules\n{rules}END_RULEBLOCK\n"
            "END_FUNCTION_BLOCK\n")


@pytest.mark.parametrize("n_terms,resolution", [(300, 1_000_000), (30, 1_000_000), (3, 1_000_000)])
def test_resolution_times_output_terms_is_bounded(n_terms: int, resolution: int) -> None:
    text = _mamdani(n_terms, resolution)
    assert len(text) < 30_000
    with pytest.raises(FCLSyntaxError, match=f"resolution 1,000,000 × {n_terms} output terms .* "
                                             r"limit of 2,000,000 \(MAX_MAMDANI_SAMPLES\)"):
        parse_fcl(text)


def test_a_system_at_the_limits_is_accepted() -> None:
    s = parse_fcl(_mamdani(2, 1_000_000))
    assert isinstance(s, systems.MamdaniSystem) and s.resolution == 1_000_000
    many = parse_fcl(_mamdani(1000, 2_000))
    assert isinstance(many, systems.MamdaniSystem) and many.resolution == 2_000


def test_terms_per_variable_and_number_of_variables_are_bounded() -> None:
    with pytest.raises(FCLSyntaxError, match=f"more than the limit of {MAX_TERMS} \\(MAX_TERMS\\)"):
        parse_fcl(_mamdani(MAX_TERMS + 1, 2))
    with pytest.raises(FCLSyntaxError, match=r"65 variables, more than the limit of 64 \(MAX_VARIABLES\)"):
        parse_fcl(_mamdani(2, 11, n_inputs=64))


def test_rules_times_variables_is_bounded(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(systems, "MAX_RULE_CELLS", 100)
    with pytest.raises(FCLSyntaxError, match=r"60 rules × 2 variables = 120, more than the limit of 100 "
                                             r"\(MAX_RULE_CELLS\)"):
        parse_fcl(_mamdani(60, 11))
    assert parse_fcl(_mamdani(50, 11)) is not None


def _show(path: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> subprocess.CompletedProcess[str]:
    """``fuzzyrl fuzzy show PATH`` run in this process, as a finished process."""
    from fuzzyrl.cli import main

    capsys.readouterr()
    code = main(["fuzzy", "show", path, "--out", str(tmp_path / "o")])
    out = capsys.readouterr()
    return subprocess.CompletedProcess([path], code, out.out, out.err)


def _one_line(proc: subprocess.CompletedProcess[str], *needles: str) -> None:
    err = proc.stderr.strip()
    assert proc.returncode == 2 and len(err.splitlines()) == 1 and "Traceback" not in err, err
    for needle in needles:
        assert needle in err, err


def test_fuzzy_show_refuses_huge_systems_devices_fifos_and_big_files(tmp_path: Path, capsys) -> None:
    big = tmp_path / "big.fcl"
    big.write_text(_mamdani(300, 1_000_000))
    _one_line(_show(str(big), tmp_path, capsys), "MAX_MAMDANI_SAMPLES")
    _one_line(_show("/dev/zero", tmp_path, capsys), "not a regular file")
    fifo = tmp_path / "pipe.fcl"
    os.mkfifo(fifo)  # nobody writes: before, the reader waited forever
    _one_line(_show(str(fifo), tmp_path, capsys), "not a regular file")
    huge = tmp_path / "huge.fcl"
    huge.write_bytes(b" " * (MAX_FCL_BYTES + 1))
    _one_line(_show(str(huge), tmp_path, capsys), f"more than the limit of {MAX_FCL_BYTES:,}", "MAX_FCL_BYTES")
    wide = tmp_path / "wide.fcl"
    wide.write_text(_mamdani(2, 11).replace("RANGE := (0 .. 3);", "RANGE := (-1e308 .. 1e308);"))
    _one_line(_show(str(wide), tmp_path, capsys), "outside ±1e+100")
    assert not (tmp_path / "o").exists() or not list((tmp_path / "o").iterdir())


def test_read_fcl_refuses_a_folder(tmp_path: Path) -> None:
    (tmp_path / "d.fcl").mkdir()
    with pytest.raises(FCLSyntaxError, match="not a regular file"):
        read_fcl(tmp_path / "d.fcl")


VALID = _mamdani(3, 21)


@pytest.mark.parametrize("opener", ["(*", "/*"])
def test_an_unclosed_comment_names_where_it_opened(opener: str) -> None:
    text = VALID.replace("METHOD : COG;", f"METHOD : COG; {opener} the rest is lost")
    line = next(i for i, t in enumerate(text.splitlines(), 1) if opener in t)
    column = text.splitlines()[line - 1].index(opener) + 1
    with pytest.raises(FCLSyntaxError) as info:
        parse_fcl(text)
    assert info.value.reason == f"unclosed comment opened at line {line}, column {column}"
    assert (info.value.line, info.value.column) == (line, column)


@settings(max_examples=150, deadline=None)
@given(st.integers(0, len(VALID)), st.sampled_from(["(*", "/*"]))
def test_an_opener_anywhere_without_a_closer_is_named_or_harmless(i: int, opener: str) -> None:
    """Inserting an opener (no closer follows) anywhere: the error names its place, or it
    landed inside a token or a comment and the reader says something else, never a crash."""
    text = VALID[:i] + opener + VALID[i:]
    line = text.count("\n", 0, i) + 1
    column = i - (text.rfind("\n", 0, i) + 1) + 1
    try:
        parse_fcl(text)
    except FCLSyntaxError as exc:
        if "unclosed comment" in exc.reason:
            assert exc.reason == f"unclosed comment opened at line {line}, column {column}"
        else:
            assert "unexpected character '*'" not in exc.reason, exc.reason


@settings(max_examples=40, deadline=None)
@given(st.integers(1, 40), st.sampled_from([2, 11, 201, 50_001, 100_000, 1_000_000]))
def test_the_product_decides_not_the_factors(n_terms: int, resolution: int) -> None:
    text = _mamdani(n_terms, resolution)
    if n_terms * resolution <= systems.MAX_MAMDANI_SAMPLES:
        s = parse_fcl(text)
        assert isinstance(s, systems.MamdaniSystem) and s.resolution == resolution
    else:
        with pytest.raises(FCLSyntaxError, match="MAX_MAMDANI_SAMPLES"):
            parse_fcl(text)
