"""The PDDPG controller: a trained actor (a policy ``.npz``) mapping eq (9)'s state to torques.

The default policies are the shipped ones, ``policies/leader_np5.npz`` (fix-point episodes, the
paper's state) and ``policies/follower_np5.npz`` (follow episodes, the ``target_velocity``
observation, predicted transitions moving the target along its velocity; the paper-faithful
follower is ``policies/follower_np5_paper.npz``; see ``policies/README.md``). The observation is
the one the policy records (``observation`` meta): for every one but ``paper`` the
controller estimates the target's velocity from successive targets exactly as the trainer did.
d_max follows eq (8): it is re-taken as the distance from the fish to the target whenever the
target point changes (Sec. 3.1.1, "dynamically updating the target point"), unless the policy or
the caller holds it (a follower's held d_max, 6 m in Sec. 4.2.3).

``predict_at_test`` is the test-time use of the predicted state (Sec. 3.1.4): when |r| exceeds
the policy's yaw-rate threshold, the actor is fed the analytic model's state N_p steps ahead
from the current state with the previous action held (the action to be chosen is not known
yet), towards the current target (``predict_target="hold"``, default) or that target moved
along its estimated velocity for the same N_p periods (``"velocity"``), whatever rule the policy
was trained with (its ``predict_target`` meta): a follower trained with ``velocity`` pointed
better at its eq (1) point with ``hold`` at test time (the score measures the bearing to where
the point is, not where it will be; docs/choices.md).
Default on: without it the fish overshoots the circle's point 0.3 m ahead and loops back; the
model card's checks measure both (``policies/README.md``).

``adapt`` (``"full"``, the default; ``pddpg+adapt=current`` the current alone,
``pddpg+adapt=off`` the paper's fixed model; chosen because it measured better under mismatch
and the same in still water, docs/choices.md): the test-time prediction steps the analytic
model, its inertias scaled by the estimated mass scale, in the water current that
:mod:`fishmj.controllers.adapt` estimates from the fish's own motion (still water and Table 1
until the estimate moves off them; each fish its own estimate), and the actor sees its target
relative to that water: a policy that sees the target's velocity gets it minus the current (a
follower then points at its eq (1) point and swims the water speed it needs), eq (9)'s pair (the
leader) is steered upstream of its waypoint by the drift over the time to reach it
(:func:`~fishmj.controllers.pddpg.observation.upstream_target`), so the school holds together
in a current (experiments/online_estimation/README.md).

``distance_lead`` (control periods; default N_p for a policy that sees the target's velocity,
i.e. one trained on moving targets, 0 for eq (9)'s ``paper`` pair): once the fish is more than
0.3 m from its target (ramping to full at 0.5 m, ``observation.LEAD_RAMP_M``), the actor's d~
is taken to the target that many periods ahead along its estimated velocity and its phi~ to
where the target is, so a follower that has fallen behind thrusts for where its eq (1) point
will be and steers for where it is: without it the follower trails its point
(experiments/distance_lead/README.md; docs/choices.md).
"""

from __future__ import annotations

import math
import time
from collections.abc import Sequence
from functools import lru_cache
from pathlib import Path

import numpy as np

from fishmj.controllers.adapt import adapt_mode, make_estimator
from fishmj.controllers.base import Controller, Role
from fishmj.controllers.pddpg.observation import (
    PREDICT_TARGETS,
    TargetVelocity,
    lead_distance,
    observe_as,
    predict,
    predicted_target,
    to_torques,
    upstream_target,
)
from fishmj.controllers.pddpg.policy import load_policy
from fishmj.dynamics import CONTROL_PERIOD
from fishmj.errors import InputError
from fishmj.features import d_max_from_start
from fishmj.params import TABLE1, FishParams
from fishmj.resources import data_path

POLICY_DIR = data_path("policies")


def default_policy(role: Role) -> Path:
    """The shipped N_p = 5 policy of ``role``."""
    return POLICY_DIR / f"{role}_np5.npz"


def _float64_layers(path: Path) -> tuple[tuple[np.ndarray, ...], dict]:
    """A policy's layers in float64, read-only and shared by every controller of the same file
    (as it is on disk now), and a copy of its meta: a school of 64 followers, or a trainer's six
    leaders, then read one ~1 MB copy of the 400 x 300 layer, which stays in cache, instead of
    one each (their actions are the same numbers either way)."""
    stat = path.stat() if path.is_file() else None
    key = (str(path.resolve()), stat.st_mtime_ns, stat.st_size) if stat else (str(path), 0, 0)
    layers, meta = _load_float64(*key)
    return layers, dict(meta)


@lru_cache(maxsize=32)
def _load_float64(path: str, mtime_ns: int, size: int) -> tuple[tuple[np.ndarray, ...], dict]:
    layers, meta = load_policy(path)
    # float64 once: the observation is float64, and a float32 weight would be cast on every
    # matmul (the same exact cast, so the same actions, at ~3x the cost of the product)
    out = tuple(w.astype(np.float64) for w in layers)
    for w in out:
        w.flags.writeable = False
    return out, meta


class PDDPGController(Controller):
    """Acts with the actor of ``policy`` (default: the shipped policy of ``role``)."""

    name = "pddpg"

    def __init__(
        self,
        role: Role = "follower",
        policy: str | Path | None = None,
        predict_at_test: bool = True,
        d_max: float | None = None,
        predict_target: str = "hold",
        distance_lead: float | None = None,
        adapt: bool | str = "full",
        params: FishParams = TABLE1,
        dt: float = CONTROL_PERIOD,
    ):
        super().__init__(role, params, dt)
        self.adapt = adapt_mode(adapt, on="full")
        self.estimator = make_estimator(self.adapt, self.params, self.dt)
        if predict_target not in PREDICT_TARGETS:
            raise InputError(
                f"predict_target={predict_target!r}: expected one of {', '.join(PREDICT_TARGETS)}"
            )
        self.predict_target = predict_target
        if policy is not None and not isinstance(policy, str | Path):
            raise InputError(f"policy={policy!r}: expected the path of a policy .npz")
        self.policy_path = Path(policy) if policy is not None else default_policy(role)
        self.layers, self.meta = _float64_layers(self.policy_path)
        held = float(self.meta["d_max"])
        self.fixed_d_max = d_max if d_max is not None else (None if math.isnan(held) else held)
        self.n_p = int(self.meta["n_p"])
        self.yaw_threshold = math.radians(float(self.meta["yaw_rate_threshold_deg_s"]))
        self.predict_at_test = predict_at_test
        self.observation = str(self.meta["observation"])
        if distance_lead is not None and not (math.isfinite(distance_lead) and distance_lead >= 0):
            raise InputError(f"distance_lead={distance_lead}: expected control periods >= 0")
        moving = self.observation != "paper"  # trained on moving targets: it sees their velocity
        self.distance_lead = (self.n_p if moving else 0) if distance_lead is None else distance_lead
        self._velocity = TargetVelocity(self.dt)
        self.reset()

    def reset(self) -> None:
        super().reset()
        self._target: np.ndarray | None = None
        self._d_max = 1.0
        self._velocity.reset()

    def memory(self) -> np.ndarray:
        """(d_max, last tau_u, tau_r, target x, y, the velocity estimator's previous target
        x, y); NaN for a target not seen yet; then the current estimator's, with ``adapt``."""
        nan2 = (np.nan, np.nan)
        target = nan2 if self._target is None else self._target
        prev = nan2 if self._velocity.previous is None else self._velocity.previous
        own = np.array([self._d_max, *self.applied, *target, *prev], dtype=float)
        return np.concatenate([own, super().memory()])

    def restore(self, memory: np.ndarray) -> None:
        m = np.asarray(memory, dtype=float)
        n = 7 + super().memory().size
        if m.shape != (n,):
            raise InputError(f"pddpg memory: expected {n} numbers, got shape {m.shape}")
        self._d_max, self.applied = float(m[0]), m[1:3].copy()
        self._target = None if np.isnan(m[3]) else m[3:5].copy()
        self._velocity.previous = None if np.isnan(m[5]) else m[5:7].copy()
        super().restore(m[7:])

    def network_action(self, obs: np.ndarray) -> np.ndarray:
        """The actor's tanh output in [-1, 1]^2 for normalised observations (..., obs_dim).
        Each row is its own vector-matrix product (a stacked ``(1, in) @ (in, out)``), so a
        fish acting in a group gets the numbers it gets alone."""
        x = np.asarray(obs)[..., None, :]
        n = len(self.layers) // 2
        for i in range(n):
            x = x @ self.layers[2 * i] + self.layers[2 * i + 1]
            if i < n - 1:
                x = np.maximum(x, 0.0)
        return np.tanh(x[..., 0, :])

    def control(self, state: np.ndarray, target: np.ndarray) -> np.ndarray:
        return _act_rows([self], state[None], target[None])[0]

    @classmethod
    def act_group(
        cls,
        controllers: Sequence[Controller],
        states: np.ndarray,
        targets: np.ndarray,
        leaders: Sequence[np.ndarray | None],
    ) -> np.ndarray:
        """Controllers of one policy file with the same settings act in one vectorised pass
        (one matrix product per layer for the whole school; benchmarks/bench_school.py), each
        with its own memory, the same numbers as one by one; others act one by one."""
        first = controllers[0]
        if len(controllers) == 1 or any(c._settings != first._settings for c in controllers):
            return super().act_group(controllers, states, targets, leaders)
        accepted = [c._accept(*row) for c, *row in zip(controllers, states, targets, leaders)]
        t0 = time.perf_counter()
        rows = _act_rows(
            list(controllers),
            np.array([a[0] for a in accepted]),
            np.array([a[1] for a in accepted]),
        )
        elapsed = (time.perf_counter() - t0) / len(controllers)
        return np.stack([c._record(a, elapsed) for c, a in zip(controllers, rows)])

    @property
    def _settings(self) -> tuple:
        """What controllers must share to act together: the policy and how it is used."""
        return (
            id(self.layers),
            self.meta,
            self.role,
            self.params,
            self.dt,
            self.predict_at_test,
            self.predict_target,
            self.distance_lead,
            self.adapt,
        )


def _act_rows(ctrls: list[PDDPGController], states: np.ndarray, targets: np.ndarray) -> np.ndarray:
    """Torques (n, 2) of controllers ``ctrls`` (one policy and settings: ``_settings``) for
    states (n, 6) and targets (n, 2), each keeping its memory (target velocity, eq (8)'s d_max,
    the last action): Sec. 3.1.4's test-time prediction for the fish turning faster than the
    threshold, eq (9), the distance lead, the actor."""
    c = ctrls[0]
    velocity = np.array([k._velocity.update(t) for k, t in zip(ctrls, targets)])
    for k, state, target in zip(ctrls, states, targets):
        if k._target is None or not np.array_equal(target, k._target):
            k._target = target.copy()
            k._d_max = k.fixed_d_max or d_max_from_start(state[:2], target)
    d_max = np.array([k._d_max for k in ctrls])
    seen, seen_target = states.copy(), targets.copy()
    turning = np.abs(states[:, 5]) > c.yaw_threshold if c.predict_at_test and c.n_p > 0 else []
    for i in np.flatnonzero(turning):  # one fish at a time: the one-fish RK4 path's numbers
        k = ctrls[i]  # its own current estimate (+adapt; None: still water)
        params, water = k.model_params(), k.water_current()
        seen[i] = predict(states[i], k.applied, c.n_p, params, c.dt, water)
        seen_target[i] = predicted_target(targets[i], velocity[i], c.n_p, c.predict_target, c.dt)
    if c.estimator is not None:  # +adapt: the target relative to the water
        seen_target, velocity = _in_water(ctrls, seen, seen_target, velocity)
    obs = observe_as(c.observation, seen, seen_target, d_max, velocity)
    if c.distance_lead:
        obs = lead_distance(obs, seen, seen_target, velocity, d_max, c.distance_lead, c.dt)
    return to_torques(
        c.network_action(obs), float(c.meta["thrust_half_range"]), float(c.meta["moment_limit"])
    )


def _in_water(
    ctrls: list[PDDPGController], states: np.ndarray, targets: np.ndarray, velocity: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """The targets and their velocities that controllers with ``+adapt`` act on, in the
    frame of the water each estimates: a policy that sees the target's velocity gets it
    relative to the water (target velocity - c, as in still water), one that does not (eq (9)'s
    pair: the leader) steers for its target upstream by the drift (:func:`upstream_target`,
    at its top speed through the water in the model)."""
    water = np.array([k.water_current() for k in ctrls])
    if ctrls[0].observation != "paper":
        return targets, velocity - water
    speed = np.array([k.high[0] / k.model_params().d11 for k in ctrls])
    return upstream_target(states, targets, water, speed), velocity
