"""``fuzzyrl/RoboCupKick-v0``: plan a short sequence of kicks that sends the ball off at top speed."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
from gymnasium import spaces

from fuzzyrl import validation as v
from fuzzyrl.envs.actions import discrete_action, need_reset
from fuzzyrl.envs.kick import compiled as kc
from fuzzyrl.envs.kick.grid import KickGrid
from fuzzyrl.envs.kick.planner import final_kick, kick_to_point
from fuzzyrl.envs.kick.server import RCSSSERVER_VERSION, ServerParams
from fuzzyrl.envs.state_checks import checked, kick_schema
from fuzzyrl.envs.window import WindowedEnv
from fuzzyrl.persistence.loadcheck import Loaded

__all__ = ["KickFeatures", "RoboCupKickEnv", "kick_features", "kick_outcome_features", "speed_and_direction",
           "step_info"]

STARTS = ("point", "ring")


def speed_and_direction(move: Any) -> tuple[Any, Any]:
    """Length of a cycle's movement ``(…, 2)`` and its angle off +x in degrees (0 for no movement)."""
    m = np.asarray(move, dtype=np.float64)
    speed = np.hypot(m[..., 0], m[..., 1])
    direction = np.where(speed > 0.0, np.abs(np.rad2deg(np.arctan2(m[..., 1], m[..., 0]))), 0.0)
    return speed, direction


def step_info(at: Any, move: Any, success: Any, kickable: Any, kicks: Any, params: ServerParams) -> dict[str, Any]:
    """The env's info (see Information) from where the ball is, or was kicked from (``at``),
    and the cycle's movement; on one step or on arrays of steps (``(…, 2)`` vectors)."""
    a = np.asarray(at, dtype=np.float64)
    speed, direction = speed_and_direction(move)
    return {"distance": np.hypot(a[..., 0], a[..., 1]), "angle": np.rad2deg(np.arctan2(a[..., 1], a[..., 0])),
            "speed_error": np.abs(params.ball_speed_max - speed), "direction_error": direction,
            "ball_speed": speed, "kicks": np.broadcast_to(np.asarray(kicks), speed.shape).copy(),
            "success": np.asarray(success, dtype=bool),
            "kickable": np.asarray(kickable, dtype=bool)}


@dataclass(frozen=True)
class KickFeatures:
    """The default ``kick_reward`` fuzzy system's inputs from a step's info (for
    ``FuzzyRewardWrapper``; works on one info dict or on a dict of arrays): the ball's state.

    While the player holds the ball (``info["kickable"]``), ``distance`` is its centre
    distance from the player (m) and ``angle`` its relative angle off +x (degrees, 0…180).
    Once it has left (after the final kick, or lost), the ball is described by the same two
    variables measured from where it was kicked: ``distance`` the length of its movement in
    the cycle (its speed, m/cycle) but at least ``params.kickable_area`` (a ball that has left
    is out of reach), ``angle`` its direction of travel off +x.
    """

    params: ServerParams = field(default_factory=ServerParams)

    def __call__(self, obs: Any, info: dict[str, Any]) -> dict[str, Any]:
        if isinstance(info["kickable"], bool):  # one step
            if info["kickable"]:
                return {"distance": info["distance"], "angle": abs(info["angle"])}
            return {"distance": max(info["ball_speed"], self.params.kickable_area), "angle": info["direction_error"]}
        held = np.asarray(info["kickable"], dtype=bool)
        left = np.maximum(info["ball_speed"], self.params.kickable_area)
        return {"distance": np.where(held, info["distance"], left),
                "angle": np.where(held, np.abs(info["angle"]), info["direction_error"])}


#: :class:`KickFeatures` for the default server parameters
kick_features = KickFeatures()


def kick_outcome_features(obs: Any, info: dict[str, Any]) -> dict[str, Any]:
    """The inputs of the ablation ``kick_reward_outcome`` (fuzzyrl's first kick reward): the
    distance of the ball, the speed error and the direction error of the cycle's movement."""
    return {"distance": info["distance"], "speed_error": info["speed_error"],
            "direction_error": info["direction_error"]}


class RoboCupKickEnv(WindowedEnv[Any, Any]):
    """
    The RoboCup 2D kick task of Zhai et al. (IMECS 2009 §III): one kick seldom
    reaches the desired speed, so the player plans a short sequence of kicks, each from the
    state of the current cycle, on the Soccer Server's ball and kick model (rcssserver
    19.0.0 defaults, :mod:`fuzzyrl.envs.kick.server`).

    ## Description
    Frame: the player's centre at the origin, body angle 0, the player still; the desired
    ball velocity is `ball_speed_max` (3.0 m/cycle) along +x.  The ball is somewhere in the
    kickable area (centre distance 0.385…1.085 m).  The kickable area is discretized into
    5 distance grades × 4 angle sectors = 20 points (:class:`~fuzzyrl.envs.kick.grid.KickGrid`).
    Each step is one 100 ms cycle with one kick: an *intermediate* kick moves the ball onto one
    of the 20 points (the env computes the kick that lands it there next cycle without noise;
    a point out of reach gets the full-power kick in the same direction), or the *final* kick
    sends it off as close to the desired velocity as one full-power kick allows.  With noise
    on (the default), the kick and the ball's movement carry the server's noise.

    ## Action Space
    `Discrete(21)`:

    | Num | Action |
    |-----|--------|
    | 0–19 | intermediate kick onto point `a = distance_grade · 4 + angle_grade` |
    | 20  | final kick: the kick closest to 3.0 m/cycle along +x (full power unless less suffices) |

    Distance grade 0 is nearest the player; the angle sectors are centred at −135°, −45°,
    45°, 135° (the paper's garbled "−180°, −90°, 90°, 180°" read as sector edges).

    ## Observation Space
    `Discrete(241)`: `cell · 12 + velocity_grade` for a ball in the kickable area, where
    `cell` (0–19) is the grid cell holding the ball and `velocity_grade = ix · 3 + iy` with
    `vx` graded at −0.25, 0.25, 0.75 m/cycle (4 grades) and `vy` at ±0.25 (3 grades);
    240 is "the ball is gone" (after the final kick, or out of reach).

    ## Starting State
    `start="point"` (default): the ball rests on one of the 20 points, uniformly at random;
    `start="ring"`: the ball rests at a uniform random place of the kickable ring.
    `reset(options={"ball_pos": (x, y), "ball_vel": (vx, vy)})` places the ball (velocity
    optional, default still; the position must be on the kickable ring).

    ## Rewards
    Sparse: 1.0 when the final kick succeeds — the ball's movement in the cycle after the kick
    is at least `success_speed · ball_speed_max` fast and within `success_angle` degrees of
    +x — and 0 otherwise.  The paper's reinforcement function is the fuzzy reward
    `kick_reward` over the ball's state (distance and angle, :class:`KickFeatures`): wrap with
    `FuzzyRewardWrapper(env, load_builtin("kick_reward"), kick_features)`.  The ablation
    `kick_reward_outcome` grades each kick's outcome instead (`kick_outcome_features`).

    ## Episode End
    Terminated after the final kick, or when an intermediate kick leaves the ball outside
    the kickable area (failure).  Truncated after `max_kicks` kicks without a final kick.

    ## Information
    `reset()` and `step()` return `{"distance": d, "angle": t, "speed_error": e,
    "direction_error": g, "ball_speed": s, "kicks": k, "success": b, "kickable": h}`:
    `ball_speed` is the length of the ball's movement in the cycle just simulated (0 at
    reset); `speed_error = |3.0 − ball_speed|`; `direction_error` the angle between that
    movement and +x in degrees (0 for no movement); `distance` and `angle` (degrees, −180…180,
    + = left) the ball's polar position at its next kick, or, after the final kick, where
    the final kick was taken; `kicks` the kicks so far; `success` as under Rewards;
    `kickable` whether the player still holds the ball (False after the final kick or a
    lost ball).

    ## Arguments
    | argument | default | meaning |
    |----------|---------|---------|
    | `render_mode` | `None` | `"ansi"`, `"rgb_array"` or `"human"` (a pygame window) |
    | `noise` | `True` | kick_rand and ball_rand noise of the server |
    | `max_kicks` | `5` | kicks before truncation |
    | `success_speed` | `0.9` | fraction of `ball_speed_max` a successful kick reaches |
    | `success_angle` | `10.0` | largest direction error (degrees) of a successful kick |
    | `start` | `"point"` | `"point"` or `"ring"` (see Starting State) |
    | `params` | `ServerParams()` | the server parameters |

    `get_state()` / `set_state()` give the JSON-ready state (ball, kicks) for checkpoints.

    ## References
    Z. Zhai, W. Chen, X. Li, J. Guo, *A Modified Average Reward Reinforcement Learning Based
    on Fuzzy Reward Function*, IMECS 2009, §III.  rcssserver 19.0.0, `src/player.cpp`
    (`Player::kick`), `src/object.cpp` (`MPObject::_inc`).

    ## Version History
    - v0: initial version.
    """

    metadata = {"render_modes": ["ansi", "rgb_array", "human"], "render_fps": 10}
    server_version = RCSSSERVER_VERSION

    def __init__(self, render_mode: str | None = None, noise: bool = True, max_kicks: int = 5,
                 success_speed: float = 0.9, success_angle: float = 10.0, start: str = "point",
                 params: ServerParams | None = None) -> None:
        where = "RoboCupKickEnv"
        if render_mode is not None:
            v.check_choice("render_mode", render_mode, tuple(self.metadata["render_modes"]), where)
        self.render_mode = render_mode
        self.noise = bool(noise)
        self.max_kicks = v.check_int("max_kicks", max_kicks, 1, where=where)
        self.success_speed = v.check_range("success_speed", success_speed, 0.0, 1.0, where=where)
        self.success_angle = v.check_range("success_angle", success_angle, 0.0, 180.0, where=where)
        self.start = v.check_choice("start", start, STARTS, where)
        self.params = ServerParams() if params is None else params
        self.grid = KickGrid(self.params)
        self._P = self.params.vector()
        self.points = self.grid.points()
        self.final_action = self.grid.n_points
        self.action_space = spaces.Discrete(self.grid.n_points + 1)
        self.observation_space = spaces.Discrete(self.grid.n_states)
        self.task = kc.task_vector(self)
        self._st = np.zeros(kc.ST_SIZE)
        self._info_v = np.zeros(kc.INFO_SIZE)
        self.ball_pos = self.points[0].copy()
        self.ball_vel = np.zeros(2)
        self.kicks = 0
        self.done = False
        self._info: dict[str, Any] = {}
        self._put(self.ball_pos, self.ball_vel)

    # ---------------------------------------------------------------- helpers
    def _put(self, pos: np.ndarray, vel: np.ndarray) -> None:
        """The ball at ``pos`` with velocity ``vel``, no kicks yet (:func:`~fuzzyrl.envs.kick.compiled.place`)."""
        kc.place(self.task, *self.grid.arrays, self._st, float(pos[0]), float(pos[1]), float(vel[0]),
                 float(vel[1]), self._info_v)
        self._take_state()

    def _take_state(self) -> None:
        """The attributes from the compiled state and information vectors."""
        st = self._st
        self.ball_pos = st[kc.PX:kc.PY + 1].copy()
        self.ball_vel = st[kc.VX:kc.VY + 1].copy()
        self.kicks = int(st[kc.KICKS])
        self.done = bool(st[kc.DONE])
        self._info = kc.info_dict(self._info_v)

    def _obs(self) -> int:
        if self.done:
            return self.grid.gone_state
        return self.grid.state_1(self.ball_pos, self.ball_vel)

    def is_success(self, move: Any) -> Any:
        """Whether a final kick's movement ``(…, 2)`` succeeds (see Rewards)."""
        speed, direction = speed_and_direction(move)
        return (speed >= self.success_speed * self.params.ball_speed_max) & (direction <= self.success_angle)

    def command(self, action: int) -> tuple[float, float]:
        """The ``(power, direction_deg)`` kick command that ``action`` stands for now."""
        if action == self.final_action:
            p, d = final_kick(self.ball_pos, self.ball_vel, self.params)
        else:
            p, d, _ = kick_to_point(self.ball_pos, self.ball_vel, self.points[action], self.params)
        return float(p[0]), float(d[0])

    # ---------------------------------------------------------------- API
    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None) -> tuple[int, dict[str, Any]]:
        super().reset(seed=seed)
        if options and "ball_pos" in options:
            self._place(options["ball_pos"], options.get("ball_vel", (0.0, 0.0)))
            self.render_if_human()
            return self._obs(), dict(self._info)
        if self.start == "point":
            kc.reset_point(self.task, self.points, *self.grid.arrays, self._st, self._info_v, self.np_random)
            self._take_state()
        else:
            u = self.np_random.random(2)
            lo, hi = self.params.min_distance, self.params.kickable_area
            r = np.sqrt(lo * lo + u[0] * (hi * hi - lo * lo))
            th = -np.pi + 2.0 * np.pi * u[1]
            self._put(np.array([r * np.cos(th), r * np.sin(th)]), np.zeros(2))
        self.render_if_human()
        return self._obs(), dict(self._info)

    def _place(self, pos: Any, vel: Any) -> None:
        where = "RoboCupKickEnv.reset(options=...)"
        p, u = (np.asarray(x, dtype=np.float64) for x in (pos, vel))
        if p.shape != (2,) or u.shape != (2,) or not (np.all(np.isfinite(p)) and np.all(np.isfinite(u))):
            raise ValueError(f"{where}: ball_pos={pos!r} and ball_vel={vel!r} must be finite (x, y) pairs")
        if not self.params.min_distance <= float(np.hypot(*p)) <= self.params.kickable_area:
            raise ValueError(f"{where}: ball_pos={pos!r} is not in the kickable ring "
                             f"[{self.params.min_distance:g}, {self.params.kickable_area:g}] m from the player")
        self._put(p, u)

    def step(self, action: int) -> tuple[int, float, bool, bool, dict[str, Any]]:
        if not self._was_reset:
            raise need_reset("RoboCupKickEnv")
        a = discrete_action("RoboCupKickEnv", action, self.final_action + 1)
        if self.done:
            return self._obs(), 0.0, True, False, dict(self._info)
        st = self._st
        st[kc.PX:kc.PY + 1], st[kc.VX:kc.VY + 1] = self.ball_pos, self.ball_vel
        st[kc.KICKS], st[kc.DONE] = self.kicks, 0.0
        obs, reward, _, truncated = kc.step_drawing(self._P, self.task, self.points, *self.grid.arrays, st, a,
                                                    self.noise, self.np_random, self._info_v)
        self._take_state()
        self.render_if_human()
        return int(obs), float(reward), self.done, bool(truncated), dict(self._info)

    # ---------------------------------------------------------------- checkpoints
    def get_state(self) -> dict[str, Any]:
        """JSON-ready state (the generator is checkpointed by the platform)."""
        return {"ball_pos": self.ball_pos.tolist(), "ball_vel": self.ball_vel.tolist(),
                "kicks": self.kicks, "done": self.done, "info": dict(self._info)}

    def set_state(self, state: dict[str, Any]) -> None:
        """Restore :meth:`get_state`; every entry is checked first (a SaveFileError naming it)."""
        where = "RoboCupKickEnv state"
        d = checked(where, state, kick_schema(self.params))
        pos = np.array(d["ball_pos"], dtype=np.float64)
        if not d["done"] and float(np.hypot(*pos)) > self.params.kickable_area:
            raise Loaded(where).fail(f"'ball_pos' = {d['ball_pos']} is outside the kickable area "
                                     f"({self.params.kickable_area:g} m) of a ball still held ('done' = false)")
        self.ball_pos, self.ball_vel = pos, np.array(d["ball_vel"], dtype=np.float64)
        self.kicks, self.done = d["kicks"], d["done"]
        self._info = d["info"]

    # ---------------------------------------------------------------- rendering
    def render(self) -> str | np.ndarray | None:
        if self.render_mode == "ansi":
            return self._render_ansi()
        if self.render_mode in ("rgb_array", "human"):
            return self.present(self._render_rgb())
        return None

    def _render_ansi(self) -> str:
        cell = int(self.grid.cell(self.ball_pos)[0]) if not self.done else -1
        where = f"cell {cell}" if cell >= 0 else "gone"
        return (f"kick {self.kicks}: ball ({self.ball_pos[0]:+.3f}, {self.ball_pos[1]:+.3f}) "
                f"vel ({self.ball_vel[0]:+.3f}, {self.ball_vel[1]:+.3f}) {where}, "
                f"last speed {self._info['ball_speed']:.3f}\n")

    def _render_rgb(self, size: int = 128) -> np.ndarray:
        half = 1.6  # metres shown either side of the player
        img = np.full((size, size, 3), 40, dtype=np.uint8)
        ys, xs = np.mgrid[0:size, 0:size]
        wx = (xs + 0.5) / size * 2 * half - half
        wy = half - (ys + 0.5) / size * 2 * half
        r = np.hypot(wx, wy)
        img[r <= self.params.kickable_area] = (40, 110, 40)
        img[r <= self.params.player_size] = (220, 220, 60)
        px = 2 * half / size
        for p in self.points:
            img[np.hypot(wx - p[0], wy - p[1]) <= 1.5 * px] = (200, 200, 200)
        if not self.done or np.hypot(*self.ball_pos) <= half:
            img[np.hypot(wx - self.ball_pos[0], wy - self.ball_pos[1]) <= max(self.params.ball_size, 2 * px)] = (
                230, 60, 60)
        return img
