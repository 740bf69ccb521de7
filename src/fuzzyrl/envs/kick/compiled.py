"""The kick task's step, reset and information, compiled: one implementation, called by
:class:`~fuzzyrl.envs.kick.env.RoboCupKickEnv` (one step at a time, from Python) and by
compiled training loops (many episodes in one call).

The ball's state is a float vector ``st`` (``PX, PY, VX, VY, KICKS, DONE``), a step's
information a float vector ``info`` (``I_*``, the env's info dict in that order), the task's
constants a float vector ``task`` (``T_*``, from :func:`task_vector`).  The cycle itself (the
command, the kick, the ball's step) is :func:`~fuzzyrl.envs.kick.planner._cycle_1`, the
observation :func:`~fuzzyrl.envs.kick.grid._state_1`.  Uniforms: four per step (kick noise
length and angle, ball noise length and angle; zeros without noise), one
``integers(0, n_points)`` per point start, drawn by the caller or from the Generator given.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numba import njit

from fuzzyrl.envs.kick.grid import _state_1
from fuzzyrl.envs.kick.planner import _cycle_1
from fuzzyrl.runtime_args import runtime_bool

__all__ = ["INFO_KEYS", "info_dict", "info_vector", "reset_point", "step", "step_drawing", "task_vector"]

PX, PY, VX, VY, KICKS, DONE, ST_SIZE = range(7)
(I_DISTANCE, I_ANGLE, I_SPEED_ERROR, I_DIRECTION_ERROR, I_BALL_SPEED, I_KICKS, I_SUCCESS, I_KICKABLE,
 INFO_SIZE) = range(9)
#: the env's info keys, in the order of the info vector
INFO_KEYS = ("distance", "angle", "speed_error", "direction_error", "ball_speed", "kicks", "success", "kickable")
T_FINAL, T_MAX_KICKS, T_SUCCESS_SPEED, T_SUCCESS_ANGLE, T_KICKABLE, T_SPEED_MAX, T_GONE, TASK_SIZE = range(8)

#: ``math.degrees``'s factor (CPython multiplies by 180/π)
RAD_TO_DEG = 180.0 / math.pi


def task_vector(env: Any) -> np.ndarray:
    """The ``task`` vector of a :class:`~fuzzyrl.envs.kick.env.RoboCupKickEnv`."""
    t = np.zeros(TASK_SIZE)
    t[T_FINAL] = env.final_action
    t[T_MAX_KICKS] = env.max_kicks
    t[T_SUCCESS_SPEED] = env.success_speed * env.params.ball_speed_max
    t[T_SUCCESS_ANGLE] = env.success_angle
    t[T_KICKABLE] = env.params.kickable_area
    t[T_SPEED_MAX] = env.params.ball_speed_max
    t[T_GONE] = env.grid.gone_state
    return t


@njit(cache=True)
def info_vector(task: Any, ax: float, ay: float, mx: float, my: float, kicks: float, success: bool,
                kickable: bool, info: Any) -> None:
    """The env's information (see its docstring) from where the ball is, or was kicked from
    (``ax, ay``), and the cycle's movement ``mx, my``, into ``info``."""
    speed = math.hypot(mx, my)
    info[I_DISTANCE] = math.hypot(ax, ay)
    info[I_ANGLE] = math.atan2(ay, ax) * RAD_TO_DEG
    info[I_SPEED_ERROR] = abs(task[T_SPEED_MAX] - speed)
    info[I_DIRECTION_ERROR] = abs(math.atan2(my, mx) * RAD_TO_DEG) if speed > 0.0 else 0.0
    info[I_BALL_SPEED] = speed
    info[I_KICKS] = kicks
    info[I_SUCCESS] = 1.0 if success else 0.0
    info[I_KICKABLE] = 1.0 if kickable else 0.0


def info_dict(info: np.ndarray) -> dict[str, Any]:
    """The info vector as the env's info dict (``kicks`` an int, ``success``/``kickable`` bools)."""
    v = info.tolist()
    return {"distance": v[I_DISTANCE], "angle": v[I_ANGLE], "speed_error": v[I_SPEED_ERROR],
            "direction_error": v[I_DIRECTION_ERROR], "ball_speed": v[I_BALL_SPEED], "kicks": int(v[I_KICKS]),
            "success": v[I_SUCCESS] != 0.0, "kickable": v[I_KICKABLE] != 0.0}  # fmt: skip


@njit(cache=True)
def observe(task: Any, g: Any, vxe: Any, vye: Any, st: Any) -> int:
    """The observation of the ball's state ``st`` (the gone state once done)."""
    if st[DONE] != 0.0:
        return int(task[T_GONE])
    return _state_1(g, vxe, vye, st[PX], st[PY], st[VX], st[VY])


@njit(cache=True)
def place(task: Any, g: Any, vxe: Any, vye: Any, st: Any, px: float, py: float, vx: float, vy: float,
          info: Any) -> int:
    """Put the ball at ``(px, py)`` with velocity ``(vx, vy)``, no kicks yet; its observation."""
    st[PX], st[PY], st[VX], st[VY], st[KICKS], st[DONE] = px, py, vx, vy, 0.0, 0.0
    info_vector(task, px, py, 0.0, 0.0, 0.0, runtime_bool(False), runtime_bool(True), info)
    return observe(task, g, vxe, vye, st)


@njit(cache=True)
def reset_point(task: Any, points: Any, g: Any, vxe: Any, vye: Any, st: Any, info: Any, rng: Any) -> int:
    """The point start: the ball still on one of the points, uniformly at random
    (``rng.integers(0, n_points)``); its observation."""
    k = rng.integers(0, points.shape[0])
    return place(task, g, vxe, vye, st, points[k, 0], points[k, 1], 0.0, 0.0, info)


@njit(cache=True)
def step(P: Any, task: Any, points: Any, g: Any, vxe: Any, vye: Any, st: Any, a: int, u: Any,
         info: Any) -> tuple[int, float, bool, bool]:
    """One kick of a ball still held (``st[DONE]`` 0): action ``a`` (a point, or the final kick)
    with the uniforms ``u[0:4]``; updates ``st`` and ``info``; returns ``(observation, reward,
    terminated, truncated)`` (the env's Rewards and Episode End)."""
    px, py, vx, vy = st[PX], st[PY], st[VX], st[VY]
    final = a == int(task[T_FINAL])
    k = 0 if final else a
    npx, npy, nvx, nvy, mx, my = _cycle_1(P, px, py, vx, vy, final, points[k, 0], points[k, 1], 0.0, u)
    kicks = st[KICKS] + 1.0
    st[PX], st[PY], st[VX], st[VY], st[KICKS] = npx, npy, nvx, nvy, kicks
    if final:
        done = True
        info_vector(task, px, py, mx, my, kicks, runtime_bool(False), runtime_bool(False), info)
        success = info[I_BALL_SPEED] >= task[T_SUCCESS_SPEED] and info[I_DIRECTION_ERROR] <= task[T_SUCCESS_ANGLE]
        info[I_SUCCESS] = 1.0 if success else 0.0
    else:
        done = math.hypot(npx, npy) > task[T_KICKABLE]
        info_vector(task, npx, npy, mx, my, kicks, runtime_bool(False), not done, info)
    st[DONE] = 1.0 if done else 0.0
    truncated = not done and kicks >= task[T_MAX_KICKS]
    return observe(task, g, vxe, vye, st), info[I_SUCCESS], done, truncated


@njit(cache=True)
def step_drawing(P: Any, task: Any, points: Any, g: Any, vxe: Any, vye: Any, st: Any, a: int, noise: bool,
                 rng: Any, info: Any) -> tuple[int, float, bool, bool]:
    """:func:`step` with its four uniforms drawn from the Generator ``rng`` (``rng.random(4)``,
    as the env draws them; none without ``noise``)."""
    u = rng.random(4) if noise else np.zeros(4)
    return step(P, task, points, g, vxe, vye, st, a, u, info)


@njit(cache=True)
def kick_features(task: Any, info: Any, x: Any) -> None:
    """The ``kick_reward`` system's inputs (``distance``, ``angle``) from a step's information,
    into ``x``: :class:`~fuzzyrl.envs.kick.env.KickFeatures`'s rule."""
    if info[I_KICKABLE] != 0.0:
        x[0] = info[I_DISTANCE]
        x[1] = abs(info[I_ANGLE])
    else:
        x[0] = max(info[I_BALL_SPEED], task[T_KICKABLE])
        x[1] = info[I_DIRECTION_ERROR]


@njit(cache=True)
def outcome_features(info: Any, x: Any) -> None:
    """The ablation ``kick_reward_outcome``'s inputs (distance, speed error, direction error)."""
    x[0] = info[I_DISTANCE]
    x[1] = info[I_SPEED_ERROR]
    x[2] = info[I_DIRECTION_ERROR]
