"""The compiled match against the readable Python match, tick by tick, and its public faces
(``simulate``, ``simulate_batch``, the PCG64 generator inside the kernel)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fuzzyrl.envs.soccer import decision as dp
from fuzzyrl.envs.soccer import simulate, simulate_batch
from fuzzyrl.envs.soccer.compiled import CompiledMatch
from fuzzyrl.envs.soccer.compiled_layout import next_double, rng_words, store_rng_words
from fuzzyrl.envs.soccer.game import SoccerGame
from fuzzyrl.envs.soccer.params import SoccerParams
from fuzzyrl.errors import ConfigError

T4 = np.random.default_rng(7).integers(0, 4, 128)
T128 = np.random.default_rng(8).integers(0, 128, 128)
HANDLERS = {
    "default": None,
    "random": dp.random_policy,
    "scripted_eps": dp.scripted_with_exploration(0.2),
    "table4_eps": dp.table_policy(T4, epsilon=0.1, actions=4),
    "table128_eps": dp.table_policy(T128, epsilon=0.1),
}
SEEDS = {"default": 1, "random": 2, "scripted_eps": 3, "table4_eps": 4, "table128_eps": 5}
PARAMS = {"book": SoccerParams(), "first_version": SoccerParams.first_version(),
          "book_thesis_act": SoccerParams(act_semantics="thesis"),
          "first_version_thesis_act": SoccerParams.first_version(act_semantics="thesis")}  # fmt: skip


def _same(a: SoccerGame, b: CompiledMatch) -> list[str]:
    sa, sb = a.get_state(), b.get_state()
    bad = [k for k in sa if sa[k] != sb[k]]
    if a.rng.bit_generator.state != b.rng.bit_generator.state:
        bad.append("rng")
    return bad


@pytest.mark.parametrize("params", list(PARAMS.values()), ids=list(PARAMS))
@pytest.mark.parametrize("red", list(HANDLERS))
def test_compiled_match_equals_the_python_match_tick_by_tick(red: str, params: SoccerParams) -> None:
    handlers = [HANDLERS[red]] * 5 + [None] * 5
    seed = SEEDS[red]
    a = SoccerGame(np.random.default_rng(seed), params, handlers)
    b = CompiledMatch(np.random.default_rng(seed), params, handlers)
    assert _same(a, b) == []
    for t in range(1_500):
        ra, rb = a.tick(), b.tick()
        bad = _same(a, b)
        assert ra == rb and not bad, f"tick {t}: {bad}"
    assert a.counts() == b.counts()


@pytest.mark.parametrize("semantics", dp.ACT_SEMANTICS)
def test_a_long_match_stays_the_same_and_states_move_between_engines(semantics: str) -> None:
    params = SoccerParams(act_semantics=semantics)
    a = SoccerGame(np.random.default_rng(11), params, handlers=[dp.random_policy] * 5 + [None] * 5)
    b = CompiledMatch(np.random.default_rng(11), params, handlers=[dp.random_policy] * 5 + [None] * 5)
    a.run(6_000)
    b.run(6_000)
    assert _same(a, b) == [] and sum(a.score) > 0
    # a state of one engine continues the same in the other
    c = CompiledMatch(np.random.default_rng(0), params, handlers=a.handlers)
    c.set_state(a.get_state())
    c.rng.bit_generator.state = a.rng.bit_generator.state
    a.run(500)
    c.run(500)
    assert _same(a, c) == []


@pytest.mark.parametrize("semantics", dp.ACT_SEMANTICS)
def test_external_decisions_pause_both_engines_alike(semantics: str) -> None:
    handlers = [None, "external", None, "external", None] + [None] * 5
    params = SoccerParams(act_semantics=semantics)
    a = SoccerGame(np.random.default_rng(3), params, handlers=handlers)
    b = CompiledMatch(np.random.default_rng(3), params, handlers=handlers)
    rng = np.random.default_rng(0)
    for _ in range(200):
        na, sa = a.run_until(5_000)
        nb, sb = b.run_until(5_000)
        assert (na, sa) == (nb, sb) and a.first_decision() == b.first_decision()
        while a.first_decision() is not None:
            mask = int(rng.integers(128))
            assert a.decide(mask) == b.decide(mask)
        assert _same(a, b) == []


@settings(max_examples=30, deadline=None)
@given(st.integers(0, 2**63 - 1), st.integers(1, 300))
def test_pcg64_in_the_kernel_is_numpys(seed: int, n: int) -> None:
    rng = np.random.default_rng(seed)
    words = rng_words(rng)
    ours = [next_double(words) for _ in range(n)]
    assert ours == rng.random(n).tolist()
    other = np.random.default_rng(seed)
    store_rng_words(other, rng_words(rng))
    assert other.random() == rng.random()  # the words carry the state both ways


def test_simulate_returns_the_named_counts() -> None:
    c = simulate(20_000, seed=3)
    assert c["ticks"] == 20_000 and c["goals_home"] + c["goals_away"] > 0
    assert set(c["scorers"]) == {"attacker", "defender", "keeper", "own_goal"}
    assert set(c["kicks"]) >= {"shot", "pot_shot", "pass", "requested_pass", "dribble", "keeper_pass"}
    assert sum(c["scorers"].values()) == c["goals_home"] + c["goals_away"] and c["stalls"] == 0
    assert c == simulate(20_000, seed=3)  # same seed, same match
    r = simulate(20_000, seed=3, home="random")
    assert r != c and r["kicks_home"]["requested_pass"] >= 0
    assert simulate(2_000, seed=3, home=dp.table_policy(T4, actions=4))["ticks"] == 2_000
    with pytest.raises(ConfigError, match="home"):
        simulate(10, home="best")
    with pytest.raises(ConfigError, match="ticks"):
        simulate(-1)


def test_simulate_batch_is_simulate_per_seed() -> None:
    seeds = [5, 6, 7]
    batch = simulate_batch(8_000, seeds, home="random")
    assert batch == [simulate(8_000, seed=s, home="random") for s in seeds]


def test_policies_the_kernel_cannot_run_are_refused() -> None:
    with pytest.raises(ConfigError, match="compiled match"):
        CompiledMatch(np.random.default_rng(0), handlers=[lambda s, g, i: 0] * 10)


def test_a_cache_compiled_from_other_sources_is_dropped(tmp_path, monkeypatch) -> None:
    from fuzzyrl.envs.soccer import numba_cache

    monkeypatch.delenv("NUMBA_CACHE_DIR", raising=False)
    for name in numba_cache.KERNEL_SOURCES:
        (tmp_path / name).write_text(f"# {name}\n")
    cache = tmp_path / "__pycache__"
    cache.mkdir()
    (cache / "kernels.f-1.py311.nbi").write_text("old")
    assert numba_cache.drop_stale_cache(tmp_path)  # no stamp yet: dropped
    assert not list(cache.glob("*.nbi"))
    (cache / "kernels.f-1.py311.nbi").write_text("new")
    assert not numba_cache.drop_stale_cache(tmp_path)  # same sources: kept
    (tmp_path / "physics.py").write_text("# changed\n")
    assert numba_cache.drop_stale_cache(tmp_path) and not list(cache.glob("*.nbi"))
