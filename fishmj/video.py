"""Off-screen videos of missions that explain themselves: who is who, how far off, at what scale
(what is drawn: :mod:`fishmj.overlays`; the writers: :mod:`fishmj.encoders`).

Each frame is the engine's render from a camera (``top``: the whole pool, 640 x 640 by default,
fitted to the square pool; ``track``: the camera that follows the leader, 16:9, 960 x 540) with,
drawn on it: fading trails in each fish's body colour, a ring on every fish's target in its
colour (the leader's waypoint, each follower's eq (1) point; the engine's own marker spheres
are hidden), a 1 m scale bar, a clock with a live readout of each follower's phi_sg and d_sg
towards its eq (1) point (mean and worst for a school of more than four), and a legend (colour
-> role and controller).

Rendering uses MuJoCo's off-screen context (``MUJOCO_GL=egl``, set by ``fishmj``), shadows
are off in the scene. What costs beyond the engine's own render is kept small: world points are
projected through the camera matrix and drawn with vectorised numpy (no scene geoms built in
Python), the text is drawn with Pillow on its boxes only, and MP4 frames are encoded by ffmpeg
(libx264, through imageio-ffmpeg) fed from a background thread while the next frames render;
:meth:`VideoRecorder.write` muxes the stream into MP4 at the chosen frame rate. A ``.gif`` keeps
``GIF_FPS`` frames per second of playback in a 64-colour palette and is written by Pillow.
"""

from __future__ import annotations

import shutil
import tempfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from dm_control.mujoco.engine import Camera
from dm_control.mujoco.wrapper import core

from fishmj.encoders import GifFrames, H264Encoder, mux
from fishmj.errors import InputError
from fishmj.files import atomic_path
from fishmj.overlays import (
    Line,
    TextBox,
    camera_matrix,
    draw_rings,
    draw_scale_bar,
    draw_trails,
    fish_rgb,
    legend_lines,
    pixels_per_metre,
    project,
    readout_lines,
    text_box,
)
from fishmj.paths import check_output_file

VIEWS = {"top": (640, 640), "track": (960, 540)}  # camera -> default (width, height)
VIDEO_SUFFIXES = (".mp4", ".mkv", ".mov", ".gif")
GIF_FPS = 5.0  # frames a GIF shows per second of playback, whatever its speed
_TRAIL_EVERY = 2  # calls between trail points
_HIDE_MARKERS = core.MjvOption()
_HIDE_MARKERS.geomgroup[1] = 0  # the mocap target spheres (fishmj.mjcf): drawn as rings instead


@dataclass(frozen=True)
class VideoOptions:
    """How a command records its video: the ``camera`` (a key of ``VIEWS``), the frame
    ``size`` (width, height; default the camera's), the trail length in seconds (default
    :func:`default_trail_seconds`) and the playback ``speed`` (1 = real time)."""

    camera: str = "top"
    size: tuple[int, int] | None = None
    trail_seconds: float | None = None
    speed: float = 1.0

    def __post_init__(self) -> None:
        if self.camera not in VIEWS:
            raise InputError(f"--view {self.camera}: expected one of {', '.join(VIEWS)}")
        if not self.speed > 0:
            raise InputError(f"--speed {self.speed}: expected a playback speed > 0")
        if self.trail_seconds is not None and not self.trail_seconds >= 0:
            raise InputError(f"--trail-seconds {self.trail_seconds}: expected seconds >= 0")


def default_trail_seconds(n_fish: int) -> float:
    """How much trail a frame shows: 20 s for up to 8 fish, 4 s for a larger school."""
    return 20.0 if n_fish <= 8 else 4.0


def gif_every(fps: float) -> int:
    """Recorded frames per GIF frame so that a GIF played at ``fps`` recorded frames a second
    shows about ``GIF_FPS`` frames a second (every other frame at real time, 0.1 s periods)."""
    return max(1, round(fps / GIF_FPS))


def check_video_path(option: str, path: str) -> Path:
    """``path`` as a video to write (``VIDEO_SUFFIXES``), else InputError naming ``option``: a
    bad name fails before the episode runs, not when the frames are written after it."""
    file = check_output_file(option, path)
    if file.suffix.lower() not in VIDEO_SUFFIXES:
        raise InputError(f"{option} {path}: expected a name ending in .mp4 or .gif (or .mkv, .mov)")
    return file


class VideoRecorder:
    """Records frames of a FishPhysics from ``camera``; call it once per control step.

    ``task`` (with ``names``, the controllers of its controlled fish) adds the targets' rings,
    the live readout and the legend; ``trail_seconds`` (default :func:`default_trail_seconds`)
    is how much of the trails a frame shows, fading over its older half; ``fmt`` is ``mp4`` (H.264,
    also for .mkv and .mov) or ``gif``, which keeps every ``gif_every``-th frame (see
    :func:`gif_every`); ``progress`` (e.g. a tqdm bar) advances once per frame.
    """

    def __init__(
        self,
        camera: str = "top",
        width: int | None = None,
        height: int | None = None,
        task=None,
        names: list[str] | None = None,
        trail_seconds: float | None = None,
        fmt: str = "mp4",
        gif_every: int = 2,
        progress=None,
    ):
        default = VIEWS.get(camera, VIEWS["top"])
        width, height = int(width or default[0]), int(height or default[1])
        if width < 16 or height < 16:
            raise InputError(f"video size {width}x{height}: expected at least 16x16 pixels")
        if trail_seconds is not None and not trail_seconds >= 0:
            raise InputError(f"trail_seconds={trail_seconds}: expected a number of seconds >= 0")
        if fmt not in ("mp4", "gif"):
            raise InputError(f"fmt={fmt!r}: expected 'mp4' or 'gif'")
        self.camera, self.width, self.height = camera, width, height
        self.task, self.fmt, self.trail_seconds = task, fmt, trail_seconds
        self.gif_every = max(1, int(gif_every))
        self._legend = TextBox(legend_lines(task, names or [])) if task is not None else None
        self.n_frames = 0
        self._trail_t: list[float] = []
        self._trail_xy: list[np.ndarray] = []  # (n_fish, 2) positions
        self._calls = 0
        self._tmp: Path | None = None
        self._sink: H264Encoder | GifFrames | None = None
        self._view = None  # (physics, its dm_control Camera): its scene is built once
        self.progress = progress

    def __call__(self, physics) -> None:
        frame = self.frame(physics)
        if self._sink is None:
            self._sink = self._new_sink()
        self._sink.put(frame)
        self.n_frames += 1
        if self.progress is not None:
            self.progress.update(1)

    def _new_sink(self) -> H264Encoder | GifFrames:
        if self.fmt == "gif":
            return GifFrames(self.gif_every)
        self._tmp = Path(tempfile.mkdtemp(prefix="fishmj-video-"))
        return H264Encoder(self._tmp / "stream.h264", self.width, self.height)

    def discard(self) -> None:
        """Drop what was recorded and not written (an interrupted episode): the encoder is
        stopped and its temporary stream removed; nothing happens after :meth:`write`."""
        sink, self._sink = self._sink, None
        try:
            if isinstance(sink, H264Encoder):
                sink.stop()
        finally:
            self._remove_stream()

    def _remove_stream(self) -> None:
        if self._tmp is not None:
            shutil.rmtree(self._tmp, ignore_errors=True)
            self._tmp = None

    def close_progress(self) -> None:
        """End the progress bar at the frames recorded (an episode may end before its limit)."""
        if self.progress is not None:
            self.progress.total = self.n_frames
            self.progress.refresh()
            self.progress.close()

    def frame(self, physics) -> np.ndarray:
        """This step's picture: the engine's render with the trails, targets, scale bar,
        clock, readout and legend drawn on it."""
        self._remember(physics)
        if self._view is None or self._view[0] is not physics:  # one camera a physics
            self._view = (physics, Camera(physics, self.height, self.width, self.camera))
        frame = np.ascontiguousarray(self._view[1].render(scene_option=_HIDE_MARKERS))
        matrix = camera_matrix(physics, self.camera, self.height, self.width)
        scale = pixels_per_metre(physics, self.camera, matrix, physics.fish_states()[0, :2])
        self._draw_trails(frame, matrix, physics.plant.time)
        if self.task is None:
            clock = [Line(f"t = {physics.plant.time:5.1f} s   {physics.plant_name}")]
        else:
            targets = self.task.all_targets(physics)
            rgb = fish_rgb(len(targets))
            draw_rings(frame, *project(matrix, targets), rgb, int(np.clip(0.1 * scale, 3, 12)))
            clock = readout_lines(self.task, physics)
            self._legend.draw(frame, (4, -4))
        draw_scale_bar(frame, scale)
        text_box(frame, clock, (4, 4))
        return frame

    def _remember(self, physics) -> None:
        """Keep a trail point every ``_TRAIL_EVERY`` calls, forgetting points older than the
        trail's length (and every point when time went back: a new episode)."""
        t = physics.plant.time
        if self._trail_t and t < self._trail_t[-1]:
            self._trail_t, self._trail_xy = [], []
        if self._calls % _TRAIL_EVERY == 0:
            self._trail_t.append(t)
            self._trail_xy.append(physics.fish_states()[:, :2].copy())
        self._calls += 1
        if self.trail_seconds is None:
            self.trail_seconds = default_trail_seconds(physics.n_fish)
        keep = next((k for k, tk in enumerate(self._trail_t) if t - tk <= self.trail_seconds), None)
        keep = len(self._trail_t) if keep is None else keep
        self._trail_t, self._trail_xy = self._trail_t[keep:], self._trail_xy[keep:]

    def _draw_trails(self, frame: np.ndarray, matrix: np.ndarray, now: float) -> None:
        if len(self._trail_t) < 2:
            return
        age = now - np.asarray(self._trail_t)
        alpha = np.clip(2.0 * (1.0 - age / max(self.trail_seconds, 1e-9)), 0.0, 1.0)
        pixels, visible = project(matrix, np.asarray(self._trail_xy))
        draw_trails(frame, pixels, visible, fish_rgb(pixels.shape[1]), alpha)

    def write(self, path: str | Path, fps: float = 10.0) -> Path:
        """Finish the video at ``fps`` recorded frames per second (10 = real time at the 0.1 s
        period): an H.264 MP4 (or .mkv, .mov), or an animated GIF for ``fmt='gif'``, written
        to a temporary name beside ``path`` and renamed (an interrupted write keeps the old
        file); the recorder then starts a new video."""
        if self._sink is None:
            raise InputError(f"{path}: no frames were recorded")
        path = Path(path)
        if (path.suffix.lower() == ".gif") != (self.fmt == "gif"):
            raise InputError(f"{path}: the recorder was made for {self.fmt} frames")
        path.parent.mkdir(parents=True, exist_ok=True)
        sink, self._sink = self._sink, None
        try:
            with atomic_path(path) as tmp:
                if isinstance(sink, GifFrames):
                    sink.write(tmp, fps)
                else:
                    mux(sink.finish(), tmp, fps, path)
        finally:
            self._remove_stream()
        return path
