"""Configs are typed: every mistake is one ConfigError line (exit 2), never a traceback or a
silently different run — missing schedule keys, a swept fuzzy reward without its file, deep
nesting, env arguments of the wrong type or name, repeated or colliding sweep points."""

from __future__ import annotations

import tomllib

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fuzzyrl.errors import ConfigError
from fuzzyrl.experiments.config import expand_sweep, load_config, parse_config, value_slug

from .conftest import config_text, run_cli


@pytest.mark.parametrize(
    "exploration,match",
    [
        ('{kind = "epsilon_greedy"}', "has no 'epsilon'"),
        ('{kind = "boltzmann"}', "has no 'temperature'"),
        ('{kind = "epsilon_greedy", epsilon = {kind = "linear", start = 1.0}}', "linear schedule"),
    ],
)
def test_a_missing_schedule_is_one_config_error(write_config, exploration, match):
    text = config_text(seeds="[0]").replace("exploration = 0.1", f"exploration = {exploration}")
    with pytest.raises(ConfigError, match=match):
        load_config(write_config(text))


def test_epsilon_greedy_takes_a_plain_number_too(write_config):
    exploration = 'exploration = {kind = "epsilon_greedy", epsilon = 0.2}'
    text = config_text(seeds="[0]").replace("exploration = 0.1", exploration)
    assert load_config(write_config(text)).agent.params["exploration"]["epsilon"] == 0.2


def test_a_swept_fuzzy_reward_without_its_file_is_one_config_error(write_config):
    text = config_text(seeds="[0]") + '\n[sweep]\n"reward.kind" = ["env", "fuzzy"]\n'
    with pytest.raises(ConfigError, match="reward.fcl' is missing"):
        load_config(write_config(text))


def test_the_cli_says_it_in_one_line_with_exit_2(write_config, tmp_path):
    text = config_text(seeds="[0]").replace("exploration = 0.1", 'exploration = {kind = "epsilon_greedy"}')
    proc = run_cli("run", str(write_config(text)), "--out", str(tmp_path / "runs"))
    assert proc.returncode == 2, proc.stderr
    assert len(proc.stderr.strip().splitlines()) == 1, proc.stderr
    assert "has no 'epsilon'" in proc.stderr and "Traceback" not in proc.stderr
    assert not (tmp_path / "runs").exists()


@pytest.mark.parametrize("depth", [17, 5000])
def test_deep_nesting_is_refused_in_one_line(write_config, depth):
    text = config_text(seeds="[0]").replace("[budget]", f"[budget]\nx = {'[' * depth}{']' * depth}", 1)
    with pytest.raises(ConfigError, match="nested deeper than the limit of 16"):
        load_config(write_config(text))


def test_nesting_within_the_limit_reaches_the_key_check(write_config):
    text = config_text(seeds="[0]").replace("[budget]", "[budget]\nx = [[[1]]]", 1)
    with pytest.raises(ConfigError, match="'budget.x'"):
        load_config(write_config(text))


FROZEN = """
name = "fl"
seeds = [0]
[env]
id = "FrozenLake-v1"
kwargs = {kwargs}
[agent]
name = "q_learning"
[budget]
steps = 100
"""


@pytest.mark.parametrize(
    "kwargs,match",
    [
        ('{is_slippery = "false"}', "'env.kwargs.is_slippery' = 'false' is not a boolean"),
        ("{is_slippery = 0}", "is not a boolean"),
        ('{map_name = 4}', "'env.kwargs.map_name' = 4 is not a string"),
        ('{max_episode_steps = "100"}', "max_episode_steps' = '100' is not an integer"),
        ("{max_episode_steps = 1.5}", "is not an integer"),
        ("{is_slipery = false}", "did you mean 'is_slippery'"),
        ("{success_rate = true}", "is not a number"),
    ],
)
def test_env_kwargs_are_checked_against_the_constructor(write_config, kwargs, match):
    with pytest.raises(ConfigError, match=match):
        load_config(write_config(FROZEN.replace("{kwargs}", kwargs)))


def test_well_typed_env_kwargs_build_the_world_they_say(write_config):
    cfg = load_config(write_config(FROZEN.replace("{kwargs}", '{is_slippery = false, map_name = "8x8"}')))
    from fuzzyrl.experiments.build import build_env

    env = build_env(cfg)
    assert env.unwrapped.observation_space.n == 64
    env.reset(seed=0)
    # not slippery: 'right' from the start always moves right
    _, _, _, _, info = env.step(2)
    assert env.unwrapped.s == 1 and info["prob"] == 1.0


@pytest.mark.parametrize("kwargs", ['{is_slippery = "false"}', '{random_restarts = "no"}'])
def test_fuzzyrl_worlds_boolean_arguments_too(write_config, kwargs):
    env = "fuzzyrl/CliffWorld-v0" if "slippery" in kwargs else "fuzzyrl/PooleGridWorld-v0"
    text = config_text(seeds="[0]").replace('id = "fuzzyrl/CliffWorld-v0"', f'id = "{env}"\nkwargs = {kwargs}')
    with pytest.raises(ConfigError, match="is not a boolean"):
        load_config(write_config(text))


def test_a_swept_env_argument_is_typed_too(write_config):
    text = FROZEN.replace("{kwargs}", "{}") + '[sweep]\n"env.kwargs.is_slippery" = [true, "false"]\n'
    with pytest.raises(ConfigError, match="is not a boolean"):
        load_config(write_config(text))


# ---------------------------------------------------------------------- sweep points
def test_repeated_sweep_values_are_refused(write_config):
    text = config_text(seeds="[0]") + '\n[sweep]\n"agent.alpha" = [0.1, 0.5, 0.1]\n'
    with pytest.raises(ConfigError, match="repeats 0.1"):
        load_config(write_config(text))


def test_values_that_clean_to_the_same_name_get_different_folders(write_config):
    fcl = write_config(
        "FUNCTION_BLOCK r\nVAR_INPUT\n x : REAL;\nEND_VAR\nVAR_OUTPUT\n reward : REAL;\nEND_VAR\n"
        "FUZZIFY x\n TERM lo := (0, 1) (47, 0);\n TERM hi := (0, 0) (47, 1);\nEND_FUZZIFY\n"
        "DEFUZZIFY reward\n RANGE := (-1 .. 1);\n TERM neg := (-1, 1) (0, 0);\n TERM pos := (0, 0) (1, 1);\n"
        " METHOD : COG;\n DEFAULT := 0;\nEND_DEFUZZIFY\n"
        "RULEBLOCK rules\n RULE 1 : IF x IS lo THEN reward IS neg;\n RULE 2 : IF x IS hi THEN reward IS pos;\n"
        "END_RULEBLOCK\nEND_FUNCTION_BLOCK\n",
        "r.fcl",
    )
    text = config_text(seeds="[0]") + (
        f'\n[reward]\nkind = "fuzzy"\nfcl = "{fcl.name}"\ninputs = {{x = "obs % 12"}}\n'
        '\n[sweep]\n"reward.inputs" = [{x = "obs % 12"}, {x = "obs / 12"}]\n'
    )
    variants = expand_sweep(load_config(write_config(text)))
    slugs = [v.variant_slug for v in variants]
    assert len(set(slugs)) == 2, slugs


@pytest.mark.parametrize("a,b", [(True, "True"), (1, "1"), ("a b", "a_b"), ("obs % 12", "obs / 12"), ([1], "[1]")])
def test_values_that_print_alike_get_different_names(a, b):
    assert value_slug(a) != value_slug(b)


@settings(max_examples=300, deadline=None)
@given(
    st.lists(
        st.one_of(st.booleans(), st.integers(), st.floats(allow_nan=False), st.text(max_size=60)),
        min_size=2, max_size=2, unique_by=lambda v: (type(v), v),
    )
)
def test_folder_names_are_injective(values):
    a, b = values
    if type(a) is type(b) and a == b:
        return
    assert value_slug(a) != value_slug(b)
    for v in values:
        assert "/" not in value_slug(v) and value_slug(v) not in ("", ".", "..") and len(value_slug(v)) < 64


def test_a_plain_sweep_keeps_its_readable_names(write_config):
    text = config_text(seeds="[0]") + '\n[sweep]\n"agent.alpha" = [0.1, 0.5]\n"agent.name" = ["sarsa"]\n'
    slugs = [v.variant_slug for v in expand_sweep(load_config(write_config(text)))]
    assert slugs == ["alpha=0.1,name=sarsa", "alpha=0.5,name=sarsa"]


def test_parse_config_refuses_deep_data_given_directly():
    data = tomllib.loads(config_text(seeds="[0]"))
    node: list = []
    data["budget"]["x"] = node
    for _ in range(3000):
        node.append([])
        node = node[0]
    with pytest.raises(ConfigError, match="nested deeper"):
        parse_config(data)


@pytest.mark.parametrize(
    "agent,value,match",
    [
        ("larc", 'bias = "false"', "'agent.bias' = 'false' is not a boolean"),
        ("dyna_q", 'plan_untried = "no"', "'agent.plan_untried' = 'no' is not a boolean"),
        ("dyna_q", "n_planning = 2.5", "'agent.n_planning' = 2.5 is not an integer"),
        ("q_learning", 'gamma = "0.9"', "'agent.gamma' = '0.9' is not a number"),
    ],
)
def test_agent_values_are_typed_by_the_constructor(write_config, agent, value, match):
    env = "fuzzyrl/AssociativeBandit-v0" if agent == "larc" else "fuzzyrl/BlockingMaze-v0"
    text = f'name = "a"\nseeds = [0]\n[env]\nid = "{env}"\n[agent]\nname = "{agent}"\n{value}\n[budget]\nsteps = 100\n'
    with pytest.raises(ConfigError, match=match):
        load_config(write_config(text))
