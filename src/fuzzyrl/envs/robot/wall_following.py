"""Wall following (Cherroun & Boumehraz 2012 §III.B): keep along a wall on the left without touching it."""

from __future__ import annotations

from typing import Any

import numpy as np
from gymnasium import spaces

from fuzzyrl import validation as v
from fuzzyrl.envs.actions import box_action
from fuzzyrl.envs.robot.base import RobotEnv
from fuzzyrl.envs.robot.rewards import wall_following_reward
from fuzzyrl.envs.robot.robot import RobotParams
from fuzzyrl.envs.robot.worlds import Scenario

__all__ = ["RobotWallFollowing", "steer_speed_box"]


def steer_speed_box(params: RobotParams) -> spaces.Box:
    """``Box([−max_steer, 0], [max_steer, max_speed])``: steering angle and velocity."""
    return spaces.Box(np.array([-params.max_steer, 0.0]), np.array([params.max_steer, params.max_speed]),
                      dtype=np.float64)


def command_steer_speed(action: Any) -> tuple[float, float]:
    a = np.asarray(action, dtype=np.float64).reshape(-1)
    return float(a[0]), float(a[1])


class RobotWallFollowing(RobotEnv):
    """
    Wall following with three distance sensors: Cherroun & Boumehraz (2012) §III.B.

    ## Description
    A disc robot (radius 0.2 m) starts beside a wall, the wall on its left (as the paper's
    Table III follows it), and should follow it without collision.  It senses the distance
    to the nearest obstacle in three directions, front, right and left (each a range sensor
    with a beam, `RobotParams.sensor_beam`, default 30°; `sensor_beam=0` for one ray each;
    range 2 m, measured from its edge) and chooses a steering angle and a velocity.
    Scenarios (`scenario`):
    `wall_straight`, `wall_corner` (convex corners), `wall_room` (concave corners),
    `wall_curved`, `wall_polygon` (see :mod:`fuzzyrl.envs.robot.worlds`).

    ## Action Space
    `Box([−π/4, 0], [π/4, 0.4], (2,), float64)`: `[steering, velocity]` — heading change
    over the 0.5 s step (positive = left) and speed in m/s; values outside are clipped.

    ## Observation Space
    `Box(0, 2, (3,), float64)`: `[d_front, d_right, d_left]` in metres.

    ## Starting State
    Uniform in the scenario's start box beside the wall, heading within ±0.3 rad of the
    wall's direction; or `reset(options={"pose": (x, y, heading)})`.

    ## Rewards
    Cherroun & Boumehraz 2012 eq. 12: −2 on a collision; −1 if any distance < `d_min` (0.25 m); 0 otherwise.

    ## Episode End
    Not at a collision by default (the robot stays put and goes on; the paper ends only goal
    seeking at a collision): `terminate_on_collision=True` ends it there.  Registered with
    `max_episode_steps=400`.

    ## Information
    `{"pose": (x, y, heading), "collision": bool, "collisions": int,
    "distances": (d_front, d_right, d_left)}`.

    ## Arguments
    | argument | default | meaning |
    |----------|---------|---------|
    | `scenario` | `"wall_corner"` | a scenario name or a `Scenario` |
    | `d_min` | 0.25 | m, eq. 12 |
    | `robot` | `None` | `RobotParams` (or a dict of its fields) |
    | `terminate_on_collision` | `False` | end the episode at a collision |
    | `render_mode` | `None` | `"ansi"`, `"rgb_array"` or `"human"` (a pygame window) |

    ## References
    L. Cherroun, M. Boumehraz, *Q-learning and fuzzy Q-learning for mobile robot navigation*,
    IJSEI 1(2), 2012, §III.B, eq. 12, Figs. 6–8.

    ## Version History
    - v0: initial version.  Revised in place: each sensor a 30° beam (was one ray), `collisions`
      counts contact events (was blocked steps), no episode end at a collision by default.
    """

    uses_sensors = True

    def __init__(self, scenario: str | Scenario = "wall_corner", d_min: float = 0.25, render_mode: str | None = None,
                 robot: RobotParams | dict[str, Any] | None = None, **kwargs: Any) -> None:
        kwargs.setdefault("terminate_on_collision", False)  # the paper ends only goal seeking at a collision
        super().__init__(scenario, render_mode, robot, **kwargs)
        self.d_min = v.check_range("d_min", d_min, 0.0, self.params.max_range, where="RobotWallFollowing")
        self.observation_space = spaces.Box(0.0, self.params.max_range, shape=(3,), dtype=np.float64)
        self.action_space = steer_speed_box(self.params)

    def _command(self, action: Any) -> tuple[float, float]:
        steer, speed = box_action("RobotWallFollowing", action, self.action_space, clip=True)
        return steer, speed

    def _observation(self) -> np.ndarray:
        return self.distances.copy()

    def _reward(self, e_pos0: float, e_ang0: float, d0: np.ndarray) -> float:
        return wall_following_reward(self.collided, self.distances, self.d_min)

    def _extra_info(self) -> dict[str, Any]:
        d = self.distances
        return {"distances": (float(d[0]), float(d[1]), float(d[2]))}
