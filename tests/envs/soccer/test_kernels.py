"""The compiled team-reasoning kernels against the plain-Python references they replace."""

from __future__ import annotations

import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from fuzzyrl.envs.soccer.compiled import tactics as kn
from fuzzyrl.envs.soccer.geometry import Pitch, future_ball_position, pass_safe_from_opponent, time_to_cover_distance
from fuzzyrl.envs.soccer.params import SoccerParams

P = SoccerParams()
PITCH = Pitch.from_params(P)
REACH0 = P.ball_radius + P.player_radius
coord = st.tuples(st.floats(20, 680), st.floats(20, 380))


def _pos(points: list[tuple[float, float]]) -> np.ndarray:
    return np.array(points, dtype=np.float64)


@settings(max_examples=150, deadline=None)
@given(st.lists(coord, min_size=10, max_size=10), coord, coord, st.integers(-1, 4), st.floats(0.5, 6.0))
def test_pass_safety_matches_the_reference(players, passer, target, receiver, force) -> None:
    pos = _pos(players)
    speed = np.linspace(1.2, 1.6, 10)
    for opp0 in (0, 5):
        rec = receiver if receiver < 0 else (5 - opp0) + receiver  # a team-mate of the passer
        ref = all(
            pass_safe_from_opponent(*passer, *target, pos[o, 0], pos[o, 1], None if rec < 0 else tuple(pos[rec]),
                                    float(speed[o]), force, P)  # fmt: skip
            for o in range(opp0, opp0 + 5)
        )
        got = kn.pass_safe_all(*passer, *target, pos, speed, opp0, rec, force, P.ball_mass, P.friction, REACH0)
        assert got == ref


@settings(max_examples=100, deadline=None)
@given(st.lists(coord, min_size=10, max_size=10), coord, st.lists(st.floats(0, 1), min_size=5, max_size=5))
def test_can_shoot_is_the_first_safe_reachable_target(players, shooter, draws) -> None:
    pos, speed = _pos(players), np.full(10, 1.6)
    lo, hi = PITCH.goal_top + P.ball_radius, PITCH.goal_bottom - P.ball_radius
    gx = PITCH.right
    expected = (False, lo + (hi - lo) * draws[-1])
    for u in draws:
        ty = lo + (hi - lo) * u
        reach = time_to_cover_distance(math.hypot(gx - shooter[0], ty - shooter[1]), 6.0, P.ball_mass, P.friction)
        safe = all(pass_safe_from_opponent(*shooter, gx, ty, pos[o, 0], pos[o, 1], None, 1.6, 6.0, P)
                   for o in range(5, 10))  # fmt: skip
        if reach >= 0 and safe:
            expected = (True, ty)
            break
    got = kn.can_shoot(*shooter, 6.0, pos, speed, 5, gx, lo, hi, np.array(draws), P.ball_mass, P.friction, REACH0)
    assert bool(got[0]) == expected[0] and got[1] == expected[1]


@settings(max_examples=100, deadline=None)
@given(coord, st.tuples(st.floats(-3, 3), st.floats(-3, 3)), st.lists(coord, min_size=10, max_size=10))
def test_pursuit_targets_match_the_future_ball_position(ball, vel, players) -> None:
    pos = _pos(players)
    steer = np.array([4, 0, 4, 1, 5, 0, 0, 4, 2, 4], dtype=np.int64)
    target = np.zeros((10, 2))
    kn.pursuit_targets(steer, 4, pos, np.array(ball), np.array(vel), target, P.friction,
                       PITCH.left, PITCH.top, PITCH.right, PITCH.bottom)  # fmt: skip
    u = math.hypot(*vel)
    for i in range(10):
        if not steer[i] & 4:
            assert tuple(target[i]) == (0.0, 0.0)
            continue
        look = math.hypot(ball[0] - pos[i, 0], ball[1] - pos[i, 1]) / u if u > 0 else 0.0
        x, y = future_ball_position(*ball, *vel, look, P.friction)
        x, y = min(max(x, PITCH.left), PITCH.right), min(max(y, PITCH.top), PITCH.bottom)
        assert np.allclose(target[i], (x, y), rtol=0, atol=1e-9)


def test_track_ball_turns_by_at_most_the_turn_rate() -> None:
    heading, pos, ball = np.array([[1.0, 0.0]]), np.zeros((1, 2)), np.array([0.0, 10.0])
    c, s = math.cos(0.4), math.sin(0.4)
    kn.track_ball(heading, pos, ball, 0, c, s)  # ball 90° to the left (y down): one step of 0.4 rad
    assert np.allclose(heading[0], (math.cos(0.4), math.sin(0.4)))
    for _ in range(10):
        kn.track_ball(heading, pos, ball, 0, c, s)
    assert np.allclose(heading[0], (0.0, 1.0))  # faces the ball and stays there


def test_ball_distances_and_closest_field_players_skip_the_keepers() -> None:
    pos = _pos([(100, 100)] + [(300 + 10 * k, 200) for k in range(4)] + [(101, 100)] + [(500, 200)] * 4)
    out = np.zeros(10)
    a, b = kn.ball_distances(pos, np.array([100.0, 100.0]), out, False)
    assert out[0] == 0.0 and out[5] == 1.0  # the keepers are nearest, but not field players
    assert (a, b) == (1, 6)  # the first of equal distances wins
    assert kn.ball_distances(pos, np.array([100.0, 100.0]), out, True) == (0, 5)  # the book counts keepers
    assert np.allclose(out, ((pos - (100, 100)) ** 2).sum(axis=1))
