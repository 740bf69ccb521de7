"""Tabular Q-learning: agent + env steps per second, side by side in one process, as ratios.

(a) fuzzyrl's compiled path: ``QLearning(...).learn()`` on fuzzyrl/CliffWorld-v0 (Numba
    learner-in-the-loop; uniforms drawn from the env's and the agent's NumPy generators in
    blocks; random tie-breaking, schedules, Gymnasium parity);
(d) a hand-written Numba Q-learning loop over the same cliff with an inline xorshift64
    generator, the dynamics hard-coded, ``argmax`` without tie-breaking: the target's
    reference (the issue asks (a) ≥ 0.5 × (d));
(d') the same loop drawing from NumPy's generator inside Numba (for scale);
(e) ``train_batch``: 2 seeds per core in one call, the rate per core (target ≥ 0.5 × (d));
(b) fuzzyrl's generic per-step path on Gymnasium's own CliffWalking-v1 and FrozenLake-v1;
(c) a plain Python + Gymnasium loop on the same envs (ε-greedy, argmax over a NumPy
    Q-table); the issue asks (b) ≥ 1.3 × (c).

All with ε = 0.1, α = 0.5, γ = 1 (FrozenLake γ = 0.95), 1000-step episode limit on the
cliff.  Compilation is excluded (a warm-up call).  Each run measures every row once, in
turn; the ratios are taken within a run, the rates reported are the best run's.

Run: ``PYTHONPATH=src python benchmarks/bench_tabular.py [--runs 3] [--quick]``
"""

from __future__ import annotations

import argparse
import os
import time
from collections.abc import Callable

import gymnasium as gym
import numpy as np
from common import Table, print_tables, ratio_range, verdict
from numba import njit

import fuzzyrl  # noqa: F401
from fuzzyrl.agents import EpsilonGreedy, QLearning, train_batch

ALPHA, EPS = 0.5, 0.1
GAMMA = {"cliff": 1.0, "frozen": 0.95}
ENV_IDS = {"cliff": "CliffWalking-v1" if "CliffWalking-v1" in gym.registry else "CliffWalking-v0",
           "frozen": "FrozenLake-v1"}
ENV_KW: dict[str, dict[str, object]] = {"cliff": {"max_episode_steps": 1000}, "frozen": {}}


def plain_loop(world: str, steps: int, seed: int = 0) -> float:
    env = gym.make(ENV_IDS[world], **ENV_KW[world])  # type: ignore[arg-type]
    n_s, n_a = int(env.observation_space.n), int(env.action_space.n)  # type: ignore[attr-defined]
    rng = np.random.default_rng(seed)
    q = np.zeros((n_s, n_a))
    gamma = GAMMA[world]
    s, _ = env.reset(seed=seed)
    start = time.perf_counter()
    for _ in range(steps):
        a = int(rng.integers(n_a)) if rng.random() < EPS else int(np.argmax(q[s]))
        s2, r, term, trunc, _ = env.step(a)
        target = r if term else r + gamma * np.max(q[s2])
        q[s, a] += ALPHA * (target - q[s, a])
        s = env.reset()[0] if term or trunc else s2
    return steps / (time.perf_counter() - start)


def fuzzyrl_rate(env_id: str, steps: int, fast: bool, gamma: float = 1.0, **kw: object) -> float:
    agent = QLearning(gym.make(env_id, **kw), alpha=ALPHA, gamma=gamma, exploration=EpsilonGreedy(EPS), seed=0)
    agent.learn(1000, fast_path=fast)  # warm-up (compilation for the fast path)
    start = time.perf_counter()
    agent.learn(steps, fast_path=fast)
    return steps / (time.perf_counter() - start)


@njit(cache=True, inline="always")
def _cliff_step(s: int, a: int) -> tuple[int, float, bool]:
    r, c = divmod(s, 12)
    if a == 0:
        r = max(r - 1, 0)
    elif a == 1:
        c = min(c + 1, 11)
    elif a == 2:
        r = min(r + 1, 3)
    else:
        c = max(c - 1, 0)
    s2 = r * 12 + c
    if r == 3 and 0 < c < 11:
        return 36, -100.0, False
    return s2, -1.0, s2 == 47


@njit(cache=True, inline="always")
def _q_step(q: np.ndarray, s: int, a: int, s2: int, rew: float, term: bool) -> None:
    m = q[s2, 0]
    for j in range(1, 4):
        m = max(m, q[s2, j])
    target = rew if term else rew + m
    q[s, a] += ALPHA * (target - q[s, a])


@njit(cache=True, inline="always")
def _learn_step(q: np.ndarray, s: int, a: int, ep_len: int) -> tuple[int, int, int]:
    """Step the cliff, update Q; ``(next state, episode length, 1 if the episode ended)``."""
    s2, rew, term = _cliff_step(s, a)
    _q_step(q, s, a, s2, rew, term)
    if term or ep_len + 1 >= 1000:
        return 36, 0, 1
    return s2, ep_len + 1, 0


@njit(cache=True, inline="always")
def _argmax4(q: np.ndarray, s: int) -> int:
    a, best = 0, q[s, 0]
    for j in range(1, 4):
        if q[s, j] > best:
            a, best = j, q[s, j]
    return a


@njit(cache=True)
def _numba_xorshift(steps: int, q: np.ndarray, seed: int) -> int:
    x = np.uint64(seed) | np.uint64(1)
    s, ep_len, n_ep = 36, 0, 0
    for _ in range(steps):
        x ^= x << np.uint64(13)
        x ^= x >> np.uint64(7)
        x ^= x << np.uint64(17)
        if float(x >> np.uint64(11)) * (1.0 / 9007199254740992.0) < EPS:
            x ^= x << np.uint64(13)
            x ^= x >> np.uint64(7)
            x ^= x << np.uint64(17)
            a = int(float(x >> np.uint64(11)) * (4.0 / 9007199254740992.0))
        else:
            a = _argmax4(q, s)
        s, ep_len, ended = _learn_step(q, s, a, ep_len)
        n_ep += ended
    return n_ep


@njit(cache=True)
def _numba_numpy_rng(steps: int, q: np.ndarray, seed: int) -> int:
    np.random.seed(seed)  # noqa: NPY002 - Numba's own generator, inside the jitted loop only
    s, ep_len, n_ep = 36, 0, 0
    for _ in range(steps):
        a = np.random.randint(4) if np.random.random() < EPS else _argmax4(q, s)  # noqa: NPY002
        s, ep_len, ended = _learn_step(q, s, a, ep_len)
        n_ep += ended
    return n_ep


def numba_rate(kernel: Callable[[int, np.ndarray, int], int], steps: int) -> float:
    kernel(1000, np.zeros((48, 4)), 1)
    q = np.zeros((48, 4))
    start = time.perf_counter()
    kernel(steps, q, 1)
    return steps / (time.perf_counter() - start)


def batch_rate_per_core(steps: int) -> float:
    cores = os.cpu_count() or 1
    kw = {"alpha": ALPHA, "gamma": 1.0, "exploration": EpsilonGreedy(EPS)}
    train_batch("q_learning", "fuzzyrl/CliffWorld-v0", seeds=range(cores), total_timesteps=1000, **kw)
    start = time.perf_counter()
    train_batch("q_learning", "fuzzyrl/CliffWorld-v0", seeds=range(2 * cores), total_timesteps=steps,
                n_workers=cores, **kw)
    return 2 * cores * steps / (time.perf_counter() - start) / cores


def tables(quick: bool = False, runs: int = 3) -> list[Table]:
    fast_n, slow_n = (400_000, 20_000) if quick else (10_000_000, 150_000)
    rows: dict[str, Callable[[], float]] = {
        "a": lambda: fuzzyrl_rate("fuzzyrl/CliffWorld-v0", fast_n, True),
        "d": lambda: numba_rate(_numba_xorshift, fast_n),
        "d'": lambda: numba_rate(_numba_numpy_rng, fast_n),
        "e": lambda: batch_rate_per_core(fast_n // 2),
    }
    for w in ("cliff", "frozen"):
        rows[f"b {w}"] = lambda w=w: fuzzyrl_rate(ENV_IDS[w], slow_n, False, GAMMA[w], **ENV_KW[w])  # type: ignore[misc]
        rows[f"c {w}"] = lambda w=w: plain_loop(w, slow_n)  # type: ignore[misc]
    results: list[dict[str, float]] = []
    for _ in range(1 if quick else runs):
        results.append({k: fn() for k, fn in rows.items()})
    best = {k: max(r[k] for r in results) for k in rows}
    labels = {
        "a": "(a) fuzzyrl compiled path, fuzzyrl/CliffWorld-v0",
        "d": "(d) hand-written Numba loop, inline xorshift (reference)",
        "d'": "(d') the same loop, NumPy's generator inside Numba",
        "e": f"(e) fuzzyrl `train_batch`, {2 * (os.cpu_count() or 1)} seeds on {os.cpu_count()} cores, per core",
        "b cliff": f"(b) fuzzyrl generic path, {ENV_IDS['cliff']}",
        "c cliff": f"(c) plain Python + Gymnasium loop, {ENV_IDS['cliff']}",
        "b frozen": "(b) fuzzyrl generic path, FrozenLake-v1",
        "c frozen": "(c) plain Python + Gymnasium loop, FrozenLake-v1",
    }
    rates = Table("tabular-rates", "Tabular Q-learning: steps per second", ("what", "steps/s (best run)"))
    for k, label in labels.items():
        rates.add(label, best[k])
    ratios = Table("tabular-ratios", "Tabular Q-learning: ratios within each run",
                   ("ratio", f"over {len(results)} run(s)", "target", "verdict"))
    for name, num, den, target in (("(a) / (d)", "a", "d", 0.5), ("(e) per core / (d)", "e", "d", 0.5),
                                   ("(b) / (c), CliffWalking", "b cliff", "c cliff", 1.3),
                                   ("(b) / (c), FrozenLake", "b frozen", "c frozen", 1.3),
                                   ("(a) / (c), CliffWalking", "a", "c cliff", 0.0)):
        vals = [r[num] / r[den] for r in results]
        ratios.add(name, ratio_range(vals), f"≥ {target}" if target else "", verdict(vals, target) if target else "")
    return [rates, ratios]


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--runs", type=int, default=3)
    p.add_argument("--quick", action="store_true")
    args = p.parse_args()
    print_tables(tables(args.quick, args.runs))


if __name__ == "__main__":
    main()
