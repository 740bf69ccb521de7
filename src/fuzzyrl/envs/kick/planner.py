"""Kick commands the kick task's actions stand for (Zhai et al. 2009 §III.B, fuzzyrl's construction).

* :func:`kick_to_point`: the ``(power, direction)`` that puts the ball on a target point at
  the next cycle when there is no noise.  The ball moves by its velocity after the kick, so
  the needed acceleration is ``a = (target − pos) − vel``; ``power = |a| / (kick_power_rate ·
  kick factor)``, ``direction = angle(a) − body``.  When that power exceeds ``maxpower`` the
  command is clamped to ``maxpower`` in the same direction (the ball falls short) and the
  point is reported unreachable.
* :func:`final_kick`: the kick whose noiseless result is closest to the desired velocity
  ``v* = (ball_speed_max, 0)`` (along +x).  With ``need = v* − vel`` and the largest
  acceleration ``A = min(maxpower · kick_power_rate · factor, ball_accel_max)``: ``a = need``
  if ``|need| ≤ A``, else ``a = A · need/|need|`` (the nearest point of the reachable disc).
* :func:`kick_cycle`: one cycle of the task — the command, the kick, the ball's step — in
  one compiled call (the env's step), drawing the kick's and then the ball's noise.

All NumPy functions take (n, 2) batches (or one (2,) row) and return (n,) arrays.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numba import njit

from fuzzyrl.envs.kick.server import (
    BALL_ACCEL_MAX,
    BALL_SPEED_MAX,
    KICK_POWER_RATE,
    MAXPOWER,
    ServerParams,
    _factor_1,
    _kick_1,
    _rows,
    _step_1,
)

__all__ = ["desired_velocity", "final_kick", "kick_cycle", "kick_cycles", "kick_to_point"]


def desired_velocity(params: ServerParams) -> np.ndarray:
    """The kick task's goal: ``ball_speed_max`` along +x."""
    return np.array([params.ball_speed_max, 0.0])


@njit(cache=True)
def _command_1(P: np.ndarray, ax: float, ay: float, factor: float, body_deg: float) -> tuple[float, float]:
    a_len = math.hypot(ax, ay)
    power = a_len / (P[KICK_POWER_RATE] * max(factor, 1e-12))
    if a_len == 0.0:
        return 0.0, 0.0
    direction = math.atan2(ay, ax) * 180.0 / math.pi - body_deg
    return power, (direction + 180.0) % 360.0 - 180.0


@njit(cache=True)
def _to_point_1(P: np.ndarray, px: float, py: float, vx: float, vy: float, tx: float, ty: float,
                body_deg: float) -> tuple[float, float, bool]:
    ax, ay = (tx - px) - vx, (ty - py) - vy
    factor = _factor_1(P, px, py, body_deg * math.pi / 180.0)
    power, direction = _command_1(P, ax, ay, factor, body_deg)
    tol = 1.0 + 1e-12
    ok = (power <= P[MAXPOWER] * tol and math.hypot(ax, ay) <= P[BALL_ACCEL_MAX] * tol
          and math.hypot(tx - px, ty - py) <= P[BALL_SPEED_MAX])
    return min(power, P[MAXPOWER]), direction, ok


@njit(cache=True)
def _final_1(P: np.ndarray, px: float, py: float, vx: float, vy: float, body_deg: float) -> tuple[float, float]:
    factor = _factor_1(P, px, py, body_deg * math.pi / 180.0)
    nx, ny = P[BALL_SPEED_MAX] - vx, -vy
    reach = min(P[MAXPOWER] * P[KICK_POWER_RATE] * factor, P[BALL_ACCEL_MAX])
    n_len = math.hypot(nx, ny)
    if n_len > reach:
        nx, ny = nx * (reach / n_len), ny * (reach / n_len)
    power, direction = _command_1(P, nx, ny, factor, body_deg)
    return min(power, P[MAXPOWER]), direction


@njit(cache=True)
def _cycle_1(P: np.ndarray, px: float, py: float, vx: float, vy: float, final: bool, tx: float, ty: float,
             body_deg: float, u: np.ndarray) -> tuple[float, float, float, float, float, float]:
    if final:
        power, direction = _final_1(P, px, py, vx, vy, body_deg)
    else:
        power, direction, _ = _to_point_1(P, px, py, vx, vy, tx, ty, body_deg)
    ax, ay, _ = _kick_1(P, px, py, vx, vy, power, direction, body_deg, u[0], u[1])
    return _step_1(P, px, py, vx, vy, ax, ay, u[2], u[3])


def kick_to_point(ball_pos: Any, ball_vel: Any, target: Any, params: ServerParams,
                  body_deg: float = 0.0) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(power, direction_deg, reachable)`` of the kick that moves the ball onto ``target``."""
    pos, vel, tgt = _rows(ball_pos), _rows(ball_vel), _rows(target)
    tgt = np.broadcast_to(tgt, pos.shape)
    P = params.vector()
    out = [_to_point_1(P, p[0], p[1], v[0], v[1], t[0], t[1], float(body_deg))
           for p, v, t in zip(pos, vel, tgt, strict=True)]
    power, direction, ok = (np.array(c) for c in zip(*out, strict=True))
    return power.astype(np.float64), direction.astype(np.float64), ok.astype(bool)


def final_kick(ball_pos: Any, ball_vel: Any, params: ServerParams,
               body_deg: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """``(power, direction_deg)`` of the kick closest to ``ball_speed_max`` along +x."""
    pos, vel = _rows(ball_pos), _rows(ball_vel)
    P = params.vector()
    out = [_final_1(P, p[0], p[1], v[0], v[1], float(body_deg)) for p, v in zip(pos, vel, strict=True)]
    power, direction = (np.array(c, dtype=np.float64) for c in zip(*out, strict=True))
    return power, direction


def kick_cycle(P: np.ndarray, pos: np.ndarray, vel: np.ndarray, final: bool, target: np.ndarray,
               rng: np.random.Generator | None, body_deg: float = 0.0) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """One task cycle for one ball: ``(position, velocity, movement)``.  Draws ``rng.random(4)``
    (kick noise length and angle, then ball noise length and angle) — the same numbers as
    :func:`~fuzzyrl.envs.kick.server.kick_acceleration` then
    :func:`~fuzzyrl.envs.kick.server.ball_step` on a batch of one."""
    u = np.zeros(4) if rng is None else rng.random(4)
    r = _cycle_1(P, float(pos[0]), float(pos[1]), float(vel[0]), float(vel[1]), bool(final),
                 float(target[0]), float(target[1]), float(body_deg), u)
    return np.array(r[0:2]), np.array(r[2:4]), np.array(r[4:6])


@njit(cache=True)
def _cycle_batch(P: np.ndarray, pos: np.ndarray, vel: np.ndarray, final: np.ndarray, target: np.ndarray,
                 body_deg: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    n = pos.shape[0]
    p2, v2, m = np.empty((n, 2)), np.empty((n, 2)), np.empty((n, 2))
    u = np.zeros(4)
    for i in range(n):
        p2[i, 0], p2[i, 1], v2[i, 0], v2[i, 1], m[i, 0], m[i, 1] = _cycle_1(
            P, pos[i, 0], pos[i, 1], vel[i, 0], vel[i, 1], final[i], target[i, 0], target[i, 1], body_deg, u)
    return p2, v2, m


def kick_cycles(P: np.ndarray, pos: np.ndarray, vel: np.ndarray, final: np.ndarray, target: np.ndarray,
                body_deg: float = 0.0) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """:func:`kick_cycle` without noise on a batch of balls (rows of ``(n, 2)`` arrays, ``final``
    a bool per row): ``(positions, velocities, movements)``."""
    return _cycle_batch(P, np.ascontiguousarray(pos, dtype=np.float64), np.ascontiguousarray(vel, dtype=np.float64),
                        np.ascontiguousarray(final, dtype=np.bool_), np.ascontiguousarray(target, dtype=np.float64),
                        float(body_deg))
