"""Simple Soccer: the match (:class:`SoccerGame`), a readable face over the compiled engine.

The state machines, the messages and the physics are written once, as Numba-compiled functions
over the match's arrays (:mod:`.compiled.fsm`, :mod:`.compiled.physics`,
:mod:`.compiled.tactics`, the arrays in :mod:`.compiled.layout`); this class holds those arrays,
shows them under the names below, and calls the compiled tick.  With ``NUMBA_DISABLE_JIT=1``
the same functions run as plain Python, to be read and stepped through in a debugger.

Buckland (2005, ch. 4, and the code that accompanies the book) and Costello (2007 §4).  Ten
players in arrays (rows 0–4 red, 5–9 blue; within a team row 0 is the keeper, 1–2 the
attackers, 3–4 the defenders), one ball.  A tick: the ball moves (goal check), each team
finds its player closest to the ball and runs its state machine, then its keeper's and its
field players' states; all players steer and move at once (vectorised, :mod:`.compiled.physics`);
messages still queued are delivered.  ``SoccerParams`` switches choose between the book's
behaviours (the defaults) and the first version's (see :mod:`.params`); with
``immediate_messages`` (the book) a message is delivered as soon as the sending step (a kick,
a pass request, finding support, a team's change of state) is done, and messages sent while
handling one are delivered after it, in order.  A field player whose handler is
:data:`EXTERNAL` is a decision point: its message waits in :attr:`SoccerGame.pending` and the
match pauses at the end of the tick until :meth:`SoccerGame.decide` answers it.  A Python
callable as handler is such a decision point answered from Python: when its message is
delivered the match pauses, the callable is called with the decision state, and the tick is
played again from its start with its answer (so it sees the match as the tick's first pass
left it, and draws made from ``game.rng`` inside it are replayed over).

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

from collections import deque
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from fuzzyrl.envs.soccer import decision as dp
from fuzzyrl.envs.soccer.codes import (
    ATTACKER,
    ATTACKING,
    BLUE,
    CHASE_BALL,
    DEFENDING,
    DRIBBLE,
    EXTERNAL,
    HOME_REGIONS,
    INTERCEPT_BALL,
    KEEPER,
    KEEPER_RETURN_HOME,
    KICK_BALL,
    KICK_NAMES,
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
    STATE_NAMES,
    SUPPORT_ATTACKER,
    TEAM_SIZE,
    TEAM_STATE_NAMES,
    TEND_GOAL,
    WAIT,
    team_of,
)  # fmt: skip
from fuzzyrl.envs.soccer.compiled import fsm
from fuzzyrl.envs.soccer.compiled import layout as lay
from fuzzyrl.envs.soccer.geometry import Pitch
from fuzzyrl.envs.soccer.params import SoccerParams
from fuzzyrl.errors import ConfigError

__all__ = [
    "ATTACKER", "ATTACKING", "BLUE", "CHASE_BALL", "DEFENDING", "DRIBBLE", "EXTERNAL", "HOME_REGIONS",
    "INTERCEPT_BALL", "KEEPER", "KEEPER_RETURN_HOME", "KICK_BALL", "MESSAGE_NAMES", "MSG_GO_HOME", "MSG_PASS_TO_ME",
    "MSG_RECEIVE_BALL", "MSG_SUPPORT_ATTACKER", "MSG_WAIT", "N_PLAYERS", "PREPARE_FOR_KICK_OFF", "PUT_BALL_BACK",
    "RECEIVE_BALL", "RED", "RETURN_HOME", "ROLES", "STATE_NAMES", "SUPPORT_ATTACKER", "CompiledMatch", "SoccerGame",
    "TEAM_SIZE", "TEAM_STATE_NAMES", "TEND_GOAL", "WAIT", "team_of",
]  # fmt: skip

QUEUE_CAPACITY, ANSWER_CAPACITY = lay.QUEUE_CAPACITY, lay.ANSWER_CAPACITY
KICKOFF_RESEND_TICKS = fsm.KICKOFF_RESEND_TICKS  # PrepareForKickOff re-sends GoHome this often
#: the most ticks one compiled call plays before it returns to Python, so Ctrl-C stops a long
#: headless match within a second
TICKS_PER_CALL = 1 << 16

Handler = Callable[[int, "SoccerGame", int], int] | str | None
Message = tuple[int, int, Any]

# names of the per-team and per-match integers of the arrays (layout.MatchArrays.team / .g)
_TEAM_VIEWS = {"controlling": lay.T_CONTROLLING, "supporting": lay.T_SUPPORTING, "receiver": lay.T_RECEIVER,
               "closest": lay.T_CLOSEST, "team_state": lay.T_STATE, "score": lay.T_SCORE,
               "spot_next_tick": lay.T_SPOT_NEXT}  # fmt: skip
_MATCH_INTS = {"tick_count": lay.G_TICK, "keeper_hold_since": lay.G_HOLD_SINCE, "kickoff_since": lay.G_KICKOFF_SINCE,
               "rest_ticks": lay.G_REST, "last_kicker": lay.G_LAST_KICKER, "ticks_since_kick": lay.G_SINCE_KICK,
               "longest_without_kick": lay.G_LONGEST, "stalls": lay.G_STALLS, "loose_balls": lay.G_LOOSE,
               "dropped_messages": lay.G_DROPPED}  # fmt: skip


def handler_arrays(handlers: Sequence[Handler]) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Kinds, mask tables, ε and action sets of ten handlers for the compiled handler (a Python
    callable is an external decision point that :class:`SoccerGame` answers itself)."""
    kind = np.zeros(N_PLAYERS, dtype=np.int64)
    masks = np.full((N_PLAYERS, dp.N_STATES), dp.SCRIPTED, dtype=np.int64)
    eps, actions = np.zeros(N_PLAYERS), np.full(N_PLAYERS, dp.N_ACTIONS, dtype=np.int64)
    for i, h in enumerate(handlers):
        if h is None or i % TEAM_SIZE == 0:
            continue
        if isinstance(h, dp.TablePolicy):
            kind[i] = lay.H_TABLE
            if h.masks is not None:
                masks[i] = h.masks
            eps[i], actions[i] = h.epsilon, h.actions
        elif (isinstance(h, str) and h == EXTERNAL) or (callable(h) and not isinstance(h, str)):
            kind[i] = lay.H_EXTERNAL
        else:
            raise ConfigError(f"handler {h!r} of player {i}: use None, a decision.TablePolicy (default_policy, "
                              "random_policy, table_policy(...)), EXTERNAL or a callable (state, game, player) -> mask")
    return kind, masks, eps, actions


class SoccerGame:
    """One match of Simple Soccer.

    ``handlers[i]`` is the message handler of field player ``i`` (0–9; keepers' entries are
    ignored): ``None`` for Buckland's scripted handler, a :class:`~.decision.TablePolicy`
    (the scripted handler, a state → mask table, random masks, each with ε-exploration; run
    inside the compiled tick), :data:`EXTERNAL` (the message is queued in :attr:`pending` and
    the match pauses until :meth:`decide` answers it) or any policy
    ``(state, game, player) -> mask`` (:mod:`.decision`; answered from Python, see the module
    docstring).  Every random draw comes from ``rng`` (a PCG64 generator whose words the
    compiled tick advances: NumPy's ``rng.random()``, one at a time).

    The state is a :class:`.layout.MatchArrays`; ``pos``, ``vel``, ``heading``, ``target``,
    ``state``, ``home``, ``ball``, ``ball_vel``, ``kicks``, ``goals_by`` … are those arrays
    (writable views), ``controlling``, ``supporting``, ``receiver``, ``closest``,
    ``team_state``, ``score`` the columns of its per-team integers, ``tick_count``, ``stalls``
    … its match integers.  Counters (since the match began): :attr:`kicks` [team, kind] (kinds
    :data:`~.codes.KICK_NAMES`), :attr:`goals_by` [scoring team, scorer role]
    (:data:`~.codes.SCORER_NAMES`), :attr:`stalls` (stretches of :data:`~.codes.STALL_TICKS`
    open-play ticks without a kick), :attr:`loose_balls` (times the loose-ball rule fired).
    """

    ARRAYS = ("pos", "vel", "heading", "target", "max_speed", "steer", "state", "home", "next_kick", "ball",
              "ball_vel", "team_state", "support_spot", "kicks", "goals_by")  # fmt: skip
    INT_ARRAYS = ("steer", "state", "home", "team_state", "kicks", "goals_by")
    LISTS = ("controlling", "supporting", "receiver", "closest", "has_spot", "spot_next_tick", "score")
    SCALARS = tuple(_MATCH_INTS)

    def __init__(self, rng: np.random.Generator, params: SoccerParams | None = None,
                 handlers: Sequence[Handler] | None = None) -> None:  # fmt: skip
        self.params = params or SoccerParams()
        self.pitch = Pitch.from_params(self.params)
        self._rng = rng
        self._rng_in_kernel = False  # True: the kernel's PCG64 words are newer than self._rng
        self.handlers: list[Handler] = list(handlers) if handlers is not None else [None] * N_PLAYERS
        if len(self.handlers) != N_PLAYERS:
            raise ValueError(f"handlers must have {N_PLAYERS} entries, got {len(self.handlers)}")
        self.is_keeper = np.array([i % TEAM_SIZE == 0 for i in range(N_PLAYERS)])
        self.field_players = [i for i in range(N_PLAYERS) if not self.is_keeper[i]]
        self._callables = {i: h for i, h in enumerate(self.handlers)
                           if callable(h) and not isinstance(h, (str, dp.TablePolicy)) and i % TEAM_SIZE}  # fmt: skip
        fsm.compile_engine()  # once per process, before the first handle
        spots = lay.support_spots(self.params, self.pitch)
        self.A = lay.allocate(self.params, self.pitch, spots)  # the arrays, read from Python
        self.S = lay.handle(self.A)  # the same arrays, as the kernels' argument
        self.B = lay.allocate(self.params, self.pitch, spots)  # the state at the tick's start (replays)
        self.SB = lay.handle(self.B)
        kind, masks, eps, actions = handler_arrays(self.handlers)
        for arrays in (self.A, self.B):
            arrays.h_kind[:], arrays.h_masks[:], arrays.h_eps[:], arrays.h_actions[:] = kind, masks, eps, actions
        self.A.replay[lay.R_HAS_EXTERNAL] = int(any(k == lay.H_EXTERNAL for k in kind))
        self.reset()

    # ------------------------------------------------------------------ state
    def reset(self) -> None:
        """A new match: players at their defending home regions facing upfield, keepers tending
        goal, field players waiting, ball at the centre, game on."""
        p, pt = self.params, self.pitch
        home = [HOME_REGIONS[(team_of(i), DEFENDING)][i % TEAM_SIZE] for i in range(N_PLAYERS)]
        pos = [list(pt.region_center(h)) for h in home]
        start: dict[str, Any] = {
            "pos": pos, "vel": [[0.0, 0.0]] * N_PLAYERS, "target": pos,
            "heading": [[1.0, 0.0] if team_of(i) == RED else [-1.0, 0.0] for i in range(N_PLAYERS)],
            "max_speed": [p.max_speed_without_ball] * N_PLAYERS, "steer": [0] * N_PLAYERS,
            "state": [TEND_GOAL if self.is_keeper[i] else WAIT for i in range(N_PLAYERS)], "home": home,
            "next_kick": [0.0] * N_PLAYERS, "ball": list(pt.center), "ball_vel": [0.0, 0.0],
            "team_state": [DEFENDING, DEFENDING], "support_spot": [[0.0, 0.0], [0.0, 0.0]],
            "kicks": np.zeros((2, len(KICK_NAMES)), dtype=np.int64), "goals_by": np.zeros((2, len(SCORER_NAMES))),
            "controlling": [-1, -1], "supporting": [-1, -1], "receiver": [-1, -1], "closest": [-1, -1],
            "has_spot": [False, False], "spot_next_tick": [0, 0], "score": [0, 0], "last_kicker": -1,
            "game_on": True, "keeper_has_ball": False, "queue": [], "pending": [],
        }  # fmt: skip
        self.set_state(start, trusted=True)
        for k in (0, TEAM_SIZE):  # the keepers interpose between the ball and their goal
            fsm.enter_state(self.S, k, TEND_GOAL)

    def __getattr__(self, name: str) -> Any:
        A = self.__dict__.get("A")
        if A is None:
            raise AttributeError(name)
        if name in _TEAM_VIEWS:
            return A.team[:, _TEAM_VIEWS[name]]
        if name in _MATCH_INTS:
            return int(A.g[_MATCH_INTS[name]])
        if name in lay.MatchArrays._fields:
            return getattr(A, name)
        raise AttributeError(f"SoccerGame has no attribute {name!r}")

    def __setattr__(self, name: str, value: Any) -> None:
        if name in _MATCH_INTS and "A" in self.__dict__:  # a counter: written into the arrays
            self.A.g[_MATCH_INTS[name]] = int(value)
        else:
            object.__setattr__(self, name, value)

    @property
    def rng(self) -> np.random.Generator:
        """The match's generator, brought up to date with the kernel's draws."""
        if self._rng_in_kernel:
            lay.store_rng_words(self._rng, self.A.rng)
            self._rng_in_kernel = False
        return self._rng

    def _kernel(self) -> Any:
        """The kernels' handle, with the generator's state handed to it (kept there until
        :attr:`rng` is read) and the ball distances of the current positions."""
        if not self._rng_in_kernel:
            self.A.rng[:] = lay.rng_words(self._rng)
            self._rng_in_kernel = True
        return self.S

    @property
    def tick_count(self) -> int:
        """Ticks played (a property, not a look-up through ``__getattr__``: it is read every decision)."""
        return int(self.A.g[lay.G_TICK])

    @property
    def ticks_since_kick(self) -> int:
        return int(self.A.g[lay.G_SINCE_KICK])

    @property
    def game_on(self) -> bool:
        return bool(self.A.g[lay.G_GAME_ON])

    @game_on.setter
    def game_on(self, value: bool) -> None:
        self.A.g[lay.G_GAME_ON] = int(bool(value))

    @property
    def keeper_has_ball(self) -> bool:
        return bool(self.A.g[lay.G_KEEPER_HAS_BALL])

    @keeper_has_ball.setter
    def keeper_has_ball(self, value: bool) -> None:
        self.A.g[lay.G_KEEPER_HAS_BALL] = int(bool(value))

    @property
    def has_spot(self) -> list[bool]:
        return [bool(v) for v in self.A.team[:, lay.T_HAS_SPOT]]

    @property
    def pending(self) -> deque[tuple[int, int, Any, int]]:
        """The decision waiting (player, message, extra, state), if any (a copy)."""
        return deque(pending_rows(self.A))

    @property
    def queue(self) -> deque[Message]:
        """The messages waiting (receiver, message, extra), oldest first (a copy)."""
        return deque(queue_rows(self.A))

    def get_state(self) -> dict[str, Any]:
        """The match as a JSON-ready dict (the generator is the env's, saved by the env)."""
        out = state_dict(self.A)
        if self.A.g[lay.G_P_LEN]:  # what decide() replays from
            store = np.random.Generator(np.random.PCG64())
            store.bit_generator.state = self.rng.bit_generator.state
            lay.store_rng_words(store, self.B.rng)
            out["tick_start"] = {**state_dict(self.B), "rng": store.bit_generator.state}
            out["answers"] = self.A.answers[: int(self.A.replay[lay.R_N_ANSWERS])].tolist()
        return out

    def set_state(self, d: dict[str, Any], *, trusted: bool = False) -> None:
        """Restore :meth:`get_state` (the generator is not part of it: set ``match.rng``'s state
        yourself); counters missing from older saves start at 0.  Every entry is checked before
        it reaches the kernels (:func:`~fuzzyrl.envs.state_checks.check_match_state`: a
        SaveFileError naming it), unless ``trusted`` (a state a match wrote itself)."""
        if not trusted:
            from fuzzyrl.envs.state_checks import check_match_state

            d = check_match_state(d, self.params, self.handlers, "SoccerGame state")
        _ = self.rng  # the generator takes the kernel's draws back; the next kernel call reloads it
        load_state(self.A, d)
        start = d.get("tick_start")
        if start is not None:
            load_state(self.B, start)
            self.B.rng[:] = lay.rng_words(_generator(start["rng"]))
        answers = [int(a) for a in d.get("answers", [])]
        self.A.answers[: len(answers)] = answers
        self.A.replay[lay.R_N_ANSWERS] = len(answers)
        fsm.update_ball_distances(self.S)
        if start is not None:
            fsm.update_ball_distances(self.SB)

    # ------------------------------------------------------------------ running
    def run_until(self, max_ticks: int, stop_on_goal: bool = True) -> tuple[int, int]:
        """Play up to ``max_ticks`` ticks; stop after a tick that scores (if ``stop_on_goal``) or
        leaves a decision pending.  Returns (ticks played, scorer of the last tick or −1)."""
        if self.A.g[lay.G_P_LEN]:
            raise RuntimeError("answer the pending decision (decide) before the next tick")
        played, scored = 0, -1
        while played < max_ticks:
            n, scored, *_ = fsm.advance(self._kernel(), self.SB, int(max_ticks) - played, bool(stop_on_goal), -1)
            played += int(n)
            scored = int(scored)
            if self._callables and self.A.g[lay.G_P_LEN]:
                scored = self._answer_callables(scored)
            if self.A.g[lay.G_P_LEN] or (scored >= 0 and stop_on_goal) or not self._callables:
                break
        return played, scored

    def _answer_callables(self, scored: int) -> int:
        """Answer the pending decisions of Python-callable handlers (each answer replays the
        tick); returns the scorer of the tick."""
        while self.A.g[lay.G_P_LEN]:
            i, msg, state = (int(v) for v in fsm.first_decision(self.S))
            handler = self._callables.get(i)
            if handler is None:  # an EXTERNAL decision: the caller answers it
                break
            mask = dp.act_components(handler(state, self, i), self.params.act_semantics)
            scored = int(fsm.advance(self._kernel(), self.SB, 1, False, int(mask))[1])
        return scored

    def tick(self) -> int:
        """One tick; returns the scoring team (0 red, 1 blue) or −1.  Refused while a decision
        is pending."""
        return self.run_until(1)[1]

    def run(self, ticks: int) -> list[int]:
        """Run ``ticks`` ticks (no external handlers); return the scorers of the goals."""
        goals: list[int] = []
        left = int(ticks)
        while left > 0:  # at most TICKS_PER_CALL a call: back in Python (signals handled) often
            n, scored = self.run_until(min(left, TICKS_PER_CALL))
            left -= n
            if scored >= 0:
                goals.append(scored)
            elif n == 0 or self.A.g[lay.G_P_LEN]:
                raise RuntimeError("a decision is pending: this match has an external handler")
        return goals

    def decide(self, mask: int) -> tuple[int, int, int]:
        """Answer the pending decision with a 7-bit component ``mask``: the tick is played again
        from its start with the answers so far, each applied when its message is delivered (the
        book's handlers act at once), up to the next unanswered decision or the tick's end.
        Returns (player, message, state) of the decision answered."""
        if not self.A.g[lay.G_P_LEN]:
            raise RuntimeError("no decision is pending")
        if not 0 <= int(mask) < dp.N_ACTIONS:
            raise ValueError(f"decide: mask={mask!r} is not a 7-bit mask (0…{dp.N_ACTIONS - 1})")
        _, scored, i, msg, state = fsm.advance(self._kernel(), self.SB, 1, False, int(mask))
        if self._callables:
            self._answer_callables(int(scored))
        return int(i), int(msg), int(state)

    def first_decision(self) -> tuple[int, int, int] | None:
        """(player, message, state) of the oldest pending decision, or None."""
        i, msg, state = fsm.first_decision(self.S)
        return None if i < 0 else (int(i), int(msg), int(state))

    def decision_pending(self) -> bool:
        """Whether a decision waits for its answer (:meth:`first_decision` is not None), read
        from the match's counters without a call into the kernels (the per-decision loops ask
        it several times a decision)."""
        return bool(self.A.g[lay.G_P_LEN])

    # ------------------------------------------------------------------ single steps (the compiled ones)
    def decision_state(self, i: int, msg: int) -> int:
        """The RL player's seven sensors (:mod:`.decision`) for field player ``i`` and ``msg``."""
        return int(fsm.decision_state(self._fresh(), int(i), int(msg)))

    def _fresh(self) -> Any:
        """The kernels' handle with this moment's ball distances (set by hand between ticks)."""
        S = self._kernel()
        fsm.update_ball_distances(S)
        return S

    def ball_dist2(self, i: int) -> float:
        self._fresh()
        return float(self.A.bd2[i])

    def kickable(self, i: int) -> bool:
        return bool(fsm.kickable(self._fresh(), int(i)))

    def in_control(self, team: int) -> bool:
        return bool(self.A.team[team, lay.T_CONTROLLING] >= 0)

    def all_home(self, team: int) -> bool:
        return bool(fsm.all_home(self.S, int(team)))

    def get_support_spot(self, team: int) -> np.ndarray:
        fsm.get_support_spot(self._fresh(), int(team))
        return self.A.support_spot[team]

    def change_state(self, i: int, new: int) -> None:
        """Exit the current state and enter ``new`` (the book's ChangeState)."""
        fsm.change_state(self._fresh(), int(i), int(new))

    def change_team_state(self, team: int, new: int) -> None:
        fsm.change_team_state(self._fresh(), int(team), int(new))

    def set_controlling(self, i: int) -> None:
        fsm.set_controlling(self.S, int(i))

    def find_support(self, i: int) -> None:
        fsm.find_support(self._fresh(), int(i))

    def send(self, receiver: int, msg: int, extra: Any) -> None:
        """Queue a message (extra: None, the requester of PassToMe or ReceiveBall's target)."""
        e, x, y = _extra_fields(extra)
        fsm.send(self.S, int(receiver), int(msg), e, x, y)

    def deliver(self) -> None:
        """Deliver the queued messages (at most ``MAX_MESSAGES_PER_TICK``)."""
        fsm.deliver(self._fresh())

    def clear_queue(self) -> None:
        self.A.g[lay.G_Q_LEN] = 0

    def components(self, handler: Handler, mask: int) -> int:
        """The components of a handler's answer: a 128-action number is read with the act
        semantics (:func:`.decision.act_components`); four-action masks are components already."""
        if isinstance(handler, dp.TablePolicy) and handler.actions != dp.N_ACTIONS:
            return int(mask)
        return dp.act_components(mask, self.params.act_semantics)

    def apply_action(self, i: int, msg: int, extra: Any, mask: int) -> None:
        """Carry out the components of ``mask`` in the thesis's order (:func:`.fsm.apply_action`)."""
        e, x, y = _extra_fields(extra)
        fsm.apply_action(self._fresh(), int(i), int(msg), e, x, y, int(mask))

    def counts(self) -> dict[str, Any]:
        """The match's counters by name (the dict :func:`~fuzzyrl.envs.soccer.simulate` returns)."""
        A = self.A
        return match_counts(A.team[:, lay.T_SCORE].tolist(), int(A.g[lay.G_TICK]), A.kicks, A.goals_by,
                            int(A.g[lay.G_STALLS]), int(A.g[lay.G_LONGEST]), int(A.g[lay.G_LOOSE]))  # fmt: skip


CompiledMatch = SoccerGame  # the name of the compiled match before it became the only one


# ---------------------------------------------------------------------- state dicts
def _extra_fields(extra: Any) -> tuple[int, float, float]:
    """A message's extra as the kernels carry it: (player or −1, x, y)."""
    if isinstance(extra, (list, tuple, np.ndarray)):
        return -1, float(extra[0]), float(extra[1])
    return (-1 if extra is None else int(extra)), 0.0, 0.0


def _extra(msg: int, extra: int, x: float, y: float) -> Any:
    if msg == MSG_RECEIVE_BALL:  # ReceiveBall carries the pass target
        return (float(x), float(y))
    return int(extra) if msg == MSG_PASS_TO_ME else None  # PassToMe carries the requester


def queue_rows(A: lay.MatchArrays) -> list[Message]:
    out: list[Message] = []
    for j in range(int(A.g[lay.G_Q_LEN])):
        k = (int(A.g[lay.G_Q_HEAD]) + j) % lay.QUEUE_CAPACITY
        r, msg, extra = (int(v) for v in A.queue[k])
        out.append((r, msg, _extra(msg, extra, A.queue_xy[k, 0], A.queue_xy[k, 1])))
    return out


def pending_rows(A: lay.MatchArrays) -> list[tuple[int, int, Any, int]]:
    if not A.g[lay.G_P_LEN]:
        return []
    r, msg, extra, state = (int(v) for v in A.pending[0])
    return [(r, msg, _extra(msg, extra, A.pending_xy[0, 0], A.pending_xy[0, 1]), state)]


def state_dict(A: lay.MatchArrays) -> dict[str, Any]:
    """The state in :meth:`SoccerGame.get_state`'s format."""
    out: dict[str, Any] = {k: getattr(A, k).tolist() for k in SoccerGame.ARRAYS if k != "team_state"}
    out["team_state"] = A.team[:, lay.T_STATE].tolist()
    out.update({k: [int(v) for v in A.team[:, idx]] for k, idx in _TEAM_VIEWS.items() if k in SoccerGame.LISTS})
    out["has_spot"] = [bool(v) for v in A.team[:, lay.T_HAS_SPOT]]
    out.update({k: int(A.g[idx]) for k, idx in _MATCH_INTS.items()})
    out["game_on"], out["keeper_has_ball"] = bool(A.g[lay.G_GAME_ON]), bool(A.g[lay.G_KEEPER_HAS_BALL])
    out["queue"] = [list(q) for q in queue_rows(A)]
    out["pending"] = [list(q) for q in pending_rows(A)]
    return out


def load_state(A: lay.MatchArrays, d: dict[str, Any]) -> None:
    """Write a :func:`state_dict` into ``A``."""
    for k in SoccerGame.ARRAYS:
        if k != "team_state" and k in d:
            getattr(A, k)[...] = np.asarray(d[k], dtype=getattr(A, k).dtype)
    A.team[:, lay.T_STATE] = d["team_state"]
    for k, idx in _TEAM_VIEWS.items():
        if k in SoccerGame.LISTS:
            A.team[:, idx] = [int(v) for v in d[k]]
    A.team[:, lay.T_HAS_SPOT] = [int(bool(v)) for v in d["has_spot"]]
    for k, idx in _MATCH_INTS.items():
        A.g[idx] = int(d.get(k, -1 if k == "last_kicker" else 0))
    A.g[lay.G_GAME_ON], A.g[lay.G_KEEPER_HAS_BALL] = int(bool(d["game_on"])), int(bool(d["keeper_has_ball"]))
    A.g[lay.G_DELIVERING] = 0
    queue = d["queue"][: lay.QUEUE_CAPACITY]
    A.g[lay.G_Q_HEAD], A.g[lay.G_Q_LEN] = 0, len(queue)
    for j, (r, msg, extra) in enumerate(queue):
        e, x, y = _extra_fields(extra)
        A.queue[j], A.queue_xy[j] = (int(r), int(msg), e), (x, y)
    pending = d["pending"][:1]
    A.g[lay.G_P_HEAD], A.g[lay.G_P_LEN] = 0, len(pending)
    for r, msg, extra, state in pending:
        e, x, y = _extra_fields(extra)
        A.pending[0], A.pending_xy[0] = (int(r), int(msg), e, int(state)), (x, y)
    A.face[:] = False


def _generator(state: dict[str, Any]) -> np.random.Generator:
    g = np.random.Generator(np.random.PCG64())
    g.bit_generator.state = state
    return g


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
