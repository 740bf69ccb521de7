"""The compiled match's state: struct-of-arrays layout, constants, and the PCG64 generator.

:class:`MatchArrays` is a named tuple of NumPy arrays that Numba passes by reference into the
tick kernel (:mod:`.compiled_fsm`): the ten players' positions, velocities, headings, targets,
steering flags, integer state codes and home regions; the ball; per-team integers (controlling,
supporting, receiving and closest player, team state, support spot, score); match integers
(tick, game on, keeper holding, counters, the message queue's head and length); the message
queue and the pending external decisions as integer and float rows; the handlers (kind,
state → mask table, ε, action set); the constants (:data:`CONSTANTS`) and the generator's
state.

The generator is NumPy's PCG64 (XSL-RR 128/64) run inside the kernel on four ``uint64``
words (state high/low, increment high/low): :func:`next_double` gives exactly
``Generator.random()``'s numbers, and the words are copied from and back to the match's
``numpy.random.Generator`` around every kernel call, so the Python match and the compiled
one draw the same numbers.
"""

from __future__ import annotations

from typing import Any, NamedTuple

import numpy as np
from llvmlite import ir as llvm_ir
from numba import config, njit, typeof
from numba.core import types
from numba.experimental import structref
from numba.extending import intrinsic

from fuzzyrl.envs.soccer.codes import HOME_REGION_TABLE, KICK_NAMES, N_PLAYERS, SCORER_NAMES, TEAM_SIZE
from fuzzyrl.envs.soccer.compiled.tactics import MOTION_CONSTANTS
from fuzzyrl.envs.soccer.geometry import Pitch
from fuzzyrl.envs.soccer.params import TICKS_PER_SECOND, SoccerParams

# per-team integers: MatchArrays.team[t, T_*]
T_CONTROLLING, T_SUPPORTING, T_RECEIVER, T_CLOSEST, T_STATE, T_HAS_SPOT, T_SPOT_NEXT, T_SCORE = range(8)
N_TEAM_INTS = 8
# match integers: MatchArrays.g[G_*]
(G_TICK, G_GAME_ON, G_KEEPER_HAS_BALL, G_HOLD_SINCE, G_KICKOFF_SINCE, G_REST, G_LAST_KICKER, G_SINCE_KICK,
 G_LONGEST, G_STALLS, G_LOOSE, G_DROPPED, G_DELIVERING, G_Q_HEAD, G_Q_LEN, G_P_HEAD, G_P_LEN) = range(17)  # fmt: skip
N_MATCH_INTS = 17
# handler kinds: MatchArrays.h_kind[i]
H_SCRIPTED, H_TABLE, H_EXTERNAL = 0, 1, 2
QUEUE_CAPACITY, ANSWER_CAPACITY = 1024, 64
# the replay of a tick with external decisions: MatchArrays.replay[R_*]
R_N_ANSWERS, R_EXT_K, R_HAS_EXTERNAL = range(3)

# constants: MatchArrays.c[C_*] (switches as 0.0 / 1.0)
CONSTANTS = (
    "left", "top", "right", "bottom", "center_x", "center_y", "width", "height", "goal_top", "goal_bottom",
    "goal_width", "goal_y", "shot_lo", "shot_hi", "ball_radius", "ball_mass", "friction", "reach0",
    "kick_range2", "target_range2", "receiving_range2", "keeper_range2", "intercept_range2", "comfort_zone2",
    "pass_threat_radius", "max_speed_with_ball", "max_speed_without_ball", "max_turn_rate", "kick_interval",
    "kicking_accuracy", "max_shooting_force", "max_passing_force", "max_dribble_force", "turn_dribble_force",
    "pot_shot_chance", "min_pass_distance", "keeper_min_pass_distance", "arrive_receive_chance",
    "request_pass_chance", "pass_intercept_scale", "spot_pass_safe_score", "spot_can_shoot_score",
    "spot_distance_score", "spot_optimal_distance", "spot_update_ticks", "keeper_max_hold_ticks",
    "loose_ball_ticks", "shot_attempts", "keeper_window_y", "hot_region_y", "spot_distance_needs_supporter",
    "keeper_counts_as_closest", "wait_chases_off_spot", "immediate_messages", "keeper_intercepts_unless_in_control",
    "thesis_act",
)  # fmt: skip
(C_LEFT, C_TOP, C_RIGHT, C_BOTTOM, C_CENTER_X, C_CENTER_Y, C_WIDTH, C_HEIGHT, C_GOAL_TOP, C_GOAL_BOTTOM,
 C_GOAL_WIDTH, C_GOAL_Y, C_SHOT_LO, C_SHOT_HI, C_BALL_RADIUS, C_BALL_MASS, C_FRICTION, C_REACH0, C_KICK_RANGE2,
 C_TARGET_RANGE2, C_RECEIVING_RANGE2, C_KEEPER_RANGE2, C_INTERCEPT_RANGE2, C_COMFORT_ZONE2,
 C_PASS_THREAT_RADIUS, C_MAX_SPEED_WITH_BALL, C_MAX_SPEED_WITHOUT_BALL, C_MAX_TURN_RATE, C_KICK_INTERVAL,
 C_KICKING_ACCURACY, C_MAX_SHOOTING_FORCE, C_MAX_PASSING_FORCE, C_MAX_DRIBBLE_FORCE, C_TURN_DRIBBLE_FORCE,
 C_POT_SHOT_CHANCE, C_MIN_PASS_DISTANCE, C_KEEPER_MIN_PASS_DISTANCE, C_ARRIVE_RECEIVE_CHANCE,
 C_REQUEST_PASS_CHANCE, C_PASS_INTERCEPT_SCALE, C_SPOT_PASS_SAFE_SCORE, C_SPOT_CAN_SHOOT_SCORE,
 C_SPOT_DISTANCE_SCORE, C_SPOT_OPTIMAL_DISTANCE, C_SPOT_UPDATE_TICKS, C_KEEPER_MAX_HOLD_TICKS,
 C_LOOSE_BALL_TICKS, C_SHOT_ATTEMPTS, C_KEEPER_WINDOW_Y, C_HOT_REGION_Y, C_SPOT_DISTANCE_NEEDS_SUPPORTER,
 C_KEEPER_COUNTS_AS_CLOSEST, C_WAIT_CHASES_OFF_SPOT, C_IMMEDIATE_MESSAGES,
 C_KEEPER_INTERCEPTS_UNLESS_IN_CONTROL, C_THESIS_ACT) = range(56)  # fmt: skip


class MatchArrays(NamedTuple):
    """The compiled match's state (see the module docstring); every field is a NumPy array."""

    pos: np.ndarray
    vel: np.ndarray
    heading: np.ndarray
    target: np.ndarray
    max_speed: np.ndarray
    next_kick: np.ndarray
    steer: np.ndarray
    state: np.ndarray
    home: np.ndarray
    face: np.ndarray
    bd2: np.ndarray
    ball: np.ndarray
    ball_vel: np.ndarray
    support_spot: np.ndarray
    team: np.ndarray
    g: np.ndarray
    kicks: np.ndarray
    goals_by: np.ndarray
    queue: np.ndarray  # (QUEUE_CAPACITY, 3) receiver, message, extra player (−1)
    queue_xy: np.ndarray  # (QUEUE_CAPACITY, 2) extra target (ReceiveBall)
    pending: np.ndarray  # (1, 4) player, message, extra player, state sensed at delivery
    pending_xy: np.ndarray
    answers: np.ndarray  # this tick's answers to external decisions, in order
    replay: np.ndarray  # R_N_ANSWERS, R_EXT_K, R_HAS_EXTERNAL
    h_kind: np.ndarray
    h_masks: np.ndarray  # (10, 128); a row of −1 = Buckland's scripted handler
    h_eps: np.ndarray
    h_actions: np.ndarray
    rng: np.ndarray  # (4,) uint64 PCG64 words
    c: np.ndarray
    motion: np.ndarray  # kernels.MOTION_CONSTANTS
    bounds: np.ndarray  # where players are clamped
    pitch_bounds: np.ndarray
    rects: np.ndarray  # (18, 4) region rectangles
    spots: np.ndarray  # (2, 30, 2) support spots
    home_table: np.ndarray  # codes.HOME_REGION_TABLE
    separating: np.ndarray
    no_separation: np.ndarray  # all False: the motion while the ball is loose
    is_keeper: np.ndarray
    draws: np.ndarray  # scratch: the support spots' shot draws
    shot_draws: np.ndarray  # scratch: one can-shoot test's draws
    force: np.ndarray  # scratch: the steering forces of a tick


def constants(p: SoccerParams, pitch: Pitch) -> np.ndarray:
    """The :data:`CONSTANTS` of ``p`` as a float array."""
    values: dict[str, float] = {
        "left": pitch.left, "top": pitch.top, "right": pitch.right, "bottom": pitch.bottom,
        "center_x": pitch.center[0], "center_y": pitch.center[1], "width": pitch.width, "height": pitch.height,
        "goal_top": pitch.goal_top, "goal_bottom": pitch.goal_bottom, "goal_y": pitch.goal_center(0)[1],
        "shot_lo": pitch.goal_top + p.ball_radius, "shot_hi": pitch.goal_bottom - p.ball_radius,
        "reach0": p.ball_radius + p.player_radius, "kick_range2": p.kick_range**2,
        "target_range2": p.player_in_target_range**2, "receiving_range2": p.ball_within_receiving_range**2,
        "keeper_range2": p.keeper_in_ball_range**2, "intercept_range2": p.keeper_intercept_range**2,
        "comfort_zone2": p.comfort_zone**2, "kick_interval": p.kick_interval_ticks,
        "spot_update_ticks": int(round(p.support_update_seconds * TICKS_PER_SECOND)),
        "keeper_max_hold_ticks": p.keeper_max_hold_seconds * TICKS_PER_SECOND, "loose_ball_ticks": p.loose_ball_ticks,
    }  # fmt: skip
    return np.array([float(values[k]) if k in values else float(getattr(p, k)) for k in CONSTANTS])


def allocate(p: SoccerParams, pitch: Pitch, spots: list[np.ndarray]) -> MatchArrays:
    """Zeroed state arrays for a match with parameters ``p`` (the constants filled in)."""
    n = N_PLAYERS
    is_keeper = np.array([i % TEAM_SIZE == 0 for i in range(n)])
    m = p.pitch_margin
    where = {"left": pitch.left, "top": pitch.top, "right": pitch.right, "bottom": pitch.bottom}
    return MatchArrays(
        pos=np.zeros((n, 2)), vel=np.zeros((n, 2)), heading=np.zeros((n, 2)), target=np.zeros((n, 2)),
        max_speed=np.zeros(n), next_kick=np.zeros(n), steer=np.zeros(n, dtype=np.int64),
        state=np.zeros(n, dtype=np.int64), home=np.zeros(n, dtype=np.int64), face=np.zeros(n, dtype=np.bool_),
        bd2=np.zeros(n), ball=np.zeros(2), ball_vel=np.zeros(2), support_spot=np.zeros((2, 2)),
        team=np.zeros((2, N_TEAM_INTS), dtype=np.int64), g=np.zeros(N_MATCH_INTS, dtype=np.int64),
        kicks=np.zeros((2, len(KICK_NAMES)), dtype=np.int64), goals_by=np.zeros((2, len(SCORER_NAMES)), dtype=np.int64),
        queue=np.zeros((QUEUE_CAPACITY, 3), dtype=np.int64), queue_xy=np.zeros((QUEUE_CAPACITY, 2)),
        pending=np.zeros((1, 4), dtype=np.int64), pending_xy=np.zeros((1, 2)),
        answers=np.zeros(ANSWER_CAPACITY, dtype=np.int64), replay=np.zeros(3, dtype=np.int64),
        h_kind=np.zeros(n, dtype=np.int64), h_masks=np.full((n, 128), -1, dtype=np.int64), h_eps=np.zeros(n),
        h_actions=np.full(n, 128, dtype=np.int64), rng=np.zeros(4, dtype=np.uint64), c=constants(p, pitch),
        motion=np.array([where[k] if k in where else float(getattr(p, k)) for k in MOTION_CONSTANTS]),
        bounds=np.array([pitch.left - m, pitch.top - m, pitch.right + m, pitch.bottom + m]),
        pitch_bounds=np.array([pitch.left, pitch.top, pitch.right, pitch.bottom]),
        rects=np.array(pitch.region_rects, dtype=np.float64), spots=np.array(spots, dtype=np.float64),
        home_table=HOME_REGION_TABLE.copy(),
        separating=np.ones(n, dtype=np.bool_) if p.keeper_separation else ~is_keeper,
        no_separation=np.zeros(n, dtype=np.bool_), is_keeper=is_keeper,
        draws=np.zeros((len(spots[0]), p.shot_attempts)), shot_draws=np.zeros(p.shot_attempts),
        force=np.zeros((n, 2)),
    )  # fmt: skip


# ---------------------------------------------------------------------- the kernels' handle
@structref.register
class MatchStateType(types.StructRef):
    """Numba type of the kernels' handle on a match's arrays (one pointer, not a tuple of
    38 arrays: the kernels compile several times faster)."""

    def preprocess_fields(self, fields: Any) -> Any:
        return tuple((name, types.unliteral(typ)) for name, typ in fields)


class MatchState(structref.StructRefProxy):
    """Python handle of a :class:`MatchStateType` (only passed back into the kernels)."""


structref.define_boxing(MatchStateType, MatchState)
MATCH_STATE_TYPE = MatchStateType([(name, typeof(arr)) for name, arr in
                                   zip(MatchArrays._fields, allocate(SoccerParams(), Pitch.from_params(SoccerParams()),
                                                                     [np.zeros((30, 2)), np.zeros((30, 2))]),
                                       strict=True)])  # fmt: skip


@intrinsic
def borrow(typingctx: Any, arr: Any) -> Any:
    """A view of ``arr`` without a reference count (null meminfo and parent): reading it from
    the handle costs no atomic increment and decrement, which otherwise took a third of the
    tick.  The memory stays owned by the :class:`MatchArrays` that the Python side keeps."""

    def codegen(context: Any, builder: Any, sig: Any, args: Any) -> Any:
        src = context.make_array(sig.args[0])(context, builder, args[0])
        out = context.make_array(sig.return_type)(context, builder)
        for name in ("nitems", "itemsize", "data", "shape", "strides"):
            setattr(out, name, getattr(src, name))
        out.meminfo = llvm_ir.Constant(out.meminfo.type, None)
        out.parent = llvm_ir.Constant(out.parent.type, None)
        return out._getvalue()

    return arr(arr), codegen


@njit(cache=True)
def pack(pos, vel, heading, target, max_speed, next_kick, steer, state, home, face, bd2, ball, ball_vel,
         support_spot, team, g, kicks, goals_by, queue, queue_xy, pending, pending_xy, answers,
         replay, h_kind, h_masks, h_eps,
         h_actions, rng, c, motion, bounds, pitch_bounds, rects, spots, home_table, separating, no_separation,
         is_keeper, draws, shot_draws, force) -> Any:  # fmt: skip
    """The kernels' handle on the arrays of a :class:`MatchArrays` (borrowed views: shared, not
    copied, not reference-counted)."""
    st = structref.new(MATCH_STATE_TYPE)  # type: ignore[call-arg,var-annotated]
    st.pos = borrow(pos)
    st.vel = borrow(vel)
    st.heading = borrow(heading)
    st.target = borrow(target)
    st.max_speed = borrow(max_speed)
    st.next_kick = borrow(next_kick)
    st.steer = borrow(steer)
    st.state = borrow(state)
    st.home = borrow(home)
    st.face = borrow(face)
    st.bd2 = borrow(bd2)
    st.ball = borrow(ball)
    st.ball_vel = borrow(ball_vel)
    st.support_spot = borrow(support_spot)
    st.team = borrow(team)
    st.g = borrow(g)
    st.kicks = borrow(kicks)
    st.goals_by = borrow(goals_by)
    st.queue = borrow(queue)
    st.queue_xy = borrow(queue_xy)
    st.pending = borrow(pending)
    st.pending_xy = borrow(pending_xy)
    st.answers = borrow(answers)
    st.replay = borrow(replay)
    st.h_kind = borrow(h_kind)
    st.h_masks = borrow(h_masks)
    st.h_eps = borrow(h_eps)
    st.h_actions = borrow(h_actions)
    st.rng = borrow(rng)
    st.c = borrow(c)
    st.motion = borrow(motion)
    st.bounds = borrow(bounds)
    st.pitch_bounds = borrow(pitch_bounds)
    st.rects = borrow(rects)
    st.spots = borrow(spots)
    st.home_table = borrow(home_table)
    st.separating = borrow(separating)
    st.no_separation = borrow(no_separation)
    st.is_keeper = borrow(is_keeper)
    st.draws = borrow(draws)
    st.shot_draws = borrow(shot_draws)
    st.force = borrow(force)
    return st


def handle(arrays: MatchArrays) -> Any:
    """:func:`pack` a :class:`MatchArrays` (with ``NUMBA_DISABLE_JIT=1`` the kernels are plain
    Python and read the :class:`MatchArrays` itself)."""
    return arrays if config.DISABLE_JIT else pack(*arrays)  # type: ignore[attr-defined]


def support_spots(p: SoccerParams, pitch: Pitch) -> list[np.ndarray]:
    """The 30 candidate support spots of each team: a 13 × 6 grid over 90 % × 80 % of the
    pitch, the five columns nearest the opponents' goal (Buckland's SupportSpotCalculator)."""
    w, h = pitch.width * p.support_spot_width_fraction, pitch.height * p.support_spot_height_fraction
    sx, sy = w / p.support_spots_x, h / p.support_spots_y
    left = pitch.left + (pitch.width - w) / 2 + sx / 2
    right = pitch.right - (pitch.width - w) / 2 - sx / 2
    top = pitch.top + (pitch.height - h) / 2 + sy / 2
    out = []
    for team in (0, 1):
        spots = []
        for ix in range(p.support_spots_x // 2 - 1):
            for iy in range(p.support_spots_y):
                x = right - ix * sx if team == 0 else left + ix * sx
                spots.append((x, top + iy * sy))
        out.append(np.array(spots))
    return out


# ---------------------------------------------------------------------- PCG64
_M32 = np.uint64(0xFFFFFFFF)
_S32 = np.uint64(32)
_MULT_HI = np.uint64(0x2360ED051FC65DA4)  # PCG's default 128-bit multiplier
_MULT_LO = np.uint64(0x4385DF649FCCF645)
_MASK64 = (1 << 64) - 1


@njit(cache=True, inline="always")
def _mulhi(a: Any, b: Any) -> Any:
    """The high 64 bits of the 128-bit product of two uint64."""
    a_lo, a_hi, b_lo, b_hi = a & _M32, a >> _S32, b & _M32, b >> _S32
    p0, p1, p2, p3 = a_lo * b_lo, a_lo * b_hi, a_hi * b_lo, a_hi * b_hi
    carry = ((p0 >> _S32) + (p1 & _M32) + (p2 & _M32)) >> _S32
    return p3 + (p1 >> _S32) + (p2 >> _S32) + carry


@njit(cache=True)
def next_double(s: np.ndarray) -> float:
    """One PCG64 step on ``s`` = (state hi, state lo, inc hi, inc lo) and NumPy's double from it:
    state ← state × multiplier + increment (mod 2¹²⁸); output = (hi ⊕ lo) rotated right by
    hi >> 58; double = (output >> 11) · 2⁻⁵³."""
    sh, sl, ih, il = s[0], s[1], s[2], s[3]
    lo = sl * _MULT_LO
    hi = _mulhi(sl, _MULT_LO) + sh * _MULT_LO + sl * _MULT_HI
    lo2 = lo + il
    hi2 = hi + ih + (np.uint64(1) if lo2 < lo else np.uint64(0))
    s[0], s[1] = hi2, lo2
    x = hi2 ^ lo2
    rot = hi2 >> np.uint64(58)
    out = (x >> rot) | (x << ((np.uint64(64) - rot) & np.uint64(63)))
    return float(out >> np.uint64(11)) * (1.0 / 9007199254740992.0)


def rng_words(rng: np.random.Generator) -> np.ndarray:
    """The PCG64 words of ``rng`` (refuses other bit generators)."""
    st = rng.bit_generator.state
    if st.get("bit_generator") != "PCG64":
        raise ValueError(f"the compiled match needs a PCG64 generator, got {st.get('bit_generator')!r}")
    s, inc = int(st["state"]["state"]), int(st["state"]["inc"])
    return np.array([s >> 64, s & _MASK64, inc >> 64, inc & _MASK64], dtype=np.uint64)


def store_rng_words(rng: np.random.Generator, words: np.ndarray) -> None:
    """Write the kernel's PCG64 words back into ``rng``."""
    st = rng.bit_generator.state
    st["state"]["state"] = (int(words[0]) << 64) | int(words[1])
    st["state"]["inc"] = (int(words[2]) << 64) | int(words[3])
    rng.bit_generator.state = st
