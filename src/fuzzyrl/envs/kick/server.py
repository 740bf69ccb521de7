"""The Soccer Server's ball and kick model (rcssserver 19.0.0 defaults), batched over NumPy arrays.

Zhai et al. (IMECS 2009 §III.A, eqs. 7–11) plan kicks with the Soccer Server's
ball model; this module is that model, written from the formulas of rcssserver 19.0.0
(``Player::kick`` in ``src/player.cpp``, ``MPObject::_inc`` and ``MPObject::noise`` in
``src/object.cpp``, defaults from ``src/serverparam.cpp``).  Post collisions, wind (off by
default) and player–ball collisions are not modelled.

**Kick** (:func:`kick_acceleration`), with the player at the origin facing ``body_deg``:

1. ``power`` is clamped to ``[minpower, maxpower]``, ``direction`` to ``[-180°, 180°]``;
2. kickable when ``|ball| ≤ kickable_area = player_size + ball_size + kickable_margin``
   (``1.085``); otherwise the kick fails and gives no acceleration;
3. ``dir_diff = |angle from the body to the ball|`` (0…π), ``dist_ball = |ball| − player_size −
   ball_size`` (0…kickable_margin for a ball on the kickable ring);
4. ``eff_power = power · kick_power_rate · (1 − 0.25·dir_diff/π − 0.25·dist_ball/kickable_margin)``
   (the *kick factor* runs from 1 down to 0.5 on the ring; not clipped, as in the source);
   acceleration = ``eff_power`` in the direction ``body + direction``;
5. kick noise: ``pos_rate = 0.5 + 0.25·(dir_diff/π + dist_ball/kickable_margin)``,
   ``speed_rate = 0.5 + 0.5·|v_ball| / (ball_speed_max · ball_decay)``,
   ``max_rand = kick_rand · |power|/maxpower · (pos_rate + speed_rate)``; a vector of length
   ``U(0, max_rand)`` at angle ``U(−π, π)`` is added to the acceleration (the source draws
   ``drand(0, max_rand)``; for a negative power that is a vector of the same distribution).

**Ball step** (:func:`ball_step`, one 100 ms cycle):

1. only when the acceleration is non-zero: cap it at ``ball_accel_max``, add it to the
   velocity, cap the speed at ``ball_speed_max``;
2. always: add movement noise of length ``U(0, ball_rand·|v|)`` at angle ``U(−π, π)`` (so the
   movement of a cycle can exceed ``ball_speed_max`` by up to ``ball_rand``, as in the source);
3. ``position += velocity``; the movement of the cycle is this velocity (eq. 7's ``u``);
4. ``velocity *= ball_decay`` (eq. 8).

Random draws: each function takes ``rng`` (a :class:`numpy.random.Generator`) or ``None``
for the noiseless model, and draws one ``rng.random((n, 2))`` block per call: column 0 the
length fraction, column 1 the angle fraction of each batch row.  The arithmetic is one set
of scalar Numba kernels (``_kick_1``, ``_step_1``) that every path calls — the NumPy batch
functions here, the kick env's single step, the planner — so the same draws give the same
numbers everywhere.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np
from numba import njit

from fuzzyrl.validation import check_range

__all__ = ["RCSSSERVER_VERSION", "ServerParams", "ball_step", "kick_acceleration", "kick_factor"]

RCSSSERVER_VERSION = "19.0.0"
FloatArray = np.ndarray

# index of each parameter in the float64 vector the kernels take (ServerParams.vector())
(BALL_SIZE, BALL_DECAY, BALL_RAND, BALL_SPEED_MAX, BALL_ACCEL_MAX, KICK_POWER_RATE, KICK_RAND, MAXPOWER,
 MINPOWER, KICKABLE_MARGIN, PLAYER_SIZE, MIN_MOMENT, MAX_MOMENT) = range(13)


@dataclass(frozen=True)
class ServerParams:
    """Soccer Server parameters of the ball, the kick and the default player type.

    Defaults are rcssserver 19.0.0's (``src/serverparam.cpp``, default heterogeneous type 0).
    Distances in metres, speeds in metres per cycle (100 ms), angles in degrees.
    """

    ball_size: float = 0.085
    ball_decay: float = 0.94
    ball_rand: float = 0.05
    ball_speed_max: float = 3.0
    ball_accel_max: float = 2.7
    kick_power_rate: float = 0.027
    kick_rand: float = 0.1
    maxpower: float = 100.0
    minpower: float = -100.0
    kickable_margin: float = 0.7
    player_size: float = 0.3
    min_moment: float = -180.0
    max_moment: float = 180.0

    def __post_init__(self) -> None:
        for name in ("ball_size", "ball_speed_max", "ball_accel_max", "kick_power_rate", "maxpower",
                     "kickable_margin", "player_size"):
            check_range(name, getattr(self, name), 0.0, low_inclusive=False, where="ServerParams")
        for name in ("ball_rand", "kick_rand"):
            check_range(name, getattr(self, name), 0.0, where="ServerParams")
        check_range("ball_decay", self.ball_decay, 0.0, 1.0, where="ServerParams")
        check_range("minpower", self.minpower, None, self.maxpower, where="ServerParams")
        check_range("min_moment", self.min_moment, None, self.max_moment, where="ServerParams")

    @property
    def kickable_area(self) -> float:
        """``player_size + ball_size + kickable_margin`` (1.085 by default)."""
        return self.player_size + self.ball_size + self.kickable_margin

    @property
    def min_distance(self) -> float:
        """The ball's centre distance when it touches the player: ``player_size + ball_size``."""
        return self.player_size + self.ball_size

    def without_noise(self) -> ServerParams:
        """The same parameters with ``kick_rand = ball_rand = 0``."""
        return ServerParams(**{**asdict(self), "kick_rand": 0.0, "ball_rand": 0.0})

    def to_dict(self) -> dict[str, float]:
        return {k: float(v) for k, v in asdict(self).items()}

    def vector(self) -> np.ndarray:
        """The parameters as the float64 vector the kernels take (field order)."""
        return np.array(list(asdict(self).values()), dtype=np.float64)


# ------------------------------------------------------------------ scalar kernels
@njit(cache=True, inline="always")
def _wrap_rad(a: float) -> float:
    return (a + math.pi) % (2.0 * math.pi) - math.pi


@njit(cache=True)
def _factor_1(P: np.ndarray, px: float, py: float, body_rad: float) -> float:
    dir_diff = abs(_wrap_rad(math.atan2(py, px) - body_rad))
    dist_ball = math.hypot(px, py) - P[PLAYER_SIZE] - P[BALL_SIZE]
    return 1.0 - 0.25 * dir_diff / math.pi - 0.25 * dist_ball / P[KICKABLE_MARGIN]


@njit(cache=True)
def _kick_1(P: np.ndarray, px: float, py: float, vx: float, vy: float, power: float, direction: float,
            body_deg: float, u_len: float, u_ang: float) -> tuple[float, float, bool]:
    """``Player::kick``: the acceleration (ax, ay) and whether the ball was kickable."""
    power = min(max(power, P[MINPOWER]), P[MAXPOWER])
    direction = min(max(direction, P[MIN_MOMENT]), P[MAX_MOMENT])
    dist = math.hypot(px, py)
    area = P[PLAYER_SIZE] + P[BALL_SIZE] + P[KICKABLE_MARGIN]
    if px * px + py * py > area * area:
        return 0.0, 0.0, False
    body = body_deg * math.pi / 180.0
    dir_diff = abs(_wrap_rad(math.atan2(py, px) - body))
    dist_ball = dist - P[PLAYER_SIZE] - P[BALL_SIZE]
    eff = power * P[KICK_POWER_RATE] * (1.0 - 0.25 * dir_diff / math.pi - 0.25 * dist_ball / P[KICKABLE_MARGIN])
    theta = direction * math.pi / 180.0 + body
    ax, ay = eff * math.cos(theta), eff * math.sin(theta)
    pos_rate = 0.5 + 0.25 * (dir_diff / math.pi + dist_ball / P[KICKABLE_MARGIN])
    speed_rate = 0.5 + 0.5 * math.hypot(vx, vy) / (P[BALL_SPEED_MAX] * P[BALL_DECAY])
    max_rand = P[KICK_RAND] * abs(power) / P[MAXPOWER] * (pos_rate + speed_rate)
    length = u_len * max_rand
    angle = -math.pi + 2.0 * math.pi * u_ang
    return ax + length * math.cos(angle), ay + length * math.sin(angle), True


@njit(cache=True)
def _step_1(P: np.ndarray, px: float, py: float, vx: float, vy: float, ax: float, ay: float,
            u_len: float, u_ang: float) -> tuple[float, float, float, float, float, float]:
    """``MPObject::_inc``: (position, velocity, movement) after one cycle."""
    if ax != 0.0 or ay != 0.0:
        a_len = math.hypot(ax, ay)
        if a_len > P[BALL_ACCEL_MAX]:
            ax, ay = ax * (P[BALL_ACCEL_MAX] / a_len), ay * (P[BALL_ACCEL_MAX] / a_len)
        vx, vy = vx + ax, vy + ay
        speed = math.hypot(vx, vy)
        if speed > P[BALL_SPEED_MAX]:
            vx, vy = vx * (P[BALL_SPEED_MAX] / speed), vy * (P[BALL_SPEED_MAX] / speed)
    length = u_len * P[BALL_RAND] * math.hypot(vx, vy)
    angle = -math.pi + 2.0 * math.pi * u_ang
    mx, my = vx + length * math.cos(angle), vy + length * math.sin(angle)
    return px + mx, py + my, P[BALL_DECAY] * mx, P[BALL_DECAY] * my, mx, my


@njit(cache=True)
def _kick_batch(P: np.ndarray, pos: np.ndarray, vel: np.ndarray, power: np.ndarray, direction: np.ndarray,
                body_deg: float, u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    n = pos.shape[0]
    acc = np.empty((n, 2))
    ok = np.empty(n, dtype=np.bool_)
    for i in range(n):
        acc[i, 0], acc[i, 1], ok[i] = _kick_1(P, pos[i, 0], pos[i, 1], vel[i, 0], vel[i, 1], power[i],
                                              direction[i], body_deg, u[i, 0], u[i, 1])
    return acc, ok


@njit(cache=True)
def _step_batch(P: np.ndarray, pos: np.ndarray, vel: np.ndarray, acc: np.ndarray,
                u: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    n = pos.shape[0]
    p2, v2, m = np.empty((n, 2)), np.empty((n, 2)), np.empty((n, 2))
    for i in range(n):
        p2[i, 0], p2[i, 1], v2[i, 0], v2[i, 1], m[i, 0], m[i, 1] = _step_1(
            P, pos[i, 0], pos[i, 1], vel[i, 0], vel[i, 1], acc[i, 0], acc[i, 1], u[i, 0], u[i, 1])
    return p2, v2, m


# ------------------------------------------------------------------ NumPy faces
def _rows(x: Any) -> FloatArray:
    a = np.asarray(x, dtype=np.float64)
    return np.ascontiguousarray(a.reshape(1, 2) if a.ndim == 1 else a)


def _uniforms(n: int, rng: np.random.Generator | None) -> FloatArray:
    return np.zeros((n, 2)) if rng is None else rng.random((n, 2))


def kick_factor(ball_pos: Any, params: ServerParams, body_deg: float = 0.0) -> FloatArray:
    """``1 − 0.25·dir_diff/π − 0.25·dist_ball/kickable_margin`` for balls at ``ball_pos`` (n, 2)."""
    pos = _rows(ball_pos)
    P, body = params.vector(), math.radians(body_deg)
    return np.array([_factor_1(P, x, y, body) for x, y in pos])


def kick_acceleration(
    ball_pos: Any,
    ball_vel: Any,
    power: Any,
    direction_deg: Any,
    params: ServerParams,
    rng: np.random.Generator | None = None,
    body_deg: float = 0.0,
) -> tuple[FloatArray, np.ndarray]:
    """The acceleration a ``kick power direction`` command gives the ball (``Player::kick``).

    ``ball_pos``/``ball_vel``: (n, 2) or (2,) relative to the player; ``power``, ``direction_deg``:
    scalars or (n,).  Returns ``(accel (n, 2), kickable (n,) bool)``; a ball out of reach gets
    zero acceleration (its row of the draw block is still taken).
    """
    pos, vel = _rows(ball_pos), _rows(ball_vel)
    n = pos.shape[0]
    p = np.ascontiguousarray(np.broadcast_to(np.asarray(power, dtype=np.float64), (n,)))
    d = np.ascontiguousarray(np.broadcast_to(np.asarray(direction_deg, dtype=np.float64), (n,)))
    return _kick_batch(params.vector(), pos, vel, p, d, float(body_deg), _uniforms(n, rng))


def ball_step(
    ball_pos: Any,
    ball_vel: Any,
    accel: Any,
    params: ServerParams,
    rng: np.random.Generator | None = None,
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """One cycle of the ball (``MPObject::_inc``): returns ``(position, velocity, movement)``.

    ``movement`` is the cycle's displacement (the velocity after acceleration, caps and noise,
    before the decay); ``velocity`` is ``ball_decay · movement``.
    """
    pos, vel, acc = _rows(ball_pos), _rows(ball_vel), _rows(accel)
    return _step_batch(params.vector(), pos, vel, acc, _uniforms(pos.shape[0], rng))
