"""Dyna-Q and Dyna-Q+ on the Dyna maze and on mazes that change (RL survey §4.3).

The survey presents Sutton's (1990) Dyna-Q+: a learned table model used for planning
between real steps speeds Q-learning up, and an exploration bonus κ√τ "renders the
algorithm sensitive to possible structural changes taking place in the world".  It gives no
numbers; the experiments are Sutton's, as Sutton & Barto report them (1998 §9.2–9.3,
Figs. 9.5–9.7; 2018 §8.2–8.3, Figs. 8.2, 8.4, 8.5):

1. **Dyna maze** (Fig. 8.2): steps per episode over 50 episodes for n = 0 (plain
   Q-learning), 5 and 50 planning steps; α = 0.1, ε = 0.1, γ = 0.95, Q₀ = 0, ties random.
2. **Blocking maze** (Example 8.2, Fig. 8.4): cumulative reward over 3000 steps, the short
   way blocked after 1000; Dyna-Q vs Dyna-Q+.
3. **Shortcut maze** (Example 8.3, Fig. 8.5): cumulative reward over 6000 steps, a shortcut
   opening after 3000; Dyna-Q vs Dyna-Q+.

The book does not give n, α or κ for Figs. 8.4–8.5 (nor does the survey).  We take those of
the widely used companion code (S. Zhang, *reinforcement-learning-an-introduction*,
``chapter08/maze.py``): α = 1 (the mazes are deterministic), ε = 0.1, γ = 0.95; blocking n = 10,
κ = 1e-4; shortcut n = 50, κ = 1e-3.  ε-greedy selection as in the book, and beside it the
survey's own: "the evaluation function probabilistically selects the next action according to
the Boltzmann distribution" (``Boltzmann(T)``; the survey gives no T, we run T = 0.01 and 0.05,
small against Q-values of 0.4–1 here).

"Recovers faster" on the blocking maze is judged on the **time to recover**: the steps from
the change to the end of the first episode begun after it (that episode must use the new gap).
To measure it for runs that stay stuck past the book's 2000 steps, the blocking runs go on to
``RECOVERY_STEPS`` (the curves are cut at 3000); a run not recovered by then is censored.  The
same long runs measure why Dyna-Q recovers late: its budget, its exploration (ε = 0.2, 0.3),
its planning (n = 5, 50), and Dyna-Q+'s two changes taken apart (planning the untried actions
of visited states, and the bonus κ√τ).  The survey credits the bonus; a row isolates it on both
mazes: Dyna-Q+ against Dyna-Q that plans the untried actions too but has no bonus (κ = 0).

Verdicts: one-sided Mann–Whitney U tests over runs for "faster" / "more" (times to recover
that are censored count as later than every observed one), Wilson intervals for "most runs" /
"almost never", and for "Dyna-Q recovers too, within the figure's 3000 steps" — Fig. 8.4 is a
mean curve — the slope of the cumulative reward over steps 2001–3000 with a bootstrap interval
over runs.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from fuzzyrl.agents import Boltzmann, DynaQ, DynaQPlus, EpsilonGreedy
from fuzzyrl.envs.grid.changing_maze import BlockingMaze, ChangingMaze, ShortcutMaze
from fuzzyrl.envs.grid.maze import MazeWorld
from fuzzyrl.experiments.plots import plot_curves
from fuzzyrl.reproductions import verdicts
from fuzzyrl.reproductions.base import Comparison, Findings, ReproContext, reproduction, seeds_for, stack_curves
from fuzzyrl.reproductions.intervals import fmt_ci, fraction_interval, interval_text, mean_ci, median_interval
from fuzzyrl.reproductions.units import Unit

EPSILON, GAMMA = 0.1, 0.95
DYNA_MAZE_ALPHA, DYNA_MAZE_EPISODES, DYNA_MAZE_N = 0.1, 50, (0, 5, 50)
#: (key, env class, steps, change step, n planning, κ of Dyna-Q+)
CHANGING = (("blocking", BlockingMaze, 3000, 1000, 10, 1e-4), ("shortcut", ShortcutMaze, 6000, 3000, 50, 1e-3))
CHANGING_ALPHA = 1.0
#: quick and full length of the blocking-maze runs that measure the time to recover
RECOVERY_STEPS = (11_000, 21_000)
BLOCKING_CHANGE = CHANGING[0][3]
#: the shortest path from S after the change: blocking 16 steps (round the left end),
#: shortcut 10 steps (through the new right-hand gap).
SHORTEST_AFTER = {"blocking": 16, "shortcut": 10}
RECOVER = "median_steps_to_finish_an_episode_begun_after_change"
TEMPERATURES = (0.01, 0.05)
#: "almost never" on the shortcut maze: at most this share of Dyna-Q runs find the shortcut
ALMOST_NEVER = 0.2
#: the window of Fig. 8.4 after the change in which "Dyna-Q recovers too" is judged (steps)
LATE_WINDOW = (2000, 3000)
#: blocking-maze learners for the time to recover: (label, class, exploration, n, extra arguments)
BLOCKING_VARIANTS: tuple[tuple[str, type, Any, int, dict[str, Any]], ...] = (
    ("dyna_q", DynaQ, EpsilonGreedy(EPSILON), 10, {}),
    ("dyna_q_plus", DynaQPlus, EpsilonGreedy(EPSILON), 10, {"kappa": 1e-4}),
    ("dyna_q_eps_0_2", DynaQ, EpsilonGreedy(0.2), 10, {}),
    ("dyna_q_eps_0_3", DynaQ, EpsilonGreedy(0.3), 10, {}),
    ("dyna_q_n5", DynaQ, EpsilonGreedy(EPSILON), 5, {}),
    ("dyna_q_n50", DynaQ, EpsilonGreedy(EPSILON), 50, {}),
    ("dyna_q_plan_untried", DynaQ, EpsilonGreedy(EPSILON), 10, {"plan_untried": True}),
    ("dyna_q_plus_without_untried", DynaQPlus, EpsilonGreedy(EPSILON), 10, {"kappa": 1e-4, "plan_untried": False}),
    *(
        (f"{name}_boltzmann_{str(t).replace('.', '_')}", cls, Boltzmann(t), 10, kw)
        for t in TEMPERATURES
        for name, cls, kw in (("dyna_q", DynaQ, {}), ("dyna_q_plus", DynaQPlus, {"kappa": 1e-4}))
    ),
)


def cumulative_reward(lengths: list[int], steps: int) -> np.ndarray:
    """Goals reached by each of ``steps`` time steps, from the episode lengths (reward 1 per
    episode, received on its last step)."""
    ends = np.cumsum(np.asarray(lengths, dtype=np.int64))
    ends = ends[ends <= steps]
    out = np.zeros(steps)
    np.add.at(out, ends - 1, 1.0)
    return np.cumsum(out)


def greedy_path_length(env: MazeWorld, q: np.ndarray, max_steps: int = 100) -> int | None:
    """Steps the greedy policy of ``q`` (lowest index among ties) takes from the start to D
    in ``env``'s current layout; ``None`` if it does not arrive within ``max_steps``."""
    t = env.tables
    s = int(t.init_states[0])
    for n in range(1, max_steps + 1):
        a = int(np.argmax(q[s]))
        if t.terminal[s, a, 0]:
            return n
        s = int(t.next_state[s, a, 0])
    return None


def first_episode_after(lengths: list[int], change: int) -> int | None:
    """Steps from ``change`` to the end of the first episode that starts at or after it
    (``None``: no such episode ended within the run; the robot stayed stuck)."""
    ends = np.cumsum(np.asarray(lengths, dtype=np.int64))
    starts = ends - np.asarray(lengths)
    after = np.flatnonzero(starts >= change)
    return int(ends[after[0]] - change) if after.size else None


def random_walk_steps(env: MazeWorld) -> float:
    """The expected length of the first episode: with Q = 0 and rewards 0 until the goal,
    every agent (any n) does a uniform random walk from S; its mean hitting time of D."""
    t = env.tables
    free = [int(s) for s in env.free_states]
    where = {s: i for i, s in enumerate(free)}
    walk = np.eye(len(free))
    for s in free:
        for a in range(t.n_actions):
            if not t.terminal[s, a, 0]:
                walk[where[s], where[int(t.next_state[s, a, 0])]] -= 1.0 / t.n_actions
    return float(np.linalg.solve(walk, np.ones(len(free)))[where[int(t.init_states[0])]])


def dyna_maze_unit(n: int, seed: int) -> list[int]:
    """One Dyna-Q run on the Dyna maze with ``n`` planning steps (a reproduction unit): its
    episode lengths."""
    env = MazeWorld(map="dyna", goal_mode="terminate")
    agent = DynaQ(env, alpha=DYNA_MAZE_ALPHA, gamma=GAMMA, exploration=EpsilonGreedy(EPSILON),
                  n_planning=n, seed=seed)  # fmt: skip
    agent.learn(total_episodes=DYNA_MAZE_EPISODES)
    return list(agent.episode_lengths)


def _dyna_maze(ctx: ReproContext, seeds: list[int], metrics: dict[str, Any]) -> dict[int, np.ndarray]:
    curves = {}
    done = iter(ctx.run_units([Unit(dyna_maze_unit, {"n": n, "seed": s}) for n in DYNA_MAZE_N for s in seeds],
                              "Dyna maze, n planning steps"))  # fmt: skip
    for n in DYNA_MAZE_N:
        runs = [np.asarray(next(done), dtype=np.float64) for _ in seeds]
        curves[n] = stack_curves(runs, DYNA_MAZE_EPISODES)
        mean = curves[n].mean(axis=0)
        metrics[f"dyna_maze_n{n}_first_episode_steps"] = float(mean[0])
        metrics[f"dyna_maze_n{n}_first_episode_steps_se"] = float(curves[n][:, 0].std(ddof=1) / np.sqrt(len(seeds)))
        metrics[f"dyna_maze_n{n}_episode2_steps"] = float(mean[1])
        metrics[f"dyna_maze_n{n}_episodes_41_50_steps"] = float(mean[40:].mean())
        below = np.flatnonzero(mean[1:] <= 20) + 2
        metrics[f"dyna_maze_n{n}_first_episode_at_most_20_steps"] = int(below[0]) if below.size else None
        per_run = [np.flatnonzero(r[1:] <= 20) + 2 for r in curves[n]]
        metrics[f"dyna_maze_n{n}_first_episode_at_most_20_steps_per_run"] = [
            int(b[0]) if b.size else None for b in per_run
        ]
    return curves


def run_changing(
    env_cls: type[ChangingMaze], cls: type, exploration: Any, n: int, kw: dict[str, Any], steps: int, seeds: list[int]
) -> list[tuple[list[int], ChangingMaze, np.ndarray]]:
    """One run per seed: ``(episode lengths, the env at the end, the Q-table)``."""
    out = []
    for seed in seeds:
        env = env_cls()
        agent = cls(env, alpha=CHANGING_ALPHA, gamma=GAMMA, exploration=exploration, n_planning=n, seed=seed, **kw)
        agent.learn(steps)
        out.append((list(agent.episode_lengths), env, agent.q_table))
    return out


def changing_unit(key: str, label: str, seed: int, steps: int) -> dict[str, Any]:
    """One learner of :data:`BLOCKING_VARIANTS` on the maze ``key`` of :data:`CHANGING` for
    ``steps`` steps (a reproduction unit): its episode lengths and, on the shortcut maze, the
    length of its greedy path at the end."""
    _, env_cls, _, _, n, kappa = next(c for c in CHANGING if c[0] == key)
    _, cls, expl, n_var, kw = next(v for v in BLOCKING_VARIANTS if v[0] == label)
    kw = {**kw, "kappa": kappa} if "kappa" in kw else kw
    ((lengths, env, q),) = run_changing(env_cls, cls, expl, n_var if key == "blocking" else n, kw, steps, [seed])
    return {"lengths": lengths, "greedy_path": greedy_path_length(env, q) if key == "shortcut" else None}


def _book_budget_metrics(p: str, runs: list[dict[str, Any]], steps: int, change: int,
                         key: str, m: dict[str, Any]) -> np.ndarray:  # fmt: skip
    """The book-budget measures of one learner on one maze; returns the cumulative-reward runs."""
    cum = np.asarray([cumulative_reward(r["lengths"], steps) for r in runs])
    m[f"{p}_reward_at_change"] = float(cum[:, change - 1].mean())
    m[f"{p}_reward_at_change_per_run"] = cum[:, change - 1].tolist()
    m[f"{p}_reward_after_change_per_run"] = (cum[:, -1] - cum[:, change - 1]).tolist()
    m[f"{p}_reward_at_end"] = float(cum[:, -1].mean())
    m[f"{p}_reward_after_change"] = float((cum[:, -1] - cum[:, change - 1]).mean())
    m[f"{p}_reward_last_1000_steps"] = float((cum[:, -1] - cum[:, -1001]).mean())
    recover = [first_episode_after(r["lengths"], change) for r in runs]
    within = [r for r in recover if r is not None and r <= steps - change]
    stuck = len(recover) - len(within)
    # runs not recovered within the budget count as "after the budget" (longer than any finished one)
    median = float(np.median(sorted(within) + [steps - change + 1] * stuck))
    m[f"{p}_{RECOVER}"] = median if median <= steps - change else None
    m[f"{p}_runs_stuck_to_the_end"] = stuck
    if key == "shortcut":
        found = [r["greedy_path"] == SHORTEST_AFTER[key] for r in runs]
        m[f"{p}_fraction_greedy_shortest_at_end"] = float(np.mean(found))
        m[f"{p}_runs_greedy_shortest_at_end"] = int(sum(found))
    return cum


def _changing(ctx: ReproContext, seeds: list[int], metrics: dict[str, Any]) -> dict[str, dict[str, np.ndarray]]:
    """Both mazes at the book's budgets (ε-greedy and Boltzmann pairs); the blocking maze's runs
    go on to the recovery budget, for every variant of :data:`BLOCKING_VARIANTS`."""
    long = ctx.budget(*RECOVERY_STEPS)
    metrics["blocking_recovery_budget_steps"] = long
    pairs = {label for label, *_ in BLOCKING_VARIANTS if not any(x in label for x in ("_eps_", "_n5", "_n50",
                                                                                       "untried"))}  # fmt: skip
    shortcut_labels = pairs | {"dyna_q_plan_untried"}  # the bonus isolated on the shortcut maze too
    out: dict[str, dict[str, np.ndarray]] = {}
    for key, _, steps, change, _, _ in CHANGING:
        out[key] = {}
        labels = [v[0] for v in BLOCKING_VARIANTS if key == "blocking" or v[0] in shortcut_labels]
        done = iter(ctx.run_units([Unit(changing_unit, {"key": key, "label": label, "seed": s,
                                                        "steps": long if key == "blocking" else steps})
                                   for label in labels for s in seeds], f"{key} maze learners"))  # fmt: skip
        for label in labels:
            runs = [next(done) for _ in seeds]
            p = f"{key}_{label}"
            cum = _book_budget_metrics(p, runs, steps, change, key, metrics)
            if label in pairs or label == "dyna_q_plan_untried":
                out[key][label] = cum
            if key == "blocking":
                times = [first_episode_after(r["lengths"], change) for r in runs]
                metrics[f"{p}_time_to_recover"] = median_interval(times)
                metrics[f"{p}_recovered_within_book_budget"] = fraction_interval(
                    sum(t is not None and t <= steps - change for t in times), len(times)
                )
    return out


@reproduction(
    "dyna",
    "Dyna-Q and Dyna-Q+: planning, and mazes that change (Sutton 1990)",
    "rl_survey",
    "Survey §4.3; Sutton 1990; Sutton & Barto 1998 Figs. 9.5–9.7 / 2018 Figs. 8.2, 8.4, 8.5",
    quick_seconds=28,
)
def run(ctx: ReproContext) -> Findings:
    n_runs = ctx.budget(30, 100)
    seeds = seeds_for(n_runs)
    metrics: dict[str, Any] = {"runs": n_runs}
    metrics["dyna_maze_random_walk_expected_steps"] = random_walk_steps(MazeWorld(map="dyna", goal_mode="terminate"))
    maze = _dyna_maze(ctx, seeds, metrics)
    episodes = np.arange(1, DYNA_MAZE_EPISODES + 1)
    ctx.write_curve(
        "dyna_maze_steps.csv", {"episode": episodes, **{f"n{n}_mean": c.mean(axis=0) for n, c in maze.items()}}
    )
    plot_curves(
        {f"n = {n}" + (" (Q-learning)" if n == 0 else ""): c[:, 1:] for n, c in maze.items()},
        ctx.figure_path("dyna_maze_steps.png"), x=episodes[1:], xlabel="episode", ylabel="steps per episode",
        ylim=(0, 800), title=f"Dyna maze: Dyna-Q, α={DYNA_MAZE_ALPHA}, ε={EPSILON}, γ={GAMMA} ({n_runs} runs)",
    )  # fmt: skip
    changing = _changing(ctx, seeds, metrics)
    for key, env_cls, steps, change, n, kappa in CHANGING:
        c = changing[key]
        t = np.arange(1, steps + 1)
        ctx.write_curve(
            f"{key}_cumulative_reward.csv", {"step": t, **{f"{k}_mean": v.mean(axis=0) for k, v in c.items()}}
        )
        t01 = f"boltzmann_{str(TEMPERATURES[0]).replace('.', '_')}"
        plot_curves(
            {"Dyna-Q, ε-greedy": c["dyna_q"], "Dyna-Q+, ε-greedy": c["dyna_q_plus"],
             f"Dyna-Q, Boltzmann T={TEMPERATURES[0]}": c[f"dyna_q_{t01}"],
             f"Dyna-Q+, Boltzmann T={TEMPERATURES[0]}": c[f"dyna_q_plus_{t01}"]},
            ctx.figure_path(f"{key}_cumulative_reward.png"), x=t, xlabel="time steps", ylabel="cumulative reward",
            title=f"{env_cls.__name__}: change after {change} steps; n={n}, κ={kappa}, α={CHANGING_ALPHA} "
            f"({n_runs} runs)",
        )  # fmt: skip
    _recovery_figure(ctx, metrics, n_runs)
    late = changing["blocking"]["dyna_q"][:, LATE_WINDOW[0] : LATE_WINDOW[1]]
    late_x = np.arange(LATE_WINDOW[0] + 1, LATE_WINDOW[1] + 1, dtype=np.float64)
    late_slope = verdicts.trend(late_x, late, claim="rises", unit="runs")
    metrics["blocking_dyna_q_late_slope_verdict"] = late_slope.to_json()
    return Findings(metrics, _comparisons(metrics, late_slope), _NOTES)


def _recovery_figure(ctx: ReproContext, m: dict[str, Any], n_runs: int) -> None:
    """Fraction of blocking-maze runs recovered against the steps since the change."""
    after = np.arange(1, m["blocking_recovery_budget_steps"] - BLOCKING_CHANGE + 1)
    curves = {}
    for label, *_ in BLOCKING_VARIANTS:
        times = [np.inf if t is None else t for t in m[f"blocking_{label}_time_to_recover"]["per_run"]]
        curves[label] = np.asarray([after >= t for t in times], dtype=np.float64)
    ctx.write_curve(
        "blocking_recovered.csv", {"steps_after_change": after, **{k: v.mean(0) for k, v in curves.items()}}
    )
    shown = ("dyna_q", "dyna_q_plus", "dyna_q_eps_0_3", "dyna_q_n50", "dyna_q_plan_untried",
             "dyna_q_plus_without_untried", "dyna_q_boltzmann_0_01")  # fmt: skip
    plot_curves(
        {k: curves[k] for k in shown}, ctx.figure_path("blocking_recovered.png"), x=after,
        xlabel="steps after the wall moved", ylabel="fraction of runs recovered", ylim=(0, 1.02), log_x=True,
        title=f"Blocking maze: time to recover ({n_runs} runs; recovered = first episode begun after the change ended)",
    )  # fmt: skip


def _tag(t: float) -> str:
    return f"boltzmann_{str(t).replace('.', '_')}"


def _times(m: dict[str, Any], label: str) -> np.ndarray:
    """Per-run times to recover on the blocking maze, ``inf`` for runs never recovered."""
    return np.asarray([np.inf if t is None else t for t in m[f"blocking_{label}_time_to_recover"]["per_run"]])


def _recovers_faster(m: dict[str, Any], fast: str, slow: str) -> verdicts.Verdict:
    """``fast`` recovers sooner than ``slow``: one-sided Mann–Whitney U on the times to recover."""
    return verdicts.direction(_times(m, fast), _times(m, slow), higher_is_better=False, unit="runs")


def _per_run(m: dict[str, Any], key: str) -> np.ndarray:
    return np.asarray(m[key], dtype=np.float64)


def _bare(m: dict[str, Any], key: str) -> str:
    """Mean [95% bootstrap interval] over runs of a per-run list."""
    return fmt_ci(mean_ci(_per_run(m, key)), 1)


def _recovery_text(m: dict[str, Any], label: str) -> str:
    t = m[f"blocking_{label}_time_to_recover"]
    w = m[f"blocking_{label}_recovered_within_book_budget"]
    return f"median {interval_text(t, '{:.0f}')}, {w['k']}/{w['n']} within 2000"


def _comparisons(m: dict[str, Any], late_slope: verdicts.Verdict) -> list[Comparison]:
    k_q, k_p = m["blocking_dyna_q_runs_stuck_to_the_end"], m["blocking_dyna_q_plus_runs_stuck_to_the_end"]
    n_runs = m["runs"]
    walk = m["dyna_maze_random_walk_expected_steps"]
    first = [
        (m[f"dyna_maze_n{n}_first_episode_steps"], m[f"dyna_maze_n{n}_first_episode_steps_se"]) for n in DYNA_MAZE_N
    ]
    n0, n5, n50 = (m[f"dyna_maze_n{n}_first_episode_at_most_20_steps"] for n in DYNA_MAZE_N)
    long_after = m["blocking_recovery_budget_steps"] - BLOCKING_CHANGE
    dq_long = m["blocking_dyna_q_time_to_recover"]
    recovered_long = len(dq_long["per_run"]) - dq_long["censored"]
    within = m["blocking_dyna_q_recovered_within_book_budget"]
    rows = [
        Comparison(
            "Dyna maze: the first episode is the same random walk for every n (Q stays 0 until the goal)",
            "same for all n (Fig. 8.2 plots from episode 2)",
            ", ".join(f"n={n}: {f:.0f} ± {se:.0f}" for n, (f, se) in zip(DYNA_MAZE_N, first, strict=True))
            + f" (mean ± s.e.); exact expected random-walk length {walk:.0f}",
            verdict=verdicts.check(all(abs(f - walk) < 3 * se for f, se in first),
                                   "each n's mean within 3 s.e. of the exact length", f"{n_runs} runs per n"),
            kind="sanity",
        ),
        Comparison(
            "Dyna maze: more planning finds the short path in fewer episodes (first episode ≤ 20 steps; "
            "n = 50 before n = 5 before n = 0)",
            "n=50 within ~3 episodes, n=5 ~5, n=0 ~25 (Fig. 8.2)",
            f"mean curve: n=0: {n0}, n=5: {n5}, n=50: {n50}; per run (median): "
            + ", ".join(f"n={n}: {_median_episode(m, n)}" for n in DYNA_MAZE_N),
            verdict=verdicts.all_of({
                f"n={a} vs n={b}": verdicts.direction(_first_short(m, a), _first_short(m, b), higher_is_better=False,
                                                      unit="runs")
                for a, b in ((50, 5), (5, 0))
            }),
            note="per run, the first episode (from the second) of at most 20 steps; ∞: none in 50 episodes",
        ),
        Comparison(
            "Blocking maze: Dyna-Q+ recovers faster after the wall moves — time to recover, ε-greedy",
            "yes (Fig. 8.4)",
            f"steps from the change to the end of the first episode begun after it: Dyna-Q "
            f"{_recovery_text(m, 'dyna_q')}; Dyna-Q+ {_recovery_text(m, 'dyna_q_plus')}",
            verdict=_recovers_faster(m, "dyna_q_plus", "dyna_q"), note="median [95% bootstrap CI]; ∞: beyond the run",
        ),
        Comparison(
            "Blocking maze: Dyna-Q+ reaches the goal more often after the change (steps 1001–3000)", "yes (Fig. 8.4)",
            f"goals: Dyna-Q {_bare(m, 'blocking_dyna_q_reward_after_change_per_run')} vs Dyna-Q+ "
            f"{_bare(m, 'blocking_dyna_q_plus_reward_after_change_per_run')}; runs not recovered by step 3000: "
            f"{k_q} vs {k_p}",
            verdict=verdicts.direction(_per_run(m, "blocking_dyna_q_plus_reward_after_change_per_run"),
                                       _per_run(m, "blocking_dyna_q_reward_after_change_per_run"), unit="runs"),
        ),
        Comparison(
            "Blocking maze: Dyna-Q recovers too, later, within the figure's 3000 steps (the mean cumulative reward "
            "rises again over steps 2001–3000)", "yes (Fig. 8.4, a mean curve)",
            f"slope of the cumulative reward {late_slope.estimate.split('= ', 1)[-1]} goals per step; "
            f"{within['k']} of {within['n']} runs within 2000 steps of the change; {recovered_long} of "
            f"{len(dq_long['per_run'])} within {long_after}; median {interval_text(dq_long, '{:.0f}')}",
            verdict=late_slope,
            note="judged on the mean curve the figure shows; the share of runs recovered within 2000 steps is "
            f"{within['k']}/{within['n']} (Wilson {within['ci95'][0]:.2f}–{within['ci95'][1]:.2f})",
        ),
    ]
    for t in TEMPERATURES:
        rows.append(Comparison(
            f"Blocking maze, the survey's Boltzmann selection (T = {t}): Dyna-Q+ recovers faster",
            "yes (survey §4.3: the bonus makes Dyna-Q+ sensitive to changes)",
            f"Dyna-Q {_recovery_text(m, f'dyna_q_{_tag(t)}')}; Dyna-Q+ {_recovery_text(m, f'dyna_q_plus_{_tag(t)}')}",
            verdict=_recovers_faster(m, f"dyna_q_plus_{_tag(t)}", f"dyna_q_{_tag(t)}"),
        ))  # fmt: skip
    rows.append(Comparison(
        "the bonus itself, blocking maze: Dyna-Q+ recovers faster than Dyna-Q planning the untried actions "
        "without a bonus (κ = 0), ε-greedy", "yes (survey §4.3 credits the bonus κ√τ)",
        f"Dyna-Q+ {_recovery_text(m, 'dyna_q_plus')}; Dyna-Q, untried actions planned, κ = 0 "
        f"{_recovery_text(m, 'dyna_q_plan_untried')}",
        verdict=_recovers_faster(m, "dyna_q_plus", "dyna_q_plan_untried"),
        note="isolates the bonus: both plan the untried actions of visited states as self-loops",
    ))  # fmt: skip
    k_bonus = m["shortcut_dyna_q_plus_runs_greedy_shortest_at_end"]
    k_untried = m["shortcut_dyna_q_plan_untried_runs_greedy_shortest_at_end"]
    rows.append(Comparison(
        "the bonus itself, shortcut maze: Dyna-Q+ finds the shortcut more often than Dyna-Q planning the untried "
        "actions without a bonus (κ = 0), ε-greedy", "yes (survey §4.3 credits the bonus κ√τ)",
        f"runs whose greedy path from S takes the shortcut at 6000: Dyna-Q+ {k_bonus}/{n_runs}, "
        f"Dyna-Q untried planned, κ = 0 {k_untried}/{n_runs}",
        verdict=verdicts.direction(_found(k_bonus, n_runs), _found(k_untried, n_runs), unit="runs"),
        note="0/1 per run, compared by the rank test (ties corrected)",
    ))  # fmt: skip
    rows.append(Comparison(
        "why Dyna-Q recovers late: budget, exploration, planning, Dyna-Q+'s two changes apart (time to recover)",
        "not discussed",
        "; ".join(f"{label}: {_recovery_text(m, label)}" for label, *_ in BLOCKING_VARIANTS[2:8]),
        note="ε-greedy unless named; n = 10 unless named; κ = 1e-4 for Dyna-Q+", kind="demo",
    ))  # fmt: skip
    shortcut = [("ε-greedy", "")] + [(f"Boltzmann T = {t}", f"_{_tag(t)}") for t in TEMPERATURES]
    for name, tag in shortcut:
        k_q = m[f"shortcut_dyna_q{tag}_runs_greedy_shortest_at_end"]
        k_p = m[f"shortcut_dyna_q_plus{tag}_runs_greedy_shortest_at_end"]
        rows.append(Comparison(
            f"Shortcut maze ({name}): Dyna-Q+ finds the shortcut in most runs, Dyna-Q almost never "
            f"(≤ {ALMOST_NEVER:.0%}; greedy path from S = 10 steps at 6000)",
            "Dyna-Q never; Dyna-Q+ does (Fig. 8.5)", f"runs: Dyna-Q {k_q}/{n_runs}, Dyna-Q+ {k_p}/{n_runs}",
            verdict=verdicts.all_of({"Dyna-Q+": verdicts.proportion(k_p, n_runs, 0.5),
                                     "Dyna-Q": verdicts.proportion(k_q, n_runs, ALMOST_NEVER, at_most=True)}),
        ))  # fmt: skip
    rows.append(Comparison(
        "Dyna-Q+ does better before the change too (Exercise 8.2), ε-greedy: more goals by the change",
        "yes (Figs. 8.4–8.5)",
        f"goals by the change, blocking: {_bare(m, 'blocking_dyna_q_reward_at_change_per_run')} vs "
        f"{_bare(m, 'blocking_dyna_q_plus_reward_at_change_per_run')}; "
        f"shortcut: {_bare(m, 'shortcut_dyna_q_reward_at_change_per_run')} vs "
        f"{_bare(m, 'shortcut_dyna_q_plus_reward_at_change_per_run')} (Dyna-Q vs Dyna-Q+)",
        verdict=verdicts.all_of({
            maze: verdicts.direction(_per_run(m, f"{maze}_dyna_q_plus_reward_at_change_per_run"),
                                     _per_run(m, f"{maze}_dyna_q_reward_at_change_per_run"), unit="runs")
            for maze in ("blocking", "shortcut")
        }),
    ))  # fmt: skip
    return rows


def _first_short(m: dict[str, Any], n: int) -> np.ndarray:
    """Per run, the first episode of at most 20 steps on the Dyna maze (``inf``: none)."""
    return np.asarray([np.inf if e is None else e for e in m[f"dyna_maze_n{n}_first_episode_at_most_20_steps_per_run"]])


def _median_episode(m: dict[str, Any], n: int) -> str:
    med = float(np.median(_first_short(m, n)))
    return "∞" if np.isinf(med) else f"{med:.0f}"


def _found(k: int, n: int) -> np.ndarray:
    return np.r_[np.ones(k), np.zeros(n - k)]


_NOTES = (
    "The survey (§4.3) gives no numbers; the experiments and their shapes are Sutton & Barto's. Their "
    "figures give no n, α or κ for the changing mazes; we use the companion code's (blocking n=10, κ=1e-4; "
    "shortcut n=50, κ=1e-3; α=1), so absolute cumulative rewards are not comparable point by point with the "
    "book's curves, only their order and shape. The maze changes at the env's step count, across episodes; a "
    "change that would wall in the robot (blocking maze, robot in the gap) waits until it steps off. Dyna-Q+ "
    "plans untried actions of visited states as self-loops with reward 0, as the book's footnote says; the bonus "
    "enters planning only. Episode-length curves start at episode 2, as in the book's Fig. 8.2; the first "
    "episode is checked against the exact expected length of a uniform random walk from S (a sanity check: every "
    "agent walks at random until the first reward). Why Dyna-Q recovers late on the blocking maze: after the "
    "change every tried pair below the wall keeps a positive, slowly decaying value (planning propagates the "
    "blocked gap as a self-loop, and all values shrink by γ per sweep but keep pointing at the old gap), while an "
    "action never tried keeps Q = 0, below all of them — so the greedy policy never tries UP under the new gap, "
    "and only ε's random steps, far from where the greedy policy pulls, find it. Hence: the book's budget is "
    "too short for most runs (all recover with a longer one); more exploration (ε = 0.2, 0.3, or Boltzmann, "
    "whose choice grows uniform as the values shrink) helps; more planning does not (n = 50 is not faster than "
    "n = 5); and Dyna-Q with the untried actions planned as self-loops (κ = 0) recovers about as fast as "
    "Dyna-Q+: the footnote's planning of untried actions, not the bonus, does most of the work here, and the "
    "bonus without it makes Dyna-Q+ worse than Dyna-Q (tried pairs' bonus-inflated values beat the untried "
    "ones' 0). Intervals: 95% percentile bootstrap of the median over runs."
)
