"""``+adapt``: an online estimate of the water current from the fish's own motion.

The model is the analytic fish in a constant world-frame current c = (c_x, c_y)
(:mod:`fishmj.dynamics`, ``current=``). Every control period the estimator compares the state
the fish observes with the model's one-period prediction from the previous observed state
under the action the controller applied, at the present estimate. The residual of
(x, y, u, v) is linear in c to first order (its Jacobian by finite differences: two more RK4
steps), and the estimate is the exponentially weighted least-squares fit of c over about
``window`` periods (forgetting factor 1 - 1/window, recursive: a 2 x 2 information matrix and
vector), with a weak prior at zero (``PRIOR``) that holds it there before the first periods.

What it sees. A current moves the ground velocity towards c at the damping rate
(d11 / m11 = 1.7 / s), so one period's residual of (u, v) carries about 0.17 c, and the
position's 20 times less; sensor noise on successive observations mostly cancels in the sum
over the window. It uses only the fish's own states and actions, so a target switch does not
disturb it; a residual beyond ``RESIDUAL_CAP`` (a collision, a wall) is cut to that size. The
plant's other mismatch (quadratic drag, lag) that the model lacks shows up as a slowly turning
"current": an offset-free disturbance estimate, as in offset-free MPC.
"""

from __future__ import annotations

import numpy as np

from fishmj.dynamics import CONTROL_PERIOD, rk4_step
from fishmj.errors import InputError
from fishmj.params import TABLE1, FishParams

WINDOW = 25  # control periods (2.5 s): the effective length of the weighted fit
PRIOR = 1e-2  # information of the zero prior, against ~0.06 per period of data
RESIDUAL = [0, 1, 3, 4]  # (x, y, u, v): the state components fitted
RESIDUAL_CAP = 0.1  # m or m/s per period: a larger residual component is cut to this
_DELTA = 1e-3  # m/s: finite-difference step of the Jacobian
_MEMORY = 13  # information (3), vector (2), previous state (6) and action (2)


class CurrentEstimator:
    """The recursive least-squares estimate of the water current (module docstring).

    Call :meth:`observe` with each observed state before acting and :meth:`applied` with the
    action taken; :attr:`current` is the estimate (2,), world frame, m/s."""

    def __init__(
        self, params: FishParams = TABLE1, dt: float = CONTROL_PERIOD, window: float = WINDOW
    ):
        if not window >= 1:
            raise InputError(f"adapt window={window}: expected >= 1 control period")
        self.params, self.dt = params, float(dt)
        self.forget = 1.0 - 1.0 / float(window)
        self.reset()

    def reset(self) -> None:
        self.information = np.zeros((2, 2))
        self.vector = np.zeros(2)
        self.current = np.zeros(2)
        self._previous: np.ndarray | None = None
        self._action: np.ndarray | None = None

    def observe(self, state: np.ndarray) -> None:
        """Take the state observed now; with a previous state and its action, update the fit."""
        state = np.asarray(state, dtype=float)
        if self._previous is not None and self._action is not None:
            self._update(self._previous, self._action, state)
        self._previous, self._action = state.copy(), None

    def applied(self, action: np.ndarray) -> None:
        """The action applied from the last observed state (held for one period)."""
        self._action = np.asarray(action, dtype=float).copy()

    def _update(self, before: np.ndarray, action: np.ndarray, now: np.ndarray) -> None:
        """One recursive least-squares step on the residual of ``now`` against the model."""
        c = self.current

        def fitted(current: np.ndarray) -> np.ndarray:
            return rk4_step(before, action, self.params, self.dt, current=current)[RESIDUAL]

        predicted = fitted(c)
        jacobian = np.stack([(fitted(c + _DELTA * e) - predicted) / _DELTA for e in np.eye(2)], 1)
        residual = np.clip(now[RESIDUAL] - predicted, -RESIDUAL_CAP, RESIDUAL_CAP)
        self.information = self.forget * self.information + jacobian.T @ jacobian
        self.vector = self.forget * self.vector + jacobian.T @ (residual + jacobian @ c)
        self.current = np.linalg.solve(self.information + PRIOR * np.eye(2), self.vector)

    def memory(self) -> np.ndarray:
        """The fit and the last (state, action) as 13 numbers (NaN for none yet)."""
        nan = np.full(6, np.nan)
        prev = nan if self._previous is None else self._previous
        act = nan[:2] if self._action is None else self._action
        i = self.information
        return np.array([i[0, 0], i[0, 1], i[1, 1], *self.vector, *prev, *act], dtype=float)

    def restore(self, memory: np.ndarray) -> None:
        """Take back a :meth:`memory`."""
        m = np.asarray(memory, dtype=float)
        if m.shape != (_MEMORY,):
            raise InputError(f"adapt memory: expected {_MEMORY} numbers, got shape {m.shape}")
        self.information = np.array([[m[0], m[1]], [m[1], m[2]]])
        self.vector = m[3:5].copy()
        self.current = np.linalg.solve(self.information + PRIOR * np.eye(2), self.vector)
        self._previous = None if np.isnan(m[5]) else m[5:11].copy()
        self._action = None if np.isnan(m[11]) else m[11:13].copy()
