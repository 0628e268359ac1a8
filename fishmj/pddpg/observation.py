"""What the PDDPG agent sees and does, shared by training and the test-time controller.

* the observation is eq (9)'s ``(d~_sg, phi~_sg)`` of a full state and a target;
* the action is the tanh output in [-1, 1]^2 scaled to ``(tau_u, tau_r)`` with the bilateral
  thrust correction of Sec. 3.1.2 (leader: ``3 a0 + 3`` in 0-6 N, follower: ``4 a0 + 4`` in
  0-8 N; moment ``6 a1`` N m);
* the predictor is the analytic model (eqs 2-7, ``fishmj.dynamics.rk4_step``) run N_p control
  periods from the plant's full state with the action held (eq 11), whatever plant acts.
"""

from __future__ import annotations

import numpy as np

from fishmj.dynamics import CONTROL_PERIOD, rk4_step
from fishmj.features import normalised_state
from fishmj.geometry import target_error
from fishmj.params import TABLE1, FishParams


def observe(states: np.ndarray, targets: np.ndarray, d_max: np.ndarray | float) -> np.ndarray:
    """Eq (9) normalised (d~, phi~) of ``states`` (..., 6) towards ``targets`` (..., 2)."""
    d_sg, phi_sg = target_error(states, targets)
    return normalised_state(d_sg, phi_sg, d_max)


def to_torques(a: np.ndarray, thrust_half_range: float, moment_limit: float) -> np.ndarray:
    """Network action (..., 2) in [-1, 1] -> (tau_u, tau_r) with the bilateral thrust shift."""
    a = np.asarray(a, float)
    return np.stack(
        [thrust_half_range * (a[..., 0] + 1.0), moment_limit * a[..., 1]], axis=-1
    )


def predict(state: np.ndarray, torques: np.ndarray, n_steps: int, params: FishParams = TABLE1,
            dt: float = CONTROL_PERIOD) -> np.ndarray:
    """Analytic-model state after ``n_steps`` control periods with ``torques`` held (eq 11)."""
    for _ in range(n_steps):
        state = rk4_step(state, torques, params, dt)
    return state
