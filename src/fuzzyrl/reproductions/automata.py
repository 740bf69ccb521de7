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
from fuzzyrl.envs.bandits import BernoulliBandit
from fuzzyrl.experiments.plots import plot_curves
from fuzzyrl.reproductions.base import Comparison, Findings, ReproContext, reproduction, seeds_for

WORLDS: dict[str, tuple[tuple[float, ...], int]] = {
    "two_arm": ((0.8, 0.6), 1000),
    "ten_arm": ((0.5, 0.4, 0.3, 0.6, 0.2, 0.8, 0.1, 0.55, 0.45, 0.7), 2000),
}
A_RP = B_RP = 0.05
A_RI = 0.05
Z = 1.96
EPSILON = 0.1
CONVERGED = 0.99  # a probability vector with an entry above this counts as a pure strategy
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


def record(agent: Any, steps: int, optimal: Any) -> tuple[np.ndarray, np.ndarray]:
    """Train ``agent`` for ``steps`` and return per-step (chose an optimal action, reward);
    ``optimal(info) -> int | list`` gives the optimal action(s) of each step from its info."""
    hits: list[bool] = []
    rewards: list[float] = []

    def on_step(step: dict[str, Any]) -> None:
        best = optimal(step["info"])
        hits.append(step["action"] in best if isinstance(best, list | tuple) else step["action"] == best)
        rewards.append(float(step["reward"]))

    agent.learn(steps, callback=on_step)
    return np.asarray(hits, dtype=np.float64), np.asarray(rewards)


def _window(a: np.ndarray, first: bool) -> float:
    n = max(1, a.shape[1] // 10)
    return float(a[:, :n].mean() if first else a[:, -n:].mean())


@reproduction(
    "automata",
    "Learning automata and Interval Estimation on Bernoulli bandits",
    "rl_survey",
    "Survey §4.1; Narendra & Thathachar 1989; Kaelbling 1993 (Interval Estimation)",
)
def run(ctx: ReproContext) -> Findings:
    n_runs = ctx.budget(40, 200)
    seeds = seeds_for(n_runs)
    metrics: dict[str, Any] = {"runs": n_runs}
    results: dict[str, dict[str, dict[str, np.ndarray]]] = {}
    jobs = [(w, label) for w in WORLDS for label in LABELS]
    for world, label in ctx.track(jobs, "bandit runs"):
        probs, steps = WORLDS[world]
        hits, rewards, final_p = [], [], []
        for seed in seeds:
            agent = make_learner(label, BernoulliBandit(probs), seed)
            h, r = record(agent, steps, lambda info: info["best_arm"])
            hits.append(h)
            rewards.append(r)
            if hasattr(agent, "p"):
                final_p.append(agent.p.copy())
        res = {"optimal": np.vstack(hits), "reward": np.vstack(rewards)}
        if final_p:
            res["p"] = np.vstack(final_p)
        results.setdefault(world, {})[label] = res
        key = f"{world}_{label}"
        metrics[f"{key}_mean_reward"] = float(res["reward"].mean())
        metrics[f"{key}_p_optimal_first_10pct"] = _window(res["optimal"], True)
        metrics[f"{key}_p_optimal_last_10pct"] = _window(res["optimal"], False)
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
    return Findings(metrics, _comparisons(metrics), _notes(metrics))


def _running_mean(r: np.ndarray) -> np.ndarray:
    return np.cumsum(r, axis=1) / np.arange(1, r.shape[1] + 1)


def _pair(m: dict[str, Any], fmt: str, key: str) -> str:
    return "; ".join(f"{w}: {fmt.format(m[f'{w}_{key}'])}" for w in WORLDS)


def _comparisons(m: dict[str, Any]) -> list[Comparison]:
    conv_ri = [m[f"{w}_l_ri_converged_fraction"] for w in WORLDS]
    locked = [m[f"{w}_l_ri_locked_on_suboptimal_fraction"] for w in WORLDS]
    conv_rp = [m[f"{w}_l_rp_converged_fraction"] for w in WORLDS]
    rp_gap = max(abs(m[f"{w}_l_rp_final_p_optimal_mean"] - m[f"{w}_l_rp_theory_p_optimal"]) for w in WORLDS)
    ie_first = [m[f"{w}_ie_p_optimal_first_10pct"] for w in WORLDS]
    ie_last = [m[f"{w}_ie_p_optimal_last_10pct"] for w in WORLDS]
    ie_best = all(
        m[f"{w}_ie_mean_reward"] > max(m[f"{w}_l_rp_mean_reward"], m[f"{w}_l_ri_mean_reward"]) for w in WORLDS
    )
    return [
        Comparison(
            "L_RI converges to a single action", "yes (absorbing, ε-optimal)",
            "runs with max p > 0.99 at the end: " + _pair(m, "{:.0%}", "l_ri_converged_fraction"),
            min(conv_ri) >= 0.9,
        ),
        Comparison(
            "L_RI may get stuck on a non-optimal action", "may (absorbing states)",
            "runs locked on a suboptimal arm: " + _pair(m, "{:.0%}", "l_ri_locked_on_suboptimal_fraction"),
            True if max(locked) > 0 else None,
            "" if max(locked) > 0 else "not seen at this a and budget (the claim says 'may')",
        ),
        Comparison(
            "L_RP does not converge to a pure strategy", "keeps changing its state",
            "runs with max p > 0.99 at the end: " + _pair(m, "{:.0%}", "l_rp_converged_fraction"),
            max(conv_rp) <= 0.05,
        ),
        Comparison(
            "L_RP final P(optimal) vs Narendra–Thathachar's p_i ∝ 1/c_i (a = b)",
            _pair(m, "{:.3f}", "l_rp_theory_p_optimal"), _pair(m, "{:.3f}", "l_rp_final_p_optimal_mean"),
            rp_gap <= 0.07, "mean over runs of the final probability vector",
        ),
        Comparison(
            "Interval Estimation's exploration fades as confidence grows",
            "yes",
            "optimal-arm rate first → last 10% of pulls: "
            + "; ".join(f"{w}: {a:.2f} → {b:.2f}" for w, a, b in zip(WORLDS, ie_first, ie_last, strict=True)),
            all(b > a for a, b in zip(ie_first, ie_last, strict=True)),
        ),
        Comparison(
            "Interval Estimation outperforms the other probability-vector algorithms",
            "yes (outperforms many in its class)",
            "mean reward per pull IE / L_RP / L_RI / ε-greedy: "
            + "; ".join(
                f"{w}: " + " / ".join(f"{m[f'{w}_{k}_mean_reward']:.3f}" for k in ("ie", "l_rp", "l_ri", "eps_greedy"))
                for w in WORLDS
            ),
            ie_best,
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
