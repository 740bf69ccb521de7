"""Input functions I (RL survey §3): from a world's observation to a tabular learner's state.

:func:`discrete_indexer` turns a ``Discrete``, ``MultiDiscrete`` or ``Tuple`` of ``Discrete``
space into a flat index ``0 … n−1`` (mixed radix, first component most significant), so a
tabular learner works with any Gymnasium env whose observations are finite.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
from gymnasium import spaces

from fuzzyrl.errors import ConfigError


@dataclass(frozen=True)
class DiscreteIndexer:
    """Maps observations of a finite space to ``0 … size−1``; :meth:`__call__` does it."""

    size: int
    starts: tuple[int, ...]
    radices: tuple[int, ...]

    def __call__(self, obs: Any) -> int:
        if len(self.radices) == 1:
            return int(obs) - self.starts[0]
        idx = 0
        for v, start, n in zip(_components(obs), self.starts, self.radices, strict=True):
            idx = idx * n + (int(v) - start)
        return idx

    def unflatten(self, index: int) -> tuple[int, ...]:
        """The observation components of ``index`` (inverse of :meth:`__call__`)."""
        out = []
        for start, n in zip(reversed(self.starts), reversed(self.radices), strict=True):
            index, r = divmod(int(index), n)
            out.append(r + start)
        return tuple(reversed(out))


def _components(obs: Any) -> list[Any]:
    if isinstance(obs, tuple | list):
        return list(obs)
    return list(np.asarray(obs).ravel())


def discrete_indexer(space: spaces.Space[Any], role: str, where: str) -> DiscreteIndexer:
    """Build the indexer of ``space``; a space with no finite flat index is refused naming it."""
    if isinstance(space, spaces.Discrete):
        return DiscreteIndexer(int(space.n), (int(space.start),), (int(space.n),))
    if isinstance(space, spaces.MultiDiscrete) and np.ndim(space.nvec) == 1:
        nvec = tuple(int(n) for n in space.nvec)
        starts = tuple(int(s) for s in getattr(space, "start", np.zeros(len(nvec))))
        return DiscreteIndexer(int(np.prod(nvec)), starts, nvec)
    if isinstance(space, spaces.Tuple) and all(isinstance(s, spaces.Discrete) for s in space.spaces):
        subs: list[spaces.Discrete] = list(space.spaces)  # type: ignore[arg-type]
        nvec = tuple(int(s.n) for s in subs)
        return DiscreteIndexer(int(np.prod(nvec)), tuple(int(s.start) for s in subs), nvec)
    raise ConfigError(
        f"{where}: the {role} space {space} is not finite; a tabular learner needs Discrete, "
        "MultiDiscrete or Tuple(Discrete, ...) (wrap the env with a discretizer as its input function)"
    )


ObsIndexer = Callable[[Any], int]
