"""Any Gymnasium env from a config: checkpoints between episodes (kill -9 / resume give the
uninterrupted run's bytes), ``checkpoint_every = 0``, the discretising wrappers from TOML."""

from __future__ import annotations

import json
import random
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.envs.classic_control import CartPoleEnv
from gymnasium.utils.env_checker import check_env
from hypothesis import given, settings
from hypothesis import strategies as st

from fuzzyrl.envs.wrappers import DiscretizeObservation, FuzzyPartitionObservation
from fuzzyrl.errors import ConfigError
from fuzzyrl.experiments.config import parse_config
from fuzzyrl.experiments.runner import RunTask, run_task

from .conftest import run_cli
from .test_kill import _assert_nothing_half_written, _kill_when, _start
from .test_runner import run_outputs

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
LOW = [-2.4, -3.0, -0.21, -3.5]
HIGH = [2.4, 3.0, 0.21, 3.5]

CARTPOLE = """
name = "t"
seeds = [0]

[env]
id = "CartPole-v1"

[[env.wrappers]]
kind = "discretize"
bins = [3, 3, 6, 6]
low = [-2.4, -3.0, -0.21, -3.5]
high = [2.4, 3.0, 0.21, 3.5]

[agent]
name = "q_learning"
alpha = 0.1
gamma = 0.99
exploration = 0.1

[reward]
kind = "fuzzy"
fcl = "{fcl}"
inputs = {{angle = "obs[2]"}}
mode = "add"
weight = 0.5

[budget]
steps = {steps}
checkpoint_every = {every}

[eval]
every = 4000
episodes = 2
max_steps = 100
"""

MOUNTAINCAR = """
name = "mc"
seeds = [3]

[env]
id = "MountainCarContinuous-v0"
kwargs = {{max_episode_steps = 150}}

[agent]
name = "fuzzy_q_learning"
system = "{fcl}"
exploration = 0.2

[budget]
steps = 1000
checkpoint_every = {every}

[eval]
every = 500
episodes = 1
max_steps = 50
"""


def _cartpole(steps: int, every: int) -> str:
    return CARTPOLE.format(fcl=EXAMPLES / "cartpole_upright.fcl", steps=steps, every=every)


def _mountaincar(every: int) -> dict:
    import tomllib

    return tomllib.loads(MOUNTAINCAR.format(fcl=EXAMPLES / "mountaincar_controller.fcl", every=every))


# --------------------------------------------------------------------------- checkpoints
def test_kill_9_then_resume_on_cartpole_is_byte_identical(write_config, tmp_path):
    """CartPole (no get_state()/set_state()) through the discretising wrapper, with a fuzzy
    reward: killed at random points (checkpoint writes included), resumed each time."""
    steps, every = 12000, 1000
    cfg = write_config(_cartpole(steps, every))
    ref = tmp_path / "ref"
    proc = run_cli("run", str(cfg), "--out", str(ref), "--quiet", timeout=300)
    assert proc.returncode == 0, proc.stderr
    out = tmp_path / "killed"
    rng = random.Random(20)
    targets = [0, *sorted(rng.sample(range(every, steps - 2 * every, every), 3))]
    kills = 0
    for i, target in enumerate(targets):
        p = _start(cfg, out, *(["--resume"] if i else []))
        jitter = rng.uniform(0.0, 0.05) if target else rng.uniform(0.1, 1.0)
        kills += _kill_when(p, out, target, jitter, deadline=120)
        _assert_nothing_half_written(out)
    final = _start(cfg, out, "--resume")
    assert final.wait(timeout=300) == 0
    assert kills == len(targets), f"only {kills} of {len(targets)} kills landed"
    assert run_outputs(out / "t" / "seed-0") == run_outputs(ref / "t" / "seed-0")
    assert json.loads((out / "t" / "summary.json").read_text()) == json.loads((ref / "t" / "summary.json").read_text())


class _Stop(Exception):
    pass


def test_stop_resume_fql_on_mountaincar_checkpoints_at_episode_ends(tmp_path):
    """FQL on MountainCarContinuous (Box observations read in order by the FCL inputs):
    every checkpoint lies at an episode's end, and a run stopped after its second checkpoint
    and resumed ends with the uninterrupted run's bytes."""
    data = _mountaincar(every=200)
    cfg = parse_config(data, "mc.toml", base_dir=tmp_path)
    ref = tmp_path / "ref"
    run_task(RunTask(cfg, 3, str(ref), "mc/seed=3", quiet=True))
    ends = np.cumsum(json.loads((ref / "episodes.json").read_text())["lengths"]).tolist()

    folder = tmp_path / "stopped"
    seen: list[int] = []

    def stop_after_two(run_id: str, steps: int) -> None:
        found = sorted(int(p.name.split("-")[1]) for p in (folder / "checkpoints").glob("ckpt-*"))
        seen.extend(t for t in found if t not in seen)
        if len(found) >= 2:
            raise _Stop

    task = RunTask(cfg, 3, str(folder), "mc/seed=3", quiet=True)
    with pytest.raises(_Stop):
        run_task(task, progress=stop_after_two)
    assert len(seen) >= 2 and all(t in ends for t in seen), (seen, ends)  # at episode ends
    task.resume = True
    run_task(task)
    assert run_outputs(folder) == run_outputs(ref)


def test_checkpoint_every_0_means_no_checkpoints(tmp_path):
    data = _mountaincar(every=0)
    cfg = parse_config(data, "mc.toml", base_dir=tmp_path)
    assert cfg.budget.checkpoint_every == 0
    folder = tmp_path / "run"
    made: list[bool] = []
    task = RunTask(cfg, 3, str(folder), "mc/seed=3", quiet=True)
    run_task(task, progress=lambda r, n: made.append((folder / "checkpoints").exists()
                                                     and any((folder / "checkpoints").glob("ckpt-*"))))
    assert made and not any(made)
    with_ck = parse_config(_mountaincar(every=200), "mc.toml", base_dir=tmp_path)
    other = tmp_path / "other"
    run_task(RunTask(with_ck, 3, str(other), "mc/seed=3", quiet=True))
    assert (folder / "episodes.json").read_bytes() == (other / "episodes.json").read_bytes()
    digest = [json.loads((f / "summary.json").read_text())["q_table_sha256"] for f in (folder, other)]
    assert digest[0] == digest[1]  # the same learning; the metric rows differ (one per checkpoint)


# --------------------------------------------------------------------------- the wrappers
def test_discretize_passes_check_env_and_bins_uniformly():
    env = DiscretizeObservation(gym.make("CartPole-v1"), [3, 3, 6, 6], LOW, HIGH)
    check_env(env, skip_render_check=True)
    assert env.observation_space == gym.spaces.Discrete(324)
    # the lowest corner, the highest corner (clipped), one cell in the middle
    assert env.observation(np.array([-2.4, -3.0, -0.21, -3.5])) == 0
    assert env.observation(np.array([9.0, 9.0, 9.0, 9.0])) == 323
    # x in bin 1 of 3, x_dot in bin 2 of 3, theta in bin 0 of 6, theta_dot in bin 5 of 6
    assert env.observation(np.array([0.0, 2.9, -0.2, 3.4])) == ((1 * 3 + 2) * 6 + 0) * 6 + 5


@settings(max_examples=200, deadline=None)
@given(
    st.lists(st.integers(1, 7), min_size=1, max_size=4).flatmap(
        lambda bins: st.tuples(
            st.just(bins),
            st.lists(st.floats(-10, 10, allow_nan=False), min_size=len(bins), max_size=len(bins)),
        )
    )
)
def test_discretize_matches_numpy_digitize(case):
    bins, x = case
    dim = len(bins)
    low, high = np.full(dim, -5.0), np.full(dim, 5.0)
    space = gym.spaces.Box(low, high, dtype=np.float64)
    base = _BoxEnv(space)
    env = DiscretizeObservation(base, bins)
    cells = [int(np.digitize(x[i], np.linspace(low[i], high[i], bins[i] + 1)[1:-1])) for i in range(dim)]
    edges = [np.linspace(low[i], high[i], bins[i] + 1) for i in range(dim)]
    if any(np.min(np.abs(edges[i] - x[i])) < 1e-9 for i in range(dim)):
        return  # on a bin edge: either neighbour is right within rounding
    assert env.observation(np.asarray(x)) == np.ravel_multi_index(cells, bins)
    assert 0 <= env.observation(np.asarray(x)) < env.observation_space.n


class _BoxEnv(gym.Env):
    def __init__(self, space: gym.spaces.Box) -> None:
        self.observation_space = space
        self.action_space = gym.spaces.Discrete(2)


def test_discretize_refuses_infinite_bounds_without_given_ones():
    with pytest.raises(ConfigError, match=r"infinite in dimension\(s\) 1, 3 .*give low = \[\.\.\.\] with 4 finite"):
        DiscretizeObservation(gym.make("CartPole-v1"), 6)


PARTITION = """
FUNCTION_BLOCK cartpole_partition
VAR_INPUT
    x : REAL; x_dot : REAL; theta : REAL; theta_dot : REAL;
END_VAR
VAR_OUTPUT
    y : REAL;
END_VAR
FUZZIFY x
    RANGE := (-2.4 .. 2.4);
    TERM left := (-2.4, 1) (0, 0);
    TERM right := (0, 0) (2.4, 1);
END_FUZZIFY
FUZZIFY x_dot
    RANGE := (-3 .. 3);
    TERM neg := (-3, 1) (0, 0);
    TERM zero := (-3, 0) (0, 1) (3, 0);
    TERM pos := (0, 0) (3, 1);
END_FUZZIFY
FUZZIFY theta
    RANGE := (-0.21 .. 0.21);
    TERM neg := (-0.21, 1) (0, 0);
    TERM zero := (-0.21, 0) (0, 1) (0.21, 0);
    TERM pos := (0, 0) (0.21, 1);
END_FUZZIFY
FUZZIFY theta_dot
    RANGE := (-3.5 .. 3.5);
    TERM neg := (-3.5, 1) (0, 0);
    TERM pos := (0, 0) (3.5, 1);
END_FUZZIFY
DEFUZZIFY y
    RANGE := (0 .. 1);
    TERM one := 1.0;
    METHOD : COGS;
    DEFAULT := 0;
END_DEFUZZIFY
RULEBLOCK r
    AND : MIN;
    RULE 1 : IF x IS left THEN y IS one;
END_RULEBLOCK
END_FUNCTION_BLOCK
"""


def test_fuzzy_partition_takes_the_most_activated_term(tmp_path):
    fcl = tmp_path / "partition.fcl"
    fcl.write_text(PARTITION)
    env = FuzzyPartitionObservation(gym.make("CartPole-v1"), str(fcl))
    check_env(env, skip_render_check=True)
    assert env.observation_space == gym.spaces.Discrete(2 * 3 * 3 * 2)
    # x = -1 → left (0.42 vs 0); x_dot = 2 → pos (0.67 vs zero 0.33); theta = 0.01 → zero;
    # theta_dot = 9 → clipped to 3.5 → pos
    assert env.cells(np.array([-1.0, 2.0, 0.01, 9.0])) == (0, 2, 1, 1)
    assert env.observation(np.array([-1.0, 2.0, 0.01, 9.0])) == ((0 * 3 + 2) * 3 + 1) * 2 + 1
    with pytest.raises(ConfigError, match="has 4 inputs .* 2 dimensions"):
        FuzzyPartitionObservation(gym.make("MountainCarContinuous-v0"), str(fcl))


def test_fuzzy_partition_from_toml_runs_tabular(tmp_path):
    (tmp_path / "partition.fcl").write_text(PARTITION)
    text = _cartpole(300, 100).replace(
        'kind = "discretize"\nbins = [3, 3, 6, 6]\nlow = [-2.4, -3.0, -0.21, -3.5]\nhigh = [2.4, 3.0, 0.21, 3.5]',
        'kind = "fuzzy_partition"\nfcl = "partition.fcl"',
    )
    import tomllib

    cfg = parse_config(tomllib.loads(text), "exp.toml", base_dir=tmp_path)
    fcl = str((tmp_path / "partition.fcl").resolve())
    assert cfg.env.to_dict()["wrappers"] == [{"kind": "fuzzy_partition", "fcl": fcl}]
    payload = run_task(RunTask(cfg, 0, str(tmp_path / "run"), "t/seed=0", quiet=True))
    assert payload["summary"]["timesteps"] == 300


@pytest.mark.parametrize(
    ("old", "new", "message"),
    [
        ("bins = [3, 3, 6, 6]", "bin = [3, 3, 6, 6]",
         r"key 'env\.wrappers\[0\]\.bin' = \[3, 3, 6, 6\] is not allowed; .*\(did you mean 'bins'\?\)"),
        ('kind = "discretize"', 'kind = "discretise"', r"'env\.wrappers\[0\]\.kind' = 'discretise' .*did you mean"),
        ("bins = [3, 3, 6, 6]", "bins = [3, 3, 6]", r"env\.wrappers\[0\] \(discretize\): .*bins = \[3, 3, 6\] must be"),
        ("low = [-2.4, -3.0, -0.21, -3.5]\n", "", r"infinite in dimension\(s\) 1, 3"),
    ],
)
def test_wrapper_mistakes_are_one_line_config_errors_exit_2(write_config, old, new, message):
    text = _cartpole(300, 100)
    assert old in text
    cfg = write_config(text.replace(old, new, 1))
    proc = run_cli("run", str(cfg), "--out", str(cfg.parent / "out"), "--quiet")
    assert proc.returncode == 2, proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and __import__("re").search(message, lines[0]), lines
    assert not (cfg.parent / "out").exists()


def test_tabular_learner_on_a_raw_box_is_refused_naming_the_wrapper_fix(write_config):
    text = _cartpole(300, 100)
    start = text.index("[[env.wrappers]]")
    cfg = write_config(text[:start] + text[text.index("[agent]"):])
    proc = run_cli("run", str(cfg), "--out", str(cfg.parent / "out"), "--quiet")
    assert proc.returncode == 2
    assert "is not finite" in proc.stderr and "discretize" in proc.stderr


# --------------------------------------------------------------------------- get_state / set_state
class SavableCartPole(CartPoleEnv):
    """The documented way to checkpoint an env at any step (docs/EXPERIMENTS.md)."""

    def get_state(self):
        return {"state": np.asarray(self.state).tolist(), "steps_beyond_terminated": self.steps_beyond_terminated}

    def set_state(self, state):
        self.state = np.asarray(state["state"], dtype=np.float64)
        self.steps_beyond_terminated = state["steps_beyond_terminated"]


def test_an_env_with_get_state_is_checkpointed_mid_episode_and_resumes_identically(tmp_path):
    import tomllib

    if "fuzzyrl-test/SavableCartPole-v0" not in gym.registry:
        gym.register("fuzzyrl-test/SavableCartPole-v0", entry_point=SavableCartPole, max_episode_steps=500)
    text = _cartpole(3000, 250).replace('id = "CartPole-v1"', 'id = "fuzzyrl-test/SavableCartPole-v0"')
    cfg = parse_config(tomllib.loads(text), "exp.toml", base_dir=tmp_path)
    ref = tmp_path / "ref"
    run_task(RunTask(cfg, 0, str(ref), "t/seed=0", quiet=True))
    folder = tmp_path / "stopped"
    seen: list[int] = []

    def stop(run_id: str, steps: int) -> None:
        seen.extend(int(p.name.split("-")[1]) for p in (folder / "checkpoints").glob("ckpt-*"))
        if len(set(seen)) >= 3:
            raise _Stop

    task = RunTask(cfg, 0, str(folder), "t/seed=0", quiet=True)
    with pytest.raises(_Stop):
        run_task(task, progress=stop)
    assert sorted(set(seen)) == [250, 500, 750]  # at every multiple: mid-episode
    task.resume = True
    run_task(task)
    assert run_outputs(folder) == run_outputs(ref)


@pytest.mark.parametrize(
    ("path", "value", "message"),
    [
        (("np_random_before_reset", "state", "state"), 12345, "does not give the generator state"),
        (("np_random_before_reset", "bit_generator"), "Mersenne", "bit generator 'Mersenne' is not one of"),
        (("seed",), "zero", "'env.episode_start.seed'"),
        ((), {"seed": None}, "has the entries"),
    ],
)
def test_a_tampered_episode_start_is_refused_and_the_previous_checkpoint_used(tmp_path, path, value, message):
    cfg = parse_config(_mountaincar(every=200), "mc.toml", base_dir=tmp_path)
    ref = tmp_path / "ref"
    run_task(RunTask(cfg, 3, str(ref), "mc/seed=3", quiet=True))
    folder = tmp_path / "stopped"

    def stop(run_id: str, steps: int) -> None:
        if len(list((folder / "checkpoints").glob("ckpt-*"))) >= 2:
            raise _Stop

    task = RunTask(cfg, 3, str(folder), "mc/seed=3", quiet=True)
    with pytest.raises(_Stop):
        run_task(task, progress=stop)
    newest = sorted((folder / "checkpoints").glob("ckpt-*"))[-1] / "state.json"
    doc = json.loads(newest.read_text())
    node = doc["env"]
    if path:
        for key in ["episode_start", *path[:-1]]:
            node = node[key]
        node[path[-1]] = value
    else:
        node["episode_start"] = value
    newest.write_text(json.dumps(doc))
    said: list[str] = []
    from fuzzyrl.experiments.build import build_agent, build_env
    from fuzzyrl.experiments.runner import _checkpoint_loader
    from fuzzyrl.persistence import checkpoint

    env = build_env(cfg)
    env.reset(seed=0)
    log = checkpoint.RunLog(folder)
    got = checkpoint.resume(folder, env, _checkpoint_loader(build_agent(cfg, env, 3), env, 3), log, said.append)
    assert got is not None and got.checkpoint.path.name != newest.parent.name
    assert len(said) == 1 and message in said[0] and "trying the previous one" in said[0], said
    task.resume = True
    run_task(task)
    assert run_outputs(folder) == run_outputs(ref)


_VALUES = st.one_of(
    st.integers(-3, 40), st.floats(allow_nan=True), st.text(max_size=5), st.booleans(),
    st.lists(st.one_of(st.integers(-2, 8), st.floats(-5, 5), st.text(max_size=2)), max_size=5),
)


@settings(max_examples=60, deadline=None)
@given(st.lists(st.dictionaries(st.sampled_from(["kind", "bins", "low", "high", "fcl", "bin"]), _VALUES, max_size=4)
                | st.fixed_dictionaries({"kind": st.sampled_from(["discretize", "fuzzy_partition"])},
                                        optional={"bins": _VALUES, "low": _VALUES, "high": _VALUES, "fcl": _VALUES}),
                max_size=2))
def test_any_wrappers_table_is_accepted_or_a_config_error(wrappers):
    import tomllib

    data = tomllib.loads(_cartpole(300, 100))
    data["env"]["wrappers"] = wrappers
    try:
        cfg = parse_config(data, "exp.toml", base_dir=EXAMPLES)
    except ConfigError as exc:
        assert "\n" not in str(exc) and str(exc).startswith("exp.toml")
    else:
        assert cfg.env.wrappers


def test_too_many_states_are_refused_before_a_table_is_allocated():
    with pytest.raises(ConfigError, match=r"40 × 40 × 40 × 40 = 2,560,000 states is over the limit of 1,000,000"):
        DiscretizeObservation(gym.make("CartPole-v1"), 40, LOW, HIGH)
