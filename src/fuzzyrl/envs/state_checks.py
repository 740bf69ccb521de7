"""Checks of an env state handed to ``set_state``: a checkpoint's ``state.json`` is untrusted input.

An env's saved state reaches code that trusts it: the compiled soccer match indexes its
players' rows by the saved player numbers without bounds checks (an out-of-range one read
and wrote outside the arrays: a segmentation fault), the tabular worlds index their tables
by the saved cell, the robot kernels integrate the saved pose.  Every env's ``set_state``
therefore checks the whole state against a declared schema *before anything is written*
(:func:`checked`), and only then restores it.  The schema is made of a few specs, each with
``check(chk, name, value) -> value`` built on :class:`~fuzzyrl.persistence.loadcheck.Loaded`:

* :class:`Int`, :class:`Real`, :class:`Flag`, :class:`Text`: one integer in a range (never a
  bool or a float), one finite number in a range, one ``true``/``false``, one string;
* :class:`OneOf`: an integer code from a set (a player's state, a message kind);
* :class:`Maybe`: ``None`` or the inner spec;
* :class:`Seq`, :class:`Items`, :class:`Array`: a list of a length (or at most a length)
  of one spec, a fixed list of different specs, an array of a shape (the values checked one
  by one, then made an ``ndarray``);
* :class:`Record`: an object with exactly its required entries (and optional ones with
  defaults); an unknown or a missing entry is refused;
* :class:`Custom`: any other check (a function of ``chk, name, value``).

A failure is a :class:`~fuzzyrl.errors.SaveFileError` naming the env, the entry (its path,
``game.tick_start.controlling[0]``), the value and what is allowed.  Checks that relate two
entries (``successes ≤ counts``) are done by the env after :func:`checked`, with
:meth:`~fuzzyrl.persistence.loadcheck.Loaded.fail`.  This module also holds the schemas of the worlds
whose state is larger than a few numbers (Simple Soccer, the kick, the robot).
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any, Protocol

import numpy as np

from fuzzyrl.persistence.loadcheck import MAX_COUNT, Loaded, brief


class Spec(Protocol):
    def check(self, chk: Loaded, name: str, value: Any) -> Any: ...


def _join(name: str, key: str) -> str:
    return f"{name}.{key}" if name else key


@dataclass(frozen=True)
class Int:
    """An integer in ``[low, high]`` (not a bool, not a float)."""

    low: int = 0
    high: int = MAX_COUNT

    def check(self, chk: Loaded, name: str, value: Any) -> int:
        return chk.integer(name, value, self.low, self.high)


#: a counter: a non-negative integer
COUNT = Int()


@dataclass(frozen=True)
class Real:
    """A finite number in ``[low, high]``."""

    low: float = -math.inf
    high: float = math.inf

    def check(self, chk: Loaded, name: str, value: Any) -> float:
        return chk.number(name, value, self.low, self.high)


#: any finite number
FINITE = Real()


@dataclass(frozen=True)
class Flag:
    """``true`` or ``false`` (with ``bits``: 0 and 1 too)."""

    bits: bool = False

    def check(self, chk: Loaded, name: str, value: Any) -> bool:
        if self.bits and not isinstance(value, bool) and isinstance(value, int | np.integer) and value in (0, 1):
            return bool(value)
        return chk.flag(name, bool(value) if isinstance(value, np.bool_) else value)


@dataclass(frozen=True)
class Text:
    """A string."""

    def check(self, chk: Loaded, name: str, value: Any) -> str:
        return chk.text(name, value)


@dataclass(frozen=True)
class OneOf:
    """An integer code from ``codes`` (``what`` names them in the message)."""

    codes: tuple[int, ...]
    what: str = ""

    def check(self, chk: Loaded, name: str, value: Any) -> int:
        out = chk.integer(name, value, -MAX_COUNT, MAX_COUNT)
        if out not in self.codes:
            raise chk.fail(f"{name!r} = {out} is not {self.what or 'one of'} {list(self.codes)}")
        return out


@dataclass(frozen=True)
class Maybe:
    """``None`` or a value of ``spec``."""

    spec: Spec

    def check(self, chk: Loaded, name: str, value: Any) -> Any:
        return None if value is None else self.spec.check(chk, name, value)


def _as_list(chk: Loaded, name: str, value: Any) -> list[Any]:
    if isinstance(value, np.ndarray):
        value = value.tolist()
    if not isinstance(value, list | tuple):
        raise chk.fail(f"{name!r} is {brief(value)}, not a list")
    return list(value)


@dataclass(frozen=True)
class Seq:
    """A list of ``item`` values: exactly ``length`` of them, or at most ``max_length``."""

    item: Spec
    length: int | None = None
    max_length: int = MAX_COUNT

    def check(self, chk: Loaded, name: str, value: Any) -> list[Any]:
        items = _as_list(chk, name, value)
        if self.length is not None and len(items) != self.length:
            raise chk.fail(f"{name!r} has {len(items)} entries; expected {self.length}")
        if len(items) > self.max_length:
            raise chk.fail(f"{name!r} has {len(items)} entries; at most {self.max_length} are allowed")
        return [self.item.check(chk, f"{name}[{i}]", x) for i, x in enumerate(items)]


@dataclass(frozen=True)
class Items:
    """A list of ``len(items)`` values, the ``k``-th one of ``items[k]``."""

    items: tuple[Spec, ...]

    def check(self, chk: Loaded, name: str, value: Any) -> list[Any]:
        values = _as_list(chk, name, value)
        if len(values) != len(self.items):
            raise chk.fail(f"{name!r} has {len(values)} entries; expected {len(self.items)}")
        return [s.check(chk, f"{name}[{i}]", x) for i, (s, x) in enumerate(zip(self.items, values, strict=True))]


@dataclass(frozen=True)
class Array:
    """An array of ``shape`` (nested lists or an ``ndarray``) whose every value is of ``item``
    (checked one by one), returned as nested lists of plain values; ``item`` may also be a
    function of the value's index giving its spec (a different range per row)."""

    shape: tuple[int, ...]
    item: Spec | Callable[[tuple[int, ...]], Spec]

    def check(self, chk: Loaded, name: str, value: Any) -> list[Any]:
        out: list[Any] = self._walk(chk, name, value, ())
        return out

    def _walk(self, chk: Loaded, name: str, value: Any, at: tuple[int, ...]) -> Any:
        if len(at) == len(self.shape):
            spec = self.item(at) if callable(self.item) and not hasattr(self.item, "check") else self.item
            return spec.check(chk, name, value)
        items = _as_list(chk, name, value)
        if len(items) != self.shape[len(at)]:
            want = "(" + ", ".join(map(str, self.shape[len(at):])) + (",)" if len(self.shape) - len(at) == 1 else ")")
            raise chk.fail(f"{name!r} has {len(items)} entries; expected shape {want}")
        return [self._walk(chk, f"{name}[{i}]", x, (*at, i)) for i, x in enumerate(items)]


@dataclass(frozen=True)
class Record:
    """An object with exactly the entries ``fields`` (each checked by its spec), and the
    entries of ``optional`` when present (``{key: (spec, default)}``; the default when
    absent: older saves lack them)."""

    fields: Mapping[str, Spec]
    optional: Mapping[str, tuple[Spec, Any]] = field(default_factory=dict)

    def check(self, chk: Loaded, name: str, value: Any) -> dict[str, Any]:
        if not isinstance(value, dict):
            raise chk.fail(f"{name or 'the state'!r} is {brief(value)}, not an object")
        unknown = [k for k in value if k not in self.fields and k not in self.optional]
        if unknown:
            allowed = sorted([*self.fields, *self.optional])
            raise chk.fail(f"{name or 'the state'!r} has the unknown entry {brief(unknown[0])}; allowed: {allowed}")
        missing = [k for k in self.fields if k not in value]
        if missing:
            raise chk.fail(f"entry {_join(name, missing[0])!r} is missing")
        out = {k: spec.check(chk, _join(name, k), value[k]) for k, spec in self.fields.items()}
        for k, (spec, default) in self.optional.items():
            out[k] = spec.check(chk, _join(name, k), value[k]) if k in value else default
        return out


@dataclass(frozen=True)
class Custom:
    """Any other check: ``fn(chk, name, value) -> value``."""

    fn: Callable[[Loaded, str, Any], Any]

    def check(self, chk: Loaded, name: str, value: Any) -> Any:
        return self.fn(chk, name, value)


def checked(where: str, state: Any, schema: Spec) -> Any:
    """``state`` checked against ``schema``; a SaveFileError ``"<where>: ..."`` otherwise."""
    return schema.check(Loaded(where), "", state)


def generator_state(chk: Loaded, name: str, value: Any, like: np.random.Generator) -> dict[str, Any]:
    """A saved ``bit_generator.state`` that ``like``'s bit generator accepts (the same kind,
    a well-formed state): NumPy's own check, turned into a SaveFileError."""
    gen = chk.generator(value, name)
    kind, want = type(gen.bit_generator).__name__, type(like.bit_generator).__name__
    if kind != want:
        raise chk.fail(f"{name!r} is the state of a {kind} generator; this env's generator is a {want}")
    return dict(gen.bit_generator.state)


# ---------------------------------------------------------------------------------------- the kick
@functools.lru_cache(maxsize=8)
def kick_schema(p: Any) -> Record:
    """The state of :class:`~fuzzyrl.envs.kick.env.RoboCupKickEnv` with server parameters
    ``p``: the ball (every position within 1 km, every speed at most the server's
    ``ball_speed_max``; the env checks that a held ball is in the kickable area), the kicks
    so far and the last info."""
    far = 1000.0
    speed = p.ball_speed_max * (1.0 + 1e-9)
    info = Record({
        "distance": Real(0.0, math.hypot(far, far)), "angle": Real(-180.0, 180.0), "speed_error": Real(0.0, far),
        "direction_error": Real(0.0, 180.0), "ball_speed": Real(0.0, far), "kicks": COUNT, "success": Flag(),
        "kickable": Flag(),
    })  # fmt: skip
    return Record({"ball_pos": Array((2,), Real(-far, far)), "ball_vel": Array((2,), Real(-speed, speed)),
                   "kicks": COUNT, "done": Flag(), "info": info})  # fmt: skip


# ---------------------------------------------------------------------------------------- robots
def robot_schema(env: Any, max_path: int) -> Record:
    """The state of a :class:`~fuzzyrl.envs.robot.base.RobotEnv`: the pose inside the field,
    the heading in [−π, π], the path (at most ``max_path`` points inside the field), the
    counters, the errors and the readings within their ranges."""
    w = env.world
    xy = Items((Real(0.0, float(w.width)), Real(0.0, float(w.height))))
    diag = math.hypot(float(w.width), float(w.height))
    return Record({
        "pose": Items((Real(0.0, float(w.width)), Real(0.0, float(w.height)), Real(-math.pi, math.pi))),
        "path": Seq(xy, max_length=max_path), "steps": COUNT, "collisions": COUNT, "collided": Flag(),
        "reached": Flag(), "e_pos": Real(0.0, diag), "e_ang": Real(-math.pi, math.pi),
        "distances": Array((3,), Real(0.0, float(env.params.max_range))),
    })  # fmt: skip


# ---------------------------------------------------------------------------------------- soccer
def _soccer_codes() -> Any:
    from fuzzyrl.envs.soccer import codes

    return codes


@functools.lru_cache(maxsize=8)
def match_schema(params: Any, tick_start: bool = True) -> Record:
    """The state of a Simple Soccer match (:meth:`.SoccerGame.get_state`, the format of the
    compiled match too).  Player numbers (controlling, supporting, receiver, closest) are −1
    or a member of that team; a message's receiver is a player, its requester a player; the
    state codes are a field player's or a keeper's by the row; home regions index the pitch's
    regions; coordinates lie within the pitch extended by its width and height on every side,
    speeds are at most one pitch width a tick, headings are unit vectors; counters are
    non-negative.  With ``tick_start``: the state at the start of the tick that a pending
    decision replays (the same schema, no decision pending, and its generator)."""
    from fuzzyrl.envs.soccer.compiled import layout as lay
    from fuzzyrl.envs.soccer.geometry import Pitch

    c = _soccer_codes()
    pt = Pitch.from_params(params)
    w, h = pt.right - pt.left, pt.bottom - pt.top
    x, y = Real(pt.left - w, pt.right + w), Real(pt.top - h, pt.bottom + h)
    point = Items((x, y))
    v = Real(-w, w)
    n, size = c.N_PLAYERS, c.TEAM_SIZE
    field_states = (c.WAIT, c.RETURN_HOME, c.CHASE_BALL, c.KICK_BALL, c.DRIBBLE, c.RECEIVE_BALL, c.SUPPORT_ATTACKER)
    keeper_states = (c.TEND_GOAL, c.KEEPER_RETURN_HOME, c.INTERCEPT_BALL, c.PUT_BALL_BACK)
    role_state = {True: OneOf(keeper_states, "a keeper's state, one of"),
                  False: OneOf(field_states, "a field player's state, one of")}  # fmt: skip
    player = Int(0, n - 1)

    def member(t: int) -> OneOf:
        return OneOf((-1, *range(t * size, (t + 1) * size)), f"-1 (none) or a player of team {t}:")

    def heading(chk: Loaded, name: str, value: Any) -> list[float]:
        hx, hy = Items((Real(-2.0, 2.0), Real(-2.0, 2.0))).check(chk, name, value)
        if abs(math.hypot(hx, hy) - 1.0) > 1e-6:
            raise chk.fail(f"{name!r} = {[hx, hy]!r} is not a unit vector (a heading)")
        return [hx, hy]

    def message(pending: bool) -> Custom:
        kinds = (c.MSG_RECEIVE_BALL, c.MSG_PASS_TO_ME, c.MSG_SUPPORT_ATTACKER, c.MSG_WAIT)
        msg = OneOf(kinds if pending else tuple(c.MESSAGE_NAMES), "a message code, one of")

        def one(chk: Loaded, name: str, value: Any) -> list[Any]:
            row = _as_list(chk, name, value)
            if len(row) != (4 if pending else 3):
                raise chk.fail(f"{name!r} has {len(row)} entries; expected [player, message, extra"
                               f"{', state' if pending else ''}]")  # fmt: skip
            r = player.check(chk, f"{name}[0]", row[0])
            m = msg.check(chk, f"{name}[1]", row[1])
            if m == c.MSG_RECEIVE_BALL:
                extra: Any = tuple(point.check(chk, f"{name}[2]", row[2]))
            elif m == c.MSG_PASS_TO_ME:
                extra = player.check(chk, f"{name}[2]", row[2])
            elif row[2] is not None:
                raise chk.fail(f"{name}[2] = {brief(row[2])}: a {c.MESSAGE_NAMES[m]} message carries nothing (null)")
            else:
                extra = None
            out = [r, m, extra]
            if pending:
                out.append(Int(0, 127).check(chk, f"{name}[3]", row[3]))
            return out

        return Custom(one)

    k_kicks, k_goals = len(c.KICK_NAMES), len(c.SCORER_NAMES)
    fields: dict[str, Spec] = {
        "pos": Array((n, 2), lambda at: x if at[1] == 0 else y),
        "vel": Array((n, 2), v),
        "heading": Seq(Custom(heading), length=n),
        "target": Array((n, 2), lambda at: x if at[1] == 0 else y),
        "max_speed": Array((n,), Real(0.0, max(params.max_speed_with_ball, params.max_speed_without_ball))),
        "steer": Array((n,), Int(0, 15)),
        "state": Array((n,), lambda at: role_state[at[0] % size == 0]),
        "home": Array((n,), Int(0, len(pt.region_rects) - 1)),
        "next_kick": Array((n,), Real(0.0, float(MAX_COUNT))),
        "ball": Items((x, y)),
        "ball_vel": Items((v, v)),
        "team_state": Array((2,), OneOf(tuple(range(len(c.TEAM_STATE_NAMES))), "a team state, one of")),
        "support_spot": Array((2, 2), lambda at: x if at[1] == 0 else y),
        "controlling": Items((member(0), member(1))),
        "supporting": Items((member(0), member(1))),
        "receiver": Items((member(0), member(1))),
        "closest": Items((member(0), member(1))),
        "has_spot": Seq(Flag(bits=True), length=2),
        "spot_next_tick": Seq(COUNT, length=2),
        "score": Seq(COUNT, length=2),
        "tick_count": COUNT,
        "keeper_hold_since": COUNT,
        "kickoff_since": COUNT,
        "game_on": Flag(),
        "keeper_has_ball": Flag(),
        "queue": Seq(message(False), max_length=lay.QUEUE_CAPACITY),
        "pending": Seq(message(True), max_length=0 if not tick_start else 1),
    }
    optional: dict[str, tuple[Spec, Any]] = {  # counters older saves lack
        "kicks": (Array((2, k_kicks), COUNT), [[0] * k_kicks, [0] * k_kicks]),
        "goals_by": (Array((2, k_goals), COUNT), [[0] * k_goals, [0] * k_goals]),
        "rest_ticks": (COUNT, 0), "last_kicker": (Int(-1, n - 1), -1), "ticks_since_kick": (COUNT, 0),
        "longest_without_kick": (COUNT, 0), "stalls": (COUNT, 0), "loose_balls": (COUNT, 0),
        "dropped_messages": (COUNT, 0),
    }  # fmt: skip
    if tick_start:
        start = match_schema(params, tick_start=False)
        start_rng = Custom(lambda chk, name, value: generator_state(chk, name, value, np.random.default_rng(0)))
        with_rng = Record({**start.fields, "rng": start_rng}, start.optional)
        optional["tick_start"] = (with_rng, None)
        optional["answers"] = (Seq(Int(0, 127), max_length=lay.ANSWER_CAPACITY), [])
    return Record(fields, optional)


def check_match_state(d: Any, params: Any, handlers: list[Any], where: str) -> dict[str, Any]:
    """A match state (see :func:`match_schema`), checked, with the relations between entries:
    a pending decision belongs to a field player whose handler is external and comes with the
    tick start it replays from; no tick start without one."""
    return _match(Loaded(where), "", d, params, handlers)


def _match(chk: Loaded, name: str, d: Any, params: Any, handlers: list[Any]) -> dict[str, Any]:
    from fuzzyrl.envs.soccer.codes import EXTERNAL

    out: dict[str, Any] = match_schema(params).check(chk, name, d)
    pending, start = out["pending"], out["tick_start"]
    at = _join(name, "")
    if pending:
        i = pending[0][0]
        if not (isinstance(handlers[i], str) and handlers[i] == EXTERNAL):
            raise chk.fail(f"'{at}pending[0][0]' = {i}: player {i} is not a decision point of this match "
                           "(its handler is not external)")  # fmt: skip
        if start is None:
            raise chk.fail(f"a decision is pending but '{at}tick_start' (the state it replays from) is missing")
    elif start is not None or out["answers"]:
        raise chk.fail(f"'{at}tick_start' and '{at}answers' belong to a pending decision; none is pending")
    if start is not None and start["tick_count"] + 1 != out["tick_count"]:
        raise chk.fail(f"'{at}tick_start.tick_count' = {start['tick_count']} is not the tick before "
                       f"'{at}tick_count' = {out['tick_count']}")  # fmt: skip
    return out


def check_soccer_env_state(d: Any, params: Any, handlers: list[Any], rng: np.random.Generator,
                           where: str = "SimpleSoccerEnv state") -> dict[str, Any]:  # fmt: skip
    """The state of :class:`~fuzzyrl.envs.soccer.env.SimpleSoccerEnv`: the match (or none),
    the generator (of the env's kind), the episode's first tick (not after the match's tick),
    the last observation (a sensor code 0–127) and the carried reward."""
    chk = Loaded(where)
    schema = Record({
        "game": Maybe(Custom(lambda c, name, value: _match(c, name, value, params, handlers))),
        "rng": Custom(lambda c, name, value: generator_state(c, name, value, rng)),
        "episode_start": COUNT, "state": Int(0, 127),
    }, {"carry": (Real(-float(MAX_COUNT), float(MAX_COUNT)), 0.0)})  # fmt: skip
    out: dict[str, Any] = schema.check(chk, "", d)
    if out["game"] is not None and out["episode_start"] > out["game"]["tick_count"]:
        raise chk.fail(f"'episode_start' = {out['episode_start']} is after the match's tick "
                       f"{out['game']['tick_count']}")  # fmt: skip
    return out
