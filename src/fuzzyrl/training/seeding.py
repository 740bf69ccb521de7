"""Seeds: one :class:`numpy.random.Generator` per agent and per env, never global state.

An agent's ``seed`` is split with :class:`numpy.random.SeedSequence` into the agent's own
stream and the seed of the env's first reset, so the two never share numbers.  With
``seed=None`` fresh entropy is drawn and recorded (``AgentSeeds.entropy``), so any run can be
repeated.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from fuzzyrl.errors import ConfigError


@dataclass(frozen=True)
class AgentSeeds:
    """The entropy a run starts from and what is derived from it."""

    entropy: int

    @property
    def _children(self) -> list[np.random.SeedSequence]:
        return np.random.SeedSequence(self.entropy).spawn(2)

    def agent_generator(self) -> np.random.Generator:
        return np.random.Generator(np.random.PCG64(self._children[0]))

    @property
    def env_seed(self) -> int:
        return int(self._children[1].generate_state(1, dtype=np.uint32)[0])


def make_seeds(seed: int | None, where: str) -> AgentSeeds:
    """Validate ``seed`` (a non-negative int or None) and build the seeds."""
    if seed is None:
        return AgentSeeds(int(np.random.SeedSequence().entropy))  # type: ignore[arg-type]
    if isinstance(seed, bool) or not isinstance(seed, int | np.integer) or seed < 0:
        raise ConfigError(f"{where}: seed={seed!r} is not allowed; use a non-negative integer or None")
    return AgentSeeds(int(seed))
