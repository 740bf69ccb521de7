"""FLL (fuzzylite's language): systems built in pyfuzzylite 8, exported with its FllExporter,
read by fuzzyrl, give the same outputs on random inputs (Takagi-Sugeno to 1e-9; Mamdani to the
quadrature error of fuzzylite's midpoint-rule centroid); fuzzyrl's FLL is read back by
fuzzyrl (hypothesis round trips) and by pyfuzzylite; what fuzzyrl cannot evaluate is refused
naming the line."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from fuzzyrl.fuzzy import LinguisticVariable, MamdaniSystem, SugenoSystem, Term, infer
from fuzzyrl.fuzzy.fll import FLLSyntaxError, parse_fll, read_fll, write_fll

fl = pytest.importorskip("fuzzylite")


@pytest.fixture(autouse=True)
def _all_digits() -> Any:
    before = fl.settings.decimals
    fl.settings.decimals = 17  # the exporter rounds to 3 decimals by default
    yield
    fl.settings.decimals = before


def _inputs() -> list[Any]:
    return [
        fl.InputVariable(name="a", minimum=0.0, maximum=1.0, lock_range=True, terms=[
            fl.Triangle("lo", 0.0, 0.2, 0.7), fl.Gaussian("mid", 0.5, 0.15), fl.Bell("hi", 0.8, 0.2, 2.0),
            fl.Ramp("up", 0.3, 0.9)]),
        fl.InputVariable(name="b", minimum=-1.0, maximum=1.0, lock_range=True, terms=[
            fl.Trapezoid("n", -1.0, -0.8, -0.2, 0.1), fl.Sigmoid("p", 0.1, 8.0),
            fl.Discrete("d", fl.Discrete.to_xy([-1.0, 0.0, 1.0], [0.0, 1.0, 0.3])), fl.Ramp("down", 0.5, -0.5)]),
    ]  # fmt: skip


RULES = [
    "if a is lo and b is n then z is {0}",
    "if a is mid or b is not p then z is {1} with 0.75",
    "if a is hi and (b is d or b is p) then z is {2}",
    "if a is up and b is down then z is {0}",
    "if a is lo and b is p then z is {1}",
]


def _compare(engine: Any, tol_of: Any) -> None:
    text = fl.FllExporter().to_string(engine)
    ours = parse_fll(text)
    theirs = fl.FllImporter().from_string(text)
    rng = np.random.default_rng(7)
    a, b = rng.uniform(0.0, 1.0, 500), rng.uniform(-1.0, 1.0, 500)
    theirs.input_variable("a").value, theirs.input_variable("b").value = a, b
    theirs.process()
    ref = np.asarray(theirs.output_variable("z").value, dtype=float)
    got = infer(ours, {"a": a, "b": b})["z"]
    fired = np.isfinite(ref)  # fuzzylite answers nan where no rule fires (fuzzyrl: the default)
    assert fired.mean() > 0.9
    np.testing.assert_allclose(got[fired], ref[fired], rtol=0, atol=tol_of(ours))


OPERATORS = [
    (fl.Minimum(), fl.Maximum(), None),
    (fl.AlgebraicProduct(), fl.AlgebraicSum(), fl.Maximum()),
    (fl.BoundedDifference(), fl.BoundedSum(), fl.UnboundedSum()),
]


@pytest.mark.parametrize(("conj", "disj", "agg"), OPERATORS, ids=["min-max", "prod-asum", "bdif-bsum"])
def test_takagi_sugeno_systems_from_pyfuzzylite_agree_to_1e9(conj: Any, disj: Any, agg: Any) -> None:
    engine = fl.Engine(
        name="sugeno", input_variables=_inputs(),
        output_variables=[fl.OutputVariable(
            name="z", minimum=-5.0, maximum=5.0, aggregation=agg, defuzzifier=fl.WeightedAverage(),
            terms=[fl.Constant("c1", 1.25), fl.Linear("l1", [2.0, -1.5, 0.25]), fl.Constant("c2", -3.0)])],
        rule_blocks=[fl.RuleBlock(name="rb", conjunction=conj, disjunction=disj, implication=None,
                                  activation=fl.General(),
                                  rules=[fl.Rule.create(r.format("c1", "l1", "c2")) for r in RULES])],
    )  # fmt: skip
    _compare(engine, lambda s: 1e-9)


@pytest.mark.parametrize("resolution", [100, 1000])
@pytest.mark.parametrize(("impl", "agg"), [(fl.Minimum(), fl.Maximum()), (fl.AlgebraicProduct(), fl.UnboundedSum())],
                         ids=["min-max", "prod-sum"])  # fmt: skip
def test_mamdani_systems_agree_to_fuzzylites_quadrature(impl: Any, agg: Any, resolution: int) -> None:
    """fuzzylite's Centroid is the midpoint rule over ``resolution`` rectangles; fuzzyrl's is the
    exact centroid of the sampled sets: they differ by O(range / resolution)."""
    engine = fl.Engine(
        name="mamdani", input_variables=_inputs(),
        output_variables=[fl.OutputVariable(
            name="z", minimum=0.0, maximum=10.0, aggregation=agg, defuzzifier=fl.Centroid(resolution),
            terms=[fl.Triangle("s", 0.0, 2.0, 5.0), fl.Trapezoid("m", 2.0, 4.0, 6.0, 8.0),
                   fl.Triangle("l", 5.0, 8.0, 10.0)])],
        rule_blocks=[fl.RuleBlock(name="rb", conjunction=fl.Minimum(), disjunction=fl.Maximum(), implication=impl,
                                  activation=fl.General(),
                                  rules=[fl.Rule.create(r.format("s", "m", "l")) for r in RULES])],
    )  # fmt: skip
    ours = parse_fll(fl.FllExporter().to_string(engine))
    assert isinstance(ours, MamdaniSystem) and ours.resolution == resolution
    _compare(engine, lambda s: 2 * 10.0 / resolution)


# ----------------------------------------------------------------------------- round trips

_names = st.sampled_from(["t0", "t1", "t2", "t3"])


@st.composite
def _set_term(draw: Any, name: str, low: float, high: float) -> Term:
    xs = sorted(draw(st.lists(st.floats(low, high, allow_nan=False), min_size=4, max_size=4)))
    kind = draw(st.sampled_from(["triangle", "trapezoid", "gaussian", "bell", "sigmoid", "points"]))
    if kind == "triangle":
        return Term(name, kind, tuple(xs[:3]))
    if kind == "trapezoid":
        return Term(name, kind, tuple(xs))
    if kind == "gaussian":
        return Term(name, kind, (xs[0], draw(st.floats(0.01, 10.0))))
    if kind == "bell":
        return Term(name, kind, (draw(st.floats(0.01, 5.0)), draw(st.floats(0.1, 5.0)), xs[1]))
    if kind == "sigmoid":
        return Term(name, kind, (xs[1], draw(st.floats(-20.0, 20.0))))
    ys = draw(st.lists(st.floats(0.0, 1.0), min_size=2, max_size=2))
    pts = sorted(set(xs[:2])) if xs[0] != xs[1] else [xs[0], xs[0] + 1.0]
    return Term(name, "points", (pts[0], ys[0], pts[-1], ys[1]))


@st.composite
def _systems(draw: Any) -> Any:
    sugeno = draw(st.booleans())
    ins = []
    for v in ("x", "y")[: draw(st.integers(1, 2))]:
        low = draw(st.floats(-100.0, 100.0))
        high = low + draw(st.floats(0.5, 100.0))
        n = draw(st.integers(1, 3))
        ins.append(LinguisticVariable(v, low, high, tuple(draw(_set_term(f"t{i}", low, high)) for i in range(n))))
    if sugeno:
        terms = tuple(Term(f"o{i}", "singleton", (draw(st.floats(-50, 50)),)) if draw(st.booleans()) else
                      Term(f"o{i}", "linear", tuple(draw(st.floats(-5, 5)) for _ in range(len(ins) + 1)))
                      for i in range(2))  # fmt: skip
    else:
        terms = tuple(draw(_set_term(f"o{i}", 0.0, 10.0)) for i in range(2))
    out = LinguisticVariable("z", 0.0, 10.0, terms, draw(st.floats(0.0, 10.0)))
    rules = []
    for _ in range(draw(st.integers(1, 4))):
        props = [f"{v.name} is {'not ' if draw(st.booleans()) else ''}{draw(st.sampled_from(v.term_names))}"
                 for v in ins]  # fmt: skip
        joiner = draw(st.sampled_from([" and ", " or "]))
        weight = draw(st.sampled_from(["", " with 0.5", " with 0.125"]))
        rules.append(f"if {joiner.join(props)} then z is {draw(st.sampled_from(out.term_names))}{weight}")
    common = {"and_method": draw(st.sampled_from(["min", "prod", "bdif"])),
              "or_method": draw(st.sampled_from(["max", "asum", "bsum"]))}  # fmt: skip
    if sugeno:
        agg = draw(st.sampled_from(["sum", "max"]))
        return SugenoSystem(tuple(ins), (out,), tuple(rules), name="s", aggregation=agg, **common)
    return MamdaniSystem(tuple(ins), (out,), tuple(rules), name="m", implication=draw(st.sampled_from(["min", "prod"])),
                         aggregation=draw(st.sampled_from(["max", "sum", "bsum"])),
                         defuzzification=draw(st.sampled_from(["centroid", "bisector", "mom", "som", "lom"])),
                         resolution=draw(st.integers(2, 500)), **common)  # fmt: skip


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(_systems())
def test_write_then_read_gives_the_same_system(system: Any) -> None:
    text = write_fll(system)
    assert parse_fll(text) == system
    fl.FllImporter().from_string(text)  # and pyfuzzylite reads what fuzzyrl writes


def test_pyfuzzylite_evaluates_fuzzyrls_fll_as_fuzzyrl_does() -> None:
    from fuzzyrl.fuzzy import load_builtin

    for name in ("robot_goal_seeking",):
        ours = load_builtin(name)
        if not isinstance(ours, SugenoSystem):
            pytest.skip(f"{name} is not a Takagi-Sugeno system")
        theirs = fl.FllImporter().from_string(write_fll(ours))
        rng = np.random.default_rng(1)
        xs = {v.name: rng.uniform(v.low, v.high, 300) for v in ours.inputs}
        for n, x in xs.items():
            theirs.input_variable(n).value = x
        theirs.process()
        got = infer(ours, xs)
        for o in ours.outputs:
            ref = np.asarray(theirs.output_variable(o.name).value, dtype=float)
            fired = np.isfinite(ref)
            np.testing.assert_allclose(got[o.name][fired], ref[fired], rtol=0, atol=1e-9)


# ----------------------------------------------------------------------------- refusals

BASE = """Engine: e
InputVariable: a
  range: 0 1
  term: lo Triangle 0 0.5 1
OutputVariable: z
  range: 0 1
  aggregation: Maximum
  defuzzifier: Centroid 100
  default: nan
  term: lo Triangle 0 0.5 1
RuleBlock: rb
  conjunction: Minimum
  implication: Minimum
  activation: General
  rule: if a is lo then z is lo
"""


@pytest.mark.parametrize(
    ("edit", "line", "message"),
    [
        (("term: lo Triangle 0 0.5 1\nOutputVariable", "term: lo Cosine 0.5 1\nOutputVariable"), 4, "type 'Cosine'"),
        (("Triangle 0 0.5 1\nOutputVariable", "Triangle 0 0.5 1 0.5\nOutputVariable"), 4, "height 0.5"),
        (("rule: if a is lo", "rule: if a is very lo"), 15, "rule 'if a is very lo"),
        (("activation: General", "activation: Highest 2"), 14, "activation 'Highest 2'"),
        (("default: nan", "default: nan\n  lock-previous: true"), 10, "lock-previous"),
        (("defuzzifier: Centroid 100", "defuzzifier: WeightedSum"), 8, "WeightedSum"),
        (("aggregation: Maximum", "aggregation: AlgebraicSum"), 7, "aggregation 'AlgebraicSum'"),
        (("  range: 0 1\n  term: lo Tri", "  enabled: false\n  range: 0 1\n  term: lo Tri"), 3, "enabled: false"),
        (("z is lo\n", "z is lo\nRuleBlock: two\n"), 16, "second RuleBlock"),
        (("range: 0 1\n  term: lo Tri", "range: 0 one\n  term: lo Tri"), 3, "'one' is not a number"),
    ],
)
def test_what_fuzzyrl_cannot_evaluate_is_refused_naming_the_line(edit: Any, line: int, message: str) -> None:
    parse_fll(BASE)  # the base reads
    text = BASE.replace(*edit, 1)
    assert text != BASE
    with pytest.raises(FLLSyntaxError, match=message) as info:
        parse_fll(text)
    assert info.value.line == line


def test_a_file_is_read_by_extension_everywhere(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    from fuzzyrl.cli import main
    from fuzzyrl.fuzzy.fll import read_system_file

    path = tmp_path / "mine.fll"
    path.write_text(BASE)
    assert read_fll(path) == read_system_file(path) == read_fll(str(path)) == parse_fll(BASE)
    assert main(["fuzzy", "show", str(path), "--out", str(tmp_path / "pics")]) == 0
    out = capsys.readouterr().out
    assert "inputs:  a" in out and "outputs: z" in out and (tmp_path / "pics").is_dir()
    bad = tmp_path / "bad.fll"
    bad.write_text(BASE.replace("Centroid 100", "Centroid many"))
    with pytest.raises(FLLSyntaxError, match=rf"^{bad}:8:1: resolution"):
        read_fll(bad)
