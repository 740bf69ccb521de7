"""Tabular Q-learning: agent + env steps per second, side by side in one process, as ratios.

(a) fuzzyrl's compiled path: ``QLearning(...).learn()`` on fuzzyrl/CliffWorld-v0 (the
    kernel specialised on the algorithm and on the world being deterministic; uniforms
    drawn from the env's and the agent's NumPy generators in blocks; random tie-breaking,
    schedules, Gymnasium parity, the generic path's numbers);
(d) the reference: a hand-written Numba loop over the same cliff, written the
    plain way — the dynamics hard-coded (``divmod``, the cliff row sends back to the start
    with -100), an inline xorshift64 generator, ε-greedy with the same rule as ours
    (explore if ``u < ε``, then ``floor(u · 4)``), ties among the maxima broken at random
    with one more draw when there are two or more (our rule, so the loops do the same
    work), the Q-learning update with constant α and γ = 1, the 1000-step episode limit;
    no visit counts, no episode records, no schedules (the target: (a) ≥ 0.5 × (d));
(d') the same loop drawing from NumPy's legacy generator inside Numba (for scale);
(e) ``train_batch``: 2 seeds per core in one call (threads: the compiled loop releases
    the GIL), the rate per core actually used: steps per CPU second of the process
    (target ≥ 0.5 × (d)); (e') the same seeds in a pool of worker processes, for comparison;
(b) fuzzyrl's per-step path (``fast_path=False``: what any Gymnasium env gets) on
    Gymnasium's own CliffWalking-v1 and FrozenLake-v1, made by ``gym.make`` (TimeLimit,
    OrderEnforcing, PassiveEnvChecker: the same stack for both loops);
(c) a plain Python + Gymnasium loop on the same env objects: ε-greedy with
    ``rng.random()`` / ``rng.integers``, ``np.argmax`` over a NumPy Q-table row (first
    maximum), ``np.max`` for the target; the target is (b) ≥ 1.3 × (c).

ε = 0.1, α = 0.5, γ = 1 (FrozenLake γ = 0.95).  Every repetition learns from a fresh
Q-table (the agents' construction and a compiling warm-up are not timed).  The machine is
shared, so each row is timed by the CPU time of the thread that runs it (the process's for
the batch rows), wall time beside it: a run repeats every row in turn and keeps each
row's best repetition; ratios are taken within a run.

Run: ``PYTHONPATH=src python benchmarks/bench_tabular.py [--runs 3] [--quick]``
"""

from __future__ import annotations

import argparse
import os
import time
from collections.abc import Callable
from concurrent.futures import ProcessPoolExecutor

import gymnasium as gym
import numpy as np
from common import Table, print_tables, ratio_range, verdict
from numba import njit

import fuzzyrl  # noqa: F401
from fuzzyrl.agents import EpsilonGreedy, QLearning, train_batch

ALPHA, EPS, LIMIT = 0.5, 0.1, 1000
GAMMA = {"cliff": 1.0, "frozen": 0.95}
ENV_IDS = {"cliff": "CliffWalking-v1" if "CliffWalking-v1" in gym.registry else "CliffWalking-v0",
           "frozen": "FrozenLake-v1"}
ENV_KW: dict[str, dict[str, object]] = {"cliff": {"max_episode_steps": LIMIT}, "frozen": {}}
CLIFF = "fuzzyrl/CliffWorld-v0"

#: A measurement: (steps, CPU seconds, wall seconds).
Timing = tuple[int, float, float]


def _timed(fn: Callable[[], object], steps: int, clock: Callable[[], float] = time.thread_time) -> Timing:
    c, w = clock(), time.perf_counter()
    fn()
    return steps, clock() - c, time.perf_counter() - w


# ---------------------------------------------------------------- (a), (b): fuzzyrl


def _agent(env_id: str, gamma: float = 1.0, **kw: object) -> QLearning:
    return QLearning(gym.make(env_id, **kw), alpha=ALPHA, gamma=gamma, exploration=EpsilonGreedy(EPS), seed=0)


def fuzzyrl_timing(env_id: str, steps: int, fast: bool, gamma: float = 1.0, **kw: object) -> Timing:
    agent = _agent(env_id, gamma, **kw)
    return _timed(lambda: agent.learn(steps, fast_path=fast), steps)


# ---------------------------------------------------------------- (c): the plain loop


def plain_timing(world: str, steps: int, seed: int = 0) -> Timing:
    env = gym.make(ENV_IDS[world], **ENV_KW[world])  # type: ignore[arg-type]
    n_s, n_a = int(env.observation_space.n), int(env.action_space.n)  # type: ignore[attr-defined]
    rng = np.random.default_rng(seed)
    q = np.zeros((n_s, n_a))
    gamma = GAMMA[world]

    def run() -> None:
        s, _ = env.reset(seed=seed)
        for _ in range(steps):
            a = int(rng.integers(n_a)) if rng.random() < EPS else int(np.argmax(q[s]))
            s2, r, term, trunc, _ = env.step(a)
            target = r if term else r + gamma * np.max(q[s2])
            q[s, a] += ALPHA * (target - q[s, a])
            s = env.reset()[0] if term or trunc else s2

    return _timed(run, steps)


# ---------------------------------------------------------------- (d), (d'): hand-written Numba


@njit(cache=True, inline="always")
def _xorshift(x: np.uint64) -> tuple[np.uint64, float]:
    x ^= x << np.uint64(13)
    x ^= x >> np.uint64(7)
    x ^= x << np.uint64(17)
    return x, float(x >> np.uint64(11)) * (1.0 / 9007199254740992.0)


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
def _argmax4(q: np.ndarray, s: int) -> tuple[int, float, int]:
    """First maximum of ``q[s]``, its value and how many actions tie at it."""
    a, best, n = 0, q[s, 0], 1
    for j in range(1, 4):
        if q[s, j] > best:
            a, best, n = j, q[s, j], 1
        elif q[s, j] == best:
            n += 1
    return a, best, n


@njit(cache=True, inline="always")
def _pick_tied(q: np.ndarray, s: int, best: float, n: int, u: float) -> int:
    k = int(u * n)
    for j in range(4):
        if q[s, j] == best:
            if k == 0:
                return j
            k -= 1
    return 3


@njit(cache=True, inline="always")
def _learn_step(q: np.ndarray, s: int, a: int, ep_len: int) -> tuple[int, int, int]:
    """Step the cliff, update Q; ``(next state, episode length, 1 if the episode ended)``."""
    s2, rew, term = _cliff_step(s, a)
    m = q[s2, 0]
    for j in range(1, 4):
        m = max(m, q[s2, j])
    target = rew if term else rew + m
    q[s, a] += ALPHA * (target - q[s, a])
    if term or ep_len + 1 >= LIMIT:
        return 36, 0, 1
    return s2, ep_len + 1, 0


@njit(cache=True)
def numba_xorshift(steps: int, q: np.ndarray, seed: int) -> int:
    x = np.uint64(seed) | np.uint64(1)
    s, ep_len, n_ep = 36, 0, 0
    for _ in range(steps):
        x, u = _xorshift(x)
        if u < EPS:
            x, u = _xorshift(x)
            a = int(u * 4.0)
        else:
            a, best, n = _argmax4(q, s)
            if n > 1:
                x, u = _xorshift(x)
                a = _pick_tied(q, s, best, n, u)
        s, ep_len, ended = _learn_step(q, s, a, ep_len)
        n_ep += ended
    return n_ep


@njit(cache=True)
def numba_numpy_rng(steps: int, q: np.ndarray, seed: int) -> int:
    np.random.seed(seed)  # noqa: NPY002 - Numba's own generator, inside the jitted loop only
    s, ep_len, n_ep = 36, 0, 0
    for _ in range(steps):
        if np.random.random() < EPS:  # noqa: NPY002
            a = int(np.random.random() * 4.0)  # noqa: NPY002
        else:
            a, best, n = _argmax4(q, s)
            if n > 1:
                a = _pick_tied(q, s, best, n, np.random.random())  # noqa: NPY002
        s, ep_len, ended = _learn_step(q, s, a, ep_len)
        n_ep += ended
    return n_ep


def numba_timing(kernel: Callable[[int, np.ndarray, int], int], steps: int) -> Timing:
    q = np.zeros((48, 4))
    return _timed(lambda: kernel(steps, q, 1), steps)


# ---------------------------------------------------------------- (e), (e'): batches

_BATCH_KW = {"alpha": ALPHA, "gamma": 1.0, "exploration": EpsilonGreedy(EPS)}


def batch_timing(steps: int, seeds: int) -> Timing:
    run = lambda: train_batch("q_learning", CLIFF, seeds=range(seeds), total_timesteps=steps, **_BATCH_KW)  # noqa: E731
    return _timed(run, seeds * steps, time.process_time)


def _learn_alone(seed: int, steps: int) -> float:
    """In a worker process: one seed's learning, its CPU seconds."""
    agent = QLearning(gym.make(CLIFF), seed=seed, **_BATCH_KW)  # type: ignore[arg-type]
    c = time.process_time()
    agent.learn(steps)
    return time.process_time() - c


def process_timing(pool: ProcessPoolExecutor, steps: int, seeds: int) -> Timing:
    w = time.perf_counter()
    cpu = sum(pool.map(_learn_alone, range(seeds), [steps] * seeds))
    return seeds * steps, cpu, time.perf_counter() - w


# ---------------------------------------------------------------- tables


def tables(quick: bool = False, runs: int = 3, reps: int = 5) -> list[Table]:
    fast_n, slow_n = (200_000, 4_000) if quick else (2_000_000, 20_000)
    cores = os.cpu_count() or 1
    seeds = 2 * cores
    pool = ProcessPoolExecutor(cores)
    list(pool.map(_learn_alone, range(cores), [1000] * cores))  # start the workers, load the kernel
    rows: dict[str, Callable[[], Timing]] = {
        "a": lambda: fuzzyrl_timing(CLIFF, fast_n, True),
        "d": lambda: numba_timing(numba_xorshift, fast_n),
        "d'": lambda: numba_timing(numba_numpy_rng, fast_n),
        "e": lambda: batch_timing(fast_n // 2, seeds),
        "e'": lambda: process_timing(pool, fast_n // 2, seeds),
    }
    for w in ("cliff", "frozen"):
        rows[f"b {w}"] = lambda w=w: fuzzyrl_timing(ENV_IDS[w], slow_n, False, GAMMA[w], **ENV_KW[w])  # type: ignore[misc]
        rows[f"c {w}"] = lambda w=w: plain_timing(w, slow_n)  # type: ignore[misc]
    for fn in rows.values():  # warm-up: compilation, first imports
        fn()
    results: list[dict[str, tuple[float, float]]] = []  # per run: row -> (CPU rate, wall rate)
    for _ in range(1 if quick else runs):
        best: dict[str, tuple[float, float]] = {k: (0.0, 0.0) for k in rows}
        for _ in range(2 if quick else reps):
            for k, fn in rows.items():
                n, cpu, wall = fn()
                best[k] = (max(best[k][0], n / cpu), max(best[k][1], n / wall))
        results.append(best)
    pool.shutdown()
    labels = {
        "a": "(a) fuzzyrl compiled path, fuzzyrl/CliffWorld-v0",
        "d": "(d) hand-written Numba loop, inline xorshift (reference)",
        "d'": "(d') the same loop, NumPy's generator inside Numba",
        "e": f"(e) fuzzyrl `train_batch`, {seeds} seeds on threads, per core",
        "e'": f"(e') the same seeds in {cores} worker processes, per core",
        "b cliff": f"(b) fuzzyrl per-step path, {ENV_IDS['cliff']}",
        "c cliff": f"(c) plain Python + Gymnasium loop, {ENV_IDS['cliff']}",
        "b frozen": "(b) fuzzyrl per-step path, FrozenLake-v1",
        "c frozen": "(c) plain Python + Gymnasium loop, FrozenLake-v1",
    }
    rates = Table("tabular-rates", "Tabular Q-learning: steps per second",
                  ("what", "steps per CPU second (best run)", "steps per wall second (best run)"))
    for k, label in labels.items():
        per = cores if k in ("e", "e'") else 1  # the batches' wall rate per core of the machine
        rates.add(label, max(r[k][0] for r in results), max(r[k][1] for r in results) / per)
    threads, procs = ([r[k][1] / r[k][0] for r in results] for k in ("e", "e'"))
    rates.notes = [f"Cores used (CPU time / wall time while the batch ran), of {cores}: threads "
                   f"{ratio_range(threads)}, processes {ratio_range(procs)}; the per-core figures of the "
                   "batches are steps per CPU second (per core used) and steps per wall second / cores."]
    ratios = Table("tabular-ratios", "Tabular Q-learning: ratios within each run",
                   ("ratio", f"CPU time, {len(results)} run(s)", "wall time", "target", "verdict (CPU time)"))
    for name, num, den, target in (("(a) / (d)", "a", "d", 0.5), ("(e) per core / (d)", "e", "d", 0.5),
                                   ("(e') per core / (d)", "e'", "d", 0.0),
                                   ("(b) / (c), CliffWalking", "b cliff", "c cliff", 1.3),
                                   ("(b) / (c), FrozenLake", "b frozen", "c frozen", 1.3),
                                   ("(a) / (c), CliffWalking", "a", "c cliff", 0.0)):
        cpu = [r[num][0] / r[den][0] for r in results]
        wall = [r[num][1] / r[den][1] for r in results]
        if num in ("e", "e'"):  # wall: the batch's rate per core it was given, over the reference's
            wall = [r[num][1] / cores / r[den][1] for r in results]
        ratios.add(name, ratio_range(cpu), ratio_range(wall), f"≥ {target}" if target else "",
                   verdict(cpu, target) if target else "")
    return [rates, ratios]


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--runs", type=int, default=3)
    p.add_argument("--reps", type=int, default=5)
    p.add_argument("--quick", action="store_true")
    args = p.parse_args()
    print_tables(tables(args.quick, args.runs, args.reps))


if __name__ == "__main__":
    main()
