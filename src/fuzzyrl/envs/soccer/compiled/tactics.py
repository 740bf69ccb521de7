"""Numba kernels for the team reasoning that runs every tick (Buckland 2005, ch. 4).

The state machines of :mod:`.game` (the readable Python match) and of :mod:`.compiled` (the
compiled one) both call these: pass safety against the five opponents, the can-shoot test,
pass finding, the support-spot scores, turning toward the ball and the per-tick ball
distances.  Each kernel is the array form of a reference in :mod:`.geometry` / :mod:`.game`
(``pass_safe_from_opponent``, ``time_to_cover_distance``); ``tests/envs/soccer`` cross-checks
them against those references.  Players are rows of ``pos`` (0–4 red, 5–9 blue; 0 and 5 the
keepers); ``opp0`` is the first row of the opponents.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from fuzzyrl.envs.soccer.compiled.physics import PURSUIT, move_players, steering_forces
from fuzzyrl.runtime_args import runtime_int

TEAM = 5
COS_SMALLEST_TURN = math.cos(1e-5)


@njit(cache=True, inline="always")
def _time_to_cover(distance: float, u: float, friction: float) -> float:
    """Ticks for a ball at speed ``u`` to travel ``distance`` under deceleration ``friction``; −1 if
    it stops first (v² = u² + 2as)."""
    term = u * u - 2.0 * distance * friction
    if term <= 0.0:
        return -1.0
    return (u - math.sqrt(term)) / friction


@njit(cache=True)
def pass_safe_all(
    fx: float, fy: float, tx: float, ty: float, pos: np.ndarray, max_speed: np.ndarray, opp0: int,
    receiver: int, force: float, mass: float, friction: float, reach0: float,
) -> bool:  # fmt: skip
    """Whether a pass from (fx, fy) to (tx, ty) is safe from every opponent (rows ``opp0`` …
    ``opp0 + 4``); ``receiver`` is the receiving player's row or −1; ``reach0`` = ball radius +
    player radius.  Same rule as :func:`.geometry.pass_safe_from_opponent`."""
    dx, dy = tx - fx, ty - fy
    length = math.sqrt(dx * dx + dy * dy)
    if length == 0.0:
        return True
    hx, hy = dx / length, dy / length
    u = force / mass
    for o in range(opp0, opp0 + TEAM):
        ox, oy = pos[o, 0], pos[o, 1]
        rx, ry = ox - fx, oy - fy
        local_x = rx * hx + ry * hy
        if local_x < 0.0:
            continue
        if length * length < rx * rx + ry * ry:
            if receiver < 0:
                continue
            d_opp = (tx - ox) ** 2 + (ty - oy) ** 2
            d_rec = (tx - pos[receiver, 0]) ** 2 + (ty - pos[receiver, 1]) ** 2
            if d_opp > d_rec:
                continue
            return False
        local_y = -rx * hy + ry * hx
        t = _time_to_cover(local_x, u, friction)
        if abs(local_y) < max_speed[o] * t + reach0:
            return False
    return True


@njit(cache=True)
def can_shoot(
    fx: float, fy: float, force: float, pos: np.ndarray, max_speed: np.ndarray, opp0: int, gx: float,
    lo: float, hi: float, draws: np.ndarray, mass: float, friction: float, reach0: float,
) -> tuple[bool, float]:  # fmt: skip
    """Buckland's can-shoot over the shot targets (gx, lo + (hi − lo)·draws[k]) across the
    opponents' goal mouth: the first one the ball reaches and no opponent can intercept wins.
    Returns (found, target y); when none is found, the last target tried."""
    ty = (lo + hi) / 2.0
    u = force / mass
    for k in range(draws.shape[0]):
        ty = lo + (hi - lo) * draws[k]
        dist = math.sqrt((gx - fx) ** 2 + (ty - fy) ** 2)
        if _time_to_cover(dist, u, friction) >= 0.0 and pass_safe_all(
            fx, fy, gx, ty, pos, max_speed, opp0, -1, force, mass, friction, reach0
        ):
            return True, ty
    return False, ty


@njit(cache=True)
def best_support_spot(
    spots: np.ndarray, cx: float, cy: float, has_controller: bool, pos: np.ndarray, max_speed: np.ndarray,
    opp0: int, gx: float, lo: float, hi: float, draws: np.ndarray, pass_force: float, shot_force: float,
    mass: float, friction: float, reach0: float, pass_score: float, shoot_score: float, dist_score: float,
    optimal: float,
) -> int:  # fmt: skip
    """Index of the best-scoring support spot: 1 + ``pass_score`` if a pass from (cx, cy) is safe
    + ``shoot_score`` if a shot from the spot is possible (``draws[k]``: spot k's shot draws)
    + ``dist_score`` × closeness to ``optimal`` px from the controlling player (if any).  The
    first of equal scores wins."""
    best, best_score = 0, -np.inf
    for k in range(spots.shape[0]):
        sx, sy = spots[k, 0], spots[k, 1]
        score = 1.0
        if pass_safe_all(cx, cy, sx, sy, pos, max_speed, opp0, runtime_int(-1), pass_force, mass, friction, reach0):
            score += pass_score
        if can_shoot(sx, sy, shot_force, pos, max_speed, opp0, gx, lo, hi, draws[k], mass, friction, reach0)[0]:
            score += shoot_score
        if has_controller:
            off = abs(optimal - math.sqrt((sx - cx) ** 2 + (sy - cy) ** 2))
            if off < optimal:
                score += dist_score * (optimal - off) / optimal
        if score > best_score:
            best, best_score = k, score
    return best


@njit(cache=True)
def track_ball(heading: np.ndarray, pos: np.ndarray, ball: np.ndarray, i: int, cos_turn: float,
               sin_turn: float) -> None:  # fmt: skip
    """Turn player ``i``'s heading toward the ball by at most the max turn rate (whose cosine and
    sine are given), in place: no turn when the angle is below 1e-5; within the max turn the
    player ends up facing the ball; else it turns by the max turn."""
    hx, hy = heading[i, 0], heading[i, 1]
    dx, dy = ball[0] - pos[i, 0], ball[1] - pos[i, 1]
    n = math.sqrt(dx * dx + dy * dy)
    if n == 0.0:
        return
    dx, dy = dx / n, dy / n
    dot = hx * dx + hy * dy
    if dot > COS_SMALLEST_TURN:  # facing it already: the angle is below 1e-5
        return
    if dot >= cos_turn:
        heading[i, 0], heading[i, 1] = dx, dy
        return
    s = sin_turn if hx * dy - hy * dx >= 0.0 else -sin_turn
    heading[i, 0], heading[i, 1] = cos_turn * hx - s * hy, s * hx + cos_turn * hy


@njit(cache=True)
def ball_distances(pos: np.ndarray, ball: np.ndarray, out: np.ndarray, with_keepers: bool) -> tuple[int, int]:
    """Squared ball distances of all players into ``out``; returns each team's player closest to
    the ball (the first of equal distances), keepers (rows 0 and 5) counted only ``with_keepers``."""
    red, blue = 0, 0
    for t in range(2):
        best, best_d = 0, np.inf
        for i in range(t * TEAM, (t + 1) * TEAM):
            d = (pos[i, 0] - ball[0]) ** 2 + (pos[i, 1] - ball[1]) ** 2
            out[i] = d
            if (with_keepers or i % TEAM != 0) and d < best_d:
                best, best_d = i, d
        if t == 0:
            red = best
        else:
            blue = best
    return red, blue


@njit(cache=True)
def best_pass_to(
    bx: float, by: float, receiver: int, pos: np.ndarray, max_speed: np.ndarray, opp0: int, force: float,
    gx: float, bounds: np.ndarray, mass: float, friction: float, reach0: float, scale: float,
) -> tuple[bool, float, float]:  # fmt: skip
    """Buckland's best pass from the ball at (bx, by) to ``receiver``: among the two tangent points
    of the circle of radius ``scale`` × time × the receiver's max speed around it (seen from the
    ball) and its position, the safe target strictly inside ``bounds`` (left, top, right,
    bottom) closest to the opponents' goal line x = ``gx``.  (found, x, y)."""
    rx, ry = pos[receiver, 0], pos[receiver, 1]
    dist = math.sqrt((rx - bx) ** 2 + (ry - by) ** 2)
    time = _time_to_cover(dist, force / mass, friction)
    if time < 0.0:
        return False, 0.0, 0.0
    radius = time * max_speed[receiver] * scale
    dx, dy = bx - rx, by - ry
    sq = dx * dx + dy * dy
    r2 = radius * radius
    n, t1x, t1y, t2x, t2y = 1, rx, ry, rx, ry
    if sq > r2:  # the tangent points seen from the ball (otherwise the ball is inside the circle)
        inv = 1.0 / sq
        root = math.sqrt(sq - r2)
        t1x = rx + radius * (radius * dx - dy * root) * inv
        t1y = ry + radius * (radius * dy + dx * root) * inv
        t2x = rx + radius * (radius * dx + dy * root) * inv
        t2y = ry + radius * (radius * dy - dx * root) * inv
        n = 3
    found, best_x, best_y, best_d = False, 0.0, 0.0, np.inf
    for k in range(n):
        if n == 1 or k == 1:
            cx, cy = rx, ry
        elif k == 0:
            cx, cy = t1x, t1y
        else:
            cx, cy = t2x, t2y
        d = abs(cx - gx)
        if (d < best_d and bounds[0] < cx < bounds[2] and bounds[1] < cy < bounds[3]
                and pass_safe_all(bx, by, cx, cy, pos, max_speed, opp0, receiver, force, mass, friction, reach0)):
            found, best_x, best_y, best_d = True, cx, cy, d
    return found, best_x, best_y


@njit(cache=True)
def find_pass(
    passer: int, bx: float, by: float, pos: np.ndarray, max_speed: np.ndarray, force: float, min_distance: float,
    gx: float, bounds: np.ndarray, mass: float, friction: float, reach0: float, scale: float,
) -> tuple[int, float, float]:  # fmt: skip
    """Buckland's FindPass: over the passer's team-mates farther than ``min_distance`` from it,
    the :func:`best_pass_to` that ends closest to the opponents' goal line (the first of equal
    ones).  (receiver or −1, x, y)."""
    t0 = (passer // TEAM) * TEAM
    opp0 = TEAM - t0
    px, py = pos[passer, 0], pos[passer, 1]
    best, best_x, best_y, best_d = -1, 0.0, 0.0, np.inf
    for m in range(t0, t0 + TEAM):
        if m == passer or (pos[m, 0] - px) ** 2 + (pos[m, 1] - py) ** 2 <= min_distance * min_distance:
            continue
        ok, x, y = best_pass_to(bx, by, m, pos, max_speed, opp0, force, gx, bounds, mass, friction, reach0, scale)
        if ok and abs(x - gx) < best_d:
            best, best_x, best_y, best_d = m, x, y, abs(x - gx)
    return best, best_x, best_y


@njit(cache=True)
def pursuit_targets(
    steer: np.ndarray, flag: int, pos: np.ndarray, ball: np.ndarray, ball_vel: np.ndarray, target: np.ndarray,
    friction: float, left: float, top: float, right: float, bottom: float,
) -> None:  # fmt: skip
    """For each player with the pursuit ``flag``: target = the ball's position after the ticks the
    ball needs to cover its distance to the player at its speed (s = ut − ½ft², t capped at the
    stopping time, :func:`.geometry.future_ball_position`), clamped to the pitch."""
    bx, by, vx, vy = ball[0], ball[1], ball_vel[0], ball_vel[1]
    u = math.sqrt(vx * vx + vy * vy)
    for i in range(pos.shape[0]):
        if not steer[i] & flag:
            continue
        x, y = bx, by
        if u > 0.0:
            ex, ey = bx - pos[i, 0], by - pos[i, 1]
            t = min(math.sqrt(ex * ex + ey * ey) / u, u / friction)
            s = u * t - 0.5 * friction * t * t
            x, y = bx + vx / u * s, by + vy / u * s
        target[i, 0] = min(max(x, left), right)
        target[i, 1] = min(max(y, top), bottom)


@njit(cache=True)
def stop_and_face_ball(flags: np.ndarray, vel: np.ndarray, heading: np.ndarray, pos: np.ndarray, ball: np.ndarray,
                       cos_turn: float, sin_turn: float) -> None:  # fmt: skip
    """For each flagged player: velocity 0 and :func:`track_ball`; clears the flags."""
    for i in range(flags.shape[0]):
        if flags[i]:
            vel[i, 0] = 0.0
            vel[i, 1] = 0.0
            track_ball(heading, pos, ball, i, cos_turn, sin_turn)
            flags[i] = False


@njit(cache=True)
def motion_phase(
    steer: np.ndarray, pos: np.ndarray, vel: np.ndarray, heading: np.ndarray, target: np.ndarray,
    max_speed: np.ndarray, separating: np.ndarray, is_keeper: np.ndarray, bounds: np.ndarray, ball: np.ndarray,
    ball_vel: np.ndarray, face: np.ndarray, c: np.ndarray, force: np.ndarray,
) -> None:  # fmt: skip
    """The end of a tick in one call: pursuit targets, stop-and-face, steering forces and motion
    (:func:`pursuit_targets`, :func:`stop_and_face_ball`, :func:`.physics.steering_forces`,
    :func:`.physics.move_players`).  ``c`` = :data:`MOTION_CONSTANTS` in that order; ``force``
    (n, 2) is scratch for the steering forces."""
    pursuit_targets(steer, PURSUIT, pos, ball, ball_vel, target, c[0], c[1], c[2], c[3], c[4])
    stop_and_face_ball(face, vel, heading, pos, ball, c[14], c[15])
    steering_forces(pos, vel, max_speed, steer, target, separating, ball, c[6], c[7], c[8], c[9], c[10],
                    c[13] != 0.0, force)
    move_players(pos, vel, heading, force, max_speed, is_keeper, bounds, c[11], c[5], c[12])


MOTION_CONSTANTS = ("friction", "left", "top", "right", "bottom", "max_turn_rate", "view_distance",
                    "separation_coefficient", "player_max_force", "arrive_tweaker", "keeper_tending_distance",
                    "player_mass", "braking_rate", "cumulative_steering", "cos_max_turn", "sin_max_turn")  # fmt: skip
