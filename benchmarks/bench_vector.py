"""Vector env throughput: fuzzyrl's TabularVectorEnv vs Gymnasium's SyncVectorEnv, one run.

Both step B copies of fuzzyrl/CliffWorld-v0 (slippery) with the same seeded random actions
and give identical results (tests/envs/test_tabular_vector.py); reported in env steps/s
(B sub-env steps per vector step).

Run: python benchmarks/bench_vector.py [--envs 64] [--steps 2000]
"""

from __future__ import annotations

import argparse
import time

import gymnasium as gym
import numpy as np
from common import Table, print_tables

import fuzzyrl  # noqa: F401


def rate(vec: gym.vector.VectorEnv, steps: int) -> float:
    actions = np.random.default_rng(0).integers(0, 4, size=(steps, vec.num_envs))
    vec.reset(seed=0)
    start = time.perf_counter()
    for a in actions:
        vec.step(a)
    return steps * vec.num_envs / (time.perf_counter() - start)


def tables(quick: bool = False, envs: tuple[int, ...] = (64, 1024), steps: int = 2000) -> list[Table]:
    kw = {"is_slippery": True}
    out = Table("vector", "Vector env: B copies of a tabular world",
                ("B", "TabularVectorEnv (env steps/s)", "SyncVectorEnv (env steps/s)", "ratio"))
    for b in envs[:1] if quick else envs:
        n = steps // 10 if quick else steps
        native = rate(gym.make_vec("fuzzyrl/CliffWorld-v0", num_envs=b, **kw), n)
        sync = rate(gym.make_vec("fuzzyrl/CliffWorld-v0", num_envs=b, vectorization_mode="sync", **kw), n)
        out.add(str(b), native, sync, f"{native / sync:.1f}")
    return [out]


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--envs", type=int, default=64)
    p.add_argument("--steps", type=int, default=2000)
    args = p.parse_args()
    print_tables(tables(envs=(args.envs,), steps=args.steps))


if __name__ == "__main__":
    main()
