"""An env state from a checkpoint is untrusted input: every env's ``set_state`` checks it.

Before: a Simple Soccer state whose tick-start ``controlling`` player was 10⁸ made the
compiled match read outside its arrays (SIGSEGV, ``fuzzyrl run --resume`` died); 17 other
out-of-range soccer entries, a 4-element kick ball, negative kick counts, NaN robot poses
and wrong types were accepted silently.  The property tests mutate each env's saved state
(out-of-range integers, negative counts, wrong shapes, NaN/inf, wrong types, missing and
extra entries) and require: ``set_state`` refuses with a SaveFileError, or the env takes
the state and steps, resets and saves it again without error.
"""

from __future__ import annotations

import copy
import functools
import json
import math
import os
import subprocess
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any

import gymnasium
import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import fuzzyrl
from fuzzyrl.envs.bandits import AssociativeBandit, BernoulliBandit
from fuzzyrl.envs.grid.changing_maze import BlockingMaze, ShortcutMaze
from fuzzyrl.envs.kick.env import RoboCupKickEnv
from fuzzyrl.envs.perception import AliasingWorld
from fuzzyrl.envs.plant import SwitchingPlant
from fuzzyrl.envs.robot.goal_seeking import RobotGoalSeeking, RobotGoalSeekingDiscrete
from fuzzyrl.envs.robot.obstacle_avoidance import RobotObstacleAvoidance
from fuzzyrl.envs.robot.wall_following import RobotWallFollowing
from fuzzyrl.envs.soccer.env import SimpleSoccerEnv, make_handlers
from fuzzyrl.envs.soccer.game import SoccerGame
from fuzzyrl.errors import SaveFileError
from fuzzyrl.persistence import store
from fuzzyrl.persistence.checkpoint import env_state, restore_env_state

#: the worlds with their own set_state (a factory each)
WORLDS: dict[str, Callable[[], Any]] = {
    "soccer-compiled": lambda: SimpleSoccerEnv(engine="compiled"),
    "soccer-compiled-4": lambda: SimpleSoccerEnv(engine="compiled", actions=4, learners=[1, 3]),
    "soccer-python": lambda: SimpleSoccerEnv(engine="python"),
    "kick": lambda: RoboCupKickEnv(),
    "goal-seeking-discrete": lambda: RobotGoalSeekingDiscrete(),
    "goal-seeking": lambda: RobotGoalSeeking(scenario="obstacle_field"),
    "wall-following": lambda: RobotWallFollowing(),
    "obstacle-avoidance": lambda: RobotObstacleAvoidance(),
    "blocking-maze": lambda: BlockingMaze(change_step=5),
    "shortcut-maze": lambda: ShortcutMaze(change_step=5),
    "bernoulli-bandit": lambda: BernoulliBandit(probs=(0.2, 0.5, 0.9), switch_at=4, probs_after=(0.9, 0.5, 0.2)),
    "associative-bandit": lambda: AssociativeBandit(),
    "plant": lambda: SwitchingPlant(switching="random", switch_prob=0.3),
    "aliasing": lambda: AliasingWorld(),
}
#: the tabular worlds, restored through the checkpoint's generic path (s, lastaction)
TABULAR = ("fuzzyrl/CliffWorld-v0", "fuzzyrl/MazeWorld-v0", "fuzzyrl/PooleGridWorld-v0")
EXAMPLES = {"soccer-python": 40}


def _actions(env: Any, n: int, seed: int) -> list[Any]:
    space = env.action_space
    rng = np.random.default_rng(seed)
    if isinstance(space, gymnasium.spaces.Discrete):
        return [int(space.start + rng.integers(space.n)) for _ in range(n)]
    return [space.low + rng.random(space.shape) * (space.high - space.low) for _ in range(n)]


def _play(env: Any, n: int, seed: int) -> None:
    for a in _actions(env, n, seed):
        _, _, term, trunc, _ = env.step(a)
        if term or trunc:
            env.reset()


@functools.cache
def _saved(name: str) -> dict[str, Any]:
    """A state saved in the middle of an episode (through JSON, as a checkpoint holds it)."""
    env = WORLDS[name]()
    env.reset(seed=3)
    _play(env, 7, 0)
    return json.loads(json.dumps(store.jsonable(env.get_state())))


# ---------------------------------------------------------------------- mutations
HOSTILE = [-1, -2, 10**9, -(10**9), 2**63, 2**70, 0.5, -0.5, 1.5, math.nan, math.inf, -math.inf, 1e308, None, True,
           False, "x", "", [], {}, [0, 0, 0, 0], [[0]], {"a": 1}]  # fmt: skip


def _paths(obj: Any, at: tuple[Any, ...] = ()) -> list[tuple[Any, ...]]:
    """The paths of ``obj``'s entries (of a long list: the first two and the last)."""
    out = [at] if at else []
    if isinstance(obj, dict):
        for k, v in obj.items():
            out += _paths(v, (*at, k))
    elif isinstance(obj, list):
        idx = range(len(obj)) if len(obj) <= 4 else (0, 1, len(obj) - 1)
        for i in idx:
            out += _paths(obj[i], (*at, i))
    return out


def _parent(obj: Any, path: tuple[Any, ...]) -> Any:
    for k in path[:-1]:
        obj = obj[k]
    return obj


@st.composite
def mutated(draw: st.DrawFn, base: dict[str, Any]) -> dict[str, Any]:
    state = copy.deepcopy(base)
    for _ in range(draw(st.integers(1, 2))):
        paths = _paths(state)
        if not paths:
            break
        path = draw(st.sampled_from(paths))
        parent, key = _parent(state, path), path[-1]
        old = parent[key]
        kind = draw(st.sampled_from(["hostile", "nudge", "int", "delete", "extra", "grow"]))
        if kind == "hostile":
            parent[key] = copy.deepcopy(draw(st.sampled_from(HOSTILE)))  # never share (and grow) a HOSTILE value
        elif kind == "nudge" and isinstance(old, int | float) and not isinstance(old, bool):
            parent[key] = old + draw(st.sampled_from([-1, 1, -3, 3, 0.25, -100, 100]))
        elif kind == "int":
            parent[key] = draw(st.integers(-(2**70), 2**70))
        elif kind == "delete":
            del parent[key]
        elif kind == "extra":
            target = old if isinstance(old, dict) else parent
            if isinstance(target, dict):
                target["unexpected"] = 1
            else:
                target.append(copy.deepcopy(target[-1]) if target else 0)
        elif kind == "grow" and isinstance(old, list):
            old.append(copy.deepcopy(old[-1]) if old else 0)
        else:
            parent[key] = copy.deepcopy(draw(st.sampled_from(HOSTILE)))  # never share (and grow) a HOSTILE value
    return state


def _usable(env: Any) -> None:
    """The env steps, resets and saves again (no NaN in what it saves)."""
    _play(env, 3, 1)
    json.dumps(store.jsonable(env_state(env)), allow_nan=False)
    env.reset()
    _play(env, 2, 2)


@pytest.mark.parametrize("name", sorted(WORLDS))
def test_a_mutated_state_is_refused_or_usable(name: str) -> None:
    base = _saved(name)
    fresh = WORLDS[name]()
    fresh.reset(seed=1)
    fresh.set_state(copy.deepcopy(base))  # the unmutated state loads
    _usable(fresh)

    @settings(max_examples=EXAMPLES.get(name, 80), deadline=None, derandomize=True,
              suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])  # fmt: skip
    @given(state=mutated(base))
    def check(state: dict[str, Any]) -> None:
        env = WORLDS[name]()
        env.reset(seed=1)
        try:
            env.set_state(state)
        except SaveFileError as exc:
            assert str(exc).startswith(f"{type(env).__name__} state: ") and "\n" not in str(exc), exc
            return
        _usable(env)

    check()


@pytest.mark.parametrize("env_id", TABULAR)
def test_a_mutated_tabular_state_is_refused_or_usable(env_id: str) -> None:
    env = gymnasium.make(env_id)
    env.reset(seed=3)
    _play(env, 5, 0)
    base = json.loads(json.dumps(store.jsonable(env_state(env))))

    @settings(max_examples=60, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow])
    @given(state=mutated(base))
    def check(state: dict[str, Any]) -> None:
        other = gymnasium.make(env_id)
        try:
            restore_env_state(other, state)
        except SaveFileError:
            return
        _usable(other)

    check()


# ---------------------------------------------------------------------- named probes
def _tick_start_controlling(g: dict[str, Any]) -> None:
    g["tick_start"]["controlling"][0] = 10**8


SOCCER_PROBES = [
    (_tick_start_controlling, r"'game.tick_start.controlling\[0\]' = 100000000 is not -1 \(none\) or a player"),
    (lambda g: g["controlling"].__setitem__(1, 2), r"'game.controlling\[1\]' = 2 is not -1 \(none\) or a player of"),
    (lambda g: g["home"].__setitem__(3, 18), r"'game.home\[3\]' = 18 is outside \[0, 17\]"),
    (lambda g: g["state"].__setitem__(0, 3), r"'game.state\[0\]' = 3 is not a keeper's state"),
    (lambda g: g["state"].__setitem__(2, 12), r"'game.state\[2\]' = 12 is not a field player's state"),
    (lambda g: g["pending"][0].__setitem__(0, 6), r"player 6 is not a decision point"),
    (lambda g: g["pending"][0].__setitem__(3, 128), r"'game.pending\[0\]\[3\]' = 128 is outside \[0, 127\]"),
    (lambda g: g["queue"].append([12, 1, [0.0, 0.0]]), r"'game.queue\[0\]\[0\]' = 12 is outside \[0, 9\]"),
    (lambda g: g["queue"].append([1, 9, None]), r"'game.queue\[0\]\[1\]' = 9 is not a message code"),
    (lambda g: g["pos"][4].__setitem__(0, math.nan), r"'game.pos\[4\]\[0\]' = nan is not a finite number"),
    (lambda g: g["vel"].append([0.0, 0.0]), r"'game.vel' has 11 entries; expected shape \(10, 2\)"),
    (lambda g: g.__setitem__("kicks", [[-1] * 7, [0] * 7]), r"'game.kicks\[0\]\[0\]' = -1 is outside \[0, "),
    (lambda g: g.__setitem__("score", [0, 1.5]), r"'game.score\[1\]' is 1.5, not an integer"),
    (lambda g: g.__setitem__("game_on", 1), r"'game.game_on' is 1, not true or false"),
    (lambda g: g.__setitem__("last_kicker", 10), r"'game.last_kicker' = 10 is outside \[-1, 9\]"),
    (lambda g: g["heading"].__setitem__(0, [0.0, 0.0]), r"'game.heading\[0\]' = \[0.0, 0.0\] is not a unit vector"),
    (lambda g: g.__setitem__("team_state", [0, 3]), r"'game.team_state\[1\]' = 3 is not a team state"),
    (lambda g: g.__setitem__("answers", [200]), r"'game.answers\[0\]' = 200 is outside \[0, 127\]"),
    (lambda g: g.pop("tick_start"), r"'game.tick_start' \(the state it replays from\) is missing"),
    (lambda g: g.__setitem__("tick_count", g["tick_count"] + 5), r"is not the tick before"),
    (lambda g: g.__setitem__("goals", 3), r"unknown entry 'goals'"),
]


@pytest.mark.parametrize("engine", ["compiled", "python"])
@pytest.mark.parametrize(("edit", "match"), SOCCER_PROBES)
def test_each_soccer_probe_names_the_entry(engine: str, edit: Callable[[dict[str, Any]], Any], match: str) -> None:
    state = copy.deepcopy(_saved("soccer-compiled"))
    edit(state["game"])
    env = SimpleSoccerEnv(engine=engine)
    env.reset(seed=1)
    with pytest.raises(SaveFileError, match=match):
        env.set_state(state)


def test_the_matches_check_their_own_states_too() -> None:
    """``SoccerGame.set_state`` (public) checks what it gets."""
    env = SimpleSoccerEnv(engine="compiled")
    handlers = make_handlers(env.learners, None, 0)
    game = copy.deepcopy(_saved("soccer-compiled")["game"])
    _tick_start_controlling(game)
    for cls in (SoccerGame,):
        match = cls(np.random.default_rng(0), None, handlers)
        with pytest.raises(SaveFileError, match=rf"{cls.__name__} state: 'tick_start.controlling\[0\]'"):
            match.set_state(game)


@pytest.mark.parametrize(
    ("name", "edit", "match"),
    [
        ("kick", lambda s: s.__setitem__("ball_pos", [0.5, 0.0, 0.0, 0.0]), r"'ball_pos' has 4 entries"),
        ("kick", lambda s: s.__setitem__("kicks", -1), r"'kicks' = -1 is outside \[0, "),
        ("kick", lambda s: s.__setitem__("kicks", "2"), r"'kicks' is '2', not an integer"),
        ("kick", lambda s: s.__setitem__("done", "no"), r"'done' is 'no', not true or false"),
        ("kick", lambda s: s["info"].pop("ball_speed"), r"'info.ball_speed' is missing"),
        ("kick", lambda s: s.__setitem__("ball_pos", [3.0, 0.0]), r"outside the kickable area"),
        ("goal-seeking", lambda s: s["pose"].__setitem__(0, math.nan), r"'pose\[0\]' = nan is not a finite"),
        ("goal-seeking", lambda s: s.__setitem__("pose", [3.0, 3.5, 0.0]), r"overlaps an obstacle"),
        ("wall-following", lambda s: s.__setitem__("steps", -3), r"'steps' = -3 is outside"),
        ("wall-following", lambda s: s.__setitem__("distances", [1.0, 1.0]), r"'distances' has 2 entries"),
        ("blocking-maze", lambda s: s.__setitem__("s", 30), r"'s' = 30 is a wall in layout 1"),
        ("blocking-maze", lambda s: s.__setitem__("total_steps", 2), r"'layout' = 1 comes at step 5"),
        ("blocking-maze", lambda s: s.__setitem__("lastaction", 4), r"'lastaction' = 4 is outside \[0, 3\]"),
        ("bernoulli-bandit", lambda s: s.__setitem__("pulls", 99), r"'counts' add up to 7 pulls, 'pulls' = 99"),
        ("bernoulli-bandit", lambda s: s.__setitem__("counts", [1, 2]), r"'counts' has 2 entries; expected 3"),
        ("associative-bandit", lambda s: s.__setitem__("s", 4), r"'s' = 4 is outside \[0, 3\]"),
        ("plant", lambda s: s.__setitem__("y", math.inf), r"'y' = inf is not a finite number in \[0.0, 10.0\]"),
        ("plant", lambda s: s.__setitem__("behaviour", True), r"'behaviour' is True, not an integer"),
        ("aliasing", lambda s: s.__setitem__("agent", [1.7, 0]), r"'agent\[0\]' is 1.7, not an integer"),
        ("aliasing", lambda s: s.__setitem__("objects", [[0, 0], [0, 0]]), r"share a cell"),
    ],
)
def test_each_probe_names_the_entry(name: str, edit: Callable[[dict[str, Any]], Any], match: str) -> None:
    state = copy.deepcopy(_saved(name))
    edit(state)
    env = WORLDS[name]()
    env.reset(seed=1)
    before = json.dumps(store.jsonable(env.get_state()))
    with pytest.raises(SaveFileError, match=match):
        env.set_state(state)
    assert json.dumps(store.jsonable(env.get_state())) == before  # nothing half-restored


# ---------------------------------------------------------------------- the CLI
SOCCER_RUN = """
name = "s"
seeds = [0]

[env]
id = "fuzzyrl/SimpleSoccer-v0"

[agent]
name = "q_learning"
alpha = 0.5
gamma = 0.9
exploration = 0.1

[budget]
steps = 400
checkpoint_every = 100

[eval]
every = 0
episodes = 1
max_steps = 10
"""


class _Crash(Exception):
    pass


def test_a_tampered_soccer_checkpoint_is_one_line_and_exit_2(tmp_path: Path) -> None:
    """Before: ``fuzzyrl run --resume`` on a checkpoint whose soccer state held the player
    10⁸ died with SIGSEGV (exit −11)."""
    from fuzzyrl.experiments.config import load_config
    from fuzzyrl.experiments.runner import RunTask, run_task

    path = tmp_path / "soccer.toml"
    path.write_text(SOCCER_RUN, encoding="utf-8")
    cfg = load_config(path)
    out = tmp_path / "out"
    done = {"steps": 0}

    def crash(run_id: str, steps: int) -> None:
        done["steps"] += steps
        if done["steps"] >= 300:
            raise _Crash

    with pytest.raises(_Crash):
        run_task(RunTask(cfg, 0, str(out / "s" / "seed-0"), "s/seed-0", quiet=True), crash)
    checkpoints = sorted((out / "s" / "seed-0" / "checkpoints").glob("ckpt-*"))
    assert checkpoints
    for ck in checkpoints:
        state = json.loads((ck / "state.json").read_text())
        game = state["env"]["custom"]["game"]
        game["controlling"][0] = game["tick_start"]["controlling"][0] = 10**8
        (ck / "state.json").write_text(json.dumps(state))
    env = {**os.environ, "PYTHONPATH": str(Path(fuzzyrl.__file__).resolve().parents[1])}
    cmd = [sys.executable, "-m", "fuzzyrl.cli.experiments", "run", str(path), "--out", str(out), "--resume", "--quiet"]
    proc = subprocess.run(cmd, capture_output=True, text=True, env=env, timeout=600)
    err = proc.stderr.strip()
    assert proc.returncode == 2, f"exit {proc.returncode}: {err[-800:]}"
    assert len(err.splitlines()) == 1, err
    assert "no checkpoint can be used" in err and "'game.controlling[0]' = 100000000" in err, err
