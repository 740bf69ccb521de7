"""Simple Soccer: ticks per second of one match, a batch of matches and the Gymnasium env.

(a) one headless scripted match in the compiled kernel (``CompiledMatch.run``), one core;
(b) a batch of matches over seeds in one compiled call (``simulate_batch``), on one thread and
    on all cores (aggregate and per core);
(c) the Gymnasium env (``SimpleSoccerEnv``, compiled engine): game ticks per second between the
    decisions of red's four field players, the agent answering with the default's choice;
(d) for scale, the readable Python match (``SoccerGame``) and the env on it.

The book's own C++ (chapter 4, g++ -O2, headless) runs about 330,000 ticks/s on one core of
this machine (SOCCER_FACTS §3); the targets are (a) ≥ 150,000, (b) ≥ 330,000 per core, (c) ≥
100,000.  Wall-clock rates are noisy on a shared machine: each row also gives the rate per
second of the process's CPU time, and the best of ``--repeats`` runs.

``--soak N`` also plays N ticks over many seeds and policies (``fuzzyrl.envs.soccer.soak``)
and reports the freezes (stalls: 600 open-play ticks without a kick).

Run: python benchmarks/bench_soccer.py [--ticks N] [--repeats R] [--soak N]
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import time
from collections.abc import Callable

import numba
import numpy as np

from fuzzyrl.envs.soccer import CompiledMatch, SimpleSoccerEnv, SoccerGame, simulate_batch
from fuzzyrl.envs.soccer.decision import default_four_action
from fuzzyrl.envs.soccer.soak import soak

CPP_TICKS_PER_SECOND = 330_000


def timed(fn: Callable[[], int], repeats: int) -> tuple[float, float]:
    """Best (wall, CPU) ticks per second of ``fn`` (which returns the ticks it played)."""
    best_wall = best_cpu = 0.0
    for _ in range(repeats):
        w, c = time.perf_counter(), time.process_time()
        n = fn()
        dw, dc = time.perf_counter() - w, time.process_time() - c
        best_wall, best_cpu = max(best_wall, n / dw), max(best_cpu, n / max(dc, 1e-9))
    return best_wall, best_cpu


def one_match(ticks: int) -> Callable[[], int]:
    m = CompiledMatch(np.random.default_rng(0))
    m.run(2_000)  # compiled and warm

    def go() -> int:
        m.run(ticks)
        return ticks

    return go


def batch(ticks: int, n: int, threads: int) -> Callable[[], int]:
    simulate_batch(1_000, list(range(n)))  # compiled

    def go() -> int:
        numba.set_num_threads(threads)
        simulate_batch(ticks, list(range(n)))
        return ticks * n

    return go


def env_rate(engine: str, ticks: int) -> Callable[[], int]:
    env = SimpleSoccerEnv(actions=4, engine=engine)
    obs, _ = env.reset(seed=0)
    for _ in range(200):
        obs, *_ = env.step(default_four_action(int(obs)))

    def go() -> int:
        start = env.game.tick_count
        nonlocal obs
        while env.game.tick_count - start < ticks:
            obs, r, term, trunc, _ = env.step(default_four_action(int(obs)))
            if term or trunc:
                obs, _ = env.reset()
        return env.game.tick_count - start

    return go


def python_match(ticks: int) -> Callable[[], int]:
    g = SoccerGame(np.random.default_rng(0))
    g.run(200)

    def go() -> int:
        g.run(ticks)
        return ticks

    return go


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--ticks", type=int, default=1_000_000)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--soak", type=int, default=0, help="also soak this many ticks and count freezes")
    ap.add_argument("--json", default="", help="write the rows to this file")
    a = ap.parse_args()
    cores = os.cpu_count() or 1
    print(f"machine: {platform.processor() or platform.machine()}, {cores} cores, numba {numba.__version__}; "
          f"load average {os.getloadavg()[0]:.1f}")  # fmt: skip
    n = 2 * cores
    rows = {
        "one match (compiled)": timed(one_match(a.ticks), a.repeats),
        "batch, 1 thread": timed(batch(a.ticks // n, n, 1), a.repeats),
        f"batch, {cores} threads (aggregate)": timed(batch(a.ticks // n, n, cores), a.repeats),
        "env between decisions (compiled)": timed(env_rate("compiled", a.ticks // 4), a.repeats),
        "one match (Python reference)": timed(python_match(a.ticks // 50), 1),
        "env between decisions (Python reference)": timed(env_rate("python", a.ticks // 100), 1),
    }
    numba.set_num_threads(cores)
    print(f"{'row':<44}{'ticks/s wall':>14}{'ticks/s CPU':>14}{'× C++ (CPU)':>13}")
    for name, (wall, cpu) in rows.items():
        per_core = cpu if "aggregate" not in name else wall / cores
        print(f"{name:<44}{wall:>14,.0f}{cpu:>14,.0f}{per_core / CPP_TICKS_PER_SECOND:>13.2f}")
    agg = rows[f"batch, {cores} threads (aggregate)"][0]
    print(f"batch per core (aggregate wall / {cores}): {agg / cores:,.0f} ticks/s")
    out = {k: {"wall": w, "cpu": c} for k, (w, c) in rows.items()}
    if a.soak:
        t = time.perf_counter()
        s = soak(a.soak, seeds=20)
        s["seconds"] = time.perf_counter() - t
        print(f"soak: {s['ticks']:,} ticks, {s['matches']} matches, {s['freezes']} freezes, longest stretch "
              f"without a kick {s['longest_without_kick']} ticks, {s['seconds']:.0f} s")  # fmt: skip
        for name, r in s["by_policy"].items():
            print(f"  {name:<16} {r['ticks']:>11,} ticks  freezes {r['freezes']}  longest {r['longest_without_kick']}"
                  f"  goals {r['goals_home']}:{r['goals_away']}")  # fmt: skip
        out["soak"] = s
    if a.json:
        with open(a.json, "w") as f:
            json.dump(out, f, indent=1)


if __name__ == "__main__":
    main()
