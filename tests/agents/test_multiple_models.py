"""The multiple-model learner: blocks by hand, creation and reuse, a golden run, save/load."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pytest

from fuzzyrl.agents.multiple_models import MultipleModels, interpolate_pairs
from fuzzyrl.envs.plant import SwitchingPlant
from fuzzyrl.errors import ConfigError, SaveFileError

A = {0: 1, 1: 2, 2: 0}  # a tiny plant's behaviour A: 0 → 1 → 2 → 0
B = {0: 2, 2: 1, 1: 0}  # behaviour B runs the other way round


def _tiny() -> MultipleModels:
    return MultipleModels(n_states=3, n_actions=1, window=4, min_evidence=2, min_count=1, threshold=0.5, seed=0)


def _feed(agent: MultipleModels, rule: dict[int, int], s: int, n: int) -> int:
    for _ in range(n):
        s2 = rule[s]
        agent.update(s, 0, 0.0, s2)
        s = s2
    return s


def test_prediction_error_by_hand() -> None:
    agent = _tiny()
    b = agent.blocks[0]
    for s2 in (1, 1, 1, 2):
        b.add(0, 0, -1.0, s2)
    assert b.error(0, 0, 1, 1) == pytest.approx(0.25)
    assert b.error(0, 0, 2, 1) == pytest.approx(0.75)
    assert b.error(1, 0, 2, 1) is None  # no instance of (1, 0): no opinion
    assert b.error(0, 0, 1, 5) is None  # fewer than min_count instances
    err, n = b.window_error([(0, 0, 0.0, 1), (0, 0, 0.0, 2), (1, 0, 0.0, 2)], 1)
    assert (err, n) == (pytest.approx(0.5), 2)


def test_new_block_when_none_fits_and_reuse_on_return() -> None:
    agent = _tiny()
    s = _feed(agent, A, 0, 12)
    assert len(agent.blocks) == 1 and agent.working == 0
    s = _feed(agent, B, s, 12)
    assert agent.blocks_created == 2 and agent.working == 1 and not agent.searching
    assert [kind for _, kind, _ in agent.events] == ["created", "created"]
    n_instances = int(agent.blocks[0].counts.sum())
    s = _feed(agent, A, s, 12)
    assert agent.working == 0 and agent.blocks_created == 2  # retrieved, not relearned
    assert agent.events[-1][1:] == ("reused", 0)
    assert int(agent.blocks[0].counts.sum()) > n_instances  # the fresh instances were merged in
    _feed(agent, B, s, 12)
    assert agent.working == 1 and len(agent.blocks) == 2
    # Instances seen before a change is detected land in the old block, so each block holds
    # a few of the other's; its most frequent successor is its own behaviour's.
    assert [int(np.argmax(agent.blocks[1].counts[s0, 0])) for s0 in range(3)] == [B[0], B[1], B[2]]
    assert [int(np.argmax(agent.blocks[0].counts[s0, 0])) for s0 in range(3)] == [A[0], A[1], A[2]]
    rows = agent.block_instances(1)
    assert set(rows[:, 2]) == {1} and set(rows[:, 4]) == {1}  # τ = 1, P_i = block 1
    assert int(rows[:, 5].sum()) == int(agent.blocks[1].counts.sum())


def test_no_reuse_relearns_and_single_model_never_switches() -> None:
    relearn = MultipleModels(n_states=3, n_actions=1, window=4, min_evidence=2, min_count=1, reuse=False, seed=0)
    single = MultipleModels(n_states=3, n_actions=1, window=4, min_evidence=2, min_count=1, max_blocks=1, seed=0)
    for agent in (relearn, single):
        s = _feed(agent, A, 0, 12)
        s = _feed(agent, B, s, 12)
        _feed(agent, A, s, 12)
    assert relearn.blocks_created == 3 and len(relearn.blocks) == 1
    assert single.blocks_created == 1 and single.events == [(0, "created", 0)]


def test_planning_prefers_the_action_that_reaches_the_rewarding_state() -> None:
    agent = MultipleModels(n_states=2, n_actions=2, min_count=1, planning_sweeps=50, exploration="greedy", seed=0)
    for _ in range(3):  # action 1 leads to state 1, where staying pays 1
        agent.update(0, 0, 0.0, 0)
        agent.update(0, 1, 0.0, 1)
        agent.update(1, 0, 1.0, 1)
        agent.update(1, 1, 0.0, 0)
    q = agent.planned_q()
    assert int(np.argmax(q[0])) == 1 and int(np.argmax(q[1])) == 0
    assert agent.predict(0)[0] == 1


def _run(seed: int, steps: int, **kwargs: Any) -> tuple[MultipleModels, list[float]]:
    env = SwitchingPlant(switch_every=150)
    errors: list[float] = []
    agent = MultipleModels(env, seed=seed, **kwargs)
    agent.learn(steps, callback=lambda d: errors.append(abs(d["info"]["error"])))
    return agent, errors


def test_golden_run_on_the_switching_plant() -> None:
    agent, errors = _run(0, 900)
    assert agent.blocks_created == GOLDEN_BLOCKS
    assert agent.events == GOLDEN_EVENTS
    assert float(np.sum(errors)) == pytest.approx(GOLDEN_ERROR_SUM, rel=1e-9)


# Recorded from this implementation (seed 0, 900 steps, switches every 150 steps: behaviours
# 0 1 2 0 1 2): three blocks created, 1 and 2 retrieved on their return (0's return at 450 is
# not detected: nominal and reversed agree at the set point).
GOLDEN_BLOCKS = 3
GOLDEN_EVENTS: list[Any] = [(0, "created", 0), (162, "created", 1), (314, "created", 2), (613, "reused", 1),
                            (764, "reused", 2)]  # fmt: skip
GOLDEN_ERROR_SUM = 631.2903761485522


@pytest.mark.parametrize("tol", [None, 0.5])
def test_save_load_continues_identically(tmp_path: Path, tol: float | None) -> None:
    agent, _ = _run(1, 400, interpolation_tolerance=tol)
    path = agent.save(tmp_path / "mm.zip")
    env2 = SwitchingPlant(switch_every=150)
    env2.reset(seed=0)
    env2.set_state(agent.env.get_state())
    env2.np_random.bit_generator.state = agent.env.np_random.bit_generator.state
    twin = MultipleModels.load(path, env=env2)
    trace_a: list[Any] = []
    trace_b: list[Any] = []
    agent.learn(300, callback=lambda d: trace_a.append((d["action"], d["agent"].working)))
    twin.learn(300, callback=lambda d: trace_b.append((d["action"], d["agent"].working)))
    assert trace_a == trace_b and agent.events == twin.events and agent.pruned == twin.pruned
    for x, y in zip(agent.blocks, twin.blocks, strict=True):
        assert np.array_equal(x.counts, y.counts) and np.array_equal(x.values, y.values)


def test_load_refuses_other_files(tmp_path: Path) -> None:
    bad = tmp_path / "x.zip"
    bad.write_bytes(b"not a zip")
    with pytest.raises(SaveFileError):
        MultipleModels.load(bad)


@pytest.mark.parametrize(
    "kwargs",
    [{"gamma": 1.0}, {"window": 0}, {"threshold": 0.0}, {"threshold": 1.5}, {"min_count": 0},
     {"min_evidence": 9}, {"max_blocks": 0}, {"reuse": "yes"}, {"planning_sweeps": 0}, {"exploration": "lots"},
     {"seed": -1}, {"interpolation_tolerance": -0.1}, {"interpolation_tolerance": "half"}],
)  # fmt: skip
def test_bad_parameters_raise(kwargs: dict) -> None:
    with pytest.raises(ConfigError):
        MultipleModels(n_states=3, n_actions=2, **kwargs)


def test_needs_spaces() -> None:
    with pytest.raises(ConfigError):
        MultipleModels()


# ---------------------------------------------------------------- pruning by interpolation
def test_interpolation_by_hand() -> None:
    known = np.zeros((5, 3), dtype=bool)
    nxt, rew = np.zeros((5, 3)), np.zeros((5, 3))
    known[0, 0], nxt[0, 0], rew[0, 0] = True, 1.0, -4.0
    known[4, 0], nxt[4, 0], rew[4, 0] = True, 5.0, 0.0
    known[2, 2], nxt[2, 2], rew[2, 2] = True, 4.0, -1.0
    ok, m, r = interpolate_pairs(known, nxt, rew)
    # along the states: (1..3, 0) on the line from (0, 1) to (4, 5); rewards likewise
    assert ok[1:4, 0].all() and m[1:4, 0] == pytest.approx([2.0, 3.0, 4.0]) and r[2, 0] == pytest.approx(-2.0)
    # (2, 1): nothing known in column 1, and (2, 0) is not known, so nothing either side
    assert not ok[2, 1]
    known[2, 0], nxt[2, 0] = True, 3.0
    ok, m, _ = interpolate_pairs(known, nxt, rew)
    assert ok[2, 1] and m[2, 1] == pytest.approx(3.5)  # between (2, 0) → 3 and (2, 2) → 4
    assert not ok[0, 1] and not ok[4, 2]  # no neighbours on both sides: no extrapolation
    assert not ok[known].any()


def _pruning_agent(tol: float) -> MultipleModels:
    agent = MultipleModels(n_states=5, n_actions=1, window=4, min_evidence=2, min_count=2, seed=0,
                           interpolation_tolerance=tol)  # fmt: skip
    for _ in range(2):
        agent.update(0, 0, -4.0, 1)
        agent.update(4, 0, 0.0, 4)  # (0 → 1) and (4 → 4): the line predicts s' = 1 + 3s/4
    return agent


def test_transitions_recovered_by_interpolation_are_discarded() -> None:
    agent = _pruning_agent(0.5)
    block = agent.blocks[0]
    assert agent.stored_instances() == 4 and agent.stored_pairs() == 2 and agent.pruned == 0
    agent.update(2, 0, -1.0, 3)  # predicted 2.5: within 0.5, discarded
    assert agent.pruned == 1 and agent.stored_instances() == 4 and block.counts[2, 0].sum() == 0
    agent.update(1, 0, -1.0, 4)  # predicted 1.75: off by 2.25, stored
    assert agent.pruned == 1 and block.counts[1, 0, 4] == 1
    agent.update(1, 0, -1.0, 2)  # the pair now has an instance of its own: stored, not interpolated
    assert block.counts[1, 0].sum() == 2 and agent.pruned == 1
    # prediction errors: interpolated where the block holds nothing, counted where it does
    # (1, 0) now known with mean 3: (3, 0) lies on the line from (1, 3) to (4, 4), m = 11/3
    assert block.error(3, 0, 4, 2, interpolate=True) == pytest.approx(1 / 3)
    assert block.error(3, 0, 1, 2, interpolate=True) == 1.0
    assert block.error(3, 0, 4, 2) is None
    assert block.error(1, 0, 4, 2, interpolate=True) == pytest.approx(0.5)  # counted: 1 of 2
    # a zero tolerance keeps everything the line does not hit exactly
    tight = _pruning_agent(0.0)
    tight.update(2, 0, -1.0, 3)
    assert tight.pruned == 0 and tight.blocks[0].counts[2, 0, 3] == 1


def test_planning_uses_the_interpolated_pairs() -> None:
    agent = _pruning_agent(0.5)
    block = agent.blocks[0]
    block.values[:] = [0.0, 10.0, 20.0, 30.0, 40.0]
    q = agent._backup(block)
    # (2, 0): m = 2.5, r = −2; V(2.5) = 25
    assert q[2, 0] == pytest.approx(-2.0 + agent.gamma * 25.0)
    without = MultipleModels(n_states=5, n_actions=1, min_count=2, seed=0)
    without.blocks[0].counts[...] = block.counts
    without.blocks[0].reward_sum[...] = block.reward_sum
    without.max_reward = 0.0
    assert without._backup(without.blocks[0])[2, 0] == 0.0  # unknown: optimistic r_opt / (1 − γ)


def test_pruning_on_the_switching_plant_stores_less() -> None:
    plain, err_plain = _run(0, 900)
    pruned, err_pruned = _run(0, 900, interpolation_tolerance=0.5)
    assert pruned.pruned > 0
    assert pruned.stored_instances() + pruned.pruned <= plain.stored_instances() + 50
    assert pruned.stored_instances() < plain.stored_instances()
    assert pruned.stored_pairs() < plain.stored_pairs()
    assert np.mean(err_pruned) < 2 * np.mean(err_plain)  # still controls the plant
