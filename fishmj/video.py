"""Off-screen videos of missions: top-down frames with trails, target markers and a clock.

Rendering uses MuJoCo's off-screen context (``MUJOCO_GL=egl``, set by ``fishmj``), shadows
are off in the scene; trails are extra spheres added to the MuJoCo scene each frame, the time
stamp is drawn with Pillow; frames are encoded with mediapy through imageio-ffmpeg's ffmpeg.
"""

from __future__ import annotations

from pathlib import Path

import imageio_ffmpeg
import mediapy
import mujoco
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


class VideoRecorder:
    """Collects frames of a FishPhysics from ``camera``; call it once per control step."""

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
        self.frames: list[np.ndarray] = []
        self._trail: list[np.ndarray] = []  # (n_fish, 3) positions
        self._calls = 0
        self.progress = progress  # e.g. a tqdm bar, advanced once per frame

    def _add_trails(self, physics, scene) -> None:
        """Append one line segment per fish between consecutive trail points."""
        for a, b in zip(self._trail[:-1], self._trail[1:]):
            for i in range(len(a)):
                if scene.ngeom >= scene.maxgeom:
                    return
                scene.ngeom += 1  # `geoms` only exposes the first ngeom entries
                geom = scene.geoms[scene.ngeom - 1]
                mujoco.mjv_initGeom(
                    geom,
                    mujoco.mjtGeom.mjGEOM_LINE,
                    np.zeros(3),
                    np.zeros(3),
                    np.eye(3).ravel(),
                    TRAIL_COLOURS[i % len(TRAIL_COLOURS)],
                )
                mujoco.mjv_connector(geom, mujoco.mjtGeom.mjGEOM_LINE, 3.0, a[i], b[i])

    def __call__(self, physics) -> None:
        if self._calls % self.trail_every == 0:
            xy = physics.fish_states()[:, :2]
            self._trail.append(np.column_stack([xy, np.full(len(xy), 0.02)]))
            self._trail = self._trail[-self.trail_max :]
        self._calls += 1
        frame = physics.render(
            self.height, self.width, camera_id=self.camera, scene_callback=self._add_trails
        )
        self.frames.append(
            _stamp(frame, f"t = {physics.plant.time:5.1f} s  [{physics.plant_name}]")
        )
        if self.progress is not None:
            self.progress.update(1)

    def write(self, path: str | Path, fps: float = 10.0) -> Path:
        """Encode the frames as H.264 MP4 at ``fps`` (10 = real time at the 0.1 s period)."""
        if not self.frames:
            raise InputError(f"{path}: no frames were recorded")
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        mediapy.set_ffmpeg(imageio_ffmpeg.get_ffmpeg_exe())
        mediapy.write_video(path, self.frames, fps=fps)
        return path


def _stamp(frame: np.ndarray, text: str) -> np.ndarray:
    img = Image.fromarray(frame)
    draw = ImageDraw.Draw(img)
    draw.rectangle([4, 4, 8 + 7 * len(text), 20], fill=(0, 0, 0))
    draw.text((7, 6), text, fill=(255, 255, 255))
    return np.asarray(img)
