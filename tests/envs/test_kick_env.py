"""The kick task: the 20-point grid, kick-to-point planning, the env's episodes, determinism,
and the fuzzy reward wiring."""

from __future__ import annotations

import gymnasium
import numpy as np
import pytest

import fuzzyrl  # noqa: F401  (registers the envs)
from fuzzyrl.envs.kick import KickGrid, RoboCupKickEnv, ServerParams, kick_features, kick_outcome_features
from fuzzyrl.envs.kick.planner import final_kick, kick_cycle, kick_to_point
from fuzzyrl.envs.kick.server import ball_step, kick_acceleration
from fuzzyrl.errors import ConfigError
from fuzzyrl.fuzzy import infer, load_builtin
from fuzzyrl.rewards import FuzzyRewardWrapper

P = ServerParams()


def test_grid_has_20_points_inside_the_ring() -> None:
    g = KickGrid(P)
    pts = g.points()
    assert pts.shape == (20, 2)
    r = np.hypot(pts[:, 0], pts[:, 1])
    np.testing.assert_allclose(np.unique(r.round(6)), [0.455, 0.595, 0.735, 0.875, 1.015])
    ang = np.rad2deg(np.arctan2(pts[:, 1], pts[:, 0]))
    np.testing.assert_allclose(ang[:4], [-135, -45, 45, 135])
    assert g.cell(pts).tolist() == list(range(20))
    assert g.cell([[0.0, 1.2]]).tolist() == [-1]
    assert g.cell([[0.39, 0.001]]).tolist() == [2] and g.cell([[1.08, -0.001]]).tolist() == [17]
    assert g.n_states == 241 and g.gone_state == 240
    assert g.velocity_grade([[0, 0], [1.0, 0.3], [-0.3, -0.3]]).tolist() == [4, 11, 0]
    with pytest.raises(ConfigError, match="vx_edges"):
        KickGrid(P, vx_edges=(1.0, 0.0))


def test_kick_to_point_lands_on_the_point_without_noise() -> None:
    g = KickGrid(P)
    pts = g.points()
    landed = 0
    for i in range(20):
        for j in range(20):
            for vel in (np.zeros(2), np.array([0.3, -0.2])):
                power, direction, ok = kick_to_point(pts[i], vel, pts[j], P)
                acc, _ = kick_acceleration(pts[i], vel, power, direction, P)
                p, _, _ = ball_step(pts[i], vel, acc, P)
                if ok[0]:
                    landed += 1
                    np.testing.assert_allclose(p[0], pts[j], atol=1e-9)
                else:
                    assert power[0] == pytest.approx(100.0)
    assert landed > 600  # most of the 800 (start, target, velocity) cases are reachable


def test_final_kick_reaches_top_speed_with_a_good_run_up() -> None:
    vel = np.array([0.6, 0.0])
    pos = np.array([0.322, 0.322])
    power, direction = final_kick(pos, vel, P)
    acc, _ = kick_acceleration(pos, vel, power, direction, P)
    _, _, move = ball_step(pos, vel, acc, P)
    np.testing.assert_allclose(move[0], [3.0, 0.0], atol=1e-9)
    # a still ball straight ahead, touching: one full-power kick gives 2.7
    power, direction = final_kick([0.385, 0.0], [0.0, 0.0], P)
    assert power[0] == pytest.approx(100.0) and direction[0] == pytest.approx(0.0)


def test_kick_cycle_equals_the_two_batch_calls() -> None:
    pos, vel, tgt = np.array([-0.5, 0.4]), np.array([0.2, 0.1]), np.array([0.4, 0.3])
    p1, v1, m1 = kick_cycle(P.vector(), pos, vel, False, tgt, np.random.default_rng(11))
    rng = np.random.default_rng(11)
    power, direction, _ = kick_to_point(pos, vel, tgt, P)
    acc, _ = kick_acceleration(pos, vel, power, direction, P, rng)
    p2, v2, m2 = ball_step(pos, vel, acc, P, rng)
    np.testing.assert_array_equal(p1, p2[0])
    np.testing.assert_array_equal(v1, v2[0])
    np.testing.assert_array_equal(m1, m2[0])


def test_two_kick_plan_succeeds_and_a_single_kick_does_not() -> None:
    env = RoboCupKickEnv(noise=False)
    env.reset(seed=0)
    env.ball_pos = env.points[3].copy()  # behind-left, nearest grade
    obs, r, term, trunc, info = env.step(2)  # onto the front-left point
    assert not term and info["distance"] == pytest.approx(0.455) and info["direction_error"] == pytest.approx(0)
    obs, r, term, trunc, info = env.step(env.final_action)
    assert term and r == 1.0 and info["success"] and info["ball_speed"] == pytest.approx(3.0)
    assert obs == 240 and info["distance"] == pytest.approx(0.455) and info["kicks"] == 2
    env.reset(seed=0)
    env.ball_pos = env.points[2].copy()
    *_, r, term, _, info = env.step(env.final_action)
    assert term and r == 0.0 and info["ball_speed"] == pytest.approx(2.7 * (1 - 0.0625 - 0.025))


def test_lost_ball_and_truncation() -> None:
    env = RoboCupKickEnv(noise=False, max_kicks=2)
    env.reset(seed=1)
    env.ball_pos, env.ball_vel = np.array([1.0, 0.0]), np.array([2.9, 0.0])  # too fast to keep
    obs, r, term, trunc, info = env.step(0)
    assert term and obs == 240 and r == 0.0 and info["distance"] > P.kickable_area
    assert env.step(0)[2]  # stepping a finished episode stays terminal
    env.reset(seed=1)
    env.ball_pos = env.points[0].copy()
    env.step(4)
    *_, term, trunc, _ = env.step(0)
    assert trunc and not term


def test_same_seed_same_episode_and_noise_matters() -> None:
    def roll(seed: int, noise: bool = True) -> list[tuple]:
        env = gymnasium.make("fuzzyrl/RoboCupKick-v0", noise=noise)
        out = [env.reset(seed=seed)[0]]
        for a in [3, 7, 20, 1, 2, 20, 20, 5]:
            obs, r, term, trunc, info = env.step(a)
            out.append((obs, r, info["ball_speed"]))
            if term or trunc:
                out.append(env.reset()[0])
        return out

    assert roll(4) == roll(4)
    assert roll(4) != roll(5)
    env = RoboCupKickEnv()
    env.reset(seed=2)
    state = env.get_state()
    a = env.step(20)
    env.set_state(state)
    assert env.get_state() == state and a[0] == 240


def test_fuzzy_reward_wiring() -> None:
    base = RoboCupKickEnv(noise=False)
    env = FuzzyRewardWrapper(base, load_builtin("kick_reward"), kick_features)
    env.reset(seed=0, options={"ball_pos": base.points[3]})  # behind-left, nearest grade
    _, r1, _, _, info1 = env.step(2)  # onto the front-left point: distance 0.455 m, angle 45 degrees
    _, r2, _, _, info2 = env.step(base.final_action)  # 3.0 m/cycle along +x
    assert info1["kickable"] and info1["angle"] == pytest.approx(45.0) and not info2["kickable"]
    # by hand: Near(0.455) = 1 - 0.455/1.085, Mid = 0.455/1.085, Small(45) = Medium(45) = 1/2;
    # Near rows conclude Medium (0), Mid rows Low (-1), the strengths sum to 1
    assert r1 == pytest.approx(-0.455 / 1.085) and info1["fuzzy_reward"] == r1
    assert r2 == pytest.approx(1.0) and info2["env_reward"] == 1.0 and info1["env_reward"] == 0.0
    # a ball that has left is at least at the edge of reach: a feeble kick is graded like the edge (Low)
    assert kick_features(None, {**info2, "ball_speed": 0.2})["distance"] == P.kickable_area
    # the ablation grades each kick's outcome from the same infos
    outcome = load_builtin("kick_reward_outcome")
    ablation = FuzzyRewardWrapper(RoboCupKickEnv(noise=False), outcome, kick_outcome_features)
    ablation.reset(seed=0, options={"ball_pos": base.points[3]})
    for info in (ablation.step(2)[4], ablation.step(base.final_action)[4]):
        expect = infer(outcome, {"distance": info["distance"], "speed_error": info["speed_error"],
                                 "direction_error": info["direction_error"]})["reward"]
        assert info["fuzzy_reward"] == pytest.approx(expect)


def test_reset_places_the_ball_and_refuses_a_ball_out_of_reach() -> None:
    env = RoboCupKickEnv(noise=False)
    obs, info = env.reset(seed=0, options={"ball_pos": (0.5, 0.2), "ball_vel": (0.1, 0.0)})
    assert env.ball_pos.tolist() == [0.5, 0.2] and env.ball_vel.tolist() == [0.1, 0.0]
    assert obs == env.grid.state_1(env.ball_pos, env.ball_vel) and info["kickable"]
    assert info["distance"] == pytest.approx(np.hypot(0.5, 0.2))
    with pytest.raises(ValueError, match=r"ball_pos=\(2.0, 0.0\) is not in the kickable ring"):
        env.reset(options={"ball_pos": (2.0, 0.0)})
