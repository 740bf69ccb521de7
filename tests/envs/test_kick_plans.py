"""Every noiseless kick plan of up to 3 kicks: the batched enumeration replays on the env step
by step, and the default fuzzy reward's optimum is the task (Zhai et al. 2009; issue 7)."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from fuzzyrl.envs.kick import RoboCupKickEnv, kick_features, kick_outcome_features
from fuzzyrl.envs.kick.plans import PlanTable, enumerate_plans, graded_conclusions
from fuzzyrl.fuzzy import load_builtin
from fuzzyrl.rewards import FuzzyReward


@pytest.fixture(scope="module")
def plans() -> PlanTable:
    return enumerate_plans(RoboCupKickEnv(noise=False), max_kicks=3)


def sparse(obs: np.ndarray, info: dict[str, np.ndarray]) -> np.ndarray:
    return info["success"].astype(np.float64)


def _plans_on_the_env(env: RoboCupKickEnv, start: int, max_kicks: int) -> set[tuple[tuple[int, ...], bool]]:
    """Every episode-ending action sequence from ``start``, by stepping the env itself."""
    found = set()

    def walk(state: dict, seq: tuple[int, ...]) -> None:
        for a in range(env.final_action + 1):
            env.set_state(state)
            *_, term, _, info = env.step(a)
            if term:
                found.add((seq + (a,), bool(info["success"])))
            elif len(seq) + 1 < max_kicks:
                walk(env.get_state(), seq + (a,))

    env.reset(options={"ball_pos": env.points[start]})
    walk(env.get_state(), ())
    return found


def test_every_plan_replays_on_the_env(plans: PlanTable) -> None:
    env = RoboCupKickEnv(noise=False)
    for start, kicks in ((1, 3), (14, 2)):  # a ball in front (all plans), one behind (up to 2 kicks)
        rows = np.flatnonzero((plans.start == start) & (plans.length <= kicks))
        listed = {(tuple(int(a) for a in plans.actions[p] if a >= 0), bool(plans.success[p])) for p in rows}
        assert listed == _plans_on_the_env(env, start, kicks)
    for p in np.random.default_rng(0).choice(len(plans.start), 200, replace=False):
        env.reset(options={"ball_pos": env.points[plans.start[p]]})
        for k in range(plans.length[p]):
            obs, reward, term, trunc, info = env.step(int(plans.actions[p, k]))
            assert obs == plans.obs[p, k]
            for key, value in info.items():
                assert plans.info[key][p, k] == pytest.approx(value), key
        assert term and not trunc and info["success"] == plans.success[p] == (reward == 1.0)


def test_the_default_rule_table_is_built_from_the_successful_plans(plans: PlanTable) -> None:
    shipped = load_builtin("kick_reward")
    labels = [t for r in shipped.rules for _, t in r.consequents]
    assert graded_conclusions(plans, shipped, kick_features) == labels  # the file is the procedure's output
    shares, base = plans.rule_success_shares(shipped, kick_features)
    assert base == pytest.approx(plans.success[:, None].repeat(3, 1)[plans.actions >= 0].mean())
    assert labels[2] == "Medium" and shares[2] > base  # a ball held behind: on the way of every 3-kick success
    hand = load_builtin("kick_reward_hand")  # the hand-chosen table, kept as an ablation
    assert [t for r in hand.rules for _, t in r.consequents][2] == "Low"
    three = plans.success & (plans.length == 3)
    assert three.sum() > 0 and np.all(np.abs(plans.info["angle"][three, 0]) > 90.0)


def test_first_kick_informativeness(plans: PlanTable) -> None:
    rows, good = plans.first_kicks()
    assert len(rows) == 20 * 21 and good.sum() == 264  # every (start, first kick); 264 can still succeed
    got = {name: plans.first_kick_informativeness(FuzzyReward(load_builtin(name), kick_features))["p_good_over_bad"]
           for name in ("kick_reward", "kick_reward_hand")}
    assert got["kick_reward"] == pytest.approx(0.6879, abs=1e-4)  # golden
    assert got["kick_reward_hand"] == pytest.approx(0.5737, abs=1e-4)
    assert plans.first_kick_informativeness(sparse)["p_good_over_bad"] == 0.5  # no first kick succeeds at once


def test_the_default_fuzzy_reward_makes_the_task_optimal(plans: PlanTable) -> None:
    fuzzy = FuzzyReward(load_builtin("kick_reward"), kick_features)
    assert plans.optimum_success(fuzzy) == 1.0
    assert plans.gain_optimal_success(fuzzy) == 1.0
    assert plans.optimum_success(sparse) == plans.gain_optimal_success(sparse) == 1.0
    # the ablation (fuzzyrl's first reward) makes one failing kick the best plan from several starts
    outcome = FuzzyReward(load_builtin("kick_reward_outcome"), kick_outcome_features)
    assert plans.optimum_success(outcome) == pytest.approx(0.7)
    assert plans.gain_optimal_success(outcome) == pytest.approx(0.5)
    assert sum(len(b[0]) == 1 for b in plans.best_plans(outcome)) == 6


def test_gain_optimal_policy_against_brute_force() -> None:
    rng = np.random.default_rng(3)
    n_starts, per = 3, 4
    length = rng.integers(1, 4, n_starts * per)
    actions = np.where(np.arange(3)[None, :] < length[:, None], 0, -1)
    reward = rng.normal(size=(n_starts * per, 3))
    success = rng.random(n_starts * per) < 0.5
    table = PlanTable(n_starts, np.repeat(np.arange(n_starts), per), actions, length, success,
                      np.zeros_like(actions), {"r": reward})
    total = np.where(actions >= 0, reward, 0.0).sum(axis=1)
    best = max(itertools.product(range(per), repeat=n_starts),
               key=lambda c: sum(total[s * per + j] for s, j in enumerate(c)) / sum(length[s * per + j]
                                                                                  for s, j in enumerate(c)))
    expect = np.mean([success[s * per + j] for s, j in enumerate(best)])
    assert table.gain_optimal_success(lambda obs, info: info["r"]) == pytest.approx(expect)
