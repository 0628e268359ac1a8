"""The analytic plant: eqs (2)-(7) integrated with RK4 (the model every controller designs on)."""

from __future__ import annotations

import numpy as np

from fishmj.dynamics import CONTROL_PERIOD, rk4_step
from fishmj.errors import InputError
from fishmj.params import TABLE1, FishParams
from fishmj.plants.base import Plant
from fishmj.validation import check_integer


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
        self.check_kwargs({"params": params, "substeps": substeps})
        self.params = params
        self.substeps = int(substeps)
        self._state = np.zeros((self.n_fish, 6))

    @classmethod
    def check_kwargs(cls, kwargs: dict) -> None:
        """The base's checks, ``substeps`` an integer >= 1 and ``params`` a FishParams."""
        super().check_kwargs(kwargs)
        check_integer("substeps", kwargs.get("substeps", 1), 1)
        params = kwargs.get("params", TABLE1)
        if not isinstance(params, FishParams):
            raise InputError(f"params={params!r}: expected a fishmj.params.FishParams")

    @property
    def state(self) -> np.ndarray:
        return self._state.copy()

    def _reset(self, states: np.ndarray) -> None:
        self._state = states.copy()

    def _step(self, actions: np.ndarray) -> None:
        self._state = rk4_step(self._state, actions, self.params, self.dt, self.substeps)
