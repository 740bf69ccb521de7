"""Poole's GridWorld with the thesis's settings (Costello 2007 §3.3, Figs. 7–8), graded.

Q-learning, γ = 0.9, α = 1/n(s,a), 90% exploitation (ε = 0.1), 10⁷ steps; Costello reports
that after about 10⁷ steps the optimal policy was reliably shown.  We compute the optimum
by value iteration on the known model (policy iteration must agree) and grade the learned
greedy policy (lowest index among ties) at 10⁶, 10⁷ and, with ``--full``, 10⁸ steps:

* the number of states whose greedy action is not optimal (optimal action values tying
  within 1e-6 all count as optimal);
* the value it loses, ``V*(s) − V^π(s)`` per state (π evaluated exactly on the model), its
  maximum and mean over the 100 states, and its mean over the start corners.

Two worlds: the one §3.3.1 describes (control noise 0.3, restarts in a random corner) and
the one §3.3.2 implies for the later runs, where the noise and the random restarts had been
taken out for the comparison tests and only "the three random steps were added back in to
the learner" (noise 0, every restart and teleport to (0,0)).  From that one start about half
the states are visited fewer than 100 times in 10⁷ steps, so there the claim is graded on the
greedy path from the start (its value loss is zero); "reliably" is read as "in most runs"
(Wilson interval).

Beside the learner, dynamic programming for the average-reward criterion (Zhai et al. 2009's
R-learning; RL survey §4.3's DP): relative value iteration gives the optimal gain ρ* of the
§3.3.1 world, and R-learning's ρ (ε = 0.1, α = 0.05, ρ's step β falling linearly from 10⁻³
to 10⁻⁵ over the run; our choices) is checked against it.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from fuzzyrl.agents import EpsilonGreedy, Linear, QLearning, RLearning, VisitCountStepSize
from fuzzyrl.envs.grid.poole import CORNERS, PooleGridWorld, state_of
from fuzzyrl.experiments.plots import plot_curves
from fuzzyrl.planning.policy_iteration import greedy_actions, policy_iteration, value_loss
from fuzzyrl.planning.relative_value_iteration import policy_gain, relative_value_iteration
from fuzzyrl.planning.value_iteration import greedy_policy, value_iteration
from fuzzyrl.reproductions import verdicts
from fuzzyrl.reproductions.base import Comparison, Findings, ReproContext, reproduction, seeds_for
from fuzzyrl.reproductions.intervals import fmt_ci, mean_ci, mean_interval
from fuzzyrl.reproductions.pictures import policy_figure
from fuzzyrl.reproductions.units import Unit

GAMMA, EPSILON = 0.9, 0.1
THESIS_STEPS = 10_000_000
#: (key prefix, PooleGridWorld arguments, label)
WORLDS: tuple[tuple[str, dict[str, Any], str], ...] = (
    ("", {"noise": 0.3, "random_restarts": True}, "§3.3.1: noise 0.3, random corner restarts"),
    ("noise_off_", {"noise": 0.0, "random_restarts": False}, "§3.3.2: noise and restarts off"),
)
R_ALPHA = 0.05
#: R-learning's ρ (and its greedy policy's gain) within this share of ρ*
GAIN_MARGIN = 0.02
#: a start value loss below this counts as an optimal greedy path from the start
PATH_ATOL = 1e-6


def mismatched_states(q: np.ndarray, optimal: list[set[int]]) -> set[int]:
    """States whose greedy action (lowest index among ties) is not optimal."""
    best = q.argmax(axis=1)
    return {s for s, acts in enumerate(optimal) if int(best[s]) not in acts}


def grade(model: PooleGridWorld, q: np.ndarray, v_star: np.ndarray, optimal: list[set[int]]) -> dict[str, Any]:
    """The graded measures of one Q-table (module docstring)."""
    loss = value_loss(model, q, GAMMA, v_star=v_star)
    starts = sorted({state_of(x, y) for x, y in (CORNERS if model.random_restarts else CORNERS[:1])})
    bad = mismatched_states(q, optimal)
    return {
        "suboptimal_states": len(bad),
        "max_value_loss": float(loss.max()),
        "mean_value_loss": float(loss.mean()),
        "start_value_loss": float(loss[starts].mean()),
        "rows": sorted(s // 10 for s in bad),
    }


def _curve_points(graded: list[int]) -> np.ndarray:
    points = np.unique(np.concatenate([np.round(np.logspace(3, np.log10(graded[-1]), 33)), graded]))
    return points.astype(np.int64)


def grid_seed_unit(world: dict[str, Any], graded: list[int], seed: int) -> dict[str, Any]:
    """One seed's Q-learner on one world (a reproduction unit): its grades at ``graded`` steps,
    its fraction-optimal curve, its last table and the states it visited under 100 times."""
    model = PooleGridWorld(**world)
    v_star, q_star = value_iteration(model, GAMMA)
    optimal = greedy_policy(q_star, atol=1e-6)
    agent = QLearning(PooleGridWorld(**world), alpha="1/n", gamma=GAMMA, exploration=EpsilonGreedy(EPSILON),
                      seed=seed)  # fmt: skip
    done, fractions, grades = 0, [], []
    for cp in _curve_points(graded):
        agent.learn(int(cp) - done)
        done = int(cp)
        fractions.append(1.0 - len(mismatched_states(agent.q_table, optimal)) / 100)
        if done in graded:
            grades.append(grade(model, agent.q_table, v_star, optimal))
    return {"grades": grades, "fractions": fractions, "table": agent.q_table,
            "rarely_visited": int((agent.visits.sum(axis=1) < 100).sum())}  # fmt: skip


def _train_world(ctx: ReproContext, kwargs: dict[str, Any], graded: list[int], seeds: list[int]) -> dict[str, Any]:
    """Train one Q-learner per seed on one world (one unit per seed); the grades at ``graded``
    steps, the fraction-optimal curves and the last tables."""
    model = PooleGridWorld(**kwargs)
    v_star, q_star = value_iteration(model, GAMMA)
    optimal = greedy_policy(q_star, atol=1e-6)
    runs = ctx.run_units([Unit(grid_seed_unit, {"world": kwargs, "graded": graded, "seed": seed}, ("grades",))
                          for seed in seeds], f"runs of {graded[-1]:.0e} steps ({kwargs})")  # fmt: skip
    grades = {g: [r["grades"][i] for r in runs] for i, g in enumerate(graded)}
    return {"model": model, "v_star": v_star, "q_star": q_star, "optimal": optimal, "grades": grades,
            "curve_points": _curve_points(graded), "curves": np.asarray([r["fractions"] for r in runs]),
            "tables": [np.asarray(r["table"], dtype=np.float64) for r in runs],
            "rarely_visited": [r["rarely_visited"] for r in runs]}  # fmt: skip


def _graded_metrics(prefix: str, grades: dict[int, list[dict[str, Any]]]) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for key in ("suboptimal_states", "max_value_loss", "mean_value_loss", "start_value_loss"):
        out[f"{prefix}{key}"] = {str(g): mean_interval([r[key] for r in runs]) for g, runs in grades.items()}
    return out


def r_learning_unit(seed: int, steps: int) -> dict[str, float]:
    """One seed of R-learning on the §3.3.1 world (a reproduction unit): its final ρ and its
    greedy policy's gain."""
    agent = RLearning(PooleGridWorld(), alpha=R_ALPHA, beta=Linear(1e-3, 1e-5, steps),
                      exploration=EpsilonGreedy(EPSILON), seed=seed)  # fmt: skip
    agent.learn(steps)
    return {"rho": agent.rho, "gain": policy_gain(PooleGridWorld(), greedy_actions(agent.q_table))}


def _r_learning(ctx: ReproContext, seeds: list[int], steps: int) -> dict[str, Any]:
    """R-learning's final ρ and its greedy policy's gain on the §3.3.1 world, per seed."""
    runs = ctx.run_units([Unit(r_learning_unit, {"seed": seed, "steps": steps}, ("rho", "gain")) for seed in seeds],
                         "R-learning")  # fmt: skip
    return {"rho": mean_interval([r["rho"] for r in runs]),
            "greedy_policy_gain": mean_interval([r["gain"] for r in runs]), "steps": steps}  # fmt: skip


def probe_unit(steps: int) -> dict[str, Any]:
    """The diagnostic learner (α = 1/n^0.6, seed 0) on the §3.3.1 world: its grade."""
    model = PooleGridWorld()
    v_star, q_star = value_iteration(model, GAMMA)
    probe = QLearning(PooleGridWorld(), alpha=VisitCountStepSize(0.6), gamma=GAMMA,
                      exploration=EpsilonGreedy(EPSILON), seed=0).learn(steps)  # fmt: skip
    return grade(model, probe.q_table, v_star, greedy_policy(q_star, atol=1e-6))


@reproduction(
    "gridworld",
    "Poole's GridWorld: Q-learning reaches the optimal policy after about 10⁷ steps",
    "costello2007",
    "Costello 2007 §3.3, Figs. 7–8; Poole's GridWorld applet; Zhai et al. 2009 (R-learning)",
    quick_seconds=17,
)
def run(ctx: ReproContext) -> Findings:
    n_runs = ctx.budget(4, 10)
    graded = ctx.budget([1_000_000, THESIS_STEPS], [1_000_000, THESIS_STEPS, 100_000_000])
    seeds = seeds_for(n_runs)
    metrics: dict[str, Any] = {"runs": n_runs, "graded_steps": graded}
    results: dict[str, dict[str, Any]] = {}
    for prefix, kwargs, _ in WORLDS:
        res = _train_world(ctx, kwargs, graded, seeds)
        results[prefix] = res
        metrics.update(_graded_metrics(prefix, res["grades"]))
        at = res["grades"][THESIS_STEPS]
        metrics[f"{prefix}runs_optimal_after_10_7_steps"] = sum(r["suboptimal_states"] == 0 for r in at)
        metrics[f"{prefix}runs_optimal_path_after_10_7_steps"] = sum(r["start_value_loss"] < PATH_ATOL for r in at)
        metrics[f"{prefix}states_visited_under_100"] = res["rarely_visited"]
        metrics[f"{prefix}runs_optimal_by_steps"] = {
            str(g): sum(r["suboptimal_states"] == 0 for r in runs) for g, runs in res["grades"].items()
        }
        rows = np.bincount(np.concatenate([r["rows"] for r in at]).astype(np.int64), minlength=10)
        metrics[f"{prefix}suboptimal_states_by_row_after_10_7_steps"] = rows.tolist()
        metrics[f"{prefix}optimal_value_at_start"] = float(res["v_star"][0])
    thesis = results[""]
    metrics["policy_iteration_max_abs_difference_from_value_iteration"] = float(
        np.max(np.abs(policy_iteration(thesis["model"], GAMMA)[0] - thesis["v_star"]))
    )
    # Diagnostic: the same learner with α = 1/n^0.6, to tell a slow step size from a wrong model.
    (probe_grade,) = ctx.run_units([Unit(probe_unit, {"steps": THESIS_STEPS}, ("suboptimal_states",))], "diagnostic")
    metrics["diagnostic_alpha_n_pow_0_6_suboptimal_states"] = probe_grade["suboptimal_states"]
    metrics["diagnostic_alpha_n_pow_0_6_max_value_loss"] = probe_grade["max_value_loss"]
    gain, _, _ = relative_value_iteration(thesis["model"])
    metrics["relative_value_iteration_gain"] = gain
    r_learn = _r_learning(ctx, seeds, THESIS_STEPS)
    metrics["r_learning_rho"] = r_learn["rho"]
    metrics["r_learning_greedy_policy_gain"] = r_learn["greedy_policy_gain"]
    metrics["r_learning_steps"] = r_learn["steps"]
    _figures(ctx, results, n_runs)
    return Findings(metrics, _comparisons(metrics, graded, n_runs), _notes(metrics, graded))


def _figures(ctx: ReproContext, results: dict[str, dict[str, Any]], n_runs: int) -> None:
    thesis, off = results[""], results["noise_off_"]
    points = thesis["curve_points"]
    ctx.write_curve(
        "policy_match.csv",
        {"steps": points, **{f"{p or 'thesis_'}mean_fraction_optimal": r["curves"].mean(axis=0)
                             for p, r in results.items()}},
    )  # fmt: skip
    plot_curves(
        {f"{label}": results[p]["curves"] for p, _, label in WORLDS}, ctx.figure_path("policy_match.png"), x=points,
        xlabel="steps", ylabel="fraction of states with an optimal greedy action", log_x=True, ylim=(0, 1.02),
        title=f"Poole's GridWorld, Q-learning α=1/n, ε=0.1, γ=0.9: greedy policy vs value iteration ({n_runs} runs)",
    )  # fmt: skip
    last = int(points[-1])
    panels: list[tuple[np.ndarray, str, set[int] | None]] = []
    for res, name in ((thesis, "noise 0.3, restarts"), (off, "noise and restarts off")):
        bad = mismatched_states(res["tables"][0], res["optimal"])
        panels.append((res["tables"][0], f"{name}: seed 0 after {last:.0e} steps; {len(bad)} non-optimal", bad))
    panels.append((thesis["q_star"], "value iteration, noise 0.3 (optimal)", None))
    policy_figure(thesis["model"], panels, ctx.figure_path("policy.png"))


def _boot(summary: dict[str, Any], digits: int) -> str:
    """Mean [95% percentile-bootstrap interval] of a :func:`mean_interval` summary's runs (the
    quantities here are ≥ 0, so no Student-t interval that reaches below zero)."""
    return fmt_ci(mean_ci(summary["per_run"]), digits)


def _comparisons(m: dict[str, Any], graded: list[int], n_runs: int) -> list[Comparison]:
    key = str(THESIS_STEPS)
    sub, off = m["suboptimal_states"][key], m["noise_off_suboptimal_states"][key]
    rho, gain = m["r_learning_rho"], m["relative_value_iteration_gain"]
    policy_gain_ = m["r_learning_greedy_policy_gain"]

    def later(prefix: str) -> str:
        extra = [g for g in graded if g > THESIS_STEPS]
        return "".join(
            f"; at {g:.0e}: {m[f'{prefix}runs_optimal_by_steps'][str(g)]} of {n_runs} runs, non-optimal states "
            f"{_boot(m[f'{prefix}suboptimal_states'][str(g)], 1)}"
            for g in extra
        )

    n_all, n_path = m["runs_optimal_after_10_7_steps"], m["noise_off_runs_optimal_path_after_10_7_steps"]
    rows = [
        Comparison(
            "greedy policy after 10⁷ steps is optimal in every state (noise 0.3, restarts), in most runs",
            "reliably (Figs. 7–8)", f"{n_all} of {n_runs} runs; non-optimal states {_boot(sub, 1)} (mean [95% "
            f"bootstrap interval]){later('')}", verdict=verdicts.proportion(n_all, n_runs, 0.5),
        ),
        Comparison(
            "noise and restarts off (§3.3.2's world): the greedy path from the start (0,0) is optimal after 10⁷ "
            "steps, in most runs", "reliably (Figs. 7–8)",
            f"{n_path} of {n_runs} runs (V*(start) − V^π(start) < {PATH_ATOL:g})",
            verdict=verdicts.proportion(n_path, n_runs, 0.5),
            note="from one start most states are rarely visited, so the path from the start is what can be learned",
        ),
        Comparison(
            "noise and restarts off: greedy policy optimal in every state after 10⁷ steps", "not a claim here",
            f"{m['noise_off_runs_optimal_after_10_7_steps']} of {n_runs} runs; non-optimal states {_boot(off, 1)}"
            f"{later('noise_off_')}", kind="demo",
            note=f"states visited fewer than 100 times in 10⁷ steps: {m['noise_off_states_visited_under_100']}",
        ),
    ]  # fmt: skip
    for prefix, _, label in WORLDS:
        loss = m[f"{prefix}max_value_loss"]
        txt = "; ".join(f"{int(g):.0e}: {_boot(loss[str(g)], 2)}" for g in graded)
        rows.append(Comparison(f"largest value loss V* − V^π over the states ({label})", "not given", txt, kind="demo"))
        start = m[f"{prefix}start_value_loss"]
        txt = "; ".join(f"{int(g):.0e}: {_boot(start[str(g)], 3)}" for g in graded)
        rows.append(Comparison(f"value loss from the start corner(s) ({label})", "not given", txt, kind="demo"))
    pi_diff = m["policy_iteration_max_abs_difference_from_value_iteration"]
    rows += [
        Comparison(
            "policy iteration gives value iteration's V*", "same optimum", f"largest |ΔV| {pi_diff:.1e}",
            verdict=verdicts.check(pi_diff < 1e-6, "largest |ΔV| < 1e-6"), kind="sanity",
        ),
        Comparison(
            "R-learning's ρ converges to the optimal gain of relative value iteration (world: Poole's GridWorld, "
            "noise 0.3, random corner restarts — continuing, unichain)",
            f"ρ* = {gain:.4f} (RVI)", f"ρ after {m['r_learning_steps']:.0e} steps {_boot(rho, 4)}",
            verdict=verdicts.equivalence(rho["per_run"], gain, GAIN_MARGIN, scale="log"), kind="sanity",
            note=f"within ×/÷ e^{GAIN_MARGIN} (≈ 2%) of ρ*; the average-reward criterion of Zhai et al. 2009 "
            "(Schwartz 1993, Mahadevan 1996), not a statement of the thesis",
        ),
        Comparison(
            "R-learning's greedy policy attains the optimal gain ρ*", f"ρ* = {gain:.4f} (RVI)",
            f"gain of the greedy policy {_boot(policy_gain_, 4)}",
            verdict=verdicts.equivalence(policy_gain_["per_run"], gain, GAIN_MARGIN, scale="log"), kind="sanity",
            note="the gain of the learned greedy policy, evaluated exactly on the model",
        ),
    ]  # fmt: skip
    return rows


def _notes(m: dict[str, Any], graded: list[int]) -> str:
    key = str(THESIS_STEPS)
    sub = m["suboptimal_states"][key]["per_run"]
    return (
        "Value iteration uses the same model as each run (noise 0.3 with random corner restarts, or neither) with "
        f"γ = 0.9. With α = 1/n(s,a) the runs end 10⁷ steps with {min(sub):.0f}–{max(sub):.0f} of 100 states "
        "non-optimal: Q-learning with α = 1/n converges at a rate of roughly n^-(1-γ) (Even-Dar & Mansour 2003). "
        "The non-optimal states lie in every row of the grid (suboptimal_states_by_row_after_10_7_steps), not only "
        f"in the rows Figs. 7–8 leave out. The same learner with α = 1/n^0.6 leaves "
        f"{m['diagnostic_alpha_n_pow_0_6_suboptimal_states']} non-optimal state(s) (largest value loss "
        f"{m['diagnostic_alpha_n_pow_0_6_max_value_loss']:.2f}), so model and learner agree. Without noise and "
        "restarts the agent always starts from (0,0) and ε = 0.1 rarely takes it far from its greedy path, so "
        "more states keep stale values; that world's claim is graded on the greedy path from the start. Intervals "
        "of means are 95% percentile-bootstrap intervals over runs."
    )
