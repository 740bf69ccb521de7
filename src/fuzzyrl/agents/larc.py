"""LARC, Sutton's Linear-Associator Reinforcement-Comparison learner (RL survey §4.2).

Two linear units read the same input vector ``i`` (the observation, flattened, with a
constant 1 appended when ``bias=True`` so the threshold can be learned):

* the predictor, ``p = v · i``, the reinforcement expected for this input;
* the actor, ``y = 1 if w · i + n > θ else 0``, with ``n`` a random number from the agent's
  generator.

After the reinforcement ``r`` both move by the reinforcement comparison ``r − p``
(RL survey §4.2, the two displayed equations)::

    Δw = α (r − p)(y − ½) i          Δv = β (r − p) i

so an answer that did better than predicted becomes more likely for inputs like ``i``.

Where the survey is silent (our choices, configurable):

* the noise ``n`` is ``noise_scale · Φ⁻¹(u)`` (Gaussian, the default) or
  ``noise_scale · ln(u / (1 − u))`` (logistic, so that ``P(y=1) = σ((w·i − θ)/noise_scale)``)
  from **one** ``u = rng.random()`` per action (clipped into (0, 1)), so a
  :class:`~fuzzyrl.training.streams.ScriptedStream` drives it in verification mode;
* ``w`` and ``v`` start at 0; the threshold ``θ`` defaults to 0 with the bias input on;
* ``predict(deterministic=True)`` drops the noise: ``y = 1`` iff ``w · i > θ``.
"""

from __future__ import annotations

from statistics import NormalDist
from typing import Any, ClassVar

import numpy as np
from gymnasium import spaces

from fuzzyrl import validation as v
from fuzzyrl.agents.automata import ImmediateReinforcementAgent
from fuzzyrl.agents.registry import register_agent
from fuzzyrl.errors import ConfigError
from fuzzyrl.persistence.loadcheck import SavedArray

NOISES = ("gaussian", "logistic")
_STANDARD_NORMAL = NormalDist()
_U_LOW, _U_HIGH = 2.0**-54, 1.0 - 2.0**-53


def noise_from_uniform(u: float, kind: str, scale: float) -> float:
    """The noise ``n`` of one uniform draw ``u`` (see the module docstring)."""
    u = min(max(u, _U_LOW), _U_HIGH)
    if kind == "gaussian":
        return scale * _STANDARD_NORMAL.inv_cdf(u)
    return scale * float(np.log(u / (1.0 - u)))


@register_agent
class LARC(ImmediateReinforcementAgent):
    """Linear-associator reinforcement-comparison (Sutton 1984; RL survey §4.2).

    Args:
        env: a Gymnasium env with ``Discrete(2)`` actions and ``Box``/``MultiBinary``
            (flattened) observations; or ``None`` with ``n_inputs`` given.
        alpha: actor learning rate α > 0.
        beta: predictor learning rate β > 0.
        theta: the actor's threshold θ.
        noise: ``"gaussian"`` or ``"logistic"``.
        noise_scale: the noise's scale (> 0; the Gaussian's standard deviation).
        bias: append a constant 1 to the input vector.
        seed: seeds the agent's generator and the env's first reset.
        n_inputs: the input vector's length when there is no env.
    """

    name: ClassVar[str] = "larc"
    accepts: ClassVar[str] = "Box or MultiBinary observations (flattened into the input vector) and Discrete(2) actions"
    saved_arrays: ClassVar[dict[str, SavedArray]] = {
        "w": SavedArray("float64", ("N",), "finite"),  # N: the inputs (and the bias)
        "v": SavedArray("float64", ("N",), "finite"),
        **ImmediateReinforcementAgent.saved_arrays,
    }

    def __init__(
        self,
        env: Any = None,
        alpha: float = 0.5,
        beta: float = 0.1,
        theta: float = 0.0,
        noise: str = "gaussian",
        noise_scale: float = 0.3,
        bias: bool = True,
        seed: int | None = None,
        n_inputs: int | None = None,
        n_actions: int | None = None,
    ) -> None:
        where = type(self).__name__
        super().__init__(env, seed=seed, n_actions=2 if env is None and n_actions is None else n_actions)
        if self.n_actions != 2:
            raise ConfigError(f"{where}: LARC answers 0 or 1; the action space has {self.n_actions} actions")
        self.alpha = v.check_range("alpha", alpha, 0.0, None, low_inclusive=False, where=where)
        self.beta = v.check_range("beta", beta, 0.0, None, low_inclusive=False, where=where)
        self.theta = v.as_finite_float("theta", theta, where)
        self.noise = v.check_choice("noise", noise, NOISES, where)
        self.noise_scale = v.check_range("noise_scale", noise_scale, 0.0, None, low_inclusive=False, where=where)
        if not isinstance(bias, bool | np.bool_):
            raise ConfigError(f"{where}: bias={bias!r} must be True or False")
        self.bias = bool(bias)
        self.n_inputs = self._input_size(env, n_inputs, where)
        size = self.n_inputs + int(self.bias)
        self.w = np.zeros(size)
        self.v = np.zeros(size)

    @classmethod
    def _space_refusal(cls, observation_space: Any, action_space: Any) -> str | None:
        if not isinstance(action_space, spaces.Discrete) or int(action_space.n) != 2:
            return f"the action space {action_space} is not Discrete(2)"
        if not isinstance(observation_space, spaces.Box | spaces.MultiBinary):
            return f"the observation space {observation_space} is not a Box or MultiBinary vector"
        return None

    def _env_mismatch(self, env: Any) -> str | None:
        size = int(np.prod(env.observation_space.shape))
        if size != self.n_inputs:
            return f"the env's observations have {size} values; this learner was built for {self.n_inputs}"
        return super()._env_mismatch(env)

    @staticmethod
    def _input_size(env: Any, n_inputs: int | None, where: str) -> int:
        if env is None:
            if n_inputs is None:
                raise ConfigError(f"{where}: give an env, or n_inputs")
            return v.check_int("n_inputs", n_inputs, 1, where=where)
        space = env.observation_space
        if not isinstance(space, spaces.Box | spaces.MultiBinary):
            raise ConfigError(f"{where}: the observation space {space} is not a Box or MultiBinary vector")
        size = int(np.prod(space.shape))
        if n_inputs is not None and int(n_inputs) != size:
            raise ConfigError(f"{where}: n_inputs={n_inputs!r} differs from the observation size {size}")
        return size

    def _input(self, obs: Any) -> np.ndarray:
        i = np.asarray(obs, dtype=np.float64).ravel()
        if i.size != self.n_inputs:
            raise ConfigError(f"LARC: observation of size {i.size}; expected {self.n_inputs}")
        return np.append(i, 1.0) if self.bias else i

    def prediction(self, obs: Any) -> float:
        """The predicted reinforcement ``p = v · i`` for an observation."""
        return float(self.v @ self._input(obs))

    def _choose(self, x: np.ndarray) -> int:
        n = noise_from_uniform(self.rng.random(), self.noise, self.noise_scale)
        return int(float(self.w @ x) + n > self.theta)

    def _best(self, x: np.ndarray) -> int:
        return int(float(self.w @ x) > self.theta)

    def _learn(self, x: np.ndarray, a: int, r: float) -> float:
        delta = r - float(self.v @ x)
        self.w += (self.alpha * delta * (a - 0.5)) * x
        self.v += (self.beta * delta) * x
        return delta

    def get_parameters(self) -> dict[str, Any]:
        return {
            "alpha": self.alpha,
            "beta": self.beta,
            "theta": self.theta,
            "noise": self.noise,
            "noise_scale": self.noise_scale,
            "bias": self.bias,
            "n_inputs": self.n_inputs,
            "n_actions": self.n_actions,
        }

    def saved_sizes(self) -> dict[str, int]:
        return {**super().saved_sizes(), "N": self.n_inputs + int(self.bias)}
