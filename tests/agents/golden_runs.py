"""Short seeded runs whose numbers are pinned in ``golden_runs.npz`` (golden trajectories).

Each run returns a dict of arrays; ``python tests/agents/golden_runs.py`` writes them all to
the ``.npz`` beside this file.  The file was written from the code before Dyna's per-step path
and the automata's update became calls of the compiled functions, so the tests that compare
against it check that one implementation gives the numbers the two gave before, bit for bit.
"""

from __future__ import annotations

import sys
from collections.abc import Callable
from pathlib import Path

import gymnasium as gym
import numpy as np

import fuzzyrl  # noqa: F401
from fuzzyrl.agents import Boltzmann, DynaQ, DynaQPlus, EpsilonGreedy, Linear, LinearRewardInaction, LinearRewardPenalty
from fuzzyrl.envs.bandits import BernoulliBandit

GOLDEN = Path(__file__).with_name("golden_runs.npz")

_DYNA_ARRAYS = ("q_table", "visits", "model_next", "model_reward", "model_terminal", "last_tried", "planning_pairs",
                "model_counters")  # fmt: skip

DYNA_CASES = [
    (DynaQ, "fuzzyrl/BlockingMaze-v0", {"change_step": 400}, EpsilonGreedy(0.1), 1.0),
    (DynaQPlus, "fuzzyrl/BlockingMaze-v0", {"change_step": 400}, EpsilonGreedy(0.1), 1.0),
    (DynaQPlus, "fuzzyrl/ShortcutMaze-v0", {"change_step": 700}, Boltzmann(0.05), 0.5),
    (DynaQ, "fuzzyrl/BlockingMaze-v0", {"change_step": 400}, Boltzmann(0.01), 1.0),
    (DynaQ, "fuzzyrl/MazeWorld-v0", {"map": "dyna", "goal_mode": "terminate"}, Boltzmann(Linear(1.0, 0.01, 1500)), 0.1),
    (DynaQ, "fuzzyrl/ShortcutMaze-v0", {"change_step": 700}, EpsilonGreedy(Linear(1.0, 0.05, 1500)), "1/n"),
    (DynaQPlus, "fuzzyrl/CliffWorld-v0", {"is_slippery": True, "max_episode_steps": 60}, EpsilonGreedy(0.2), 0.5),
]


def _dyna_out(agent: DynaQ) -> dict[str, np.ndarray]:
    out = {name: np.array(getattr(agent, name)) for name in _DYNA_ARRAYS}
    out["episode_returns"] = np.array(agent.episode_returns, dtype=np.float64)
    out["episode_lengths"] = np.array(agent.episode_lengths, dtype=np.int64)
    out["next_draw"] = np.array([agent.rng.random()])
    return out


def dyna_learn(i: int, fast_path: bool) -> dict[str, np.ndarray]:
    """``DYNA_CASES[i]`` for 2000 steps, 6 planning updates per step (κ = 10⁻³ for Dyna-Q+)."""
    cls, env_id, env_kw, expl, alpha = DYNA_CASES[i]
    agent = cls(gym.make(env_id, **env_kw), alpha=alpha, exploration=expl, n_planning=6, kappa=1e-3, seed=9)
    return _dyna_out(agent.learn(2000, fast_path=fast_path))


def dyna_frozen_lake() -> dict[str, np.ndarray]:
    """Dyna-Q+ on Gymnasium's slippery FrozenLake (not a built-in world: the per-step path)."""
    agent = DynaQPlus(gym.make("FrozenLake-v1"), alpha=0.3, gamma=0.95, exploration=0.2, n_planning=5,
                      kappa=1e-2, seed=3)  # fmt: skip
    return _dyna_out(agent.learn(1500))


def dyna_update() -> dict[str, np.ndarray]:
    """Dyna-Q+ driven through ``update()`` by a fixed random transition sequence, 1/n step size;
    the TD errors ``update`` returns too."""
    agent = DynaQPlus(None, n_states=6, n_actions=3, alpha="1/n", gamma=0.9, n_planning=4, kappa=0.05, seed=11)
    script = np.random.default_rng(123)
    tds = []
    for _ in range(300):
        s, a, s2 = (int(x) for x in script.integers(0, (6, 3, 6)))
        r, term = float(script.normal()), bool(script.random() < 0.1)
        tds.append(agent.update(s, a, r, s2, term))
    out = _dyna_out(agent)
    out["td"] = np.array(tds)
    return out


AUTOMATA_ARMS = (0.5, 0.4, 0.3, 0.6, 0.2, 0.8)
AUTOMATA_PARAMS = [(0.05, 0.05), (0.1, 0.0), (0.2, 0.02)]


def automaton_learn(i: int) -> dict[str, np.ndarray]:
    """L_RP (L_RI when ``b = 0``) with ``AUTOMATA_PARAMS[i]``, 400 pulls per seed 0, 1, 7:
    the probability vectors, actions and rewards."""
    a, b = AUTOMATA_PARAMS[i]
    p: list[np.ndarray] = []
    acts: list[int] = []
    rews: list[float] = []
    for s in (0, 1, 7):
        agent = (LinearRewardInaction(BernoulliBandit(AUTOMATA_ARMS), a=a, seed=s) if b == 0.0
                 else LinearRewardPenalty(BernoulliBandit(AUTOMATA_ARMS), a=a, b=b, seed=s))  # fmt: skip
        seen: list[tuple[int, float]] = []
        agent.learn(400, callback=lambda info, seen=seen: seen.append((int(info["action"]), float(info["reward"]))))
        acts += [x[0] for x in seen]
        rews += [x[1] for x in seen]
        p.append(agent.p.copy())
    return {"p": np.array(p), "actions": np.array(acts).reshape(3, 400), "rewards": np.array(rews).reshape(3, 400)}


def automaton_update() -> dict[str, np.ndarray]:
    """L_RP driven through ``update()`` by a fixed sequence of actions and rewards (any reals)."""
    agent = LinearRewardPenalty(None, n_actions=4, a=0.15, b=0.07, seed=0)
    script = np.random.default_rng(5)
    p = []
    for _ in range(200):
        agent.update(0, int(script.integers(4)), float(script.normal()))
        p.append(agent.p.copy())
    return {"p": np.array(p)}


RUNS: dict[str, Callable[[], dict[str, np.ndarray]]] = {
    **{f"dyna_learn_{i}": (lambda i=i: dyna_learn(i, fast_path=False)) for i in range(len(DYNA_CASES))},
    "dyna_frozen_lake": dyna_frozen_lake,
    "dyna_update": dyna_update,
    **{f"automaton_learn_{i}": (lambda i=i: automaton_learn(i)) for i in range(len(AUTOMATA_PARAMS))},
    "automaton_update": automaton_update,
}


def load(name: str) -> dict[str, np.ndarray]:
    """The pinned arrays of run ``name``."""
    prefix = name + "/"
    with np.load(GOLDEN) as data:
        return {k[len(prefix) :]: data[k] for k in data.files if k.startswith(prefix)}


def assert_golden(name: str, got: dict[str, np.ndarray]) -> None:
    """``got`` equals the pinned arrays of ``name``, bit for bit (every pinned array is there)."""
    want = load(name)
    assert want, f"no golden arrays for {name}"
    for key, ref in want.items():
        assert key in got, f"{name}: {key} missing"
        np.testing.assert_array_equal(got[key], ref, err_msg=f"{name}/{key}", strict=True)


if __name__ == "__main__":
    names = sys.argv[1:] or list(RUNS)
    old = dict(np.load(GOLDEN)) if GOLDEN.exists() else {}
    for name in names:
        old = {k: v for k, v in old.items() if not k.startswith(name + "/")}
        old.update({f"{name}/{k}": v for k, v in RUNS[name]().items()})
        print(name)
    np.savez_compressed(GOLDEN, **old)
