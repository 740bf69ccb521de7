"""The Gymnasium face of Simple Soccer: an RL player at the field players' message handler."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np
from gymnasium import spaces

from fuzzyrl.envs.actions import discrete_action, need_reset
from fuzzyrl.envs.soccer import decision as dp
from fuzzyrl.envs.soccer.compiled.layout import T_SCORE
from fuzzyrl.envs.soccer.game import EXTERNAL, N_PLAYERS, RED, TEAM_SIZE, Handler, SoccerGame
from fuzzyrl.envs.soccer.params import TICKS_PER_SECOND, SoccerParams
from fuzzyrl.envs.soccer.render import render_ansi, render_rgb
from fuzzyrl.envs.state_checks import check_soccer_env_state
from fuzzyrl.envs.window import WindowedEnv
from fuzzyrl.errors import ConfigError
from fuzzyrl.validation import check_choice

ENGINES = ("compiled", "python")  # one engine: "python" (the former reference) names the same match
Match = SoccerGame
DECISION_WAIT_LIMIT = 100  # × max_episode_ticks: how long to wait for the learners' next decision


def learner_players(team: int, learners: str | int | list[int]) -> list[int]:
    """Player indices of the learning field players: ``"team"`` = the four field players,
    an int 1–4 = that field player of ``team`` (1–2 attackers, 3–4 defenders), or a list."""
    if learners == "team":
        return [team * TEAM_SIZE + k for k in range(1, TEAM_SIZE)]
    ks: list[Any] = [learners] if isinstance(learners, int) else list(learners)
    if not ks or any(not isinstance(k, int) or not 1 <= k < TEAM_SIZE for k in ks):
        raise ConfigError(f"learners={learners!r}: expected 'team', a field player 1–4 or a list of them")
    return [team * TEAM_SIZE + int(k) for k in ks]


def make_handlers(external: list[int], opponent: Handler, team: int) -> list[Handler]:
    """EXTERNAL for the learners, ``opponent`` for the other team's field players, default else."""
    handlers: list[Handler] = [None] * N_PLAYERS
    for i in range(N_PLAYERS):
        if i // TEAM_SIZE != team:
            handlers[i] = opponent
    for i in external:
        handlers[i] = EXTERNAL
    return handlers


def new_match(engine: str, rng: np.random.Generator, params: SoccerParams, handlers: list[Handler]) -> Match:
    """The match (:class:`.SoccerGame`; both ``engine`` names give the same one)."""
    return SoccerGame(rng, params, handlers)


def check_engine(engine: str, opponent: Handler, where: str) -> None:
    check_choice("engine", engine, ENGINES, where=where)
    if opponent is not None and not isinstance(opponent, dp.TablePolicy) and not callable(opponent):
        raise ConfigError(f"{where}: opponent={opponent!r}; give None, a decision.TablePolicy (random_policy, "
                          "table_policy(...)) or a policy (state, game, player) -> mask")  # fmt: skip


def advance_to_decision(game: Match, team_goal: int, limit: int, goal_ends: bool,
                        on_tick: Callable[[], Any] | None = None) -> tuple[float, bool, bool]:  # fmt: skip
    """Play until a decision is pending, ``team_goal`` scores (when ``goal_ends``) or ``limit``
    ticks have passed; returns (reward: +1 per goal of ``team_goal``, −1 per goal against;
    stopped at that goal; out of ticks).  With ``on_tick`` the match is played one tick at a
    time and ``on_tick()`` called after each (a window that shows every tick)."""
    reward, start = 0.0, game.tick_count
    while not game.decision_pending():
        left = limit - (game.tick_count - start)
        if left <= 0:
            return reward, False, True
        _, scored = game.run_until(left if on_tick is None else 1, stop_on_goal=True)
        if on_tick is not None:
            on_tick()
        if scored == team_goal:
            reward += 1.0
            if goal_ends:
                return reward, True, False
        elif scored >= 0:
            reward -= 1.0
    return reward, False, False


class SimpleSoccerEnv(WindowedEnv[np.int64, int]):
    """
    Simple Soccer (Buckland 2005, ch. 4) with an RL player at the field players' message
    handler, as in Costello (2007 §4.2.3, Appendix B).

    ## Description
    Two teams of a keeper and four field players play on a 660 × 360 px pitch at 60 ticks
    per second, driven by Buckland's team and player state machines.  Whenever a learning
    field player receives a message (ReceiveBall, SupportAttacker, Wait, PassToMe) in open play
    the game pauses and the agent chooses how the player reacts; GoHome stays an environment
    rule, and before a kick-off there are no decisions.  The action takes effect as if the
    handler had answered when the message arrived (the tick is replayed with it), so the game
    plays as with Buckland's immediate handlers.
    One step is one such decision; the game runs between decisions.  By default the four
    red field players share the decision point (the thesis's learner team, one Q-table).

    ## Action Space
    `Discrete(128)`: a 7-bit mask, most significant bit first: switch to ReceiveBall (64),
    steer to the support spot (32), switch to SupportAttacker (16), switch to Wait (8), find
    support (4), pass to the requester (2, only on PassToMe with the ball kickable), go to the
    receiving position (1, only on ReceiveBall).  Invalid components do nothing.  With
    `params=SoccerParams(act_semantics="thesis")` the number is read as the thesis's `act`
    does (`toVect` without leading zeros: every action but 0 begins with the switch to
    ReceiveBall; state switches exit and re-enter; the pass needs only the PassToMe message).
    With `actions=4`: `Discrete(4)`, the default handler's four branches: 0 receive, 1 support,
    2 wait, 3 accept the pass request (see `fuzzyrl.envs.soccer.decision`; our design, the
    thesis does not name its four), or the four component masks of `macro_actions`.

    ## Observation Space
    `Discrete(128)`: 7 booleans, most significant first: in SupportAttacker (64), team has
    no receiver (32), ball within kicking range (16), message = ReceiveBall (8),
    SupportAttacker (4), Wait (2), PassToMe (1).

    ## Starting State
    `reset(seed=...)` starts a new match (players at their home regions, ball on the centre
    spot); `reset()` without a seed continues the match after the learner's goal (the
    thesis's long run of 727 goals), unless `continue_match=False`.  The first observation
    is always a real decision of the learners (a message bit set): `reset()` plays on to it.

    ## Rewards
    | event | reward |
    |-------|--------|
    | the learner's team scores | +1 |
    | the learner's team concedes | −1 |
    | otherwise | 0 |

    A goal conceded between the learners' goal and their next decision (while `reset()` plays
    on to it) is not lost: its −1 is added to the next step's reward (`info["carried_reward"]`
    of `reset()` says how much).

    ## Episode End
    Terminated when the learner's team scores (`goal_ends_episode=True`, the Gymnasium way:
    no bootstrap from the goal).  With `goal_ends_episode=False` (the thesis's learner, which
    updates at its next decision) the goal's +1 is the reward of the step and the episode goes
    on: the step's next observation is the first decision after the kick-off.  Truncated after
    `max_episode_ticks` game ticks without the learners' goal (default 10 minutes of play); the
    observation that comes with a truncation is the learners' next decision (never one without
    a message), and goals scored on the way to it count in the next step's reward.  Only a
    stalled match (no kick for `max_episode_ticks`, `info["stalled"]`) truncates with an
    observation without a message; `reset()` then starts a new match.

    ## Information
    `reset()` and `step()` return `{"goals_scored": g, "goals_conceded": c, "ticks": t,
    "stalled": b, "carried_reward": r}`: the learner team's goals for and against since the
    match began, the match's tick, whether no kick happened for `max_episode_ticks` ticks (a
    frozen match; never seen in this version), and the reward of goals scored after a
    truncation and before the learners' next decision, which the next `step()` adds to its
    reward (so no goal is lost).

    ## Arguments
    | argument | default | meaning |
    |----------|---------|---------|
    | `render_mode` | `None` | `"rgb_array"` (400 × 700 × 3, at the decision), `"rgb_array_list"`, `"ansi"`, `"human"` |
    | `actions` | `128` | `128` (7-bit masks) or `4` (the default's branches) |
    | `learners` | `"team"` | `"team"`, a field player 1–4, or a list of them |
    | `team` | `0` | the learners' team, 0 red (left goal) or 1 blue |
    | `opponent` | `None` | the other team's handler: `None` scripted, or a policy |
    | `max_episode_ticks` | `36000` | truncation, in ticks |
    | `continue_match` | `True` | `reset()` without a seed keeps playing the same match |
    | `params` | `None` | a `SoccerParams` to change the game's numbers |
    | `engine` | `"compiled"` | kept for older configs: `"compiled"` and `"python"` give the same match |
    | `goal_ends_episode` | `True` | `False`: the thesis's bootstrap from the decision after the goal |
    | `macro_actions` | `None` | with `actions=4`: four other 7-bit component masks as the macro actions |

    `"human"` shows a pygame window, every tick.  `"rgb_array_list"`: `render()` returns every
    tick's picture since its last call; `fuzzyrl.envs.soccer.video.RecordEveryTick` (a
    `RecordVideo` that keeps a list's frames) makes a video of every tick.

    ## References
    M. Buckland, *Programming Game AI by Example*, Wordware, 2005, ch. 4.
    D. Costello, *The Application of Reinforcement Learning to the Simple Soccer Game*,
    MSc thesis, NUI Galway, 2007, §4.2.3 and Appendix B.

    ## Version History
    - v0: initial version; the compiled engine, `goal_ends_episode`, `info["stalled"]`, carried
      rewards and the book's behaviours (`SoccerParams` switches) came later in v0.
    """

    metadata = {"render_modes": ["rgb_array", "rgb_array_list", "ansi", "human"], "render_fps": TICKS_PER_SECOND}

    def __init__(
        self, render_mode: str | None = None, actions: int = 128, learners: str | int | list[int] = "team",
        team: int = RED, opponent: Handler = None, max_episode_ticks: int = 36_000, continue_match: bool = True,
        params: SoccerParams | None = None, engine: str = "compiled", goal_ends_episode: bool = True,
        macro_actions: tuple[int, int, int, int] | None = None,
    ) -> None:  # fmt: skip
        where = "SimpleSoccerEnv"
        if actions not in (128, 4):
            raise ConfigError(f"{where}: actions={actions!r} is not allowed; choose one of 128, 4")
        if macro_actions is not None:
            macros = list(macro_actions) if isinstance(macro_actions, (list, tuple)) else []
            if (actions != 4 or len(macros) != 4
                    or any(isinstance(m, bool) or not isinstance(m, (int, np.integer)) or not 0 <= m < 128
                           for m in macros)):  # fmt: skip
                raise ConfigError(f"{where}: macro_actions={macro_actions!r} must be four 7-bit component masks "
                                  "(integers 0–127), with actions=4")  # fmt: skip
            macro_actions = (int(macros[0]), int(macros[1]), int(macros[2]), int(macros[3]))
        self.macro_actions = macro_actions
        if team not in (0, 1):
            raise ConfigError(f"{where}: team={team!r} is not allowed; choose one of 0 (red), 1 (blue)")
        if render_mode is not None:
            check_choice("render_mode", render_mode, tuple(self.metadata["render_modes"]), where=where)
        if isinstance(max_episode_ticks, bool) or not isinstance(max_episode_ticks, int) or max_episode_ticks < 1:
            raise ConfigError(f"{where}: max_episode_ticks={max_episode_ticks!r} must be an integer ≥ 1")
        check_engine(engine, opponent, where)
        self.render_mode = render_mode
        self.n_actions = actions
        self.team = team
        self.learners = learner_players(team, learners)
        self.opponent = opponent
        self.max_episode_ticks = max_episode_ticks
        self.continue_match = continue_match
        self.params = params or SoccerParams()
        self.engine = engine
        self.goal_ends_episode = bool(goal_ends_episode)
        self.observation_space = spaces.Discrete(dp.N_STATES)
        self.action_space = spaces.Discrete(actions)  # type: ignore[assignment]
        self.game: Match | None = None
        self._tick_frames: list[np.ndarray] = []  # rgb_array_list: every tick's picture since the last render()
        self._state = 0
        self._episode_start = 0
        self._carry = 0.0

    # -------------------------------------------------------------- helpers
    def _new_game(self) -> Match:
        return new_match(self.engine, self.np_random, self.params, make_handlers(self.learners, self.opponent,
                                                                                   self.team))  # fmt: skip

    def _info(self) -> dict[str, Any]:
        g = self.game
        assert g is not None
        score = g.A.team[:, T_SCORE].tolist()  # both at once: this runs every decision
        return {"goals_scored": int(score[self.team]), "goals_conceded": int(score[1 - self.team]),
                "ticks": g.tick_count, "stalled": self._stalled(), "carried_reward": self._carry}  # fmt: skip

    def _play_to_decision(self) -> float:
        """Play on until the learners' next decision; the reward of the goals on the way.  Stops
        early in a stalled match (no kick for ``max_episode_ticks``: ``info["stalled"]``)."""
        g = self.game
        assert g is not None
        reward, start = 0.0, g.tick_count
        while not g.decision_pending() and not self._stalled():
            r, _, _ = advance_to_decision(g, self.team, self.max_episode_ticks, False, self._on_tick())
            reward += r
            if g.tick_count - start >= DECISION_WAIT_LIMIT * self.max_episode_ticks:
                break  # no decision for the learners in all that time: a stall too
        return reward

    def _on_tick(self) -> Callable[[], Any] | None:
        """In human mode the window shows every tick, in ``rgb_array_list`` mode every tick's
        picture is kept (the match is played one tick at a time)."""
        if self.render_mode == "rgb_array_list":
            return self._keep_frame
        return self.render if self.render_mode == "human" else None

    def _keep_frame(self) -> None:
        assert self.game is not None
        self._tick_frames.append(render_rgb(self.game))

    def _stalled(self) -> bool:
        g = self.game
        return g is not None and int(g.ticks_since_kick) >= self.max_episode_ticks

    def _observe(self) -> np.int64:
        g = self.game
        assert g is not None
        first = g.first_decision()
        self._state = first[2] if first is not None else g.decision_state(self.learners[0], 0)
        return np.int64(self._state)

    # -------------------------------------------------------------- Gymnasium API
    def reset(self, *, seed: int | None = None,
              options: dict[str, Any] | None = None) -> tuple[np.int64, dict[str, Any]]:  # fmt: skip
        if self.game is not None:
            _ = self.game.rng  # a compiled match hands its draws back to the env's generator
        super().reset(seed=seed)
        new = (seed is not None or self.game is None or not self.continue_match or self._stalled()
               or bool((options or {}).get("new_match")))  # fmt: skip
        if new:
            self.game = self._new_game()
            self._carry = 0.0
        assert self.game is not None
        if self.render_mode == "rgb_array_list":
            self._tick_frames = []
            self._keep_frame()
        self._episode_start = self.game.tick_count
        self._carry += self._play_to_decision()
        info = self._info()
        self.render_if_human()  # a decision can change the picture without a tick
        return self._observe(), info

    def step(self, action: int) -> tuple[np.int64, float, bool, bool, dict[str, Any]]:
        g = self.game
        if g is None:
            raise need_reset("SimpleSoccerEnv")
        a = discrete_action("SimpleSoccerEnv", action, self.n_actions)
        if g.decision_pending():
            if self.n_actions == 128:
                mask = dp.act_components(a, self.params.act_semantics)
            elif self.macro_actions is not None:
                mask = self.macro_actions[a]
            else:
                mask = dp.four_action_mask(a, self._state)
            g.decide(mask)
        left = self.max_episode_ticks - (g.tick_count - self._episode_start)
        reward, terminated, truncated = advance_to_decision(g, self.team, left, self.goal_ends_episode, self._on_tick())
        reward += self._carry
        self._carry = 0.0
        if truncated:  # the observation is the learners' next decision; goals on the way count next
            self._carry = self._play_to_decision()
        self.render_if_human()  # a decision can change the picture without a tick
        return self._observe(), reward, terminated, truncated, self._info()

    def render(self) -> Any:
        if self.game is None:
            return None
        if self.render_mode == "rgb_array_list":  # every tick since the last call (Gymnasium's *_list modes)
            frames, self._tick_frames = self._tick_frames, []
            return frames
        if self.render_mode in ("rgb_array", "human"):
            return self.present(render_rgb(self.game))
        if self.render_mode == "ansi":
            return render_ansi(self.game)
        return None

    # -------------------------------------------------------------- checkpoints
    def get_state(self) -> dict[str, Any]:
        """The match and the generator, JSON-ready."""
        rng = self.game.rng if self.game is not None else self.np_random  # brings the compiled match's draws in
        return {
            "game": None if self.game is None else self.game.get_state(),
            "rng": rng.bit_generator.state,
            "episode_start": self._episode_start,
            "state": self._state,
            "carry": self._carry,
        }

    def set_state(self, d: dict[str, Any]) -> None:
        """Restore :meth:`get_state`; every entry is checked first (a SaveFileError naming it)."""
        handlers = make_handlers(self.learners, self.opponent, self.team)
        d = check_soccer_env_state(d, self.params, handlers, self.np_random)
        self.np_random.bit_generator.state = d["rng"]
        if d["game"] is None:
            self.game = None
        else:
            self.game = self._new_game()
            self.game.set_state(d["game"], trusted=True)
        self._episode_start = int(d["episode_start"])
        self._state = int(d["state"])
        self._carry = float(d.get("carry", 0.0))
