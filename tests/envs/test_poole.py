"""Poole's GridWorld (SPEC §4, Costello 2007 §3.3.1): rewards, walls, teleport, noise."""

from __future__ import annotations

from collections import Counter

import numpy as np
import pytest

from fuzzyrl.envs.grid.poole import CORNERS, DOWN, LEFT, RIGHT, UP, PooleGridWorld, state_of
from fuzzyrl.errors import ConfigError

CORNER_STATES = {0, 9, 90, 99}


def det() -> PooleGridWorld:
    return PooleGridWorld(noise=0.0, random_restarts=False)


def step_from(env: PooleGridWorld, state: int, action: int) -> tuple[int, float]:
    env.s = state
    s2, r, term, trunc, _ = env.step(action)
    assert not term and not trunc
    return int(s2), float(r)


def test_state_coding_and_action_coding() -> None:
    env = det()
    env.reset(seed=0)
    assert state_of(9, 8) == 89 and PooleGridWorld.xy(89) == (9, 8)
    centre = state_of(5, 5)
    assert step_from(env, centre, LEFT) == (state_of(4, 5), 0.0)
    assert step_from(env, centre, UP) == (state_of(5, 4), 0.0)
    assert step_from(env, centre, RIGHT) == (state_of(6, 5), 0.0)
    assert step_from(env, centre, DOWN) == (state_of(5, 6), 0.0)
    assert (LEFT, UP, RIGHT, DOWN) == (0, 1, 2, 3)
    assert env.action_moves == ((0, -1), (-1, 0), (0, 1), (1, 0))


@pytest.mark.parametrize("action", range(4))
def test_positive_cells_reward_and_teleport_whatever_the_action(action: int) -> None:
    env = det()
    env.reset(seed=0)
    assert step_from(env, state_of(9, 8), action) == (0, 10.0)
    assert step_from(env, state_of(8, 3), action) == (0, 3.0)


@pytest.mark.parametrize("action", range(4))
def test_negative_cells_reward_and_move(action: int) -> None:
    env = det()
    env.reset(seed=0)
    dy, dx = env.action_moves[action]
    assert step_from(env, state_of(4, 5), action) == (state_of(4 + dx, 5 + dy), -5.0)
    assert step_from(env, state_of(4, 8), action) == (state_of(4 + dx, 8 + dy), -10.0)


def test_reward_is_received_on_leaving_not_entering() -> None:
    env = det()
    env.reset(seed=0)
    assert step_from(env, state_of(3, 5), RIGHT) == (state_of(4, 5), 0.0)
    assert step_from(env, state_of(9, 7), DOWN) == (state_of(9, 8), 0.0)


def test_other_cells_give_nothing() -> None:
    env = det()
    rewards = env.tables.reward
    special = {state_of(9, 8), state_of(8, 3), state_of(4, 5), state_of(4, 8)}
    for s in range(100):
        x, y = PooleGridWorld.xy(s)
        for a in range(4):
            dy, dx = env.action_moves[a]
            bump = not (0 <= x + dx < 10 and 0 <= y + dy < 10)
            if s not in special:
                assert rewards[s, a, 0] == (-1.0 if bump else 0.0), (s, a)


def test_wall_bumps_cost_one_and_do_not_move() -> None:
    env = det()
    env.reset(seed=0)
    assert step_from(env, 0, LEFT) == (0, -1.0)
    assert step_from(env, 0, UP) == (0, -1.0)
    assert step_from(env, 99, RIGHT) == (99, -1.0)
    assert step_from(env, 99, DOWN) == (99, -1.0)
    assert step_from(env, state_of(5, 0), UP) == (state_of(5, 0), -1.0)
    assert step_from(env, state_of(0, 5), LEFT) == (state_of(0, 5), -1.0)
    # (9, 8) is on the right wall, but the teleport replaces the move: no penalty.
    assert step_from(env, state_of(9, 8), RIGHT) == (0, 10.0)


def test_model_probabilities() -> None:
    env = PooleGridWorld()
    P = env.P
    for s in range(100):
        for a in range(4):
            assert sum(p for p, *_ in P[s][a]) == pytest.approx(1.0)
            assert all(not t for *_, t in P[s][a])
    # corner (0, 0), trying LEFT: 0.7 bump, 0.1 up-bump, 0.1 right, 0.1 down
    got = sorted((round(p, 12), s2, r) for p, s2, r, _ in P[0][LEFT])
    assert got == sorted([(0.7, 0, -1.0), (0.1, 0, -1.0), (0.1, 1, 0.0), (0.1, 10, 0.0)])
    centre = state_of(5, 5)
    assert sorted((round(p, 12), s2) for p, s2, _, _ in P[centre][RIGHT]) == sorted(
        [(0.7, 56), (0.1, 54), (0.1, 45), (0.1, 65)]
    )
    tele = P[state_of(9, 8)][UP]
    assert sorted((p, s2, r) for p, s2, r, _ in tele) == [(0.25, c, 10.0) for c in (0, 9, 90, 99)]
    assert {state_of(x, y) for x, y in CORNERS} == CORNER_STATES


def test_noise_zero_has_one_outcome_and_noise_one_never_takes_the_choice() -> None:
    assert int(PooleGridWorld(noise=0.0).tables.n_out[55].max()) == 1
    for p, s2, _, _ in PooleGridWorld(noise=1.0).P[55][RIGHT]:
        assert s2 != 56 and p == pytest.approx(1 / 3)


def test_empirical_noise_distribution() -> None:
    env = PooleGridWorld()
    env.reset(seed=3)
    n, centre = 20_000, state_of(2, 2)
    counts = Counter(step_from(env, centre, RIGHT)[0] for _ in range(n))
    expected = {state_of(3, 2): 0.7, state_of(1, 2): 0.1, state_of(2, 1): 0.1, state_of(2, 3): 0.1}
    assert set(counts) == set(expected)
    for s2, p in expected.items():
        assert counts[s2] / n == pytest.approx(p, abs=0.015), s2


def test_empirical_teleport_and_reset_distribution() -> None:
    env = PooleGridWorld()
    env.reset(seed=5)
    n = 8_000
    counts = Counter(step_from(env, state_of(9, 8), LEFT)[0] for _ in range(n))
    assert set(counts) == CORNER_STATES
    for c in CORNER_STATES:
        assert counts[c] / n == pytest.approx(0.25, abs=0.03)
    starts = Counter(env.reset()[0] for _ in range(4_000))
    assert set(starts) == CORNER_STATES
    for c in CORNER_STATES:
        assert starts[c] / 4_000 == pytest.approx(0.25, abs=0.04)


def test_no_noise_no_restarts_is_deterministic_whatever_the_seed() -> None:
    actions = np.random.default_rng(0).integers(0, 4, 3_000).tolist()
    runs = []
    for seed in (1, 2, 3):
        env = det()
        obs, _ = env.reset(seed=seed)
        assert obs == 0
        traj: list[tuple[int, float]] = []
        for a in actions:
            s2, r, term, _, info = env.step(a)
            assert not term and info["prob"] == 1.0
            traj.append((s2, r))
        runs.append(traj)
    assert runs[0] == runs[1] == runs[2]


def test_continuing_task_never_terminates() -> None:
    env = PooleGridWorld()
    env.reset(seed=0)
    assert not env.tables.terminal.any()
    for a in np.random.default_rng(1).integers(0, 4, 2_000):
        assert env.step(int(a))[2] is False


@pytest.mark.parametrize("bad", [-0.1, 1.5, float("nan"), "high"])
def test_noise_is_validated(bad: object) -> None:
    with pytest.raises(ConfigError, match="noise"):
        PooleGridWorld(noise=bad)  # type: ignore[arg-type,unused-ignore]


def test_wall_penalty_adds_to_a_cell_reward(monkeypatch: pytest.MonkeyPatch) -> None:
    # No negative cell touches the wall in Poole's layout; check the documented rule on one.
    from fuzzyrl.envs.grid import poole

    monkeypatch.setitem(poole.CELL_REWARDS, (0, 5), -5.0)
    assert poole._move_outcomes(0, 5, LEFT, 0.0) == [(1.0, state_of(0, 5), -6.0, False)]
    assert poole._move_outcomes(0, 5, RIGHT, 0.0) == [(1.0, state_of(1, 5), -5.0, False)]
