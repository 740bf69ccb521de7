"""The match's public faces: saved states, Python policies, ``simulate``, ``simulate_batch``,
the PCG64 generator inside the kernel and the cache of the compiled kernels (the numbers of
the match itself: ``test_golden.py``)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fuzzyrl.envs.soccer import decision as dp
from fuzzyrl.envs.soccer import simulate, simulate_batch
from fuzzyrl.envs.soccer.compiled.layout import next_double, rng_words, store_rng_words
from fuzzyrl.envs.soccer.game import SoccerGame
from fuzzyrl.envs.soccer.params import SoccerParams
from fuzzyrl.errors import ConfigError

T4 = np.random.default_rng(7).integers(0, 4, 128)
T128 = np.random.default_rng(8).integers(0, 128, 128)
PARAMS = {"book": SoccerParams(), "first_version": SoccerParams.first_version(),
          "book_thesis_act": SoccerParams(act_semantics="thesis"),
          "first_version_thesis_act": SoccerParams.first_version(act_semantics="thesis")}  # fmt: skip


def _same(a: SoccerGame, b: SoccerGame) -> list[str]:
    sa, sb = a.get_state(), b.get_state()
    bad = [k for k in sa if sa[k] != sb[k]]
    if a.rng.bit_generator.state != b.rng.bit_generator.state:
        bad.append("rng")
    return bad


@pytest.mark.parametrize("semantics", dp.ACT_SEMANTICS)
def test_a_saved_state_continues_the_same_match(semantics: str) -> None:
    params = SoccerParams(act_semantics=semantics)
    a = SoccerGame(np.random.default_rng(11), params, handlers=[dp.random_policy] * 5 + [None] * 5)
    a.run(6_000)
    assert sum(a.score) > 0
    c = SoccerGame(np.random.default_rng(0), params, handlers=a.handlers)
    c.set_state(a.get_state())
    c.rng.bit_generator.state = a.rng.bit_generator.state
    assert _same(a, c) == []
    a.run(500)
    c.run(500)
    assert _same(a, c) == []


@pytest.mark.parametrize("params", list(PARAMS.values()), ids=list(PARAMS))
def test_a_python_policy_plays_the_match_its_table_plays_in_the_kernel(params: SoccerParams) -> None:
    """A Python callable is answered from Python (the tick paused and replayed with its answer);
    a deterministic one gives the match of the same table run inside the compiled tick."""
    calls: list[int] = []

    def policy(state: int, game: SoccerGame, player: int) -> int:
        calls.append(state)
        assert game.first_decision() == (player, game.pending[0][1], state)  # sensed when its message came
        return int(T128[state])

    a = SoccerGame(np.random.default_rng(5), params, [policy] * 5 + [None] * 5)
    b = SoccerGame(np.random.default_rng(5), params, [dp.table_policy(T128)] * 5 + [None] * 5)
    for t in range(30):
        assert a.run_until(100) == b.run_until(100), t
        assert _same(a, b) == [], t
    assert a.counts() == b.counts() and len(calls) >= 5
    assert a.first_decision() is None  # its decisions never wait for the caller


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


def test_handlers_that_are_no_policy_are_refused() -> None:
    with pytest.raises(ConfigError, match="handler 42 of player 1"):
        SoccerGame(np.random.default_rng(0), handlers=[42] * 10)
    with pytest.raises(ConfigError, match="batch"):
        simulate_batch(10, [0], home=lambda s, g, i: 0)


@pytest.mark.parametrize("per_call", [1, 997])
def test_matches_split_into_short_compiled_calls_give_the_same_counts(monkeypatch, per_call: int) -> None:
    """A compiled call plays at most TICKS_PER_CALL ticks per match (so Ctrl-C is handled within a
    second); the counts are those of one long call."""
    from fuzzyrl.envs.soccer import game

    ticks = 3_000 if per_call == 1 else 12_000
    whole = simulate(ticks, seed=4), simulate_batch(ticks, [1, 2], home="random")
    monkeypatch.setattr(game, "TICKS_PER_CALL", per_call)
    assert (simulate(ticks, seed=4), simulate_batch(ticks, [1, 2], home="random")) == whole


ENGINE_KERNELS = """
import json
from numba.core.registry import CPUDispatcher
from fuzzyrl.envs.soccer.compiled import fsm

def engine_kernels():
    # (name, compiled signatures) of the engine's own kernels (not the inlined helpers)
    return [(name, len(v.signatures)) for name, v in vars(fsm).items()
            if isinstance(v, CPUDispatcher) and v.py_func.__module__ == fsm.__name__
            and v.targetoptions.get("inline") != "always"]
"""


def test_importing_the_engine_compiles_nothing_and_a_match_compiles_each_kernel_once() -> None:
    """Importing the env, the match and the engine (as collecting tests does) compiles no kernel
    and loads none from the cache; the first match compiles each kernel of the engine with its
    one signature, and later calls (from Python, from other kernels, with literal arguments)
    add none."""
    import json
    import subprocess
    import sys

    code = ENGINE_KERNELS + "import fuzzyrl.envs.soccer.env, fuzzyrl.envs.soccer.compiled.match\n" \
        "print(json.dumps(engine_kernels()))"
    found = json.loads(subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                                      check=True).stdout)  # fmt: skip
    assert len(found) >= 30 and all(n == 0 for _, n in found), found
    g = SoccerGame(np.random.default_rng(0), handlers=[dp.random_policy] * 5 + [None] * 5)
    g.run(300)
    simulate_batch(50, [1, 2])
    space: dict[str, object] = {}
    exec(ENGINE_KERNELS, space)  # noqa: S102 - the same listing, in this process
    after = space["engine_kernels"]()  # type: ignore[operator]
    assert sorted(name for name, _ in after) == sorted(name for name, _ in found)
    assert all(n == 1 for _, n in after), [x for x in after if x[1] != 1]
