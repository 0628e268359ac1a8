"""A dm_control Physics that shows a fishmj plant: stepping it steps the plant.

The Physics wraps a MuJoCo *scene* (the pool, the fish, target markers, cameras) used for
observations of markers and for rendering. The dynamics come from the plant: on every
``step`` the pending per-fish action is applied to the plant for one control period and the
scene is moved to the plant's state. The same task therefore runs on the analytic model,
the calibrated MuJoCo fish or its exact twin, with identical specs.
"""

from __future__ import annotations

import numpy as np
from dm_control import mujoco as dm_mujoco
from dm_control.mujoco import wrapper

from fishmj import mjcf
from fishmj.plants import Plant, make_plant


class FishPhysics(dm_mujoco.Physics):
    """Scene physics bound to a plant (set with :meth:`bind`)."""

    plant: Plant
    _action: np.ndarray

    @classmethod
    def for_plant(
        cls, plant_name: str, n_fish: int, n_markers: int, plant_kwargs: dict | None = None
    ) -> FishPhysics:
        """Build the scene for ``n_fish`` fish and ``n_markers`` markers on plant ``plant_name``."""
        plant = make_plant(plant_name, n_fish=n_fish, **(plant_kwargs or {}))
        model = mjcf.build_model(n_fish=n_fish, variant="exact", n_markers=n_markers)
        model.opt.timestep = plant.dt  # one physics step = one control period
        physics = cls.from_model(wrapper.MjModel(model))
        physics.plant = plant
        physics._action = np.zeros((n_fish, 2))
        physics.plant_name = plant_name
        physics._index = mjcf.FishIndex.of(model)  # name lookups once, not every step
        return physics

    @property
    def n_fish(self) -> int:
        return self.plant.n_fish

    def reset_fish(self, states: np.ndarray) -> None:
        """Place every fish at ``states`` (n_fish, 6) in the plant and the scene."""
        self.plant.reset(states)
        self._sync()

    def set_action(self, action: np.ndarray) -> None:
        """Per-fish (tau_u, tau_r) in N, N m, held during the next step."""
        self._action = np.asarray(action, dtype=float).reshape(self.n_fish, 2)

    @property
    def action(self) -> np.ndarray:
        """The per-fish physical action held during the last/next step (a copy)."""
        return self._action.copy()

    def step(self, nstep: int = 1) -> None:
        for _ in range(nstep):
            self.plant.step(self._action)
        self._sync()

    def _sync(self) -> None:
        mjcf.set_states(self.model.ptr, self.data.ptr, self.plant.state, self._index)
        self.data.time = self.plant.time

    def fish_states(self) -> np.ndarray:
        """True states (n_fish, 6)."""
        return self.plant.state

    def observed_states(self) -> np.ndarray:
        """States as the fish's sensors report them (n_fish, 6)."""
        return self.plant.observe()

    def set_markers(self, points: np.ndarray) -> None:
        """Move marker bodies to ``points`` (k, 2), for pictures of the current targets."""
        points = np.asarray(points, dtype=float).reshape(-1, 2)
        k = min(len(points), self.model.nmocap)
        self.data.mocap_pos[:k, :2] = points[:k]
