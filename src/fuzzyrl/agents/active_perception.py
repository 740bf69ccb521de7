"""Active perception with a perceptual cycle: Whitehead & Ballard's Lion algorithm (RL survey §5).

The agent's sensory-motor system has a configuration ``C``; perception
``P: S_e × C → S_i`` maps the world state to an internal representation.  Through one
configuration several world states look alike (perceptual aliasing), which "introduces
local maxima in the evaluation function" and confuses a plain learner.  The survey's
remedy is a *perceptual cycle* that "identifies the correct (unambiguous) representation
for the perceived world state from an entire set of candidate representations" before the
overt action.  We implement it as Whitehead & Ballard's (1991) Lion algorithm:

1. **perceptual cycle** — run the perceptual actions: for every configuration ``c`` form
   ``s_c = P(s_e, c)``; the candidate set is ``{(c, s_c)}``.  The *lion* is the candidate
   whose best action value ``max_a Q(c, s_c, a)`` is largest (ties at random).  No world
   time passes (perceptual actions change only ``C``; the motor function M is the identity).
2. **overt action** — the exploration policy (ε-greedy by default) over the lion's row.
3. **update** — with ``U(s'_e) = max_c max_a Q(c, P(s'_e, c), a)`` (0 when terminal) the
   target is ``y = r + γ U``.  If ``y`` is below the lion's ``Q(lion, a)`` the lion has
   *over-estimated*: in a deterministic world with non-negative rewards and ``Q = 0`` at
   the start, a consistent (unambiguous) representation's estimates only rise, so a fall
   reveals an aliased one, and its ``Q(lion, a)`` is reset to 0 (suppressed).  Otherwise
   the lion takes the Q-learning step ``Q ← Q + α (y − Q)``.  Every other candidate whose
   ``Q(c, s_c, a)`` exceeds ``y`` is suppressed too, so an aliased representation cannot
   later win the cycle on a stale estimate.

Suppressions are counted per internal state (:attr:`ActivePerception.suppressions`): the
"value fluctuations" that mark a representation as ambiguous.  Internal states of different
configurations are kept apart (indexed ``(c, view)``).  Choices where the survey is silent:
the Lion algorithm itself (the survey names only the cycle), ε-greedy exploration, and the
suppression tolerance ``tol`` (a decrease smaller than ``tol`` is not a fall).
"""

from __future__ import annotations

from typing import Any, ClassVar

import numpy as np

from fuzzyrl import validation as v
from fuzzyrl.agents.exploration import Exploration, RandomStream, greedy_action, make_exploration
from fuzzyrl.agents.registry import register_agent
from fuzzyrl.agents.step_size import StepSize, make_step_size
from fuzzyrl.envs.state_checks import COUNT, Spec
from fuzzyrl.errors import ConfigError
from fuzzyrl.persistence.learners import ANY, Persistent, restored_observation
from fuzzyrl.persistence.loadcheck import Loaded, SavedArray
from fuzzyrl.training.interaction import InteractiveAgent


@register_agent
class ActivePerception(InteractiveAgent, Persistent):
    """An active-perception learner with the Lion algorithm's perceptual cycle (RL survey §5).

    Args:
        env: a Gymnasium env with Discrete actions whose unwrapped env has a ``perception``
            (``n_configs``, ``n_views``, ``perceive(obs, c)``), or ``None`` with
            ``perception`` and ``n_actions`` given (drive it with :meth:`update`).
        alpha: step size (a float in (0, 1], a schedule, ``"1/n"``).
        gamma: discount factor in [0, 1).
        exploration: ε-greedy ε or an exploration object, over the lion's Q row.
        tol: a fall of the estimate larger than this suppresses (≥ 0).
        perception: the perception function; default ``env.unwrapped.perception``.
        seed: seeds the agent's generator and the env's first reset.
    """

    name: ClassVar[str] = "active_perception"
    family: ClassVar[str] = "perception"
    accepts: ClassVar[str] = (
        "Discrete actions, in an env whose unwrapped env has a perception (n_configs, n_views, perceive(obs, c))"
    )
    saved_arrays: ClassVar[dict[str, SavedArray]] = {  # I: internal states, C: configurations
        "q_table": SavedArray("float64", ("I", "A"), "finite"),
        "visits": SavedArray("int64", ("I", "A"), "counts"),
        "suppressions": SavedArray("int64", ("I",), "counts"),
        "lion_counts": SavedArray("int64", ("C",), "counts"),
    }

    def __init__(
        self,
        env: Any = None,
        alpha: Any = 1.0,
        gamma: float = 0.9,
        exploration: Any = 0.1,
        tol: float = 1e-9,
        perception: Any = None,
        seed: int | None = None,
        n_actions: int | None = None,
    ) -> None:
        where = type(self).__name__
        self._init_interaction(env, seed, where)
        inner = getattr(env, "unwrapped", None)
        self.perception: Any = perception if perception is not None else getattr(inner, "perception", None)
        if self.perception is None:
            raise ConfigError(f"{where}: give perception=..., or an env whose unwrapped env has a 'perception'")
        for attr in ("n_configs", "n_views", "perceive"):
            if not hasattr(self.perception, attr):
                raise ConfigError(f"{where}: perception {self.perception!r} has no {attr!r}")
        if env is not None:
            from gymnasium import spaces

            if not isinstance(env.action_space, spaces.Discrete):
                raise ConfigError(f"{where}: the action space {env.action_space} is not Discrete")
            n_a = int(env.action_space.n)
        elif n_actions is None:
            raise ConfigError(f"{where}: give an env, or perception and n_actions")
        else:
            n_a = v.check_int("n_actions", n_actions, 1, where=where)
        self.n_configs = v.check_int("perception.n_configs", self.perception.n_configs, 1, where=where)
        self.n_views = v.check_int("perception.n_views", self.perception.n_views, 1, where=where)
        self.alpha: StepSize = make_step_size(alpha, where)
        self.gamma = v.check_range("gamma", gamma, 0.0, 1.0, high_inclusive=False, where=where)
        self.exploration: Exploration = make_exploration(exploration, where)
        self.tol = v.check_range("tol", tol, 0.0, None, where=where)
        n_internal = self.n_configs * self.n_views
        self.q_table = np.zeros((n_internal, n_a))
        self.visits = np.zeros((n_internal, n_a), dtype=np.int64)
        self.suppressions = np.zeros(n_internal, dtype=np.int64)
        self.lion_counts = np.zeros(self.n_configs, dtype=np.int64)  # how often each configuration won
        self._obs: Any = None

    @classmethod
    def _space_refusal(cls, observation_space: Any, action_space: Any) -> str | None:
        from gymnasium import spaces

        if not isinstance(action_space, spaces.Discrete):
            return f"the action space {action_space} is not Discrete"
        return None

    def _env_mismatch(self, env: Any) -> str | None:
        if int(env.action_space.n) != self.n_actions:
            return f"the env's action space {env.action_space} is not the Discrete({self.n_actions}) of this learner"
        p = getattr(env.unwrapped, "perception", None)
        if p is None or (getattr(p, "n_configs", None), getattr(p, "n_views", None)) != (self.n_configs, self.n_views):
            return f"the env's perception is not this learner's ({self.n_configs} configurations, {self.n_views} views)"
        return None

    @property
    def n_actions(self) -> int:
        return int(self.q_table.shape[1])

    # ------------------------------------------------------------------ perception
    def internal_state(self, config: int, view: int) -> int:
        """The Q-table row of view ``view`` under configuration ``config``."""
        return int(config) * self.n_views + int(view)

    def candidates(self, obs: Any) -> list[int]:
        """The perceptual cycle's candidate set: one internal state per configuration."""
        return [self.internal_state(c, self.perception.perceive(obs, c)) for c in range(self.n_configs)]

    def lion(self, cands: list[int], rng: RandomStream | None = None) -> int:
        """The candidate with the largest ``max_a Q`` (ties at random, drawing from ``rng``)."""
        utils = [max(self.q_table[s].tolist()) for s in cands]
        return cands[greedy_action(utils, self.rng if rng is None else rng)]

    def utility(self, obs: Any) -> float:
        """``U(s_e) = max over candidates and actions of Q``."""
        return max(max(self.q_table[s].tolist()) for s in self.candidates(obs))

    # ------------------------------------------------------------------ behaviour
    def act(self, obs: Any) -> tuple[int, int]:
        """Perceptual cycle then overt action: ``(lion internal state, action)``."""
        lion = self.lion(self.candidates(obs))
        a = self.exploration.select(self.q_table[lion].tolist(), self.num_timesteps, self.rng)
        self.lion_counts[lion // self.n_views] += 1
        return lion, a

    def predict(
        self, observation: Any, state: Any = None, episode_start: Any = None, deterministic: bool = True
    ) -> tuple[int, None]:
        """``(action, None)``: deterministic takes the lion with the largest value and its
        greedy action (lowest index among ties, no draw); otherwise :meth:`act`'s choice."""
        if deterministic:
            cands = self.candidates(observation)
            lion = cands[int(np.argmax([self.q_table[s].max() for s in cands]))]
            return int(np.argmax(self.q_table[lion])), None
        return self.act(observation)[1], None

    def update(
        self, obs: Any, action: int, reward: float, next_obs: Any, terminated: bool, truncated: bool = False,
        lion: int | None = None,
    ) -> float:
        """The Lion update (module docstring, step 3); returns the target ``y``.  ``lion`` is
        the internal state that chose ``action`` (default: the cycle's lion, drawing on ties);
        a truncated step bootstraps like any other.  Advances ``num_timesteps`` by one, as a
        step of ``learn()`` does."""
        y = self._lion_update(obs, action, reward, next_obs, terminated, lion)
        self.num_timesteps += 1
        return y

    def _lion_update(
        self, obs: Any, action: int, reward: float, next_obs: Any, terminated: bool, lion: int | None
    ) -> float:
        a = int(action)
        if not 0 <= a < self.n_actions:
            raise ConfigError(f"{type(self).__name__}.update: action {action!r} is outside Discrete({self.n_actions})")
        cands = self.candidates(obs)
        lion_s = self.lion(cands) if lion is None else int(lion)
        if lion_s not in cands:
            raise ConfigError(f"{type(self).__name__}.update: lion {lion} is not a candidate of {obs!r} ({cands})")
        y = float(reward) + (0.0 if terminated else self.gamma * self.utility(next_obs))
        q = self.q_table
        if y < q[lion_s, a] - self.tol:
            q[lion_s, a] = 0.0
            self.suppressions[lion_s] += 1
        else:
            n = int(self.visits[lion_s, a]) + 1
            self.visits[lion_s, a] = n
            q[lion_s, a] += self.alpha.value(self.num_timesteps, n) * (y - q[lion_s, a])
        for s in cands:
            if s != lion_s and y < q[s, a] - self.tol:
                q[s, a] = 0.0
                self.suppressions[s] += 1
        return y

    # ------------------------------------------------------------------ learning
    def _transition(self) -> tuple[Any, Any, float, bool, bool, Any]:
        obs = self._obs
        lion, a = self.act(obs)
        obs2, r, term, trunc, info = self.env.step(a)
        self._lion_update(obs, a, float(r), obs2, bool(term), lion)
        self._obs = obs2
        return obs2, a, float(r), bool(term), bool(trunc), info

    # ------------------------------------------------------------------ persistence
    def get_parameters(self) -> dict[str, Any]:
        return {
            "alpha": self.alpha.to_dict(),
            "gamma": self.gamma,
            "exploration": self.exploration.to_dict(),
            "tol": self.tol,
        }

    def _state_entries(self) -> dict[str, Any]:
        """The perception is not saved: :meth:`load` takes it from the env (or ``perception=``)."""
        obs = None if self._obs is None else np.asarray(self._obs).tolist()
        return {"obs": obs, "n_configs": self.n_configs, "n_views": self.n_views}

    def _state_arrays(self) -> dict[str, np.ndarray]:
        return {name: getattr(self, name) for name in self.saved_arrays}

    def saved_entries(self) -> dict[str, Spec]:
        """The observation of the step in progress (checked against the env's space when
        restored) and the perception's size (it must be the env's)."""
        return {"obs": ANY, "n_configs": COUNT, "n_views": COUNT}

    def saved_sizes(self) -> dict[str, int]:
        return {"I": int(self.q_table.shape[0]), "A": int(self.q_table.shape[1]), "C": int(self.n_configs)}

    @classmethod
    def _rebuild(
        cls, chk: Loaded, params: dict[str, Any], arrays: dict[str, np.ndarray], seed: int, env: Any, version: int,
        **build: Any,
    ) -> Any:
        """Built on ``env`` (its perception) or on ``perception=`` given to :meth:`load`."""
        n_a = int(chk.array(arrays, "q_table", (-1, -1), np.float64).shape[1])
        sizes: dict[str, Any] = {"n_actions": None if env is not None else n_a}
        return chk.build(lambda: cls(env, seed=seed, **sizes, **params, **build), cls.__name__)

    def _restore_state(self, chk: Loaded, st: dict[str, Any], arrays: dict[str, np.ndarray], env: Any) -> None:
        if (self.n_configs, self.n_views) != (st["n_configs"], st["n_views"]):
            raise chk.fail(f"saved for another perception ({st['n_configs']!r:.20} × {st['n_views']!r:.20})")
        for name in self.saved_arrays:  # each checked against saved_arrays
            getattr(self, name)[...] = arrays[name]
        obs = st["obs"]
        self._obs = None
        if obs is not None and env is not None:
            try:
                value = np.asarray(obs, dtype=np.int64)
            except (TypeError, ValueError, OverflowError):
                raise chk.fail(f"'state.obs' = {obs!r:.60} is not an observation") from None
            self._obs = restored_observation(chk, "state.obs", value, env)
