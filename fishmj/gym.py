"""A gymnasium view of single-agent fishmj tasks (``make("fish/cruise", plant="mujoco")``).

Written here rather than taken from shimmy, whose dm_control wrapper pulls gymnasium's MuJoCo
renderer (and imageio) in; this one is the few lines the mapping needs: Dict observations from
the task's specs, a Box(-1, 1) action, ``terminated`` for a terminal step (discount 0) and
``truncated`` for the time limit, reseeding on ``reset(seed=...)``, ``rgb_array`` rendering.
"""

from __future__ import annotations

import gymnasium
import numpy as np
from gymnasium import spaces

from fishmj import suite
from fishmj.errors import InputError


def _space(spec) -> spaces.Box:
    low = getattr(spec, "minimum", -np.inf)
    high = getattr(spec, "maximum", np.inf)
    return spaces.Box(
        np.broadcast_to(low, spec.shape).astype(np.float64),
        np.broadcast_to(high, spec.shape).astype(np.float64),
        dtype=np.float64,
    )


class FishGymEnv(gymnasium.Env):
    """gymnasium.Env over a dm_control environment of ``fishmj.suite`` with one agent fish."""

    metadata = {"render_modes": ["rgb_array"], "render_fps": 10}

    def __init__(
        self, task: str, render_mode: str | None = None, camera: str = "top", **task_kwargs
    ):
        self._env = suite.load_name(task, task_kwargs=task_kwargs)
        if self._env.task.n_controlled != 1:
            raise InputError(f"task {task!r}: the gymnasium view needs a single-agent task")
        if render_mode not in (None, "rgb_array"):
            raise InputError(f"render_mode={render_mode!r}: expected None or 'rgb_array'")
        self.render_mode, self.camera = render_mode, camera
        self.observation_space = spaces.Dict(
            {k: _space(s) for k, s in self._env.observation_spec().items()}
        )
        self.action_space = spaces.Box(-1.0, 1.0, shape=(2,), dtype=np.float64)

    @property
    def dm_env(self):
        return self._env

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        if seed is not None:
            self._env.task._random = np.random.RandomState(seed)
        ts = self._env.reset()
        return dict(ts.observation), {}

    def step(self, action):
        ts = self._env.step(np.asarray(action, dtype=np.float64))
        terminated = bool(ts.last() and ts.discount == 0.0)
        truncated = bool(ts.last() and not terminated)
        return dict(ts.observation), float(ts.reward), terminated, truncated, {}

    def render(self):
        return self._env.physics.render(480, 640, camera_id=self.camera)


def make(task: str, **kwargs) -> FishGymEnv:
    """``FishGymEnv(task, **kwargs)``; ``kwargs`` are task kwargs plus ``render_mode``."""
    return FishGymEnv(task, **kwargs)


def env_id(task: str) -> str:
    """The gymnasium id of a suite task: ``fish/cruise`` -> ``fishmj/fish-cruise-v0``."""
    return "fishmj/" + task.replace("/", "-") + "-v0"


def register_all() -> list[str]:
    """Register every single-agent suite task with gymnasium (``gymnasium.make(env_id(t))``)."""
    ids = []
    for domain, name in suite.ALL_TASKS:
        task = f"{domain}/{name}"
        if suite.load(domain, name, task_kwargs={"random": 0}).task.n_controlled != 1:
            continue
        if env_id(task) not in gymnasium.registry:
            gymnasium.register(env_id(task), entry_point=FishGymEnv, kwargs={"task": task})
        ids.append(env_id(task))
    return ids
