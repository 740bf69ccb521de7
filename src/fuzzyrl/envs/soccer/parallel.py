"""The PettingZoo face of Simple Soccer: several learning field players at once."""

from __future__ import annotations

import functools
from typing import Any

import numpy as np
from gymnasium import spaces
from pettingzoo import ParallelEnv

from fuzzyrl.envs.actions import discrete_action, need_reset
from fuzzyrl.envs.soccer import decision as dp
from fuzzyrl.envs.soccer.env import Match, check_engine, learner_players, new_match
from fuzzyrl.envs.soccer.game import EXTERNAL, N_PLAYERS, TEAM_SIZE, Handler, team_of
from fuzzyrl.envs.soccer.params import TICKS_PER_SECOND, SoccerParams
from fuzzyrl.envs.soccer.render import render_ansi, render_rgb
from fuzzyrl.envs.window import HumanWindow
from fuzzyrl.errors import ActionError, ConfigError
from fuzzyrl.validation import check_choice

TEAM_NAMES = ("red", "blue")


def agent_name(player: int) -> str:
    return f"{TEAM_NAMES[team_of(player)]}_{player % TEAM_SIZE}"


class SimpleSoccerParallelEnv(HumanWindow, ParallelEnv):
    """Simple Soccer with one agent per learning field player (names ``red_1`` … ``blue_4``).

    Observations (NumPy integers), actions and rewards are those of
    :class:`~fuzzyrl.envs.soccer.env.SimpleSoccerEnv` per player; ``engine`` as there.
    Decisions come one at a time, in the game's order (each answered as its message is
    delivered, see :meth:`.SoccerGame.decide`): a step answers the pending decision with its
    agent's action; the other agents see their sensors with no message bit and their actions
    are ignored (``info["deciding"]`` says who decides).  Rewards: +1 to an agent when its team
    scores, −1 when it concedes.  The episode ends for every agent when a team with learners scores; truncation after
    ``max_episode_ticks`` ticks.  ``reset()`` without a seed continues the match.
    ``render_mode="human"`` shows every tick in a pygame window (the ``render`` extra), as
    :class:`~fuzzyrl.envs.soccer.env.SimpleSoccerEnv` does.
    """

    metadata = {"render_modes": ["rgb_array", "ansi", "human"], "name": "simple_soccer_v0",
                "render_fps": TICKS_PER_SECOND}  # fmt: skip

    def __init__(
        self, render_mode: str | None = None, red: str | int | list[int] | None = "team",
        blue: str | int | list[int] | None = None, actions: int = 128, max_episode_ticks: int = 36_000,
        params: SoccerParams | None = None, engine: str = "compiled",
    ) -> None:  # fmt: skip
        if actions not in (128, 4):
            raise ConfigError(f"SimpleSoccerParallelEnv: actions={actions!r}; choose 128 or 4")
        where = "SimpleSoccerParallelEnv"
        check_engine(engine, None, where)
        if render_mode is not None:
            check_choice("render_mode", render_mode, tuple(self.metadata["render_modes"]), where=where)
        if isinstance(max_episode_ticks, bool) or not isinstance(max_episode_ticks, int) or max_episode_ticks < 1:
            raise ConfigError(f"{where}: max_episode_ticks={max_episode_ticks!r} must be an integer ≥ 1")
        self.engine = engine
        players = (learner_players(0, red) if red is not None else []) + (
            learner_players(1, blue) if blue is not None else []
        )
        if not players:
            raise ConfigError("SimpleSoccerParallelEnv: red=None and blue=None leave no learning player")
        self.players = players
        self.possible_agents = [agent_name(i) for i in players]
        self._player_of = dict(zip(self.possible_agents, players, strict=True))
        self.n_actions = actions
        self.render_mode = render_mode
        self.max_episode_ticks = max_episode_ticks
        self.params = params or SoccerParams()
        self.learning_teams = sorted({team_of(i) for i in players})
        self.game: Match | None = None
        self.agents: list[str] = []
        self._rng = np.random.default_rng()
        self._episode_start = 0

    @functools.cache  # noqa: B019
    def observation_space(self, agent: str) -> spaces.Discrete:
        return spaces.Discrete(dp.N_STATES)

    @functools.cache  # noqa: B019
    def action_space(self, agent: str) -> spaces.Discrete:
        return spaces.Discrete(self.n_actions)

    def _handlers(self) -> list[Handler]:
        handlers: list[Handler] = [None] * N_PLAYERS
        for i in self.players:
            handlers[i] = EXTERNAL
        return handlers

    def _observe(self) -> tuple[dict[str, np.int64], dict[str, dict[str, Any]]]:
        g = self.game
        assert g is not None
        obs = {a: np.int64(g.decision_state(self._player_of[a], 0)) for a in self.agents}
        deciding = set()
        first = g.first_decision()
        if first is not None:
            a = agent_name(first[0])
            obs[a] = np.int64(first[2])
            deciding.add(a)
        infos = {a: {"goals_scored": int(g.score[team_of(self._player_of[a])]),
                     "goals_conceded": int(g.score[1 - team_of(self._player_of[a])]),
                     "deciding": a in deciding} for a in self.agents}  # fmt: skip
        return obs, infos

    def reset(self, seed: int | None = None, options: dict[str, Any] | None = None) -> tuple[dict, dict]:
        if seed is not None:
            self._rng = np.random.default_rng(seed)
        if seed is not None or self.game is None or bool((options or {}).get("new_match")):
            self.game = new_match(self.engine, self._rng, self.params, self._handlers())
        self.agents = list(self.possible_agents)
        self._episode_start = self.game.tick_count
        self._advance()
        self.render_if_human()  # a decision can change the picture without a tick
        return self._observe()

    def _advance(self) -> tuple[list[int], bool]:
        g = self.game
        assert g is not None
        goals: list[int] = []
        while not g.decision_pending():
            left = self.max_episode_ticks - (g.tick_count - self._episode_start)
            if left <= 0:
                return goals, True
            human = self.render_mode == "human"
            _, scored = g.run_until(1 if human else left, stop_on_goal=True)
            if human:  # the window shows every tick
                self.render()
            if scored >= 0:
                goals.append(scored)
                if scored in self.learning_teams:
                    return goals, False
        return goals, False

    def step(self, actions: dict[str, int]) -> tuple[dict, dict, dict, dict, dict]:
        """Every given action must be in its agent's space (names of live agents only); the
        deciding agent's action is required."""
        g = self.game
        if g is None:
            raise need_reset(type(self).__name__)
        where = type(self).__name__
        if not isinstance(actions, dict):
            raise ActionError(f"{where}.step: actions must be a dict of agent name → action, not {actions!r:.60}")
        for name, act in actions.items():
            if name not in self.agents:
                raise ActionError(f"{where}.step: {name!r} is not a live agent; live: {self.agents}")
            discrete_action(f"{where}[{name!r}]", act, self.n_actions)
        first = g.first_decision()
        if first is not None:
            i, _, state = first
            name = agent_name(i)
            if name not in actions:
                raise ActionError(f"{where}.step: {name!r} decides now (infos[{name!r}]['deciding']) and has no "
                                  "action in the actions given")  # fmt: skip
            act = discrete_action(f"{where}[{name!r}]", actions[name], self.n_actions)
            g.decide(dp.act_components(act, g.params.act_semantics) if self.n_actions == 128
                     else dp.four_action_mask(act, state))  # fmt: skip
        goals, truncated = self._advance()
        obs, infos = self._observe()
        rewards = {}
        for a in self.agents:
            t = team_of(self._player_of[a])
            rewards[a] = float(sum(1 if s == t else -1 for s in goals))
        done = any(s in self.learning_teams for s in goals)
        terms = {a: done for a in self.agents}
        truncs = {a: truncated and not done for a in self.agents}
        if done or truncated:
            self.agents = []
        self.render_if_human()
        return obs, rewards, terms, truncs, infos

    def render(self) -> Any:
        if self.game is None:
            return None
        if self.render_mode in ("rgb_array", "human"):
            return self.present(render_rgb(self.game))
        if self.render_mode == "ansi":
            return render_ansi(self.game)
        return None

    def close(self) -> None:
        self.close_window()


def parallel_env(**kwargs: Any) -> SimpleSoccerParallelEnv:
    """The PettingZoo parallel env (arguments of :class:`SimpleSoccerParallelEnv`)."""
    return SimpleSoccerParallelEnv(**kwargs)
