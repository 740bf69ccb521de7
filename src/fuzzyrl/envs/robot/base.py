"""The shared core of the robot navigation envs (Cherroun & Boumehraz 2012): world, body, episodes, pictures.

:class:`RobotEnv` owns a :class:`~fuzzyrl.envs.robot.worlds.Scenario`, a
:class:`~fuzzyrl.envs.robot.robot.Body` and the episode bookkeeping; each task (goal
seeking, wall following, obstacle avoidance) is a small subclass giving its spaces, how an
action becomes ``(steering, speed)``, its observation, reward and info.

Episodes: ``reset`` draws a start (a start box of the scenario, then a position and heading
in it, uniformly, with ``self.np_random``; redrawn until the robot is clear of every
obstacle by ``start_margin`` and, with a target, at least ``min_start_distance`` from it),
or takes ``options={"pose": (x, y, heading)}``.  An episode terminates when the target is
reached (``E_pos ≤ target_radius``) or on a collision when ``terminate_on_collision``
(else the robot stays put and goes on).  The border of the field is a wall, so "striking
the limits of its environment" is a collision.  Cherroun & Boumehraz 2012 end an episode at a
collision only for goal seeking (§III.A: it "finishes when the robot reached the target or
strikes the limits"), so only the goal-seeking envs default to ``terminate_on_collision=True``.

Collisions: ``collided`` says whether this step's move was blocked (eqs. 7, 12, 13 penalize
every such step); ``collisions`` counts contact *events*, the steps that enter contact (blocked
now, not blocked the step before), so a robot pressed against a wall for many steps counts one.

Checkpoints: ``get_state()`` / ``set_state(state)`` give and take the pose, the path, the
step and collision counters and the last readings as JSON-ready data (the generator is
saved separately by the checkpoint code).
"""

from __future__ import annotations

from typing import Any, ClassVar

import numpy as np

from fuzzyrl import validation as v
from fuzzyrl.envs.actions import need_reset
from fuzzyrl.envs.robot import render as _render
from fuzzyrl.envs.robot.compiled import distance
from fuzzyrl.envs.robot.robot import Body, RobotParams, wrap_angle
from fuzzyrl.envs.robot.worlds import Scenario, get_scenario
from fuzzyrl.envs.state_checks import checked, robot_schema
from fuzzyrl.envs.window import WindowedEnv
from fuzzyrl.errors import ConfigError
from fuzzyrl.persistence.loadcheck import Loaded

__all__ = ["RobotEnv", "make_params"]

MAX_PATH = 5000


def make_params(robot: RobotParams | dict[str, Any] | None, where: str) -> RobotParams:
    """``RobotParams`` from an instance, a dict of its fields or ``None`` (defaults)."""
    if robot is None:
        return RobotParams()
    if isinstance(robot, RobotParams):
        return robot
    if isinstance(robot, dict):
        try:
            return RobotParams(**robot)
        except TypeError as exc:
            raise ConfigError(f"{where}: robot={robot!r}: {exc}") from None
    raise ConfigError(f"{where}: robot={robot!r} must be a RobotParams, a dict of its fields or None")


class RobotEnv(WindowedEnv[Any, Any]):
    """Base class of the robot envs; see the module docstring."""

    metadata = {"render_modes": ["ansi", "rgb_array", "human"], "render_fps": 10}  # noqa: RUF012
    #: the subclass reads the distance sensors (ray casting) every step
    uses_sensors: ClassVar[bool] = False
    #: the subclass needs a scenario with a target
    needs_target: ClassVar[bool] = False

    def __init__(
        self,
        scenario: str | Scenario,
        render_mode: str | None = None,
        robot: RobotParams | dict[str, Any] | None = None,
        terminate_on_collision: bool = True,
        target_radius: float = 0.4,
        min_start_distance: float = 1.0,
        start_margin: float = 0.1,
    ) -> None:
        where = type(self).__name__
        self.world = get_scenario(scenario, where)
        if self.needs_target and self.world.target is None:
            raise ConfigError(f"{where}: scenario {self.world.name!r} has no target; this task needs one")
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            modes = self.metadata["render_modes"]
            raise ConfigError(f"{where}: render_mode={render_mode!r}; use None or one of {modes}")
        self.render_mode = render_mode
        self.params = make_params(robot, where)
        self.terminate_on_collision = bool(terminate_on_collision)
        self.target_radius = v.check_range("target_radius", target_radius, 0.0, None, low_inclusive=False, where=where)
        self.min_start_distance = v.check_range("min_start_distance", min_start_distance, 0.0, where=where)
        self.start_margin = v.check_range("start_margin", start_margin, 0.0, where=where)
        self.body = Body(self.params, self.world.segments, self.world.circles)
        self.target = self.world.target
        self._path = np.zeros((MAX_PATH, 2))
        self._path_len = 0
        self.steps = 0
        self.collisions = 0
        self.e_pos = 0.0
        self.e_ang = 0.0
        self.distances = np.full(3, self.params.max_range)
        self.collided = False
        self.reached = False

    # ------------------------------------------------------------------ task hooks
    def _command(self, action: Any) -> tuple[float, float]:
        raise NotImplementedError

    def _observation(self) -> Any:
        raise NotImplementedError

    def _reward(self, e_pos0: float, e_ang0: float, d0: np.ndarray) -> float:
        raise NotImplementedError

    def _extra_info(self) -> dict[str, Any]:
        return {}

    # ------------------------------------------------------------------ episodes
    def _measure(self) -> None:
        if self.target is not None:
            self.e_pos, self.e_ang = self.body.errors(self.target)
        if self.uses_sensors:
            self.distances = self.body.sense()

    def _draw_start(self) -> None:
        rng = self.np_random
        w = self.world
        r = self.params.radius + self.start_margin
        for _ in range(10_000):
            x0, y0, x1, y1, h0, h1 = w.starts[int(rng.integers(len(w.starts)))]
            x, y = rng.uniform(x0, x1), rng.uniform(y0, y1)
            heading = rng.uniform(h0, h1)
            if self.body.clearance_at(x, y) < r:
                continue
            if self.target is not None and distance(x, y, self.target[0], self.target[1]) < self.min_start_distance:
                continue
            self.body.pose[:] = (x, y, wrap_angle(heading))
            return
        raise ConfigError(f"{type(self).__name__}: no free start found in scenario {w.name!r}'s start boxes")

    def _set_pose(self, pose: Any) -> None:
        try:
            x, y, h = (float(p) for p in pose)
        except (TypeError, ValueError):
            raise ConfigError(f"reset(options={{'pose': {pose!r}}}): pose must be (x, y, heading)") from None
        if self.body.clearance_at(x, y) < self.params.radius:
            raise ConfigError(f"reset: the start pose {pose!r} overlaps an obstacle in {self.world.name!r}")
        self.body.pose[:] = (x, y, wrap_angle(h))

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None) -> tuple[Any, dict[str, Any]]:
        super().reset(seed=seed)
        if options and "pose" in options:
            self._set_pose(options["pose"])
        else:
            self._draw_start()
        self.steps = 0
        self.collisions = 0
        self.collided = False
        self.reached = False
        self._path_len = 0
        self._record()
        self._measure()
        self.render_if_human()
        return self._observation(), self._info()

    def step(self, action: Any) -> tuple[Any, float, bool, bool, dict[str, Any]]:
        if not self._was_reset:
            raise need_reset(type(self).__name__)
        steer, speed = self._command(action)  # the action checked (envs.actions)
        e_pos0, e_ang0, d0 = self.e_pos, self.e_ang, self.distances
        was = self.collided
        self.collided = self.body.move(steer, speed)
        self.collisions += int(self.collided and not was)  # contact events: entering contact
        self.steps += 1
        self._record()
        self._measure()
        self.reached = self.target is not None and not self.collided and self.e_pos <= self.target_radius
        reward = self._reward(e_pos0, e_ang0, d0)
        terminated = self.reached or (self.collided and self.terminate_on_collision)
        self.render_if_human()
        return self._observation(), reward, bool(terminated), False, self._info()

    def _record(self) -> None:
        if self._path_len < MAX_PATH:
            self._path[self._path_len] = self.body.pose[:2]
            self._path_len += 1

    def _info(self) -> dict[str, Any]:
        p = self.body.pose
        return {
            "pose": (float(p[0]), float(p[1]), float(p[2])),
            "collision": bool(self.collided),
            "collisions": int(self.collisions),
            **self._extra_info(),
        }

    @property
    def path(self) -> np.ndarray:
        """The robot's positions this episode, ``float64[k, 2]`` (a copy; at most 5000)."""
        return self._path[: self._path_len].copy()

    @property
    def pose(self) -> tuple[float, float, float]:
        """``(x, y, heading)``."""
        p = self.body.pose
        return float(p[0]), float(p[1]), float(p[2])

    # ------------------------------------------------------------------ checkpoints
    def get_state(self) -> dict[str, Any]:
        """JSON-ready episode state (see the module docstring)."""
        return {
            "pose": self.body.pose.tolist(),
            "path": self.path.tolist(),
            "steps": self.steps,
            "collisions": self.collisions,
            "collided": self.collided,
            "reached": self.reached,
            "e_pos": self.e_pos,
            "e_ang": self.e_ang,
            "distances": self.distances.tolist(),
        }

    def set_state(self, state: dict[str, Any]) -> None:
        """Restore what :meth:`get_state` returned; every entry is checked first (a
        SaveFileError naming it): the pose inside the field and clear of every obstacle."""
        where = f"{type(self).__name__} state"
        d = checked(where, state, robot_schema(self, MAX_PATH))
        x, y, _ = d["pose"]
        if self.body.clearance_at(x, y) < self.params.radius:
            raise Loaded(where).fail(f"'pose' = {d['pose']} overlaps an obstacle or the border of "
                                     f"{self.world.name!r} (the robot's radius is {self.params.radius:g} m)")
        if d["collisions"] > d["steps"]:
            raise Loaded(where).fail(f"'collisions' = {d['collisions']} is more than 'steps' = {d['steps']}")
        self.body.pose[:] = d["pose"]
        path = np.array(d["path"], dtype=np.float64).reshape(-1, 2)
        self._path[: len(path)] = path
        self._path_len = len(path)
        self.steps, self.collisions = d["steps"], d["collisions"]
        self.collided, self.reached = d["collided"], d["reached"]
        self.e_pos, self.e_ang = d["e_pos"], d["e_ang"]
        self.distances = np.array(d["distances"], dtype=np.float64)

    # ------------------------------------------------------------------ pictures
    def render(self) -> Any:
        if self.render_mode == "ansi":
            return _render.ansi(self.world, self.body.pose, self.path)
        if self.render_mode in ("rgb_array", "human"):
            return self.present(_render.rgb_array(self.world, self.body.pose, self.params.radius, self.path))
        return None
