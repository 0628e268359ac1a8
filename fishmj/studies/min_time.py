"""The fewest control steps to a fix-point: a minimum-time optimal control problem on the analytic
model, the ceiling against which leader controllers are judged.

The suite pays a leader for reaching its target sooner, so how close a controller is to the
fastest possible approach says how much any learned policy could still gain. For a step count N
the OCP asks for actions within the role's bounds (leader: thrust 0-6 N, moment +-6 N m, held
over each 0.1 s period, the analytic model's RK4 step as the suite's
``analytic`` plant takes it) whose state after N periods lies within ``radius`` of the target.
IPOPT solves it warm-started from a recorded trajectory (a controller's own episode, stretched to
N periods); N goes down one at a time from that episode's length until a solve fails. The
answer is the fewest steps IPOPT found a trajectory for: a local solver, so a bound from above on
the true minimum, and a measured one (the caller names the warm start).
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from fishmj.controllers.base import Role, action_bounds
from fishmj.dynamics import CONTROL_PERIOD, rk4_step


def reaches(
    n: int,
    warm_states: np.ndarray,
    warm_actions: np.ndarray,
    target: np.ndarray,
    radius: float,
    role: Role = "leader",
    dt: float = CONTROL_PERIOD,
) -> bool:
    """Whether IPOPT finds ``n`` periods of actions within ``role``'s bounds taking
    ``warm_states[0]`` to within ``radius`` of ``target``, starting from the recorded (T+1, 6)
    states and (T, 2) actions resampled to ``n`` periods."""
    low, high = action_bounds(role)
    opti = ca.Opti()
    x = opti.variable(6, n + 1)
    u = opti.variable(2, n)
    opti.subject_to(x[:, 0] == warm_states[0])
    for k in range(n):
        opti.subject_to(x[:, k + 1] == rk4_step(x[:, k], u[:, k], dt=dt))
    for i in range(2):
        opti.subject_to(opti.bounded(low[i], u[i, :], high[i]))
    opti.subject_to(ca.sumsqr(x[:2, n] - target) <= radius**2)
    opti.minimize(ca.sumsqr(x[:2, n] - target))
    t = len(warm_actions)
    idx = np.linspace(0, t, n + 1).round().astype(int)
    opti.set_initial(x, warm_states[idx].T)
    opti.set_initial(u, warm_actions[np.minimum(idx[:-1], t - 1)].T)
    opti.solver("ipopt", {"print_time": False}, {"print_level": 0, "max_iter": 3000, "sb": "yes"})
    try:
        opti.solve()
    except RuntimeError:
        return False
    return True


def fewest_steps(
    warm_states: np.ndarray,
    warm_actions: np.ndarray,
    target: np.ndarray,
    radius: float,
    role: Role = "leader",
) -> int:
    """The fewest periods IPOPT reaches the target in, going down from the warm trajectory's
    own length (which reaches it) until a solve fails."""
    n = len(warm_actions)
    while n > 1 and reaches(n - 1, warm_states, warm_actions, target, radius, role):
        n -= 1
    return n
