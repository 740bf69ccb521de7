"""automata_batch: many L_RP / L_RI runs in one compiled call give the pinned per-seed runs
(probabilities, actions, rewards: golden trajectories of ``LinearRewardPenalty.learn``)."""

from __future__ import annotations

import golden_runs
import numpy as np
import pytest

from fuzzyrl.agents.compiled.automata import automata_batch


@pytest.mark.parametrize("case", range(len(golden_runs.AUTOMATA_PARAMS)))
def test_batch_and_per_step_runs_give_the_golden_trajectories(case: int) -> None:
    a, b = golden_runs.AUTOMATA_PARAMS[case]
    runs = automata_batch(golden_runs.AUTOMATA_ARMS, [0, 1, 7], 400, a=a, b=b)
    batch = {"p": runs.p, "actions": runs.actions, "rewards": runs.rewards}
    golden_runs.assert_golden(f"automaton_learn_{case}", batch)
    golden_runs.assert_golden(f"automaton_learn_{case}", golden_runs.automaton_learn(case))
    assert not np.array_equal(runs.actions[0], runs.actions[1])


def test_update_driven_probabilities_are_the_golden_ones() -> None:
    golden_runs.assert_golden("automaton_update", golden_runs.automaton_update())
