"""A long soak of the compiled match: many seeds and decision policies, counting freezes.

A *freeze* is a stall: 600 ticks of open play without a kick (:data:`~.codes.STALL_TICKS`;
the first version's freezes lasted for good).  :func:`soak` shares ``total_ticks`` evenly
among its policies (red's field players decide, blue is Buckland's scripted team) and seeds,
in matches of ``ticks_per_match``, and reports the freezes, the longest stretch without a
kick and the goals, per policy and overall.  Used by ``tests/envs/soccer/test_freezes.py``
(small, and ≥ 5 M ticks behind ``-m slow``) and ``benchmarks/bench_soccer.py --soak``.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from fuzzyrl.envs.soccer import decision as dp
from fuzzyrl.envs.soccer.compiled.match import simulate_batch


def soak_policies(seed: int = 0, learned: dict[str, dp.TablePolicy] | None = None) -> dict[str, Any]:
    """The policies of a soak: the scripted default, random masks, a random 128-mask table and a
    random 4-action table (fixed tables stand for learned greedy ones: any table is allowed), a
    4-action table with 10 % exploration, and any ``learned`` ones."""
    rng = np.random.default_rng(seed)
    t4 = rng.integers(0, dp.N_FOUR_ACTIONS, dp.N_STATES)
    out: dict[str, Any] = {
        "default": "default", "random": "random",
        "table128": dp.table_policy(rng.integers(0, dp.N_ACTIONS, dp.N_STATES)),
        "table4": dp.table_policy(t4, actions=dp.N_FOUR_ACTIONS),
        "greedy_eps0.1": dp.table_policy(t4, epsilon=0.1, actions=dp.N_FOUR_ACTIONS),
    }  # fmt: skip
    out.update(learned or {})
    return out


def soak(total_ticks: int, seeds: int = 10, params: Any = None,
         learned: dict[str, dp.TablePolicy] | None = None) -> dict[str, Any]:  # fmt: skip
    """Play ``total_ticks`` ticks (rounded up) shared among the policies of
    :func:`soak_policies`, ``seeds`` matches each (seeds 1000·k, 1000·k + 1, … for the k-th
    policy); returns ``ticks``, ``matches``, ``freezes``, ``longest_without_kick``, the goals,
    and the same per policy (``by_policy``)."""
    policies = soak_policies(learned=learned)
    per_match = -(-int(total_ticks) // (len(policies) * seeds))
    by_policy: dict[str, dict[str, int]] = {}
    for k, (name, policy) in enumerate(policies.items()):
        row = {"ticks": 0, "matches": 0, "freezes": 0, "longest_without_kick": 0, "goals_home": 0, "goals_away": 0}
        for c in simulate_batch(per_match, list(range(1000 * k, 1000 * k + seeds)), home=policy, params=params):
            row["ticks"] += c["ticks"]
            row["matches"] += 1
            row["freezes"] += c["stalls"]
            row["longest_without_kick"] = max(row["longest_without_kick"], c["longest_without_kick"])
            row["goals_home"] += c["goals_home"]
            row["goals_away"] += c["goals_away"]
        by_policy[name] = row
    total = {key: sum(r[key] for r in by_policy.values()) for key in ("ticks", "matches", "freezes", "goals_home",
                                                                      "goals_away")}  # fmt: skip
    total["longest_without_kick"] = max(r["longest_without_kick"] for r in by_policy.values())
    return {**total, "by_policy": by_policy}
