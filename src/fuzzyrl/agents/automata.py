"""Learning automata (RL survey §4.1, "Probability-Vector Algorithms") and the shared core of
the immediate-reinforcement learners (§4.1–4.2).

In the survey's terms (§3) a behaviour is ``(x, u, e)``.  For a stochastic learning
automaton the internal state ``x`` is a probability vector ``p`` over the ``r`` actions, the
evaluation function ``e`` samples an action from ``p`` and the update function ``u`` moves
``p`` after the reinforcement; nothing about the world's state is used.  Here:

* :class:`LinearRewardPenalty` (L_RP, Narendra & Thathachar).  The survey describes it in
  words: on positive reinforcement after action ``a_i`` "first decreases the probability values
  of all the other actions by an amount which is proportional to their current values, and
  then updates ``p_i`` so that the sum adds up to unity"; on negative reinforcement the others
  are increased instead.  We use the standard equations (Narendra & Thathachar 1989, eq. 4.8),
  reward parameter ``a``, penalty parameter ``b``::

      success:  p_i ← p_i + a (1 − p_i),           p_j ← (1 − a) p_j             (j ≠ i)
      failure:  p_i ← (1 − b) p_i,                 p_j ← b / (r − 1) + (1 − b) p_j (j ≠ i)

* :class:`LinearRewardInaction` (L_RI): the same with ``b = 0``, i.e. "probability values are
  updated only when the agent receives positive reinforcement" (§4.1).
* :class:`IntervalEstimation` (Kaelbling 1993, *Learning in Embedded Systems* §4.4): the state
  is, per action, the trials ``n`` and the summed reinforcement ``x``; the evaluation function
  takes the action with the highest upper bound of a confidence interval on its success
  probability.  The bound is Kaelbling's (the Wilson score interval)::

      ub(x, n) = ( x/n + z²/(2n) + z √( (x/n)(1 − x/n)/n + z²/(4n²) ) ) / (1 + z²/n),  ub(·, 0) = 1

  with ``z = z_{α/2}`` the confidence parameter (1.96 for a 95% interval).  Ties, such as the
  untried actions at the start, are broken uniformly at random.

"Positive reinforcement" (success) is a reward ``r > 0``; anything else is a failure.
Interval Estimation needs rewards in [0, 1] (a success counts 1, a failure 0, fractions add).

Random draws (one generator per agent, :mod:`fuzzyrl.training.seeding`; a
:class:`~fuzzyrl.training.streams.ScriptedStream` works too): L_RP and L_RI draw one
``u = rng.random()`` per action and take the first action whose cumulative probability
exceeds ``u`` (the rule of :class:`~fuzzyrl.agents.exploration.Boltzmann`); Interval
Estimation draws only to break ties (:func:`~fuzzyrl.agents.exploration.greedy_action`).

:class:`ImmediateReinforcementAgent` is the core every learner of §4.1–4.2 shares (LARC in
:mod:`fuzzyrl.agents.larc` too): the learner contract (:mod:`fuzzyrl.agents.contract`, the
"immediate" family of ``update``) over the shared loop and save template.  A subclass gives
the input function, ``e`` (:meth:`~ImmediateReinforcementAgent._choose`), its noise-free
version, ``u`` (:meth:`~ImmediateReinforcementAgent._learn`) and its arrays.
"""

from __future__ import annotations

import math
from typing import Any, ClassVar

import numpy as np
from gymnasium import spaces
from numba import njit

from fuzzyrl import validation as v
from fuzzyrl.agents.exploration import RandomStream, greedy_action
from fuzzyrl.agents.registry import register_agent
from fuzzyrl.envs.state_checks import Maybe, Spec
from fuzzyrl.errors import ConfigError
from fuzzyrl.persistence.learners import Persistent, one_of, restored_observation
from fuzzyrl.persistence.loadcheck import Loaded, SavedArray
from fuzzyrl.training.interaction import InteractiveAgent

SUCCESS_THRESHOLD = 0.0  # a reward above this is "positive reinforcement"


class ImmediateReinforcementAgent(InteractiveAgent, Persistent):
    """The shared core of the learners of RL survey §4.1–4.2 (see the module docstring).

    Args:
        env: a Gymnasium env with a ``Discrete`` action space, or ``None`` when
            ``n_actions`` is given (drive the agent with :meth:`update`).
        seed: seeds the agent's generator and (for ``learn``) the env's first reset.
        n_actions: the number of actions when there is no env.
    """

    name: ClassVar[str] = "immediate"
    family: ClassVar[str] = "immediate"
    accepts: ClassVar[str] = "Discrete actions (observations are not looked at)"
    #: the arrays :meth:`save` writes and :meth:`load` restores: the learner's own (attribute
    #: names, declared by each learner) and the observation the next action answers
    saved_arrays: ClassVar[dict[str, SavedArray]] = {"obs": SavedArray(optional=True)}
    #: the learner's own arrays (attribute names): :attr:`saved_arrays` but the observation
    state_arrays: ClassVar[tuple[str, ...]] = ()
    #: the fewest actions the learner can choose between
    min_actions: ClassVar[int] = 1

    def __init_subclass__(cls, **kwargs: Any) -> None:
        super().__init_subclass__(**kwargs)
        cls.state_arrays = tuple(name for name in cls.saved_arrays if name != "obs")

    def __init__(self, env: Any = None, seed: int | None = None, n_actions: int | None = None) -> None:
        where = type(self).__name__
        self._init_interaction(env, seed, where)
        if env is None:
            if n_actions is None:
                raise ConfigError(f"{where}: give an env, or n_actions")
            self._n_actions = v.check_int("n_actions", n_actions, 1, where=where)
            self._a_off = 0
        else:
            space = env.action_space
            if not isinstance(space, spaces.Discrete):
                raise ConfigError(f"{where}: the action space {space} is not Discrete")
            if n_actions is not None and int(n_actions) != int(space.n):
                raise ConfigError(f"{where}: n_actions={n_actions!r} differs from the env's Discrete({space.n})")
            self._n_actions = int(space.n)
            self._a_off = int(space.start)
        self._obs: Any = None  # the observation the next action answers, during learn()

    @classmethod
    def _space_refusal(cls, observation_space: Any, action_space: Any) -> str | None:
        if not isinstance(action_space, spaces.Discrete):
            return f"the action space {action_space} is not Discrete"
        if int(action_space.n) < cls.min_actions:
            return f"the action space {action_space} has fewer than {cls.min_actions} actions"
        return None

    def _env_mismatch(self, env: Any) -> str | None:
        space = env.action_space
        if (int(space.n), int(space.start)) != (self.n_actions, self._a_off):
            return f"the env's action space {space} is not the Discrete({self.n_actions}) this learner was built for"
        return None

    @property
    def n_actions(self) -> int:
        return self._n_actions

    # ------------------------------------------------------------------ behaviour (x, u, e)
    def _input(self, obs: Any) -> Any:
        """The input function I: what the behaviour sees of an observation (nothing here)."""
        return None

    def _choose(self, x: Any) -> int:
        """The evaluation function e (may draw from ``self.rng``); an action index."""
        raise NotImplementedError

    def _best(self, x: Any) -> int:
        """e without random draws (``predict(deterministic=True)``)."""
        raise NotImplementedError

    def _learn(self, x: Any, a: int, r: float) -> float | None:
        """The update function u after action index ``a`` at input ``x`` earned ``r``."""
        raise NotImplementedError

    def predict(
        self, observation: Any, state: Any = None, episode_start: Any = None, deterministic: bool = True
    ) -> tuple[int, None]:
        """``(action, None)`` like Stable-Baselines3: ``deterministic`` takes e without
        random draws (see each class), otherwise e as in training (draws from ``self.rng``)."""
        x = self._input(observation)
        a = self._best(x) if deterministic else self._choose(x)
        return a + self._a_off, None

    def update(
        self,
        obs: Any,
        action: Any,
        reward: float,
        next_obs: Any = None,
        terminated: bool = False,
        truncated: bool = False,
    ) -> float | None:
        """Apply u for ``action`` taken at ``obs`` that earned ``reward`` (``next_obs`` and the
        flags are accepted for a TD learner's signature and ignored: reinforcement is
        immediate); advances ``num_timesteps`` by one, as a step of ``learn()`` does."""
        a = int(action) - self._a_off
        if not 0 <= a < self.n_actions:
            raise ConfigError(f"{type(self).__name__}.update: action {action!r} is outside Discrete({self.n_actions})")
        r = v.as_finite_float("reward", reward, f"{type(self).__name__}.update")
        out = self._learn(self._input(obs), a, r)
        self.num_timesteps += 1
        return out

    # ------------------------------------------------------------------ learning
    def _transition(self) -> tuple[Any, Any, float, bool, bool, Any]:
        x = self._input(self._obs)
        a = self._choose(x)
        obs2, r, term, trunc, info = self.env.step(a + self._a_off)
        self._learn(x, a, float(r))
        self._obs = obs2
        return obs2, a + self._a_off, float(r), bool(term), bool(trunc), info

    # ------------------------------------------------------------------ persistence
    def get_parameters(self) -> dict[str, Any]:
        """The constructor arguments as JSON-ready values."""
        return {"n_actions": self.n_actions}

    def _state_entries(self) -> dict[str, Any]:
        kind = None if self._obs is None else ("scalar" if np.ndim(self._obs) == 0 else "array")
        return {"obs_kind": kind}

    def saved_sizes(self) -> dict[str, int]:
        return {"A": self.n_actions}

    def saved_entries(self) -> dict[str, Spec]:
        """How the observation the next action answers is saved (``None``: none)."""
        return {"obs_kind": Maybe(one_of("scalar", "array"))}

    def _state_arrays(self) -> dict[str, np.ndarray]:
        arrays = {name: np.asarray(getattr(self, name)) for name in self.state_arrays}
        if self._obs is not None:
            arrays["obs"] = np.atleast_1d(np.asarray(self._obs))
        return arrays

    @classmethod
    def _rebuild(
        cls, chk: Loaded, params: dict[str, Any], arrays: dict[str, np.ndarray], seed: int, env: Any, version: int,
        **build: Any,
    ) -> Any:
        for size in ("n_actions", "n_inputs"):
            if params.get(size) is not None:
                chk.cells(f"parameters.{size}", chk.integer(f"parameters.{size}", params[size], 1))
        return chk.build(lambda: cls(env, seed=seed, **params, **build), cls.__name__)

    def _restore_state(self, chk: Loaded, state: dict[str, Any], arrays: dict[str, np.ndarray], env: Any) -> None:
        """The learner's arrays (checked against :attr:`saved_arrays`, their relations by
        :meth:`check_loaded`) and the observation the next action answers."""
        for name in self.state_arrays:
            getattr(self, name)[...] = arrays[name]
        self.check_loaded(chk)
        kind = state["obs_kind"]  # checked: saved_entries
        self._obs = None
        if kind is not None and env is not None:
            obs = chk.array(arrays, "obs")
            if kind == "scalar" and obs.shape != (1,):
                raise chk.fail(f"obs has shape {obs.shape}; a scalar observation is saved as shape (1,)")
            self._obs = restored_observation(chk, "obs", obs[0].item() if kind == "scalar" else obs, env)

    def check_loaded(self, chk: Loaded) -> None:
        """Refuse restored arrays whose relations the learner cannot run on (each array is
        checked on its own against :attr:`saved_arrays` first)."""

    def __repr__(self) -> str:
        params = ", ".join(f"{k}={val!r}" for k, val in self.get_parameters().items())
        return f"{type(self).__name__}({params}, num_timesteps={self.num_timesteps})"


def _initial_probabilities(p_init: Any, n: int, where: str) -> np.ndarray:
    if p_init is None:
        return np.full(n, 1.0 / n)
    p = np.asarray(p_init, dtype=np.float64)
    if p.shape != (n,) or not np.all(np.isfinite(p)) or np.any(p < 0) or abs(float(p.sum()) - 1.0) > 1e-9:
        raise ConfigError(f"{where}: p_init={p_init!r} must be {n} non-negative numbers summing to 1")
    return p / p.sum()


@njit(cache=True)
def index_above(p: Any, u: float) -> int:
    """The first index whose cumulative probability exceeds ``u`` (the last if none does)."""
    acc = 0.0
    n = p.shape[0]
    for k in range(n - 1):
        acc += p[k]
        if u < acc:
            return k
    return n - 1


def sample_index(p: Any, rng: RandomStream) -> int:
    """One ``u = rng.random()``; :func:`index_above` of ``p`` (a float64 array) and ``u``."""
    return int(index_above(p, rng.random()))


@njit(cache=True)
def reinforce(p: Any, arm: int, r: float, a: float, b: float) -> None:
    """Narendra & Thathachar's eq. 4.8 in place: ``p`` after action ``arm`` earned ``r``
    (success when ``r > SUCCESS_THRESHOLD``), reward parameter ``a``, penalty ``b``."""
    n = p.shape[0]
    chosen = p[arm]
    if r > SUCCESS_THRESHOLD:
        for j in range(n):
            p[j] *= 1.0 - a
        p[arm] = chosen + a * (1.0 - chosen)
    elif b > 0.0:
        for j in range(n):
            p[j] *= 1.0 - b
        for j in range(n):
            p[j] += b / (n - 1)
        p[arm] = (1.0 - b) * chosen


@register_agent
class LinearRewardPenalty(ImmediateReinforcementAgent):
    """L_RP, the linear reward–penalty automaton (RL survey §4.1; Narendra & Thathachar 1989).

    Args:
        env: a Gymnasium env with ``Discrete(r)`` actions, ``r ≥ 2`` (observations are ignored).
        a: reward parameter in (0, 1].
        b: penalty parameter in [0, 1] (``b = 0`` is L_RI; ``b = a`` the symmetric L_RP).
        p_init: initial probability vector (uniform by default).
        seed, n_actions: see :class:`ImmediateReinforcementAgent`.

    ``predict(deterministic=True)`` is the most probable action (lowest index among ties).
    """

    name: ClassVar[str] = "l_rp"
    accepts: ClassVar[str] = "Discrete actions, at least 2 (observations are not looked at)"
    saved_arrays: ClassVar[dict[str, SavedArray]] = {
        "p": SavedArray("float64", ("A",), "probabilities"),  # finite, in [0, 1], summing to 1
        **ImmediateReinforcementAgent.saved_arrays,
    }
    min_actions: ClassVar[int] = 2

    def __init__(
        self,
        env: Any = None,
        a: float = 0.05,
        b: float = 0.05,
        p_init: Any = None,
        seed: int | None = None,
        n_actions: int | None = None,
    ) -> None:
        super().__init__(env, seed=seed, n_actions=n_actions)
        where = type(self).__name__
        if self.n_actions < 2:
            raise ConfigError(f"{where}: a learning automaton needs at least 2 actions, got {self.n_actions}")
        self.a = v.check_range("a", a, 0.0, 1.0, low_inclusive=False, where=where)
        self.b = v.check_range("b", b, 0.0, 1.0, where=where)
        self.p = _initial_probabilities(p_init, self.n_actions, where)
        self._p_init = None if p_init is None else self.p.tolist()

    def _choose(self, x: Any) -> int:
        return sample_index(self.p, self.rng)

    def _best(self, x: Any) -> int:
        return int(np.argmax(self.p))

    def _learn(self, x: Any, a: int, r: float) -> None:
        reinforce(self.p, a, r, self.a, self.b)  # the batch's arithmetic too (automata_batch)
        return None

    def get_parameters(self) -> dict[str, Any]:
        return {"a": self.a, "b": self.b, "p_init": self._p_init, "n_actions": self.n_actions}


@register_agent
class LinearRewardInaction(LinearRewardPenalty):
    """L_RI, the linear reward–inaction automaton: L_RP with ``b = 0`` (RL survey §4.1).

    It is absorbing: ``p`` converges to a unit vector, the optimal one with a probability
    that tends to 1 as ``a → 0`` (ε-optimality), but for a given ``a`` it can lock onto a
    worse action.

    Args:
        env, p_init, seed, n_actions: as :class:`LinearRewardPenalty`.
        a: reward parameter in (0, 1].
    """

    name: ClassVar[str] = "l_ri"

    def __init__(
        self,
        env: Any = None,
        a: float = 0.05,
        p_init: Any = None,
        seed: int | None = None,
        n_actions: int | None = None,
    ) -> None:
        super().__init__(env, a=a, b=0.0, p_init=p_init, seed=seed, n_actions=n_actions)

    def get_parameters(self) -> dict[str, Any]:
        return {"a": self.a, "p_init": self._p_init, "n_actions": self.n_actions}


def wilson_upper_bound(successes: float, trials: float, z: float) -> float:
    """Kaelbling's (1993) upper bound of the confidence interval on a success probability
    (the Wilson score bound, see the module docstring); 1 for an untried action."""
    if trials <= 0:
        return 1.0
    n = float(trials)
    phat = successes / n
    z2 = z * z
    centre = phat + z2 / (2.0 * n)
    spread = z * math.sqrt(max(phat * (1.0 - phat) / n + z2 / (4.0 * n * n), 0.0))
    return min((centre + spread) / (1.0 + z2 / n), 1.0)


@register_agent
class IntervalEstimation(ImmediateReinforcementAgent):
    """Kaelbling's Interval Estimation: act on the highest upper confidence bound (RL survey §4.1).

    Args:
        env: a Gymnasium env with ``Discrete`` actions and rewards in [0, 1].
        z: the confidence parameter ``z_{α/2} ≥ 0`` (1.96: 95% intervals; larger explores more;
            0 is greedy on the success rate after one trial of each action).
        seed, n_actions: see :class:`ImmediateReinforcementAgent`.

    ``predict(deterministic=True)`` is the highest bound, lowest index among ties.
    """

    name: ClassVar[str] = "interval_estimation"
    accepts: ClassVar[str] = "Discrete actions and rewards in [0, 1] (observations are not looked at)"
    saved_arrays: ClassVar[dict[str, SavedArray]] = {
        "trials": SavedArray("int64", ("A",), "counts"),
        "successes": SavedArray("float64", ("A",), "nonnegative"),
        **ImmediateReinforcementAgent.saved_arrays,
    }

    def __init__(
        self, env: Any = None, z: float = 1.96, seed: int | None = None, n_actions: int | None = None
    ) -> None:
        super().__init__(env, seed=seed, n_actions=n_actions)
        self.z = v.check_range("z", z, 0.0, None, where=type(self).__name__)
        self.trials = np.zeros(self.n_actions, dtype=np.int64)
        self.successes = np.zeros(self.n_actions, dtype=np.float64)

    def upper_bounds(self) -> np.ndarray:
        """The upper confidence bound of every action's success probability."""
        pairs = zip(self.successes.tolist(), self.trials.tolist(), strict=True)
        return np.array([wilson_upper_bound(x, n, self.z) for x, n in pairs])

    def _choose(self, x: Any) -> int:
        return greedy_action(self.upper_bounds().tolist(), self.rng)

    def _best(self, x: Any) -> int:
        return int(np.argmax(self.upper_bounds()))

    def _learn(self, x: Any, a: int, r: float) -> None:
        if not 0.0 <= r <= 1.0:
            raise ConfigError(f"IntervalEstimation: reward {r!r} is outside [0, 1]; it estimates a success probability")
        self.trials[a] += 1
        self.successes[a] += r
        return None

    def get_parameters(self) -> dict[str, Any]:
        return {"z": self.z, "n_actions": self.n_actions}

    def check_loaded(self, chk: Loaded) -> None:
        over = np.flatnonzero(self.successes > self.trials)
        if over.size:
            raise chk.fail(f"successes exceed trials at action {int(over[0])}")
