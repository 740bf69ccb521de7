"""The golden matches: short seeded matches whose trajectories were recorded from the engine
before it became one implementation (``fixtures/golden_trajectories.json``).  Run as a script
(``python tests/envs/soccer/golden_cases.py OUT.json``) it plays them and writes what it saw;
``test_golden.py`` (and the no-JIT subprocess there) compares a fresh run with the file."""

from __future__ import annotations

import hashlib
import json
import sys
from typing import Any

import numpy as np

from fuzzyrl.envs.soccer import decision as dp
from fuzzyrl.envs.soccer.params import SoccerParams

TICKS = 2_000
EVERY = 100
T128 = np.random.default_rng(8).integers(0, 128, 128)
T4 = np.random.default_rng(7).integers(0, 4, 128)


def cases() -> dict[str, tuple[SoccerParams, list[Any], int]]:
    """name -> (params, handlers, seed)."""
    ext = [None, "external", None, "external", None] + [None] * 5
    return {
        "book_fuzzyrl_random": (SoccerParams(), [dp.random_policy] * 5 + [None] * 5, 2),
        "book_thesis_random": (SoccerParams(act_semantics="thesis"), [dp.random_policy] * 5 + [None] * 5, 2),
        "first_fuzzyrl_scripted_eps": (SoccerParams.first_version(), [dp.scripted_with_exploration(0.2)] * 5
                                       + [dp.table_policy(T4, epsilon=0.1, actions=4)] * 5, 3),  # fmt: skip
        "first_thesis_table128": (SoccerParams.first_version(act_semantics="thesis"),
                                  [dp.table_policy(T128, epsilon=0.1)] * 5 + [None] * 5, 5),  # fmt: skip
        "book_fuzzyrl_external": (SoccerParams(), ext, 3),
        "book_thesis_external": (SoccerParams(act_semantics="thesis"), ext, 3),
    }


def play(make: Any, name: str, ticks: int = TICKS) -> dict[str, Any]:
    """Play case ``name`` with ``make(rng, params, handlers)`` (a match class): every
    ``EVERY`` ticks the positions, ball, score and a SHA-256 over every tick's state so far."""
    params, handlers, seed = cases()[name]
    g = make(np.random.default_rng(seed), params, handlers)
    answers = np.random.default_rng(0)
    h = hashlib.sha256()
    snaps: list[dict[str, Any]] = []
    for t in range(1, ticks + 1):
        g.run_until(1)
        while g.first_decision() is not None:
            g.decide(int(answers.integers(128)))
        for a in (g.pos, g.vel, g.heading, g.ball, g.ball_vel):
            h.update(np.ascontiguousarray(a, dtype=np.float64).tobytes())
        for a in (g.state, g.steer, g.score):
            h.update(np.asarray(a, dtype=np.int64).tobytes())
        if t % EVERY == 0:
            snaps.append({"tick": int(g.tick_count), "pos": g.pos.tolist(), "ball": g.ball.tolist(),
                          "score": [int(s) for s in g.score], "sha256": h.hexdigest()})  # fmt: skip
    return {"snapshots": snaps, "counts": g.counts(),
            "rng": int(g.rng.bit_generator.state["state"]["state"])}  # fmt: skip


def play_all(make: Any, ticks: int = TICKS) -> dict[str, Any]:
    return {name: play(make, name, ticks) for name in cases()}


if __name__ == "__main__":
    from fuzzyrl.envs.soccer.game import SoccerGame

    out = play_all(SoccerGame)
    with open(sys.argv[1], "w") as f:
        json.dump(out, f, indent=1)
