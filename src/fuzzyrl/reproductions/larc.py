"""LARC learns an associative task that no single automaton can (RL survey §4.2).

The survey's point: probability-vector algorithms search for one globally best action and
cannot associate a different action with each state; associative algorithms (LARC) can,
"by utilizing classification abilities of neural nets", though they "converge rather
slowly".  The world is :class:`~fuzzyrl.envs.bandits.AssociativeBandit` with its default
patterns: the best answer per pattern earns 0.75 on average, either fixed answer 0.5.

Learners (parameters ours, not tuned to a target): LARC with α = 0.5, β = 0.1, θ = 0,
Gaussian noise σ = 0.3, a bias input; and, as the non-associative comparison, L_RI
(a = 0.05) and Interval Estimation (z = 1.96), which ignore the input.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from fuzzyrl.agents import LARC, IntervalEstimation, LinearRewardInaction
from fuzzyrl.envs.bandits import AssociativeBandit
from fuzzyrl.experiments.plots import plot_curves
from fuzzyrl.reproductions import verdicts
from fuzzyrl.reproductions.automata import record
from fuzzyrl.reproductions.base import Comparison, Findings, ReproContext, reproduction, seeds_for
from fuzzyrl.reproductions.units import Unit

ALPHA, BETA, THETA, NOISE_STD = 0.5, 0.1, 0.0, 0.3
LABELS = {"larc": "LARC", "l_ri": "L_RI (non-associative)", "ie": "Interval Estimation (non-associative)"}
WINDOW = 100  # trials in the moving average of the success rate
#: "near the best": within this of the best success rate (LARC explores with noise σ = 0.3)
NEAR_BEST = 0.05


def make_learner(label: str, env: Any, seed: int) -> Any:
    if label == "larc":
        return LARC(env, alpha=ALPHA, beta=BETA, theta=THETA, noise_scale=NOISE_STD, seed=seed)
    if label == "l_ri":
        return LinearRewardInaction(env, a=0.05, seed=seed)
    return IntervalEstimation(env, z=1.96, seed=seed)


def larc_unit(label: str, seed: int, trials: int) -> dict[str, Any]:
    """One learner on the associative task (a reproduction unit): per trial, whether it gave
    the best answer and its reward; its greedy answer to each pattern at the end."""
    env = AssociativeBandit()
    agent = make_learner(label, env, seed)
    h, r = record(agent, trials, lambda info: info["best_answer"])
    return {"hits": h, "rewards": r, "answers": [int(agent.predict(p)[0]) for p in env.patterns]}


@reproduction(
    "larc",
    "LARC on an associative task, against non-associative automata",
    "rl_survey",
    "Survey §4.2; Sutton 1984 (linear-associator reinforcement comparison)",
    quick_seconds=17,
)
def run(ctx: ReproContext) -> Findings:
    n_runs = ctx.budget(30, 100)
    trials = ctx.budget(3000, 10000)
    seeds = seeds_for(n_runs)
    probe = AssociativeBandit()
    best, best_fixed = probe.best_success_rate(), probe.best_fixed_success_rate()
    best_answer = probe.success.argmax(axis=1)

    curves: dict[str, dict[str, np.ndarray]] = {}
    metrics: dict[str, Any] = {"runs": n_runs, "trials": trials, "best_success_rate": best,
                               "best_non_associative_success_rate": best_fixed}  # fmt: skip
    learned_policy = []
    done = iter(ctx.run_units([Unit(larc_unit, {"label": label, "seed": s, "trials": trials}, ("hits", "rewards"))
                               for label in LABELS for s in seeds], "learners"))  # fmt: skip
    for label in LABELS:
        stored = [next(done) for _ in seeds]
        hits = [np.asarray(u["hits"], dtype=np.float64) for u in stored]
        rewards = [np.asarray(u["rewards"], dtype=np.float64) for u in stored]
        if label == "larc":
            learned_policy += [u["answers"] == best_answer.tolist() for u in stored]
        curves[label] = {"reward": np.vstack(rewards), "optimal": np.vstack(hits)}
        last = curves[label]["reward"][:, -trials // 10 :]
        metrics[f"{label}_success_rate_last_10pct"] = float(last.mean())
        metrics[f"{label}_optimal_answer_rate_last_10pct"] = float(curves[label]["optimal"][:, -trials // 10 :].mean())
    metrics["larc_runs_with_optimal_greedy_policy"] = float(np.mean(learned_policy))
    smoothed = _moving(curves["larc"]["reward"].mean(axis=0), WINDOW)
    reach = np.flatnonzero(smoothed >= 0.7)
    metrics["larc_trials_to_mean_success_0_7"] = int(reach[0]) + 1 if reach.size else None
    ctx.write_curve(
        "success.csv",
        {
            "trial": np.arange(1, trials + 1),
            **{f"{k}_success_rate": v["reward"].mean(axis=0) for k, v in curves.items()},
            **{f"{k}_optimal_answer_rate": v["optimal"].mean(axis=0) for k, v in curves.items()},
        },
    )
    plot_curves(
        {LABELS[k]: v["reward"] for k, v in curves.items()},
        ctx.figure_path("success.png"),
        xlabel="trial", ylabel="success rate", smooth=WINDOW, ylim=(0.3, 0.85),
        hlines={"best possible": best, "best without the input": best_fixed},
        title=f"Associative task: success rate ({n_runs} runs, {WINDOW}-trial average)",
    )  # fmt: skip
    larc, ri, ie = (metrics[f"{k}_success_rate_last_10pct"] for k in ("larc", "l_ri", "ie"))
    per_run = curves["larc"]["reward"][:, -trials // 10 :].mean(axis=1)
    n_best = int(np.sum(learned_policy))
    comparisons = [
        Comparison("LARC learns the association (success rate, last 10% of trials)", f"near the best, {best:.2f}",
                   round(larc, 3), verdict=verdicts.equivalence(per_run, best, NEAR_BEST, unit="runs"),
                   note=f"'near' read as within ±{NEAR_BEST} of the best rate"),
        Comparison("LARC's noise-free answer is the best one for every pattern, in most runs",
                   "yes (generalizes over inputs)", f"{n_best} of {n_runs} runs",
                   verdict=verdicts.proportion(n_best, n_runs, 0.5)),
        Comparison("Probability-vector algorithms cannot associate actions with states",
                   f"≤ {best_fixed:.2f} (best fixed answer)", f"L_RI {ri:.3f}, IE {ie:.3f}",
                   verdict=verdicts.check(max(ri, ie) <= best_fixed + 0.03, "success rate ≤ best fixed answer + 0.03",
                                          f"{n_runs} runs each"),
                   note="they never see the input, so they cannot beat the best fixed answer", kind="sanity"),
        Comparison("Associative algorithms converge rather slowly", "slowly (qualitative)",
                   f"mean success ≥ 0.7 after {metrics['larc_trials_to_mean_success_0_7']} trials", kind="demo",
                   note="a 4-pattern task is too small to judge 'slowly'; no paper number to compare"),
    ]  # fmt: skip
    notes = (
        "The survey gives the LARC equations but no task or numbers; the task, noise distribution (Gaussian "
        "from one uniform draw), bias input and learning rates are ours. Success rate = reward per trial "
        "averaged over runs, 95% bootstrap bands over runs. The non-associative learners ignore the "
        "input and so cannot beat the best fixed answer (0.5 here)."
    )
    return Findings(metrics, comparisons, notes)


def _moving(y: np.ndarray, w: int) -> np.ndarray:
    c = np.cumsum(y)
    out = c.copy()
    out[w:] = c[w:] - c[:-w]
    return out / np.minimum(np.arange(1, y.size + 1), w)
