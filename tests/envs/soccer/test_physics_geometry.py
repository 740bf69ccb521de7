"""Ball physics, kicks and the geometry the teams reason with, checked by hand."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from fuzzyrl.envs.soccer.compiled import physics as ph
from fuzzyrl.envs.soccer.geometry import (
    Pitch,
    future_ball_position,
    pass_safe_from_opponent,
    region_column_row,
    region_index,
    tangent_points,
    time_to_cover_distance,
)  # fmt: skip
from fuzzyrl.envs.soccer.params import SoccerParams
from fuzzyrl.errors import ConfigError

P = SoccerParams()
PITCH = Pitch.from_params(P)


def test_pitch_and_goals() -> None:
    assert (PITCH.left, PITCH.top, PITCH.right, PITCH.bottom) == (20, 20, 680, 380)
    assert PITCH.goal_bottom - PITCH.goal_top == 100 and PITCH.center == (350, 200)


def test_region_index_formula_and_rects() -> None:
    assert region_index(0, 0) == 17 and region_index(5, 2) == 0 and region_index(0, 1) == 16
    for idx in range(18):
        c, r = region_column_row(idx)
        assert region_index(c, r) == idx
        assert tuple(PITCH.region_rects[idx]) == (20 + 110 * c, 20 + 120 * r, 130 + 110 * c, 140 + 120 * r)
    assert PITCH.region_center(16) == (75, 200)  # red keeper's region, in front of the left goal
    assert PITCH.region_center(1) == (625, 200)


def test_ball_friction_is_constant_deceleration_until_rest() -> None:
    pos, vel = np.array([350.0, 200.0]), np.array([1.0, 0.0])
    speeds = []
    for _ in range(80):
        ph.ball_step(pos, vel, PITCH, P)
        speeds.append(vel[0])
    assert speeds[0] == pytest.approx(1 - 0.015) and speeds[1] == pytest.approx(1 - 0.03)
    assert speeds[-1] == 0.0
    # distance travelled = Σ (1 − 0.015 k) for k = 1 … 66
    assert pos[0] - 350 == pytest.approx(sum(1 - 0.015 * k for k in range(1, 67)))


def test_rebound_off_sideline_and_back_wall_but_not_goal_mouth() -> None:
    pos, vel = np.array([100.0, 26.0]), np.array([0.0, -3.0])
    ph.ball_step(pos, vel, PITCH, P)
    assert vel[1] > 0 and pos[1] >= 25  # reflected off the top wall (ball radius 5)
    pos, vel = np.array([27.0, 100.0]), np.array([-3.0, 0.0])
    assert ph.ball_step(pos, vel, PITCH, P) == -1 and vel[0] > 0  # outside the mouth: rebound
    pos, vel = np.array([21.0, 200.0]), np.array([-3.0, 0.0])
    assert ph.ball_step(pos, vel, PITCH, P) == 1  # into red's goal: blue scores
    pos, vel = np.array([679.0, 160.0]), np.array([3.0, 0.0])
    assert ph.ball_step(pos, vel, PITCH, P) == 0


def test_kick_replaces_velocity() -> None:
    assert ph.kick_velocity(3.0, 4.0, 6.0, 1.0) == pytest.approx((3.6, 4.8))
    assert ph.kick_velocity(0.0, 0.0, 6.0, 1.0) == (0.0, 0.0)


@given(st.floats(-1, 1), st.floats(-300, 300), st.floats(-300, 300))
def test_kick_noise_rotates_within_bounds(u: float, tx: float, ty: float) -> None:
    bx, by = 100.0, 100.0
    nx, ny = ph.noisy_target(bx, by, tx, ty, 0.99, u)
    assert math.hypot(nx - bx, ny - by) == pytest.approx(math.hypot(tx - bx, ty - by), abs=1e-6)
    if math.hypot(tx - bx, ty - by) > 1:
        a0, a1 = math.atan2(ty - by, tx - bx), math.atan2(ny - by, nx - bx)
        diff = (a1 - a0 + math.pi) % (2 * math.pi) - math.pi
        assert abs(diff) <= math.pi * 0.01 + 1e-9


@given(st.floats(0, 2000), st.floats(0.5, 6))
def test_time_to_cover_distance_matches_constant_deceleration(d: float, force: float) -> None:
    t = time_to_cover_distance(d, force, 1.0, 0.015)
    u = force
    if u * u - 2 * 0.015 * d <= 0:
        assert t == -1
    else:
        assert u * t - 0.5 * 0.015 * t * t == pytest.approx(d, rel=1e-6, abs=1e-6)  # s = ut + ½at²
        assert 0 <= t <= u / 0.015


def test_time_to_cover_distance_by_hand() -> None:
    # u = 3, a = −0.015: v² = 9 − 0.03·100 = 6, t = (3 − √6)/0.015
    assert time_to_cover_distance(100, 3, 1, 0.015) == pytest.approx((3 - math.sqrt(6)) / 0.015)
    assert time_to_cover_distance(300, 3, 1, 0.015) == -1  # stops after 300 px exactly


def test_tangent_points() -> None:
    t = tangent_points(0.0, 0.0, 1.0, 2.0, 0.0)
    assert t is not None
    for x, y in ((t[0], t[1]), (t[2], t[3])):
        assert x * x + y * y == pytest.approx(1.0)
        assert (x - 2) * x + y * y == pytest.approx(0.0, abs=1e-12)  # radius ⟂ tangent
    assert t[0] == pytest.approx(0.5) and abs(t[1]) == pytest.approx(math.sqrt(3) / 2)
    assert tangent_points(0, 0, 5, 1, 1) is None


def test_future_position_stops_at_rest() -> None:
    x, _ = future_ball_position(0, 0, 3, 0, 1000, 0.015)
    assert x == pytest.approx(9 / (2 * 0.015))  # u²/2f, never beyond
    assert future_ball_position(0, 0, 3, 0, 10, 0.015)[0] == pytest.approx(30 - 0.5 * 0.015 * 100)


def _safe(opp: tuple[float, float], receiver: tuple[float, float] | None = None, target=(200.0, 0.0)) -> bool:
    return pass_safe_from_opponent(0.0, 0.0, target[0], target[1], opp[0], opp[1], receiver, 1.6, 3.0, P)


def test_pass_safety_cases_by_hand() -> None:
    assert _safe((-10.0, 0.0))  # behind the passer
    assert not _safe((100.0, 0.0))  # on the line of the pass
    # ball reaches x = 100 after t = (3 − √(9 − 3))/0.015 ≈ 36.7 ticks; reach = 1.6 t + 5 + 10 ≈ 73.7
    t = (3 - math.sqrt(6)) / 0.015
    reach = 1.6 * t + 15
    assert not _safe((100.0, reach - 0.5)) and _safe((100.0, reach + 0.5))
    # farther than the target: safe when the receiver is nearer the target, or there is none
    assert _safe((300.0, 0.0)) and _safe((300.0, 0.0), receiver=(190.0, 0.0))
    assert not _safe((300.0, 0.0), receiver=(50.0, 0.0), target=(250.0, 0.0))


def test_params_are_validated() -> None:
    with pytest.raises(ConfigError, match="friction"):
        SoccerParams(friction=-1)
    with pytest.raises(ConfigError, match="kicking_accuracy"):
        SoccerParams(kicking_accuracy=2)
    assert SoccerParams().kick_range == 11
