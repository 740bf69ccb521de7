"""Simple Soccer: ticks per second of one match, a batch of matches and the Gymnasium env.

(a) one headless scripted match in the compiled kernel (``SoccerGame.run``), one core;
(b) a batch of matches over seeds in one compiled call (``simulate_batch``), on one thread and
    on all cores (aggregate and per core);
(c) the Gymnasium env (``SimpleSoccerEnv``, compiled engine): game ticks per second between the
    decisions of red's four field players, the agent answering with the default's choice;

The book's own C++ (chapter 4, g++ -O2, headless) runs about 330,000 ticks/s on one core of
this machine (measured once with Buckland's published source); the targets are (a) ≥ 150,000, (b) ≥ 330,000 per core, (c) ≥
100,000.  Wall-clock rates are noisy on a shared machine: each row also gives the rate per
second of the process's CPU time, and the best of ``--repeats`` runs.

``tables()`` (for ``run_all.py``, key ``soccer`` and ``soccer-soak``) also soaks: 10 M ticks
over 20 seeds of each of red's policies (``fuzzyrl.envs.soccer.soak``: the default, random
masks, fixed random tables, and greedy tables learned by short Q-learning runs at ε 0 and 0.1)
and counts the freezes (stalls: 600 open-play ticks without a kick).

Run: python benchmarks/bench_soccer.py [--ticks N] [--repeats R] [--soak N] [--quick]
     python benchmarks/run_all.py --only soccer
"""

from __future__ import annotations

import argparse
import os
import time
from collections.abc import Callable
from typing import Any

import numba
import numpy as np
from common import Table, load, print_tables, ratio_range, verdict

from fuzzyrl.envs.soccer import SimpleSoccerEnv, SoccerGame, simulate_batch
from fuzzyrl.envs.soccer.codes import STALL_TICKS
from fuzzyrl.envs.soccer.decision import default_four_action
from fuzzyrl.envs.soccer.soak import soak
from fuzzyrl.reproductions.soccer import learned_soak_policies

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
    m = SoccerGame(np.random.default_rng(0))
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


TARGETS = {"one match (compiled)": 150_000, "batch, 1 thread": CPP_TICKS_PER_SECOND,
           "batch, all threads": CPP_TICKS_PER_SECOND, "env between decisions (compiled)": 100_000}  # fmt: skip


def rows_of(ticks: int) -> dict[str, tuple[Callable[[], int], int]]:
    """Each row's measured function and its number of runs (0: every run)."""
    cores = os.cpu_count() or 1
    n = 2 * cores
    return {
        "one match (compiled)": (one_match(ticks), 0),
        "batch, 1 thread": (batch(ticks // n, n, 1), 0),
        "batch, all threads": (batch(ticks // n, n, cores), 0),
        "env between decisions (compiled)": (env_rate("compiled", ticks // 4), 0),
    }


def measure(ticks: int, repeats: int) -> dict[str, list[tuple[float, float]]]:
    """(wall, CPU-per-core) ticks/s of every row, every run measuring each row once in turn.  The
    CPU rate is ticks over the process's CPU seconds (all threads): the rate per busy core."""
    rows = rows_of(ticks)
    out: dict[str, list[tuple[float, float]]] = {k: [] for k in rows}
    for r in range(repeats):
        for name, (fn, runs) in rows.items():
            if runs and r >= runs:
                continue
            out[name].append(timed(fn, 1))
    numba.set_num_threads(os.cpu_count() or 1)
    return out


def speed_table(rates: dict[str, list[tuple[float, float]]]) -> Table:
    cores = os.cpu_count() or 1
    t = Table("soccer", "Simple Soccer: ticks per second",
              ("what", "ticks/s wall (best)", "ticks/s per core, CPU (best)", "× the book's C++ per core (runs)",
               "target (per core)", "verdict"))  # fmt: skip
    for name, vals in rates.items():
        wall, cpu = max(v[0] for v in vals), max(v[1] for v in vals)
        label = name if name != "batch, all threads" else f"batch, {cores} threads ({2 * cores} matches)"
        target = TARGETS.get(name)
        cpus = [v[1] for v in vals]
        t.add(label, wall, cpu, ratio_range([c / CPP_TICKS_PER_SECOND for c in cpus]),
              f"{target:,}" if target else "", verdict(cpus, target) if target else "")  # fmt: skip
    t.notes.append(f"The book's chapter-4 C++ (g++ -O2, headless) runs about {CPP_TICKS_PER_SECOND:,} ticks/s on one "
                   "core of this machine (measured once with Buckland's published source).  Scripted red against scripted blue; the env answers "
                   "each of red's decisions with the default's 4-action choice.")  # fmt: skip
    return t


def soak_table(total: int, learned: dict[str, Any]) -> Table:
    t0 = time.perf_counter()
    s = soak(total, seeds=20, learned=learned)
    t = Table("soccer-soak", "Simple Soccer: the long soak", ("red's policy", "ticks", "matches", "freezes",
              "longest without a kick (ticks)", "goals red : blue"))  # fmt: skip
    for name, r in s["by_policy"].items():
        t.add(name, f"{r['ticks']:,}", r["matches"], r["freezes"], r["longest_without_kick"],
              f"{r['goals_home']} : {r['goals_away']}")  # fmt: skip
    t.add("**all**", f"{s['ticks']:,}", s["matches"], s["freezes"], s["longest_without_kick"],
          f"{s['goals_home']} : {s['goals_away']}")  # fmt: skip
    t.notes.append(f"A freeze is {STALL_TICKS} ticks of open play without a kick.  Blue is the scripted team; 20 "
                   f"seeds per policy; {time.perf_counter() - t0:.0f} s.  The learned tables are greedy tables of "
                   "the package's QLearning after a short run through SimpleSoccerEnv (seeds 0–1), at ε 0 and 0.1.")
    return t


def tables(quick: bool = False, ticks: int = 1_000_000, repeats: int = 3, soak_ticks: int = 10_000_000) -> list[Table]:
    if quick:
        ticks, repeats, soak_ticks = 100_000, 1, 100_000
    before, when = load(), time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime())
    out = [speed_table(measure(ticks, repeats))]
    out[0].notes.append(f"Measured {when}, {repeats} runs of {ticks:,} ticks per row (the Python rows: one run of "
                        f"1/50 and 1/100 of that); load average {before} before, {load()} after.")  # fmt: skip
    if soak_ticks:
        out.append(soak_table(soak_ticks, learned_soak_policies(goals=15 if quick else 100, seeds=(0, 1))))
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--ticks", type=int, default=1_000_000)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--soak", type=int, default=10_000_000, help="soak this many ticks and count freezes (0: none)")
    ap.add_argument("--quick", action="store_true")
    a = ap.parse_args()
    print_tables(tables(quick=a.quick, ticks=a.ticks, repeats=a.repeats, soak_ticks=a.soak))


if __name__ == "__main__":
    main()
