"""Obstacle avoidance and goal seeking (Cherroun & Boumehraz 2012 §III.C), and the goal-seeking blend.

:class:`RobotObstacleAvoidance` is the world; :class:`GoalSeekingBlend` is the robot's
prior goal-seeking behaviour fused with the learned avoidance behaviour.  The paper learns
avoidance "without prior knowledge" on the wall-following premises (three distances) with
reward eq. 13, which says nothing about the target; yet its robot "moves in the direction of
the target".  We read that as two behaviours: the goal-seeking controller of §III.A steers
when the way it wants to go is free, the learned avoidance controller when it is not::

    steering = f·goal(E_pos, E_ang) + (1 − f)·avoid(d),   velocity = f·v_max + (1 − f)·v_avoid
    f = μ_Far(d_front) · (1 − w + w·μ_Far(d_side)),   w = |goal| / max_steer

where ``d_side`` is the sensor on the side the goal controller turns to (left for a left
turn) and Fig. 6's Far set rises from 0 at 0.4 m to 1 at 1.0 m.  Walls beside a robot that
goes straight do not switch goal seeking off (in a 1.6 m corridor both side sensors read
about 0.6 m, Far 0.33; a product over all three sensors, our first version, gave f ≈ 0.1 and
the robot circled).  The blend is an action wrapper, so any learner can drive it.
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from fuzzyrl import validation as v
from fuzzyrl.envs.actions import box_action
from fuzzyrl.envs.robot.base import RobotEnv
from fuzzyrl.envs.robot.rewards import obstacle_avoidance_reward
from fuzzyrl.envs.robot.robot import RobotParams
from fuzzyrl.envs.robot.wall_following import command_steer_speed, steer_speed_box
from fuzzyrl.envs.robot.worlds import Scenario
from fuzzyrl.errors import ConfigError

__all__ = ["GoalSeekingBlend", "RobotObstacleAvoidance", "far_membership"]


class RobotObstacleAvoidance(RobotEnv):
    """
    Obstacle avoidance and goal seeking: Cherroun & Boumehraz (2012) §III.C.

    ## Description
    A disc robot (radius 0.2 m) must reach a target through obstacles without touching
    them.  It senses the distances to its front, right and left (as in
    `RobotWallFollowing`) and its errors to the target, and chooses a steering angle and a
    velocity.  Scenarios: `obstacle_field` (Figs. 9–10), `corridor` (Fig. 11),
    `wall_to_target` (Fig. 12).  Wrap it in `GoalSeekingBlend` to add the goal-seeking
    behaviour to a learned avoidance behaviour.

    ## Action Space
    `Box([−π/4, 0], [π/4, 0.4], (2,), float64)`: `[steering, velocity]`.

    ## Observation Space
    `Box([0, 0, 0, 0, −π], [2, 2, 2, d, π], (5,), float64)`:
    `[d_front, d_right, d_left, E_pos, E_ang]`, `d` the field's diagonal.

    ## Starting State
    Uniform in the scenario's start boxes; or `reset(options={"pose": (x, y, heading)})`.

    ## Rewards
    Cherroun & Boumehraz 2012 eq. 13: −4 on a collision; −1 if a distance decreased and is below the safety
    distance `safety` (0.5 m); 0 otherwise.

    ## Episode End
    Terminated at the target (E_pos ≤ 0.4 m); a collision ends the episode only with
    `terminate_on_collision=True` (else the robot stays put and goes on; the paper ends only
    goal seeking at a collision).  Registered with `max_episode_steps=400`.

    ## Information
    `{"pose": (x, y, heading), "collision": bool, "collisions": int, "E_pos": float,
    "E_ang": float, "target_reached": bool, "distances": (d_front, d_right, d_left)}`.

    ## Arguments
    | argument | default | meaning |
    |----------|---------|---------|
    | `scenario` | `"obstacle_field"` | a scenario name or a `Scenario` with a target |
    | `safety` | 0.5 | m, eq. 13 |
    | `robot` | `None` | `RobotParams` (or a dict of its fields) |
    | `terminate_on_collision` | `False` | end the episode at a collision |
    | `render_mode` | `None` | `"ansi"`, `"rgb_array"` or `"human"` (a pygame window) |

    ## References
    L. Cherroun, M. Boumehraz, *Q-learning and fuzzy Q-learning for mobile robot navigation*,
    IJSEI 1(2), 2012, §III.C, eq. 13, Figs. 9–12.

    ## Version History
    - v0: initial version.  Revised in place: each sensor a 30° beam (was one ray), `collisions`
      counts contact events (was blocked steps), no episode end at a collision by default.
    """

    uses_sensors = True
    needs_target = True

    def __init__(self, scenario: str | Scenario = "obstacle_field", safety: float = 0.5,
                 render_mode: str | None = None, robot: RobotParams | dict[str, Any] | None = None,
                 **kwargs: Any) -> None:
        kwargs.setdefault("terminate_on_collision", False)  # the paper ends only goal seeking at a collision
        super().__init__(scenario, render_mode, robot, **kwargs)
        p = self.params
        self.safety = v.check_range("safety", safety, 0.0, p.max_range, where="RobotObstacleAvoidance")
        diag = float(np.hypot(self.world.width, self.world.height))
        self.observation_space = spaces.Box(np.array([0.0, 0.0, 0.0, 0.0, -np.pi]),
                                            np.array([p.max_range, p.max_range, p.max_range, diag, np.pi]),
                                            dtype=np.float64)
        self.action_space = steer_speed_box(p)

    def _command(self, action: Any) -> tuple[float, float]:
        steer, speed = box_action("RobotObstacleAvoidance", action, self.action_space, clip=True)
        return steer, speed

    def _observation(self) -> np.ndarray:
        d = self.distances
        return np.array([d[0], d[1], d[2], self.e_pos, self.e_ang])

    def _reward(self, e_pos0: float, e_ang0: float, d0: np.ndarray) -> float:
        return obstacle_avoidance_reward(self.collided, d0, self.distances, self.safety)

    def _extra_info(self) -> dict[str, Any]:
        d = self.distances
        return {"E_pos": float(self.e_pos), "E_ang": float(self.e_ang), "target_reached": bool(self.reached),
                "distances": (float(d[0]), float(d[1]), float(d[2]))}


def far_membership(d: Any, near: float, far: float) -> Any:
    """Fig. 6's Far membership: 0 up to ``near``, 1 from ``far``, linear between."""
    return np.clip((np.asarray(d, dtype=np.float64) - near) / (far - near), 0.0, 1.0)


class GoalSeekingBlend(gym.ActionWrapper[Any, Any, Any]):
    """Fuse the learner's avoidance action with the goal-seeking fuzzy controller (see the
    module docstring).  ``goal_system`` defaults to the builtin ``robot_goal_seeking``
    rule base; ``near``/``far`` are the Far set's feet (Fig. 6, 0.4 and 1.0 m).
    ``last_share`` is the goal controller's share ``f`` of the last action, and the step's info
    gets ``"learned_share"``: ``1 − f``, the learned action's part in it (a learner may weight
    its credit by it, e.g. ``FuzzyQLearning(credit="learned_share")``);
    ``full_control_collisions`` counts the contact events of steps it steered alone (``f = 1``)."""

    def __init__(self, env: gym.Env[Any, Any], goal_system: Any = None, near: float = 0.4, far: float = 1.0) -> None:
        super().__init__(env)
        from fuzzyrl.fuzzy import load_builtin

        self.goal_system = goal_system if goal_system is not None else load_builtin("robot_goal_seeking")
        if tuple(self.goal_system.input_names) != ("E_pos", "E_ang"):
            raise ConfigError(f"GoalSeekingBlend: goal_system inputs are {self.goal_system.input_names}, "
                              "expected (E_pos, E_ang)")
        self.output = self.goal_system.output_names[0]
        self.near, self.far = v.check_range("near", near, 0.0, where="GoalSeekingBlend"), float(far)
        if not self.far > self.near:
            raise ConfigError(f"GoalSeekingBlend: far={far!r} must exceed near={near!r}")
        self.last_share = 1.0
        self.full_control_collisions = 0

    def step(self, action: Any) -> tuple[Any, Any, bool, bool, dict[str, Any]]:
        before = int(self.env.unwrapped.collisions)  # type: ignore[attr-defined]  # a robot world's contact events
        obs, r, term, trunc, info = self.env.step(self.action(action))
        if int(info["collisions"]) > before and self.last_share >= 1.0:
            self.full_control_collisions += 1
        info["learned_share"] = 1.0 - self.last_share
        return obs, r, term, trunc, info

    def share(self, distances: np.ndarray, goal: float, max_steer: float) -> float:
        """The goal controller's share ``f`` for readings ``[d_front, d_right, d_left]``."""
        mu = far_membership(distances, self.near, self.far)
        w = min(abs(goal) / max_steer, 1.0)
        side = mu[2] if goal > 0.0 else mu[1]
        return float(mu[0] * (1.0 - w + w * side))

    def action(self, action: Any) -> np.ndarray:
        from fuzzyrl.fuzzy import infer

        u: Any = self.env.unwrapped
        steer, speed = command_steer_speed(action)
        goal = float(infer(self.goal_system, {"E_pos": u.e_pos, "E_ang": u.e_ang})[self.output])
        f = self.share(u.distances, goal, u.params.max_steer)
        self.last_share = f
        return np.array([f * goal + (1.0 - f) * steer, f * u.params.max_speed + (1.0 - f) * speed])
