"""Mobile robot navigation (Cherroun & Boumehraz 2012): a 2-D disc robot with three
distance sensors, worlds of walls and obstacles, and the navigation tasks as Gymnasium envs.

* :mod:`~fuzzyrl.envs.robot.geometry` — segments, circles, vectorized ray casting;
* :mod:`~fuzzyrl.envs.robot.worlds` — the scenarios named after the paper's figures;
* :mod:`~fuzzyrl.envs.robot.robot` — kinematics, sensors, E_pos / E_ang;
* :mod:`~fuzzyrl.envs.robot.rewards` — eqs. 7, 12, 13;
* :mod:`~fuzzyrl.envs.robot.sectors` — the tabular goal-seeking states (Table I);
* envs: :class:`RobotGoalSeekingDiscrete`, :class:`RobotGoalSeeking`,
  :class:`RobotWallFollowing`, :class:`RobotObstacleAvoidance`; wrapper
  :class:`GoalSeekingBlend`.  See ``docs/ROBOT.md``.
"""

from __future__ import annotations

from fuzzyrl.envs.robot.goal_seeking import RobotGoalSeeking, RobotGoalSeekingDiscrete
from fuzzyrl.envs.robot.obstacle_avoidance import GoalSeekingBlend, RobotObstacleAvoidance
from fuzzyrl.envs.robot.robot import RobotParams
from fuzzyrl.envs.robot.wall_following import RobotWallFollowing
from fuzzyrl.envs.robot.worlds import SCENARIOS, Scenario, get_scenario, scenario_names

__all__ = [
    "SCENARIOS",
    "GoalSeekingBlend",
    "RobotGoalSeeking",
    "RobotGoalSeekingDiscrete",
    "RobotObstacleAvoidance",
    "RobotParams",
    "RobotWallFollowing",
    "Scenario",
    "get_scenario",
    "scenario_names",
]
