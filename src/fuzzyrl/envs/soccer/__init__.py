"""Simple Soccer (Buckland 2005, ch. 4; Costello 2007 §4) with its scripted teams,
explicit decision points, a Gymnasium env for an RL player and a PettingZoo parallel env.

``SoccerGame`` is the match (a readable face over the compiled engine of :mod:`.compiled`;
``CompiledMatch`` is its former name); ``simulate(ticks, seed, home, away)`` plays one headless
match and returns its counts (``simulate_batch`` several seeds at once); ``decision`` holds
the RL player's state/action encoding and the scripted, random and table policies;
``SimpleSoccerEnv`` (``fuzzyrl/SimpleSoccer-v0``) and ``parallel_env()`` are the Gymnasium
and PettingZoo faces.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:  # the names below are imported on first use (PEP 562): `fuzzyrl --help` or a
    # reproduction without soccer does not load the engine's modules (it compiles, or loads from
    # Numba's cache, a few dozen kernels at the first match)
    from fuzzyrl.envs.soccer.compiled.match import simulate, simulate_batch
    from fuzzyrl.envs.soccer.decision import (
        DEFAULT_ACTIONS,
        TablePolicy,
        default_policy,
        random_policy,
        scripted_with_exploration,
        table_policy,
    )
    from fuzzyrl.envs.soccer.env import SimpleSoccerEnv
    from fuzzyrl.envs.soccer.game import EXTERNAL, CompiledMatch, SoccerGame
    from fuzzyrl.envs.soccer.params import SoccerParams

_WHERE = {
    **dict.fromkeys(("simulate", "simulate_batch"), "compiled.match"),
    **dict.fromkeys(("DEFAULT_ACTIONS", "TablePolicy", "default_policy", "random_policy", "scripted_with_exploration",
                     "table_policy"), "decision"),
    "SimpleSoccerEnv": "env",
    **dict.fromkeys(("EXTERNAL", "CompiledMatch", "SoccerGame"), "game"),
    "SoccerParams": "params",
}


def __getattr__(name: str) -> Any:
    if name in _WHERE:
        value = getattr(importlib.import_module(f"fuzzyrl.envs.soccer.{_WHERE[name]}"), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def parallel_env(**kwargs: Any) -> Any:
    """The PettingZoo parallel env (imported lazily: PettingZoo is only needed here)."""
    from fuzzyrl.envs.soccer.parallel import parallel_env as make

    return make(**kwargs)


__all__ = ["DEFAULT_ACTIONS", "EXTERNAL", "CompiledMatch", "SimpleSoccerEnv", "SoccerGame", "SoccerParams",
           "TablePolicy", "default_policy", "parallel_env", "random_policy", "scripted_with_exploration", "simulate",
           "simulate_batch", "table_policy"]  # fmt: skip
