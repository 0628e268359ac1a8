"""A Stable-Baselines3 policy trained through the gymnasium view, acting as a controller.

``sb3:FILE.zip`` loads the model ``model.save(FILE)`` wrote (with Stable-Baselines3's own
``load``, which unpickles parts of the file: load only models you trust) and acts with its
deterministic action. Each step the fish's task observation goes through the gymnasium view's
mapping (:func:`fishmj.gym.view_observation`: headings wrapped, envelopes, flat when the model
observes a Box), and the model's normalised action in [-1, 1] is mapped onto the role's bounds,
as the gymnasium view's environment maps it. The algorithm is read from the file (the module of
its policy class); ``algo=`` (Python) names it for a file that does not say.
"""

from __future__ import annotations

import importlib
import json
import zipfile
from pathlib import Path

import numpy as np

from fishmj.actuators import to_physical
from fishmj.controllers.base import Controller, Role
from fishmj.dynamics import CONTROL_PERIOD
from fishmj.errors import InputError
from fishmj.params import TABLE1, FishParams


def algorithm_name(path: Path) -> str | None:
    """The algorithm (``TD3``, ``SAC``, ``PPO`` ...) that saved ``path``, from the module of its
    policy class in the file's ``data`` record; None when the record does not say."""
    with zipfile.ZipFile(path) as archive:
        data = json.loads(archive.read("data"))
    module = str(data.get("policy_class", {}).get("__module__", ""))
    parts = module.split(".")  # e.g. stable_baselines3.td3.policies
    return parts[1].upper() if len(parts) > 2 else None


class SB3Controller(Controller):
    """The deterministic action of a Stable-Baselines3 model on the gymnasium view's
    observation of the fish."""

    name = "sb3"

    def __init__(
        self,
        role: Role = "follower",
        params: FishParams = TABLE1,
        dt: float = CONTROL_PERIOD,
        policy: str | Path | None = None,
        algo: str | None = None,
    ):
        super().__init__(role, params, dt)
        if policy is None:
            raise InputError("sb3: needs the model file (sb3:FILE.zip, written by model.save)")
        self.path = Path(policy)
        label = f"sb3:{policy}"
        if not self.path.is_file():
            raise InputError(f"{label}: no such file")
        if not zipfile.is_zipfile(self.path):
            raise InputError(f"{label}: not a Stable-Baselines3 model (a .zip of model.save)")
        try:
            sb3 = importlib.import_module("stable_baselines3")
        except ImportError:
            raise InputError(
                f"{label}: stable-baselines3 is not installed (pip install 'fishmj[sb3]')"
            ) from None
        try:
            name = (algo or algorithm_name(self.path) or "").upper()
        except (KeyError, ValueError, zipfile.BadZipFile):
            raise InputError(f"{label}: no readable 'data' record (a .zip of model.save)") from None
        if not hasattr(sb3, name):
            raise InputError(f"{label}: unknown algorithm {name or '(none)'}; name it: +algo=TD3")
        try:
            self.model = getattr(sb3, name).load(self.path, device="cpu")
        except Exception as exc:
            raise InputError(f"{label}: {name}.load failed: {type(exc).__name__}: {exc}") from None
        self._space = None

    def _view(self) -> np.ndarray | dict:
        """The fish's observation as the model's gymnasium observation."""
        from fishmj import gym  # late: the view imports the suite

        if self.task_observation is None:
            raise InputError("sb3: acts on a task's observation (run it through a fishmj task)")
        if self._space is None:
            self._space = gym.dict_space({k: np.shape(v) for k, v in self.task_observation.items()})
        flat = not hasattr(self.model.observation_space, "spaces")
        obs = gym.view_observation(self.task_observation, self._space, flat)
        want = self.model.observation_space.shape
        if flat and np.shape(obs) != want:
            raise InputError(
                f"sb3:{self.path}: the model observes {want} numbers, this task gives "
                f"{np.shape(obs)} (keys {', '.join(self._space.spaces)}): trained on another task?"
            )
        return obs

    def control(self, state: np.ndarray, target: np.ndarray) -> np.ndarray:
        action, _ = self.model.predict(self._view(), deterministic=True)
        return to_physical(np.reshape(action, 2), self.low, self.high)
