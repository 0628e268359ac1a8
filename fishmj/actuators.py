"""The fish's actuators (Sec. 3.1.2): roles, their (tau_u, tau_r) ranges and the hull's limits.

The leader thrusts 0-6 N, a follower 0-8 N, both turn with +-6 N m. The hull's own motors span
the widest of these (0-8 N, +-6 N m): MJCF ``ctrlrange`` of models/fish.xml, and what every
plant accepts.
"""

from __future__ import annotations

from typing import Literal

import numpy as np

from fishmj.errors import InputError
from fishmj.paper import paper

Role = Literal["leader", "follower"]
ROLES: tuple[Role, ...] = ("leader", "follower")


def action_bounds(role: Role) -> tuple[np.ndarray, np.ndarray]:
    """(low, high) of (tau_u, tau_r): Sec. 3.1.2, leader 0-6 N, follower 0-8 N, +-6 N m."""
    lim = paper()["actions"]
    if role not in ROLES:
        raise InputError(f"role={role!r}: expected 'leader' or 'follower'")
    thrust = lim["leader_thrust"] if role == "leader" else lim["follower_thrust"]
    moment = lim["yaw_moment"]
    return np.array([thrust[0], moment[0]]), np.array([thrust[1], moment[1]])


ACTION_LOW, ACTION_HIGH = action_bounds("follower")  # the motors' range (the widest role)


def to_physical(action: np.ndarray, low: np.ndarray, high: np.ndarray) -> np.ndarray:
    """Normalised actions (..., 2), clipped to [-1, 1], as (tau_u, tau_r) in ``[low, high]``: the
    one map from an RL agent's action to N and N m (the suite's tasks, ``sb3:`` policies)."""
    a = np.clip(np.asarray(action, dtype=float), -1.0, 1.0)
    return low + (a + 1.0) * 0.5 * (high - low)


def to_normalised(physical: np.ndarray, low: np.ndarray, high: np.ndarray) -> np.ndarray:
    """Inverse of :func:`to_physical`: (tau_u, tau_r) (..., 2) in [-1, 1], clipped there."""
    p = np.asarray(physical, dtype=float)
    return np.clip(2.0 * (p - low) / (high - low) - 1.0, -1.0, 1.0)
