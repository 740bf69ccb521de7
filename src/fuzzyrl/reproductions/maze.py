"""The survey's maze world (RL survey §2, Fig. 1): delayed vs immediate reinforcement.

The survey argues that with delayed reinforcement (1 only on entering the destination) the
task of learning shortest paths is much harder than with immediate reinforcement (1 for
every step on a shortest path).  We train Q-learning under both schemes on the same maze
and follow, as training goes on, the fraction of free cells whose greedy move lies on a
shortest path to D (1.0: the greedy policy is optimal from everywhere).

The survey's two schemes are the claim's pair: its immediate reinforcement rewards each move
on its own (γ = 0, a purely associative learner as in §4.1–4.2), and its delayed example
"divides the received reinforcement by 2" at each step back (½, ¼, ⅛): γ = 0.5.  The other
pairs are shown as demonstrations: both schemes at γ = 0.5, both at one common γ = 0.9, and
immediate at γ = 0 against delayed at γ = 0.9.  α = 0.5, ε = 0.1 and Q₀ = 0 are ours (the
survey gives none).  "Faster" is the one-sided Mann–Whitney U test on each run's area under
the fraction-optimal curve.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from fuzzyrl.agents import EpsilonGreedy, QLearning
from fuzzyrl.envs.grid.maze import MazeWorld
from fuzzyrl.experiments.plots import plot_curves
from fuzzyrl.reproductions import verdicts
from fuzzyrl.reproductions.base import Comparison, ComparisonKind, Findings, ReproContext, reproduction, seeds_for
from fuzzyrl.reproductions.intervals import fmt_ci, mean_ci, mean_interval
from fuzzyrl.reproductions.pictures import policy_figure
from fuzzyrl.reproductions.units import Unit

ALPHA, GAMMA, EPSILON = 0.5, 0.9, 0.1
SURVEY_GAMMA = 0.5  # the worked example halves the value at each step back
#: (metric prefix, reward scheme, γ)
CONFIGS = (
    ("delayed_gamma_0_5", "delayed", SURVEY_GAMMA),
    ("immediate_gamma_0_5", "immediate", SURVEY_GAMMA),
    ("delayed", "delayed", GAMMA),
    ("immediate", "immediate", GAMMA),
    ("immediate_gamma0", "immediate", 0.0),
)


def optimal_moves(env: MazeWorld) -> np.ndarray:
    """``bool[S, A]``: the moves that lie on a shortest path to D (they cut the distance by one)."""
    rows, cols = env.shape
    dist = env.shortest_distance
    ok = np.zeros((env.tables.n_states, len(env.action_moves)), dtype=bool)
    for s in env.free_states:
        r, c = env.cell(int(s))
        for a, (dr, dc) in enumerate(env.action_moves):
            nr, nc = r + dr, c + dc
            if 0 <= nr < rows and 0 <= nc < cols and dist[nr, nc] == dist[r, c] - 1:
                ok[s, a] = True
    return ok


def fraction_optimal(env: MazeWorld, q: np.ndarray, ok: np.ndarray) -> float:
    """Fraction of free cells whose greedy action (lowest index among ties) is a shortest-path
    move; 1.0 means the greedy policy takes a shortest path from every cell."""
    best = q[env.free_states].argmax(axis=1)
    return float(ok[env.free_states, best].mean())


def maze_unit(scheme: str, gamma: float, seed: int, total: int, every: int) -> dict[str, Any]:
    """One seed of Q-learning under one reward scheme (a reproduction unit): the fraction of
    optimal greedy moves every ``every`` steps, the first step from which it stayed 1, the table."""
    ok = optimal_moves(MazeWorld())
    env = MazeWorld(reward_scheme=scheme)
    agent = QLearning(env, alpha=ALPHA, gamma=gamma, exploration=EpsilonGreedy(EPSILON), seed=seed)
    curve, first = [], None
    for _ in range(every, total + 1, every):
        agent.learn(every)
        frac = fraction_optimal(env, agent.q_table, ok)
        curve.append(frac)
        first = (agent.num_timesteps if first is None else first) if frac == 1.0 else None
    return {"curve": curve, "first": first, "q_table": agent.q_table}


@reproduction(
    "maze",
    "Maze world: delayed vs immediate reinforcement",
    "rl_survey",
    "Reinforcement Learning: Architectures and Algorithms (survey), §2, Fig. 1",
)
def run(ctx: ReproContext) -> Findings:
    n_runs = ctx.budget(20, 100)
    total, every = ctx.budget((40_000, 500), (200_000, 1_000))
    checkpoints = np.arange(every, total + 1, every)
    curves: dict[str, np.ndarray] = {}
    learned: dict[str, int | None] = {}
    last_q: dict[str, np.ndarray] = {}
    metrics: dict[str, Any] = {"runs": n_runs, "steps": total}
    done = iter(ctx.run_units([Unit(maze_unit, {"scheme": scheme, "gamma": gamma, "seed": seed, "total": total,
                                                "every": every}, ("curve", "first"))
                               for _, scheme, gamma in CONFIGS for seed in seeds_for(n_runs)], "reward schemes"))
    for key, _, _ in CONFIGS:
        stored = [next(done) for _ in range(n_runs)]
        runs, firsts = [r["curve"] for r in stored], [r["first"] for r in stored]
        last_q[key] = np.asarray(stored[-1]["q_table"], dtype=np.float64)
        curves[key] = np.asarray(runs)
        mean_curve = curves[key].mean(axis=0)
        metrics[f"{key}_mean_fraction_optimal_per_run"] = mean_interval(curves[key].mean(axis=1))
        reached = [f for f in firsts if f is not None]
        above = np.flatnonzero(mean_curve >= 0.9)
        learned[key] = int(checkpoints[above[0]]) if above.size else None
        metrics[f"{key}_runs_optimal_at_end"] = len(reached)
        metrics[f"{key}_steps_to_90pct_optimal"] = learned[key]
        metrics[f"{key}_fraction_optimal_at_end"] = float(mean_curve[-1])
        metrics[f"{key}_mean_fraction_optimal"] = float(mean_curve.mean())
    ctx.write_curve(
        "optimal_fraction.csv",
        {"steps": checkpoints, **{f"{k}_mean_fraction": c.mean(axis=0) for k, c in curves.items()}},
    )
    plot_curves(
        {f"{s} reinforcement, γ={g}": curves[k] for k, s, g in CONFIGS},
        ctx.figure_path("optimal_fraction.png"), x=checkpoints,
        xlabel="training steps", ylabel="cells whose greedy move is on a shortest path", ylim=(0, 1.02),
        title=f"Maze world, Q-learning α={ALPHA}, ε={EPSILON} ({n_runs} runs)",
    )  # fmt: skip
    env = MazeWorld()
    policy_figure(
        env,
        [(last_q[k], f"{s}, γ={g}: last run's greedy policy", None) for k, s, g in CONFIGS],
        ctx.figure_path("policies.png"),
    )
    comparisons = [
        _faster("the survey's schemes: immediate (γ = 0) vs delayed (value halved at each step back, γ = 0.5)",
                curves, "immediate_gamma0", "delayed_gamma_0_5", metrics),
        _faster("variant: immediate vs delayed, both at γ = 0.5", curves, "immediate_gamma_0_5", "delayed_gamma_0_5",
                metrics, kind="demo"),
        _faster("variant: immediate vs delayed at one common γ = 0.9 (not the survey's γ)", curves, "immediate",
                "delayed", metrics, kind="demo"),
        _faster("variant: immediate with γ = 0 vs delayed with γ = 0.9", curves, "immediate_gamma0", "delayed",
                metrics, kind="demo"),
        Comparison(
            "training steps until the mean greedy policy is 90% optimal", "not given",
            ", ".join(f"{k}: {learned[k]}" for k, _, _ in CONFIGS), kind="demo",
        ),
    ]  # fmt: skip
    notes = (
        "The survey gives no numbers for this example; the comparison is qualitative. 'Faster' is judged on the "
        "fraction of cells with a shortest-path greedy move averaged over training (the area under the curve), "
        "per run, with the one-sided Mann–Whitney U test (α = 0.05) over runs. With immediate "
        "reinforcement every shortest-path move earns 1 whatever γ, so Q(s, a) = 1 + γ V(s') for them and γ V(s') "
        "for the others: the gap is 1 everywhere, but the values themselves climb to 1/(1 − γ) (2 at γ = 0.5, 10 at "
        "γ = 0.9), and while they climb, differences of γ V(s') between neighbours swamp a gap of 1 when γ is "
        "large; this is why the two schemes learn alike at γ = 0.9 and immediate wins at γ = 0.5. With delayed "
        "reinforcement the gap at distance d from D is about γ^(d-1)(1 − γ²) and the values must first travel "
        "back from D. The worked example's ½, ¼, ⅛ is a unit test (tests/envs/test_maze.py). None means the mean "
        "curve never reached 90%."
    )
    return Findings(metrics, comparisons, notes)


def _faster(
    quantity: str,
    curves: dict[str, np.ndarray],
    fast: str,
    slow: str,
    m: dict[str, Any],
    kind: ComparisonKind = "claim",
) -> Comparison:
    """'``fast`` learns shortest paths faster than ``slow``', on the per-run area under the curve
    (one-sided Mann–Whitney U over runs)."""
    a, b = curves[fast].mean(axis=1), curves[slow].mean(axis=1)
    verdict = verdicts.direction(a, b, unit="runs")
    m[f"{fast}_vs_{slow}_verdict"] = verdict.to_json()
    return Comparison(
        quantity, "immediate learns faster (qualitative, §2)" if kind == "claim" else "not the survey's pair",
        f"mean fraction of optimal cells over training {fmt_ci(mean_ci(a), 3)} vs {fmt_ci(mean_ci(b), 3)} "
        "(mean [95% bootstrap interval] over runs)",
        kind=kind,
        verdict=verdict,
    )
