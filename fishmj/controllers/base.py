"""The controller interface every controller (PDDPG, NMPC, LOS) implements."""

from __future__ import annotations

import time
from abc import ABC, abstractmethod
from dataclasses import dataclass
from typing import Literal

import numpy as np

from fishmj.dynamics import CONTROL_PERIOD
from fishmj.errors import InputError
from fishmj.paper import paper
from fishmj.params import TABLE1, FishParams

Role = Literal["leader", "follower"]


def action_bounds(role: Role) -> tuple[np.ndarray, np.ndarray]:
    """(low, high) of (tau_u, tau_r): Sec. 3.1.2, leader 0-6 N, follower 0-8 N, +-6 N m."""
    lim = paper()["actions"]
    if role not in ("leader", "follower"):
        raise InputError(f"role={role!r}: expected 'leader' or 'follower'")
    thrust = lim["leader_thrust"] if role == "leader" else lim["follower_thrust"]
    moment = lim["yaw_moment"]
    return np.array([thrust[0], moment[0]]), np.array([thrust[1], moment[1]])


@dataclass
class StepStats:
    """What one control step cost and how it ended."""

    solve_time_s: float
    iterations: int = 0
    status: str = "ok"  # "ok", or why a fallback was used


class Controller(ABC):
    """Maps the observed fish state (6,) and its target point (2,) to (tau_u, tau_r).

    ``act`` validates inputs, times the step, clips to the role's bounds and records a
    :class:`StepStats`; subclasses implement ``_act`` (and may fill ``_last_iterations`` /
    ``_last_status``).
    """

    name: str = "controller"

    def __init__(
        self, role: Role = "follower", params: FishParams = TABLE1, dt: float = CONTROL_PERIOD
    ):
        self.role = role
        self.params = params
        self.dt = float(dt)
        self.low, self.high = action_bounds(role)
        self.stats: list[StepStats] = []
        self._last_iterations = 0
        self._last_status = "ok"
        self.leader: np.ndarray | None = None  # the leader's state of the current act()

    def reset(self) -> None:
        """Forget the previous episode (warm starts, filters, statistics)."""
        self.stats = []

    def act(
        self, state: np.ndarray, target: np.ndarray, leader: np.ndarray | None = None
    ) -> np.ndarray:
        """(tau_u, tau_r) for the fish at ``state`` steering to ``target``; ``leader`` is the
        observed state (6,) of the fish it follows where the task has one (kept in ``leader``
        for controllers that use it, PDDPG's ``leader`` observation; None: no leader)."""
        state = np.asarray(state, dtype=float).reshape(-1)
        target = np.asarray(target, dtype=float).reshape(-1)
        if state.shape != (6,) or not np.all(np.isfinite(state)):
            raise InputError(f"{self.name}: state must be 6 finite numbers, got {state.tolist()}")
        if target.shape != (2,) or not np.all(np.isfinite(target)):
            raise InputError(f"{self.name}: target must be 2 finite numbers, got {target.tolist()}")
        if leader is not None:
            leader = np.asarray(leader, dtype=float).reshape(-1)
            if leader.shape != (6,) or not np.all(np.isfinite(leader)):
                raise InputError(
                    f"{self.name}: leader must be 6 finite numbers, got {leader.tolist()}"
                )
        self.leader = leader
        self._last_iterations, self._last_status = 0, "ok"
        t0 = time.perf_counter()
        action = np.asarray(self._act(state, target), dtype=float)
        elapsed = time.perf_counter() - t0
        if not np.all(np.isfinite(action)):
            action, self._last_status = np.array([self.low[0], 0.0]), "nonfinite-action"
        self.stats.append(StepStats(elapsed, self._last_iterations, self._last_status))
        return np.clip(action, self.low, self.high)

    @abstractmethod
    def _act(self, state: np.ndarray, target: np.ndarray) -> np.ndarray: ...

    def summary(self) -> dict[str, float]:
        """Median / p95 solve time (ms), mean iterations and the number of non-ok steps."""
        if not self.stats:
            return {"steps": 0}
        t = np.array([s.solve_time_s for s in self.stats]) * 1e3
        return {
            "steps": len(self.stats),
            "median_ms": float(np.median(t)),
            "p95_ms": float(np.percentile(t, 95)),
            "mean_iterations": float(np.mean([s.iterations for s in self.stats])),
            "fallbacks": int(sum(s.status != "ok" for s in self.stats)),
        }
