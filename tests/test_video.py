"""A short real EGL video: frame count, frames not blank, trails drawn, via the CLI too."""

import imageio_ffmpeg
import numpy as np

from fishmj import suite
from fishmj.cli import main
from fishmj.runner import ControllerPolicy, run_episode
from fishmj.video import VideoRecorder


def _read(path):
    gen = imageio_ffmpeg.read_frames(str(path))
    meta = next(gen)
    w, h = meta["size"]
    return [np.frombuffer(f, np.uint8).reshape(h, w, 3) for f in gen]


def test_short_school_video(tmp_path):
    env = suite.load("school", "square", task_kwargs={"random": 0, "time_limit": 2.0})
    rec = VideoRecorder(width=320, height=240)
    ep = run_episode(env, ControllerPolicy(env.task, ["los", "los", "los"]), on_step=rec)
    path = rec.write(tmp_path / "square.mp4")
    frames = _read(path)
    assert len(frames) == len(ep.t) == 21
    assert all(f.shape == (240, 320, 3) and f.std() > 5.0 for f in frames)
    # the fish moved and left a trail: the last frame differs from the first
    assert np.abs(frames[-1].astype(int) - frames[0].astype(int)).mean() > 0.1


def test_render_command(tmp_path, capsys):
    out = tmp_path / "cruise.mp4"
    assert (
        main(
            [
                "render",
                "fish/cruise_paper",
                "--controller",
                "los",
                "--plant",
                "analytic",
                "--task-arg",
                "time_limit=4",
                "--out",
                str(out),
            ]
        )
        == 0
    )
    assert len(_read(out)) > 10


def test_trails_are_drawn_where_the_fish_swam():
    """Each fish's trail colour is on the frame once it has swum (a real EGL render with the
    trails drawn on it), and not before."""
    from fishmj.video import _TRAIL_RGB

    env = suite.load("school", "square", task_kwargs={"random": 0, "time_limit": 4.0})
    rec = VideoRecorder(width=320, height=240)
    policy = ControllerPolicy(env.task, ["los", "los", "los"])
    ts = env.reset()
    first = rec.frame(env.physics)
    while not ts.last():
        ts = env.step(policy(ts.observation))
        last = rec.frame(env.physics)
    for colour in _TRAIL_RGB[:3]:  # the leader's and the two followers' trails
        assert (first == colour).all(-1).sum() == 0
        assert (last == colour).all(-1).sum() > 20


def test_a_failed_mux_names_the_file_and_keeps_the_frames(tmp_path, monkeypatch):
    """When ffmpeg cannot write the file, the error names it and ffmpeg's reason, and the
    encoded frames are kept beside it (the episode is not lost)."""
    import pytest

    from fishmj.errors import InputError

    env = suite.load("fish", "cruise", task_kwargs={"random": 0, "time_limit": 0.5})
    rec = VideoRecorder(width=64, height=48)
    run_episode(env, ControllerPolicy(env.task, ["los"]), on_step=rec)
    monkeypatch.setattr(imageio_ffmpeg, "get_ffmpeg_exe", lambda: "false")  # exits 1
    with pytest.raises(InputError, match="could not write") as err:
        rec.write(tmp_path / "cruise.mp4")
    kept = tmp_path / "cruise.h264"
    assert str(kept) in str(err.value) and kept.stat().st_size > 0
