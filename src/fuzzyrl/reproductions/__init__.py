"""The published results fuzzyrl reproduces, one module per figure or table.

Importing this package registers them; ``fuzzyrl reproduce --list`` shows them.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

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
from fuzzyrl.reproductions.base import REPRODUCTIONS, Reproduction, registered, run_registered

__all__ = ["REPRODUCTIONS", "get_reproduction", "run_reproduction"]


def get_reproduction(name: str) -> Reproduction:
    """The reproduction called ``name`` (importing this package registered them all)."""
    return registered(name)


def run_reproduction(
    name: str, out_root: str | Path = "runs", full: bool = False, quiet: bool = False,
    resume: bool = False, executor: Any = None,
) -> dict[str, Any]:
    """Run one reproduction and write ``out_root/NAME/results.json``; returns its content.
    Its units run on ``executor`` (:mod:`fuzzyrl.experiments.executors`; None: in this
    process); ``resume`` reuses the ones stored by an earlier run."""
    return run_registered(name, out_root, full=full, quiet=quiet, resume=resume, executor=executor)
