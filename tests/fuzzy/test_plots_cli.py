"""Pictures and the ``fuzzy show`` subcommand."""

from __future__ import annotations

import argparse
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import pytest  # noqa: E402

from fuzzyrl.cli.fuzzy import add_parser, run  # noqa: E402
from fuzzyrl.errors import ConfigError  # noqa: E402
from fuzzyrl.fuzzy import load_builtin, write_fcl  # noqa: E402
from fuzzyrl.fuzzy.plots import plot_surface, plot_variable  # noqa: E402


def _parse(argv: list[str]) -> argparse.Namespace:
    p = argparse.ArgumentParser(prog="fuzzyrl")
    add_parser(p.add_subparsers(dest="command"))
    return p.parse_args(argv)


def test_plots_draw_every_term_and_the_surface() -> None:
    s = load_builtin("robot_goal_seeking")
    fig = plot_variable(s.variable("E_ang"))
    assert len(fig.axes[0].lines) == 5
    fig = plot_surface(s)
    z = fig.axes[0].collections[0]
    assert z is not None
    with pytest.raises(ConfigError, match="not an input"):
        plot_surface(s, x="nope")


def test_show_prints_rules_and_writes_pictures(tmp_path: Path,
                                               capsys: pytest.CaptureFixture[str]) -> None:
    f = tmp_path / "goal.fcl"
    f.write_text(write_fcl(load_builtin("robot_goal_seeking")))
    args = _parse(["fuzzy", "show", str(f), "--out", str(tmp_path / "pics")])
    assert args.func(args) == 0
    out = capsys.readouterr().out
    assert "IF E_pos IS Small AND E_ang IS NB THEN steering IS NB" in out
    pics = sorted(p.name for p in (tmp_path / "pics").iterdir())
    assert pics == ["robot_goal_seeking_E_ang.png", "robot_goal_seeking_E_pos.png",
                    "robot_goal_seeking_steering.png", "robot_goal_seeking_surface_steering.png"]
    assert all((tmp_path / "pics" / p).stat().st_size > 1000 for p in pics)


def test_show_reports_bad_files(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    f = tmp_path / "bad.fcl"
    f.write_text("FUNCTION_BLOCK x\nVAR_INPUT\n  a REAL;\nEND_VAR\n")
    assert run(_parse(["fuzzy", "show", str(f), "--out", str(tmp_path)])) == 2
    assert f"{f}:3:5:" in capsys.readouterr().err


def test_show_replaces_a_planted_link_and_never_writes_through_it(tmp_path: Path) -> None:
    # before: savefig(path) followed a symbolic link planted at the picture's name and
    # overwrote its target
    f = tmp_path / "goal.fcl"
    f.write_text(write_fcl(load_builtin("robot_goal_seeking")))
    pics = tmp_path / "pics"
    pics.mkdir()
    victim = tmp_path / "victim.txt"
    victim.write_text("keep me")
    (pics / "robot_goal_seeking_E_ang.png").symlink_to(victim)
    args = _parse(["fuzzy", "show", str(f), "--out", str(pics)])
    assert args.func(args) == 0
    assert victim.read_text() == "keep me"
    picture = pics / "robot_goal_seeking_E_ang.png"
    assert not picture.is_symlink() and picture.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
