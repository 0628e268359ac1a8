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

A plant without a CasADi model (``mujoco``) gets :func:`search_fewest_steps` instead: the
cross-entropy method over the first periods' actions (open loop, warm-started from a recorded
episode's), a controller steering after them (the LOS autopilot in the leader-speed study),
rolled out in that plant. Any run it finds is a run the plant allows, so its fewest steps are
again a measured bound from above on the minimum.
"""

from __future__ import annotations

import math

import casadi as ca
import numpy as np

from fishmj.controllers.base import Controller, Role, action_bounds
from fishmj.dynamics import CONTROL_PERIOD, rk4_step
from fishmj.plants import Plant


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


def arrival_time(
    plant: Plant,
    start: np.ndarray,
    prefix: np.ndarray,
    target: np.ndarray,
    radius: float,
    tail: Controller,
    limit: int,
) -> float:
    """Periods until ``plant``, reset to ``start`` (6,), driven by the actions ``prefix`` (H, 2)
    and then by ``tail``, first lies within ``radius`` of ``target``, interpolated within the
    arrival period (k - 1 plus the share of that period's approach it needed, so that of two
    runs arriving in the same period the one nearer to arriving a period sooner ranks first);
    ``limit`` plus the closest distance's excess when it does not arrive within ``limit``."""
    state = np.asarray(start, dtype=float)
    d_prev = closest = float(np.hypot(*(state[:2] - target)))
    if d_prev < radius:
        return 0.0
    plant.reset(state[None])
    tail.reset()
    for k in range(1, limit + 1):
        a = prefix[k - 1] if k <= len(prefix) else tail.act(state, target)
        state = plant.step(np.asarray(a)[None])[0]
        d = float(np.hypot(*(state[:2] - target)))
        if d < radius:
            return k - 1 + (d_prev - radius) / (d_prev - d)
        closest, d_prev = min(closest, d), d
    return limit + closest - radius


def search_fewest_steps(
    plant: Plant,
    start: np.ndarray,
    warm_prefix: np.ndarray,
    target: np.ndarray,
    radius: float,
    tail: Controller,
    limit: int,
    iterations: int = 40,
    samples: int = 64,
    elites: int = 8,
    sigma: float = 0.25,
    seed: int = 0,
) -> tuple[int, np.ndarray]:
    """The fewest periods (and the prefix giving them) the cross-entropy method finds taking
    ``plant`` from ``start`` to within ``radius`` of ``target`` with an open-loop prefix of
    actions and then ``tail`` steering (:func:`arrival_time`). Each iteration draws ``samples``
    prefixes within ``tail``'s role's bounds around a mean (first ``warm_prefix``) with a
    per-entry std (first ``sigma`` times the bounds' range); the ``elites`` earliest arrivals set
    the next mean and std, and the best prefix so far is always among the draws, so the answer
    is never later than the warm prefix's."""
    low, high = tail.low, tail.high
    rng = np.random.default_rng(seed)
    mean = np.clip(np.asarray(warm_prefix, dtype=float), low, high)
    std = np.broadcast_to(sigma * (high - low), mean.shape).copy()
    best = mean.copy()
    best_time = arrival_time(plant, start, best, target, radius, tail, limit)
    for _ in range(iterations):
        draws = np.clip(mean + std * rng.standard_normal((samples, *mean.shape)), low, high)
        draws[0] = best
        times = np.array(
            [arrival_time(plant, start, a, target, radius, tail, limit) for a in draws]
        )
        order = np.argsort(times)
        if times[order[0]] < best_time:
            best, best_time = draws[order[0]].copy(), float(times[order[0]])
        top = draws[order[:elites]]
        mean, std = top.mean(0), top.std(0) + 1e-3
    return math.ceil(best_time), best
