"""Kickers for the kick task: expert rules (Zhai et al. 2009 §IV, Fig. 5).

The paper's opponent team kicks "by expert experience" and gives no rules; fuzzyrl's
:class:`ExpertKicker` has two plans:

* ``"direct"`` (default): the final kick at once — one full-power kick along +x from
  wherever the ball is (the common hand-written "shoot with full power" rule);
* ``"two_kick"``: a ball behind the player (x < 0) is first kicked onto the nearest point of
  the front sector on its side (angle ±45°, distance grade 0), then the final kick — the
  textbook two-kick plan that builds up speed; a ball in front is kicked directly.

:class:`~fuzzyrl.policies.TablePolicy` (the greedy policy of a learned table) is the other
kind of player.
"""

from __future__ import annotations

from typing import Protocol

import numpy as np

from fuzzyrl.envs.kick.env import RoboCupKickEnv
from fuzzyrl.envs.kick.grid import KickGrid
from fuzzyrl.validation import check_choice

__all__ = ["ExpertKicker", "Kicker"]

PLANS = ("direct", "two_kick")


class Kicker(Protocol):
    """Anything choosing the kick task's action from the observation and the env."""

    def act(self, obs: int, env: RoboCupKickEnv, rng: np.random.Generator) -> int: ...


class ExpertKicker:
    """Expert rules (see the module docstring): ``plan`` is ``"direct"`` or ``"two_kick"``."""

    def __init__(self, plan: str = "direct") -> None:
        self.plan = check_choice("plan", plan, PLANS, "ExpertKicker")

    def act(self, obs: int, env: RoboCupKickEnv, rng: np.random.Generator) -> int:
        if self.plan == "direct" or env.kicks > 0 or env.ball_pos[0] >= 0.0:
            return env.final_action
        angles = env.grid.angles_deg
        side = 45.0 if env.ball_pos[1] >= 0.0 else -45.0
        return int(np.argmin(np.abs(angles - side)))  # distance grade 0: index = angle grade

    def table(self, grid: KickGrid, margin: float = 1.0) -> np.ndarray:
        """A table (``grid.n_states × (grid.n_points + 1)``) whose greedy policy is this expert
        on the grid's discrete states: ``margin`` at the expert's action, 0 elsewhere.  A ball at
        rest in a cell behind the player (the cell's point has x < 0) starts the two-kick plan;
        every other state kicks finally (after the first kick the ball is moving)."""
        out = np.zeros((grid.n_states, grid.n_points + 1))
        still = int(grid.velocity_grade(np.zeros(2))[0])
        points = grid.points()
        for cell in range(grid.n_points):
            for grade in range(grid.n_velocity_grades):
                action = grid.n_points
                if self.plan == "two_kick" and grade == still and points[cell, 0] < 0.0:
                    side = 45.0 if points[cell, 1] >= 0.0 else -45.0
                    action = int(np.argmin(np.abs(grid.angles_deg - side)))
                out[cell * grid.n_velocity_grades + grade, action] = margin
        return out

    def __repr__(self) -> str:
        return f"ExpertKicker(plan={self.plan!r})"
