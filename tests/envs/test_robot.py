"""Robot worlds (Cherroun & Boumehraz 2012): ray casting and clearance vs hand computation and an independent
reference, rewards eqs. 7/12/13 case by case, kinematics, sectors, checkpoints, pictures."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fuzzyrl.envs.robot import (
    RobotGoalSeeking,
    RobotGoalSeekingDiscrete,
    RobotObstacleAvoidance,
    RobotParams,
    RobotWallFollowing,
)
from fuzzyrl.envs.robot.geometry import arc, cast_rays, clearance, cone_distance, no_circles, no_segments, rectangle
from fuzzyrl.envs.robot.rewards import goal_seeking_reward, obstacle_avoidance_reward, wall_following_reward
from fuzzyrl.envs.robot.robot import DEFAULT_SENSOR_BEAM
from fuzzyrl.envs.robot.sectors import sector_grid
from fuzzyrl.errors import ConfigError


def test_rays_against_hand_computed_distances() -> None:
    walls = rectangle(0, 0, 10, 10)
    d = cast_rays(np.array([2.0, 3.0]), np.array([0.0, math.pi / 2, math.pi, -math.pi / 2, math.pi / 4]),
                  walls, no_circles(), 100.0)
    assert d[:4] == pytest.approx([8.0, 7.0, 2.0, 3.0])
    assert d[4] == pytest.approx(7.0 * math.sqrt(2))  # hits the top wall at (9, 10)
    circ = np.array([[5.0, 3.0, 1.0]])
    assert cast_rays(np.array([2.0, 3.0]), np.array([0.0]), no_segments(), circ, 100.0)[0] == pytest.approx(2.0)
    assert cast_rays(np.array([5.0, 3.0]), np.array([0.0]), no_segments(), circ, 100.0)[0] == pytest.approx(1.0)
    assert cast_rays(np.array([2.0, 3.0]), np.array([math.pi]), no_segments(), circ, 4.0)[0] == 4.0  # capped


def test_clearance() -> None:
    walls = np.array([[0.0, 0.0, 4.0, 0.0]])
    assert clearance(np.array([2.0, 1.5]), walls, no_circles()) == pytest.approx(1.5)
    assert clearance(np.array([7.0, 4.0]), walls, no_circles()) == pytest.approx(5.0)  # to the end point
    assert clearance(np.array([0.0, 3.0]), no_segments(), np.array([[0.0, 0.0, 1.0]])) == pytest.approx(2.0)
    assert clearance(np.array([0.0, 0.0]), no_segments(), no_circles()) == math.inf


coord = st.floats(-5, 5, allow_nan=False)


@settings(max_examples=200, deadline=None)
@given(coord, coord, st.floats(-math.pi, math.pi), coord, coord, coord, coord, st.floats(0.1, 8))
def test_ray_equals_exact_segment_intersection(px: float, py: float, ang: float, x1: float, y1: float,
                                               x2: float, y2: float, max_range: float) -> None:
    if math.hypot(x2 - x1, y2 - y1) < 1e-3:
        return
    seg = np.array([[x1, y1, x2, y2]])
    d = cast_rays(np.array([px, py]), np.array([ang]), seg, no_circles(), max_range)[0]
    assert 0.0 <= d <= max_range
    # independent reference: solve p + t u = a + s (b - a) with numpy's linear solver
    u = np.array([math.cos(ang), math.sin(ang)])
    m = np.array([[u[0], x1 - x2], [u[1], y1 - y2]])
    if abs(np.linalg.det(m)) < 1e-9:
        return
    t, s = np.linalg.solve(m, np.array([x1 - px, y1 - py]))
    if 1e-9 < t < max_range - 1e-9 and 1e-6 < s < 1 - 1e-6:  # a clear hit (grazing the ends is left out)
        assert d == pytest.approx(t, abs=1e-7)
    elif t < -1e-9 or s < -1e-6 or s > 1 + 1e-6:  # a clear miss
        assert d == max_range


def test_rewards_eq7_cases() -> None:
    tol = 0.1
    assert goal_seeking_reward(True, False, 1, 0.3, 0.5, 0.4, tol) == 4
    assert goal_seeking_reward(False, True, 2, 2, 0.5, 0.5, tol) == -3
    assert goal_seeking_reward(False, False, 2, 1.9, 0.5, 0.05, tol) == 3
    assert goal_seeking_reward(False, False, 2, 1.9, 0.5, -0.3, tol) == 2
    assert goal_seeking_reward(False, False, 2, 1.9, 0.3, -0.5, tol) == -1
    assert goal_seeking_reward(False, False, 2, 1.9, 0.3, 0.3, tol) == -1  # unchanged non-zero angle
    assert goal_seeking_reward(False, False, 2, 2.1, 0.5, 0.0, tol) == -2


def test_rewards_eq12_eq13_cases() -> None:
    d = np.array([1.0, 0.2, 1.5])
    assert wall_following_reward(True, d, 0.25) == -2
    assert wall_following_reward(False, d, 0.25) == -1
    assert wall_following_reward(False, d, 0.15) == 0
    before = np.array([1.0, 0.6, 1.5])
    assert obstacle_avoidance_reward(True, before, d, 0.5) == -4
    assert obstacle_avoidance_reward(False, before, np.array([1.0, 0.4, 1.5]), 0.5) == -1  # decreased below 0.5
    assert obstacle_avoidance_reward(False, before, np.array([0.9, 0.6, 1.5]), 0.5) == 0  # decreased, but far
    assert obstacle_avoidance_reward(False, np.array([0.3, 1, 1]), np.array([0.35, 1, 1]), 0.5) == 0  # near, receding


def test_kinematics_and_errors() -> None:
    env = RobotGoalSeeking()
    env.reset(seed=0, options={"pose": (2.0, 7.0, 0.0)})
    assert env.e_pos == pytest.approx(5.0) and env.e_ang == pytest.approx(0.0)
    obs, r, *_ = env.step(np.array([0.0]))
    assert env.pose[0] == pytest.approx(2.2) and r == 3  # closer, aligned
    obs, r, *_ = env.step(np.array([5.0]))  # clipped to pi/4
    assert env.pose[2] == pytest.approx(math.pi / 4)
    assert obs[1] == pytest.approx(math.atan2(7 - env.pose[1], 7 - env.pose[0]) - math.pi / 4)


def test_collision_keeps_the_robot_and_terminates() -> None:
    env = RobotGoalSeekingDiscrete()
    env.reset(options={"pose": (0.35, 5.0, math.pi)})
    *_, term, _, info = env.step(0)
    assert info["collision"] and term and env.pose[0] == 0.35
    env = RobotGoalSeekingDiscrete(terminate_on_collision=False)
    env.reset(options={"pose": (0.35, 5.0, math.pi)})
    _, r, term, _, info = env.step(0)
    assert r == -3 and not term and info["collisions"] == 1


def test_sensors_read_from_the_edge() -> None:
    env = RobotWallFollowing("wall_straight", robot=RobotParams(sensor_rays=1))
    obs, _ = env.reset(options={"pose": (5.0, 2.7, 0.0)})
    assert obs[1] == pytest.approx(0.5)  # wall at y = 2, centre 0.7 above, radius 0.2
    assert obs[0] == pytest.approx(2.0) and obs[2] == pytest.approx(2.0)  # capped at max_range


def test_sensor_model_is_a_parameter() -> None:
    assert RobotParams().sensor_rays == 1 and RobotParams().ray_offsets().tolist() == [0.0, -math.pi / 2, math.pi / 2]
    cone = RobotParams(sensor_rays=3, sensor_cone=0.3)
    assert cone.ray_offsets()[:3] == pytest.approx([-0.3, 0.0, 0.3])
    with pytest.raises(ConfigError, match="sensor_cone > 0"):
        RobotParams(sensor_rays=3)
    # a wall ahead but off the single front ray is seen only by the cone
    pose = {"pose": (5.0, 4.0, 0.0)}
    world = "wall_straight"
    one = RobotWallFollowing(world).reset(options={"pose": (5.0, 2.7, 0.4)})[0]
    wide = RobotWallFollowing(world, robot=RobotParams(sensor_rays=5, sensor_cone=math.pi / 4)).reset(
        options={"pose": (5.0, 2.7, 0.4)})[0]
    assert one[0] == 2.0 and wide[0] < 2.0 and wide[1] <= one[1]
    assert RobotWallFollowing(world).reset(options=pose)[0][1] == pytest.approx(1.8)


@pytest.mark.parametrize("scenario", ["wall_straight", "wall_corner", "wall_room", "wall_curved", "wall_polygon"])
def test_wall_scenarios_start_with_the_wall_on_the_left(scenario: str) -> None:
    env = RobotWallFollowing(scenario)
    for seed in range(5):
        d = env.reset(seed=seed)[0]
        assert d[2] < 1.1 and d[2] < d[1], (seed, d)  # left sensor near the wall, right side open


def test_goal_seeking_variants() -> None:
    env = RobotGoalSeekingDiscrete(reward_mode="end")
    env.reset(options={"pose": (2.0, 7.0, 0.0)})
    assert env.step(0)[1] == 0.0  # closer and aligned, but no reward before the end
    env.reset(options={"pose": (6.7, 7.0, 0.0)})
    assert env.step(0)[1] == 4.0
    env.reset(options={"pose": (0.35, 5.0, math.pi)})
    assert env.step(0)[1] == -3.0
    fine = RobotGoalSeekingDiscrete(n_actions=5, turn_angle=math.pi / 16)
    assert fine.turns == pytest.approx((0.0, -math.pi / 16, math.pi / 16, -math.pi / 8, math.pi / 8))
    with pytest.raises(ConfigError, match="turn_angle"):
        RobotGoalSeekingDiscrete(n_actions=5, turn_angle=math.pi / 2)
    with pytest.raises(ConfigError, match="reward_mode"):
        RobotGoalSeekingDiscrete(reward_mode="sometimes")


@settings(max_examples=300, deadline=None)
@given(st.sampled_from([9, 11, 13, 19]), st.floats(0, 12), st.floats(-math.pi, math.pi))
def test_sector_index_against_searchsorted(n: int, e_pos: float, e_ang: float) -> None:
    g = sector_grid(n)
    ring = int(np.searchsorted(g.ring_edges, e_pos, side="right"))
    side = "right" if e_ang < 0 else "left"
    offset = sum(len(a) + 1 for a in g.angle_edges[:ring])
    assert g.index(e_pos, e_ang) == offset + int(np.searchsorted(g.angle_edges[ring], e_ang, side=side))


def test_sector_layouts() -> None:
    for n in (9, 11, 13, 19):
        g = sector_grid(n)
        assert g.n_states == n
        seen = {g.index(p, a) for p in np.linspace(0, 12, 40) for a in np.linspace(-math.pi, math.pi, 73)}
        assert seen == set(range(n))
    g = sector_grid(9)
    assert g.index(0.5, 0.0) == 1 and g.index(0.5, -1.0) == 0 and g.index(0.5, 1.0) == 2
    assert g.index(5.0, math.pi / 12) == 7  # the edge belongs to the ahead sector
    with pytest.raises(ConfigError):
        sector_grid(10)


def test_bad_parameters_are_refused() -> None:
    with pytest.raises(ConfigError, match="diameter"):
        RobotParams(max_speed=2.0)
    with pytest.raises(ConfigError, match="no target"):
        RobotGoalSeeking("wall_corner")
    with pytest.raises(ConfigError, match="unknown"):
        RobotWallFollowing("nowhere")
    with pytest.raises(ConfigError, match="overlaps"):
        RobotWallFollowing("wall_straight").reset(options={"pose": (5.0, 2.05, 0.0)})


def test_state_round_trip_continues_identically() -> None:
    env = RobotObstacleAvoidance()
    env.reset(seed=3)
    for _ in range(5):
        env.step(np.array([0.2, 0.3]))
    state, gen = env.get_state(), env.np_random.bit_generator.state
    a = [env.step(np.array([0.1 * k, 0.4]))[:3] for k in range(-3, 4)]
    other = RobotObstacleAvoidance()
    other.reset(seed=99)
    other.set_state(state)
    other.np_random.bit_generator.state = gen
    b = [other.step(np.array([0.1 * k, 0.4]))[:3] for k in range(-3, 4)]
    for (o1, r1, t1), (o2, r2, t2) in zip(a, b, strict=True):
        assert np.array_equal(o1, o2) and r1 == r2 and t1 == t2
    assert np.array_equal(env.path, other.path)


def test_pictures() -> None:
    env = RobotWallFollowing("wall_curved", render_mode="rgb_array")
    env.reset(seed=0)
    img = env.render()
    assert img.shape == (400, 400, 3) and img.dtype == np.uint8
    assert (img == 30).all(axis=2).sum() > 100  # walls drawn
    text = RobotGoalSeeking(render_mode="ansi")
    text.reset(seed=0)
    out = text.render()
    assert "R" in out and "T" in out and "#" in out
    assert len(arc(0, 0, 1, 0, math.pi, 8)) == 8


def test_collisions_count_contact_events_not_steps() -> None:
    env = RobotWallFollowing("wall_straight")  # the paper ends only goal seeking at a collision
    env.reset(options={"pose": (5.0, 2.25, -math.pi / 2)})  # facing the wall at y = 2, 0.05 m from it
    for _ in range(3):  # pressing on the wall: one contact, three penalized steps
        _, r, term, _, info = env.step(np.array([0.0, 0.4]))
        assert info["collision"] and r == -2 and not term
    assert info["collisions"] == 1
    _, _, _, _, info = env.step(np.array([0.0, 0.0]))  # standing still: contact ends
    assert not info["collision"] and info["collisions"] == 1
    _, _, _, _, info = env.step(np.array([0.0, 0.4]))  # a new contact
    assert info["collisions"] == 2
    assert RobotObstacleAvoidance().terminate_on_collision is False
    assert RobotGoalSeekingDiscrete().terminate_on_collision is True  # §III.A: "strikes the limits"


def test_cone_sensor_is_the_nearest_obstacle_in_the_beam() -> None:
    rng = np.random.default_rng(0)
    for _ in range(40):  # random walls and discs around the origin, against a dense fan of rays
        seg = rng.uniform(-3.0, 3.0, (6, 4))
        circ = np.column_stack([rng.uniform(-3.0, 3.0, (4, 2)), rng.uniform(0.1, 0.6, 4)])
        circ = circ[np.hypot(circ[:, 0], circ[:, 1]) > circ[:, 2] + 0.05]
        axis, half = rng.uniform(-math.pi, math.pi), rng.uniform(0.02, math.pi / 4)
        fan = np.linspace(axis - half, axis + half, 20001)
        dense = cast_rays(np.zeros(2), fan, seg, circ, 5.0).min()
        cone = cone_distance(np.zeros(2), axis, half, seg, circ, 5.0)
        assert cone <= dense + 1e-12 and cone == pytest.approx(dense, abs=2e-3)
    wall = np.array([[-5.0, 1.0, 5.0, 1.0]])  # y = 1: the ray straight up reads 1
    assert cone_distance(np.zeros(2), math.pi / 2, 1e-9, wall, no_circles(), 5.0) == pytest.approx(1.0)
    # a wall off the sensor's axis: one ray misses it, a 30° beam sees its near end
    stub = np.array([[1.0, 0.4, 2.0, 0.4]])
    assert cast_rays(np.zeros(2), np.zeros(1), stub, no_circles(), 5.0)[0] == 5.0
    assert cone_distance(np.zeros(2), 0.0, math.radians(15), stub, no_circles(), 5.0) == pytest.approx(
        0.4 / math.sin(math.radians(15)))
    with pytest.raises(ConfigError, match="not both"):
        RobotParams(sensor_rays=3, sensor_cone=0.3, sensor_beam=0.2)
    assert RobotParams().sensor_beam == DEFAULT_SENSOR_BEAM
    assert RobotParams(sensor_rays=3, sensor_cone=0.3).sensor_beam == 0
