"""The whole tick of Simple Soccer as Numba-compiled functions over :class:`.MatchArrays`.

The one implementation of the match (Buckland 2005, ch. 4; Costello 2007 §4; our choices
where they are silent are listed in :mod:`fuzzyrl.envs.soccer.game`):
:class:`~fuzzyrl.envs.soccer.game.SoccerGame` calls :func:`advance` and, for single steps, the
functions below by name.  With ``NUMBA_DISABLE_JIT=1`` they run as plain Python on the
:class:`.MatchArrays` itself.  Every random draw is NumPy's PCG64 ``random()`` computed in
:func:`.layout.next_double`, one at a time, in the order the steps below make them.  ``S`` is
the match's :class:`.MatchArrays` (its handle); players, states and messages are the integer codes of :mod:`.codes`.
The handlers run inside: Buckland's scripted handler, state → mask tables and random masks
with ε-exploration; an external handler's message is parked in ``S.pending`` and
:func:`advance` returns at the end of that tick.
"""

from __future__ import annotations

import math
from typing import Any

from numba import njit, types

from fuzzyrl.envs.soccer.codes import (
    ATTACKING,
    CHASE_BALL,
    DEFENDING,
    DRIBBLE,
    INTERCEPT_BALL,
    KEEPER_RETURN_HOME,
    KICK_BALL,
    KICK_DRIBBLE,
    KICK_KEEPER_CLEAR,
    KICK_KEEPER_PASS,
    KICK_PASS,
    KICK_POT_SHOT,
    KICK_REQUESTED_PASS,
    KICK_SHOT,
    MAX_MESSAGES_PER_TICK,
    MSG_GO_HOME,
    MSG_PASS_TO_ME,
    MSG_RECEIVE_BALL,
    MSG_SUPPORT_ATTACKER,
    MSG_WAIT,
    PREPARE_FOR_KICK_OFF,
    PUT_BALL_BACK,
    RECEIVE_BALL,
    RETURN_HOME,
    SCORER_ATTACKER,
    SCORER_DEFENDER,
    SCORER_KEEPER,
    SCORER_OWN_GOAL,
    STALL_TICKS,
    SUPPORT_ATTACKER,
    TEAM_SIZE,
    TEND_GOAL,
    WAIT,
)  # fmt: skip
from fuzzyrl.envs.soccer.compiled import tactics as kn
from fuzzyrl.envs.soccer.compiled.layout import (
    C_ARRIVE_RECEIVE_CHANCE,
    C_BALL_MASS,
    C_BALL_RADIUS,
    C_BOTTOM,
    C_CENTER_X,
    C_CENTER_Y,
    C_COMFORT_ZONE2,
    C_FRICTION,
    C_GOAL_BOTTOM,
    C_GOAL_TOP,
    C_GOAL_WIDTH,
    C_GOAL_Y,
    C_HEIGHT,
    C_HOT_REGION_Y,
    C_IMMEDIATE_MESSAGES,
    C_INTERCEPT_RANGE2,
    C_KEEPER_COUNTS_AS_CLOSEST,
    C_KEEPER_INTERCEPTS_UNLESS_IN_CONTROL,
    C_KEEPER_MAX_HOLD_TICKS,
    C_KEEPER_MIN_PASS_DISTANCE,
    C_KEEPER_RANGE2,
    C_KEEPER_WINDOW_Y,
    C_KICK_INTERVAL,
    C_KICK_RANGE2,
    C_KICKING_ACCURACY,
    C_LEFT,
    C_LOOSE_BALL_TICKS,
    C_MAX_DRIBBLE_FORCE,
    C_MAX_PASSING_FORCE,
    C_MAX_SHOOTING_FORCE,
    C_MAX_SPEED_WITH_BALL,
    C_MAX_SPEED_WITHOUT_BALL,
    C_MIN_PASS_DISTANCE,
    C_PASS_INTERCEPT_SCALE,
    C_PASS_THREAT_RADIUS,
    C_POT_SHOT_CHANCE,
    C_REACH0,
    C_RECEIVING_RANGE2,
    C_REQUEST_PASS_CHANCE,
    C_RIGHT,
    C_SHOT_HI,
    C_SHOT_LO,
    C_SPOT_CAN_SHOOT_SCORE,
    C_SPOT_DISTANCE_NEEDS_SUPPORTER,
    C_SPOT_DISTANCE_SCORE,
    C_SPOT_OPTIMAL_DISTANCE,
    C_SPOT_PASS_SAFE_SCORE,
    C_SPOT_UPDATE_TICKS,
    C_TARGET_RANGE2,
    C_THESIS_ACT,
    C_TOP,
    C_TURN_DRIBBLE_FORCE,
    C_WAIT_CHASES_OFF_SPOT,
    C_WIDTH,
    G_DELIVERING,
    G_DROPPED,
    G_GAME_ON,
    G_HOLD_SINCE,
    G_KEEPER_HAS_BALL,
    G_KICKOFF_SINCE,
    G_LAST_KICKER,
    G_LONGEST,
    G_LOOSE,
    G_P_LEN,
    G_Q_HEAD,
    G_Q_LEN,
    G_REST,
    G_SINCE_KICK,
    G_STALLS,
    G_TICK,
    H_EXTERNAL,
    H_SCRIPTED,
    MATCH_STATE_TYPE,
    QUEUE_CAPACITY,
    R_EXT_K,
    R_HAS_EXTERNAL,
    R_N_ANSWERS,
    T_CLOSEST,
    T_CONTROLLING,
    T_HAS_SPOT,
    T_RECEIVER,
    T_SCORE,
    T_SPOT_NEXT,
    T_STATE,
    T_SUPPORTING,
    next_double,
)  # fmt: skip
from fuzzyrl.envs.soccer.compiled.physics import (
    ARRIVE,
    INTERPOSE,
    PURSUIT,
    SEEK,
    ball_step_arrays,
    kick_velocity,
    noisy_target,
)
from fuzzyrl.envs.soccer.decision import (
    A_FIND_SUPPORT,
    A_GO_RECEIVE,
    A_PASS,
    A_RECEIVE,
    A_STEER_SPOT,
    A_SUPPORT,
    A_WAIT,
    FOUR_ACTION_MASKS,
    SCRIPTED,
)  # fmt: skip


def _numba_type(hint: str) -> Any:
    """The Numba type of a type hint of this module (``S_``, int, float, bool, None, tuples)."""
    hint = hint.strip()
    if hint.startswith("tuple["):
        return types.Tuple(tuple(_numba_type(h) for h in hint[6:-1].split(",")))
    return {"S_": MATCH_STATE_TYPE, "int": types.int64, "float": types.float64, "bool": types.boolean,
            "None": types.none}[hint]  # fmt: skip


_ENGINE: list[tuple[Any, Any]] = []  # (dispatcher, signature) of every J function, callees first
_ready = False


def _signature(fn: Any) -> Any:
    hints = fn.__annotations__
    code = fn.__code__
    args = [_numba_type(hints[name]) for name in code.co_varnames[: code.co_argcount]]
    return _numba_type(hints["return"])(*args)


def J(fn: Any) -> Any:
    """``njit(cache=True)`` with the signature the type hints give: one compilation per function
    (Numba would otherwise compile one per integer literal a caller passes, e.g. per state code),
    so every callee is defined above its callers.  Compiled by :func:`compile_engine` at the
    first match, not at import (importing the engine, e.g. while collecting tests, compiles
    nothing)."""
    disp = njit(cache=True)(fn)
    _ENGINE.append((disp, _signature(fn)))
    return disp


def compile_engine() -> None:
    """Compile (or load from Numba's cache) every function of the engine with its one
    signature, callees first, and close each to further compilation, as ``njit(signature)``
    does at import.  Idempotent; :class:`~fuzzyrl.envs.soccer.game.SoccerGame` calls it
    before it makes a match's handle, so every call into the engine finds it compiled."""
    global _ready
    if _ready:
        return
    for disp, sig in _ENGINE:
        if hasattr(disp, "compile"):  # (NUMBA_DISABLE_JIT=1: plain Python functions)
            disp.compile(sig)
            disp.disable_compile()
    _ready = True


def JF(fn: Any) -> Any:
    """For the small sensors and helpers: inlined into their callers by Numba itself
    (``inline="always"``), so they are never compiled on their own: a separate compilation of
    each (and a call with the reference counting of the match's handle) would cost more than
    they do.  Called from Python, one compiles on first use."""
    return njit(inline="always", cache=True)(fn)


F_RECEIVE, F_SUPPORT, F_WAIT, F_ACCEPT = FOUR_ACTION_MASKS
KICKOFF_RESEND_TICKS = 300
MOTION_COS_TURN, MOTION_SIN_TURN = kn.MOTION_CONSTANTS.index("cos_max_turn"), kn.MOTION_CONSTANTS.index("sin_max_turn")
S_ = Any  # the MatchArrays' handle (typed by Numba as MATCH_STATE_TYPE)


# ---------------------------------------------------------------------- sensors


@JF
def rand(S: S_) -> float:
    return next_double(S.rng)


@JF
def dist2(S: S_, i: int, x: float, y: float) -> float:
    dx, dy = S.pos[i, 0] - x, S.pos[i, 1] - y
    return dx * dx + dy * dy


@J
def update_ball_distances(S: S_) -> None:
    for i in range(S.pos.shape[0]):
        S.bd2[i] = dist2(S, i, S.ball[0], S.ball[1])


@JF
def kickable(S: S_, i: int) -> bool:
    return S.bd2[i] < S.c[C_KICK_RANGE2]


@JF
def at_target(S: S_, i: int) -> bool:
    return dist2(S, i, S.target[i, 0], S.target[i, 1]) < S.c[C_TARGET_RANGE2]


@JF
def in_region(S: S_, idx: int, x: float, y: float, half_size: bool) -> bool:
    x0, y0, x1, y1 = S.rects[idx, 0], S.rects[idx, 1], S.rects[idx, 2], S.rects[idx, 3]
    if half_size:
        mx, my = (x1 - x0) * 0.25, (y1 - y0) * 0.25
        x0, x1, y0, y1 = x0 + mx, x1 - mx, y0 + my, y1 - my
    return x0 < x < x1 and y0 < y < y1


@JF
def region_center(S: S_, idx: int) -> tuple[float, float]:
    return (S.rects[idx, 0] + S.rects[idx, 2]) / 2, (S.rects[idx, 1] + S.rects[idx, 3]) / 2


@JF
def in_home_region(S: S_, i: int) -> bool:
    return in_region(S, S.home[i], S.pos[i, 0], S.pos[i, 1], not S.is_keeper[i])


@JF
def in_control(S: S_, t: int) -> bool:
    return S.team[t, T_CONTROLLING] >= 0


@JF
def opp_goal_x(S: S_, t: int) -> float:
    return S.c[C_RIGHT] if t == 0 else S.c[C_LEFT]


@JF
def is_closest_team_member(S: S_, i: int) -> bool:
    return S.team[i // TEAM_SIZE, T_CLOSEST] == i


@JF
def is_closest_on_pitch(S: S_, i: int) -> bool:
    d = S.bd2[i]
    for j in range(S.pos.shape[0]):
        if j != i and not S.bd2[j] > d:
            return False
    return True


@JF
def threatened(S: S_, i: int) -> bool:
    hx, hy, px, py = S.heading[i, 0], S.heading[i, 1], S.pos[i, 0], S.pos[i, 1]
    o0 = (1 - i // TEAM_SIZE) * TEAM_SIZE
    for o in range(o0, o0 + TEAM_SIZE):
        dx, dy = S.pos[o, 0] - px, S.pos[o, 1] - py
        if dx * hx + dy * hy > 0 and dx * dx + dy * dy < S.c[C_COMFORT_ZONE2]:
            return True
    return False


@JF
def opponent_within(S: S_, i: int, radius: float) -> bool:
    o0 = (1 - i // TEAM_SIZE) * TEAM_SIZE
    for o in range(o0, o0 + TEAM_SIZE):
        if dist2(S, o, S.pos[i, 0], S.pos[i, 1]) < radius * radius:
            return True
    return False


@JF
def in_hot_region(S: S_, i: int) -> bool:
    if S.c[C_HOT_REGION_Y] != 0.0:
        return abs(S.pos[i, 1] - S.c[C_CENTER_Y]) < S.c[C_WIDTH] / 3.0
    return abs(S.pos[i, 0] - opp_goal_x(S, i // TEAM_SIZE)) < S.c[C_WIDTH] / 3.0


@JF
def ahead_of_attacker(S: S_, i: int) -> bool:
    t = i // TEAM_SIZE
    c = S.team[t, T_CONTROLLING]
    if c < 0:
        return False
    gx = opp_goal_x(S, t)
    return abs(S.pos[i, 0] - gx) < abs(S.pos[c, 0] - gx)


@JF
def rear_interpose_target(S: S_, t: int) -> tuple[float, float]:
    gx = S.c[C_LEFT] if t == 0 else S.c[C_RIGHT]
    by = S.ball[1]
    if S.c[C_KEEPER_WINDOW_Y] != 0.0:
        return gx, S.c[C_CENTER_Y] - S.c[C_GOAL_WIDTH] / 2 + by * S.c[C_GOAL_WIDTH] / S.c[C_HEIGHT]
    frac = min(max((by - S.c[C_TOP]) / S.c[C_HEIGHT], 0.0), 1.0)
    return gx, S.c[C_GOAL_TOP] + frac * S.c[C_GOAL_WIDTH]


@JF
def decision_state(S: S_, i: int, msg: int) -> int:
    t = i // TEAM_SIZE
    s = 64 if S.state[i] == SUPPORT_ATTACKER else 0
    s |= 32 if S.team[t, T_RECEIVER] < 0 else 0
    s |= 16 if kickable(S, i) else 0
    s |= 8 if msg == MSG_RECEIVE_BALL else 0
    s |= 4 if msg == MSG_SUPPORT_ATTACKER else 0
    s |= 2 if msg == MSG_WAIT else 0
    s |= 1 if msg == MSG_PASS_TO_ME else 0
    return s


@JF
def pass_safe_from_all(S: S_, t: int, fx: float, fy: float, tx: float, ty: float, receiver: int,
                       force: float) -> bool:  # fmt: skip
    return kn.pass_safe_all(fx, fy, tx, ty, S.pos, S.max_speed, (1 - t) * TEAM_SIZE, receiver, force,
                            S.c[C_BALL_MASS], S.c[C_FRICTION], S.c[C_REACH0])  # fmt: skip


@J
def can_shoot(S: S_, t: int, fx: float, fy: float, force: float) -> tuple[bool, float, float]:
    for k in range(S.shot_draws.shape[0]):
        S.shot_draws[k] = rand(S)
    gx = opp_goal_x(S, t)
    ok, ty = kn.can_shoot(fx, fy, force, S.pos, S.max_speed, (1 - t) * TEAM_SIZE, gx, S.c[C_SHOT_LO],
                          S.c[C_SHOT_HI], S.shot_draws, S.c[C_BALL_MASS], S.c[C_FRICTION], S.c[C_REACH0])  # fmt: skip
    return ok, gx, ty


@J
def find_pass(S: S_, passer: int, force: float, min_distance: float) -> tuple[int, float, float]:
    return kn.find_pass(passer, S.ball[0], S.ball[1], S.pos, S.max_speed, force, min_distance,
                        opp_goal_x(S, passer // TEAM_SIZE), S.pitch_bounds, S.c[C_BALL_MASS], S.c[C_FRICTION],
                        S.c[C_REACH0], S.c[C_PASS_INTERCEPT_SCALE])  # fmt: skip


@J
def compute_support_spot(S: S_, t: int) -> None:
    c = S.team[t, T_CONTROLLING]
    cx, cy = (S.pos[c, 0], S.pos[c, 1]) if c >= 0 else (S.ball[0], S.ball[1])
    use_distance = S.team[t, T_SUPPORTING] >= 0 if S.c[C_SPOT_DISTANCE_NEEDS_SUPPORTER] != 0.0 else c >= 0
    for k in range(S.draws.shape[0]):
        for j in range(S.draws.shape[1]):
            S.draws[k, j] = rand(S)
    k = kn.best_support_spot(S.spots[t], cx, cy, use_distance, S.pos, S.max_speed, (1 - t) * TEAM_SIZE,
                             opp_goal_x(S, t), S.c[C_SHOT_LO], S.c[C_SHOT_HI], S.draws, S.c[C_MAX_PASSING_FORCE],
                             S.c[C_MAX_SHOOTING_FORCE], S.c[C_BALL_MASS], S.c[C_FRICTION], S.c[C_REACH0],
                             S.c[C_SPOT_PASS_SAFE_SCORE], S.c[C_SPOT_CAN_SHOOT_SCORE], S.c[C_SPOT_DISTANCE_SCORE],
                             S.c[C_SPOT_OPTIMAL_DISTANCE])  # fmt: skip
    S.support_spot[t, 0], S.support_spot[t, 1] = S.spots[t, k, 0], S.spots[t, k, 1]
    S.team[t, T_HAS_SPOT] = 1
    S.team[t, T_SPOT_NEXT] = S.g[G_TICK] + int(S.c[C_SPOT_UPDATE_TICKS])


@JF
def get_support_spot(S: S_, t: int) -> tuple[float, float]:
    if S.team[t, T_HAS_SPOT] == 0:
        compute_support_spot(S, t)
    return S.support_spot[t, 0], S.support_spot[t, 1]


@J
def best_supporting_attacker(S: S_, t: int) -> int:
    sx, sy = get_support_spot(S, t)
    best, best_d = -1, math.inf
    for m in range(t * TEAM_SIZE + 1, t * TEAM_SIZE + 3):  # the attackers
        if m != S.team[t, T_CONTROLLING]:
            d = dist2(S, m, sx, sy)
            if d < best_d:
                best, best_d = m, d
    return best


@JF
def send(S: S_, receiver: int, msg: int, extra: int, x: float, y: float) -> None:
    n = S.g[G_Q_LEN]
    if n >= QUEUE_CAPACITY:
        S.g[G_DROPPED] += 1
        return
    k = (S.g[G_Q_HEAD] + n) % QUEUE_CAPACITY
    S.queue[k, 0], S.queue[k, 1], S.queue[k, 2] = receiver, msg, extra
    S.queue_xy[k, 0], S.queue_xy[k, 1] = x, y
    S.g[G_Q_LEN] = n + 1


@J
def find_support(S: S_, i: int) -> None:
    t = i // TEAM_SIZE
    best = best_supporting_attacker(S, t)
    if best < 0 or best == S.team[t, T_SUPPORTING]:
        return
    if S.team[t, T_SUPPORTING] >= 0:
        send(S, S.team[t, T_SUPPORTING], MSG_GO_HOME, -1, 0.0, 0.0)
    S.team[t, T_SUPPORTING] = best
    send(S, best, MSG_SUPPORT_ATTACKER, -1, 0.0, 0.0)


@J
def request_pass(S: S_, i: int) -> None:
    if rand(S) > S.c[C_REQUEST_PASS_CHANCE]:
        return
    t = i // TEAM_SIZE
    c = S.team[t, T_CONTROLLING]
    if c < 0 or c == i:
        return
    if pass_safe_from_all(S, t, S.pos[c, 0], S.pos[c, 1], S.pos[i, 0], S.pos[i, 1], i, S.c[C_MAX_PASSING_FORCE]):
        send(S, c, MSG_PASS_TO_ME, i, 0.0, 0.0)


@JF
def set_controlling(S: S_, i: int) -> None:
    t = i // TEAM_SIZE
    S.team[t, T_CONTROLLING] = i
    S.team[1 - t, T_CONTROLLING] = -1


@JF
def kick(S: S_, dx: float, dy: float, force: float, kind: int, kicker: int) -> None:
    S.ball_vel[0], S.ball_vel[1] = kick_velocity(dx, dy, force, S.c[C_BALL_MASS])
    S.kicks[kicker // TEAM_SIZE, kind] += 1
    S.g[G_LAST_KICKER] = kicker
    S.g[G_SINCE_KICK] = 0


@JF
def noisy(S: S_, tx: float, ty: float) -> tuple[float, float]:
    u = 2.0 * rand(S) - 1.0
    return noisy_target(S.ball[0], S.ball[1], tx, ty, S.c[C_KICKING_ACCURACY], u)


@JF
def four_action_mask(action: int, state: int) -> int:
    if action == 0:
        return F_RECEIVE
    if action == 1:
        return F_SUPPORT
    if action == 2:
        return F_WAIT
    return F_ACCEPT if (state & 1) and (state & 32) and (state & 16) else 0


@JF
def thesis_components(action: int) -> int:
    """:func:`.decision.thesis_components`: ``toVect`` without leading zeros."""
    if action <= 0:
        return 0
    n = 0
    while (action >> n) > 0:
        n += 1
    return action << (7 - n)


@JF
def choose(S: S_, i: int, state: int) -> int:
    """A table handler's component mask (or SCRIPTED): a 128-action number is read with the act
    semantics (:meth:`.SoccerGame.components`)."""
    eps = S.h_eps[i]
    n = S.h_actions[i]
    if eps > 0.0 and (eps >= 1.0 or rand(S) < eps):
        a = min(int(rand(S) * n), n - 1)
        if n != 128:
            return four_action_mask(a, state)
    else:
        a = S.h_masks[i, state]
        if a == SCRIPTED or n != 128:
            return a
    return thesis_components(a) if S.c[C_THESIS_ACT] != 0.0 else a


@JF
def exit_state(S: S_, i: int, s: int) -> None:
    t = i // TEAM_SIZE
    if s == RETURN_HOME or s == KEEPER_RETURN_HOME:
        S.steer[i] &= ~ARRIVE
    elif s == CHASE_BALL:
        S.steer[i] &= ~SEEK
    elif s == RECEIVE_BALL:
        S.steer[i] &= ~(ARRIVE | PURSUIT)
        if S.team[t, T_RECEIVER] == i:
            S.team[t, T_RECEIVER] = -1
    elif s == SUPPORT_ATTACKER:
        S.steer[i] &= ~ARRIVE
        if S.team[t, T_SUPPORTING] == i:
            S.team[t, T_SUPPORTING] = -1
    elif s == TEND_GOAL:
        S.steer[i] &= ~INTERPOSE
    elif s == INTERCEPT_BALL:
        S.steer[i] &= ~PURSUIT


@J
def enter_state(S: S_, i: int, s: int) -> None:
    t = i // TEAM_SIZE
    if s == WAIT:
        if S.g[G_GAME_ON] == 0:
            S.target[i, 0], S.target[i, 1] = region_center(S, S.home[i])
    elif s == RETURN_HOME:
        S.steer[i] |= ARRIVE
        if not in_region(S, S.home[i], S.target[i, 0], S.target[i, 1], True):
            S.target[i, 0], S.target[i, 1] = region_center(S, S.home[i])
    elif s == CHASE_BALL:
        S.steer[i] = (S.steer[i] | SEEK) & ~ARRIVE
    elif s == KICK_BALL:
        set_controlling(S, i)
        if S.g[G_TICK] < S.next_kick[i]:  # not ready to kick again: KickBall → ChaseBall (its exit is empty)
            S.state[i] = CHASE_BALL
            S.steer[i] = (S.steer[i] | SEEK) & ~ARRIVE
        else:
            S.next_kick[i] = S.g[G_TICK] + S.c[C_KICK_INTERVAL]
    elif s == DRIBBLE:
        set_controlling(S, i)
    elif s == RECEIVE_BALL:
        S.team[t, T_RECEIVER] = i
        set_controlling(S, i)
        hot = in_hot_region(S, i) or rand(S) < S.c[C_ARRIVE_RECEIVE_CHANCE]
        if hot and not opponent_within(S, i, S.c[C_PASS_THREAT_RADIUS]):
            S.steer[i] |= ARRIVE
        else:
            S.steer[i] |= PURSUIT
    elif s == SUPPORT_ATTACKER:
        S.steer[i] |= ARRIVE
        S.target[i, 0], S.target[i, 1] = get_support_spot(S, t)
    elif s == TEND_GOAL:
        S.steer[i] |= INTERPOSE
        S.target[i, 0], S.target[i, 1] = rear_interpose_target(S, t)
    elif s == KEEPER_RETURN_HOME:
        S.steer[i] |= ARRIVE
    elif s == INTERCEPT_BALL:
        S.steer[i] |= PURSUIT
    elif s == PUT_BALL_BACK:
        set_controlling(S, i)
        S.g[G_HOLD_SINCE] = S.g[G_TICK]
        for m in range(S.pos.shape[0]):
            if not S.is_keeper[m]:
                send(S, m, MSG_GO_HOME, -1, 0.0, 0.0)


@J
def change_state(S: S_, i: int, new: int) -> None:
    exit_state(S, i, S.state[i])
    S.state[i] = new
    enter_state(S, i, new)


@J
def apply_action(S: S_, i: int, msg: int, extra: int, x: float, y: float, mask: int) -> None:
    """:meth:`.SoccerGame.apply_action` (both act semantics)."""
    t = i // TEAM_SIZE
    thesis = S.c[C_THESIS_ACT] != 0.0
    if mask & A_RECEIVE and (thesis or S.state[i] != RECEIVE_BALL):
        change_state(S, i, RECEIVE_BALL)
    if mask & A_STEER_SPOT:
        S.target[i, 0], S.target[i, 1] = get_support_spot(S, t)
    if mask & A_SUPPORT and (thesis or S.state[i] != SUPPORT_ATTACKER):
        change_state(S, i, SUPPORT_ATTACKER)
    if mask & A_WAIT and (thesis or S.state[i] != WAIT):
        change_state(S, i, WAIT)
    if mask & A_FIND_SUPPORT:
        find_support(S, i)
    if mask & A_PASS and msg == MSG_PASS_TO_ME and (thesis or kickable(S, i)):
        rx, ry = S.pos[extra, 0], S.pos[extra, 1]
        kick(S, rx - S.ball[0], ry - S.ball[1], S.c[C_MAX_PASSING_FORCE], KICK_REQUESTED_PASS, i)
        send(S, extra, MSG_RECEIVE_BALL, -1, rx, ry)
    if mask & A_GO_RECEIVE and msg == MSG_RECEIVE_BALL:
        S.target[i, 0], S.target[i, 1] = x, y


@J
def external(S: S_, i: int, msg: int, extra: int, x: float, y: float) -> None:
    """An external decision when its message is delivered (:meth:`.SoccerGame.external`)."""
    k = S.replay[R_EXT_K]
    S.replay[R_EXT_K] = k + 1
    if k < S.replay[R_N_ANSWERS]:
        apply_action(S, i, msg, extra, x, y, S.answers[k])
    elif k >= S.answers.shape[0]:
        S.g[G_DROPPED] += 1
    elif S.g[G_P_LEN] == 0:
        S.pending[0, 0], S.pending[0, 1], S.pending[0, 2] = i, msg, extra
        S.pending[0, 3] = decision_state(S, i, msg)
        S.pending_xy[0, 0], S.pending_xy[0, 1] = x, y
        S.g[G_P_LEN] = 1


@J
def receive_now(S: S_, r: int, x: float, y: float) -> None:
    kind = S.h_kind[r]
    if kind == H_EXTERNAL:
        external(S, r, MSG_RECEIVE_BALL, -1, x, y)
        return
    mask = SCRIPTED
    if kind != H_SCRIPTED:
        mask = choose(S, r, decision_state(S, r, MSG_RECEIVE_BALL))
    if mask == SCRIPTED:
        S.target[r, 0], S.target[r, 1] = x, y
        change_state(S, r, RECEIVE_BALL)
    else:
        apply_action(S, r, MSG_RECEIVE_BALL, -1, x, y, mask)


@J
def scripted_message(S: S_, i: int, msg: int, extra: int, x: float, y: float) -> None:
    t = i // TEAM_SIZE
    if msg == MSG_RECEIVE_BALL:
        S.target[i, 0], S.target[i, 1] = x, y
        change_state(S, i, RECEIVE_BALL)
    elif msg == MSG_SUPPORT_ATTACKER:
        if S.state[i] != SUPPORT_ATTACKER:
            S.target[i, 0], S.target[i, 1] = get_support_spot(S, t)
            change_state(S, i, SUPPORT_ATTACKER)
    elif msg == MSG_WAIT:
        change_state(S, i, WAIT)
    elif msg == MSG_PASS_TO_ME:
        if S.team[t, T_RECEIVER] >= 0 or not kickable(S, i):
            return
        rx, ry = S.pos[extra, 0], S.pos[extra, 1]
        kick(S, rx - S.ball[0], ry - S.ball[1], S.c[C_MAX_PASSING_FORCE], KICK_REQUESTED_PASS, i)
        receive_now(S, extra, rx, ry)
        change_state(S, i, WAIT)
        find_support(S, i)


@J
def field_message(S: S_, i: int, msg: int, extra: int, x: float, y: float) -> None:
    t = i // TEAM_SIZE
    if msg == MSG_GO_HOME:
        S.home[i] = S.home_table[t, DEFENDING, i % TEAM_SIZE]
        change_state(S, i, RETURN_HOME)
        return
    if S.g[G_GAME_ON] == 0:
        return
    kind = S.h_kind[i]
    if kind == H_EXTERNAL:
        external(S, i, msg, extra, x, y)
        return
    if kind == H_SCRIPTED:
        scripted_message(S, i, msg, extra, x, y)
        return
    mask = choose(S, i, decision_state(S, i, msg))
    if mask == SCRIPTED:
        scripted_message(S, i, msg, extra, x, y)
    else:
        apply_action(S, i, msg, extra, x, y, mask)


@J
def keeper_message(S: S_, k: int, msg: int) -> None:
    if msg == MSG_GO_HOME:
        S.home[k] = S.home_table[k // TEAM_SIZE, DEFENDING, 0]
        change_state(S, k, KEEPER_RETURN_HOME)
    elif msg == MSG_RECEIVE_BALL and S.g[G_GAME_ON] != 0:
        change_state(S, k, INTERCEPT_BALL)


@J
def deliver(S: S_) -> None:
    n = 0
    S.g[G_DELIVERING] = 1
    while S.g[G_Q_LEN] > 0 and n < MAX_MESSAGES_PER_TICK:
        k = S.g[G_Q_HEAD]
        r, msg, extra = S.queue[k, 0], S.queue[k, 1], S.queue[k, 2]
        x, y = S.queue_xy[k, 0], S.queue_xy[k, 1]
        S.g[G_Q_HEAD] = (k + 1) % QUEUE_CAPACITY
        S.g[G_Q_LEN] -= 1
        n += 1
        if S.is_keeper[r]:
            keeper_message(S, r, msg)
        else:
            field_message(S, r, msg, extra, x, y)
    S.g[G_DELIVERING] = 0


@J
def flush(S: S_) -> None:
    if S.c[C_IMMEDIATE_MESSAGES] != 0.0 and S.g[G_DELIVERING] == 0:
        deliver(S)


@J
def first_decision(S: S_) -> tuple[int, int, int]:
    """(player, message, state) of the pending decision, or (−1, 0, 0)."""
    if S.g[G_P_LEN] == 0:
        return -1, 0, 0
    return S.pending[0, 0], S.pending[0, 1], S.pending[0, 3]


@JF
def may_chase(S: S_, i: int) -> bool:
    return (S.g[G_GAME_ON] != 0 and is_closest_team_member(S, i) and S.team[i // TEAM_SIZE, T_RECEIVER] < 0
            and S.g[G_KEEPER_HAS_BALL] == 0)  # fmt: skip


@J
def kick_ball(S: S_, i: int) -> None:
    t = i // TEAM_SIZE
    bx, by = S.ball[0], S.ball[1]
    dx, dy = bx - S.pos[i, 0], by - S.pos[i, 1]
    n = math.sqrt(dx * dx + dy * dy)
    dot = (S.heading[i, 0] * dx + S.heading[i, 1] * dy) / n if n > 0 else 1.0
    if S.team[t, T_RECEIVER] >= 0 or S.g[G_KEEPER_HAS_BALL] != 0 or dot < 0 or not kickable(S, i):
        change_state(S, i, CHASE_BALL)
        return
    power = S.c[C_MAX_SHOOTING_FORCE] * dot
    ok, tx, ty = can_shoot(S, t, bx, by, power)
    pot = not ok and rand(S) < S.c[C_POT_SHOT_CHANCE]
    if ok or pot:
        tx, ty = noisy(S, tx, ty)
        kick(S, tx - bx, ty - by, power, KICK_POT_SHOT if pot else KICK_SHOT, i)
        change_state(S, i, WAIT)
        find_support(S, i)
        flush(S)
        return
    power = S.c[C_MAX_PASSING_FORCE] * dot
    if threatened(S, i):
        r, tx, ty = find_pass(S, i, power, S.c[C_MIN_PASS_DISTANCE])
        if r >= 0:
            tx, ty = noisy(S, tx, ty)
            kick(S, tx - bx, ty - by, power, KICK_PASS, i)
            send(S, r, MSG_RECEIVE_BALL, -1, tx, ty)
            flush(S)
            change_state(S, i, WAIT)
            find_support(S, i)
            flush(S)
            return
    find_support(S, i)
    flush(S)
    change_state(S, i, DRIBBLE)


@J
def dribble(S: S_, i: int) -> None:
    t = i // TEAM_SIZE
    if not kickable(S, i) or S.g[G_KEEPER_HAS_BALL] != 0:
        change_state(S, i, CHASE_BALL)
        return
    fx = 1.0 if t == 0 else -1.0
    hx, hy = S.heading[i, 0], S.heading[i, 1]
    if fx * hx < 0:
        a = math.pi / 4 if hx * 0.0 - hy * fx >= 0 else -math.pi / 4
        c, s = math.cos(a), math.sin(a)
        kick(S, c * hx - s * hy, s * hx + c * hy, S.c[C_TURN_DRIBBLE_FORCE], KICK_DRIBBLE, i)
    else:
        kick(S, fx, 0.0, S.c[C_MAX_DRIBBLE_FORCE], KICK_DRIBBLE, i)
    change_state(S, i, CHASE_BALL)


@J
def field_execute(S: S_, i: int) -> None:
    t = i // TEAM_SIZE
    ctrl = S.team[t, T_CONTROLLING] == i
    if ctrl and S.bd2[i] < S.c[C_RECEIVING_RANGE2]:
        S.max_speed[i] = S.c[C_MAX_SPEED_WITH_BALL]
    else:
        S.max_speed[i] = S.c[C_MAX_SPEED_WITHOUT_BALL]
    s = S.state[i]
    if s == WAIT:
        if not at_target(S, i):
            S.steer[i] |= ARRIVE
            if S.c[C_WAIT_CHASES_OFF_SPOT] == 0.0:
                return
        else:
            S.steer[i] &= ~ARRIVE
            S.face[i] = True
            if in_control(S, t) and not ctrl and ahead_of_attacker(S, i):
                request_pass(S, i)
                flush(S)
                return
        if may_chase(S, i):
            change_state(S, i, CHASE_BALL)
    elif s == RETURN_HOME:
        if may_chase(S, i):
            change_state(S, i, CHASE_BALL)
        elif S.g[G_GAME_ON] != 0 and in_home_region(S, i):
            S.target[i, 0], S.target[i, 1] = S.pos[i, 0], S.pos[i, 1]
            change_state(S, i, WAIT)
        elif S.g[G_GAME_ON] == 0 and at_target(S, i):
            change_state(S, i, WAIT)
    elif s == CHASE_BALL:
        if kickable(S, i):
            change_state(S, i, KICK_BALL)
        elif is_closest_team_member(S, i):
            S.target[i, 0], S.target[i, 1] = S.ball[0], S.ball[1]
        else:
            change_state(S, i, RETURN_HOME)
    elif s == KICK_BALL:
        kick_ball(S, i)
    elif s == DRIBBLE:
        dribble(S, i)
    elif s == RECEIVE_BALL:
        at_rest = S.ball_vel[0] == 0.0 and S.ball_vel[1] == 0.0
        if S.bd2[i] < S.c[C_RECEIVING_RANGE2] or not in_control(S, t) or at_rest:
            change_state(S, i, CHASE_BALL)
            return
        if S.steer[i] & PURSUIT:
            S.target[i, 0], S.target[i, 1] = S.ball[0], S.ball[1]
        if at_target(S, i):
            S.steer[i] &= ~(ARRIVE | PURSUIT)
            S.face[i] = True
    elif s == SUPPORT_ATTACKER:
        if not in_control(S, t):
            change_state(S, i, RETURN_HOME)
            return
        sx, sy = get_support_spot(S, t)
        if sx != S.target[i, 0] or sy != S.target[i, 1]:
            S.target[i, 0], S.target[i, 1] = sx, sy
            S.steer[i] |= ARRIVE
        if can_shoot(S, t, S.pos[i, 0], S.pos[i, 1], S.c[C_MAX_SHOOTING_FORCE])[0]:
            request_pass(S, i)
            flush(S)
        if at_target(S, i):
            S.steer[i] &= ~ARRIVE
            kn.track_ball(S.heading, S.pos, S.ball, i, S.motion[MOTION_COS_TURN], S.motion[MOTION_SIN_TURN])
            S.vel[i, 0], S.vel[i, 1] = 0.0, 0.0
            if not threatened(S, i):
                request_pass(S, i)
                flush(S)


@J
def trap(S: S_, k: int) -> None:
    S.ball_vel[0], S.ball_vel[1] = 0.0, 0.0
    S.g[G_KEEPER_HAS_BALL] = 1
    change_state(S, k, PUT_BALL_BACK)
    flush(S)


@JF
def too_far_from_goal(S: S_, k: int) -> bool:
    tx, ty = rear_interpose_target(S, k // TEAM_SIZE)
    return dist2(S, k, tx, ty) > S.c[C_INTERCEPT_RANGE2]


@J
def keeper_execute(S: S_, k: int) -> None:
    t = k // TEAM_SIZE
    s = S.state[k]
    if s == TEND_GOAL:
        S.target[k, 0], S.target[k, 1] = rear_interpose_target(S, t)
        gx = S.c[C_LEFT] if t == 0 else S.c[C_RIGHT]
        gy = S.c[C_GOAL_Y]
        bx, by = S.ball[0], S.ball[1]
        if S.c[C_KEEPER_INTERCEPTS_UNLESS_IN_CONTROL] != 0.0:
            threat = not in_control(S, t)
        else:
            threat = in_control(S, 1 - t)
        if S.bd2[k] < S.c[C_KEEPER_RANGE2] and S.g[G_GAME_ON] != 0:
            trap(S, k)
        elif threat and (bx - gx) ** 2 + (by - gy) ** 2 <= S.c[C_INTERCEPT_RANGE2]:
            change_state(S, k, INTERCEPT_BALL)
        elif too_far_from_goal(S, k) and in_control(S, t):
            change_state(S, k, KEEPER_RETURN_HOME)
    elif s == KEEPER_RETURN_HOME:
        S.target[k, 0], S.target[k, 1] = region_center(S, S.home[k])
        if in_home_region(S, k) or not in_control(S, t):
            change_state(S, k, TEND_GOAL)
    elif s == INTERCEPT_BALL:
        if too_far_from_goal(S, k) and not is_closest_on_pitch(S, k):
            change_state(S, k, KEEPER_RETURN_HOME)
        elif S.bd2[k] < S.c[C_KEEPER_RANGE2] and S.g[G_GAME_ON] != 0:
            trap(S, k)
    elif s == PUT_BALL_BACK:
        S.vel[k, 0], S.vel[k, 1] = 0.0, 0.0
        r, tx, ty = find_pass(S, k, S.c[C_MAX_PASSING_FORCE], S.c[C_KEEPER_MIN_PASS_DISTANCE])
        bx, by = S.ball[0], S.ball[1]
        if r >= 0:
            kick(S, tx - bx, ty - by, S.c[C_MAX_PASSING_FORCE], KICK_KEEPER_PASS, k)
            S.g[G_KEEPER_HAS_BALL] = 0
            send(S, r, MSG_RECEIVE_BALL, -1, tx, ty)
            flush(S)
            change_state(S, k, TEND_GOAL)
        elif S.g[G_TICK] - S.g[G_HOLD_SINCE] > S.c[C_KEEPER_MAX_HOLD_TICKS]:
            kick(S, opp_goal_x(S, t) - bx, S.c[C_CENTER_Y] - by, S.c[C_MAX_PASSING_FORCE], KICK_KEEPER_CLEAR, k)
            S.g[G_KEEPER_HAS_BALL] = 0
            change_state(S, k, TEND_GOAL)


@J
def change_team_state(S: S_, t: int, new: int) -> None:
    old = S.team[t, T_STATE]
    if old == ATTACKING:
        S.team[t, T_SUPPORTING] = -1
    elif old == PREPARE_FOR_KICK_OFF:
        S.g[G_GAME_ON] = 1
    S.team[t, T_STATE] = new
    if new == ATTACKING or new == DEFENDING:
        for m in range(t * TEAM_SIZE, (t + 1) * TEAM_SIZE):
            S.home[m] = S.home_table[t, new, m % TEAM_SIZE]
            if not S.is_keeper[m] and (S.state[m] == WAIT or S.state[m] == RETURN_HOME):
                S.target[m, 0], S.target[m, 1] = region_center(S, S.home[m])
    else:
        S.team[t, T_CONTROLLING] = -1
        S.team[t, T_SUPPORTING] = -1
        S.team[t, T_RECEIVER] = -1
        for m in range(t * TEAM_SIZE + 1, (t + 1) * TEAM_SIZE):
            send(S, m, MSG_GO_HOME, -1, 0.0, 0.0)


@J
def all_home(S: S_, t: int) -> bool:
    for m in range(t * TEAM_SIZE, (t + 1) * TEAM_SIZE):
        if not in_home_region(S, m):
            return False
    return True


@J
def team_execute(S: S_, t: int) -> None:
    s = S.team[t, T_STATE]
    if s == ATTACKING:
        if not in_control(S, t):
            change_team_state(S, t, DEFENDING)
        elif S.team[t, T_HAS_SPOT] == 0 or S.g[G_TICK] >= S.team[t, T_SPOT_NEXT]:
            compute_support_spot(S, t)
    elif s == DEFENDING:
        if in_control(S, t):
            change_team_state(S, t, ATTACKING)
    elif all_home(S, t) and all_home(S, 1 - t):
        change_team_state(S, t, DEFENDING)
    elif (S.g[G_TICK] - S.g[G_KICKOFF_SINCE]) % KICKOFF_RESEND_TICKS == KICKOFF_RESEND_TICKS - 1:
        for m in range(t * TEAM_SIZE, (t + 1) * TEAM_SIZE):
            st = S.state[m]
            if st != RETURN_HOME and st != WAIT and st != KEEPER_RETURN_HOME and st != TEND_GOAL:
                send(S, m, MSG_GO_HOME, -1, 0.0, 0.0)
        flush(S)


@J
def left_alone(S: S_) -> bool:
    """Nobody is going for the ball (no player in a state of ``GOING_FOR_BALL``)."""
    for i in range(S.state.shape[0]):
        s = S.state[i]
        if (s == CHASE_BALL or s == KICK_BALL or s == DRIBBLE or s == RECEIVE_BALL or s == INTERCEPT_BALL
                or s == PUT_BALL_BACK):  # fmt: skip
            return False
    return True


@J
def loose_ball(S: S_) -> bool:
    at_rest = S.ball_vel[0] == 0.0 and S.ball_vel[1] == 0.0
    if S.g[G_GAME_ON] != 0 and S.g[G_KEEPER_HAS_BALL] == 0 and (at_rest or left_alone(S)):
        S.g[G_REST] += 1
    else:
        S.g[G_REST] = 0
    n = int(S.c[C_LOOSE_BALL_TICKS])
    if S.g[G_REST] >= n:
        if S.g[G_REST] == n:
            S.g[G_LOOSE] += 1
        S.team[0, T_CONTROLLING] = -1
        S.team[1, T_CONTROLLING] = -1
        return True
    return False


@J
def scorer_role(last_kicker: int, scoring_team: int) -> int:
    if last_kicker < 0 or last_kicker // TEAM_SIZE != scoring_team:
        return SCORER_OWN_GOAL
    k = last_kicker % TEAM_SIZE
    return SCORER_KEEPER if k == 0 else (SCORER_ATTACKER if k <= 2 else SCORER_DEFENDER)


@J
def goal_scored(S: S_, scorer: int) -> None:
    S.team[scorer, T_SCORE] += 1
    S.goals_by[scorer, scorer_role(S.g[G_LAST_KICKER], scorer)] += 1
    S.g[G_KICKOFF_SINCE] = S.g[G_TICK]
    S.g[G_SINCE_KICK] = 0
    S.ball[0], S.ball[1] = S.c[C_CENTER_X], S.c[C_CENTER_Y]
    S.ball_vel[0], S.ball_vel[1] = 0.0, 0.0
    S.g[G_GAME_ON] = 0
    S.g[G_KEEPER_HAS_BALL] = 0
    for k in (0, TEAM_SIZE):
        if S.state[k] == PUT_BALL_BACK or S.state[k] == INTERCEPT_BALL:
            change_state(S, k, TEND_GOAL)
    for t in range(2):
        change_team_state(S, t, PREPARE_FOR_KICK_OFF)
        flush(S)


@njit(inline="always")
def tick(S: S_) -> int:
    """One tick; returns the scoring team or −1 (the caller checks that no decision is pending).
    Inlined into :func:`advance`, its only caller."""
    S.replay[R_EXT_K] = 0
    c = S.c
    scored = ball_step_arrays(S.ball, S.ball_vel, c[C_LEFT], c[C_TOP], c[C_RIGHT], c[C_BOTTOM], c[C_GOAL_TOP],
                              c[C_GOAL_BOTTOM], c[C_BALL_RADIUS], c[C_FRICTION])  # fmt: skip
    update_ball_distances(S)
    if scored >= 0:
        goal_scored(S, scored)
    elif S.g[G_GAME_ON] == 0:
        S.ball[0], S.ball[1] = c[C_CENTER_X], c[C_CENTER_Y]
        S.ball_vel[0], S.ball_vel[1] = 0.0, 0.0
    loose = loose_ball(S)
    a, b = kn.ball_distances(S.pos, S.ball, S.bd2, c[C_KEEPER_COUNTS_AS_CLOSEST] != 0.0 and not loose)
    S.team[0, T_CLOSEST], S.team[1, T_CLOSEST] = a, b
    for t in range(2):
        team_execute(S, t)
        keeper_execute(S, t * TEAM_SIZE)
        for i in range(t * TEAM_SIZE + 1, (t + 1) * TEAM_SIZE):
            field_execute(S, i)
    sep = S.no_separation if loose else S.separating
    kn.motion_phase(S.steer, S.pos, S.vel, S.heading, S.target, S.max_speed, sep, S.is_keeper, S.bounds, S.ball,
                    S.ball_vel, S.face, S.motion, S.force)  # fmt: skip
    update_ball_distances(S)
    S.g[G_TICK] += 1
    deliver(S)
    if S.g[G_GAME_ON] != 0:
        S.g[G_SINCE_KICK] += 1
        if S.g[G_SINCE_KICK] == STALL_TICKS:
            S.g[G_STALLS] += 1
        if S.g[G_SINCE_KICK] > S.g[G_LONGEST]:
            S.g[G_LONGEST] = S.g[G_SINCE_KICK]
    return scored


@njit(inline="always")
def _copy1(dst: Any, src: Any) -> None:
    for i in range(src.shape[0]):
        dst[i] = src[i]


@njit(inline="always")
def _copy2(dst: Any, src: Any) -> None:
    for i in range(src.shape[0]):
        for j in range(src.shape[1]):
            dst[i, j] = src[i, j]


@J
def copy_state(dst: S_, src: S_) -> None:
    """Copy the match's state (not its constants) from one handle to another (element loops:
    slice assignments of these arrays compiled several times slower)."""
    _copy2(dst.pos, src.pos)
    _copy2(dst.vel, src.vel)
    _copy2(dst.heading, src.heading)
    _copy2(dst.target, src.target)
    _copy1(dst.max_speed, src.max_speed)
    _copy1(dst.next_kick, src.next_kick)
    _copy1(dst.bd2, src.bd2)
    _copy1(dst.steer, src.steer)
    _copy1(dst.state, src.state)
    _copy1(dst.home, src.home)
    _copy1(dst.face, src.face)
    _copy1(dst.ball, src.ball)
    _copy1(dst.ball_vel, src.ball_vel)
    _copy2(dst.support_spot, src.support_spot)
    _copy2(dst.team, src.team)
    _copy1(dst.g, src.g)
    _copy2(dst.kicks, src.kicks)
    _copy2(dst.goals_by, src.goals_by)
    _copy1(dst.rng, src.rng)
    if src.g[G_Q_LEN] > 0:  # (empty at the start of a tick but for the rare overflow)
        _copy2(dst.queue, src.queue)
        _copy2(dst.queue_xy, src.queue_xy)
    if src.g[G_P_LEN] > 0:
        _copy2(dst.pending, src.pending)
        _copy2(dst.pending_xy, src.pending_xy)


@J
def advance(S: S_, start: S_, max_ticks: int, stop_on_goal: bool, mask: int) -> tuple[int, int, int, int, int]:
    """The one entry into the match from Python.  ``mask < 0``: play up to ``max_ticks`` ticks,
    stopping after a tick that leaves a decision pending or (with ``stop_on_goal``) scores;
    ``start`` keeps the state at the start of each tick (what a decision replays from) when the
    match has external handlers.  ``mask >= 0``: answer the pending decision with it and replay
    the tick from ``start`` with the answers so far (:meth:`.SoccerGame.decide`).  Returns
    (ticks played, the scorer of the last tick or −1, and the player, message and state of the
    decision answered).  One entry, with :func:`tick` inside it once: the whole tick is compiled
    and optimised one time, not once per caller."""
    n, scored, i, msg, state = 0, -1, -1, 0, 0
    replay = mask >= 0
    if replay:  # the answer joins the tick's answers; the tick starts again
        i, msg, state = first_decision(S)
        k = S.replay[R_N_ANSWERS]
        S.answers[k] = mask
        copy_state(S, start)
        S.g[G_P_LEN] = 0
        S.replay[R_N_ANSWERS] = k + 1
        max_ticks = 1
    while n < max_ticks and (replay or S.g[G_P_LEN] == 0):
        if not replay:
            S.replay[R_N_ANSWERS] = 0
            if S.replay[R_HAS_EXTERNAL] != 0:
                copy_state(start, S)
        replay = False
        scored = tick(S)
        n += 1
        if scored >= 0 and stop_on_goal:
            break
    return n, scored, i, msg, state
