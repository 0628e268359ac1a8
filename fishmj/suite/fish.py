"""Domain ``fish``: one robotic fish (leader role, thrust 0-6 N) cruising to targets.

Tasks (choices the paper leaves open are named arguments, defaults stated here):
* ``cruise``: random start pose (x, y uniform in [1, 7] m, yaw uniform) and a random target in
  [1, 7]^2 at least ``min_distance`` = 1 m away; success (episode end) at ``success_distance``
  = 0.3 m, the paper's switch distance; 30 s (the paper's 300 steps of 0.1 s). The draw is
  :func:`sample_fixpoint`, shared with PDDPG's training episodes; ``role="follower"`` gives the
  fish a follower's 0-8 N thrust (the fix-point check of follower policies).
  Its reward pays the approach: a tolerance on d_sg, 1 within ``success_distance``, falling
  linearly to 0 at ``reward_margin`` beyond it (by default the episode's start distance less the
  success distance: each metre closed pays the same), times the heading alignment (3 + cos
  phi_sg)/4; a fish that reaches the target sooner scores more.
* ``cruise_paper``: Sec. 4.2.1's case, start yaw -100 deg. The start point and target are not
  printed; we use start (2, 2), target (6, 6) (bearing 45 deg, so the fish must turn 145 deg),
  with a small start jitter (``start_jitter`` = 0.05 m, 1 deg) so seeds differ.
* ``circle``: Sec. 4.2.2's moving target: 200 points on the circle centre (4, 4), radius 2,
  followed counter-clockwise, the first 1.8 deg past (6, 4) and the last at (6, 4) (one lap),
  switching at 0.3 m; start near (6, 3) heading north
  (jitter 0.2 m, 10 deg); 45 s (about one lap at full thrust); d_max held at 6 m as in Sec. 4.2.3.
  Its reward pays following the target: a tolerance on d_sg, 1 within the target's lead
  (``follow_bound``: by default the switch distance plus the ring's point spacing, the farthest
  the target is from a fish that keeps up with it; the paper's steady distance, 0.32 m, is
  inside), 0.1 at ``follow_margin`` = 0.5 m beyond it, times a tolerance on the surge speed (1
  from ``min_speed`` = 0.1 m/s, 0.1 at rest: a fish parked just short of the target, which
  then never moves on, is not paid as following it).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from dm_control.rl import control
from dm_control.utils import containers, rewards

from fishmj import metrics
from fishmj.actuators import Role, action_bounds
from fishmj.errors import InputError
from fishmj.features import D_MAX_COOPERATIVE
from fishmj.geometry import circle_points, target_error
from fishmj.paper import paper
from fishmj.state import PHI, XY, U
from fishmj.suite.common import TargetTask, WaypointTracker
from fishmj.suite.environment import build, builds
from fishmj.suite.physics import FishPhysics
from fishmj.suite.rewards import step_reward
from fishmj.validation import (
    check_flag,
    check_integer,
    check_jitter,
    check_points,
    check_pose,
    check_positive,
    check_vector,
)

if TYPE_CHECKING:
    from fishmj.suite.episode import Episode

SUITE = containers.TaggedTasks()
TARGET_TRIES = 10_000  # draws of sample_target before it names min_distance as impossible
CIRCLE_STEADY_S = 10.0  # s: the circle's "once following" (a quarter lap, well after catching up)
APPROACH_MIN = 0.1  # m: the least margin of the cruise's approach (a start at the target)
CIRCLE_FOLLOW_MARGIN = 0.5  # m beyond the target's lead where the circle's reward is 0.1
CIRCLE_MIN_SPEED = 0.1  # m/s: from it the circle's fish is paid as moving (0.1 at rest)


def sample_start(rng, spawn_low: float = 1.0, spawn_high: float = 7.0) -> np.ndarray:
    """A start state (6,) at rest: x, y uniform in [spawn_low, spawn_high], yaw uniform in
    [-pi, pi); ``rng`` a numpy Generator or RandomState."""
    start = np.zeros(6)
    start[XY] = rng.uniform(spawn_low, spawn_high, 2)
    start[PHI] = rng.uniform(-np.pi, np.pi)
    return start


def sample_target(
    rng,
    start_xy: np.ndarray,
    spawn_low: float = 1.0,
    spawn_high: float = 7.0,
    min_target_distance: float = 1.0,
) -> np.ndarray:
    """A target (2,) uniform in [spawn_low, spawn_high]^2 at least ``min_target_distance``
    from ``start_xy`` (rejection sampling, ``TARGET_TRIES`` draws at most, then an InputError
    naming ``min_distance``, the task argument that makes the draw impossible)."""
    for _ in range(TARGET_TRIES):
        target = rng.uniform(spawn_low, spawn_high, 2)
        if np.hypot(*(target - start_xy)) >= min_target_distance:
            return target
    diagonal = np.sqrt(2.0) * (spawn_high - spawn_low)
    raise InputError(
        f"min_distance={min_target_distance:g}: no target in [{spawn_low:g}, {spawn_high:g}]^2 m "
        f"is that far from the start ({start_xy[0]:.2f}, {start_xy[1]:.2f}) in {TARGET_TRIES} "
        f"draws; expected min_distance well below the square's diagonal, {diagonal:.2f} m"
    )


def sample_fixpoint(
    rng, spawn_low: float = 1.0, spawn_high: float = 7.0, min_target_distance: float = 1.0
) -> tuple[np.ndarray, np.ndarray]:
    """A fix-point episode (start state (6,), target (2,)): ``fish/cruise``'s draw, and PDDPG's
    training episodes' and policy checks'. ``rng``: a numpy Generator or RandomState."""
    start = sample_start(rng, spawn_low, spawn_high)
    return start, sample_target(rng, start[XY], spawn_low, spawn_high, min_target_distance)


class Cruise(TargetTask):
    """Swim to one fixed target point (``role`` sets the thrust range: leader 0-6 N, follower
    0-8 N)."""

    def __init__(
        self,
        start: tuple[float, float, float] | None = None,
        target: tuple[float, float] | None = None,
        start_jitter: tuple[float, float] = (0.0, 0.0),
        min_distance: float = 1.0,
        success_distance: float = 0.3,
        terminate_on_success: bool = True,
        role: Role = "leader",
        reward_margin: float | None = None,
        random=None,
    ):
        action_bounds(role)  # validates the role
        super().__init__([role], [0], success_distance=success_distance, random=random)
        self.approach_margin = (
            None if reward_margin is None else check_positive("reward_margin", reward_margin)
        )
        self.start = None if start is None else check_pose("start", start)
        self.fixed_target = None if target is None else check_points("target", [target])[0]
        self.start_jitter = check_jitter(start_jitter)
        self.min_distance = check_positive("min_distance", min_distance)
        self.terminate_on_success = check_flag("terminate_on_success", terminate_on_success)
        self._target = np.zeros(2)

    def _start_states(self) -> np.ndarray:
        """:func:`sample_fixpoint`'s draw where neither start nor target is fixed."""
        rnd = self.random
        if self.start is None:
            start = sample_start(rnd)
        else:
            jp, ja = self.start_jitter
            pose = self.start + np.array([*rnd.uniform(-jp, jp, 2), rnd.uniform(-ja, ja)])
            start = np.concatenate([pose, np.zeros(3)])
        self._target = (
            sample_target(rnd, start[XY], min_target_distance=self.min_distance)
            if self.fixed_target is None
            else self.fixed_target.copy()
        )
        return start[None]

    def _targets(self, physics: FishPhysics) -> np.ndarray:
        return self._target[None].copy()

    def fish_terms(self, physics: FishPhysics) -> np.ndarray:
        """The approach: linear from the start distance to the success distance (module
        docstring)."""
        d, phi = self.errors(physics)
        margin = self.approach_margin
        if margin is None:  # the start distance (eq 8's d_max) less the success distance
            margin = max(float(self._d_max[0]) - self.success_distance, APPROACH_MIN)
        return step_reward(d, phi, self.success_distance, margin, sigmoid="linear")

    def success(self, physics: FishPhysics) -> bool:
        return bool(self.errors(physics)[0][0] < self.success_distance)

    def _mission_over(self, physics: FishPhysics) -> bool:
        return self.terminate_on_success and self.success(physics)

    def metrics(self, episode: Episode) -> dict:
        """Adds ``overshoot_m``, ``overshoot_deg`` and ``final_distance_m``."""
        d, phi = target_error(episode.states[:, 0], episode.targets[:, 0])
        out = super().metrics(episode)
        out["overshoot_m"], out["overshoot_deg"] = metrics.cruise_overshoot(
            episode.states[:, 0, XY], episode.targets[0, 0], phi
        )
        return out | {"final_distance_m": float(d[-1])}


class Circle(TargetTask):
    """Follow a target moving along a circle of points (switch at ``switch_distance``)."""

    def __init__(
        self,
        center: tuple[float, float] = (4.0, 4.0),
        radius: float = 2.0,
        points: int = 200,
        switch_distance: float = 0.3,
        start: tuple[float, float, float] = (6.0, 3.0, np.pi / 2),
        start_jitter: tuple[float, float] = (0.2, np.deg2rad(10.0)),
        d_max: float = D_MAX_COOPERATIVE,
        follow_bound: float | None = None,
        follow_margin: float = CIRCLE_FOLLOW_MARGIN,
        min_speed: float = CIRCLE_MIN_SPEED,
        random=None,
    ):
        check_positive("switch_distance", switch_distance)  # named as the user wrote it
        super().__init__(["leader"], [0], success_distance=switch_distance, random=random)
        radius = check_positive("radius", radius)
        points = check_integer("points", points, 3)
        center = check_vector("center", center, 2)
        ring = check_points("center, radius", circle_points(center, radius, points, first=1))
        self.tracker = WaypointTracker(ring, switch_distance)
        self.start = check_pose("start", start)
        self.start_jitter = check_jitter(start_jitter)
        self.d_max = check_positive("d_max", d_max)
        spacing = float(np.max(np.hypot(*np.diff(ring, axis=0).T)))
        self.follow_bound = (
            switch_distance + spacing
            if follow_bound is None
            else check_positive("follow_bound", follow_bound)
        )
        self.follow_margin = check_positive("follow_margin", follow_margin)
        self.min_speed = check_positive("min_speed", min_speed)

    def fish_terms(self, physics: FishPhysics) -> np.ndarray:
        """Following the target: within ``follow_bound`` of it and moving (module docstring)."""
        d, _ = self.errors(physics)
        close = rewards.tolerance(
            d, bounds=(0.0, self.follow_bound), margin=self.follow_margin, sigmoid="gaussian"
        )
        moving = rewards.tolerance(
            physics.fish_states()[:1, U],
            bounds=(self.min_speed, np.inf),
            margin=self.min_speed,
            sigmoid="gaussian",
        )
        return close * moving

    def _start_states(self) -> np.ndarray:
        jp, ja = self.start_jitter
        rnd = self.random
        pose = self.start + np.array([*rnd.uniform(-jp, jp, 2), rnd.uniform(-ja, ja)])
        self.tracker.reset()
        return np.concatenate([pose, np.zeros(3)])[None]

    def _targets(self, physics: FishPhysics) -> np.ndarray:
        return self.tracker.target[None]

    def _update_targets(self, physics: FishPhysics) -> None:
        self.tracker.update(physics.fish_states()[0, XY])

    def _d_max_at_start(self, physics: FishPhysics) -> np.ndarray:
        return np.array([self.d_max])

    def _mission_over(self, physics: FishPhysics) -> bool:
        return self.tracker.done

    def route(self) -> tuple[np.ndarray, np.ndarray]:
        return np.array([self.tracker.index]), np.array([len(self.tracker.points)])

    def metrics(self, episode: Episode) -> dict:
        """Adds ``steady_distance_m``: the mean distance to the current target point from
        ``CIRCLE_STEADY_S`` on (NaN for a shorter episode, with ``steady_distance_note``
        saying why: JSON output writes it null)."""
        d, _ = target_error(episode.states[:, 0], episode.targets[:, 0])
        out = super().metrics(episode)
        if episode.t[-1] < CIRCLE_STEADY_S:
            note = (
                f"no samples: the episode ends at {episode.t[-1]:.1f} s, before the steady "
                f"window from {CIRCLE_STEADY_S:g} s"
            )
            return out | {"steady_distance_m": float("nan"), "steady_distance_note": note}
        return out | {"steady_distance_m": metrics.steady_distance(d, episode.t, CIRCLE_STEADY_S)}


_FIX_POINT = paper()["scenarios"]["fix_point"]
_CIRCLE = paper()["scenarios"]["circle"]


@SUITE.add("benchmarking")
@builds(Cruise)
def cruise(time_limit: float = 30.0, random=None, **kwargs) -> control.Environment:
    """Random start and target in the pool; success within 0.3 m."""
    return build(cruise, time_limit, random, **kwargs)


@SUITE.add("benchmarking", "paper")
@builds(Cruise)
def cruise_paper(
    time_limit: float = 30.0,
    random=None,
    start: tuple[float, float, float] = (
        2.0,
        2.0,
        float(np.deg2rad(_FIX_POINT["initial_yaw_deg"])),
    ),
    target: tuple[float, float] = (6.0, 6.0),
    start_jitter: tuple[float, float] = (0.05, float(np.deg2rad(1.0))),
    **kwargs,
) -> control.Environment:
    """Sec. 4.2.1: start yaw -100 deg, start (2, 2), target (6, 6)."""
    return build(
        cruise_paper,
        time_limit,
        random,
        start=start,
        target=target,
        start_jitter=start_jitter,
        **kwargs,
    )


@SUITE.add("benchmarking", "paper")
@builds(Circle)
def circle(
    time_limit: float = 45.0,
    random=None,
    center: tuple[float, float] = tuple(_CIRCLE["center"]),
    radius: float = _CIRCLE["radius"],
    points: int = _CIRCLE["points"],
    switch_distance: float = _CIRCLE["switch_distance"],
    **kwargs,
) -> control.Environment:
    """Sec. 4.2.2: the circle centre (4, 4), radius 2, 200 points, switch 0.3 m."""
    return build(
        circle,
        time_limit,
        random,
        center=center,
        radius=radius,
        points=points,
        switch_distance=switch_distance,
        **kwargs,
    )
