"""Several fish, one controller each: a school's followers acting in one control period.

NMPC controllers with equal settings share one compiled solver (the condensed solver's C
functions, or one cached CasADi nlpsol), so a group of n followers costs one compilation and n
warm-started solves per period, each fish keeping its own warm start. Solving the followers in
one call does not pay here: one batched NLP of 8 decoupled fish under sqpmethod + qrqp stalled
("search direction becomes too small", 0.05-20 s a solve); the condensed solver's functions
already cost ~1 us a call through CasADi's buffers, so batching calls saves nothing; and a
version of its Newton loop vectorised over the fish (all box QPs in one batched solve per
iteration) made a one-fish solve 1.6x slower (numpy's overhead on stacked arrays), which
rules it out as the one code path. PDDPG followers of one policy do act in one vectorised pass
(:meth:`fishmj.controllers.pddpg.PDDPGController.act_group`, the same numbers as one by one).
``benchmarks/bench_nmpc.py`` and ``benchmarks/bench_school.py`` report the period cost.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from fishmj.controllers import make_controller
from fishmj.controllers.base import Controller, Role, act_all
from fishmj.errors import InputError


class ControllerGroup:
    """n controllers acting on (n, 6) states and (n, 2) targets."""

    def __init__(self, controllers: Sequence[Controller]):
        if not controllers:
            raise InputError("controllers: expected at least one")
        self.controllers = list(controllers)

    @classmethod
    def of(cls, name: str, n: int, role: Role = "follower", **kwargs) -> ControllerGroup:
        """``n`` controllers called ``name`` for ``role``, built with the same ``kwargs``."""
        if int(n) != n or n < 1:
            raise InputError(f"n={n}: expected an integer >= 1")
        return cls([make_controller(name, role, **kwargs) for _ in range(int(n))])

    def __len__(self) -> int:
        return len(self.controllers)

    def reset(self) -> None:
        for c in self.controllers:
            c.reset()

    def act(
        self, states: np.ndarray, targets: np.ndarray, leader: np.ndarray | None = None
    ) -> np.ndarray:
        """Actions (n, 2) for every fish's state and target; ``leader``: the state (6,) of the
        fish they follow, if any (see :meth:`Controller.act`)."""
        states = np.asarray(states, dtype=float)
        targets = np.asarray(targets, dtype=float)
        n = len(self.controllers)
        if states.shape != (n, 6) or targets.shape != (n, 2):
            raise InputError(
                f"states {states.shape} and targets {targets.shape}: expected ({n}, 6) and ({n}, 2)"
            )
        return act_all(self.controllers, states, targets, [leader] * n)

    def period_times_s(self) -> np.ndarray:
        """Solve time of every control period so far: the sum over the group's fish."""
        return np.sum([[st.solve_time_s for st in c.stats] for c in self.controllers], axis=0)
