"""Experiment files: valid ones resolve, bad ones give one clear line and exit code 2."""

from __future__ import annotations

from pathlib import Path

import pytest

from fuzzyrl.cli.experiments import main
from fuzzyrl.errors import ConfigError
from fuzzyrl.experiments.config import BudgetSpec, PlotSpec, RewardSpec, expand_sweep, load_config, parse_config

from .conftest import config_text, files_under, run_cli

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


def test_valid_config_resolves_defaults(write_config):
    cfg = load_config(write_config(config_text()))
    assert cfg.name == "t" and cfg.seeds == (0, 1)
    assert cfg.budget == BudgetSpec(steps=4000, episodes=None, checkpoint_every=1000, fast_path="auto")
    assert cfg.reward == RewardSpec(kind="env") and cfg.reward.to_dict() == {"kind": "env"}
    assert cfg.metrics.record == ("mean_return_last_k", "mean_length_last_k", "eval_return")
    assert cfg.plot == PlotSpec(x="timesteps", y="mean_return_last_k", smooth=1)
    assert cfg.agent.kwargs() == {"alpha": 0.5, "gamma": 1.0, "exploration": 0.1}


@pytest.mark.parametrize("path", sorted(EXAMPLES.glob("*.toml")), ids=lambda p: p.name)
def test_example_files_are_valid(path):
    cfg = load_config(path)
    assert expand_sweep(cfg)


def test_seed_table_and_sweep_grid(write_config):
    extra = '\n[sweep]\n"agent.alpha" = [0.1, 0.5]\n"agent.gamma" = [0.9, 1.0, 0.5]\n'
    cfg = load_config(write_config(config_text(seeds="{start = 3, count = 4}", extra=extra)))
    assert cfg.seeds == (3, 4, 5, 6)
    points = expand_sweep(cfg)
    assert len(points) == 6
    assert {(p.agent.params["alpha"], p.agent.params["gamma"]) for p in points} == {
        (a, g) for a in (0.1, 0.5) for g in (0.9, 1.0, 0.5)
    }
    assert points[0].variant_slug == "alpha=0.1,gamma=0.9"


BAD = {
    "typo in a key": (
        config_text().replace("gamma = 1.0", "gamam = 1.0"),
        ["agent.gamam", "did you mean 'gamma'"],
    ),
    "typo in a table": (
        config_text().replace("[eval]", "[evaluation]"),
        ["evaluation", "allowed keys"],
    ),
    "empty seed list": (config_text(seeds="[]"), ["'seeds' = []", "at least one"]),
    "negative seed": (config_text(seeds="[0, -1]"), ["seeds[1]", "-1"]),
    "budget of 0": (config_text(steps=0), ["budget.steps", "= 0", "≥ 1"]),
    "no budget": (config_text().replace("steps = 4000\n", ""), ["needs 'steps' or 'episodes'"]),
    "unknown agent": (
        config_text(agent="q_lerning"),
        ["agent.name", "q_lerning", "did you mean 'q_learning'"],
    ),
    "alpha out of range": (
        config_text().replace("alpha = 0.5", "alpha = 2.0"),
        ["[agent]", "alpha"],
    ),
    "unknown env": (config_text().replace("CliffWorld-v0", "Clif-v0"), ["env.id", "Clif-v0"]),
    "missing FCL file": (
        config_text() + '\n[reward]\nkind = "fuzzy"\nfcl = "nope.fcl"\ninputs = {x = 0}\n',
        ["reward.fcl", "nope.fcl", "no such FCL file"],
    ),
    "bad expression": (
        config_text()
        + '\n[reward]\nkind = "fuzzy"\nfcl = "exp.toml"\ninputs = {x = "__import__(1)"}\n',
        ["reward.inputs.x", "__import__"],
    ),
    "bad sweep value": (
        config_text() + '\n[sweep]\n"agent.alpha" = [0.5, 7.0]\n',
        ["sweep point", "alpha"],
    ),
    "bad sweep key": (config_text() + "\n[sweep]\nalpha = [0.5]\n", ["sweep key 'alpha'"]),
    "not TOML": ("name = ", ["not valid TOML"]),
    "tabular learner, continuous world": (
        config_text().replace("CliffWorld-v0", "RobotGoalSeeking-v0"),
        ["[agent] name = 'q_learning'", "RobotGoalSeeking-v0", "Box(", "is not finite", "accepts finite observations"],
    ),
    "automaton, Box actions": (
        config_text(agent="l_rp").replace("CliffWorld-v0", "RobotWallFollowing-v0").replace(
            "alpha = 0.5\ngamma = 1.0\nexploration = 0.1\n", ""),
        ["'l_rp'", "action space Box(", "l_rp accepts Discrete actions"],
    ),
    "fuzzy Q-learning, a grid world": (
        config_text(agent="fuzzy_q_learning"),
        ["'fuzzy_q_learning'", "CliffWorld-v0", "Discrete(48) is not a Box", "accepts Box observations"],
    ),
    "a sweep point's world": (
        config_text() + '\n[sweep]\n"env.id" = ["fuzzyrl/CliffWorld-v0", "fuzzyrl/RobotWallFollowing-v0"]\n',
        ["sweep point", "RobotWallFollowing-v0", "is not finite"],
    ),
    "missing rule base file": (
        config_text(agent="fuzzy_q_learning").replace("CliffWorld-v0", "RobotWallFollowing-v0").replace(
            "alpha = 0.5", 'system = "mine.fcl"'),
        ["agent.system", "mine.fcl", "no such FCL file"],
    ),
}


@pytest.mark.parametrize("case", sorted(BAD))
def test_bad_configs_fail_with_one_clear_line_and_exit_2(case, write_config, tmp_path, capsys):
    text, needles = BAD[case]
    path = write_config(text)
    with pytest.raises(ConfigError) as info:
        load_config(path)
    message = str(info.value)
    assert "\n" not in message
    for needle in needles:
        assert needle in message, message
    out = tmp_path / "out"
    assert main(["run", str(path), "--out", str(out), "--quiet"]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and err.startswith("fuzzyrl run: error:")
    assert not out.exists() or not files_under(out)


def test_missing_file_and_subprocess_exit_code(tmp_path):
    proc = run_cli("run", str(tmp_path / "absent.toml"), "--out", str(tmp_path / "out"))
    assert proc.returncode == 2
    assert proc.stderr.strip().count("\n") == 0 and "no such experiment file" in proc.stderr
    assert not (tmp_path / "out").exists()


def test_unreachable_ray_address_is_one_line_exit_2(write_config, tmp_path, capsys):
    pytest.importorskip("ray", reason="ray is not installed (optional extra fuzzyrl[ray])")
    import ray

    if ray.is_initialized():
        pytest.skip("a Ray instance is already initialized in this process")
    path = write_config(config_text())
    out = tmp_path / "out"
    code = main(
        ["run", str(path), "--executor", "ray", "--address", "ray://127.0.0.1:1", "--out", str(out)]
    )
    assert code == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "cannot reach the Ray cluster at ray://127.0.0.1:1" in err
    assert not out.exists() or not files_under(out)


def test_run_refuses_a_sweep_file_and_an_existing_run(write_config, tmp_path, capsys):
    sweep = write_config(config_text() + '\n[sweep]\n"agent.alpha" = [0.5]\n', "sweep.toml")
    assert main(["run", str(sweep), "--out", str(tmp_path / "o"), "--quiet"]) == 2
    assert "fuzzyrl sweep" in capsys.readouterr().err
    path = write_config(config_text(steps=500, every=500, seeds="[0]"))
    assert main(["run", str(path), "--out", str(tmp_path / "o"), "--quiet"]) == 0
    assert main(["run", str(path), "--out", str(tmp_path / "o"), "--quiet"]) == 2
    assert "--resume" in capsys.readouterr().err
    changed = write_config(config_text(steps=600, every=500, seeds="[0]"))
    assert main(["run", str(changed), "--out", str(tmp_path / "o"), "--quiet", "--resume"]) == 2
    assert "budget.steps" in capsys.readouterr().err
    assert main(["run", str(changed), "--out", str(tmp_path / "o"), "--quiet", "--force"]) == 0


def test_parse_config_names_the_source():
    with pytest.raises(ConfigError, match=r"^my\.toml: the key 'name' is missing"):
        parse_config({}, source="my.toml")


def test_help_for_every_command(capsys):
    for cmd in ("run", "sweep", "results"):
        with pytest.raises(SystemExit) as info:
            main([cmd, "--help"])
        assert info.value.code == 0
        assert "usage:" in capsys.readouterr().out
