"""Learning automata on stationary Bernoulli bandits (RL survey §4.1).

The survey makes qualitative claims, no figures: L_RI converges to a single action but,
being absorbing, may get stuck on a non-optimal one; L_RP keeps changing its probabilities
and does not settle on a pure strategy; Interval Estimation trades exploration for
exploitation by itself — its exploration fades as its confidence intervals shrink — and
"outperforms many other algorithms from the same class".  We measure each claim on two
worlds, with ε-greedy sample averages (Q-learning with γ = 0, α = 1/n, one state) as a
baseline from the tabular agents:

* ``two_arm``: success probabilities (0.8, 0.6), 1000 pulls;
* ``ten_arm``: (0.5, 0.4, 0.3, 0.6, 0.2, 0.8, 0.1, 0.55, 0.45, 0.7), best arm 5, 2000 pulls.

Parameters (ours, not tuned): L_RP a = b = 0.05; L_RI a = 0.05; Interval Estimation
z = 1.96 (95% intervals); ε-greedy ε = 0.1.  For L_RP with a = b Narendra & Thathachar give
the limit of the expected probabilities for small a, ``p_i ∝ 1/c_i`` with ``c_i = 1 − d_i``
the penalty probabilities; we compare with that too.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from fuzzyrl.agents import IntervalEstimation, LinearRewardInaction, LinearRewardPenalty, QLearning
from fuzzyrl.agents.compiled.automata import automata_batch
from fuzzyrl.envs.bandits import BernoulliBandit
from fuzzyrl.experiments.plots import plot_curves
from fuzzyrl.reproductions import verdicts
from fuzzyrl.reproductions.base import Comparison, Findings, ReproContext, reproduction, seeds_for
from fuzzyrl.reproductions.units import Unit

WORLDS: dict[str, tuple[tuple[float, ...], int]] = {
    "two_arm": ((0.8, 0.6), 1000),
    "ten_arm": ((0.5, 0.4, 0.3, 0.6, 0.2, 0.8, 0.1, 0.55, 0.45, 0.7), 2000),
}
A_RP = B_RP = 0.05
A_RI = 0.05
Z = 1.96
EPSILON = 0.1
CONVERGED = 0.99  # a probability vector with an entry above this counts as a pure strategy
#: "does not converge to a pure strategy": at most this share of runs end pure
RP_PURE_AT_MOST = 0.1
#: L_RP's mean final P(optimal) within this of Narendra–Thathachar's small-a limit
RP_THEORY_MARGIN = 0.05
#: a change in the share of off-best pulls smaller than this is no fading (the control row)
FADE_NEGLIGIBLE = 0.02
LABELS = {"l_rp": "L_RP", "l_ri": "L_RI", "ie": "Interval Estimation", "eps_greedy": "ε-greedy"}


def make_learner(label: str, env: Any, seed: int) -> Any:
    """The learner called ``label`` in this reproduction, on ``env``."""
    if label == "l_rp":
        return LinearRewardPenalty(env, a=A_RP, b=B_RP, seed=seed)
    if label == "l_ri":
        return LinearRewardInaction(env, a=A_RI, seed=seed)
    if label == "ie":
        return IntervalEstimation(env, z=Z, seed=seed)
    return QLearning(env, alpha="1/n", gamma=0.0, exploration=EPSILON, seed=seed)


def record(
    agent: Any, steps: int, optimal: Any, actions: list[int] | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """Train ``agent`` for ``steps`` and return per-step (chose an optimal action, reward);
    ``optimal(info) -> int | list`` gives the optimal action(s) of each step from its info;
    the actions taken are appended to ``actions`` when given."""
    hits: list[bool] = []
    rewards: list[float] = []

    def on_step(step: dict[str, Any]) -> None:
        best = optimal(step["info"])
        hits.append(step["action"] in best if isinstance(best, list | tuple) else step["action"] == best)
        rewards.append(float(step["reward"]))
        if actions is not None:
            actions.append(int(step["action"]))

    agent.learn(steps, callback=on_step)
    return np.asarray(hits, dtype=np.float64), np.asarray(rewards)


def off_empirical_best(actions: np.ndarray, rewards: np.ndarray, n_arms: int) -> np.ndarray:
    """Per pull, whether the arm pulled is not an empirically best one: not among the arms
    with the highest sample mean of the pulls before it (an untried arm pulled once another
    has been tried counts as off; the first pull counts as on).  Its share measures
    exploration directly, whatever the learner's internal state."""
    pulled = np.zeros((actions.size, n_arms))
    pulled[np.arange(actions.size), actions] = 1.0
    counts = np.cumsum(pulled, axis=0) - pulled  # pulls of each arm before pull t
    sums = np.cumsum(pulled * np.asarray(rewards, dtype=np.float64)[:, None], axis=0) - pulled * rewards[:, None]
    means = np.where(counts > 0, sums / np.maximum(counts, 1), -np.inf)
    off = means[np.arange(actions.size), actions] < means.max(axis=1)
    off[counts.sum(axis=1) == 0] = False
    return off


def _window(a: np.ndarray, first: bool) -> float:
    n = max(1, a.shape[1] // 10)
    return float(a[:, :n].mean() if first else a[:, -n:].mean())


def bandit_unit(world: str, label: str, seed: int, compiled: bool = True) -> dict[str, Any]:
    """One learner on one bandit of :data:`WORLDS` (a reproduction unit): per pull, whether it
    chose an optimal arm, its reward, whether the arm was off the empirical best; its final p.
    The automata run in :func:`~fuzzyrl.agents.compiled.automata.automata_batch` (``compiled``:
    the numbers of ``learn()`` per step, the bandits being stationary), the others per step."""
    probs, steps = WORLDS[world]
    if compiled and label in ("l_rp", "l_ri"):
        b = B_RP if label == "l_rp" else 0.0
        runs = automata_batch(probs, [seed], steps, a=A_RP if label == "l_rp" else A_RI, b=b)
        acts, r = runs.actions[0], runs.rewards[0]
        h = (acts == BernoulliBandit(probs).best_arm).astype(np.float64)
        return {"hits": h, "rewards": r, "off": off_empirical_best(acts, r, len(probs)), "p": runs.p[0].copy()}
    agent = make_learner(label, BernoulliBandit(probs), seed)
    actions: list[int] = []
    h, r = record(agent, steps, lambda info: info["best_arm"], actions)
    return {"hits": h, "rewards": r, "off": off_empirical_best(np.asarray(actions), r, len(probs)),
            "p": agent.p.copy() if hasattr(agent, "p") else None}  # fmt: skip


@reproduction(
    "automata",
    "Learning automata and Interval Estimation on Bernoulli bandits",
    "rl_survey",
    "Survey §4.1; Narendra & Thathachar 1989; Kaelbling 1993 (Interval Estimation)",
    quick_seconds=35,
)
def run(ctx: ReproContext) -> Findings:
    n_runs = ctx.budget(40, 200)
    seeds = seeds_for(n_runs)
    metrics: dict[str, Any] = {"runs": n_runs}
    results: dict[str, dict[str, dict[str, np.ndarray]]] = {}
    jobs = [(w, label) for w in WORLDS for label in LABELS]
    done = iter(ctx.run_units([Unit(bandit_unit, {"world": w, "label": label, "seed": s}, ("hits", "rewards"))
                               for w, label in jobs for s in seeds], "bandit runs"))  # fmt: skip
    for world, label in jobs:
        probs, _ = WORLDS[world]
        stored = [next(done) for _ in seeds]
        hits = [np.asarray(u["hits"], dtype=np.float64) for u in stored]
        rewards = [np.asarray(u["rewards"], dtype=np.float64) for u in stored]
        off = [np.asarray(u["off"], dtype=bool) for u in stored]
        final_p = [np.asarray(u["p"], dtype=np.float64) for u in stored if u["p"] is not None]
        res = {"optimal": np.vstack(hits), "reward": np.vstack(rewards), "off_best": np.vstack(off).astype(float)}
        if final_p:
            res["p"] = np.vstack(final_p)
        results.setdefault(world, {})[label] = res
        key = f"{world}_{label}"
        metrics[f"{key}_mean_reward"] = float(res["reward"].mean())
        metrics[f"{key}_p_optimal_first_10pct"] = _window(res["optimal"], True)
        metrics[f"{key}_p_optimal_last_10pct"] = _window(res["optimal"], False)
        metrics[f"{key}_off_empirical_best_first_10pct"] = _window(res["off_best"], True)
        metrics[f"{key}_off_empirical_best_last_10pct"] = _window(res["off_best"], False)
        if final_p:
            p = res["p"]
            best = int(np.argmax(probs))
            pure = p.max(axis=1) > CONVERGED
            metrics[f"{key}_converged_fraction"] = float(pure.mean())
            metrics[f"{key}_locked_on_suboptimal_fraction"] = float((pure & (p.argmax(axis=1) != best)).mean())
            metrics[f"{key}_final_p_optimal_mean"] = float(p[:, best].mean())
    for world, (probs, steps) in WORLDS.items():
        c = 1.0 - np.asarray(probs)
        metrics[f"{world}_l_rp_theory_p_optimal"] = float((1 / c).max() / (1 / c).sum())
        per = results[world]
        ctx.write_curve(
            f"{world}.csv",
            {
                "pull": np.arange(1, steps + 1),
                **{f"{k}_p_optimal": v["optimal"].mean(axis=0) for k, v in per.items()},
                **{f"{k}_mean_reward_so_far": _running_mean(v["reward"]).mean(axis=0) for k, v in per.items()},
            },
        )
        plot_curves(
            {LABELS[k]: v["optimal"] for k, v in per.items()},
            ctx.figure_path(f"{world}_p_optimal.png"),
            xlabel="pull", ylabel="P(optimal arm chosen)", smooth=20, ylim=(0, 1),
            title=f"{len(probs)}-armed Bernoulli bandit {probs}: optimal-arm rate ({n_runs} runs, 20-pull average)",
        )  # fmt: skip
        plot_curves(
            {LABELS[k]: _running_mean(v["reward"]) for k, v in per.items()},
            ctx.figure_path(f"{world}_mean_reward.png"),
            xlabel="pull", ylabel="mean reward per pull so far",
            hlines={"best arm": float(max(probs))},
            title=f"{len(probs)}-armed Bernoulli bandit: cumulative reward / pulls ({n_runs} runs)",
        )  # fmt: skip
    return Findings(metrics, _comparisons(metrics, results), _notes(metrics))


def _running_mean(r: np.ndarray) -> np.ndarray:
    return np.cumsum(r, axis=1) / np.arange(1, r.shape[1] + 1)


def _pair(m: dict[str, Any], fmt: str, key: str) -> str:
    return "; ".join(f"{w}: {fmt.format(m[f'{w}_{key}'])}" for w in WORLDS)


def _fades(res: dict[str, np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
    """Per run, the share of pulls off the empirically best arm in the first and last 10%."""
    off = res["off_best"]
    n = max(1, off.shape[1] // 10)
    return off[:, :n].mean(axis=1), off[:, -n:].mean(axis=1)


def _fade_verdict(
    results: dict[str, dict[str, dict[str, np.ndarray]]], label: str, negligible: float | None = None
) -> verdicts.Verdict:
    parts = {}
    for w in WORLDS:
        first, last = _fades(results[w][label])
        parts[w] = verdicts.trend(
            [0.0, 1.0], np.column_stack([first, last]), claim="falls", kind="first_last", negligible=negligible
        )
    return verdicts.all_of(parts)


def _comparisons(m: dict[str, Any], results: dict[str, dict[str, dict[str, np.ndarray]]]) -> list[Comparison]:
    n = m["runs"]

    def count(world: str, key: str) -> int:
        return int(round(m[f"{world}_{key}"] * n))

    ri_conv = verdicts.all_of({w: verdicts.proportion(count(w, "l_ri_converged_fraction"), n, 0.5) for w in WORLDS})
    locked = sum(count(w, "l_ri_locked_on_suboptimal_fraction") for w in WORLDS)
    rp_pure = verdicts.all_of(
        {w: verdicts.proportion(count(w, "l_rp_converged_fraction"), n, RP_PURE_AT_MOST, at_most=True) for w in WORLDS}
    )
    best = {w: int(np.argmax(WORLDS[w][0])) for w in WORLDS}
    rp_theory = verdicts.all_of({
        w: verdicts.equivalence(results[w]["l_rp"]["p"][:, best[w]], m[f"{w}_l_rp_theory_p_optimal"],
                                RP_THEORY_MARGIN, unit="runs")
        for w in WORLDS
    })  # fmt: skip
    reward = {w: {k: results[w][k]["reward"].mean(axis=1) for k in LABELS} for w in WORLDS}
    ie_best = verdicts.all_of({
        f"{w} vs {LABELS[k]}": verdicts.direction(reward[w]["ie"], reward[w][k], unit="runs")
        for w in WORLDS for k in ("l_rp", "l_ri")
    })  # fmt: skip
    fades = "; ".join(
        f"{w}: {m[f'{w}_ie_off_empirical_best_first_10pct']:.3f} → {m[f'{w}_ie_off_empirical_best_last_10pct']:.3f}"
        for w in WORLDS
    )
    eps_fades = "; ".join(
        f"{w}: {m[f'{w}_eps_greedy_off_empirical_best_first_10pct']:.3f} → "
        f"{m[f'{w}_eps_greedy_off_empirical_best_last_10pct']:.3f}"
        for w in WORLDS
    )
    return [
        Comparison(
            "L_RI converges to a single action (in most runs)", "yes (absorbing, ε-optimal)",
            "runs with max p > 0.99 at the end: " + _pair(m, "{:.0%}", "l_ri_converged_fraction"), verdict=ri_conv,
        ),
        Comparison(
            "L_RI may get stuck on a non-optimal action", "may (absorbing states)",
            "runs locked on a suboptimal arm: " + _pair(m, "{:.0%}", "l_ri_locked_on_suboptimal_fraction"),
            verdict=verdicts.proportion(locked, n * len(WORLDS), 0.0),
            note="'may': shown by any run locked on a suboptimal arm (both worlds pooled)",
        ),
        Comparison(
            "L_RP does not converge to a pure strategy", "keeps changing its state",
            "runs with max p > 0.99 at the end: " + _pair(m, "{:.0%}", "l_rp_converged_fraction"), verdict=rp_pure,
            note=f"at most {RP_PURE_AT_MOST:.0%} of runs end on a pure strategy",
        ),
        Comparison(
            "L_RP final P(optimal) vs Narendra–Thathachar's p_i ∝ 1/c_i (a = b)",
            _pair(m, "{:.3f}", "l_rp_theory_p_optimal"), _pair(m, "{:.3f}", "l_rp_final_p_optimal_mean"),
            verdict=rp_theory, kind="sanity",
            note="the automata theory's small-a limit, not a statement of the survey; final probability vectors",
        ),
        Comparison(
            "Interval Estimation's exploration fades as confidence grows", "yes",
            "share of pulls off the empirically best arm, first → last 10% of pulls: " + fades, verdict=_fade_verdict(
                results, "ie"),
        ),
        Comparison(
            "control: ε-greedy's exploration under the same measure (it never fades: ε = 0.1)", "—",
            "share of pulls off the empirically best arm, first → last 10%: " + eps_fades,
            verdict=_fade_verdict(results, "eps_greedy", negligible=FADE_NEGLIGIBLE), kind="demo",
            note=f"'disagrees' here means the measure shows no fading (a change within ±{FADE_NEGLIGIBLE})",
        ),
        Comparison(
            "Interval Estimation outperforms the other probability-vector algorithms (L_RP, L_RI)",
            "yes (outperforms many in its class)",
            "mean reward per pull IE / L_RP / L_RI / ε-greedy: "
            + "; ".join(
                f"{w}: " + " / ".join(f"{m[f'{w}_{k}_mean_reward']:.3f}" for k in ("ie", "l_rp", "l_ri", "eps_greedy"))
                for w in WORLDS
            ),
            verdict=ie_best, note="per-run mean reward per pull, each world and each rival",
        ),
    ]  # fmt: skip


def _notes(m: dict[str, Any]) -> str:
    return (
        "The survey gives no numbers; the worlds, budgets and parameters are ours (module docstring). "
        "P(optimal) is the fraction of runs pulling a best arm at each pull; bands are 95% bootstrap "
        "intervals over runs. L_RI's lock-in rate grows with a (larger steps absorb sooner); L_RP with "
        "a = b is only expedient (better than uniform, far from optimal), which is why the automata "
        "literature moves to L_R-εP (b ≪ a) — pass b < a to LinearRewardPenalty for that. "
        "The ε-greedy baseline never stops exploring (10% random pulls), capping its optimal-arm rate "
        "near 1 − ε + ε/r."
    )
