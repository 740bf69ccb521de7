"""The automata reproduction's compiled units give the per-step units' numbers (hits, rewards,
off-best pulls, final p) for both automata on both bandits."""

from __future__ import annotations

import numpy as np
import pytest

from fuzzyrl.reproductions.automata import WORLDS, bandit_unit


@pytest.mark.parametrize("world", sorted(WORLDS))
@pytest.mark.parametrize("label", ["l_rp", "l_ri"])
def test_compiled_automata_units_equal_the_per_step_ones(world: str, label: str) -> None:
    for seed in (0, 3):
        slow, fast = bandit_unit(world, label, seed, compiled=False), bandit_unit(world, label, seed, compiled=True)
        assert slow.keys() == fast.keys()
        for key in slow:
            np.testing.assert_array_equal(np.asarray(fast[key]), np.asarray(slow[key]), err_msg=key)
    assert 0.0 < float(np.mean(fast["hits"])) < 1.0
