"""Domain ``school``: a leader on waypoints and followers holding eq (1) offsets.

Fish 0 is the leader (thrust 0-6 N), fish 1..n the followers (0-8 N). The leader's target is
its current waypoint (switch at the layout's ``switch_distance``); follower i's target is eq (1)
evaluated at the leader's true pose, in the rigid-offset form by default (``eq1_form``).
d_max is held at 6 m for every fish (Sec. 4.2.3). Followers start on their eq (1) points of
the leader's start pose; everyone gets a start jitter (``start_jitter`` = 0.1 m, 5 deg). The
mission ends when the leader has reached its last waypoint.

Rewards: every fish has its own term (:meth:`School.fish_terms`), the task's reward is the
controlled fish's mean. The leader's pays its route (``fishmj.suite.common``: the waypoints
reached and the closeness to the next, within ``reward_margin``); a follower's pays being on its
eq (1) point and pointing at it (:func:`fishmj.suite.rewards.follower_reward`, bounds
``follow_distance`` and ``pointing``, margins ``follow_margin`` and ``pointing_margin``). The
metrics report both as scores (``leader_score``, ``followers_score``: 0-1000, the task score's
scale), whoever drives the leader.

Tasks: ``square`` (Sec. 4.2.3; the agent drives every fish), ``triangle``, ``zigzag`` (other
layouts from ``tasks/``), ``follow`` (the leader is driven by ``leader_controller``, the
agent drives one follower: the task used to test a follower alone), ``random`` (a layout
drawn from the task's seed, :func:`fishmj.suite.missions.random_layout`: 1-4 followers, their
offsets and the leader's turns; the agent drives every fish as in ``square``, so the follower
table and the studies put their leader and followers on it as on the shipped layouts;
``leader_controller`` scripts the leader as in ``follow``) and ``mission`` (the follower
trainer's episodes, :class:`FollowMission`: one follower behind a virtual leader on a random
mission drawn per episode).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from dm_control.utils import containers

from fishmj import metrics
from fishmj.errors import InputError
from fishmj.features import D_MAX_COOPERATIVE
from fishmj.geometry import Eq1Form, follower_targets, target_error
from fishmj.paper import paper
from fishmj.state import PHI, XY
from fishmj.suite.common import TargetTask, WaypointTracker
from fishmj.suite.environment import build, builds
from fishmj.suite.follow_mission import FollowMission
from fishmj.suite.layouts import Layout, layout_from_dict, load_layout
from fishmj.suite.leaders import Leader, check_leader
from fishmj.suite.missions import random_layout
from fishmj.suite.physics import FishPhysics
from fishmj.suite.rewards import (
    FOLLOW_DISTANCE,
    FOLLOW_MARGIN,
    POINTING,
    POINTING_MARGIN,
    REWARD_MARGIN,
    follower_reward,
    route_paid,
    step_reward,
)
from fishmj.validation import check_integer, check_jitter, check_positive

if TYPE_CHECKING:
    from fishmj.suite.episode import Episode

SUITE = containers.TaggedTasks()


# phi_sg RMSE / MAE and mean distance of followers over t in [10 s, 20 s] (Sec. 4.2.3)
SQUARE_WINDOW_S: tuple[float, float] = tuple(paper()["results"]["square_metric_window_s"])


class School(TargetTask):
    """Leader-follower mission on a waypoint layout."""

    leader_index = 0

    def __init__(
        self,
        layout: str | dict | Layout = "square",
        n_followers: int | None = None,
        eq1_form: Eq1Form = "rigid",
        start_jitter: tuple[float, float] = (0.1, np.deg2rad(5.0)),
        d_max: float = D_MAX_COOPERATIVE,
        leader_controller: Leader | str | None = None,
        reward_margin: float = REWARD_MARGIN,
        follow_distance: float = FOLLOW_DISTANCE,
        follow_margin: float = FOLLOW_MARGIN,
        pointing: float = POINTING,
        pointing_margin: float = POINTING_MARGIN,
        random=None,
    ):
        if isinstance(layout, str):
            layout = load_layout(layout)
        elif isinstance(layout, dict):
            layout = layout_from_dict(layout)
        elif not isinstance(layout, Layout):
            raise InputError(f"layout={layout!r}: expected a layout name, dict or Layout")
        self.layout = layout
        available = len(self.layout.d_f)
        n = available if n_followers is None else check_integer("n_followers", n_followers)
        if not 0 <= n <= available:
            raise InputError(f"n_followers={n_followers}: expected an integer in [0, {available}]")
        self.n_followers = int(n)
        if eq1_form not in ("rigid", "printed"):
            raise InputError(f"eq1_form={eq1_form!r}: expected 'rigid' or 'printed'")
        self.eq1_form = eq1_form
        leader_controller = check_leader(leader_controller, optional=True)
        self.leader_controller = leader_controller
        roles = ["leader"] + ["follower"] * self.n_followers
        if leader_controller is None:
            controlled = list(range(1 + self.n_followers))
        else:
            if self.n_followers < 1:
                raise InputError("n_followers: the follow task needs at least one follower")
            roles, controlled = roles[1:], list(range(1, 1 + self.n_followers))
        super().__init__(
            roles,
            controlled,
            success_distance=self.layout.switch_distance,
            reward_margin=reward_margin,
            random=random,
        )
        self.follower_bounds = {
            "follow_distance": check_positive("follow_distance", follow_distance),
            "follow_margin": check_positive("follow_margin", follow_margin),
            "pointing": check_positive("pointing", pointing),
            "pointing_margin": check_positive("pointing_margin", pointing_margin),
        }
        self.tracker = WaypointTracker(self.layout.waypoints, self.layout.switch_distance)
        self.start_jitter = check_jitter(start_jitter)
        self.d_max = check_positive("d_max", d_max)
        self._episode, self._targets_key = 0, None
        self._targets_cache = np.zeros((self.n_fish, 2))

    @property
    def n_fish(self) -> int:
        return 1 + self.n_followers

    def all_targets(self, physics: FishPhysics) -> np.ndarray:
        """Targets of every fish (n_fish, 2): the leader's waypoint, then eq (1) points (computed
        once per step: they change only when the plant steps or the waypoint switches)."""
        key = (self._episode, physics.plant.steps, self.tracker.index)
        if self._targets_key != key:
            self._targets_cache, self._targets_key = self._compute_targets(physics), key
        return self._targets_cache.copy()

    def _compute_targets(self, physics: FishPhysics) -> np.ndarray:
        leader = physics.fish_states()[0]
        follow = follower_targets(
            leader,
            self.layout.d_f[: self.n_followers],
            self.layout.phi_f[: self.n_followers],
            form=self.eq1_form,
        )
        return np.vstack([self.tracker.target[None], follow])

    def _start_states(self) -> np.ndarray:
        self._episode += 1
        self.tracker.reset()
        if self.leader_controller is not None:
            self.leader_controller.reset()
        jp, ja = self.start_jitter
        rnd = self.random
        lead = self.layout.leader_start
        starts = [lead]
        offsets = follower_targets(
            lead,
            self.layout.d_f[: self.n_followers],
            self.layout.phi_f[: self.n_followers],
            form=self.eq1_form,
        )
        starts += [np.array([x, y, lead[PHI]]) for x, y in offsets]
        poses = np.array(starts) + np.column_stack(
            [rnd.uniform(-jp, jp, (self.n_fish, 2)), rnd.uniform(-ja, ja, self.n_fish)]
        )
        return np.hstack([poses, np.zeros((self.n_fish, 3))])

    def _targets(self, physics: FishPhysics) -> np.ndarray:
        return self.all_targets(physics)[self.controlled]

    def _update_targets(self, physics: FishPhysics) -> None:
        self.tracker.update(physics.fish_states()[0, XY])

    def _d_max_at_start(self, physics: FishPhysics) -> np.ndarray:
        return np.full(self.n_controlled, self.d_max)

    def _scripted_actions(self, physics: FishPhysics) -> dict[int, np.ndarray]:
        if self.leader_controller is None:
            return {}
        return {0: self.leader_controller.act(physics.observed_states()[0], self.tracker.target)}

    def _mission_over(self, physics: FishPhysics) -> bool:
        return self.tracker.done

    def fish_terms(self, physics: FishPhysics) -> np.ndarray:
        """The leader's route-paid closeness to its waypoint, then each follower's
        :func:`follower_reward` on its eq (1) point (module docstring), (n_fish,)."""
        d, phi = target_error(physics.fish_states(), self.all_targets(physics))
        lead = step_reward(d[0], phi[0], self.success_distance, self.reward_margin)
        leader = route_paid(self.tracker.index, len(self.tracker.points), lead)
        return np.array([leader, *follower_reward(d[1:], phi[1:], **self.follower_bounds)])

    def mission_fish(self) -> np.ndarray:
        """The leader alone: the followers keep station after its last waypoint."""
        return np.arange(self.n_fish) == self.leader_index

    def route(self) -> tuple[np.ndarray, np.ndarray]:
        """The leader's waypoints when the agent drives it; the followers hold one point each."""
        reached, length = super().route()
        if self.controlled[0] == self.leader_index:
            reached[0], length[0] = self.tracker.index, len(self.tracker.points)
        return reached, length

    def metrics(self, episode: Episode) -> dict:
        """Adds ``leader_score`` and ``followers_score`` (the followers' mean), the ``leader``'s
        entry and one per follower: its controller, its score, and phi_sg's RMSE and MAE and
        the mean distance over ``SQUARE_WINDOW_S`` (NaN for a shorter episode)."""
        d, phi = target_error(episode.states, episode.targets)  # (T, n_fish)
        t0, t1 = SQUARE_WINDOW_S
        window = metrics.window(episode.t, t0, t1) if episode.t[-1] >= t1 else None
        followers = []
        for i in range(1, self.n_fish):
            f = {"controller": episode.controllers[i]} | self.fish_metrics(episode, i)
            if window is None:
                f["phi_rmse_deg"] = f["phi_mae_deg"] = f["mean_distance_m"] = float("nan")
            else:
                f["phi_rmse_deg"], f["phi_mae_deg"] = metrics.rmse_mae_deg(
                    phi[:, i], episode.t, t0, t1
                )
                f["mean_distance_m"] = float(np.mean(d[window, i]))
            followers.append(f)
        scores = self.fish_scores(episode)
        for f, score in zip(followers, scores[1:]):
            f["score"] = float(score)
        return super().metrics(episode) | {
            "leader_score": float(scores[0]),
            "followers_score": float(np.mean(scores[1:])) if len(scores) > 1 else float("nan"),
            "leader": self.fish_metrics(episode, 0),
            "followers": followers,
        }


@SUITE.add("benchmarking", "paper")
@builds(School)
def square(time_limit: float = 60.0, random=None, layout: str = "square", **kwargs):
    """Sec. 4.2.3: the leader on the square (6,2),(6,6),(2,6),(2,2)."""
    return build(square, time_limit, random, layout=layout, **kwargs)


@SUITE.add()
@builds(School)
def triangle(time_limit: float = 60.0, random=None, layout: str = "triangle", **kwargs):
    """A triangle patrol (120 deg turns)."""
    return build(triangle, time_limit, random, layout=layout, **kwargs)


@SUITE.add()
@builds(School)
def zigzag(time_limit: float = 60.0, random=None, layout: str = "zigzag", **kwargs):
    """A lawn-mower sweep with two U-turns."""
    return build(zigzag, time_limit, random, layout=layout, **kwargs)


@SUITE.add("benchmarking")
@builds(School)
def follow(
    time_limit: float = 60.0,
    random=None,
    leader_controller: Leader | str | None = "los",
    n_followers: int | None = 1,
    **kwargs,
):
    """The leader is driven by ``leader_controller`` (default los) on the square; the agent
    drives one follower (``n_followers`` = 1 by default)."""
    return build(
        follow,
        time_limit,
        random,
        leader_controller=leader_controller,
        n_followers=n_followers,
        **kwargs,
    )


def random_school(
    eq1_form: Eq1Form = "rigid",
    n_followers: int | None = None,
    start_jitter: tuple[float, float] = (0.1, np.deg2rad(5.0)),
    d_max: float = D_MAX_COOPERATIVE,
    leader_controller: Leader | str | None = None,
    reward_margin: float = REWARD_MARGIN,
    follow_distance: float = FOLLOW_DISTANCE,
    follow_margin: float = FOLLOW_MARGIN,
    pointing: float = POINTING,
    pointing_margin: float = POINTING_MARGIN,
    random=None,
) -> School:
    """A :class:`School` on the layout :func:`random_layout` draws from ``random`` (a seed or
    RandomState), whose stream then draws the start jitter: one seed, one school."""
    rng = random if isinstance(random, np.random.RandomState) else np.random.RandomState(random)
    return School(
        random_layout(rng),
        n_followers,
        eq1_form,
        start_jitter,
        d_max,
        leader_controller,
        reward_margin,
        follow_distance,
        follow_margin,
        pointing,
        pointing_margin,
        rng,
    )


@SUITE.add()
@builds(random_school)
def random(time_limit: float = 60.0, random=None, **kwargs):
    """A school on a layout drawn from the seed (``random``): 1-4 followers, their eq (1)
    offsets and the leader's start and turns; the agent drives every fish."""
    return build(SUITE["random"], time_limit, random, **kwargs)  # here ``random`` is the seed


@SUITE.add()
@builds(FollowMission)
def mission(time_limit: float = 30.0, random=None, **kwargs):  # 30 s: the paper's 300 steps
    """The follower trainer's episodes: one follower behind a virtual leader (the analytic
    model, driven by ``leader_controller``) on a random mission drawn per episode."""
    return build(mission, time_limit, random, **kwargs)
