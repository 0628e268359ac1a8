"""The analytic plant: eqs (2)-(7) integrated with RK4 (the model every controller designs on)."""

from __future__ import annotations

import numpy as np

from fishmj.dynamics import CONTROL_PERIOD, rk4_step
from fishmj.params import TABLE1, FishParams
from fishmj.plants.base import Plant


class AnalyticPlant(Plant):
    """N independent analytic fish; ``substeps`` RK4 steps per control period."""

    name = "analytic"

    def __init__(
        self,
        n_fish: int = 1,
        params: FishParams = TABLE1,
        dt: float = CONTROL_PERIOD,
        substeps: int = 1,
    ):
        super().__init__(n_fish, dt)
        self.params = params
        self.substeps = int(substeps)
        self._state = np.zeros((self.n_fish, 6))

    @property
    def state(self) -> np.ndarray:
        return self._state.copy()

    def _reset(self, states: np.ndarray) -> None:
        self._state = states.copy()

    def _step(self, actions: np.ndarray) -> None:
        self._state = rk4_step(self._state, actions, self.params, self.dt, self.substeps)
