"""The robot of Cherroun & Boumehraz 2012: a disc on a 2-D plane with a heading, three distance sensors,
and its errors to the target.

Kinematics (one step of ``dt`` seconds, a unicycle): the steering angle ``α`` (radians,
positive = turn left) is the change of heading over the step, clipped to
``[−max_steer, max_steer]``; then the robot advances ``v·dt`` along its new heading, ``v``
clipped to ``[0, max_speed]``::

    θ' = wrap(θ + α),   x' = x + v dt cos θ',   y' = y + v dt sin θ'

A move that would bring the disc (radius ``radius``) closer than ``radius`` to a wall or
obstacle is a **collision**: the robot stays where it was (with its new heading).  A step
is at most ``2·radius`` long (checked at construction), so no wall can be jumped over.

Sensors (Cherroun & Boumehraz 2012 §III.B: "the distances between the robot and the obstacle in three
directions"): front (0), right (−π/2) and left (+π/2) of the heading.  A range sensor has a
beam: each sensor reads the nearest obstacle point inside a cone of full opening angle
``sensor_beam`` (radians) about its direction, the apex at the robot's centre
(:func:`~fuzzyrl.envs.robot.geometry.cone_distance`); ``sensor_beam=0`` is one ray along the
direction.  The paper gives no beam width; the default :data:`DEFAULT_SENSOR_BEAM` is chosen
from its own premises (Fig. 7a: the hand-written wall-following rules follow a straight wall;
Fig. 7b: they collide at corners), measured over widths 0°, 10°, 20°, 30°, 45° by the
wall-following reproduction (``docs/ROBOT.md``).  ``sensor_rays > 1`` instead makes each sensor
that many rays spread evenly over ``±sensor_cone`` (reading the smallest; ``sensor_beam`` is
then 0).  Readings are measured from the robot's edge (distance − radius) and clipped to
``[0, max_range]``.

The arithmetic of a step (move, sense, errors) is in :mod:`fuzzyrl.envs.robot.compiled`, shared
with the compiled learner loops.

Errors (Cherroun & Boumehraz 2012 §II.B): ``E_pos`` is the distance from the robot's centre to the target;
``E_ang`` the angle from the heading to the direction of the target, wrapped to
``[−π, π)`` (positive = target on the left).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from fuzzyrl import validation as v
from fuzzyrl.envs.robot import compiled as _k
from fuzzyrl.envs.robot.geometry import _clearance
from fuzzyrl.errors import ConfigError

__all__ = ["DEFAULT_SENSOR_BEAM", "RobotParams", "wrap_angle"]

TWO_PI = 2.0 * math.pi
#: each sensor's beam, full opening angle in radians (see the module docstring)
DEFAULT_SENSOR_BEAM = math.radians(30.0)


def wrap_angle(a: float) -> float:
    """``a`` wrapped to ``[−π, π)``."""
    return (a + math.pi) % TWO_PI - math.pi


@dataclass(frozen=True)
class RobotParams:
    """Physical parameters of the robot (see the module docstring); validated at construction."""

    radius: float = 0.2
    dt: float = 0.5
    max_speed: float = 0.4
    max_steer: float = math.pi / 4
    max_range: float = 2.0
    sensor_rays: int = 1
    sensor_cone: float = 0.0
    sensor_beam: float | None = None

    def __post_init__(self) -> None:
        w = "RobotParams"
        v.check_range("radius", self.radius, 0.0, None, low_inclusive=False, where=w)
        v.check_range("dt", self.dt, 0.0, None, low_inclusive=False, where=w)
        v.check_range("max_speed", self.max_speed, 0.0, None, low_inclusive=False, where=w)
        v.check_range("max_steer", self.max_steer, 0.0, math.pi, low_inclusive=False, where=w)
        v.check_range("max_range", self.max_range, 0.0, None, low_inclusive=False, where=w)
        v.check_int("sensor_rays", self.sensor_rays, 1, 64, where=w)
        v.check_range("sensor_cone", self.sensor_cone, 0.0, math.pi / 2, where=w)
        if self.sensor_rays > 1 and self.sensor_cone == 0.0:
            raise ConfigError(f"{w}: sensor_rays={self.sensor_rays} rays need a cone: give sensor_cone > 0 "
                              "(radians either side of each sensor's direction)")
        if self.sensor_beam is None:
            object.__setattr__(self, "sensor_beam", DEFAULT_SENSOR_BEAM if self.sensor_rays == 1 else 0.0)
        v.check_range("sensor_beam", self.sensor_beam, 0.0, math.pi, where=w)
        if self.sensor_rays > 1 and self.sensor_beam:
            raise ConfigError(f"{w}: sensor_beam={self.sensor_beam!r} with sensor_rays={self.sensor_rays}: use a "
                              "beam (one cone per sensor) or rays, not both")
        if self.max_speed * self.dt > 2.0 * self.radius:
            raise ConfigError(
                f"{w}: a step of max_speed*dt={self.max_speed * self.dt!r} m is longer than the robot's "
                f"diameter 2*radius={2 * self.radius!r} m; walls could be jumped over — lower max_speed or dt"
            )

    @property
    def half_beam(self) -> float:
        """Half the beam's opening angle (0: one ray, or the rays model)."""
        return 0.5 * float(self.sensor_beam or 0.0)

    def ray_offsets(self) -> np.ndarray:
        """Ray directions relative to the heading, sensor by sensor (front, right, left):
        ``float64[3 * sensor_rays]``."""
        spread = (np.linspace(-self.sensor_cone, self.sensor_cone, self.sensor_rays)
                  if self.sensor_rays > 1 else np.zeros(1))
        return np.concatenate([spread, spread - math.pi / 2, spread + math.pi / 2])


class Body:
    """The robot's pose in a world of ``segments`` and ``circles``, with the per-step work:
    move, sense, errors.  Arrays are allocated once."""

    def __init__(self, params: RobotParams, segments: np.ndarray, circles: np.ndarray) -> None:
        self.p = params
        self.segments = np.ascontiguousarray(segments, dtype=np.float64)
        self.circles = np.ascontiguousarray(circles, dtype=np.float64)
        self.pose = np.zeros(3)  # x, y, heading
        self._offsets = params.ray_offsets()
        self._angles = np.empty_like(self._offsets)
        self._rays = np.empty_like(self._offsets)

    def clearance_at(self, x: float, y: float) -> float:
        """Distance from the centre ``(x, y)`` to the nearest obstacle surface."""
        return float(_clearance(x, y, self.segments, self.circles))

    def move(self, steer: float, speed: float) -> bool:
        """One kinematic step; returns True on a collision (the position is then kept)."""
        p = self.p
        return bool(_k.move(self.pose, float(steer), float(speed), p.max_steer, p.max_speed, p.dt, p.radius,
                            self.segments, self.circles))

    def sense(self) -> np.ndarray:
        """``[d_front, d_right, d_left]`` (see the module docstring), a new ``float64[3]``."""
        p = self.p
        out = np.empty(3)
        _k.sense(self.pose, self._offsets, self._angles, self._rays, self.segments, self.circles, p.max_range,
                 p.radius, p.sensor_rays, p.half_beam, out)
        return out

    def errors(self, target: tuple[float, float]) -> tuple[float, float]:
        """``(E_pos, E_ang)`` to ``target``."""
        e_pos, e_ang = _k.errors(self.pose, float(target[0]), float(target[1]))
        return float(e_pos), float(e_ang)
