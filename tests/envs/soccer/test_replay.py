"""The HTML replay: one file that loads nothing, its data, the CLI, and the page in a real
headless Chromium (Debian's, driven by Playwright): the canvas draws the pitch and the
players where the recording has them, seeking moves them, hover names a player's state,
the speed scales the clock and play advances it."""

from __future__ import annotations

import json
import re
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from fuzzyrl.cli import main
from fuzzyrl.envs.soccer import render as rd
from fuzzyrl.envs.soccer.recording import Frame, Recording, record_match
from fuzzyrl.envs.soccer.replay import replay_data, replay_html, write_replay

CHROMIUM = Path("/usr/bin/chromium")
CHROMIUM_ARGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
                 "--disable-component-update", "--disable-sync", "--no-first-run"]  # fmt: skip


@pytest.fixture(scope="module")
def recording() -> Recording:
    return record_match(600, seed=5, every=2)  # 301 frames, 30 a second


def embedded(page: str) -> dict[str, Any]:
    found = re.search(r'<script type="application/json" id="match">(.*?)</script>', page, re.S)
    assert found is not None
    return json.loads(found.group(1))


def test_page_is_one_file_that_loads_nothing(recording: Recording) -> None:
    page = replay_html(recording)
    assert page.startswith("<!DOCTYPE html>") and page.rstrip().endswith("</html>")
    for pattern in (r"https?:", r"//[a-z0-9.-]+\.[a-z]{2,}", r"\bsrc\s*=", r"\bhref\s*=", r"url\(", r"@import",
                    r"<link", r"<iframe", r"<img", r"\bfetch\(", r"XMLHttpRequest", r"WebSocket", r"import\("):
        assert not re.search(pattern, page, re.I), pattern  # fmt: skip
    assert page.count("<script") == 2


def test_page_data_is_the_recording(recording: Recording) -> None:
    data = embedded(replay_html(recording))
    assert data == json.loads(json.dumps(replay_data(recording)))
    frames = data["frames"]
    assert len(frames["tick"]) == len(recording.frames) == 301 and frames["tick"][:3] == [0, 2, 4]
    for k in (0, 150, 300):
        f = recording.frames[k]
        assert np.allclose(np.array(frames["x"][k]) / 10, f.pos[:, 0], atol=0.05)
        assert np.allclose(np.array(frames["y"][k]) / 10, f.pos[:, 1], atol=0.05)
        assert [data["state_names"][c] for c in frames["state"][k]] == list(f.states)
        assert frames["score"][k] == list(f.score)
    assert data["players"][0] == {"team": "red", "side": 0, "number": 0, "role": "keeper"}
    assert data["colours"]["GRASS"] == list(rd.GRASS)


def test_title_cannot_break_out_of_the_page(recording: Recording) -> None:
    page = replay_html(recording, title="</script><script>alert(1)</script>")
    assert "<script>alert" not in page and page.count("<script") == 2


def test_cli_writes_a_replay_and_refuses_bad_input(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "match.html"
    assert main(["soccer", "replay", "--seed", "3", "--ticks", "120", "-o", str(out)]) == 0
    data = embedded(out.read_text(encoding="utf-8"))
    assert data["seed"] == 3 and len(data["frames"]["tick"]) == 121
    assert sorted(p.name for p in tmp_path.iterdir()) == ["match.html"]
    for argv, message in ((["--ticks", "0", "-o", str(tmp_path / "a.html")], "ticks=0"),
                          (["--ticks", "5", "-o", str(tmp_path / "a.txt")], ".html, .gif, .mp4"),
                          (["--ticks", "5", "--red", "bot", "-o", str(tmp_path / "a.html")], "red='bot'"),
                          (["--ticks", "5", "-o", str(tmp_path / "no" / "a.html")], "does not exist")):  # fmt: skip
        assert main(["soccer", "replay", *argv]) == 2
        assert message in capsys.readouterr().err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["match.html"]


# ---------------------------------------------------------------------------- in a browser
def pixels(page: Any, points: list[tuple[float, float]]) -> list[tuple[int, int, int]]:
    rgba = page.evaluate(
        """(pts) => { const g = document.getElementById("pitch").getContext("2d");
                      return pts.map(([x, y]) => Array.from(g.getImageData(x, y, 1, 1).data)); }""",
        [[int(round(x)), int(round(y))] for x, y in points],
    )
    return [tuple(p[:3]) for p in rgba]


def clear_of(frame: Frame, point: np.ndarray, margin: float, skip: int = -1) -> bool:
    d = np.hypot(*(np.delete(frame.pos, skip, axis=0) - point).T) if skip >= 0 else np.hypot(*(frame.pos - point).T)
    return bool(d.min() > margin and np.hypot(*(np.array(frame.ball) - point)) > margin)


def kit(frame: Frame, i: int) -> tuple[int, int, int]:
    return rd.KEEPER_KIT if frame.layout.keepers[i] else rd.KITS[frame.layout.teams[i]]


def test_replay_plays_in_headless_chromium(tmp_path: Path, recording: Recording) -> None:
    if not CHROMIUM.exists():
        pytest.skip(f"{CHROMIUM} is missing (apt-get install chromium)")
    sync_api = pytest.importorskip("playwright.sync_api", reason="playwright is missing (pip install playwright)")
    path = write_replay(recording, tmp_path / "match.html")
    url = path.resolve().as_uri()
    errors: list[str] = []
    requests: list[str] = []
    r = recording.layout.player_radius
    with sync_api.sync_playwright() as pw:
        browser = pw.chromium.launch(executable_path=str(CHROMIUM), args=CHROMIUM_ARGS)
        try:
            page = browser.new_page(viewport={"width": 1200, "height": 800})
            page.on("pageerror", lambda exc: errors.append(str(exc)))
            page.on("request", lambda req: requests.append(req.url))
            page.goto(url)
            page.wait_for_function("window.replay !== undefined")
            assert page.evaluate("replay.count") == len(recording.frames)
            page.click("#play")  # it starts playing: pause it
            assert not page.evaluate("replay.playing()") and page.inner_text("#play") == "Play"

            # frame 0: the pitch, its lines, the ball and every player in its colour
            page.locator("#seek").fill("0")
            f0 = recording.frames[0]
            lay = f0.layout
            grass, line = (100, 60), (200, lay.top)
            assert pixels(page, [grass, line]) == [rd.GRASS, rd.LINE]
            assert pixels(page, [tuple(p) for p in f0.pos]) == [kit(f0, i) for i in range(10)]
            assert pixels(page, [f0.ball]) == [rd.BALL]

            # seek: the players are drawn where frame k has them, and gone from where they were
            k = 250
            page.locator("#seek").fill(str(k))
            fk = recording.frames[k]
            assert page.evaluate("replay.frame()") == k and f"frame {k + 1} / 301" in page.inner_text("#where")
            shown = [i for i in range(10) if clear_of(fk, fk.pos[i], 2.5 * r, skip=i)]
            assert len(shown) >= 5
            assert pixels(page, [tuple(fk.pos[i]) for i in shown]) == [kit(fk, i) for i in shown]
            left = [i for i in range(10) if clear_of(fk, f0.pos[i], 2.5 * r)]
            assert len(left) >= 3
            assert all(c in (rd.GRASS, rd.LINE) for c in pixels(page, [tuple(f0.pos[i]) for i in left]))

            # hover: the player's team, number, role and state
            i = shown[0]
            box = page.locator("#pitch").bounding_box()
            scale = box["width"] / lay.width
            page.mouse.move(box["x"] + fk.pos[i][0] * scale, box["y"] + fk.pos[i][1] * scale)
            page.wait_for_selector("#tip:not([hidden])")
            tip = page.inner_text("#tip")
            assert f"{('Red', 'Blue')[lay.teams[i]]} {lay.numbers[i]} ({lay.roles[i]})" in tip
            assert fk.states[i] in tip

            # states on the pitch: light-yellow labels appear
            def yellowish() -> int:
                return int(page.evaluate(
                    """() => { const d = document.getElementById("pitch").getContext("2d")
                                  .getImageData(0, 0, 700, 400).data; let n = 0;
                               for (let j = 0; j < d.length; j += 4)
                                 if (d[j] > 225 && d[j + 1] > 225 && d[j + 2] > 120 && d[j + 2] < 200) n++;
                               return n; }"""))  # fmt: skip
            before = yellowish()
            page.check("#states")
            assert yellowish() > before + 20

            # the speed scales the clock: 30 frames a second of play at 1×
            page.select_option("#speed", "4")
            assert page.evaluate("replay.seek(10), replay.advance(500)") == 10 + 60
            page.select_option("#speed", "1")
            assert page.evaluate("replay.advance(1000)") == 70 + 30

            # play runs the clock until paused
            page.click("#play")
            page.wait_for_function("replay.frame() > 105", timeout=10_000)
            page.click("#play")
            assert not page.evaluate("replay.playing()")
        finally:
            browser.close()
    assert errors == []
    assert requests == [url], f"the page asked for {requests}"
