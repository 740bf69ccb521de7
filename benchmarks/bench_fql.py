"""Fuzzy Q-learning on the robot worlds, compiled vs per step; learning automata, one batch
call vs per-step runs.

Each run measures both paths side by side on the same learner set-up (the reproductions'
own), from a warm start (the kernels compiled), and checks that they gave the same numbers.
Run: ``PYTHONPATH=src python benchmarks/bench_fql.py [--quick]``.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path
from typing import Any

import gymnasium
import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

from common import Table, print_tables, ratio_range, verdict  # noqa: E402

import fuzzyrl  # noqa: E402, F401
from fuzzyrl.agents import LinearRewardPenalty  # noqa: E402
from fuzzyrl.agents.compiled.automata import automata_batch  # noqa: E402
from fuzzyrl.envs.bandits import BernoulliBandit  # noqa: E402
from fuzzyrl.reproductions import robot_fql_goal as goal  # noqa: E402
from fuzzyrl.reproductions import robot_obstacle_avoidance as avoid  # noqa: E402
from fuzzyrl.reproductions import robot_wall_following as wall  # noqa: E402

TASKS: dict[str, Any] = {
    "goal seeking (fql_paper set-up)": lambda: goal.make_learner("fql_paper", 1),
    "wall following (shapes in turn)": lambda: wall.controller(
        1, "random", gymnasium.wrappers.TimeLimit(wall.ShapeCycle(wall.SHAPES), wall.EPISODE_STEPS)),
    "obstacles + goal-seeking blend": lambda: avoid.learner(avoid.make_env("obstacle_field"), 1),
}
ARMS = (0.5, 0.4, 0.3, 0.6, 0.2, 0.8, 0.1, 0.55, 0.45, 0.7)


def _timed(fn: Any) -> float:
    t = time.perf_counter()
    fn()
    return time.perf_counter() - t


def tables(quick: bool = False) -> list[Table]:
    runs, slow_n, fast_n = (1, 300, 3000) if quick else (3, 2000, 40000)
    rates: dict[str, list[tuple[float, float]]] = {k: [] for k in TASKS}
    for _ in range(runs):
        for name, make in TASKS.items():
            a, b = make(), make()
            a.learn(slow_n, fast_path=True)
            b.learn(slow_n, fast_path=False)
            same = all(np.array_equal(x, y) for x, y in zip(a.q, b.q, strict=True))
            assert same and a.episode_returns == b.episode_returns, name
            slow = slow_n / _timed(lambda b=b: b.learn(slow_n, fast_path=False))
            fast = fast_n / _timed(lambda a=a: a.learn(fast_n, fast_path=True))
            rates[name].append((fast, slow))
    t = Table("fql", "Fuzzy Q-learning on the robot worlds: compiled vs per step",
              ("task", "compiled steps/s (best)", "per-step steps/s (best)", f"ratio, {runs} run(s)", "target",
               "verdict"))
    for name, rs in rates.items():
        ratios = [f / s for f, s in rs]
        t.add(name, max(f for f, _ in rs), max(s for _, s in rs), ratio_range(ratios), "≥ 50", verdict(ratios, 50))
    t.notes.append("Both paths give the same q-values and episode returns (checked in every run; "
                   "tests/agents/test_fql_compiled.py checks bit-identity on every robot world). Rows measured "
                   "one after the other in one process on the shared machine; the per-step figure is "
                   f"{slow_n} steps, the compiled one {fast_n}.")
    t.notes.append("")
    seeds, steps = (list(range(8)), 500) if quick else (list(range(32)), 2000)
    batch_r: list[float] = []
    for _ in range(runs):
        automata_batch(ARMS, seeds[:2], 10)  # compiled
        fast = len(seeds) * steps / _timed(lambda: automata_batch(ARMS, seeds, steps))
        per = [LinearRewardPenalty(BernoulliBandit(ARMS), seed=s) for s in seeds[:4]]
        slow = 4 * steps / _timed(lambda per=per: [p.learn(steps) for p in per])
        batch_r.append(fast / slow)
    check = automata_batch(ARMS, seeds[:2], steps)
    ref = LinearRewardPenalty(BernoulliBandit(ARMS), seed=seeds[1]).learn(steps)
    assert np.array_equal(check.p[1], ref.p)
    a = Table("automata_batch", "Learning automata (L_RP, 10 arms): one batch call vs per-step runs",
              ("what", f"ratio, {runs} run(s)"))
    a.add(f"automata_batch, {len(seeds)} seeds x {steps} pulls / per-step learn() (pulls per second)",
          ratio_range(batch_r))
    a.notes.append("The batch's runs equal the per-step runs seed by seed (checked; "
                   "tests/agents/test_automata_batch.py).")
    return [t, a]


def main() -> None:
    print_tables(tables(quick="--quick" in sys.argv))


if __name__ == "__main__":
    main()
