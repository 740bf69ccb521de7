"""Headless matches: :func:`simulate` (one match) and :func:`simulate_batch` (several seeds
in one compiled call, spread over the cores), both over the compiled tick of :mod:`.fsm`."""

from __future__ import annotations

import warnings
from collections.abc import Sequence
from typing import Any

import numpy as np
from numba import njit, prange
from numba.core.errors import NumbaTypeSafetyWarning

from fuzzyrl.envs.soccer import decision as dp
from fuzzyrl.envs.soccer import game
from fuzzyrl.envs.soccer.codes import TEAM_SIZE
from fuzzyrl.envs.soccer.compiled import fsm
from fuzzyrl.envs.soccer.params import SoccerParams
from fuzzyrl.errors import ConfigError


# ---------------------------------------------------------------------- simulate
def team_handler(spec: Any, where: str) -> game.Handler:
    """A team's handler from ``"default"``, ``"random"`` or a policy."""
    if isinstance(spec, str):
        if spec == "default":
            return None
        if spec == "random":
            return dp.random_policy
        raise ConfigError(f"{where}={spec!r}: choose 'default', 'random' or a decision.TablePolicy")
    return spec


def simulate(ticks: int, seed: int = 0, home: Any = "default", away: Any = "default",
             params: SoccerParams | None = None) -> dict[str, Any]:  # fmt: skip
    """Play one headless match of ``ticks`` ticks, red (``home``, the left goal) against blue
    (``away``), each ``"default"`` (Buckland's scripted team), ``"random"`` (uniformly random
    7-bit masks at the field players' decision point) or a :class:`~.decision.TablePolicy`.

    Returns the counts of :func:`~fuzzyrl.envs.soccer.game.match_counts`: ``goals_home``, ``goals_away``,
    ``ticks``, ``scorers`` (attacker / defender / keeper / own goal; also per side),
    ``kicks`` by kind (shot, pot shot, pass, requested pass, dribble, keeper pass, keeper
    clearance; also per side), ``stalls`` (stretches of 600 open-play ticks without a kick),
    ``longest_without_kick`` and ``loose_balls`` (times our loose-ball rule fired)."""
    if isinstance(ticks, bool) or not isinstance(ticks, (int, np.integer)) or ticks < 0:
        raise ConfigError(f"simulate: ticks={ticks!r} must be an integer ≥ 0")
    h, a = team_handler(home, "home"), team_handler(away, "away")
    match = game.SoccerGame(np.random.default_rng(seed), params, [h] * TEAM_SIZE + [a] * TEAM_SIZE)
    match.run(int(ticks))
    return match.counts()


@njit(cache=True, parallel=True)
def _run_batch(states: Any, ticks: int) -> None:  # pragma: no cover - compiled
    for k in prange(len(states)):
        st = states[k]
        left = ticks
        while left > 0:
            n = fsm.advance(st, st, left, False, -1)[0]  # (no external handlers: the tick start is not kept)
            left -= n


def simulate_batch(ticks: int, seeds: Sequence[int], home: Any = "default", away: Any = "default",
                   params: SoccerParams | None = None) -> list[dict[str, Any]]:  # fmt: skip
    """:func:`simulate` for several seeds in one compiled call, matches spread over the cores
    (Numba ``prange``); each match has its own generator, so the results are those of
    :func:`simulate` with the same seeds."""
    h, a = team_handler(home, "home"), team_handler(away, "away")
    if game.EXTERNAL in (h, a) or any(callable(x) and not isinstance(x, dp.TablePolicy) for x in (h, a)):
        raise ConfigError("simulate_batch: external or Python handlers cannot run in a batch; use None or a "
                          "decision.TablePolicy")
    matches = [game.SoccerGame(np.random.default_rng(s), params, [h] * TEAM_SIZE + [a] * TEAM_SIZE) for s in seeds]
    if not matches:
        return []
    from numba.typed import List

    states = List()
    for m in matches:
        states.append(m._kernel())
    with warnings.catch_warnings():  # prange's index is unsigned; the typed list takes a signed one
        warnings.simplefilter("ignore", NumbaTypeSafetyWarning)
        left = int(ticks)
        while left > 0:  # at most TICKS_PER_CALL per match a call (the numbers of one long call)
            _run_batch(states, min(left, game.TICKS_PER_CALL))
            left -= min(left, game.TICKS_PER_CALL)
    return [m.counts() for m in matches]
