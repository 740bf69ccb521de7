"""The robot's worlds (scenarios), named after the figures of Cherroun & Boumehraz 2012.

A :class:`Scenario` is a rectangular field ``[0, width] × [0, height]`` whose border is a
wall (so "striking the limits of its environment" is a collision), inner walls (segments)
and round obstacles (circles), an optional target, and the boxes random starts are drawn
from (each with a heading range).  Coordinates are metres, headings radians (0 = +x,
counter-clockwise).

========================  ==========================================================  ===========
name                      what it is                                                  Cherroun & Boumehraz 2012
========================  ==========================================================  ===========
``open_field``            10 × 10 m, target at (7, 7), starts anywhere                Figs. 1, 4
``obstacle_field``        10 × 10 m, round and box obstacles, target at (8.5, 8.5)    Figs. 9, 10
``corridor``              an L-shaped corridor 1.6 m wide, target at its far end      Fig. 11
``wall_straight``         one long straight wall to follow (on the left)              Fig. 7a
``wall_corner``           a rectangular block: four convex corners                    Fig. 7b
``wall_room``             inside a room: four concave corners                         Fig. 8a
``wall_curved``           a round pillar made of 24 segments (a curved wall)          Fig. 8b
``wall_polygon``          an L-shaped block: convex and concave corners               Fig. 8b
``wall_to_target``        a wall between the start and the target                     Fig. 12
========================  ==========================================================  ===========

Wall-following scenarios start the robot beside the wall with the wall on its left (seed
001's Table III follows a wall on the left, see ``robot_wall_following.fcl``), heading within
±0.3 rad of the wall's direction.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from fuzzyrl.envs.robot.geometry import arc, no_circles, polygon, rectangle
from fuzzyrl.errors import ConfigError

__all__ = ["SCENARIOS", "Scenario", "get_scenario", "scenario_names"]

ANY = (-math.pi, math.pi)


@dataclass(frozen=True)
class Scenario:
    """A world: field size, walls, obstacles, target and start boxes (see the module docstring).

    ``starts`` rows are ``(x0, y0, x1, y1, heading_lo, heading_hi)``: a start box and the
    heading range drawn uniformly with it; a box is chosen uniformly first.
    """

    name: str
    width: float
    height: float
    walls: np.ndarray
    circles: np.ndarray
    target: tuple[float, float] | None
    starts: tuple[tuple[float, float, float, float, float, float], ...]
    description: str = ""
    segments: np.ndarray = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        border = rectangle(0.0, 0.0, self.width, self.height)
        object.__setattr__(self, "segments", np.vstack([border, self.walls.reshape(-1, 4)]))
        if not self.starts:
            raise ConfigError(f"scenario {self.name!r}: needs at least one start box")


def _open_field() -> Scenario:
    return Scenario("open_field", 10.0, 10.0, np.zeros((0, 4)), no_circles(), (7.0, 7.0),
                    ((0.5, 0.5, 9.5, 9.5, *ANY),), "open 10 x 10 m field, target at (7, 7)")


def _obstacle_field() -> Scenario:
    circles = np.array([[3.0, 3.5, 0.6], [6.0, 2.5, 0.5], [5.0, 6.0, 0.7], [7.5, 5.0, 0.4], [2.5, 7.0, 0.5]])
    walls = np.vstack([rectangle(6.5, 7.0, 7.5, 7.6), rectangle(1.2, 5.0, 2.2, 5.4)])
    return Scenario("obstacle_field", 10.0, 10.0, walls, circles, (8.5, 8.5),
                    ((0.5, 0.5, 2.0, 2.0, *ANY), (0.5, 0.5, 4.0, 1.2, *ANY)),
                    "10 x 10 m field with round and box obstacles, target at (8.5, 8.5)")


def _corridor() -> Scenario:
    outer = polygon([(0.5, 1.0), (9.0, 1.0), (9.0, 9.5)], closed=False)
    inner = polygon([(0.5, 2.6), (7.4, 2.6), (7.4, 9.5)], closed=False)
    caps = np.array([[0.5, 1.0, 0.5, 2.6], [7.4, 9.5, 9.0, 9.5]])
    return Scenario("corridor", 10.0, 10.0, np.vstack([outer, inner, caps]), no_circles(), (8.2, 8.7),
                    ((0.9, 1.5, 2.0, 2.1, -0.5, 0.5),), "L-shaped corridor 1.6 m wide, target at its end")


def _wall_straight() -> Scenario:
    wall = np.array([[0.5, 2.0, 19.5, 2.0]])
    return Scenario("wall_straight", 20.0, 8.0, wall, no_circles(), None,
                    ((18.0, 2.5, 19.2, 2.9, math.pi - 0.3, math.pi + 0.3),),
                    "a straight wall along y = 2, followed on the left")


def _wall_corner() -> Scenario:
    return Scenario("wall_corner", 10.0, 10.0, rectangle(3.0, 3.0, 7.0, 6.0), no_circles(), None,
                    ((5.0, 6.5, 6.5, 6.9, math.pi - 0.3, math.pi + 0.3),), "a 4 x 3 m block: four convex corners")


def _wall_room() -> Scenario:
    return Scenario("wall_room", 10.0, 10.0, rectangle(2.0, 2.0, 8.0, 8.0), no_circles(), None,
                    ((5.0, 2.5, 7.0, 2.9, math.pi - 0.3, math.pi + 0.3),),
                    "inside a 6 x 6 m room: four concave corners")


def _wall_curved() -> Scenario:
    pillar = arc(5.0, 5.0, 2.0, 0.0, 2.0 * math.pi, 24)
    return Scenario("wall_curved", 10.0, 10.0, pillar, no_circles(), None,
                    ((5.0, 7.5, 6.0, 7.9, math.pi - 0.3, math.pi + 0.3),),
                    "a round pillar of radius 2 m (24 segments)")


def _wall_polygon() -> Scenario:
    block = polygon([(2.5, 2.5), (7.5, 2.5), (7.5, 4.5), (5.0, 4.5), (5.0, 7.5), (2.5, 7.5)])
    return Scenario("wall_polygon", 10.0, 10.0, block, no_circles(), None,
                    ((3.5, 8.0, 4.5, 8.4, math.pi - 0.3, math.pi + 0.3),),
                    "an L-shaped block: convex and concave corners")


def _wall_to_target() -> Scenario:
    wall = polygon([(1.5, 5.0), (7.0, 5.0), (7.0, 3.5)], closed=False)
    return Scenario("wall_to_target", 10.0, 10.0, wall, no_circles(), (4.5, 8.5),
                    ((3.0, 1.0, 5.5, 2.5, 1.2, 1.9),), "a wall between the start and the target")


SCENARIOS: dict[str, Callable[[], Scenario]] = {
    "open_field": _open_field,
    "obstacle_field": _obstacle_field,
    "corridor": _corridor,
    "wall_straight": _wall_straight,
    "wall_corner": _wall_corner,
    "wall_room": _wall_room,
    "wall_curved": _wall_curved,
    "wall_polygon": _wall_polygon,
    "wall_to_target": _wall_to_target,
}


def scenario_names() -> list[str]:
    """The built-in scenario names."""
    return list(SCENARIOS)


def get_scenario(scenario: str | Scenario, where: str = "scenario") -> Scenario:
    """A built-in scenario by name, or ``scenario`` itself when it is a :class:`Scenario`."""
    if isinstance(scenario, Scenario):
        return scenario
    if scenario not in SCENARIOS:
        raise ConfigError(f"{where}: scenario={scenario!r} is unknown; built-in scenarios: {', '.join(SCENARIOS)}")
    return SCENARIOS[scenario]()
