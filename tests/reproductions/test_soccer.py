"""The soccer reproduction's pieces: per-window ratios, the bootstrap interval, the even-teams
expectation, and the tick caps that keep every match bounded."""

from __future__ import annotations

import math

import numpy as np

from fuzzyrl.envs.soccer import decision as dp
from fuzzyrl.reproductions.soccer import (
    LearnerMatch,
    ScriptedMatch,
    bootstrap_ratio_interval,
    expected_window_ratio,
    overall_ratio,
    play,
    seed_interval,
    window_ratios,
)  # fmt: skip


def test_window_ratios_by_hand() -> None:
    scorers = [0] * 5 + [1] * 10 + [1] * 15 + [0] * 3  # 5:10, then 0:15 (counts as 15/1), 3 left over
    assert window_ratios(scorers).tolist() == [2.0, 15.0]


def test_expected_window_ratio_is_the_binomial_mean() -> None:
    rng = np.random.default_rng(0)
    x = rng.binomial(15, 0.5, 200_000)
    assert math.isclose(expected_window_ratio(0.5), float(((15 - x) / np.maximum(x, 1)).mean()), rel_tol=0.01)
    assert expected_window_ratio(1.0) == 0.0


def test_bootstrap_interval_brackets_the_mean() -> None:
    scorers = [0, 1] * 30
    lo, hi = bootstrap_ratio_interval(scorers, np.random.default_rng(1))
    mean = float(window_ratios(scorers).mean())
    assert lo < mean < hi and lo > 0.2 and hi < 4.0
    assert all(math.isnan(v) for v in bootstrap_ratio_interval([0, 1], np.random.default_rng(1)))


def test_overall_ratio_and_the_interval_over_seeds() -> None:
    assert overall_ratio([0, 1, 1, 1]) == 3.0 and overall_ratio([1, 1]) == 2.0  # no goal of ours: /1
    m, lo, hi = seed_interval([2.0, 4.0, 6.0])
    assert m == 4.0 and math.isclose(hi - m, 4.303 * 2.0 / math.sqrt(3)) and lo < m < hi
    assert seed_interval([5.0]) == [5.0, 5.0, 5.0]


def test_matches_stop_at_their_tick_caps() -> None:
    m = ScriptedMatch(None, seed=1)
    results = [m.next_goal(300) for _ in range(3)]
    assert m.ticks <= 900 and all(r in (-1, 0, 1) for r in results)
    assert m.scorers == [r for r in results if r >= 0]
    learner = LearnerMatch(4, seed=0)
    start = learner.ticks
    assert learner.next_goal(200) in (-1, 0, 1)
    assert learner.ticks - start <= 200 + learner.env.max_episode_ticks  # one step is capped too


def test_a_learner_records_goals_and_the_states_before_them() -> None:
    learner = LearnerMatch(4, seed=3)
    assert play(learner, 4) == ""
    assert len(learner.scorers) == 4 and int(learner.preceding.sum()) >= 4
    info = learner.env._info()
    assert [learner.scorers.count(0), learner.scorers.count(1)] == [info["goals_scored"], info["goals_conceded"]]
    assert int(np.asarray(learner.agent.visits).sum()) == learner.decisions  # every decision was one 1/n update
    assert learner.greedy_table().shape == (128,)


def test_scripted_match_runs_table_policies_inside_the_kernel() -> None:
    m = ScriptedMatch(dp.scripted_with_exploration(0.1), seed=2)
    assert play(m, 3) == "" and len(m.scorers) == 3


def test_pooled_interval_is_the_ratio_of_totals_with_a_positive_log_scale_interval() -> None:
    from fuzzyrl.reproductions.soccer import pooled_interval

    r, lo, hi = pooled_interval([10, 20, 30], [30, 40, 80])  # 150 / 60
    assert math.isclose(r, 2.5) and 0 < lo < r < hi
    # by hand: residuals C − R·S = 5, −10, 5; var = 150 · 3/2 / 60²; half-width t₂ · se / R on log(R)
    se = math.sqrt(150 * 1.5) / 60
    assert math.isclose(math.log(hi / r), 4.302653 * se / 2.5, rel_tol=1e-4)
    assert math.isclose(math.log(r / lo), math.log(hi / r))
    wild = pooled_interval([1, 30, 2], [60, 5, 70])  # a spread that a linear interval would take below 0
    assert wild[1] > 0 and wild[1] < wild[0] < wild[2]
    assert pooled_interval([0], [12]) == [12.0, 12.0, 12.0]  # scored 0 counts as 1


def test_log_mean_interval_stays_positive() -> None:
    from fuzzyrl.reproductions.soccer import log_mean_interval, seed_interval

    values = [0.5, 9.0, 1.0]
    assert seed_interval(values)[1] < 0  # the t-interval of the mean goes below zero
    m, lo, hi = log_mean_interval(values)
    assert math.isclose(m, np.mean(values)) and 0 < lo < m < hi


def test_per_player_tables_blue_side_and_other_macro_actions() -> None:
    from fuzzyrl.reproductions.soccer import MACRO_SETS

    per = LearnerMatch(4, seed=2, semantics="thesis", tables="per_player")
    assert play(per, 3) == "" and len(per.agents) == 4
    visits = [int(np.asarray(a.visits).sum()) for a in per.agents]
    assert sum(visits) > 0 and sum(visits) <= per.decisions  # each player's first decision has no update yet
    blue = LearnerMatch(4, seed=2, team=1)
    assert play(blue, 3) == ""
    info = blue.env._info()
    assert blue.env.learners == [6, 7, 8, 9]
    assert [blue.scorers.count(0), blue.scorers.count(1)] == [info["goals_scored"], info["goals_conceded"]]
    other = LearnerMatch(4, seed=2, macro_actions=MACRO_SETS["single_components"])
    assert play(other, 3) == "" and other.env.macro_actions == (64, 16, 8, 2)


def test_random_play_by_some_players_leaves_the_others_scripted() -> None:
    m = ScriptedMatch(dp.random_policy, seed=1, semantics="thesis", players=(3,))
    assert [h is dp.random_policy for h in m.game.handlers[:5]] == [False, False, False, True, False]
    assert m.game.params.act_semantics == "thesis"
    assert play(m, 2) == ""


def test_jobs_give_the_same_matches_in_worker_processes(tmp_path) -> None:
    from fuzzyrl.experiments.executors import LocalExecutor
    from fuzzyrl.reproductions.soccer import _job
    from fuzzyrl.reproductions.units import Unit, UnitBook

    units = [Unit(_job, {"sem": "thesis", "name": "random_4", "seed": 1, "goals": 3}),
             Unit(_job, {"sem": "fuzzyrl", "name": "learner4", "seed": 2, "goals": 3})]
    here = UnitBook("soccer", tmp_path / "here").run(units)
    there = UnitBook("soccer", tmp_path / "there", executor=LocalExecutor(2)).run(units)
    assert [h["scorers"] for h in here] == [t["scorers"] for t in there]
    assert [h["ticks"] for h in here] == [t["ticks"] for t in there]
    assert np.array_equal(here[1]["q_tables"], there[1]["q_tables"])
