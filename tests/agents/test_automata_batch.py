"""automata_batch: many L_RP / L_RI runs in one compiled call, each the per-step run of its
seed bit for bit (probabilities, actions, rewards, both generators' positions)."""

from __future__ import annotations

import numpy as np
import pytest

from fuzzyrl.agents import LinearRewardInaction, LinearRewardPenalty
from fuzzyrl.agents.compiled.automata import automata_batch
from fuzzyrl.envs.bandits import BernoulliBandit

ARMS = (0.5, 0.4, 0.3, 0.6, 0.2, 0.8)


@pytest.mark.parametrize(("a", "b"), [(0.05, 0.05), (0.1, 0.0), (0.2, 0.02)])
def test_batch_equals_per_step_runs(a: float, b: float) -> None:
    seeds = [0, 1, 7]
    runs = automata_batch(ARMS, seeds, 400, a=a, b=b)
    for k, s in enumerate(seeds):
        agent = (LinearRewardInaction(BernoulliBandit(ARMS), a=a, seed=s) if b == 0.0
                 else LinearRewardPenalty(BernoulliBandit(ARMS), a=a, b=b, seed=s))
        seen: list[tuple[int, float]] = []
        agent.learn(400, callback=lambda info, seen=seen: seen.append((int(info["action"]), float(info["reward"]))))
        acts, rews = [x[0] for x in seen], [x[1] for x in seen]
        assert np.array_equal(runs.p[k], agent.p)
        assert runs.actions[k].tolist() == acts and runs.rewards[k].tolist() == rews
    assert not np.array_equal(runs.actions[0], runs.actions[1])
