"""The controller interface every controller (PDDPG, NMPC, LOS) implements."""

from __future__ import annotations

import time
from abc import ABC, abstractmethod
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from fishmj.actuators import Role, action_bounds
from fishmj.controllers.adapt import OnlineEstimator
from fishmj.dynamics import CONTROL_PERIOD
from fishmj.errors import InputError
from fishmj.params import TABLE1, FishParams


@dataclass
class StepStats:
    """What one control step cost and how it ended."""

    solve_time_s: float
    iterations: int = 0
    status: str = "ok"  # "ok", or why a fallback was used


class Controller(ABC):
    """A controller for one fish: its observed state and target point in, (tau_u, tau_r) out.

    The contract (the one a user's own controller implements, ``docs/interfaces.md``):

    * **Override** :meth:`control` ``(state, target) -> (tau_u, tau_r)``: ``state`` is the
      fish's observed ``(x, y, phi, u, v, r)`` (m, rad, m/s, rad/s; world frame for x, y, phi,
      body frame for u, v, r), ``target`` its current target point ``(x_g, y_g)`` in m (a
      follower's: its eq (1) point). It returns the thrust in N and the yaw moment in N m.
    * **Also there while it runs:** ``self.role`` (``"leader"`` or ``"follower"``),
      ``self.low`` / ``self.high`` (the role's action bounds: thrust 0-6 N for a leader, 0-8 N
      for a follower, moment +-6 N m), ``self.dt`` (the 0.1 s control period), ``self.params``
      (Table 1), ``self.leader`` (the observed state of the fish it follows on school tasks,
      else None) and ``self.task_observation`` (the fish's whole task observation of this step as a
      dict of arrays, ``state``, ``target``, ``error``, ``normalised``, ``reward_terms`` and on
      school tasks ``leader``; None when called outside a task).
    * :meth:`reset` is called before every episode; a controller with memory overrides it and
      calls ``super().reset()``.
    * Callers use :meth:`act`, which checks the inputs (an InputError naming the bad one),
      times the step, replaces a non-finite action by full thrust ahead, clips the action to
      the role's bounds and records a :class:`StepStats` (``summary()``).

    A model-based controller with ``+adapt`` sets ``estimator``
    (:mod:`fishmj.controllers.adapt`): every accepted state and recorded action feed it, and
    :meth:`water_current` and :meth:`model_params` are its estimates for the controller's model.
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
        self.task_observation: dict[str, np.ndarray] | None = None  # this step's, per fish
        self.estimator: OnlineEstimator | None = None  # +adapt

    @classmethod  # noqa: B027 (no option of the base class cannot take effect)
    def check_arguments(cls, role: Role, **kwargs) -> None:
        """InputError when constructor arguments ``kwargs`` for a fish of ``role`` set an option
        that cannot take effect; cheap, so a spec is checked before anything is built."""

    def reset(self) -> None:
        """Forget the previous episode (warm starts, filters, statistics, the last action)."""
        self.stats = []
        self.applied = np.zeros(2)
        if self.estimator is not None:
            self.estimator.reset()

    def water_current(self) -> np.ndarray | None:
        """The estimated water current (2,) for the model (None: no ``+adapt``, still water)."""
        return None if self.estimator is None else self.estimator.current

    def model_params(self) -> FishParams:
        """The model's parameters: ``params``, scaled by the estimate with ``+adapt=full``."""
        return self.params if self.estimator is None else self.estimator.params

    def memory(self) -> np.ndarray:
        """What the controller carries from one step to the next that changes its actions, as
        a flat float array (empty: nothing), for checkpoints of runs it acts in; here the
        estimator's, if any."""
        return np.zeros(0) if self.estimator is None else self.estimator.memory()

    def restore(self, memory: np.ndarray) -> None:
        """Take back a :meth:`memory` (after :meth:`reset`)."""
        if self.estimator is not None:
            self.estimator.restore(memory)
        elif np.size(memory):
            raise InputError(f"{self.name}: carries no memory, got {np.size(memory)} numbers")

    def act(
        self, state: np.ndarray, target: np.ndarray, leader: np.ndarray | None = None
    ) -> np.ndarray:
        """(tau_u, tau_r) for the fish at ``state`` steering to ``target``; ``leader`` is the
        observed state (6,) of the fish it follows where the task has one (kept in ``leader``
        for controllers that use it, PDDPG's ``leader`` observation; None: no leader)."""
        state, target = self._accept(state, target, leader)
        t0 = time.perf_counter()
        action = self.control(state, target)
        return self._record(action, time.perf_counter() - t0)

    @classmethod
    def act_group(
        cls,
        controllers: Sequence[Controller],
        states: np.ndarray,
        targets: np.ndarray,
        leaders: Sequence[np.ndarray | None],
    ) -> np.ndarray:
        """Actions (n, 2) of n controllers of this class for their fish (``leaders``: each one's
        leader state or None), the same as their ``act`` one by one (which this default does);
        a class whose controllers can act together in one vectorised pass overrides it."""
        return np.stack(
            [c.act(s, t, lead) for c, s, t, lead in zip(controllers, states, targets, leaders)]
        )

    def _accept(
        self, state: np.ndarray, target: np.ndarray, leader: np.ndarray | None
    ) -> tuple[np.ndarray, np.ndarray]:
        """``act``'s inputs checked (InputError naming the bad one) and as float arrays; the
        leader is kept in ``leader`` and the step's iteration count and status are cleared."""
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
        if self.estimator is not None:
            self.estimator.observe(state)
        return state, target

    def _record(self, action: np.ndarray, elapsed: float) -> np.ndarray:
        """The action :meth:`control` chose, within the role's bounds (a non-finite one replaced by
        full thrust ahead): the one clip of a controller's action, kept in ``applied``, with its
        :class:`StepStats`."""
        action = np.asarray(action, dtype=float)
        if not np.all(np.isfinite(action)):
            action, self._last_status = np.array([self.low[0], 0.0]), "nonfinite-action"
        self.stats.append(StepStats(elapsed, self._last_iterations, self._last_status))
        action = np.clip(action, self.low, self.high)
        self.applied = action.copy()
        if self.estimator is not None:
            self.estimator.applied(action)
        return action

    @abstractmethod
    def control(self, state: np.ndarray, target: np.ndarray) -> np.ndarray:
        """(tau_u, tau_r) in N and N m for the fish at ``state`` (6,) steering to ``target``
        (2,), both checked finite; :meth:`act` clips the result to the role's bounds."""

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


def act_all(
    controllers: Sequence[Controller],
    states: np.ndarray,
    targets: np.ndarray,
    leaders: Sequence[np.ndarray | None] | None = None,
) -> np.ndarray:
    """Actions (n, 2) of n controllers for their fish: those of one class act together
    (:meth:`Controller.act_group`), the rows in the controllers' order."""
    out = np.empty((len(controllers), 2))
    leaders = [None] * len(controllers) if leaders is None else leaders
    by_class: dict[type, list[int]] = {}
    for i, c in enumerate(controllers):
        by_class.setdefault(type(c), []).append(i)
    for cls, idx in by_class.items():
        out[idx] = cls.act_group(
            [controllers[i] for i in idx],
            np.asarray(states)[idx],
            np.asarray(targets)[idx],
            [leaders[i] for i in idx],
        )
    return out
