"""Every ```python block of README.md and docs/*.md runs as written: the blocks of one page in
order, in one namespace (as a reader follows the page), in a fresh temporary folder.  A block
meant as a fragment says so with ``<!-- not-run: reason -->`` on the line above it."""

from __future__ import annotations

import argparse
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PAGES = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
BLOCK = re.compile(r"(?:<!--\s*not-run:(?P<why>[^>]*)-->\s*\n)?```python\n(?P<code>.*?)```", re.S)


def blocks(page: Path) -> list[tuple[int, str, str | None]]:
    """``(line, code, reason it is not run)`` of every Python block of ``page``."""
    text = page.read_text(encoding="utf-8")
    return [(text.count("\n", 0, m.start("code")) + 1, m.group("code"), (m.group("why") or "").strip() or None)
            for m in BLOCK.finditer(text)]  # fmt: skip


def test_the_pages_have_python_blocks_and_few_are_skipped() -> None:
    found = [b for page in PAGES for b in blocks(page)]
    assert len(found) >= 10
    skipped = [b for b in found if b[2] is not None]
    assert len(skipped) <= 2, f"keep not-run blocks rare: {skipped}"


@pytest.mark.parametrize("page", [p for p in PAGES if blocks(p)], ids=lambda p: p.name)
def test_python_blocks_run(page: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(tmp_path)
    monkeypatch.setenv("MPLBACKEND", "Agg")
    namespace: dict[str, object] = {"__name__": f"docs_{page.stem}"}
    for line, code, skip in blocks(page):
        if skip is not None:
            continue
        try:
            exec(compile("\n" * (line - 1) + code, str(page), "exec"), namespace)
        except Exception as exc:  # name the page and the block's line
            raise AssertionError(f"{page.name}: the block at line {line} fails: {type(exc).__name__}: {exc}") from exc


def _parsers(parser: argparse.ArgumentParser) -> list[argparse.ArgumentParser]:
    found = [parser]
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for sub in action.choices.values():
                found += _parsers(sub)
    return found


def test_cli_help_is_plain_text(capsys: pytest.CaptureFixture[str]) -> None:
    """Before: ``fuzzyrl soccer --help`` printed ````fuzzyrl soccer replay|watch````, and
    ``fuzzyrl agents`` ````n_planning````."""
    from fuzzyrl.cli import build_parser, main

    for parser in _parsers(build_parser()):
        text = parser.format_help()
        assert "``" not in text and not re.search(r":(func|class|mod|meth):`", text), parser.prog
    assert main(["agents"]) == 0
    out = capsys.readouterr().out
    assert "``" not in out and ":class:`" not in out and "n_planning planning updates" in out


def test_fuzzy_show_finds_a_builtin_by_name(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    from fuzzyrl.cli import main

    monkey_dir = tmp_path / "pics"
    assert main(["fuzzy", "show", "kick_reward", "--out", str(monkey_dir)]) == 0
    assert "FUNCTION_BLOCK kick_reward" in capsys.readouterr().out
    assert any(monkey_dir.glob("kick_reward_*.png"))


def test_the_dynamic_programming_solvers_the_readme_names_are_functions() -> None:
    """The solvers are functions of ``fuzzyrl.planning`` (and ``fuzzyrl.agents``), not the modules
    of the same names (a TypeError: not callable, once)."""
    import gymnasium as gym

    import fuzzyrl.agents
    import fuzzyrl.planning

    env = gym.make("fuzzyrl/CliffWorld-v0")
    v, q = fuzzyrl.planning.value_iteration(env, 0.9)
    v2, q2, policy = fuzzyrl.planning.policy_iteration(env, 0.9)
    assert q.shape == (48, 4) and abs(v - v2).max() < 1e-6
    assert float(fuzzyrl.agents.value_loss(env, q, 0.9).max()) < 1e-6
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    assert "fuzzyrl.planning.value_iteration(env, gamma)" in readme
