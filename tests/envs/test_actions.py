"""Actions are checked at the env boundary: every world refuses what its action space does not hold.

Before: the robot worlds took NaN and ``None`` (the pose became NaN for the rest of the
episode); every Discrete world truncated 1.7 to 1; the PettingZoo soccer env turned a
missing action into 0, took −1, 128 and 1.7 with 128 actions, raised IndexError for 7 with
4 actions and a bare AssertionError before ``reset()``; ``parallel_env(max_episode_ticks=1.5)
.reset()`` never returned.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import gymnasium
import numpy as np
import pytest
from gymnasium.error import ResetNeeded

import fuzzyrl  # noqa: F401  (registers the worlds)
from fuzzyrl.envs.bandits import AssociativeBandit, BernoulliBandit
from fuzzyrl.envs.grid.changing_maze import BlockingMaze
from fuzzyrl.envs.grid.cliff import CliffWorld
from fuzzyrl.envs.grid.maze import MazeWorld
from fuzzyrl.envs.grid.poole import PooleGridWorld
from fuzzyrl.envs.kick.env import RoboCupKickEnv
from fuzzyrl.envs.perception import AliasingWorld
from fuzzyrl.envs.plant import SwitchingPlant
from fuzzyrl.envs.robot.goal_seeking import RobotGoalSeeking, RobotGoalSeekingDiscrete
from fuzzyrl.envs.robot.obstacle_avoidance import RobotObstacleAvoidance
from fuzzyrl.envs.robot.wall_following import RobotWallFollowing
from fuzzyrl.envs.soccer import parallel_env
from fuzzyrl.envs.soccer.env import SimpleSoccerEnv
from fuzzyrl.errors import ActionError, ConfigError

DISCRETE: dict[str, Callable[[], Any]] = {
    "cliff": CliffWorld, "maze": MazeWorld, "poole": PooleGridWorld, "blocking": BlockingMaze,
    "bernoulli": BernoulliBandit, "associative": AssociativeBandit, "plant": SwitchingPlant,
    "aliasing": AliasingWorld, "kick": RoboCupKickEnv, "robot-discrete": RobotGoalSeekingDiscrete,
    "soccer-128": SimpleSoccerEnv, "soccer-4": lambda: SimpleSoccerEnv(actions=4),
    "soccer-python": lambda: SimpleSoccerEnv(engine="python"),
}  # fmt: skip
TABULAR = ("cliff", "maze", "poole", "blocking", "bernoulli", "associative")
BOX: dict[str, Callable[[], Any]] = {
    "goal-seeking": RobotGoalSeeking, "wall-following": RobotWallFollowing,
    "obstacle-avoidance": RobotObstacleAvoidance,
}  # fmt: skip


def _not_in(n: int) -> list[Any]:
    return [1.7, 1.0, np.float64(0.0), -1, n, 2**70, None, "0", math.nan, np.bool_(True), [0], np.array([0]),
            np.array(0.5)]  # fmt: skip


@pytest.mark.parametrize("name", sorted(DISCRETE))
def test_discrete_worlds_refuse_what_their_space_does_not_hold(name: str) -> None:
    env = DISCRETE[name]()
    n = int(env.action_space.n)
    if name in TABULAR:  # a tabular world's state is defined from construction (s may be set directly)
        env.step(0)
    else:
        with pytest.raises(ResetNeeded, match=rf"{type(env).__name__}.step: call reset\(\) before step\(\)"):
            env.step(0)
    env.reset(seed=0)
    for bad in _not_in(n):
        assert not env.action_space.contains(bad) or isinstance(bad, np.ndarray)
        with pytest.raises(ActionError, match=rf"{type(env).__name__}.*action .* is not in the action space "
                                              rf"Discrete\({n}\)"):  # fmt: skip
            env.step(bad)
    for good in (n - 1, np.int64(0), np.array(0, dtype=np.int32)):  # what Discrete.contains takes
        _, _, term, trunc, _ = env.step(good)
        if term or trunc:
            env.reset()
    assert issubclass(ActionError, ValueError)


@pytest.mark.parametrize("name", sorted(BOX))
def test_box_worlds_refuse_non_finite_and_misshapen_actions(name: str) -> None:
    env = BOX[name]()
    with pytest.raises(ResetNeeded):
        env.step(env.action_space.sample())
    env.reset(seed=0)
    size = env.action_space.shape[0]
    pose = env.unwrapped.pose
    for bad in ([math.nan] * size, [math.inf] * size, [-math.inf] + [0.0] * (size - 1), None, "x", [0.1] * (size + 1),
                [[0.1] * size] * 2, {"steer": 0.1}):  # fmt: skip
        with pytest.raises(ActionError, match=rf"{type(env).__name__}.step: action .* (not finite|number)"):
            env.step(bad)
    assert env.unwrapped.pose == pose and all(math.isfinite(p) for p in pose)  # nothing moved


@pytest.mark.parametrize("name", sorted(BOX))
def test_box_actions_outside_the_bounds_are_clipped_as_documented(name: str) -> None:
    space = BOX[name]().action_space
    far = np.where(np.arange(space.shape[0]) % 2 == 0, 10.0, -10.0) * np.maximum(np.abs(space.high), 1.0)
    poses = []
    for action in (far, np.clip(far, space.low, space.high)):
        env = BOX[name]()
        env.reset(seed=4)
        obs, *_ = env.step(action)
        poses.append((env.unwrapped.pose, np.asarray(obs).tolist()))
    assert poses[0] == poses[1]


def test_the_parallel_soccer_env_checks_every_action() -> None:
    env = parallel_env(red=[1, 2])
    with pytest.raises(ResetNeeded, match=r"SimpleSoccerParallelEnv.step: call reset\(\) before step\(\)"):
        env.step({})
    _, infos = env.reset(seed=0)
    deciding = next(a for a, i in infos.items() if i["deciding"])
    other = next(a for a in env.agents if a != deciding)
    with pytest.raises(ActionError, match=rf"{deciding!r} decides now .* has no action"):
        env.step({other: 0})
    for bad in (-1, 128, 1.7, None, "3"):
        with pytest.raises(ActionError, match=r"is not in the action space Discrete\(128\)"):
            env.step({deciding: bad, other: 0})
        with pytest.raises(ActionError, match=r"is not in the action space Discrete\(128\)"):
            env.step({deciding: 0, other: bad})
    with pytest.raises(ActionError, match=r"'blue_1' is not a live agent"):
        env.step({deciding: 0, "blue_1": 0})
    with pytest.raises(ActionError, match="must be a dict"):
        env.step([0, 0])
    env.step({deciding: 5, other: 0})
    four = parallel_env(red=[1], actions=4)
    _, infos = four.reset(seed=0)
    with pytest.raises(ActionError, match=r"action 7 is not in the action space Discrete\(4\)"):
        four.step({"red_1": 7})
    four.step({"red_1": 3})


@pytest.mark.parametrize("ticks", [1.5, 0, -3, True, "100", None])
def test_the_parallel_soccer_env_checks_its_episode_length(ticks: Any) -> None:
    with pytest.raises(ConfigError, match=r"max_episode_ticks=.* must be an integer ≥ 1"):
        parallel_env(max_episode_ticks=ticks)


def test_the_vector_tabular_env_refuses_fractional_actions() -> None:
    envs = gymnasium.make_vec("fuzzyrl/CliffWorld-v0", num_envs=3)
    with pytest.raises(ResetNeeded):
        envs.step(np.zeros(3, dtype=np.int64))
    envs.reset(seed=0)
    for bad in (np.array([1.7, 0.0, 0.0]), [0, 1], [0, 0, None], np.array([0, 4, 0])):
        with pytest.raises(ActionError, match="TabularVectorEnv.step: actions"):
            envs.step(bad)
    envs.step([0, 1, 2])
    envs.step(np.array([3, 0, 1], dtype=np.int32))


def test_the_discrete_check_costs_little() -> None:
    """The per-step price of the checks on a tabular world's hot path stays small."""
    import timeit

    env = CliffWorld()
    env.reset(seed=0)
    per_step = min(timeit.repeat(lambda: env.step(1), number=20_000, repeat=3)) / 20_000
    assert per_step < 20e-6, f"{per_step * 1e6:.1f} µs per step"


HALF: Any = 0.5


@pytest.mark.parametrize(
    ("make", "match"),
    [
        (lambda: AliasingWorld(height=2000, width=2000), r"4,000,000 cells; at most 1,000,000"),
        (lambda: AssociativeBandit(patterns=[[0.0]] * 2000, success=[[0.5, 0.5]] * 2000), r"2,000 patterns; at most"),
        (lambda: parallel_env(max_episode_ticks=2.5), r"max_episode_ticks=2.5"),
        (lambda: SimpleSoccerEnv(max_episode_ticks=HALF), r"max_episode_ticks=0.5"),
    ],
)
def test_sizes_that_loops_and_allocations_follow_are_checked_when_built(make: Callable[[], Any], match: str) -> None:
    with pytest.raises(ConfigError, match=match):
        make()
