"""Simple Soccer: the match, its team and player state machines and messages (the readable
Python reference; :mod:`.compiled` runs the same match in one compiled kernel).

Buckland (2005, ch. 4, and the code that accompanies the book) and Costello (2007 §4).  Ten
players in arrays (rows 0–4 red, 5–9 blue; within a team row 0 is the keeper, 1–2 the
attackers, 3–4 the defenders), one ball.  A tick: the ball moves (goal check), each team
finds its player closest to the ball and runs its state machine, then its keeper's and its
field players' states; all players steer and move at once (vectorised, :mod:`.physics`);
messages still queued are delivered.  ``SoccerParams`` switches choose between the book's
behaviours (the defaults) and the first version's (see :mod:`.params`); with
``immediate_messages`` (the book) a message is delivered as soon as the sending step (a kick,
a pass request, finding support, a team's change of state) is done, and messages sent while
handling one are delivered after it, in order.  A field player whose handler is
:data:`EXTERNAL` is a decision point: its message waits in :attr:`SoccerGame.pending` and the
match pauses at the end of the tick until :meth:`SoccerGame.decide` answers it.

Where the book is silent or defective, our choices (all documented in docs/SOCCER.md):

* can-shoot samples its five targets across the goal mouth (the book's code writes the
  random coordinate into the wrong axis);
* a ball at rest in open play, or that nobody goes for, for ``loose_ball_seconds`` belongs to
  nobody: both teams lose control, the keepers no longer count as the player closest to it, so
  field players go for it, and nobody keeps apart from the others (separation off) until it
  moves with someone after it (the book froze
  with a ball just outside a keeper's intercept range; ours with a team "in control" through a
  far player whose closest team-mate only asked for passes, with two or three chasers
  holding each other off a ball between them, and with the book's own case, a ball rolling to
  rest outside the keeper's range while the keeper counts as his team's closest);
* no decisions before the kick-off: while the game is off, field players' messages other than
  GoHome (and the keeper's ReceiveBall) are dropped, and PrepareForKickOff re-sends GoHome
  every 5 s to anyone not on the way home;
* at a goal a keeper busy with the ball goes back to TendGoal, the ball stays on the centre
  spot until the kick-off, and Dribble never kicks the ball out of a keeper's hands;
* a receiver gives up (→ ChaseBall) once the ball is at rest;
* ChaseBall turns Arrive off (a player that left Wait off its spot kept arriving there);
* players are clamped to the pitch; pursuit aims at the ball's predicted position clamped to
  the pitch and capped at its stopping time;
* a keeper holding the ball longer than ``keeper_max_hold_seconds`` without a safe pass
  kicks it upfield.
"""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from fuzzyrl.envs.soccer import decision as dp
from fuzzyrl.envs.soccer import kernels as kn
from fuzzyrl.envs.soccer import physics as ph
from fuzzyrl.envs.soccer.codes import (
    ATTACKER,
    ATTACKING,
    BLUE,
    CHASE_BALL,
    DEFENDING,
    DRIBBLE,
    GOING_FOR_BALL,
    HOME_REGIONS,
    INTERCEPT_BALL,
    KEEPER,
    KEEPER_RETURN_HOME,
    KICK_BALL,
    KICK_DRIBBLE,
    KICK_KEEPER_CLEAR,
    KICK_KEEPER_PASS,
    KICK_NAMES,
    KICK_PASS,
    KICK_POT_SHOT,
    KICK_REQUESTED_PASS,
    KICK_SHOT,
    MAX_MESSAGES_PER_TICK,
    MESSAGE_NAMES,
    MSG_GO_HOME,
    MSG_PASS_TO_ME,
    MSG_RECEIVE_BALL,
    MSG_SUPPORT_ATTACKER,
    MSG_WAIT,
    N_PLAYERS,
    PREPARE_FOR_KICK_OFF,
    PUT_BALL_BACK,
    RECEIVE_BALL,
    RED,
    RETURN_HOME,
    ROLES,
    SCORER_NAMES,
    STALL_TICKS,
    STATE_NAMES,
    SUPPORT_ATTACKER,
    TEAM_SIZE,
    TEAM_STATE_NAMES,
    TEND_GOAL,
    WAIT,
    scorer_role,
    team_of,
)  # fmt: skip
from fuzzyrl.envs.soccer.geometry import Pitch
from fuzzyrl.envs.soccer.params import TICKS_PER_SECOND, SoccerParams

__all__ = [
    "ATTACKER", "ATTACKING", "BLUE", "CHASE_BALL", "DEFENDING", "DRIBBLE", "EXTERNAL", "HOME_REGIONS",
    "INTERCEPT_BALL", "KEEPER", "KEEPER_RETURN_HOME", "KICK_BALL", "MESSAGE_NAMES", "MSG_GO_HOME", "MSG_PASS_TO_ME",
    "MSG_RECEIVE_BALL", "MSG_SUPPORT_ATTACKER", "MSG_WAIT", "N_PLAYERS", "PREPARE_FOR_KICK_OFF", "PUT_BALL_BACK",
    "RECEIVE_BALL", "RED", "RETURN_HOME", "ROLES", "STATE_NAMES", "SUPPORT_ATTACKER", "SoccerGame", "TEAM_SIZE",
    "TEAM_STATE_NAMES", "TEND_GOAL", "WAIT", "team_of",
]  # fmt: skip

EXTERNAL = "external"
KICKOFF_RESEND_TICKS = 5 * TICKS_PER_SECOND  # PrepareForKickOff re-sends GoHome this often
QUEUE_CAPACITY = 1024  # messages waiting at once; more are dropped (and counted)
ANSWER_CAPACITY = 64  # external decisions within one tick; more are dropped (and counted)

Handler = Callable[[int, "SoccerGame", int], int] | str | None
Message = tuple[int, int, Any]


class SoccerGame:
    """One match of Simple Soccer.

    ``handlers[i]`` is the message handler of field player ``i`` (0–9; keepers' entries are
    ignored): ``None`` for Buckland's scripted handler, a :class:`~.decision.TablePolicy`
    (the scripted handler, a state → mask table, random masks, each with ε-exploration), any
    policy ``(state, game, player) -> mask`` (:mod:`.decision`), or :data:`EXTERNAL`: the
    message is queued in :attr:`pending` and the match pauses until :meth:`decide` answers it.
    Every random draw comes from ``rng``, one ``rng.random()`` at a time.

    Counters (since the match began): :attr:`kicks` [team, kind] (kinds
    :data:`~.codes.KICK_NAMES`), :attr:`goals_by` [scoring team, scorer role]
    (:data:`~.codes.SCORER_NAMES`), :attr:`stalls` (stretches of :data:`~.codes.STALL_TICKS`
    open-play ticks without a kick), :attr:`loose_balls` (times the loose-ball rule fired).
    """

    def __init__(self, rng: np.random.Generator, params: SoccerParams | None = None,
                 handlers: Sequence[Handler] | None = None) -> None:  # fmt: skip
        self.params = params or SoccerParams()
        self.pitch = Pitch.from_params(self.params)
        self.rng = rng
        self.handlers: list[Handler] = list(handlers) if handlers is not None else [None] * N_PLAYERS
        if len(self.handlers) != N_PLAYERS:
            raise ValueError(f"handlers must have {N_PLAYERS} entries, got {len(self.handlers)}")
        p, pt = self.params, self.pitch
        self.is_keeper = np.array([i % TEAM_SIZE == 0 for i in range(N_PLAYERS)])
        self.field_players = [i for i in range(N_PLAYERS) if not self.is_keeper[i]]
        self._separating = np.ones(N_PLAYERS, dtype=np.bool_) if p.keeper_separation else ~self.is_keeper
        self._no_separation = np.zeros(N_PLAYERS, dtype=np.bool_)
        self._force = np.zeros((N_PLAYERS, 2))  # scratch: the steering forces of the tick
        self._cos_turn, self._sin_turn = p.cos_max_turn, p.sin_max_turn
        m = p.pitch_margin
        self._bounds = np.array([pt.left - m, pt.top - m, pt.right + m, pt.bottom + m])
        self._pitch_bounds = np.array([pt.left, pt.top, pt.right, pt.bottom])
        self._reach0 = p.ball_radius + p.player_radius
        self._target_range2 = p.player_in_target_range**2
        self._shot_span = (pt.goal_top + p.ball_radius, pt.goal_bottom - p.ball_radius)
        self._bd2_array = np.zeros(N_PLAYERS)
        # players that stop and turn toward the ball this tick (Wait, ReceiveBall at the target);
        # nothing else in the tick reads their velocity or heading, so it is done in one kernel call
        self._face_ball = np.zeros(N_PLAYERS, dtype=np.bool_)
        where = {"left": pt.left, "top": pt.top, "right": pt.right, "bottom": pt.bottom}
        self._motion_constants = np.array([where[k] if k in where else float(getattr(p, k))
                                           for k in kn.MOTION_CONSTANTS], dtype=np.float64)  # fmt: skip
        self._goal_x = (pt.goal_center(RED)[0], pt.goal_center(BLUE)[0])
        self._team_order = [(t, t * TEAM_SIZE, list(range(t * TEAM_SIZE + 1, (t + 1) * TEAM_SIZE)))
                            for t in (RED, BLUE)]  # fmt: skip
        self._has_external = any(isinstance(h, str) and h == EXTERNAL for h in self.handlers)
        self._spots = self._support_spot_grid()
        self.reset()

    # ------------------------------------------------------------------ set-up
    def reset(self) -> None:
        """A new match: players at their defending home regions, ball at the centre, game on."""
        n = N_PLAYERS
        self.pos = np.zeros((n, 2))
        self.vel = np.zeros((n, 2))
        self.heading = np.zeros((n, 2))
        self.target = np.zeros((n, 2))
        self.max_speed = np.full(n, self.params.max_speed_without_ball)
        self.steer = np.zeros(n, dtype=np.int64)
        self.state = np.zeros(n, dtype=np.int64)
        self.home = np.zeros(n, dtype=np.int64)
        self.next_kick = np.zeros(n)
        self.ball = np.array(self.pitch.center, dtype=np.float64)
        self.ball_vel = np.zeros(2)
        self.team_state = np.array([DEFENDING, DEFENDING])
        self.controlling = [-1, -1]
        self.supporting = [-1, -1]
        self.receiver = [-1, -1]
        self.closest = [-1, -1]
        self.support_spot = np.zeros((2, 2))
        self.has_spot = [False, False]
        self.spot_next_tick = [0, 0]
        self.score = [0, 0]
        self.tick_count = 0
        self.game_on = True
        self.keeper_has_ball = False
        self.keeper_hold_since = 0
        self.kickoff_since = 0
        self.rest_ticks = 0  # open-play ticks the ball has been at rest or left alone
        self.last_kicker = -1
        self.ticks_since_kick = 0  # open-play ticks since the last kick
        self.longest_without_kick = 0
        self.stalls = 0
        self.loose_balls = 0
        self.dropped_messages = 0
        self.kicks = np.zeros((2, len(KICK_NAMES)), dtype=np.int64)
        self.goals_by = np.zeros((2, len(SCORER_NAMES)), dtype=np.int64)
        self.queue: deque[Message] = deque()
        self.pending: deque[tuple[int, int, Any, int]] = deque()  # (player, message, extra, state), at most one
        self._delivering = False
        self._answers: list[int] = []  # this tick's answered external decisions, in order
        self._ext_k = 0  # external decisions delivered so far this tick
        self._tick_start: dict[str, Any] | None = None
        self._tick_start_rng: Any = None
        self._bd2: list[float] | None = None
        for i in range(n):
            t = team_of(i)
            self.home[i] = HOME_REGIONS[(t, DEFENDING)][i % TEAM_SIZE]
            self.pos[i] = self.pitch.region_center(int(self.home[i]))
            self.target[i] = self.pos[i]
            self.heading[i] = (1.0, 0.0) if t == RED else (-1.0, 0.0)
            self.state[i] = TEND_GOAL if self.is_keeper[i] else WAIT
        for k in (0, TEAM_SIZE):
            self.steer[k] = ph.INTERPOSE
            self.target[k] = self.rear_interpose_target(team_of(k))

    def _support_spot_grid(self) -> list[np.ndarray]:
        """The 30 candidate support spots of each team: a 13 × 6 grid over 90 % × 80 % of the
        pitch, the five columns nearest the opponents' goal (Buckland's SupportSpotCalculator)."""
        p, pt = self.params, self.pitch
        w, h = pt.width * p.support_spot_width_fraction, pt.height * p.support_spot_height_fraction
        sx, sy = w / p.support_spots_x, h / p.support_spots_y
        left = pt.left + (pt.width - w) / 2 + sx / 2
        right = pt.right - (pt.width - w) / 2 - sx / 2
        top = pt.top + (pt.height - h) / 2 + sy / 2
        out = []
        for team in (RED, BLUE):
            spots = []
            for ix in range(p.support_spots_x // 2 - 1):
                for iy in range(p.support_spots_y):
                    x = right - ix * sx if team == RED else left + ix * sx
                    spots.append((x, top + iy * sy))
            out.append(np.array(spots))
        return out

    # ------------------------------------------------------------------ sensors
    def dist2(self, i: int, x: float, y: float) -> float:
        dx, dy = float(self.pos[i, 0]) - x, float(self.pos[i, 1]) - y
        return dx * dx + dy * dy

    def ball_dist2(self, i: int) -> float:
        if self._bd2 is not None:
            return self._bd2[i]
        return self.dist2(i, float(self.ball[0]), float(self.ball[1]))

    def kickable(self, i: int) -> bool:
        return self.ball_dist2(i) < self.params.kick_range**2

    def at_target(self, i: int) -> bool:
        return self.dist2(i, float(self.target[i, 0]), float(self.target[i, 1])) < self._target_range2

    def in_home_region(self, i: int) -> bool:
        return self.pitch.in_region(int(self.home[i]), self.pos[i, 0], self.pos[i, 1], not self.is_keeper[i])

    def in_control(self, team: int) -> bool:
        return self.controlling[team] >= 0

    def opponents(self, team: int) -> range:
        o = 1 - team
        return range(o * TEAM_SIZE, (o + 1) * TEAM_SIZE)

    def members(self, team: int) -> range:
        return range(team * TEAM_SIZE, (team + 1) * TEAM_SIZE)

    def opp_goal_x(self, team: int) -> float:
        return self.pitch.right if team == RED else self.pitch.left

    def is_closest_team_member(self, i: int) -> bool:
        return self.closest[team_of(i)] == i

    def is_closest_on_pitch(self, i: int) -> bool:
        d = self.ball_dist2(i)
        return all(self.ball_dist2(j) > d for j in range(N_PLAYERS) if j != i)

    def threatened(self, i: int) -> bool:
        """An opponent in front of the player within the comfort zone."""
        hx, hy = float(self.heading[i, 0]), float(self.heading[i, 1])
        px, py = float(self.pos[i, 0]), float(self.pos[i, 1])
        cz = self.params.comfort_zone**2
        for o in self.opponents(team_of(i)):
            dx, dy = float(self.pos[o, 0]) - px, float(self.pos[o, 1]) - py
            if dx * hx + dy * hy > 0 and dx * dx + dy * dy < cz:
                return True
        return False

    def opponent_within(self, i: int, radius: float) -> bool:
        px, py = float(self.pos[i, 0]), float(self.pos[i, 1])
        return any(self.dist2(o, px, py) < radius * radius for o in self.opponents(team_of(i)))

    def in_hot_region(self, i: int) -> bool:
        """The book's InHotRegion compares the y distance to the opponents' goal centre with a
        third of the pitch length (``hot_region_y``: true everywhere); else the x distance."""
        pt = self.pitch
        if self.params.hot_region_y:
            return abs(float(self.pos[i, 1]) - pt.center[1]) < pt.width / 3.0
        return abs(float(self.pos[i, 0]) - self.opp_goal_x(team_of(i))) < pt.width / 3.0

    def ahead_of_attacker(self, i: int) -> bool:
        t = team_of(i)
        c = self.controlling[t]
        if c < 0:
            return False
        gx = self.opp_goal_x(t)
        return abs(float(self.pos[i, 0]) - gx) < abs(float(self.pos[c, 0]) - gx)

    def rear_interpose_target(self, team: int) -> tuple[float, float]:
        """The point on the home goal line that follows the ball's height.  The book
        (``keeper_window_y``): y = pitch centre y − goal width/2 + ball y × goal width / pitch
        height with the ball's y from the window's top edge; else from the pitch's, clamped."""
        p, pt = self.params, self.pitch
        by = float(self.ball[1])
        if p.keeper_window_y:
            return self._goal_x[team], pt.center[1] - p.goal_width / 2 + by * p.goal_width / pt.height
        frac = min(max((by - pt.top) / pt.height, 0.0), 1.0)
        return self._goal_x[team], pt.goal_top + frac * p.goal_width

    def decision_state(self, i: int, msg: int) -> int:
        """The RL player's seven sensors (:mod:`.decision`) for field player ``i`` and ``msg``."""
        t = team_of(i)
        return dp.encode_state((
            self.state[i] == SUPPORT_ATTACKER, self.receiver[t] < 0, self.kickable(i),
            msg == MSG_RECEIVE_BALL, msg == MSG_SUPPORT_ATTACKER, msg == MSG_WAIT, msg == MSG_PASS_TO_ME,
        ))  # fmt: skip

    # ------------------------------------------------------------------ team reasoning
    def pass_safe_from_all(self, team: int, fx: float, fy: float, tx: float, ty: float,
                           receiver: int, force: float) -> bool:  # fmt: skip
        p = self.params
        return bool(kn.pass_safe_all(fx, fy, tx, ty, self.pos, self.max_speed, (1 - team) * TEAM_SIZE, receiver, force,
                                     p.ball_mass, p.friction, self._reach0))  # fmt: skip

    def can_shoot(self, team: int, fx: float, fy: float, force: float) -> tuple[bool, tuple[float, float]]:
        """Try ``shot_attempts`` random targets across the opponents' goal mouth (all drawn
        first); the first one the ball reaches and no opponent can intercept wins."""
        p = self.params
        gx = self.opp_goal_x(team)
        lo, hi = self._shot_span
        draws = self.rng.random(p.shot_attempts)
        ok, ty = kn.can_shoot(fx, fy, force, self.pos, self.max_speed, (1 - team) * TEAM_SIZE, gx, lo, hi, draws,
                              p.ball_mass, p.friction, self._reach0)  # fmt: skip
        return bool(ok), (gx, float(ty))

    def find_pass(self, passer: int, force: float, min_distance: float) -> tuple[int, tuple[float, float]] | None:
        """The safe pass to a team-mate farther than ``min_distance`` that ends farthest upfield
        (:func:`.kernels.find_pass`)."""
        p = self.params
        r, x, y = kn.find_pass(passer, float(self.ball[0]), float(self.ball[1]), self.pos, self.max_speed, force,
                               min_distance, self.opp_goal_x(team_of(passer)), self._pitch_bounds, p.ball_mass,
                               p.friction, self._reach0, p.pass_intercept_scale)  # fmt: skip
        return None if r < 0 else (int(r), (float(x), float(y)))

    def compute_support_spot(self, team: int) -> None:
        """Score the 30 spots: 1 + 2 if a pass from the controlling player is safe + 1 if a shot
        from there is possible + 2 × closeness to 200 px from the controlling player (the book,
        ``spot_distance_needs_supporter``: only when the team has a supporting player)."""
        p = self.params
        c = self.controlling[team]
        cx, cy = (float(self.pos[c, 0]), float(self.pos[c, 1])) if c >= 0 else (float(self.ball[0]),
                                                                                  float(self.ball[1]))  # fmt: skip
        use_distance = self.supporting[team] >= 0 if p.spot_distance_needs_supporter else c >= 0
        spots = self._spots[team]
        lo, hi = self._shot_span
        draws = self.rng.random(spots.shape[0] * p.shot_attempts)
        k = kn.best_support_spot(spots, cx, cy, use_distance, self.pos, self.max_speed, (1 - team) * TEAM_SIZE,
                                 self.opp_goal_x(team), lo, hi, draws.reshape(spots.shape[0], p.shot_attempts),
                                 p.max_passing_force, p.max_shooting_force, p.ball_mass, p.friction, self._reach0,
                                 p.spot_pass_safe_score, p.spot_can_shoot_score, p.spot_distance_score,
                                 p.spot_optimal_distance)  # fmt: skip
        self.support_spot[team] = spots[k]
        self.has_spot[team] = True
        self.spot_next_tick[team] = self.tick_count + int(round(p.support_update_seconds * TICKS_PER_SECOND))

    def get_support_spot(self, team: int) -> np.ndarray:
        if not self.has_spot[team]:
            self.compute_support_spot(team)
        return self.support_spot[team]

    def best_supporting_attacker(self, team: int) -> int:
        sx, sy = (float(v) for v in self.get_support_spot(team))
        best, best_d = -1, math.inf
        for m in self.members(team):
            if ROLES[m % TEAM_SIZE] == ATTACKER and m != self.controlling[team]:
                d = self.dist2(m, sx, sy)
                if d < best_d:
                    best, best_d = m, d
        return best

    def find_support(self, i: int) -> None:
        t = team_of(i)
        best = self.best_supporting_attacker(t)
        if best < 0 or best == self.supporting[t]:
            return
        if self.supporting[t] >= 0:
            self.send(self.supporting[t], MSG_GO_HOME, None)
        self.supporting[t] = best
        self.send(best, MSG_SUPPORT_ATTACKER, None)

    def request_pass(self, i: int) -> None:
        if self.rng.random() > self.params.request_pass_chance:
            return
        t = team_of(i)
        c = self.controlling[t]
        if c < 0 or c == i:
            return
        if self.pass_safe_from_all(t, float(self.pos[c, 0]), float(self.pos[c, 1]), float(self.pos[i, 0]),
                                   float(self.pos[i, 1]), i, self.params.max_passing_force):  # fmt: skip
            self.send(c, MSG_PASS_TO_ME, i)

    def set_controlling(self, i: int) -> None:
        t = team_of(i)
        self.controlling[t] = i
        self.controlling[1 - t] = -1

    # ------------------------------------------------------------------ ball actions
    def kick(self, dx: float, dy: float, force: float, kind: int, kicker: int) -> None:
        """Kick the ball toward (dx, dy) with ``force``; counted as a ``kind`` kick of ``kicker``."""
        self.ball_vel[0], self.ball_vel[1] = ph.kick_velocity(dx, dy, force, self.params.ball_mass)
        self.kicks[team_of(kicker), kind] += 1
        self.last_kicker = kicker
        self.ticks_since_kick = 0

    def noisy(self, tx: float, ty: float) -> tuple[float, float]:
        u = 2.0 * self.rng.random() - 1.0
        return ph.noisy_target(float(self.ball[0]), float(self.ball[1]), tx, ty, self.params.kicking_accuracy, u)

    def track_ball(self, i: int) -> None:
        """Turn toward the ball by at most the max turn rate."""
        kn.track_ball(self.heading, self.pos, self.ball, i, self._cos_turn, self._sin_turn)

    def stop(self, i: int) -> None:
        self.vel[i] = 0.0

    # ------------------------------------------------------------------ messages
    def send(self, receiver: int, msg: int, extra: Any) -> None:
        """Queue a message; it is delivered at the sender's next :meth:`flush` (or the tick's end)."""
        if len(self.queue) >= QUEUE_CAPACITY:
            self.dropped_messages += 1
            return
        self.queue.append((receiver, msg, extra))

    def flush(self) -> None:
        """With ``immediate_messages`` (the book), deliver what the step just done sent; inside a
        handler, messages wait until that handler is done."""
        if self.params.immediate_messages and not self._delivering:
            self.deliver()

    def deliver(self) -> None:
        """Deliver queued messages (those sent while handling them too), at most
        ``MAX_MESSAGES_PER_TICK`` before the rest wait for the next call."""
        n = 0
        self._delivering = True
        while self.queue and n < MAX_MESSAGES_PER_TICK:
            receiver, msg, extra = self.queue.popleft()
            n += 1
            if self.is_keeper[receiver]:
                self._keeper_message(receiver, msg)
            else:
                self._field_message(receiver, msg, extra)
        self._delivering = False

    def _field_message(self, i: int, msg: int, extra: Any) -> None:
        if msg == MSG_GO_HOME:  # an environment rule, never a decision
            t = team_of(i)
            self.home[i] = HOME_REGIONS[(t, DEFENDING)][i % TEAM_SIZE]
            self.change_state(i, RETURN_HOME)
            return
        if not self.game_on:  # no decisions before the kick-off: everybody goes home
            return
        handler = self.handlers[i]
        if handler == EXTERNAL:
            self.external(i, msg, extra)
            return
        if handler is None:
            self.scripted_message(i, msg, extra)
            return
        state = self.decision_state(i, msg)
        if isinstance(handler, dp.TablePolicy):
            mask = handler.choose(state, self.rng)
            if mask == dp.SCRIPTED:
                self.scripted_message(i, msg, extra)
                return
        else:
            mask = handler(state, self, i)  # type: ignore[operator]
        self.apply_action(i, msg, extra, self.components(handler, mask))

    def components(self, handler: Handler, mask: int) -> int:
        """The components of a handler's answer: a 128-action number is read with the act
        semantics (:func:`.decision.act_components`); four-action masks are components already."""
        if isinstance(handler, dp.TablePolicy) and handler.actions != dp.N_ACTIONS:
            return int(mask)
        return dp.act_components(mask, self.params.act_semantics)

    def scripted_message(self, i: int, msg: int, extra: Any) -> None:
        """Buckland's GlobalPlayerState::OnMessage (GoHome aside)."""
        t = team_of(i)
        if msg == MSG_RECEIVE_BALL:
            self.target[i] = extra
            self.change_state(i, RECEIVE_BALL)
        elif msg == MSG_SUPPORT_ATTACKER:
            if self.state[i] != SUPPORT_ATTACKER:
                self.target[i] = self.get_support_spot(t)
                self.change_state(i, SUPPORT_ATTACKER)
        elif msg == MSG_WAIT:
            self.change_state(i, WAIT)
        elif msg == MSG_PASS_TO_ME:
            if self.receiver[t] >= 0 or not self.kickable(i):
                return
            r = int(extra)
            rx, ry = float(self.pos[r, 0]), float(self.pos[r, 1])
            self.kick(rx - float(self.ball[0]), ry - float(self.ball[1]), self.params.max_passing_force,
                      KICK_REQUESTED_PASS, i)  # fmt: skip
            self.receive_now(r, (rx, ry))
            self.change_state(i, WAIT)
            self.find_support(i)

    def receive_now(self, r: int, target: tuple[float, float]) -> None:
        """Deliver ReceiveBall to field player ``r`` at once, inside a handler (the book's
        dispatcher does: the receiver is the controlling player before the passer looks for
        support).  Its handler only changes states, so nothing is sent from here."""
        handler = self.handlers[r]
        if handler == EXTERNAL:
            self.external(r, MSG_RECEIVE_BALL, target)
            return
        mask = dp.SCRIPTED
        if isinstance(handler, dp.TablePolicy):
            mask = handler.choose(self.decision_state(r, MSG_RECEIVE_BALL), self.rng)
        elif handler is not None:
            mask = handler(self.decision_state(r, MSG_RECEIVE_BALL), self, r)  # type: ignore[operator]
        if mask == dp.SCRIPTED:
            self.target[r] = target
            self.change_state(r, RECEIVE_BALL)
        else:
            self.apply_action(r, MSG_RECEIVE_BALL, target, self.components(handler, mask))

    def external(self, i: int, msg: int, extra: Any) -> None:
        """An external decision, as soon as its message is delivered.  The k-th of the tick is
        answered with the k-th answer :meth:`decide` gave; the first one without an answer
        waits in :attr:`pending` with the state sensed now (the rest of the tick is played out
        and replayed once it is answered)."""
        k = self._ext_k
        self._ext_k += 1
        if k < len(self._answers):
            self.apply_action(i, msg, extra, self._answers[k])
        elif k >= ANSWER_CAPACITY:
            self.dropped_messages += 1
        elif not self.pending:
            self.pending.append((i, msg, extra, self.decision_state(i, msg)))

    def first_decision(self) -> tuple[int, int, int] | None:
        """(player, message, state) of the pending decision, or None."""
        if not self.pending:
            return None
        i, msg, _, state = self.pending[0]
        return i, msg, state

    def decide(self, mask: int) -> tuple[int, int, int]:
        """Answer the pending decision with a 7-bit ``mask``: the tick is played again from its
        start with the answers so far, each applied when its message is delivered (the book's
        handlers act at once), up to the next unanswered decision or the tick's end.  Returns
        (player, message, state) of the decision answered."""
        if not self.pending:
            raise RuntimeError("no decision is pending")
        i, msg, _, state = self.pending[0]
        answers = [*self._answers, int(mask)]
        self._restore_tick_start()
        self._answers = answers
        self._tick_body()
        return i, msg, state
    def apply_action(self, i: int, msg: int, extra: Any, mask: int) -> None:
        """Carry out the components of ``mask`` in the thesis's order (Appendix B ``act``).

        ``act_semantics="fuzzyrl"``: invalid components do nothing, a switch to the current
        state does nothing, passing needs the ball kickable.  ``"thesis"``: the listing's
        ``if (v[i++]) player->GetFSM()->ChangeState(...)`` exits and re-enters a state the
        player is already in, and the pass is guarded only by
        ``if (telegram.Msg == Msg_PassToMe)``."""
        t = team_of(i)
        thesis = self.params.thesis_act
        if mask & dp.A_RECEIVE and (thesis or self.state[i] != RECEIVE_BALL):
            self.change_state(i, RECEIVE_BALL)
        if mask & dp.A_STEER_SPOT:
            self.target[i] = self.get_support_spot(t)
        if mask & dp.A_SUPPORT and (thesis or self.state[i] != SUPPORT_ATTACKER):
            self.change_state(i, SUPPORT_ATTACKER)
        if mask & dp.A_WAIT and (thesis or self.state[i] != WAIT):
            self.change_state(i, WAIT)
        if mask & dp.A_FIND_SUPPORT:
            self.find_support(i)
        if mask & dp.A_PASS and msg == MSG_PASS_TO_ME and (thesis or self.kickable(i)):
            r = int(extra)
            rx, ry = float(self.pos[r, 0]), float(self.pos[r, 1])
            self.kick(rx - float(self.ball[0]), ry - float(self.ball[1]), self.params.max_passing_force,
                      KICK_REQUESTED_PASS, i)  # fmt: skip
            self.send(r, MSG_RECEIVE_BALL, (rx, ry))
        if mask & dp.A_GO_RECEIVE and msg == MSG_RECEIVE_BALL:
            self.target[i] = extra

    def _keeper_message(self, k: int, msg: int) -> None:
        if msg == MSG_GO_HOME:
            self.home[k] = HOME_REGIONS[(team_of(k), DEFENDING)][0]
            self.change_state(k, KEEPER_RETURN_HOME)
        elif msg == MSG_RECEIVE_BALL and self.game_on:
            self.change_state(k, INTERCEPT_BALL)

    # ------------------------------------------------------------------ state machines
    def change_state(self, i: int, new: int) -> None:
        """Exit the current state and enter ``new`` (the book's ChangeState: also when ``new`` is
        the current state)."""
        self._exit(i, int(self.state[i]))
        self.state[i] = new
        self._enter(i, new)

    def _exit(self, i: int, s: int) -> None:
        t = team_of(i)
        if s in (RETURN_HOME, KEEPER_RETURN_HOME):
            self.steer[i] &= ~ph.ARRIVE
        elif s == CHASE_BALL:
            self.steer[i] &= ~ph.SEEK
        elif s == RECEIVE_BALL:
            self.steer[i] &= ~(ph.ARRIVE | ph.PURSUIT)
            if self.receiver[t] == i:
                self.receiver[t] = -1
        elif s == SUPPORT_ATTACKER:
            self.steer[i] &= ~ph.ARRIVE
            if self.supporting[t] == i:
                self.supporting[t] = -1
        elif s == TEND_GOAL:
            self.steer[i] &= ~ph.INTERPOSE
        elif s == INTERCEPT_BALL:
            self.steer[i] &= ~ph.PURSUIT

    def _enter(self, i: int, s: int) -> None:
        t = team_of(i)
        p = self.params
        if s == WAIT:
            if not self.game_on:
                self.target[i] = self.pitch.region_center(int(self.home[i]))
        elif s == RETURN_HOME:
            self.steer[i] |= ph.ARRIVE
            if not self.pitch.in_region(int(self.home[i]), self.target[i, 0], self.target[i, 1], True):
                self.target[i] = self.pitch.region_center(int(self.home[i]))
        elif s == CHASE_BALL:
            self.steer[i] = (self.steer[i] | ph.SEEK) & ~ph.ARRIVE
        elif s == KICK_BALL:
            self.set_controlling(i)
            if self.tick_count < self.next_kick[i]:
                self.change_state(i, CHASE_BALL)
            else:
                self.next_kick[i] = self.tick_count + p.kick_interval_ticks
        elif s == DRIBBLE:
            self.set_controlling(i)
        elif s == RECEIVE_BALL:
            self.receiver[t] = i
            self.set_controlling(i)
            hot = self.in_hot_region(i) or self.rng.random() < p.arrive_receive_chance
            if hot and not self.opponent_within(i, p.pass_threat_radius):
                self.steer[i] |= ph.ARRIVE
            else:
                self.steer[i] |= ph.PURSUIT
        elif s == SUPPORT_ATTACKER:
            self.steer[i] |= ph.ARRIVE
            self.target[i] = self.get_support_spot(t)
        elif s == TEND_GOAL:
            self.steer[i] |= ph.INTERPOSE
            self.target[i] = self.rear_interpose_target(t)
        elif s == KEEPER_RETURN_HOME:
            self.steer[i] |= ph.ARRIVE
        elif s == INTERCEPT_BALL:
            self.steer[i] |= ph.PURSUIT
        elif s == PUT_BALL_BACK:
            self.set_controlling(i)
            self.keeper_hold_since = self.tick_count
            for m in self.field_players:
                self.send(m, MSG_GO_HOME, None)

    def _may_chase(self, i: int) -> bool:
        return (self.game_on and self.is_closest_team_member(i) and self.receiver[team_of(i)] < 0
                and not self.keeper_has_ball)  # fmt: skip

    def _field_execute(self, i: int) -> None:
        p = self.params
        t = team_of(i)
        ctrl = self.controlling[t] == i
        self.max_speed[i] = (p.max_speed_with_ball if ctrl and self.ball_dist2(i) < p.ball_within_receiving_range**2
                             else p.max_speed_without_ball)  # fmt: skip
        s = int(self.state[i])
        if s == WAIT:
            if not self.at_target(i):
                self.steer[i] |= ph.ARRIVE
                if not p.wait_chases_off_spot:  # the book: back to the spot before anything else
                    return
            else:
                self.steer[i] &= ~ph.ARRIVE
                self._face_ball[i] = True  # stop and track the ball, batched before the motion
                if self.in_control(t) and not ctrl and self.ahead_of_attacker(i):
                    self.request_pass(i)
                    self.flush()
                    return
            if self._may_chase(i):
                self.change_state(i, CHASE_BALL)
        elif s == RETURN_HOME:
            if self._may_chase(i):
                self.change_state(i, CHASE_BALL)
            elif self.game_on and self.in_home_region(i):
                self.target[i] = self.pos[i]
                self.change_state(i, WAIT)
            elif not self.game_on and self.at_target(i):
                self.change_state(i, WAIT)
        elif s == CHASE_BALL:
            if self.kickable(i):
                self.change_state(i, KICK_BALL)
            elif self.is_closest_team_member(i):
                self.target[i] = self.ball
            else:
                self.change_state(i, RETURN_HOME)
        elif s == KICK_BALL:
            self._kick_ball(i)
        elif s == DRIBBLE:
            self._dribble(i)
        elif s == RECEIVE_BALL:
            ball_at_rest = self.ball_vel[0] == 0.0 and self.ball_vel[1] == 0.0
            if self.ball_dist2(i) < p.ball_within_receiving_range**2 or not self.in_control(t) or ball_at_rest:
                self.change_state(i, CHASE_BALL)
                return
            if self.steer[i] & ph.PURSUIT:
                self.target[i] = self.ball
            if self.at_target(i):
                self.steer[i] &= ~(ph.ARRIVE | ph.PURSUIT)
                self._face_ball[i] = True
        elif s == SUPPORT_ATTACKER:
            if not self.in_control(t):
                self.change_state(i, RETURN_HOME)
                return
            spot = self.get_support_spot(t)
            if spot[0] != self.target[i, 0] or spot[1] != self.target[i, 1]:
                self.target[i] = spot
                self.steer[i] |= ph.ARRIVE
            if self.can_shoot(t, float(self.pos[i, 0]), float(self.pos[i, 1]), p.max_shooting_force)[0]:
                self.request_pass(i)
                self.flush()
            if self.at_target(i):
                self.steer[i] &= ~ph.ARRIVE
                self.track_ball(i)
                self.stop(i)
                if not self.threatened(i):
                    self.request_pass(i)
                    self.flush()

    def _kick_ball(self, i: int) -> None:
        p = self.params
        t = team_of(i)
        bx, by = float(self.ball[0]), float(self.ball[1])
        dx, dy = bx - float(self.pos[i, 0]), by - float(self.pos[i, 1])
        n = math.sqrt(dx * dx + dy * dy)
        dot = (float(self.heading[i, 0]) * dx + float(self.heading[i, 1]) * dy) / n if n > 0 else 1.0
        if self.receiver[t] >= 0 or self.keeper_has_ball or dot < 0 or not self.kickable(i):
            self.change_state(i, CHASE_BALL)
            return
        power = p.max_shooting_force * dot
        ok, target = self.can_shoot(t, bx, by, power)
        pot = not ok and self.rng.random() < p.pot_shot_chance
        if ok or pot:
            tx, ty = self.noisy(*target)
            self.kick(tx - bx, ty - by, power, KICK_POT_SHOT if pot else KICK_SHOT, i)
            self.change_state(i, WAIT)
            self.find_support(i)
            self.flush()
            return
        power = p.max_passing_force * dot
        if self.threatened(i):
            found = self.find_pass(i, power, p.min_pass_distance)
            if found is not None:
                r, (tx, ty) = found
                tx, ty = self.noisy(tx, ty)
                self.kick(tx - bx, ty - by, power, KICK_PASS, i)
                self.send(r, MSG_RECEIVE_BALL, (tx, ty))
                self.flush()
                self.change_state(i, WAIT)
                self.find_support(i)
                self.flush()
                return
        self.find_support(i)
        self.flush()
        self.change_state(i, DRIBBLE)

    def _dribble(self, i: int) -> None:
        p = self.params
        t = team_of(i)
        if not self.kickable(i) or self.keeper_has_ball:  # ours: never kick the ball out of a keeper's hands
            self.change_state(i, CHASE_BALL)
            return
        fx = 1.0 if t == RED else -1.0
        hx, hy = float(self.heading[i, 0]), float(self.heading[i, 1])
        if fx * hx < 0:  # facing the own goal: turn by π/4 toward upfield and tap the ball
            a = math.pi / 4 if hx * 0.0 - hy * fx >= 0 else -math.pi / 4
            c, s = math.cos(a), math.sin(a)
            self.kick(c * hx - s * hy, s * hx + c * hy, p.turn_dribble_force, KICK_DRIBBLE, i)
        else:
            self.kick(fx, 0.0, p.max_dribble_force, KICK_DRIBBLE, i)
        self.change_state(i, CHASE_BALL)

    def _trap(self, k: int) -> None:
        self.ball_vel[:] = 0.0
        self.keeper_has_ball = True
        self.change_state(k, PUT_BALL_BACK)
        self.flush()

    def _keeper_execute(self, k: int) -> None:
        p = self.params
        t = team_of(k)
        s = int(self.state[k])
        keeper_range2 = p.keeper_in_ball_range**2
        if s == TEND_GOAL:
            self.target[k] = self.rear_interpose_target(t)
            gx, gy = self.pitch.goal_center(t)
            bx, by = float(self.ball[0]), float(self.ball[1])
            threat = not self.in_control(t) if p.keeper_intercepts_unless_in_control else self.in_control(1 - t)
            if self.ball_dist2(k) < keeper_range2 and self.game_on:
                self._trap(k)
            elif threat and (bx - gx) ** 2 + (by - gy) ** 2 <= p.keeper_intercept_range**2:
                self.change_state(k, INTERCEPT_BALL)
            elif self._too_far_from_goal(k) and self.in_control(t):
                self.change_state(k, KEEPER_RETURN_HOME)
        elif s == KEEPER_RETURN_HOME:
            self.target[k] = self.pitch.region_center(int(self.home[k]))
            if self.in_home_region(k) or not self.in_control(t):
                self.change_state(k, TEND_GOAL)
        elif s == INTERCEPT_BALL:
            if self._too_far_from_goal(k) and not self.is_closest_on_pitch(k):
                self.change_state(k, KEEPER_RETURN_HOME)
            elif self.ball_dist2(k) < keeper_range2 and self.game_on:
                self._trap(k)
        elif s == PUT_BALL_BACK:
            self.stop(k)
            found = self.find_pass(k, p.max_passing_force, p.keeper_min_pass_distance)
            bx, by = float(self.ball[0]), float(self.ball[1])
            if found is not None:
                r, (tx, ty) = found
                self.kick(tx - bx, ty - by, p.max_passing_force, KICK_KEEPER_PASS, k)
                self.keeper_has_ball = False
                self.send(r, MSG_RECEIVE_BALL, (tx, ty))
                self.flush()
                self.change_state(k, TEND_GOAL)
            elif self.tick_count - self.keeper_hold_since > p.keeper_max_hold_seconds * TICKS_PER_SECOND:
                gx = self.opp_goal_x(t)
                self.kick(gx - bx, self.pitch.center[1] - by, p.max_passing_force, KICK_KEEPER_CLEAR, k)
                self.keeper_has_ball = False
                self.change_state(k, TEND_GOAL)

    def _too_far_from_goal(self, k: int) -> bool:
        tx, ty = self.rear_interpose_target(team_of(k))
        return self.dist2(k, tx, ty) > self.params.keeper_intercept_range**2

    # ------------------------------------------------------------------ teams
    def change_team_state(self, t: int, new: int) -> None:
        old = int(self.team_state[t])
        if old == ATTACKING:
            self.supporting[t] = -1
        elif old == PREPARE_FOR_KICK_OFF:
            self.game_on = True
        self.team_state[t] = new
        if new in (ATTACKING, DEFENDING):
            regions = HOME_REGIONS[(t, new)]
            for m in self.members(t):
                self.home[m] = regions[m % TEAM_SIZE]
                if not self.is_keeper[m] and self.state[m] in (WAIT, RETURN_HOME):
                    self.target[m] = self.pitch.region_center(int(self.home[m]))
        else:
            self.controlling[t] = self.supporting[t] = self.receiver[t] = -1
            for m in self.members(t):
                if not self.is_keeper[m]:
                    self.send(m, MSG_GO_HOME, None)

    def all_home(self, t: int) -> bool:
        return all(self.in_home_region(m) for m in self.members(t))

    def _team_execute(self, t: int) -> None:
        s = self.team_state[t]
        if s == ATTACKING:
            if not self.in_control(t):
                self.change_team_state(t, DEFENDING)
            elif not self.has_spot[t] or self.tick_count >= self.spot_next_tick[t]:
                self.compute_support_spot(t)
        elif s == DEFENDING:
            if self.in_control(t):
                self.change_team_state(t, ATTACKING)
        elif self.all_home(t) and self.all_home(1 - t):
            self.change_team_state(t, DEFENDING)
        elif (self.tick_count - self.kickoff_since) % KICKOFF_RESEND_TICKS == KICKOFF_RESEND_TICKS - 1:
            for m in self.members(t):  # watchdog: whoever is still not on the way home is sent again
                if self.state[m] not in (RETURN_HOME, WAIT, KEEPER_RETURN_HOME, TEND_GOAL):
                    self.send(m, MSG_GO_HOME, None)
            self.flush()

    def _loose_ball(self) -> bool:
        """The loose-ball rule (ours): after ``loose_ball_seconds`` of open play with the ball at
        rest or nobody going for it, neither team is in control, the keepers stop counting as
        closest to it and separation is off, until it moves with someone after it."""
        at_rest = self.ball_vel[0] == 0.0 and self.ball_vel[1] == 0.0
        left_alone = not any(int(s) in GOING_FOR_BALL for s in self.state)
        if self.game_on and not self.keeper_has_ball and (at_rest or left_alone):
            self.rest_ticks += 1
        else:
            self.rest_ticks = 0
        loose = self.rest_ticks >= self.params.loose_ball_ticks
        if loose:
            self.loose_balls += self.rest_ticks == self.params.loose_ball_ticks
            self.controlling = [-1, -1]
        return loose

    def _closest_players(self, loose: bool) -> None:
        """Each team's player closest to the ball; caches the ball distances for this tick's
        states (positions and the ball do not move until the players' motion)."""
        with_keepers = self.params.keeper_counts_as_closest and not loose
        a, b = kn.ball_distances(self.pos, self.ball, self._bd2_array, with_keepers)
        self.closest = [int(a), int(b)]
        self._bd2 = self._bd2_array.tolist()

    # ------------------------------------------------------------------ the tick
    def goal_scored(self, scorer: int) -> None:
        """Count the goal, put the ball on the centre spot and send both teams home."""
        self.score[scorer] += 1
        self.goals_by[scorer, scorer_role(self.last_kicker, scorer)] += 1
        self.kickoff_since = self.tick_count
        self.ticks_since_kick = 0
        self.ball[:] = self.pitch.center
        self.ball_vel[:] = 0.0
        self.game_on = False
        self.keeper_has_ball = False
        for k in (0, TEAM_SIZE):  # ours: a keeper busy with the ball goes back to tending his goal
            if self.state[k] in (PUT_BALL_BACK, INTERCEPT_BALL):
                self.change_state(k, TEND_GOAL)
        for t in (RED, BLUE):
            self.change_team_state(t, PREPARE_FOR_KICK_OFF)
            self.flush()

    def tick(self) -> int:
        """One tick; returns the scoring team (0 red, 1 blue) or −1.  Refused while a decision
        is pending."""
        if self.pending:
            raise RuntimeError("answer the pending decision (decide) before the next tick")
        self._answers = []
        if self._has_external:
            self._tick_start = self.get_state()
            self._tick_start_rng = dict(self.rng.bit_generator.state)
        return self._tick_body()

    def _restore_tick_start(self) -> None:
        if self._tick_start is None:
            raise RuntimeError("the start of this tick was not kept (a match without external handlers)")
        start, rng = self._tick_start, self._tick_start_rng
        self.set_state(start, trusted=True)
        self._tick_start, self._tick_start_rng = start, rng
        self.rng.bit_generator.state = rng

    def _tick_body(self) -> int:
        self._ext_k = 0
        pt = self.pitch
        scored = ph.ball_step(self.ball, self.ball_vel, pt, self.params)
        if scored >= 0:
            self.goal_scored(scored)
        elif not self.game_on:  # the ball waits on the centre spot for the kick-off
            self.ball[:] = pt.center
            self.ball_vel[:] = 0.0
        loose = self._loose_ball()
        self._closest_players(loose)
        for t, keeper, field in self._team_order:
            self._team_execute(t)
            self._keeper_execute(keeper)
            for i in field:
                self._field_execute(i)
        separating = self._no_separation if loose else self._separating
        kn.motion_phase(self.steer, self.pos, self.vel, self.heading, self.target, self.max_speed, separating,
                        self.is_keeper, self._bounds, self.ball, self.ball_vel, self._face_ball,
                        self._motion_constants, self._force)  # fmt: skip
        self._bd2 = None
        self.tick_count += 1
        self.deliver()
        if self.game_on:
            self.ticks_since_kick += 1
            self.stalls += self.ticks_since_kick == STALL_TICKS
            self.longest_without_kick = max(self.longest_without_kick, self.ticks_since_kick)
        return scored

    def run_until(self, max_ticks: int, stop_on_goal: bool = True) -> tuple[int, int]:
        """Play up to ``max_ticks`` ticks; stop after a tick that scores (if ``stop_on_goal``) or
        leaves a decision pending.  Returns (ticks played, scorer of the last tick or −1)."""
        n, scored = 0, -1
        while n < max_ticks and not self.pending:
            scored = self.tick()
            n += 1
            if scored >= 0 and stop_on_goal:
                break
        return n, scored

    def run(self, ticks: int) -> list[int]:
        """Run ``ticks`` ticks (no external handlers); return the scorers of the goals."""
        goals = []
        for _ in range(ticks):
            s = self.tick()
            if s >= 0:
                goals.append(s)
        return goals

    # ------------------------------------------------------------------ checkpoints
    ARRAYS = ("pos", "vel", "heading", "target", "max_speed", "steer", "state", "home", "next_kick", "ball",
              "ball_vel", "team_state", "support_spot", "kicks", "goals_by")  # fmt: skip
    INT_ARRAYS = ("steer", "state", "home", "team_state", "kicks", "goals_by")
    LISTS = ("controlling", "supporting", "receiver", "closest", "has_spot", "spot_next_tick", "score")
    SCALARS = ("tick_count", "keeper_hold_since", "kickoff_since", "rest_ticks", "last_kicker", "ticks_since_kick",
               "longest_without_kick", "stalls", "loose_balls", "dropped_messages")  # fmt: skip

    def get_state(self) -> dict[str, Any]:
        """The match as a JSON-ready dict (the generator is the env's, saved by the env)."""
        out: dict[str, Any] = {k: getattr(self, k).tolist() for k in self.ARRAYS}
        out.update({k: [int(v) for v in getattr(self, k)] for k in self.LISTS})
        out.update({k: int(getattr(self, k)) for k in self.SCALARS})
        out["game_on"], out["keeper_has_ball"] = bool(self.game_on), bool(self.keeper_has_ball)
        out["queue"] = [list(q) for q in self.queue]
        out["pending"] = [list(q) for q in self.pending]
        if self.pending and self._tick_start is not None:  # what decide() replays from
            out["tick_start"] = {**self._tick_start, "rng": self._tick_start_rng}
            out["answers"] = list(self._answers)
        return out

    def set_state(self, d: dict[str, Any], *, trusted: bool = False) -> None:
        """Restore :meth:`get_state`; counters missing from older saves start at 0.  Every entry
        is checked first (:func:`~fuzzyrl.envs.state_checks.check_match_state`: a SaveFileError
        naming it), unless ``trusted`` (a state this match wrote itself)."""
        if not trusted:
            from fuzzyrl.envs.state_checks import check_match_state

            d = check_match_state(d, self.params, self.handlers, "SoccerGame state")
        for k in self.ARRAYS:
            if k in d:
                dtype = np.int64 if k in self.INT_ARRAYS else np.float64
                setattr(self, k, np.array(d[k], dtype=dtype))
        for k in self.LISTS:
            setattr(self, k, [bool(v) if k == "has_spot" else int(v) for v in d[k]])
        for k in self.SCALARS:
            setattr(self, k, int(d.get(k, -1 if k == "last_kicker" else 0)))
        self.game_on, self.keeper_has_ball = bool(d["game_on"]), bool(d["keeper_has_ball"])
        self._bd2 = None

        def extra(e: Any) -> Any:
            return tuple(e) if isinstance(e, list) else e

        self.queue = deque((int(r), int(m), extra(e)) for r, m, e in d["queue"])
        self.pending = deque((int(q[0]), int(q[1]), extra(q[2]), int(q[3])) for q in d["pending"][:1])
        start = d.get("tick_start")
        self._tick_start = None if start is None else {k: v for k, v in start.items() if k != "rng"}
        self._tick_start_rng = None if start is None else start["rng"]
        self._answers = [int(a) for a in d.get("answers", [])]

    # ------------------------------------------------------------------ counts
    def counts(self) -> dict[str, Any]:
        """The match's counters by name (the dict :func:`~fuzzyrl.envs.soccer.simulate` returns)."""
        return match_counts(self.score, self.tick_count, self.kicks, self.goals_by, self.stalls,
                            self.longest_without_kick, self.loose_balls)  # fmt: skip


def match_counts(score: Sequence[int], ticks: int, kicks: np.ndarray, goals_by: np.ndarray, stalls: int,
                 longest_without_kick: int, loose_balls: int) -> dict[str, Any]:  # fmt: skip
    """Goals, ticks, scorer roles, kicks by kind and stalls of a match, JSON-ready."""
    k, g = np.asarray(kicks), np.asarray(goals_by)
    return {
        "goals_home": int(score[0]), "goals_away": int(score[1]), "ticks": int(ticks),
        "scorers": {name: int(g[:, j].sum()) for j, name in enumerate(SCORER_NAMES)},
        "scorers_home": {name: int(g[0, j]) for j, name in enumerate(SCORER_NAMES)},
        "scorers_away": {name: int(g[1, j]) for j, name in enumerate(SCORER_NAMES)},
        "kicks": {name: int(k[:, j].sum()) for j, name in enumerate(KICK_NAMES)},
        "kicks_home": {name: int(k[0, j]) for j, name in enumerate(KICK_NAMES)},
        "kicks_away": {name: int(k[1, j]) for j, name in enumerate(KICK_NAMES)},
        "stalls": int(stalls), "longest_without_kick": int(longest_without_kick), "loose_balls": int(loose_balls),
    }  # fmt: skip
