"""``fuzzyrl run/sweep CONFIG --set KEY=VALUE --seeds N --dry-run``: overrides typed by the
same checks as the file, errors naming the ``--set`` they came from, a dry run that prints the
resolved config and the estimate and writes nothing."""

from __future__ import annotations

import tomllib

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fuzzyrl.errors import ConfigError
from fuzzyrl.experiments.config import _toml_value, apply_overrides, load_config, parse_config

from .conftest import config_text, run_cli


def test_set_and_seeds_change_the_config(write_config):
    cfg = load_config(
        write_config(config_text()),
        overrides=["budget.steps=20000", "agent.alpha=0.1", "env.kwargs.max_episode_steps=50", "agent.name=sarsa"],
        seeds=3,
    )
    assert cfg.budget.steps == 20000 and cfg.agent.params["alpha"] == 0.1 and cfg.agent.name == "sarsa"
    assert cfg.env.kwargs == {"max_episode_steps": 50} and cfg.seeds == (0, 1, 2)


@pytest.mark.parametrize(
    "item,match",
    [
        ("budget.steps=-5", r"--set budget\.steps=-5: 'budget\.steps' = -5 is too small"),
        ("budget.steps=2e4", r"--set budget\.steps=2e4: 'budget\.steps' = 20000.0 is not an integer"),
        ("budget.stepz=5", r"--set budget\.stepz=5: key 'budget\.stepz' .*did you mean 'steps'"),
        ("agent.alpha=2", r"--set agent\.alpha=2: .*alpha"),
        ("env.kwargs.is_slippery=flase", r"--set env\.kwargs\.is_slippery=flase: .* is not a boolean"),
        ("budget.steps.x=1", r"--set budget\.steps\.x=1: 'budget\.steps' is not a table"),
        ("budget.steps", r"--set budget\.steps: expected KEY=VALUE"),
        ("agent.alpha=[1,", r"--set agent\.alpha=\[1,: .* is not a TOML value"),
    ],
)
def test_a_bad_override_is_one_error_naming_it(write_config, item, match):
    with pytest.raises(ConfigError, match=match):
        load_config(write_config(config_text()), overrides=[item])


def test_the_cli_takes_set_and_names_it_in_one_line(write_config, tmp_path):
    out = tmp_path / "runs"
    proc = run_cli("run", str(write_config(config_text())), "--out", str(out), "--set", "budget.steps=0")
    assert proc.returncode == 2 and len(proc.stderr.strip().splitlines()) == 1, proc.stderr
    assert "--set budget.steps=0" in proc.stderr
    assert not out.exists()


@pytest.mark.parametrize("command", ["run", "sweep"])
def test_dry_run_prints_the_resolved_config_and_writes_nothing(write_config, tmp_path, command):
    extra = '\n[sweep]\n"agent.alpha" = [0.1, 0.5]\n' if command == "sweep" else ""
    path = write_config(config_text(extra=extra))
    out = tmp_path / "runs"
    proc = run_cli(command, str(path), "--out", str(out), "--dry-run", "--set", "budget.steps=3000", "--seeds", "3")
    assert proc.returncode == 0, proc.stderr
    assert not out.exists()
    printed = tomllib.loads(proc.stdout)  # comments and all: valid TOML
    assert printed["budget"]["steps"] == 3000 and printed["seeds"] == [0, 1, 2]
    assert "# estimate: " in proc.stdout and ("6 run(s)" if command == "sweep" else "3 run(s)") in proc.stdout
    # the printed file is the resolved config: read back, it is the same config
    again = parse_config(printed, source="printed", base_dir=path.parent)
    want = load_config(path, overrides=["budget.steps=3000"], seeds=3)
    assert again.to_dict() == want.to_dict()


def test_dry_run_refuses_what_a_run_refuses(write_config, tmp_path):
    proc = run_cli("run", str(write_config(config_text())), "--out", str(tmp_path / "r"), "--dry-run",
                   "--set", "budget.steps=2000000000")  # fmt: skip
    assert proc.returncode == 2 and "over the limit" in proc.stderr and not (tmp_path / "r").exists()


_SCALARS = st.one_of(st.booleans(), st.integers(-(2**63), 2**63 - 1), st.floats(allow_nan=False),
                     st.text(max_size=20))  # fmt: skip
_VALUES = st.recursive(_SCALARS, lambda kids: st.lists(kids, max_size=3)
                       | st.dictionaries(st.text(min_size=1, max_size=8), kids, max_size=3), max_leaves=8)  # fmt: skip


@settings(max_examples=300, deadline=None)
@given(_VALUES)
def test_a_value_written_as_toml_comes_back_from_set(value):
    """What --dry-run prints for a value, given to --set, is that value."""
    data: dict = {}
    apply_overrides(data, [f"agent.x={_toml_value(value)}"], "f")
    assert data == {"agent": {"x": value}}


@settings(max_examples=500, deadline=None)
@given(st.text(max_size=40), st.text(max_size=40))
def test_any_override_text_is_applied_or_one_config_error(key, text):
    data = tomllib.loads(config_text())
    try:
        apply_overrides(data, [f"{key}={text}"], "f")
    except ConfigError as exc:
        assert "\n" not in str(exc).strip() or "\n" in key + text
