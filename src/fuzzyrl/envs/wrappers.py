"""Observation wrappers that turn a Box observation into a Discrete state, so the tabular
learners can act in any Gymnasium env with a vector observation (CartPole, MountainCar…).

* :class:`DiscretizeObservation` — uniform bins per dimension (the classic "boxes" of
  Michie & Chambers 1968 and Barto, Sutton & Anderson 1983 for the cart-pole; Sutton & Barto
  2018 §9.5.4 on state aggregation): dimension ``i`` with bounds ``[low_i, high_i]`` and
  ``n_i`` bins maps ``x_i`` to ``floor((x_i − low_i) / (high_i − low_i) · n_i)``, clipped to
  ``0 … n_i − 1`` (values outside the bounds fall in the edge bins).
* :class:`FuzzyPartitionObservation` — the input partitions of a fuzzy system (an FCL file's
  ``FUZZIFY`` blocks) as the grid: dimension ``i`` is read as the system's ``i``-th input
  variable (its value clipped to the variable's range) and maps to the index of its
  most-activated term (the first among ties), a crisp reading of the fuzzy partition.

Both give the state ``ravel_multi_index(cells, counts)`` (the last dimension varies fastest),
so there are ``prod(counts)`` states.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from fuzzyrl.errors import ConfigError

__all__ = ["DiscretizeObservation", "FuzzyPartitionObservation", "MAX_STATES"]

#: the most states a discretising wrapper may produce (a tabular learner allocates a table of them)
MAX_STATES = 1_000_000


def _box(env: gym.Env[Any, Any], where: str) -> spaces.Box:
    space = env.observation_space
    if not isinstance(space, spaces.Box) or len(space.shape) != 1:
        raise ConfigError(f"{where}: the observation space {space} is not a one-dimensional Box")
    return space


def _state_count(counts: Sequence[int], where: str) -> int:
    n = 1
    for c in counts:
        n *= int(c)
    if n > MAX_STATES:
        raise ConfigError(f"{where}: {' × '.join(str(c) for c in counts)} = {n:,} states is over "
                          f"the limit of {MAX_STATES:,}; use fewer bins or terms")  # fmt: skip
    return n


class DiscretizeObservation(gym.ObservationWrapper[np.int64, Any, np.ndarray], gym.utils.RecordConstructorArgs):
    """A Box observation → a Discrete state by uniform bins per dimension (see the module
    docstring).  ``bins``: an int (every dimension) or one int ≥ 1 per dimension; ``low`` /
    ``high``: the bounds per dimension (default: the Box's, which must then be finite)."""

    def __init__(
        self,
        env: gym.Env[Any, Any],
        bins: int | Sequence[int],
        low: Sequence[float] | None = None,
        high: Sequence[float] | None = None,
    ) -> None:
        gym.utils.RecordConstructorArgs.__init__(self, bins=bins, low=low, high=high)
        gym.ObservationWrapper.__init__(self, env)
        where = "DiscretizeObservation"
        box = _box(env, where)
        dim = box.shape[0]
        counts = [bins] * dim if isinstance(bins, int | np.integer) and not isinstance(bins, bool) else bins
        if not isinstance(counts, Sequence) or len(counts) != dim or not all(
            isinstance(b, int | np.integer) and not isinstance(b, bool) and b >= 1 for b in counts
        ):
            raise ConfigError(f"{where}: bins = {bins!r} must be an integer ≥ 1 or {dim} of them "
                              f"(one per dimension of {box})")  # fmt: skip
        self.bins = np.asarray(counts, dtype=np.int64)
        self.low = self._bounds("low", low, box.low, dim, where)
        self.high = self._bounds("high", high, box.high, dim, where)
        bad = [i for i in range(dim) if not self.low[i] < self.high[i]]
        if bad:
            i = bad[0]
            raise ConfigError(f"{where}: dimension {i}: low = {self.low[i]!r} must be < high = {self.high[i]!r}")
        self.observation_space = spaces.Discrete(_state_count(self.bins.tolist(), where))

    @staticmethod
    def _bounds(name: str, given: Sequence[float] | None, box: np.ndarray, dim: int, where: str) -> np.ndarray:
        if given is None:
            inf = [i for i in range(dim) if not np.isfinite(box[i])]
            if inf:
                raise ConfigError(
                    f"{where}: the observation space's {name} bounds are infinite in dimension(s) "
                    f"{', '.join(map(str, inf))} ({box.tolist()}); give {name} = [...] with {dim} finite numbers"
                )
            return np.asarray(box, dtype=np.float64)
        try:
            arr = np.asarray(given, dtype=np.float64)
        except (TypeError, ValueError):
            arr = np.zeros(0)
        if arr.shape != (dim,) or not np.isfinite(arr).all():
            raise ConfigError(f"{where}: {name} = {given!r} must be {dim} finite numbers (one per dimension)")
        return arr

    def observation(self, observation: np.ndarray) -> np.int64:
        x = np.asarray(observation, dtype=np.float64)
        if not np.isfinite(x).all():
            raise ConfigError(f"DiscretizeObservation: the env returned a non-finite observation {x.tolist()}")
        cells = np.floor((x - self.low) / (self.high - self.low) * self.bins).astype(np.int64)
        cells = np.clip(cells, 0, self.bins - 1)
        return np.int64(np.ravel_multi_index(tuple(cells), tuple(self.bins.tolist())))


class FuzzyPartitionObservation(gym.ObservationWrapper[np.int64, Any, np.ndarray], gym.utils.RecordConstructorArgs):
    """A Box observation → a Discrete state through a fuzzy system's input partitions (see
    the module docstring).  ``system``: a :class:`~fuzzyrl.fuzzy.FuzzySystem` or the path of
    an FCL file with one function block; its inputs, in order, read the observation's
    dimensions, so it must have as many inputs as the observation has dimensions."""

    def __init__(self, env: gym.Env[Any, Any], system: Any) -> None:
        gym.utils.RecordConstructorArgs.__init__(self, system=system)
        gym.ObservationWrapper.__init__(self, env)
        where = "FuzzyPartitionObservation"
        box = _box(env, where)
        self.system = _read_system(system, where)
        variables = self.system.inputs
        if len(variables) != box.shape[0]:
            raise ConfigError(
                f"{where}: the fuzzy system has {len(variables)} inputs ({', '.join(self.system.input_names)}); "
                f"the observation space {box} has {box.shape[0]} dimensions: one input per dimension, in order"
            )
        self.variables = tuple(variables)
        self.counts = tuple(len(var.terms) for var in variables)
        self.observation_space = spaces.Discrete(_state_count(self.counts, where))

    def cells(self, observation: np.ndarray) -> tuple[int, ...]:
        """Per dimension, the index of the most-activated term (the first among ties)."""
        x = np.asarray(observation, dtype=np.float64)
        if not np.isfinite(x).all():
            raise ConfigError(f"FuzzyPartitionObservation: the env returned a non-finite observation {x.tolist()}")
        out = []
        for xi, var in zip(x, self.variables, strict=True):
            v = min(max(float(xi), var.low), var.high)
            degrees = [float(t(v)) for t in var.terms]
            out.append(int(np.argmax(degrees)))
        return tuple(out)

    def observation(self, observation: np.ndarray) -> np.int64:
        return np.int64(np.ravel_multi_index(self.cells(observation), self.counts))


def _read_system(system: Any, where: str) -> Any:
    from fuzzyrl.fuzzy import FuzzySystem
    from fuzzyrl.fuzzy.fcl import read_fcl

    if isinstance(system, FuzzySystem):
        return system
    if not isinstance(system, str | Path):
        raise ConfigError(f"{where}: system = {system!r} must be a fuzzy system or the path of an FCL file")
    read = read_fcl(Path(system))
    if not isinstance(read, FuzzySystem):
        raise ConfigError(f"{where}: {str(system)!r} holds {len(read)} function blocks; use a file with one")
    return read
