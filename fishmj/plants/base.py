"""The plant interface shared by the analytic model and the MuJoCo fish."""

from __future__ import annotations

from abc import ABC, abstractmethod

import numpy as np

from fishmj.actuators import ACTION_HIGH, ACTION_LOW
from fishmj.dynamics import ACTION_DIM, CONTROL_PERIOD, STATE_DIM
from fishmj.errors import InputError
from fishmj.validation import check_integer, check_positive

ACTION_TOL = 1e-9  # N, N m: rounding past a bound is clipped, not refused


class Plant(ABC):
    """N fish advanced one control period at a time under per-fish (tau_u, tau_r).

    States are ``(n_fish, 6)`` arrays ``(x, y, phi, u, v, r)`` with body-frame velocities.
    ``state`` is the true state; ``observe()`` is what a controller sees (sensor noise, where a
    plant models it).
    """

    name: str = "plant"

    def __init__(self, n_fish: int = 1, dt: float = CONTROL_PERIOD):
        self.n_fish = check_integer("n_fish", n_fish, 1)
        self.dt = check_positive("dt", dt)
        self.steps = 0
        self.revision = 0  # counts resets and steps: a cached state is current while it holds

    @classmethod
    def check_kwargs(cls, kwargs: dict) -> None:
        """InputError naming the first of the constructor arguments ``kwargs`` (but n_fish)
        whose value the constructor would refuse, without building the plant; here ``dt``."""
        check_positive("dt", kwargs.get("dt", CONTROL_PERIOD))

    def reset(self, states: np.ndarray | None = None) -> np.ndarray:
        """Place every fish at ``states`` ((n_fish, 6) or (6,) for one fish; zeros if None)."""
        states = self._check("states", states, STATE_DIM, default=0.0)
        self.steps = 0
        self._reset(states)
        self.revision += 1
        return self.state

    def step(self, actions: np.ndarray) -> np.ndarray:
        """Hold ``actions`` ((n_fish, 2)) for one control period; return the new true state.
        Actions outside the motors' range (0-8 N, +-6 N m) are an InputError."""
        actions = self._check("actions", actions, ACTION_DIM)
        outside = (actions < ACTION_LOW - ACTION_TOL) | (actions > ACTION_HIGH + ACTION_TOL)
        if outside.any():
            raise InputError(
                f"actions: expected tau_u in [{ACTION_LOW[0]:g}, {ACTION_HIGH[0]:g}] N and "
                f"tau_r in [{ACTION_LOW[1]:g}, {ACTION_HIGH[1]:g}] N m, got "
                f"{actions[outside.any(axis=1)][0].tolist()}"
            )
        actions = np.clip(actions, ACTION_LOW, ACTION_HIGH)
        self._step(actions)
        self.steps += 1
        self.revision += 1
        return self.state

    def memory(self) -> dict[str, np.ndarray]:
        """What a checkpoint needs beyond :attr:`state` to continue identically after
        ``reset(state)`` and :meth:`restore`: the step count here, and a plant's hidden state
        (MuJoCo's actuator lags, sensor noise and its RNG)."""
        return {"steps": np.array([self.steps])}

    def restore(self, memory: dict[str, np.ndarray]) -> None:
        """Put back what :meth:`memory` gave (after ``reset`` to the saved state)."""
        self.steps = int(memory["steps"][0])

    @property
    def time(self) -> float:
        """Seconds since the last reset (control steps times dt, rounded to 1 ns)."""
        return round(self.steps * self.dt, 9)

    def observe(self) -> np.ndarray:
        """The state a controller observes; the true state unless a plant adds noise."""
        return self.state

    @property
    @abstractmethod
    def state(self) -> np.ndarray:
        """True state of every fish, (n_fish, 6), a fresh array."""

    @abstractmethod
    def _reset(self, states: np.ndarray) -> None: ...

    @abstractmethod
    def _step(self, actions: np.ndarray) -> None: ...

    def _check(self, name: str, arr, dim: int, default: float | None = None) -> np.ndarray:
        if arr is None and default is not None:
            return np.full((self.n_fish, dim), default)
        arr = np.asarray(arr, dtype=float)
        if arr.shape == (dim,) and self.n_fish == 1:
            arr = arr[None]
        if arr.shape != (self.n_fish, dim):
            raise InputError(f"{name}: expected shape ({self.n_fish}, {dim}), got {arr.shape}")
        if not np.all(np.isfinite(arr)):
            raise InputError(f"{name}: contains NaN or infinite values")
        return arr
