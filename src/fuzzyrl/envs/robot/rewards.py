"""The reinforcement signals of Cherroun & Boumehraz 2012, as pure functions.

* :func:`goal_seeking_reward` — eq. 7, checked in this order: ``+4`` the target is
  reached; ``−3`` a collision; ``+3`` E_pos decreases and E_ang "= 0", which we read as
  ``|E_ang| ≤ angle_tolerance`` after the step; ``+2`` E_pos decreases and ``|E_ang|``
  decreases; ``−1`` E_pos decreases and ``|E_ang|`` does not decrease (the paper says
  "increases"; an unchanged non-zero angle falls here too); ``−2`` E_pos does not decrease.
* :func:`wall_following_reward` — eq. 12: ``−2`` a collision; ``−1`` any distance below
  ``d_min``; ``0`` otherwise.
* :func:`obstacle_avoidance_reward` — eq. 13: ``−4`` a collision; ``−1`` some distance
  decreased and is (after the step) below the safety distance; ``0`` otherwise.
"""

from __future__ import annotations

import numpy as np

__all__ = ["goal_seeking_reward", "obstacle_avoidance_reward", "wall_following_reward"]


def goal_seeking_reward(
    reached: bool, collided: bool, e_pos0: float, e_pos1: float, e_ang0: float, e_ang1: float,
    angle_tolerance: float,
) -> float:
    """Cherroun & Boumehraz 2012 eq. 7 for a step from errors ``(e_pos0, e_ang0)`` to ``(e_pos1, e_ang1)``."""
    if reached:
        return 4.0
    if collided:
        return -3.0
    if e_pos1 < e_pos0:
        if abs(e_ang1) <= angle_tolerance:
            return 3.0
        if abs(e_ang1) < abs(e_ang0):
            return 2.0
        return -1.0
    return -2.0


def wall_following_reward(collided: bool, distances: np.ndarray, d_min: float) -> float:
    """Cherroun & Boumehraz 2012 eq. 12 with the sensor readings after the step."""
    if collided:
        return -2.0
    if float(distances.min()) < d_min:
        return -1.0
    return 0.0


def obstacle_avoidance_reward(collided: bool, before: np.ndarray, after: np.ndarray, safety: float) -> float:
    """Cherroun & Boumehraz 2012 eq. 13 with the sensor readings before and after the step."""
    if collided:
        return -4.0
    if bool(np.any((after < before) & (after < safety))):
        return -1.0
    return 0.0
