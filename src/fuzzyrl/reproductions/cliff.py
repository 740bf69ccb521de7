"""CliffWorld (Costello 2007 §3.2): Sutton & Barto's Example 6.6 and the thesis's Fig. 4.

1. **Sutton & Barto Example 6.6 (Fig. 6.4)**: ε-greedy with ε = 0.1, α = 0.5, γ = 1, 500
   episodes, averaged over many independent runs.  Sarsa learns the safe path and earns about
   −25 per episode online; Q-learning learns the optimal cliff-edge path but, exploring,
   falls off now and then and earns about −50.
2. **Costello's Fig. 4**: his C++ learner "after 5×10⁴ CliffWorld episodes" shows "the fully
   converged optimal path".  His learner is the one of §3.3: Q-learning, α = 1/n(s,a),
   γ = 0.9, 90% exploitation (ε = 0.1).  We train it for 5×10⁴ episodes on several seeds
   and record at 10³, 10⁴ and 5×10⁴ episodes whether its greedy path from the start is the
   optimal 13-step cliff-edge path, and the first checkpoint (every 10³ episodes) from
   which it stays so.  The thesis does not give the learner's γ for CliffWorld; γ = 1, the
   task's own (undiscounted), is run as a labelled variant.

Verdicts: Fig. 6.4 is "from a single run, but smoothed", so each return level is compared with
a prediction interval of one of our runs (the figure read to ±5); the greedy paths and the
thesis's Fig. 4 (one run shown) are read as "most runs do", with Wilson intervals; "fully
converged" as "most runs stay optimal at every checkpoint of the last 10⁴ episodes".
"""

from __future__ import annotations

from typing import Any

import numpy as np

from fuzzyrl.agents import EpsilonGreedy, QLearning, Sarsa, train_batch
from fuzzyrl.envs.grid.cliff import CliffWorld
from fuzzyrl.envs.registration import make
from fuzzyrl.experiments.plots import plot_curves
from fuzzyrl.planning.value_iteration import value_iteration
from fuzzyrl.reproductions import verdicts
from fuzzyrl.reproductions.base import Comparison, Findings, ReproContext, reproduction, seeds_for, stack_curves
from fuzzyrl.reproductions.intervals import fraction_interval, interval_text, mean_interval, median_interval
from fuzzyrl.reproductions.units import Unit

ENV_ID = "fuzzyrl/CliffWorld-v0"
EPISODES = 500
ALPHA, GAMMA, EPSILON = 0.5, 1.0, 0.1
#: the thesis's learner (§3.3): α = 1/n(s,a), γ = 0.9, ε = 0.1; and its γ = 1 variant
THESIS_GAMMAS = {"thesis_learner": 0.9, "thesis_learner_gamma_1": 1.0}
THESIS_EPISODES = 50_000
THESIS_CHECK_EVERY = 1_000
THESIS_REPORTED = (1_000, 10_000, 50_000)
#: "stays optimal": optimal at every checkpoint of the last 10⁴ episodes
THESIS_STAYS_FROM = 40_000
#: how precisely a level can be read off Fig. 6.4 (gridlines every 25)
FIG_READING_MARGIN = 5.0


def classify_path(path: list[int]) -> str:
    """``"cliff_edge"`` when the greedy path runs along the row just above the cliff (row 2,
    columns 1–10), ``"safe"`` when it reaches the goal another way, ``"fails"`` otherwise."""
    if not path or path[-1] != 47:
        return "fails"
    edge = {2 * 12 + c for c in range(1, 11)}
    return "cliff_edge" if edge <= set(path) else "safe"


def is_optimal_path(path: list[int]) -> bool:
    """The 13-step cliff-edge path (the only shortest one)."""
    return classify_path(path) == "cliff_edge" and len(path) - 1 == 13


def _train(cls: type, seeds: list[int], episodes: int) -> list:
    return train_batch(
        cls, ENV_ID, seeds, total_episodes=episodes,
        alpha=ALPHA, gamma=GAMMA, exploration=EpsilonGreedy(EPSILON),
    )  # fmt: skip


def thesis_learner_run(
    seed: int, gamma: float, episodes: int = THESIS_EPISODES
) -> tuple[dict[int, bool], int | None, float]:
    """Train the thesis's learner; whether its greedy path is optimal at every checkpoint,
    the first checkpoint from which it stays optimal (``None``: not optimal at the end), and
    ``max_a Q(start, a) − V*(start)`` at the end."""
    world = CliffWorld()
    agent = QLearning(make(ENV_ID), alpha="1/n", gamma=gamma, exploration=EpsilonGreedy(EPSILON), seed=seed)
    optimal: dict[int, bool] = {}
    first: int | None = None  # the first checkpoint from which every later one is optimal
    for done in range(THESIS_CHECK_EVERY, episodes + 1, THESIS_CHECK_EVERY):
        agent.learn(None, total_episodes=THESIS_CHECK_EVERY)
        ok = is_optimal_path(world.greedy_path(agent.q_table))
        optimal[done] = ok
        first = (done if first is None else first) if ok else None
    v_star = value_iteration(world, gamma)[0][world.start_state_index]
    return optimal, first, float(agent.q_table[world.start_state_index].max() - v_star)


def thesis_unit(seed: int, gamma: float) -> dict[str, Any]:
    """:func:`thesis_learner_run` as a reproduction unit (checkpoints keyed by their episode as text)."""
    optimal, first, error = thesis_learner_run(seed, gamma)
    return {"optimal": {str(e): ok for e, ok in optimal.items()}, "first": first, "error": error}


def _thesis_learner(ctx: ReproContext, seeds: list[int], metrics: dict[str, Any]) -> None:
    done = iter(ctx.run_units([Unit(thesis_unit, {"seed": s, "gamma": gamma}, ("optimal", "first"))
                               for gamma in THESIS_GAMMAS.values() for s in seeds], "α=1/n, 5×10⁴ episodes"))
    for key in THESIS_GAMMAS:
        stored = [next(done) for _ in seeds]
        runs = [(r["optimal"], r["first"], r["error"]) for r in stored]
        metrics[f"{key}_optimal_path_runs"] = {
            str(e): fraction_interval(sum(r[0][str(e)] for r in runs), len(runs)) for e in THESIS_REPORTED
        }
        metrics[f"{key}_first_lasting_optimal_episode"] = median_interval([r[1] for r in runs])
        stays = sum(r[1] is not None and r[1] <= THESIS_STAYS_FROM for r in runs)
        metrics[f"{key}_stays_optimal_last_10000"] = fraction_interval(stays, len(runs))
        metrics[f"{key}_start_value_error_at_end"] = mean_interval([r[2] for r in runs])


@reproduction(
    "cliff",
    "Cliff walking: Sarsa vs Q-learning (Sutton & Barto Example 6.6)",
    "costello2007",
    "Costello 2007 §3.2; Sutton & Barto 1998 Example 6.6, Fig. 6.4",
)
def run(ctx: ReproContext) -> Findings:
    n_runs = ctx.budget(50, 200)
    seeds = seeds_for(n_runs)
    world = CliffWorld()
    curves: dict[str, np.ndarray] = {}
    paths: dict[str, list[str]] = {}
    metrics: dict[str, Any] = {}
    for label, cls in ctx.track([("sarsa", Sarsa), ("qlearning", QLearning)], "training"):
        agents = _train(cls, seeds, EPISODES)
        runs = stack_curves([a.episode_returns for a in agents], EPISODES)
        curves[label] = runs
        kinds = [classify_path(world.greedy_path(a.q_table)) for a in agents]
        paths[label] = kinds
        metrics[f"{label}_return_400_500"] = float(runs[:, 400:500].mean())
        metrics[f"{label}_greedy_path"] = max(set(kinds), key=kinds.count)
        metrics[f"{label}_greedy_path_fractions"] = {k: kinds.count(k) / len(kinds) for k in sorted(set(kinds))}
    metrics["runs"] = n_runs
    ctx.write_curve(
        "returns.csv",
        {"episode": np.arange(1, EPISODES + 1), **{f"{k}_mean": v.mean(axis=0) for k, v in curves.items()}},
    )
    plot_curves(
        {"Sarsa": curves["sarsa"], "Q-learning": curves["qlearning"]},
        ctx.figure_path("returns.png"),
        xlabel="episode", ylabel="sum of rewards during episode", smooth=10, ylim=(-100, 0),
        title=f"Cliff walking, ε={EPSILON}, α={ALPHA} ({n_runs} runs, 10-episode moving average)",
    )  # fmt: skip
    for label in ("sarsa", "qlearning"):
        metrics[f"{label}_return_400_500_per_run"] = mean_interval(curves[label][:, 400:500].mean(axis=1))
    _thesis_learner(ctx, seeds_for(ctx.budget(10, 30)), metrics)
    sarsa_path, q_path = metrics["sarsa_greedy_path"], metrics["qlearning_greedy_path"]
    ci = {k: interval_text(metrics[f"{k}_return_400_500_per_run"], "{:.1f}") for k in ("sarsa", "qlearning")}
    per_run = {k: curves[k][:, 400:500].mean(axis=1) for k in ("sarsa", "qlearning")}
    n_safe, n_edge = paths["sarsa"].count("safe"), paths["qlearning"].count("cliff_edge")
    reading = f"the figure read to ±{FIG_READING_MARGIN:g} (gridlines every 25); Fig. 6.4 is a single smoothed run"
    comparisons = [
        Comparison("Sarsa return per episode, episodes 400–499 (α = 0.5)", "≈ −25 (Fig. 6.4)", ci["sarsa"],
                   verdict=verdicts.single_run(-25.0, per_run["sarsa"], FIG_READING_MARGIN), note=reading),
        Comparison("Q-learning return per episode, episodes 400–499 (α = 0.5)", "≈ −50 (Fig. 6.4)", ci["qlearning"],
                   verdict=verdicts.single_run(-50.0, per_run["qlearning"], FIG_READING_MARGIN), note=reading),
        Comparison("Sarsa greedy path after 500 episodes (α = 0.5): most runs take the safe path", "safe",
                   f"{sarsa_path} ({n_safe} of {n_runs} runs)", verdict=verdicts.proportion(n_safe, n_runs, 0.5)),
        Comparison("Q-learning greedy path after 500 episodes (α = 0.5, S&B's learner): most runs take the cliff edge",
                   "cliff edge (optimal)", f"{q_path} ({n_edge} of {n_runs} runs)",
                   verdict=verdicts.proportion(n_edge, n_runs, 0.5)),
        *_thesis_rows(metrics),
    ]  # fmt: skip
    thesis = metrics["thesis_learner_optimal_path_runs"]
    loops = paths["sarsa"].count("fails")
    notes = (
        "Sutton & Barto plot a single smoothed run; we average independent seeded runs and show a 95% "
        "bootstrap band. Greedy paths follow the lowest-index best action from the start. "
        f"{loops} of {n_runs} Sarsa runs have a greedy policy that loops: on the safe top row an action "
        "never tried keeps its initial Q = 0, above every tried action's negative value; all other "
        "Sarsa runs take the safe path. The thesis's learner (α = 1/n) is far slower: its action values near the "
        "start are averages of every target since the first episode, so after 5×10⁴ episodes they are still above "
        f"V* (max Q − V* at the start {interval_text(metrics['thesis_learner_start_value_error_at_end'], '{:.2f}')}) "
        "and close to one another, and in the runs whose greedy path is not the cliff edge it loops (e.g. "
        f"bumping the left wall); optimal in {thesis[str(THESIS_EPISODES)]['k']} of "
        f"{thesis[str(THESIS_EPISODES)]['n']} runs at 5×10⁴ episodes (Wilson 95% interval in the metrics). The "
        "thesis shows one run; a verdict of 'converged' needs most runs optimal."
    )
    return Findings(metrics, comparisons, notes)


def _thesis_rows(m: dict[str, Any]) -> list[Comparison]:
    """The thesis shows one run: "a run shows the optimal path after 5×10⁴ episodes" is read as
    "most runs do" (a proportion against one half), and "fully converged" as "most runs stay
    optimal over the last 10⁴ episodes"; the γ = 1 variant is a demo (the thesis's γ is not
    stated)."""
    rows = []
    for key, gamma in THESIS_GAMMAS.items():
        runs = m[f"{key}_optimal_path_runs"]
        txt = "; ".join(f"{e:.0e} episodes: {runs[str(e)]['k']} of {runs[str(e)]['n']}" for e in THESIS_REPORTED)
        first = m[f"{key}_first_lasting_optimal_episode"]
        at_end, stays = runs[str(THESIS_EPISODES)], m[f"{key}_stays_optimal_last_10000"]
        if gamma != THESIS_GAMMAS["thesis_learner"]:
            rows.append(Comparison(
                f"thesis learner (α = 1/n, ε = 0.1, γ = {gamma:g}) shows the optimal path after 5×10⁴ episodes",
                "not run (γ not stated)", f"runs with the optimal greedy path — {txt}; staying optimal over the last "
                f"10⁴ episodes {stays['k']} of {stays['n']}", kind="demo",
                note="γ = 1 variant: the thesis's γ for CliffWorld is not stated",
            ))  # fmt: skip
            continue
        rows.append(Comparison(
            f"thesis learner (α = 1/n, ε = 0.1, γ = {gamma:g}) shows the optimal path after 5×10⁴ episodes (Fig. 4): "
            "most runs do", "optimal path (one run shown)", f"runs with the optimal greedy path — {txt}",
            verdict=verdicts.proportion(at_end["k"], at_end["n"], 0.5),
            note="the thesis shows one run; the claim read as 'a typical run shows it'",
        ))  # fmt: skip
        rows.append(Comparison(
            f"thesis learner (γ = {gamma:g}) has converged by 5×10⁴ episodes: most runs stay optimal over the last "
            "10⁴ episodes (every 10³)", "fully converged optimal path", f"{stays['k']} of {stays['n']} runs; first "
            f"lasting checkpoint: median {interval_text(first, '{:.0f}')} episodes",
            verdict=verdicts.proportion(stays["k"], stays["n"], 0.5),
        ))  # fmt: skip
    return rows
