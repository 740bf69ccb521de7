"""Gymnasium's ``RecordVideo`` on every world's ``rgb_array`` pictures, headless.

The MP4 that the wrapper writes (through moviepy, the ``render`` extra) is read back with
imageio-ffmpeg: the container header, the frame count and size, and the first picture
compared with the world's own (H.264 is lossy: a small mean difference is allowed).
"""

from __future__ import annotations

from pathlib import Path

import gymnasium
import numpy as np
import pytest

import fuzzyrl

pytest.importorskip("moviepy")
iio = pytest.importorskip("imageio.v2")
imageio_ffmpeg = pytest.importorskip("imageio_ffmpeg")

IDS = fuzzyrl.registered_ids()
STEPS = 4


@pytest.fixture(autouse=True)
def headless(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("SDL_VIDEODRIVER", "dummy")


@pytest.mark.parametrize("env_id", IDS)
def test_record_video_writes_the_episode(tmp_path: Path, env_id: str) -> None:
    from gymnasium.wrappers import RecordVideo

    kwargs = {"max_episode_ticks": 400} if "Soccer" in env_id else {}
    env = RecordVideo(gymnasium.make(env_id, render_mode="rgb_array", **kwargs), str(tmp_path / "videos"),
                      episode_trigger=lambda episode: True, disable_logger=True)  # fmt: skip
    env.reset(seed=1)
    first = env.unwrapped.render()
    env.action_space.seed(2)
    for _ in range(STEPS):
        _, _, terminated, truncated, _ = env.step(env.action_space.sample())
        if terminated or truncated:
            break
    captured = len(env.recorded_frames)
    env.close()
    videos = sorted((tmp_path / "videos").glob("*.mp4"))
    assert len(videos) == 1
    data = videos[0].read_bytes()
    assert data[4:8] == b"ftyp"
    frames, _seconds = imageio_ffmpeg.count_frames_and_secs(str(videos[0]))
    fps = env.unwrapped.metadata["render_fps"]
    # moviepy drops the last frame when frames / fps is not exact in binary (60 fps)
    assert frames == captured or (fps == 60 and frames == captured - 1), (frames, captured)
    with iio.get_reader(str(videos[0]), format="FFMPEG") as reader:
        assert reader.get_meta_data()["fps"] == pytest.approx(fps)
        picture = reader.get_data(0)
    assert picture.shape == first.shape
    assert np.abs(picture.astype(int) - first.astype(int)).mean() < 8.0
