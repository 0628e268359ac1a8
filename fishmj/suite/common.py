"""Machinery shared by every fishmj task: action mapping, targets, observations, reward (its
terms: :mod:`fishmj.suite.rewards`; the environment and the factories:
:mod:`fishmj.suite.environment`).

Conventions (documented choices):
* Actions are normalised to [-1, 1] per controlled fish and mapped linearly onto the role's
  physical range: leader thrust 0-6 N, follower 0-8 N, yaw moment +-6 N m (Sec. 3.1.2).
* Observations per controlled fish: ``state`` (x, y, phi, u, v, r) as its sensors report it,
  ``target`` (x_g, y_g), ``error`` (d_sg, phi_sg), ``normalised`` (eq 9 with the task's d_max)
  and ``reward_terms`` (eq 10's r1, r2, r3) for PDDPG; tasks with a leader (``school``) add
  ``leader``, the leader's state as its sensors report it (what a follower sees of it).
* ``get_reward`` is suite-style in [0, 1]: the mean over the controlled fish of each fish's
  term (``fish_rewards``, every fish of the scene), each a dm_control ``rewards.tolerance``
  (1 inside a named bound, a Gaussian margin outside, 0.1 at the margin). By default a fish's
  term is a tolerance on d_sg (1 within the success distance, 0.1 at ``reward_margin`` beyond
  it) weighted by heading alignment (3 + cos phi_sg)/4 (``fish/cruise``: falling linearly to 0
  at the start distance, so the approach pays too); a fish on a route of K waypoints (a
  school's leader) is paid (k + that term) / K, k the waypoints it has reached: reaching a
  waypoint turns its target to the next, far one, and without k a fish parked just short of its
  first waypoint would out-earn one that swims the route. Tasks replace the term where it does
  not measure the task (``fish/circle``: following the moving target; a school's followers:
  their eq (1) points and pointing, :func:`follower_reward`).
* Episodes end (discount 0) when a fish leaves the pool, and when the task's mission is
  accomplished. Success is *absorbing*: its last step pays, for itself and for every step left
  to the time limit, what an absorbing goal state would keep paying: 1 to each fish whose
  mission is done, so reaching the target sooner never returns less than hovering short of it,
  and to any other (a school's followers) its mean term over the episode.
"""

from __future__ import annotations

import collections
from typing import TYPE_CHECKING

import numpy as np
from dm_control.rl import control
from dm_env import specs

from fishmj import metrics
from fishmj.actuators import Role, action_bounds, to_normalised, to_physical
from fishmj.energy import energy_metrics
from fishmj.errors import InputError
from fishmj.features import normalised_state, reward_terms
from fishmj.geometry import POOL_SIZE, target_error
from fishmj.state import XY
from fishmj.suite.physics import FishPhysics
from fishmj.suite.randomize import Randomization
from fishmj.suite.rewards import REWARD_MARGIN, route_paid, step_reward
from fishmj.validation import check_action, check_points, check_positive

if TYPE_CHECKING:
    from fishmj.suite.episode import Episode


class WaypointTracker:
    """A sequence of target points; the current one advances while the fish is within
    ``switch_distance`` of it (so after a step the target is the first point farther away)."""

    def __init__(self, points: np.ndarray, switch_distance: float):
        self.points = check_points("waypoints", points)
        self.switch_distance = check_positive("switch_distance", switch_distance)
        self.index = 0

    def reset(self) -> None:
        self.index = 0

    @property
    def target(self) -> np.ndarray:
        return self.points[min(self.index, len(self.points) - 1)].copy()

    @property
    def done(self) -> bool:
        return self.index >= len(self.points)

    def update(self, xy: np.ndarray) -> None:
        while not self.done and np.hypot(*(self.points[self.index] - xy)) < self.switch_distance:
            self.index += 1


class SuiteTask(control.Task):
    """``dm_control.suite.base.Task`` as it behaves for fishmj's tasks, without importing
    ``dm_control.suite`` (which loads every domain of the Control Suite, scipy.ndimage among
    them: most of a fishmj process's start-up). As there: ``random`` is a RandomState from a
    seed (or the one given), a new episode ends with ``after_step``, and ``visualize_reward``
    (off by default) colours the suite's reward materials."""

    def __init__(self, random=None):
        if not isinstance(random, np.random.RandomState):
            random = np.random.RandomState(random)
        self._random = random
        self._visualize_reward = False

    @property
    def random(self):
        """The task's random state (what draws its episodes)."""
        return self._random

    def initialize_episode(self, physics) -> None:
        self.after_step(physics)

    def after_step(self, physics) -> None:
        if self._visualize_reward:
            from dm_control.suite.base import _set_reward_colors

            _set_reward_colors(physics, np.clip(self.get_reward(physics), 0.0, 1.0))

    @property
    def visualize_reward(self) -> bool:
        return self._visualize_reward

    @visualize_reward.setter
    def visualize_reward(self, value: bool) -> None:
        if not isinstance(value, bool):
            raise ValueError(f"Expected a boolean, got {type(value)}.")
        self._visualize_reward = value


class TargetTask(SuiteTask):
    """Fish (indices ``controlled``) steering to per-fish target points.

    Subclasses implement ``_start_states``, ``_targets`` and ``_update_targets`` and may add
    scripted actions for fish the agent does not control (``_scripted_actions``).
    """

    leader_index: int | None = None  # the fish the others follow, observed as ``leader``
    randomization: Randomization | None = None  # per-episode physics changes (``randomize=``)

    def __init__(
        self,
        roles: list[Role],
        controlled: list[int],
        success_distance: float = 0.3,
        reward_margin: float = REWARD_MARGIN,
        random=None,
    ):
        super().__init__(random=random)
        self.roles = list(roles)
        self.controlled = list(controlled)
        self.success_distance = check_positive("success_distance", success_distance)
        self.reward_margin = check_positive("reward_margin", reward_margin)
        bounds = [action_bounds(r) for r in self.roles]
        self._low = np.array([b[0] for b in bounds])
        self._high = np.array([b[1] for b in bounds])
        self._d_max = np.ones(len(self.controlled))
        # eq 10's phi~ of the previous and of the current control period (r3 = their change)
        self._phi_norm_prev = np.zeros(len(self.controlled))
        self._phi_norm_now = np.zeros(len(self.controlled))
        self.step_limit: int | None = None  # control steps per episode, set by the environment
        self._term_sum, self._term_steps = np.zeros(0), 0  # each fish's terms over the episode
        self._episodes, self._terms_key, self._terms = 0, None, np.zeros(0)  # this step's terms

    def reseed(self, random) -> None:
        """Draw the next episodes from ``random`` (a numpy Generator or RandomState): the
        trainer's batched view gives each episode one seeded from its slot's generator."""
        self._random = random

    # ----- subclass hooks -------------------------------------------------------------
    def _start_states(self) -> np.ndarray:
        raise NotImplementedError

    def _targets(self, physics: FishPhysics) -> np.ndarray:
        """Current target (n_controlled, 2)."""
        raise NotImplementedError

    def _update_targets(self, physics: FishPhysics) -> None:
        """Advance targets after a step (waypoint switching)."""

    def _scripted_actions(self, physics: FishPhysics) -> dict[int, np.ndarray]:
        """Physical actions of fish the agent does not control, by fish index."""
        return {}

    def _mission_over(self, physics: FishPhysics) -> bool:
        return False

    def _d_max_at_start(self, physics: FishPhysics) -> np.ndarray:
        """d_max for eq 9 at the episode start; eq 8 (start-to-target distance) by default."""
        d, _ = self.errors(physics)
        return np.maximum(d, 1e-3)

    # ----- dm_control Task ------------------------------------------------------------
    @property
    def n_fish(self) -> int:
        """Fish in the scene (the controlled ones, unless a subclass scripts others)."""
        return len(self.controlled)

    @property
    def n_controlled(self) -> int:
        return len(self.controlled)

    def _shape(self, *dims: int) -> tuple[int, ...]:
        return dims if self.n_controlled == 1 else (self.n_controlled, *dims)

    def action_spec(self, physics: FishPhysics) -> specs.BoundedArray:
        shape = self._shape(2)
        return specs.BoundedArray(
            shape, np.float64, -np.ones(shape), np.ones(shape), name="tau_u,tau_r (normalised)"
        )

    def initialize_episode(self, physics: FishPhysics) -> None:
        if self.randomization is not None:
            self.randomization.apply(physics)
        physics.warn_unfelt_edits()
        physics.reset_fish(self._start_states())
        self._update_targets(physics)
        self._d_max = self._d_max_at_start(physics)
        self._phi_norm_now = self.normalised(physics)[:, 1]
        self._phi_norm_prev = self._phi_norm_now  # r3 = 0 on the first observation
        self._term_sum, self._term_steps = np.zeros(self.n_fish), 0
        self._episodes += 1
        self._show_targets(physics)
        super().initialize_episode(physics)

    def normalised_action(self, physical: np.ndarray) -> np.ndarray:
        """Inverse of :meth:`physical_action`, shaped like the action spec."""
        p = np.asarray(physical, dtype=float).reshape(self.n_controlled, 2)
        return to_normalised(p, self._low, self._high).reshape(self._shape(2))

    def physical_action(self, action: np.ndarray) -> np.ndarray:
        """Map normalised actions (n_controlled, 2) in [-1, 1] to N and N m."""
        a = check_action(action, self._shape(2))
        if not np.all(np.isfinite(a)):
            raise InputError(f"action {a.tolist()}: contains NaN or infinite values")
        return to_physical(a, self._low, self._high)

    def before_step(self, action, physics: FishPhysics) -> None:
        full = np.zeros((physics.n_fish, 2))
        full[self.controlled] = self.physical_action(action)
        for i, a in self._scripted_actions(physics).items():
            full[i] = a
        physics.set_action(full)

    def after_step(self, physics: FishPhysics) -> None:
        self._update_targets(physics)
        self._phi_norm_prev = self._phi_norm_now  # phi~' of eq 10: what the agent last saw
        self._phi_norm_now = self.normalised(physics)[:, 1]
        self._term_sum = self._term_sum + self.step_terms(physics)
        self._term_steps += 1
        self._show_targets(physics)
        super().after_step(physics)

    def _show_targets(self, physics: FishPhysics) -> None:
        physics.set_markers(self.all_targets(physics))

    def all_targets(self, physics: FishPhysics) -> np.ndarray:
        """Target of every fish in the scene (n_fish, 2); the controlled fish's by default."""
        return self._targets(physics)

    def success(self, physics: FishPhysics) -> bool:
        """Whether the episode's mission is accomplished (and nobody left the pool)."""
        return self._mission_over(physics) and not self.outside_pool(physics)

    # ----- quantities -----------------------------------------------------------------
    def targets(self, physics: FishPhysics) -> np.ndarray:
        """Current target of each controlled fish, (n_controlled, 2)."""
        return self._targets(physics)

    def errors(self, physics: FishPhysics) -> tuple[np.ndarray, np.ndarray]:
        """(d_sg, phi_sg) of each controlled fish from its true state."""
        return target_error(physics.fish_states()[self.controlled], self._targets(physics))

    def normalised(self, physics: FishPhysics) -> np.ndarray:
        """Eq 9 state of each controlled fish from its observed state, (n_controlled, 2)."""
        obs = physics.observed_states()[self.controlled]
        d, phi = target_error(obs, self._targets(physics))
        return normalised_state(d, phi, self._d_max)

    def get_observation(self, physics: FishPhysics) -> collections.OrderedDict:
        """What the controlled fish sense this period (no side effects: call it freely)."""
        observed = physics.observed_states()
        states = observed[self.controlled]
        targets = self._targets(physics)
        d, phi = target_error(states, targets)
        norm = normalised_state(d, phi, self._d_max)
        terms = reward_terms(norm, self._phi_norm_prev)
        obs = collections.OrderedDict()
        obs["state"] = states.reshape(self._shape(6))
        obs["target"] = targets.reshape(self._shape(2))
        obs["error"] = np.stack([d, phi], axis=-1).reshape(self._shape(2))
        obs["normalised"] = norm.reshape(self._shape(2))
        obs["reward_terms"] = terms.reshape(self._shape(3))
        if self.leader_index is not None:
            leader = observed[self.leader_index]
            obs["leader"] = np.tile(leader, (self.n_controlled, 1)).reshape(self._shape(6))
        return obs

    def steps_left(self, physics: FishPhysics) -> int:
        """Control steps left to the time limit (0 without one)."""
        return 0 if self.step_limit is None else max(self.step_limit - physics.plant.steps, 0)

    def absorbed(self, physics: FishPhysics) -> bool:
        """Whether the episode ends in its absorbing success state (mission accomplished)."""
        return self._mission_over(physics) and self.success(physics)

    def route(self) -> tuple[np.ndarray, np.ndarray]:
        """Per controlled fish, the waypoints of its route it has reached and their number: (0, 1)
        for a fish with one target; tasks whose fish follow waypoints say so."""
        return np.zeros(self.n_controlled), np.ones(self.n_controlled)

    def fish_terms(self, physics: FishPhysics) -> np.ndarray:
        """This step's term of every fish in the scene, (n_fish,) in [0, 1]: by default (every
        fish controlled) each fish's route-paid closeness (module docstring); tasks replace it."""
        d, phi = self.errors(physics)
        reached, length = self.route()
        return route_paid(
            reached, length, step_reward(d, phi, self.success_distance, self.reward_margin)
        )

    def step_terms(self, physics: FishPhysics) -> np.ndarray:
        """:meth:`fish_terms` of this control period, computed once per period (the reward,
        the episode's running sum and the runner's record all read it)."""
        key = (self._episodes, physics.plant.steps)
        if key != self._terms_key:
            self._terms, self._terms_key = self.fish_terms(physics), key
        return self._terms.copy()

    def fish_rewards(self, physics: FishPhysics) -> np.ndarray:
        """This step's reward of every fish in the scene, (n_fish,): its term; on the absorbing
        success step, a fish whose mission is done (:meth:`mission_fish`) is paid 1 for that
        step and each step left, any other its term and, for each step left, its mean term over
        the episode (a school's followers: the score of one is its mean term, however soon the
        leader ends the mission)."""
        terms = self.step_terms(physics)
        if not self.absorbed(physics):
            return terms
        left = self.steps_left(physics)
        kept = terms + left * self._term_sum / max(self._term_steps, 1)
        return np.where(self.mission_fish(), 1.0 + left, kept)

    def mission_fish(self) -> np.ndarray:
        """Which fish of the scene the mission is (n_fish,) bools: the ones whose success ends
        the episode, every fish by default."""
        return np.ones(self.n_fish, bool)

    def get_reward(self, physics: FishPhysics) -> float:
        """The per-step reward: the controlled fish's mean of :meth:`fish_rewards`."""
        return float(np.mean(self.fish_rewards(physics)[self.controlled]))

    def fish_scores(self, episode: Episode) -> np.ndarray:
        """Each fish's score of a recorded episode, (n_fish,) 0-1000: 1000 x the sum of its
        rewards / the time limit's steps (the task score's scale); NaN where the episode's
        record kept no per-fish rewards."""
        if episode.fish_rewards is None:
            return np.full(episode.states.shape[1], np.nan)
        steps = self.step_limit or max(len(episode.rewards), 1)
        return 1000.0 * np.sum(episode.fish_rewards, axis=0) / steps

    # ----- metrics of recorded episodes ------------------------------------------------
    def metrics(self, episode: Episode) -> dict:
        """Metrics of one recorded episode, as ``fishmj run --json`` reports them: return,
        success, duration; a single-fish task adds its fish's entry (:meth:`fish_metrics`) at
        the top level. Tasks extend this with their own keys."""
        out = {
            "return": episode.episode_return,
            "success": bool(episode.success),
            "duration_s": float(episode.t[-1]),
        }
        return (out | self.fish_metrics(episode, 0)) if self.n_fish == 1 else out

    def fish_metrics(self, episode: Episode, i: int) -> dict:
        """The entry of fish ``i`` (the one place per-fish metrics are built)."""
        return {"path_length_m": metrics.path_length(episode.states[:, i, XY])} | energy_metrics(
            episode.t, episode.states, episode.actions, i
        )

    def outside_pool(self, physics: FishPhysics) -> bool:
        xy = physics.fish_states()[:, XY]
        return bool(np.any(xy < 0.0) or np.any(xy > POOL_SIZE))

    def get_termination(self, physics: FishPhysics) -> float | None:
        if self.outside_pool(physics) or self._mission_over(physics):
            return 0.0
        return None
