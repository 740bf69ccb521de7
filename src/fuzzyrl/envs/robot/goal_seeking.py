"""Goal seeking (Cherroun & Boumehraz 2012 §II.B and §III.A): reach the target, tabular or continuous."""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np
from gymnasium import spaces

from fuzzyrl import validation as v
from fuzzyrl.envs.actions import box_action, discrete_action
from fuzzyrl.envs.robot.base import RobotEnv
from fuzzyrl.envs.robot.rewards import goal_seeking_reward
from fuzzyrl.envs.robot.robot import RobotParams
from fuzzyrl.envs.robot.sectors import sector_grid
from fuzzyrl.envs.robot.worlds import Scenario
from fuzzyrl.errors import ConfigError

__all__ = ["ACTION_TURNS", "RobotGoalSeeking", "RobotGoalSeekingDiscrete", "action_turns"]

#: the heading change of each discrete action at the default turn angle (radians, + = left)
ACTION_TURNS: dict[int, tuple[float, ...]] = {
    3: (0.0, -math.pi / 8, math.pi / 8),
    5: (0.0, -math.pi / 8, math.pi / 8, -math.pi / 4, math.pi / 4),
}
TURN_ANGLE = math.pi / 8
ANGLE_TOLERANCE = math.radians(5.0)
REWARD_MODES = ("every_step", "end")


def action_turns(n_actions: int, turn: float) -> tuple[float, ...]:
    """Advance, turn right, turn left by ``turn`` (and by ``2·turn`` for 5 actions)."""
    return (0.0, -turn, turn) if n_actions == 3 else (0.0, -turn, turn, -2.0 * turn, 2.0 * turn)


class _GoalSeeking(RobotEnv):
    needs_target = True

    def __init__(self, scenario: str | Scenario, render_mode: str | None, robot: RobotParams | dict[str, Any] | None,
                 angle_tolerance: float, reward_mode: str = "every_step", **kwargs: Any) -> None:
        super().__init__(scenario, render_mode, robot, **kwargs)
        where = type(self).__name__
        self.angle_tolerance = v.check_range("angle_tolerance", angle_tolerance, 0.0, math.pi, where=where)
        self.reward_mode = v.check_choice("reward_mode", reward_mode, REWARD_MODES, where)

    def _reward(self, e_pos0: float, e_ang0: float, d0: np.ndarray) -> float:
        r = goal_seeking_reward(self.reached, self.collided, e_pos0, self.e_pos, e_ang0, self.e_ang,
                                self.angle_tolerance)
        if self.reward_mode == "end" and not (self.reached or self.collided):
            return 0.0
        return r

    def _extra_info(self) -> dict[str, Any]:
        return {"E_pos": float(self.e_pos), "E_ang": float(self.e_ang), "target_reached": bool(self.reached)}


class RobotGoalSeekingDiscrete(_GoalSeeking):
    """
    Goal seeking with tabular Q-learning: Cherroun & Boumehraz (2012) §II.B, Table I.

    ## Description
    A disc robot (radius 0.2 m) in a 10 × 10 m field walled all round must reach the target
    at (7, 7).  It sees only which sector of E_ang × E_pos it is in (E_pos: distance to the
    target; E_ang: angle from its heading to the target) and moves at constant speed
    (0.4 m/s, 0.5 s steps) while turning.  See :mod:`fuzzyrl.envs.robot.robot` for the
    kinematics and :mod:`fuzzyrl.envs.robot.sectors` for the sector boundaries.

    ## Action Space
    `Discrete(3)` (or `Discrete(5)` with `n_actions=5`): each action turns the heading by a
    fixed angle (`turn_angle`, default π/8), then the robot advances 0.2 m.

    | Num | Action | turn |
    |-----|--------|------|
    | 0 | advance | 0 |
    | 1 | turn right | −π/8 |
    | 2 | turn left | +π/8 |
    | 3 | turn hard right (5 actions) | −π/4 |
    | 4 | turn hard left (5 actions) | +π/4 |

    ## Observation Space
    `Discrete(n_states)`, `n_states` ∈ {9, 11, 13, 19} (Table I): the sector index of
    (E_pos, E_ang) — three distance rings (< 1.5 m, < 4 m, beyond), each cut into 3, 5 or 7
    angle sectors; the ahead sector is |E_ang| ≤ π/12.

    ## Starting State
    Uniform over the field (0.5 m from the border), at least 1 m from the target, any
    heading; or `reset(options={"pose": (x, y, heading)})`.

    ## Rewards
    Cherroun & Boumehraz 2012 eq. 7: +4 target reached; −3 collision; +3 E_pos decreases and |E_ang| ≤ 5°;
    +2 E_pos and |E_ang| decrease; −1 E_pos decreases, |E_ang| does not; −2 E_pos does not
    decrease.  `reward_mode="end"` keeps only the +4 and −3 (0 on every other step).

    ## Episode End
    Terminated when E_pos ≤ 0.4 m (the target) or on a collision with the border (the
    world's limits; `terminate_on_collision=False` keeps going, the robot staying put).
    Registered with `max_episode_steps=300`.

    ## Information
    `{"pose": (x, y, heading), "collision": bool, "collisions": int, "E_pos": float,
    "E_ang": float, "target_reached": bool}`.

    ## Arguments
    | argument | default | meaning |
    |----------|---------|---------|
    | `n_states` | 9 | 9, 11, 13, 19 or sectors per ring, e.g. (3, 5, 5) |
    | `n_actions` | 3 | 3 or 5 |
    | `turn_angle` | π/8 | the turn of actions 1–2 (actions 3–4 turn twice as much) |
    | `scenario` | `"open_field"` | a scenario name or a `Scenario` with a target |
    | `robot` | `None` | `RobotParams` (or a dict of its fields) |
    | `angle_tolerance` | 5° | E_ang "= 0" in eq. 7 |
    | `reward_mode` | `"every_step"` | eq. 7 at every step, or `"end"`: only at the target or a collision |
    | `target_radius` | 0.4 | m |
    | `terminate_on_collision` | `True` | |
    | `render_mode` | `None` | `"ansi"`, `"rgb_array"` or `"human"` (a pygame window) |

    ## References
    L. Cherroun, M. Boumehraz, *Q-learning and fuzzy Q-learning for mobile robot navigation*,
    IJSEI 1(2), 2012, §II.B, eq. 7, Table I.

    ## Version History
    - v0: initial version.
    """

    def __init__(self, n_states: int | Sequence[int] = 9, n_actions: int = 3, scenario: str | Scenario = "open_field",
                 render_mode: str | None = None, robot: RobotParams | dict[str, Any] | None = None,
                 angle_tolerance: float = ANGLE_TOLERANCE, turn_angle: float = TURN_ANGLE, **kwargs: Any) -> None:
        super().__init__(scenario, render_mode, robot, angle_tolerance, **kwargs)
        if n_actions not in ACTION_TURNS:
            raise ConfigError(f"RobotGoalSeekingDiscrete: n_actions={n_actions!r}; use 3 or 5")
        turn = v.check_range("turn_angle", turn_angle, 0.0, self.params.max_steer / (1 if n_actions == 3 else 2),
                             low_inclusive=False, where="RobotGoalSeekingDiscrete")
        self.grid = sector_grid(n_states)
        self.turns = action_turns(n_actions, turn)
        self.observation_space = spaces.Discrete(self.grid.n_states)
        self.action_space = spaces.Discrete(n_actions)

    def _command(self, action: Any) -> tuple[float, float]:
        return self.turns[discrete_action("RobotGoalSeekingDiscrete", action, len(self.turns))], self.params.max_speed

    def _observation(self) -> int:
        return self.grid.index(self.e_pos, self.e_ang)


class RobotGoalSeeking(_GoalSeeking):
    """
    Goal seeking with a continuous steering angle (for fuzzy Q-learning): Cherroun & Boumehraz 2012 §III.A.

    ## Description
    The world, robot and reward of `RobotGoalSeekingDiscrete`, but the robot observes
    E_pos and E_ang themselves and steers continuously (the output of the goal-seeking
    fuzzy controller, Fig. 3 of Cherroun & Boumehraz 2012).  Speed is constant (0.4 m/s, 0.5 s steps).

    ## Action Space
    `Box(-π/4, π/4, (1,), float64)`: the steering angle, the heading change over one step
    (positive = left); values outside are clipped.

    ## Observation Space
    `Box([0, −π], [d, π], (2,), float64)`: `[E_pos, E_ang]`, `d` the field's diagonal.

    ## Starting State
    Uniform over the field, at least 1 m from the target, any heading; or
    `reset(options={"pose": (x, y, heading)})`.

    ## Rewards
    Cherroun & Boumehraz 2012 eq. 7 (see `RobotGoalSeekingDiscrete`).

    ## Episode End
    Terminated at the target (E_pos ≤ 0.4 m) or on striking the border.  Registered with
    `max_episode_steps=300`.

    ## Information
    `{"pose": (x, y, heading), "collision": bool, "collisions": int, "E_pos": float,
    "E_ang": float, "target_reached": bool}`.

    ## Arguments
    | argument | default | meaning |
    |----------|---------|---------|
    | `scenario` | `"open_field"` | a scenario name or a `Scenario` with a target |
    | `robot` | `None` | `RobotParams` (or a dict of its fields) |
    | `angle_tolerance` | 5° | E_ang "= 0" in eq. 7 |
    | `reward_mode` | `"every_step"` | eq. 7 at every step, or `"end"`: only at the target or a collision |
    | `target_radius` | 0.4 | m |
    | `terminate_on_collision` | `True` | |
    | `render_mode` | `None` | `"ansi"`, `"rgb_array"` or `"human"` (a pygame window) |

    ## References
    Cherroun & Boumehraz, IJSEI 2012, §III.A, Figs. 3–5.

    ## Version History
    - v0: initial version.
    """

    def __init__(self, scenario: str | Scenario = "open_field", render_mode: str | None = None,
                 robot: RobotParams | dict[str, Any] | None = None, angle_tolerance: float = ANGLE_TOLERANCE,
                 reward_mode: str = "every_step", **kwargs: Any) -> None:
        super().__init__(scenario, render_mode, robot, angle_tolerance, reward_mode, **kwargs)
        diag = math.hypot(self.world.width, self.world.height)
        self.observation_space = spaces.Box(np.array([0.0, -math.pi]), np.array([diag, math.pi]), dtype=np.float64)
        m = self.params.max_steer
        self.action_space = spaces.Box(-m, m, shape=(1,), dtype=np.float64)

    def _command(self, action: Any) -> tuple[float, float]:
        return float(box_action("RobotGoalSeeking", action, self.action_space, clip=True)[0]), self.params.max_speed

    def _observation(self) -> np.ndarray:
        return np.array([self.e_pos, self.e_ang])
