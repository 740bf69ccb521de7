"""GIF and MP4 files of a recorded match, read back with imageio."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from fuzzyrl.envs.soccer import render as rd
from fuzzyrl.envs.soccer.recording import Recording, record_match
from fuzzyrl.envs.soccer.video import default_every, palette_indices, write_video
from fuzzyrl.errors import ConfigError

iio = pytest.importorskip("imageio.v3")
iio2 = pytest.importorskip("imageio.v2")


@pytest.fixture(scope="module")
def recording() -> Recording:
    return record_match(60, seed=7, every=2)  # 31 frames, 30 a second


def test_gif_keeps_every_frame_and_the_exact_colours(tmp_path: Path, recording: Recording) -> None:
    path = write_video(recording, tmp_path / "match.gif", every=3, show_states=True)
    assert path.read_bytes()[:6] == b"GIF89a"
    frames = iio.imread(path, index=None, plugin="pillow", mode="RGB")
    kept = recording.frames[::3]
    assert frames.shape == (len(kept), 400, 700, 3)
    for k in (0, len(kept) - 1):
        assert np.array_equal(frames[k], rd.draw_frame(kept[k], show_states=True))
    meta = iio.immeta(path, index=0, plugin="pillow")
    assert meta["duration"] == 100 and meta["loop"] == 0  # 30 / 3 = 10 frames a second
    assert sorted(p.name for p in tmp_path.iterdir()) == ["match.gif"]  # no partial file left


def test_mp4_has_every_frame_at_the_match_speed(tmp_path: Path, recording: Recording) -> None:
    pytest.importorskip("imageio_ffmpeg")
    path = write_video(recording, tmp_path / "match.mp4")
    data = path.read_bytes()
    assert data[4:8] == b"ftyp"
    with iio2.get_reader(path, format="FFMPEG") as reader:
        meta = reader.get_meta_data()
        pictures = [p for p in reader]  # not list(reader): its length is inf and list() would presize
    assert meta["fps"] == pytest.approx(30.0) and meta["size"] == (700, 400)
    assert len(pictures) == len(recording.frames)
    for k in (0, len(pictures) - 1):
        drawn = rd.draw_frame(recording.frames[k]).astype(int)
        assert np.abs(pictures[k].astype(int) - drawn).mean() < 4.0  # H.264 is lossy
    # the frames differ as the match does: the last picture is nearer its own frame than the first's
    last, first = pictures[-1].astype(int), rd.draw_frame(recording.frames[0]).astype(int)
    assert np.abs(last - rd.draw_frame(recording.frames[-1]).astype(int)).mean() < np.abs(last - first).mean()


def test_default_every_keeps_gifs_at_most_25_frames_a_second() -> None:
    full = record_match(4, seed=0)
    assert default_every(full, ".gif") == 3 and default_every(full, ".mp4") == 1


def test_bad_file_names_are_refused_and_nothing_is_written(tmp_path: Path, recording: Recording) -> None:
    with pytest.raises(ConfigError, match=r"\.gif, \.mp4"):
        write_video(recording, tmp_path / "match.avi")
    with pytest.raises(ConfigError, match="every"):
        write_video(recording, tmp_path / "match.gif", every=0)
    with pytest.raises(FileNotFoundError):
        write_video(recording, tmp_path / "missing" / "match.gif")
    assert list(tmp_path.iterdir()) == []


def test_gif_palette_refuses_foreign_colours() -> None:
    img = np.zeros((2, 2, 3), dtype=np.uint8)
    img[:] = rd.GRASS
    assert palette_indices(img).shape == (2, 2)
    img[0, 0] = (1, 2, 3)
    with pytest.raises(ConfigError, match="palette"):
        palette_indices(img)


def test_record_every_tick_keeps_every_tick_of_the_env(tmp_path) -> None:
    import gymnasium

    from fuzzyrl.envs.soccer.video import RecordEveryTick

    env = gymnasium.make("fuzzyrl/SimpleSoccer-v0", actions=4, render_mode="rgb_array_list", engine="python")
    rec = RecordEveryTick(env, str(tmp_path), episode_trigger=lambda e: True, disable_logger=True)
    rec.reset(seed=0)
    assert len(rec.recorded_frames) == env.unwrapped.game.tick_count + 1  # kick-off picture, then every tick
    for _ in range(3):
        rec.step(0)
    ticks = env.unwrapped.game.tick_count
    assert ticks > 3 and len(rec.recorded_frames) == ticks + 1
    assert rec.recorded_frames[-1].shape == (400, 700, 3)
    rec.close()
    assert list(tmp_path.glob("*.mp4"))
