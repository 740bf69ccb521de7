"""The compiled match: :class:`CompiledMatch`, :func:`simulate` and :func:`simulate_batch`.

:class:`CompiledMatch` holds a match as :class:`.MatchArrays` and runs whole stretches of it
in one call of the compiled tick (:mod:`.compiled_fsm`), returning early at a goal (when
asked) or when an external decision is pending.  It reads like :class:`.SoccerGame`: the same
public attributes (``pos``, ``vel``, ``heading``, ``state``, ``team_state``, ``ball``,
``score``, …, views of its arrays), the same ``tick``/``run``/``decide``/``decision_state``/
``get_state``/``set_state`` and counters, so a renderer or a recorder can read either, and a
state saved by one loads into the other.  Handlers: ``None`` (Buckland's scripted handler),
a :class:`~.decision.TablePolicy` (scripted, table or random, each with ε-exploration) or
:data:`~.game.EXTERNAL`; any other callable needs :class:`.SoccerGame`.
"""

from __future__ import annotations

import warnings
from collections import deque
from collections.abc import Sequence
from typing import Any

import numpy as np
from numba import njit, prange
from numba.core.errors import NumbaTypeSafetyWarning

from fuzzyrl.envs.soccer import compiled_fsm as fsm
from fuzzyrl.envs.soccer import compiled_layout as lay
from fuzzyrl.envs.soccer import decision as dp
from fuzzyrl.envs.soccer.codes import N_PLAYERS, TEAM_SIZE
from fuzzyrl.envs.soccer.game import EXTERNAL, Handler, SoccerGame, match_counts
from fuzzyrl.envs.soccer.geometry import Pitch
from fuzzyrl.envs.soccer.params import SoccerParams
from fuzzyrl.errors import ConfigError

#: the most ticks one compiled call plays per match before it returns to Python, so Ctrl-C
#: stops a long headless match within a second
TICKS_PER_CALL = 1 << 16
_TEAM_VIEWS = {"controlling": lay.T_CONTROLLING, "supporting": lay.T_SUPPORTING, "receiver": lay.T_RECEIVER,
               "closest": lay.T_CLOSEST, "team_state": lay.T_STATE, "score": lay.T_SCORE,
               "spot_next_tick": lay.T_SPOT_NEXT}  # fmt: skip
_MATCH_INTS = {"tick_count": lay.G_TICK, "keeper_hold_since": lay.G_HOLD_SINCE, "kickoff_since": lay.G_KICKOFF_SINCE,
               "rest_ticks": lay.G_REST, "last_kicker": lay.G_LAST_KICKER, "ticks_since_kick": lay.G_SINCE_KICK,
               "longest_without_kick": lay.G_LONGEST, "stalls": lay.G_STALLS, "loose_balls": lay.G_LOOSE,
               "dropped_messages": lay.G_DROPPED}  # fmt: skip


def handler_arrays(handlers: Sequence[Handler]) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Kinds, mask tables, ε and action sets of ten handlers (refuses what cannot be compiled)."""
    kind = np.zeros(N_PLAYERS, dtype=np.int64)
    masks = np.full((N_PLAYERS, dp.N_STATES), dp.SCRIPTED, dtype=np.int64)
    eps, actions = np.zeros(N_PLAYERS), np.full(N_PLAYERS, dp.N_ACTIONS, dtype=np.int64)
    for i, h in enumerate(handlers):
        if h is None or i % TEAM_SIZE == 0:
            continue
        if isinstance(h, str) and h == EXTERNAL:
            kind[i] = lay.H_EXTERNAL
        elif isinstance(h, dp.TablePolicy):
            kind[i] = lay.H_TABLE
            if h.masks is not None:
                masks[i] = h.masks
            eps[i], actions[i] = h.epsilon, h.actions
        else:
            raise ConfigError(f"handler {h!r} of player {i} cannot run in the compiled match; use None, a "
                              "decision.TablePolicy (default_policy, random_policy, table_policy(...)) or "
                              "EXTERNAL, or SoccerGame for any other callable")  # fmt: skip
    return kind, masks, eps, actions


class CompiledMatch:
    """One match of Simple Soccer run by the compiled tick (see the module docstring)."""

    def __init__(self, rng: np.random.Generator, params: SoccerParams | None = None,
                 handlers: Sequence[Handler] | None = None) -> None:  # fmt: skip
        self.params = params or SoccerParams()
        self.pitch = Pitch.from_params(self.params)
        self._rng = rng
        self._rng_in_kernel = False  # True: the kernel's PCG64 words are newer than self._rng
        self.handlers: list[Handler] = list(handlers) if handlers is not None else [None] * N_PLAYERS
        if len(self.handlers) != N_PLAYERS:
            raise ValueError(f"handlers must have {N_PLAYERS} entries, got {len(self.handlers)}")
        # the reference match builds the start position, support spots and constants
        self._reference = SoccerGame(np.random.default_rng(0), self.params)
        self.is_keeper = self._reference.is_keeper
        self.field_players = self._reference.field_players
        self.A = lay.allocate(self.params, self.pitch, self._reference._spots)  # the arrays, read from Python
        self.S = lay.handle(self.A)  # the same arrays, as the kernels' argument
        self.B = lay.allocate(self.params, self.pitch, self._reference._spots)  # the state at the tick's start
        self.SB = lay.handle(self.B)
        kind, masks, eps, actions = handler_arrays(self.handlers)
        for arrays in (self.A, self.B):
            arrays.h_kind[:], arrays.h_masks[:], arrays.h_eps[:], arrays.h_actions[:] = kind, masks, eps, actions
        self.A.replay[lay.R_HAS_EXTERNAL] = int(any(k == lay.H_EXTERNAL for k in kind))
        self.reset()

    # ------------------------------------------------------------------ state
    def reset(self) -> None:
        """A new match (the start position of :meth:`.SoccerGame.reset`)."""
        self._reference.reset()
        self.set_state(self._reference.get_state(), trusted=True)

    def __getattr__(self, name: str) -> Any:
        S = self.__dict__.get("A")
        if S is None:
            raise AttributeError(name)
        if name in _TEAM_VIEWS:
            return S.team[:, _TEAM_VIEWS[name]]
        if name in _MATCH_INTS:
            return int(S.g[_MATCH_INTS[name]])
        if name in lay.MatchArrays._fields:
            return getattr(S, name)
        raise AttributeError(f"CompiledMatch has no attribute {name!r}")

    @property
    def rng(self) -> np.random.Generator:
        """The match's generator, brought up to date with the kernel's draws."""
        if self._rng_in_kernel:
            lay.store_rng_words(self._rng, self.A.rng)
            self._rng_in_kernel = False
        return self._rng

    def _kernel_rng(self) -> None:
        """Hand the generator's state to the kernel (kept there until :attr:`rng` is read)."""
        if not self._rng_in_kernel:
            self.A.rng[:] = lay.rng_words(self._rng)
            self._rng_in_kernel = True

    @property
    def game_on(self) -> bool:
        return bool(self.A.g[lay.G_GAME_ON])

    @property
    def keeper_has_ball(self) -> bool:
        return bool(self.A.g[lay.G_KEEPER_HAS_BALL])

    @property
    def has_spot(self) -> list[bool]:
        return [bool(v) for v in self.A.team[:, lay.T_HAS_SPOT]]

    @property
    def pending(self) -> deque[tuple[int, int, Any, int]]:
        """The external decision waiting (player, message, extra, state), if any (a copy)."""
        return deque(pending_rows(self.A))

    @property
    def queue(self) -> deque[tuple[int, int, Any]]:
        return deque(queue_rows(self.A))

    def get_state(self) -> dict[str, Any]:
        """The match as a JSON-ready dict, the format of :meth:`.SoccerGame.get_state`."""
        out = state_dict(self.A)
        if self.A.g[lay.G_P_LEN]:  # what decide() replays from
            rng_state = self.rng.bit_generator.state
            store = np.random.Generator(np.random.PCG64())
            store.bit_generator.state = rng_state
            lay.store_rng_words(store, self.B.rng)
            out["tick_start"] = {**state_dict(self.B), "rng": store.bit_generator.state}
            out["answers"] = self.A.answers[: int(self.A.replay[lay.R_N_ANSWERS])].tolist()
        return out

    def set_state(self, d: dict[str, Any], *, trusted: bool = False) -> None:
        """Restore a state of :meth:`get_state` or :meth:`.SoccerGame.get_state` (the generator is
        not part of it: set ``match.rng``'s state yourself).  Every entry is checked before it
        reaches the kernels (:func:`~fuzzyrl.envs.state_checks.check_match_state`: a
        SaveFileError naming it), unless ``trusted`` (a state a match wrote itself)."""
        if not trusted:
            from fuzzyrl.envs.state_checks import check_match_state

            d = check_match_state(d, self.params, self.handlers, "CompiledMatch state")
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
        """Play up to ``max_ticks`` ticks in one kernel call; stop after a tick that scores (if
        ``stop_on_goal``) or leaves a decision pending.  Returns (ticks played, scorer or −1)."""
        if self.A.g[lay.G_P_LEN]:
            raise RuntimeError("answer the pending decision (decide) before the next tick")
        self._kernel_rng()
        n, scored = fsm.run_ticks(self.S, self.SB, int(max_ticks), bool(stop_on_goal))
        return int(n), int(scored)

    def tick(self) -> int:
        """One tick; the scoring team (0 red, 1 blue) or −1."""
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
            elif n == 0:
                raise RuntimeError("a decision is pending: this match has an external handler")
        return goals

    def decide(self, mask: int) -> tuple[int, int, int]:
        """Answer the first pending decision with a 7-bit ``mask`` (see :meth:`.SoccerGame.decide`)."""
        if not self.A.g[lay.G_P_LEN]:
            raise RuntimeError("no decision is pending")
        self._kernel_rng()
        i, msg, state = fsm.decide(self.S, self.SB, int(mask))
        return int(i), int(msg), int(state)

    def decision_state(self, i: int, msg: int) -> int:
        return int(fsm.decision_state(self.S, int(i), int(msg)))

    def first_decision(self) -> tuple[int, int, int] | None:
        """(player, message, state) of the oldest pending decision, or None."""
        i, msg, state = fsm.first_decision(self.S)
        return None if i < 0 else (int(i), int(msg), int(state))

    def counts(self) -> dict[str, Any]:
        """The match's counters by name (see :func:`.game.match_counts`)."""
        S = self.A
        return match_counts(S.team[:, lay.T_SCORE].tolist(), int(S.g[lay.G_TICK]), S.kicks, S.goals_by,
                            int(S.g[lay.G_STALLS]), int(S.g[lay.G_LONGEST]), int(S.g[lay.G_LOOSE]))  # fmt: skip


# ---------------------------------------------------------------------- state dicts
def _extra(msg: int, extra: int, x: float, y: float) -> Any:
    if msg == 1:  # ReceiveBall carries the pass target
        return (float(x), float(y))
    return int(extra) if msg == 2 else None  # PassToMe carries the requester


def queue_rows(A: lay.MatchArrays) -> list[tuple[int, int, Any]]:
    out: list[tuple[int, int, Any]] = []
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
    """The state in :meth:`.SoccerGame.get_state`'s format."""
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
    """Write a :func:`state_dict` (or a :meth:`.SoccerGame.get_state`) into ``A``."""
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
        A.queue[j] = (int(r), int(msg), int(extra) if isinstance(extra, (int, np.integer)) else -1)
        A.queue_xy[j] = tuple(extra) if isinstance(extra, (list, tuple)) else (0.0, 0.0)
    pending = d["pending"][:1]
    A.g[lay.G_P_HEAD], A.g[lay.G_P_LEN] = 0, len(pending)
    for r, msg, extra, state in pending:
        A.pending[0] = (int(r), int(msg), int(extra) if isinstance(extra, (int, np.integer)) else -1, int(state))
        A.pending_xy[0] = tuple(extra) if isinstance(extra, (list, tuple)) else (0.0, 0.0)
    A.face[:] = False


def _generator(state: dict[str, Any]) -> np.random.Generator:
    g = np.random.Generator(np.random.PCG64())
    g.bit_generator.state = state
    return g


# ---------------------------------------------------------------------- simulate
def team_handler(spec: Any, where: str) -> Handler:
    """A team's handler from ``"default"``, ``"random"`` or a policy."""
    if isinstance(spec, str):
        if spec == "default":
            return None
        if spec == "random":
            return dp.random_policy
        raise ConfigError(f"{where}={spec!r}: choose 'default', 'random' or a decision.TablePolicy")
    return spec


def simulate(ticks: int, seed: int = 0, home: Any = "default", away: Any = "default",
             params: SoccerParams | None = None) -> dict[str, Any]:  # fmt: skip
    """Play one headless match of ``ticks`` ticks, red (``home``, the left goal) against blue
    (``away``), each ``"default"`` (Buckland's scripted team), ``"random"`` (uniformly random
    7-bit masks at the field players' decision point) or a :class:`~.decision.TablePolicy`.

    Returns the counts of :func:`.game.match_counts`: ``goals_home``, ``goals_away``,
    ``ticks``, ``scorers`` (attacker / defender / keeper / own goal; also per side),
    ``kicks`` by kind (shot, pot shot, pass, requested pass, dribble, keeper pass, keeper
    clearance; also per side), ``stalls`` (stretches of 600 open-play ticks without a kick),
    ``longest_without_kick`` and ``loose_balls`` (times our loose-ball rule fired)."""
    if isinstance(ticks, bool) or not isinstance(ticks, (int, np.integer)) or ticks < 0:
        raise ConfigError(f"simulate: ticks={ticks!r} must be an integer ≥ 0")
    h, a = team_handler(home, "home"), team_handler(away, "away")
    match = CompiledMatch(np.random.default_rng(seed), params, [h] * TEAM_SIZE + [a] * TEAM_SIZE)
    match.run(int(ticks))
    return match.counts()


@njit(cache=True, parallel=True)
def _run_batch(states: Any, ticks: int) -> None:  # pragma: no cover - compiled
    for k in prange(len(states)):
        st = states[k]
        left = ticks
        while left > 0:
            n, _ = fsm.run_ticks(st, st, left, False)  # (no external handlers: the tick start is not kept)
            left -= n


def simulate_batch(ticks: int, seeds: Sequence[int], home: Any = "default", away: Any = "default",
                   params: SoccerParams | None = None) -> list[dict[str, Any]]:  # fmt: skip
    """:func:`simulate` for several seeds in one compiled call, matches spread over the cores
    (Numba ``prange``); each match has its own generator, so the results are those of
    :func:`simulate` with the same seeds."""
    h, a = team_handler(home, "home"), team_handler(away, "away")
    if EXTERNAL in (h, a):
        raise ConfigError("simulate_batch: external handlers cannot run in a batch")
    matches = [CompiledMatch(np.random.default_rng(s), params, [h] * TEAM_SIZE + [a] * TEAM_SIZE) for s in seeds]
    if not matches:
        return []
    from numba.typed import List

    states = List()
    for m in matches:
        m._kernel_rng()
        states.append(m.S)
    with warnings.catch_warnings():  # prange's index is unsigned; the typed list takes a signed one
        warnings.simplefilter("ignore", NumbaTypeSafetyWarning)
        left = int(ticks)
        while left > 0:  # at most TICKS_PER_CALL per match a call (the numbers of one long call)
            _run_batch(states, min(left, TICKS_PER_CALL))
            left -= min(left, TICKS_PER_CALL)
    return [m.counts() for m in matches]
