"""Ball and player physics over arrays (Buckland 2005, ch. 4).

Pure functions on NumPy arrays of the ten players (rows 0–4 red, 5–9 blue; rows 0 and 5 the
keepers) and the ball, Numba-compiled (``cache=True``) so that the Python match and the
compiled one (:mod:`.compiled`) run the very same arithmetic.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from fuzzyrl.envs.soccer.geometry import Pitch
from fuzzyrl.envs.soccer.params import SoccerParams

SEEK, ARRIVE, PURSUIT, INTERPOSE = 1, 2, 4, 8
DECEL_FAST, DECEL_NORMAL = 1.0, 2.0
NO_GOAL = -1


def ball_step(pos: np.ndarray, vel: np.ndarray, pitch: Pitch, p: SoccerParams) -> int:
    """Advance the ball one tick in place; return the team that scored (0 red, 1 blue) or −1
    (:func:`ball_step_arrays` with the pitch and parameters unpacked)."""
    return int(ball_step_arrays(pos, vel, pitch.left, pitch.top, pitch.right, pitch.bottom, pitch.goal_top,
                                pitch.goal_bottom, p.ball_radius, p.friction))  # fmt: skip


@njit(cache=True)
def ball_step_arrays(pos: np.ndarray, vel: np.ndarray, left: float, top: float, right: float, bottom: float,
                     goal_top: float, goal_bottom: float, r: float, friction: float) -> int:  # fmt: skip
    """The ball's tick, in place.  The speed drops by ``friction`` per tick while above it, and
    the ball comes to rest when it is not (the book leaves a tiny velocity that no longer moves
    it).  The ball reflects off the walls except at the goal mouths; crossing a goal line
    between the posts is a goal: returns the scoring team (0 red, 1 blue) or −1."""
    vx, vy = vel[0], vel[1]
    speed = math.sqrt(vx * vx + vy * vy)
    if speed <= friction:
        vel[0] = 0.0
        vel[1] = 0.0
        return NO_GOAL
    scale = (speed - friction) / speed
    vx, vy = vx * scale, vy * scale
    x, y = pos[0] + vx, pos[1] + vy
    if y < top + r:
        y, vy = 2 * (top + r) - y, -vy
    elif y > bottom - r:
        y, vy = 2 * (bottom - r) - y, -vy
    scored = NO_GOAL
    if goal_top < y < goal_bottom:
        if x < left:
            scored = 1
        elif x > right:
            scored = 0
    elif x < left + r:
        x, vx = 2 * (left + r) - x, -vx
    elif x > right - r:
        x, vx = 2 * (right - r) - x, -vx
    pos[0], pos[1], vel[0], vel[1] = x, y, vx, vy
    return scored


@njit(cache=True)
def kick_velocity(dx: float, dy: float, force: float, mass: float) -> tuple[float, float]:
    """A kick replaces the ball's velocity with direction × force / mass."""
    n = math.sqrt(dx * dx + dy * dy)
    if n == 0.0:
        return 0.0, 0.0
    return dx / n * force / mass, dy / n * force / mass


@njit(cache=True)
def noisy_target(bx: float, by: float, tx: float, ty: float, accuracy: float, u: float) -> tuple[float, float]:
    """Rotate the target about the ball by (π − π·accuracy)·u, u uniform in [−1, 1]."""
    a = (math.pi - math.pi * accuracy) * u
    c, s = math.cos(a), math.sin(a)
    dx, dy = tx - bx, ty - by
    return bx + c * dx - s * dy, by + s * dx + c * dy


@njit(cache=True)
def _accumulate(tx: float, ty: float, ax: float, ay: float, max_force: float) -> tuple[float, float]:
    """Buckland's AccumulateForce: add as much of (ax, ay) as the remaining force budget allows."""
    remaining = max_force - math.sqrt(tx * tx + ty * ty)
    if remaining <= 0.0:
        return tx, ty
    mag = math.sqrt(ax * ax + ay * ay)
    if mag < remaining:
        return tx + ax, ty + ay
    return tx + ax / mag * remaining, ty + ay / mag * remaining


@njit(cache=True)
def _arrive(tx: float, ty: float, px: float, py: float, vx: float, vy: float, max_speed: float, decel: float,
            tweak: float) -> tuple[float, float]:  # fmt: skip
    dx, dy = tx - px, ty - py
    dist = math.sqrt(dx * dx + dy * dy)
    if dist <= 0.0:
        return 0.0, 0.0
    speed = min(dist / (decel * tweak), max_speed)
    return dx * speed / dist - vx, dy * speed / dist - vy


@njit(cache=True)
def steering_forces(
    pos: np.ndarray, vel: np.ndarray, max_speed: np.ndarray, flags: np.ndarray, target: np.ndarray,
    separating: np.ndarray, ball: np.ndarray, view_distance: float, separation: float, max_force: float,
    tweak: float, tending: float, cumulative: bool, out: np.ndarray,
) -> np.ndarray:  # fmt: skip
    """Each player's steering force (Buckland's SteeringBehaviors::SumForces): separation from
    the players within the view distance (Σ to/|to|², × coefficient), then seek, arrive,
    pursuit (arrive at the ball's predicted position, already written into ``target``) and
    interpose (arrive at ``target`` + ``tending`` px toward the ball), in that priority, each
    step adding as much as the force budget ``max_force`` has left.  ``cumulative`` (the book):
    what a step adds is the running sum of the behaviours so far, so separation weighs again
    in every later step; otherwise each behaviour's own force.  Written into ``out`` (n, 2)."""
    n = pos.shape[0]
    vd2 = view_distance * view_distance
    for i in range(n):
        px, py, vx, vy = pos[i, 0], pos[i, 1], vel[i, 0], vel[i, 1]
        fx, fy = 0.0, 0.0  # the steering force so far
        rx, ry = 0.0, 0.0  # the running sum of the behaviours
        f = flags[i]
        tx, ty = target[i, 0], target[i, 1]
        for b in range(5):
            if b == 0:
                if not separating[i]:
                    continue
                ax, ay = 0.0, 0.0
                for j in range(n):
                    dx, dy = px - pos[j, 0], py - pos[j, 1]
                    d2 = dx * dx + dy * dy
                    if j != i and 0.0 < d2 < vd2:
                        ax += dx / d2
                        ay += dy / d2
                ax, ay = ax * separation, ay * separation
            elif b == 1:
                if not f & SEEK:
                    continue
                dx, dy = tx - px, ty - py
                d = math.sqrt(dx * dx + dy * dy)
                if d > 0.0:
                    dx, dy = dx / d, dy / d
                ax, ay = dx * max_speed[i] - vx, dy * max_speed[i] - vy
            elif b == 2 or b == 3:
                if not f & (ARRIVE if b == 2 else PURSUIT):
                    continue
                ax, ay = _arrive(tx, ty, px, py, vx, vy, max_speed[i], DECEL_FAST, tweak)
            else:
                if not f & INTERPOSE:
                    continue
                bx, by = ball[0] - tx, ball[1] - ty
                bn = math.sqrt(bx * bx + by * by)
                if bn > 0.0:
                    bx, by = bx / bn, by / bn
                ax, ay = _arrive(tx + bx * tending, ty + by * tending, px, py, vx, vy, max_speed[i], DECEL_NORMAL,
                                 tweak)  # fmt: skip
            if cumulative:
                rx, ry = rx + ax, ry + ay
                ax, ay = rx, ry
            if max_force - math.sqrt(fx * fx + fy * fy) <= 0.0:
                break
            fx, fy = _accumulate(fx, fy, ax, ay, max_force)
        out[i, 0], out[i, 1] = fx, fy
    return out


@njit(cache=True)
def move_players(
    pos: np.ndarray, vel: np.ndarray, heading: np.ndarray, force: np.ndarray, max_speed: np.ndarray,
    is_keeper: np.ndarray, bounds: np.ndarray, mass: float, max_turn: float, braking: float,
) -> None:  # fmt: skip
    """One tick of motion, in place.

    Field players: no force → velocity × braking rate; the force's side component × the max
    turn rate turns the heading (clamped to the max turn rate), the velocity follows the
    heading, the forward component accelerates (force / mass), then truncation to the max
    speed.  Keepers: velocity += force / mass, truncated, heading along the velocity.  Ours:
    positions are clamped to ``bounds`` = (left, top, right, bottom) (the book lets a keeper
    run off the pitch).
    """
    for i in range(pos.shape[0]):
        fx, fy = force[i, 0], force[i, 1]
        vx, vy = vel[i, 0], vel[i, 1]
        hx, hy = heading[i, 0], heading[i, 1]
        if is_keeper[i]:
            vx += fx / mass
            vy += fy / mass
        else:
            if fx * fx + fy * fy < 1e-300:
                vx *= braking
                vy *= braking
            turn = min(max((-hy * fx + hx * fy) * max_turn, -max_turn), max_turn)
            if turn != 0.0:  # (a turn of 0 leaves the heading exactly as it is)
                c, s = math.cos(turn), math.sin(turn)
                hx, hy = c * hx - s * hy, s * hx + c * hy
            speed = math.sqrt(vx * vx + vy * vy) + (hx * fx + hy * fy) / mass
            vx, vy = hx * speed, hy * speed
        sp = math.sqrt(vx * vx + vy * vy)
        if sp > max_speed[i]:
            vx, vy = vx / sp * max_speed[i], vy / sp * max_speed[i]
            sp = max_speed[i]
        if is_keeper[i] and sp > 1e-12:
            hx, hy = vx / sp, vy / sp
        heading[i, 0], heading[i, 1] = hx, hy
        vel[i, 0], vel[i, 1] = vx, vy
        pos[i, 0] = min(max(pos[i, 0] + vx, bounds[0]), bounds[2])
        pos[i, 1] = min(max(pos[i, 1] + vy, bounds[1]), bounds[3])
