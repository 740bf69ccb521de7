"""The robot's per-step work as Numba kernels: one implementation for the Python envs and the
compiled learner loops.

:class:`~fuzzyrl.envs.robot.robot.Body` calls :func:`move`, :func:`sense` and
:func:`errors`, and :func:`robot_step` strings them together with a task's command,
observation and reward (Cherroun & Boumehraz 2012 eqs. 7, 12, 13) exactly as
:meth:`RobotEnv.step <fuzzyrl.envs.robot.base.RobotEnv.step>` does, so a compiled loop that
calls :func:`robot_step` gives the env's numbers bit for bit (the same code does the
arithmetic; tested).  Resets (the start draws) stay in Python.

The episode state a kernel reads and writes lives in arrays the env owns:

* ``pose`` — ``Body.pose`` (x, y, heading), updated in place;
* ``path`` / the path length — ``RobotEnv._path``;
* ``st`` — ``float64[ST_SIZE]``: ``E_pos``, ``E_ang``, the three distances, and the counters
  (steps, collisions, collided, reached) as floats (exact below 2^53);
* ``task`` — ``float64[TK_SIZE]``: the task's constants (:func:`task_vector`).
"""

from __future__ import annotations

import math
from typing import Any

import numba
import numpy as np

from fuzzyrl.envs.robot.geometry import _cast, _clearance, _cone

GOAL, WALL, OBSTACLE = 0, 1, 2
TWO_PI = 2.0 * math.pi

# st: the episode state
ST_EPOS, ST_EANG, ST_D0 = 0, 1, 2  # the distances: ST_D0 .. ST_D0 + 2
ST_STEPS, ST_COLLISIONS, ST_COLLIDED, ST_REACHED, ST_PATH_LEN, ST_SIZE = 5, 6, 7, 8, 9, 10
# task: the constants of one env
(TK_KIND, TK_RADIUS, TK_DT, TK_MAX_SPEED, TK_MAX_STEER, TK_MAX_RANGE, TK_RAYS, TK_TARGET_X, TK_TARGET_Y,
 TK_HAS_TARGET, TK_TARGET_RADIUS, TK_TERMINATE, TK_ANGLE_TOL, TK_END_ONLY, TK_D_MIN, TK_SAFETY, TK_ONE_BOX,
 TK_BOX, TK_START_R, TK_MIN_START, TK_HALF_BEAM, TK_SIZE) = (*range(18), 23, 24, 25, 26)
#: start attempts a compiled reset may need uniforms for (3 each) before it hands the reset to Python
RESET_ATTEMPTS = 64
#: observation length per task kind
OBS_SIZE = (2, 3, 5)


@numba.njit(cache=True, nogil=True)
def wrap(a: float) -> float:  # pragma: no cover - compiled
    """``a`` wrapped to ``[−π, π)`` (Python's float ``%``, as ``robot.wrap_angle``)."""
    return (a + math.pi) % TWO_PI - math.pi


@numba.njit(cache=True, nogil=True)
def move(pose: np.ndarray, steer: float, speed: float, max_steer: float, max_speed: float, dt: float,
         radius: float, seg: np.ndarray, circ: np.ndarray) -> bool:  # pragma: no cover - compiled
    """One kinematic step of ``pose`` in place (see :mod:`fuzzyrl.envs.robot.robot`); True on a
    collision (the position is then kept, the new heading taken)."""
    a = min(max(steer, -max_steer), max_steer)
    s = min(max(speed, 0.0), max_speed)
    th = wrap(pose[2] + a)
    pose[2] = th
    nx = pose[0] + s * dt * math.cos(th)
    ny = pose[1] + s * dt * math.sin(th)
    if _clearance(nx, ny, seg, circ) < radius:
        return True
    pose[0] = nx
    pose[1] = ny
    return False


@numba.njit(cache=True, nogil=True)
def sense(pose: np.ndarray, offsets: np.ndarray, angles: np.ndarray, rays: np.ndarray, seg: np.ndarray,
          circ: np.ndarray, max_range: float, radius: float, n_rays: int, half_beam: float,
          out: np.ndarray) -> None:  # pragma: no cover - compiled
    """``[d_front, d_right, d_left]`` into ``out``: each sensor's nearest obstacle in its cone
    of half-angle ``half_beam`` (> 0), else the smallest of its rays; from the robot's edge,
    clipped to ``[0, max_range]``."""
    if half_beam > 0.0:
        for j in range(3):
            d = _cone(pose[0], pose[1], pose[2] + offsets[j * n_rays], half_beam, seg, circ, max_range + radius)
            out[j] = min(max(d - radius, 0.0), max_range)
        return
    for k in range(offsets.shape[0]):
        angles[k] = offsets[k] + pose[2]
    _cast(pose[0], pose[1], angles, seg, circ, max_range + radius, rays)
    for j in range(3):
        d = rays[j * n_rays]
        for k in range(1, n_rays):
            d = min(d, rays[j * n_rays + k])
        out[j] = min(max(d - radius, 0.0), max_range)


@numba.njit(cache=True, nogil=True)
def errors(pose: np.ndarray, tx: float, ty: float) -> tuple[float, float]:  # pragma: no cover - compiled
    """``(E_pos, E_ang)`` from ``pose`` to the target ``(tx, ty)``."""
    dx = tx - pose[0]
    dy = ty - pose[1]
    return math.hypot(dx, dy), wrap(math.atan2(dy, dx) - pose[2])


@numba.njit(cache=True, nogil=True, inline="always")
def _reward(kind: int, task: np.ndarray, st: np.ndarray, e_pos0: float, e_ang0: float,
            d0: np.ndarray) -> float:  # pragma: no cover - compiled
    """Eqs. 7, 12, 13 in the order of :mod:`fuzzyrl.envs.robot.rewards`."""
    collided = st[ST_COLLIDED] != 0.0
    if kind == GOAL:
        reached = st[ST_REACHED] != 0.0
        e_pos1 = st[ST_EPOS]
        e_ang1 = st[ST_EANG]
        if reached:
            r = 4.0
        elif collided:
            r = -3.0
        elif e_pos1 < e_pos0:
            if abs(e_ang1) <= task[TK_ANGLE_TOL]:
                r = 3.0
            elif abs(e_ang1) < abs(e_ang0):
                r = 2.0
            else:
                r = -1.0
        else:
            r = -2.0
        if task[TK_END_ONLY] != 0.0 and not (reached or collided):
            return 0.0
        return r
    if kind == WALL:
        if collided:
            return -2.0
        lowest = min(st[ST_D0], min(st[ST_D0 + 1], st[ST_D0 + 2]))
        return -1.0 if lowest < task[TK_D_MIN] else 0.0
    if collided:
        return -4.0
    for j in range(3):
        after = st[ST_D0 + j]
        if after < d0[j] and after < task[TK_SAFETY]:
            return -1.0
    return 0.0


@numba.njit(cache=True, nogil=True)
def observe(kind: int, st: np.ndarray, obs: np.ndarray) -> None:  # pragma: no cover - compiled
    """The task's observation from the episode state (``OBS_SIZE[kind]`` values)."""
    if kind == GOAL:
        obs[0] = st[ST_EPOS]
        obs[1] = st[ST_EANG]
    elif kind == WALL:
        for j in range(3):
            obs[j] = st[ST_D0 + j]
    else:
        for j in range(3):
            obs[j] = st[ST_D0 + j]
        obs[3] = st[ST_EPOS]
        obs[4] = st[ST_EANG]


@numba.njit(cache=True, nogil=True)
def robot_step(task: np.ndarray, st: np.ndarray, pose: np.ndarray, path: np.ndarray, steer: float, speed: float,
               seg: np.ndarray, circ: np.ndarray, offsets: np.ndarray, scratch: np.ndarray,
               obs: np.ndarray) -> tuple[float, bool]:  # pragma: no cover - compiled
    """``RobotEnv.step`` after the command: move, count, record the path, measure, reward;
    writes the observation into ``obs`` and returns ``(reward, terminated)``.  ``scratch`` is
    ``float64[2 · len(offsets) + 3]``."""
    kind = int(task[TK_KIND])
    n_off = offsets.shape[0]
    d0 = scratch[2 * n_off:2 * n_off + 3]
    for j in range(3):
        d0[j] = st[ST_D0 + j]
    e_pos0 = st[ST_EPOS]
    e_ang0 = st[ST_EANG]
    was = st[ST_COLLIDED] != 0.0
    collided = move(pose, steer, speed, task[TK_MAX_STEER], task[TK_MAX_SPEED], task[TK_DT], task[TK_RADIUS],
                    seg, circ)
    st[ST_COLLIDED] = 1.0 if collided else 0.0
    st[ST_COLLISIONS] += 1.0 if collided and not was else 0.0  # contact events: entering contact
    st[ST_STEPS] += 1.0
    n = int(st[ST_PATH_LEN])
    if n < path.shape[0]:
        path[n, 0] = pose[0]
        path[n, 1] = pose[1]
        st[ST_PATH_LEN] = n + 1
    measure(task, st, pose, seg, circ, offsets, scratch)
    reached = task[TK_HAS_TARGET] != 0.0 and not collided and st[ST_EPOS] <= task[TK_TARGET_RADIUS]
    st[ST_REACHED] = 1.0 if reached else 0.0
    r = _reward(kind, task, st, e_pos0, e_ang0, d0)
    observe(kind, st, obs)
    return r, reached or (collided and task[TK_TERMINATE] != 0.0)


@numba.njit(cache=True, nogil=True)
def distance(x: float, y: float, tx: float, ty: float) -> float:  # pragma: no cover - compiled
    """``hypot(x − tx, y − ty)`` (the start-distance test of ``RobotEnv.reset``)."""
    return math.hypot(x - tx, y - ty)


@numba.njit(cache=True, nogil=True)
def measure(task: np.ndarray, st: np.ndarray, pose: np.ndarray, seg: np.ndarray, circ: np.ndarray,
            offsets: np.ndarray, scratch: np.ndarray) -> None:  # pragma: no cover - compiled
    """``RobotEnv._measure``: the errors to the target and the sensors' readings into ``st``."""
    if task[TK_HAS_TARGET] != 0.0:
        e_pos, e_ang = errors(pose, task[TK_TARGET_X], task[TK_TARGET_Y])
        st[ST_EPOS] = e_pos
        st[ST_EANG] = e_ang
    if int(task[TK_KIND]) != GOAL:
        n_off = offsets.shape[0]
        sense(pose, offsets, scratch[:n_off], scratch[n_off:2 * n_off], seg, circ, task[TK_MAX_RANGE],
              task[TK_RADIUS], int(task[TK_RAYS]), task[TK_HALF_BEAM], st[ST_D0:ST_D0 + 3])


@numba.njit(cache=True, nogil=True)
def reset_one_box(task: np.ndarray, st: np.ndarray, pose: np.ndarray, path: np.ndarray, seg: np.ndarray,
                  circ: np.ndarray, offsets: np.ndarray, scratch: np.ndarray, u: np.ndarray, pos: int,
                  obs: np.ndarray) -> int:  # pragma: no cover - compiled
    """``RobotEnv.reset()`` of a scenario with one start box, its draws read from ``u`` at
    ``pos`` (``Generator.uniform(a, b)`` is ``a + (b − a)·random()``; ``integers(1)`` draws
    nothing): returns the new position in ``u``, or −1 (nothing changed) when
    :data:`RESET_ATTEMPTS` attempts found no start or ``u`` ran out."""
    b = TK_BOX
    r = task[TK_START_R]
    for _ in range(RESET_ATTEMPTS):
        if pos + 3 > u.shape[0]:
            return -1
        x = task[b] + (task[b + 2] - task[b]) * u[pos]
        y = task[b + 1] + (task[b + 3] - task[b + 1]) * u[pos + 1]
        h = task[b + 4] + (task[b + 5] - task[b + 4]) * u[pos + 2]
        pos += 3
        if _clearance(x, y, seg, circ) < r:
            continue
        if task[TK_HAS_TARGET] != 0.0 and distance(x, y, task[TK_TARGET_X], task[TK_TARGET_Y]) < task[TK_MIN_START]:
            continue
        pose[0] = x
        pose[1] = y
        pose[2] = wrap(h)
        st[ST_STEPS] = 0.0
        st[ST_COLLISIONS] = 0.0
        st[ST_COLLIDED] = 0.0
        st[ST_REACHED] = 0.0
        path[0, 0] = x
        path[0, 1] = y
        st[ST_PATH_LEN] = 1.0
        measure(task, st, pose, seg, circ, offsets, scratch)
        observe(int(task[TK_KIND]), st, obs)
        return pos
    return -1


def task_vector(env: Any, kind: int) -> np.ndarray:
    """The constants of the robot env ``env`` (a task of kind ``kind``) for :func:`robot_step`."""
    p = env.params
    t = np.zeros(TK_SIZE)
    t[TK_KIND] = kind
    t[TK_RADIUS], t[TK_DT], t[TK_MAX_SPEED], t[TK_MAX_STEER] = p.radius, p.dt, p.max_speed, p.max_steer
    t[TK_MAX_RANGE], t[TK_RAYS], t[TK_HALF_BEAM] = p.max_range, p.sensor_rays, p.half_beam
    if env.target is not None:
        t[TK_TARGET_X], t[TK_TARGET_Y], t[TK_HAS_TARGET] = env.target[0], env.target[1], 1.0
    t[TK_TARGET_RADIUS], t[TK_TERMINATE] = env.target_radius, float(env.terminate_on_collision)
    t[TK_ANGLE_TOL] = getattr(env, "angle_tolerance", 0.0)
    t[TK_END_ONLY] = float(getattr(env, "reward_mode", "every_step") == "end")
    t[TK_D_MIN] = getattr(env, "d_min", 0.0)
    t[TK_SAFETY] = getattr(env, "safety", 0.0)
    w = env.world
    if len(w.starts) == 1:
        t[TK_ONE_BOX] = 1.0
        t[TK_BOX:TK_BOX + 6] = w.starts[0]
    t[TK_START_R], t[TK_MIN_START] = p.radius + env.start_margin, env.min_start_distance
    return t


def episode_arrays(env: Any) -> tuple[np.ndarray, ...]:
    """The arrays of ``env`` that :func:`robot_step` updates or reads: pose, path, segments,
    circles, ray offsets."""
    b = env.body
    return b.pose, env._path, b.segments, b.circles, b._offsets


def read_state(env: Any) -> np.ndarray:
    """The episode state of ``env`` as the ``st`` vector."""
    st = np.zeros(ST_SIZE)
    st[ST_EPOS], st[ST_EANG] = env.e_pos, env.e_ang
    st[ST_D0:ST_D0 + 3] = env.distances
    st[ST_STEPS], st[ST_COLLISIONS] = env.steps, env.collisions
    st[ST_COLLIDED], st[ST_REACHED], st[ST_PATH_LEN] = float(env.collided), float(env.reached), env._path_len
    return st


def write_state(env: Any, st: np.ndarray) -> None:
    """Put the ``st`` vector back into ``env``'s attributes (pose and path are shared arrays)."""
    env.e_pos, env.e_ang = float(st[ST_EPOS]), float(st[ST_EANG])
    env.distances = st[ST_D0:ST_D0 + 3].copy()
    env.steps, env.collisions = int(st[ST_STEPS]), int(st[ST_COLLISIONS])
    env.collided, env.reached = bool(st[ST_COLLIDED]), bool(st[ST_REACHED])
    env._path_len = int(st[ST_PATH_LEN])
