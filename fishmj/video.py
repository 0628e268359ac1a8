"""Off-screen videos of missions: top-down frames with trails, target markers and a clock.

Rendering uses MuJoCo's off-screen context (``MUJOCO_GL=egl``, set by ``fishmj``), shadows
are off in the scene. What costs beyond the engine's own render is kept small: trails are
projected through the camera matrix and drawn on the frame with vectorised numpy (no extra
scene geoms built in Python), the time stamp is drawn with Pillow on its box only, and frames
are encoded by ffmpeg (libx264, through imageio-ffmpeg) fed from a background thread while the
next frames render; :meth:`VideoRecorder.write` then muxes the stream into MP4 at the chosen
frame rate.
"""

from __future__ import annotations

import queue
import shutil
import subprocess
import tempfile
import threading
from pathlib import Path

import imageio_ffmpeg
import numpy as np
from PIL import Image, ImageDraw

from fishmj.errors import InputError

TRAIL_COLOURS = np.array(
    [
        [0.95, 0.45, 0.1, 0.9],
        [0.1, 0.55, 0.95, 0.9],
        [0.2, 0.8, 0.3, 0.9],
        [0.8, 0.2, 0.8, 0.9],
        [0.9, 0.85, 0.1, 0.9],
        [0.1, 0.8, 0.8, 0.9],
        [0.6, 0.4, 0.2, 0.9],
        [0.5, 0.5, 0.5, 0.9],
    ]
)
_TRAIL_RGB = np.round(255 * TRAIL_COLOURS[:, :3]).astype(np.uint8)
_BRUSH = ((0, 0), (0, 1), (1, 0), (1, 1))  # a 2x2 pixel pen
_MAX_SAMPLES = 256  # per trail segment, so a jump (episode reset) cannot blow up memory


def camera_matrix(physics, camera: str | int, height: int, width: int) -> np.ndarray:
    """The 3x4 matrix taking world points to pixel coordinates (column, row, 1) up to scale,
    as dm_control's ``Camera.matrix`` for a fixed camera, without building a render scene."""
    cam = physics.model.name2id(camera, "camera") if isinstance(camera, str) else int(camera)
    rot = physics.data.cam_xmat[cam].reshape(3, 3).T
    f = height / (2.0 * np.tan(np.deg2rad(physics.model.cam_fovy[cam]) / 2.0))
    image = np.array(
        [[1.0, 0.0, (width - 1) / 2.0], [0.0, 1.0, (height - 1) / 2.0], [0.0, 0.0, 1.0]]
    )
    proj = image @ np.diag([-f, f, 1.0]) @ rot
    return np.column_stack([proj, -proj @ physics.data.cam_xpos[cam]])


def draw_trails(frame: np.ndarray, pixels: np.ndarray, visible: np.ndarray) -> None:
    """Draw each fish's polyline through ``pixels`` (points, fish, 2: column, row) on ``frame``
    in place; segments with an end not ``visible`` (points, fish) are skipped."""
    if len(pixels) < 2:
        return
    a, b = pixels[:-1], pixels[1:]
    ok = visible[:-1] & visible[1:]
    span = np.abs(b - a).max(axis=-1, initial=0.0, where=ok[..., None])
    n = int(min(_MAX_SAMPLES, np.ceil(span.max(initial=0.0)) + 1))
    t = np.linspace(0.0, 1.0, n)[:, None, None, None]
    pts = np.rint(a + t * (b - a)).astype(np.intp)  # (n, segments, fish, 2)
    fish = np.broadcast_to(np.arange(pixels.shape[1]), pts.shape[:-1])
    keep = np.broadcast_to(ok, pts.shape[:-1])
    h, w = frame.shape[:2]
    for dr, dc in _BRUSH:
        col, row = pts[..., 0] + dc, pts[..., 1] + dr
        m = keep & (col >= 0) & (col < w) & (row >= 0) & (row < h)
        frame[row[m], col[m]] = _TRAIL_RGB[fish[m] % len(_TRAIL_RGB)]


class _Encoder:
    """libx264 through ffmpeg into a raw H.264 file, fed by a background thread."""

    def __init__(self, path: Path, width: int, height: int):
        self.path = path
        self._frames: queue.Queue = queue.Queue(maxsize=64)
        self._error: BaseException | None = None
        self._writer = imageio_ffmpeg.write_frames(
            str(path),
            (width, height),
            codec="libx264",
            macro_block_size=2,
            ffmpeg_log_level="error",
            # no B-frames (a raw stream without reordering); ultrafast: the least encoder CPU
            # (larger files), which on a busy machine competes with the renderer
            output_params=["-bf", "0", "-preset", "ultrafast"],
        )
        self._writer.send(None)  # start ffmpeg
        self._thread = threading.Thread(target=self._run, daemon=True)
        self._thread.start()

    def _run(self) -> None:
        try:
            while (frame := self._frames.get()) is not None:
                self._writer.send(frame)
            self._writer.close()
        except BaseException as exc:  # handed to the caller of finish()
            self._error = exc
            while self._frames.get() is not None:  # drain so put() never blocks
                pass

    def put(self, frame: np.ndarray) -> None:
        self._frames.put(frame)

    def finish(self) -> Path:
        """Wait for every queued frame to be encoded; the raw stream's path."""
        self._frames.put(None)
        self._thread.join()
        if self._error is not None:
            raise RuntimeError(f"video encoding failed: {self._error}") from self._error
        return self.path


class VideoRecorder:
    """Records frames of a FishPhysics from ``camera``; call it once per control step."""

    def __init__(
        self,
        camera: str = "top",
        width: int = 640,
        height: int = 480,
        trail_every: int = 2,
        trail_max: int = 300,
        progress=None,
    ):
        if width < 16 or height < 16:
            raise InputError(f"video size {width}x{height}: expected at least 16x16 pixels")
        self.camera, self.width, self.height = camera, int(width), int(height)
        self.trail_every, self.trail_max = int(trail_every), int(trail_max)
        self.n_frames = 0
        self._trail: list[np.ndarray] = []  # (n_fish, 3) positions
        self._calls = 0
        self._tmp: Path | None = None
        self._encoder: _Encoder | None = None
        self.progress = progress  # e.g. a tqdm bar, advanced once per frame

    def __call__(self, physics) -> None:
        frame = self.frame(physics)
        if self._encoder is None:
            self._tmp = Path(tempfile.mkdtemp(prefix="fishmj-video-"))
            self._encoder = _Encoder(self._tmp / "stream.h264", self.width, self.height)
        self._encoder.put(frame)
        self.n_frames += 1
        if self.progress is not None:
            self.progress.update(1)

    def frame(self, physics) -> np.ndarray:
        """This step's picture: the engine's render with the trails so far and the clock."""
        if self._calls % self.trail_every == 0:
            xy = physics.fish_states()[:, :2]
            self._trail.append(np.column_stack([xy, np.full(len(xy), 0.02)]))
            self._trail = self._trail[-self.trail_max :]
        self._calls += 1
        frame = np.ascontiguousarray(physics.render(self.height, self.width, camera_id=self.camera))
        if len(self._trail) > 1:
            pts = np.asarray(self._trail)
            proj = (
                np.concatenate([pts, np.ones((*pts.shape[:-1], 1))], axis=-1)
                @ camera_matrix(physics, self.camera, self.height, self.width).T
            )
            w = proj[..., 2:]  # minus the depth: the camera looks down its -z axis
            draw_trails(frame, proj[..., :2] / np.where(w < 0, w, -1.0), w[..., 0] < 0)
        _stamp(frame, f"t = {physics.plant.time:5.1f} s  [{physics.plant_name}]")
        return frame

    def write(self, path: str | Path, fps: float = 10.0) -> Path:
        """Finish encoding and mux the frames into an H.264 MP4 at ``fps`` (10 = real time at
        the 0.1 s period); the recorder then starts a new video."""
        if self._encoder is None:
            raise InputError(f"{path}: no frames were recorded")
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        try:
            raw = self._encoder.finish()
            done = subprocess.run(
                [
                    imageio_ffmpeg.get_ffmpeg_exe(),
                    "-y",
                    "-loglevel",
                    "error",
                    "-r",
                    f"{float(fps)}",
                    "-i",
                    str(raw),
                    "-c",
                    "copy",
                    str(path),
                ],
                capture_output=True,
            )
            if done.returncode != 0:  # keep the encoded frames: the episode is not run again
                kept = path.with_suffix(".h264")
                shutil.move(raw, kept)
                why = done.stderr.decode(errors="replace").strip().splitlines()
                raise InputError(
                    f"{path}: ffmpeg could not write the video ({why[-1] if why else 'no reason'}"
                    f"); its H.264 frames are kept in {kept}"
                )
        finally:
            self._encoder = None
            shutil.rmtree(self._tmp, ignore_errors=True)
        return path


def _stamp(frame: np.ndarray, text: str) -> None:
    """Draw ``text`` white on a black box at the top left of ``frame``, in place."""
    box = frame[4:21, 4 : 9 + 7 * len(text)]
    img = Image.new("RGB", (box.shape[1], box.shape[0]))
    ImageDraw.Draw(img).text((3, 2), text, fill=(255, 255, 255))
    box[...] = np.asarray(img)
