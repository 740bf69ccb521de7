"""The published results fuzzyrl reproduces, one module per figure or table.

Importing this package registers them; ``fuzzyrl reproduce --list`` shows them.
"""

from __future__ import annotations

from fuzzyrl.reproductions import (  # noqa: F401
    active_perception,
    automata,
    cliff,
    dyna,
    gridworld,
    kick,
    larc,
    maze,
    multiple_models,
    robot_fql_goal,
    robot_obstacle_avoidance,
    robot_table1,
    robot_wall_following,
    soccer,
    verification,
)
from fuzzyrl.reproductions.base import REPRODUCTIONS, get_reproduction, run_reproduction

__all__ = ["REPRODUCTIONS", "get_reproduction", "run_reproduction"]
