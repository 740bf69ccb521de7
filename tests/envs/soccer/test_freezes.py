"""No freezes: the two permanent freezes found in long runs (saved match states) come loose,
a kick comes at least every 600 open-play ticks, and (opt-in, ``-m slow``) a soak of millions
of ticks over many seeds and policies counts no stall."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from fuzzyrl.envs.soccer import decision as dp
from fuzzyrl.envs.soccer.codes import STALL_TICKS
from fuzzyrl.envs.soccer.game import SoccerGame
from fuzzyrl.envs.soccer.params import SoccerParams
from fuzzyrl.envs.soccer.soak import soak, soak_policies
from fuzzyrl.reproductions.soccer import learned_soak_policies

FIXTURES = Path(__file__).parent / "fixtures"
# (file, red's handler when it froze): the 4-action learner of seed 3 after 468 goals (tick
# 3,204,064) and red's random_policy of seed 5 after 390 goals (tick 2,403,852), both saved by
# the first version of the game, where they stayed frozen for good
FROZEN = [("freeze_learner4_seed3.json", None), ("freeze_random_policy_seed5.json", dp.random_policy)]
# two or three chasers holding each other off a ball at rest between them (separation), found by
# the first soak of this version with fixed 4-action tables (soak_policies): seed 3000 at tick
# 63,000 and seed 4003 (with 10 % exploration) at tick 120,000
CHASERS = [("freeze_three_chasers_table4_seed3000.json", "table4"),
           ("freeze_three_chasers_eps_table4_seed4003.json", "greedy_eps0.1")]  # fmt: skip


def _first_kick(match: SoccerGame, limit: int) -> int:
    k0 = int(match.kicks.sum())
    for t in range(1, limit + 1):
        match.tick()
        if int(match.kicks.sum()) > k0:
            return t
    return -1


@pytest.mark.parametrize("engine", [SoccerGame])
@pytest.mark.parametrize("fixture, handler", FROZEN)
def test_the_saved_freezes_come_loose(engine: type, fixture: str, handler: dp.TablePolicy | None) -> None:
    state = json.loads((FIXTURES / fixture).read_text())
    for h in (None, handler):
        match = engine(np.random.default_rng(1), SoccerParams(), [h] * 5 + [None] * 5)
        match.set_state(state)
        assert match.game_on and not match.ball_vel.any()  # open play, the ball at rest by a waiting player
        first = _first_kick(match, STALL_TICKS)
        assert 0 < first <= 2 * SoccerParams().loose_ball_ticks, first
    # the cause: without the loose-ball rule the state stays frozen (a team "in control" through a
    # far player, its closest player asking for passes, the other team's chaser held off)
    stuck = engine(np.random.default_rng(1), SoccerParams(loose_ball_seconds=1e6), [handler] * 5 + [None] * 5)
    stuck.set_state(state)
    assert _first_kick(stuck, 3 * STALL_TICKS) == -1


@pytest.mark.parametrize("engine", [SoccerGame])
@pytest.mark.parametrize("fixture, policy", CHASERS)
def test_chasers_holding_each_other_off_come_loose(engine: type, fixture: str, policy: str) -> None:
    state = json.loads((FIXTURES / fixture).read_text())
    handler = soak_policies()[policy]
    match = engine(np.random.default_rng(0), SoccerParams(), [handler] * 5 + [None] * 5)
    match.set_state(state)
    assert match.rest_ticks >= match.params.loose_ball_ticks  # loose already: control gone, keepers not counted
    assert 0 < _first_kick(match, 60) <= 60
    # the cause, separation: restart the rest count and it holds them off a second again (from these
    # states they come loose after 82 and 193 ticks without the rule)
    match.set_state(state)
    match.rest_ticks = 0
    assert _first_kick(match, 58) == -1


@pytest.mark.parametrize("engine", [SoccerGame])
def test_a_ball_nobody_goes_for_comes_loose_before_a_stall(engine: type) -> None:
    """The book's own freeze, found by the soak (learned 128-action table, ε 0.1, seed 10013, tick
    37,361): a long kick rolls to the corner beside blue's goal, outside the keeper's intercept
    range; red is "in control" through a far player, the keeper counts as blue's closest, so
    nobody goes for it.  Counting only a ball at rest, the rule fired 2 s after it stopped and the
    kick came 605 ticks after the last one; counting a ball left alone too, it comes at 540."""
    state = json.loads((FIXTURES / "freeze_unchased_ball_learned128_seed10013.json").read_text())
    match = engine(np.random.default_rng(1), SoccerParams(), [None] * 10)
    match.set_state(state)
    since = int(match.ticks_since_kick)
    assert since == 240 and match.ball_vel.any()  # still rolling, nobody after it
    first = _first_kick(match, STALL_TICKS)
    assert 0 < first and since + first < STALL_TICKS, first
    stuck = engine(np.random.default_rng(1), SoccerParams(loose_ball_seconds=1e6), [None] * 10)
    stuck.set_state(state)
    assert _first_kick(stuck, 3 * STALL_TICKS) == -1  # without the rule: frozen for good


def test_the_loose_ball_rule_clears_control_and_lets_field_players_chase() -> None:
    state = json.loads((FIXTURES / "freeze_learner4_seed3.json").read_text())
    g = SoccerGame(np.random.default_rng(1))
    g.set_state(state)
    assert g.controlling.tolist() == [-1, 9]  # blue "in control" through player 9, 150 px from the ball
    n = g.params.loose_ball_ticks
    for _ in range(n - 1):
        g.tick()
    assert g.controlling[1] == 9 and g.loose_balls == 0
    g.tick()
    assert g.loose_balls == 1 and g.controlling.tolist() == [-1, -1] and g.rest_ticks == n
    assert g.closest.tolist() == [1, 8]  # field players: red's 1 and blue's 8, who is next to the ball


@pytest.mark.parametrize("home", ["default", "random"])
def test_watchdog_a_kick_at_least_every_600_ticks(home: str) -> None:
    """Open play never goes 600 ticks without a kick, goals keep coming, nobody leaves the pitch."""
    h = None if home == "default" else dp.random_policy
    m = SoccerGame(np.random.default_rng(2024), handlers=[h] * 5 + [None] * 5)
    pt = m.pitch
    for _ in range(40):
        m.run(5_000)
        assert pt.left - 1e-9 <= m.pos[:, 0].min() and m.pos[:, 0].max() <= pt.right + 1e-9
        assert pt.top - 1e-9 <= m.pos[:, 1].min() and m.pos[:, 1].max() <= pt.bottom + 1e-9
    c = m.counts()
    assert c["stalls"] == 0 and c["longest_without_kick"] < STALL_TICKS, c
    assert c["goals_home"] + c["goals_away"] >= 20, c


def test_soak_counts_policies_and_stalls_at_small_size() -> None:
    out = soak(total_ticks=60_000, seeds=2)
    assert out["ticks"] >= 60_000 and out["matches"] == 10
    assert out["freezes"] == 0 and out["longest_without_kick"] < STALL_TICKS, out
    assert set(out["by_policy"]) == {"default", "random", "table128", "table4", "greedy_eps0.1"}


@pytest.mark.slow
def test_long_soak_has_no_freeze() -> None:
    """≥ 5 M ticks over many seeds with default, random, fixed-table and learned-table policies
    (greedy tables of short Q-learning runs, 4 and 128 actions, ε 0 and 0.1; compiled)."""
    learned = learned_soak_policies(goals=50, seeds=(0, 1))
    out = soak(total_ticks=5_000_000, seeds=20, learned=learned)
    assert out["ticks"] >= 5_000_000 and set(learned) <= set(out["by_policy"])
    assert out["freezes"] == 0, out
