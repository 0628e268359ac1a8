"""Random leader missions: the one source of follower-training episodes and of held-out
validation missions.

A mission is a leader start pose and waypoints whose legs turn by 60-180 deg (either way), a
follower offset (d_f, phi_f) drawn from a range that covers the shipped layouts (d_f = 0.5 m,
phi_f = +-135 deg), an eq (1) form, and a follower start near its eq (1) point. The PDDPG
trainer's follow episodes (the suite task ``school/mission``) draw from :func:`random_mission`,
never from the shipped layouts that the follower table tests.

:func:`random_layout` draws a school's layout from the same ranges: the task
``school/random``'s leader start and waypoints, and 1-4 followers whose eq (1) points keep
``spacing_m`` apart (in both forms: a form only rotates the school about the leader).
"""

from __future__ import annotations

import cmath
import math
from dataclasses import dataclass

import numpy as np

from fishmj.geometry import POOL_SIZE, Eq1Form, follower_targets
from fishmj.suite.layouts import Layout

Random = np.random.Generator | np.random.RandomState  # a suite task draws from a RandomState


@dataclass(frozen=True)
class MissionRanges:
    """Where random missions are drawn from (every range inclusive, angles in degrees)."""

    area: tuple[float, float] = (1.0, 7.0)  # waypoints and the leader start in area^2, m
    legs: int = 6  # waypoints per mission (more than a 30 s episode uses)
    leg_m: tuple[float, float] = (1.5, 3.5)
    turn_deg: tuple[float, float] = (60.0, 180.0)
    d_f: tuple[float, float] = (0.4, 0.8)
    phi_f_deg: tuple[float, float] = (90.0, 180.0)  # |phi_f|; the sign is drawn
    forms: tuple[Eq1Form, ...] = ("rigid", "printed")
    start_offset_m: tuple[float, float] = (0.0, 0.8)  # follower start from its eq (1) point
    start_yaw_deg: float = 45.0  # follower start yaw within +- this of the leader's
    switch_distance: float = 0.3
    followers: tuple[int, int] = (1, 4)  # a random school's follower count (random_layout)
    spacing_m: float = 0.5  # least distance between two of its followers' eq (1) points


@dataclass(frozen=True)
class Mission:
    """A drawn mission: the layout (one follower), its eq (1) form and the follower's start."""

    layout: Layout
    eq1_form: Eq1Form
    follower_start: np.ndarray  # (6,), at rest


def _waypoints(rng: Random, r: MissionRanges, start: np.ndarray) -> np.ndarray:
    """Legs from ``start`` (x, y, yaw): the first roughly ahead, each next one turned by a drawn
    angle; a draw that leaves the area is redrawn (40 tries, then the leg heads for the centre)."""
    lo, hi = r.area
    points, heading, here = [], float(start[2]), start[:2].copy()
    for leg in range(r.legs):
        for _ in range(40):
            if leg == 0:  # roughly ahead of the start pose
                turn = rng.uniform(-0.5, 0.5)
            else:
                turn = math.radians(rng.uniform(*r.turn_deg)) * rng.choice([-1.0, 1.0])
            h = heading + turn
            length = rng.uniform(*r.leg_m)
            p = here + length * np.array([math.cos(h), math.sin(h)])
            if np.all(p >= lo) and np.all(p <= hi):
                break
        else:  # boxed in: head for the area's centre
            p = np.full(2, 0.5 * (lo + hi))
            h = math.atan2(p[1] - here[1], p[0] - here[0])
        points.append(p)
        here, heading = p, h
    return np.array(points)


def _leader_start(rng: Random, r: MissionRanges) -> np.ndarray:
    """A leader start pose 0.5 m inside the area, any heading."""
    lo, hi = r.area
    return np.array([*rng.uniform(lo + 0.5, hi - 0.5, 2), rng.uniform(-math.pi, math.pi)])


def _offset(rng: Random, r: MissionRanges) -> tuple[float, float]:
    """One follower's (d_f, phi_f in rad), |phi_f| and d_f uniform in their ranges."""
    d_f = rng.uniform(*r.d_f)
    return d_f, math.radians(rng.uniform(*r.phi_f_deg)) * (1.0 if rng.uniform() < 0.5 else -1.0)


def random_mission(rng: np.random.Generator, ranges: MissionRanges = MissionRanges()) -> Mission:
    """Draw a mission (see the module docstring) from ``rng`` alone."""
    r = ranges
    leader = _leader_start(rng, r)
    waypoints = _waypoints(rng, r, leader)
    d_f, phi_f = _offset(rng, r)
    form: Eq1Form = r.forms[int(rng.integers(len(r.forms)))]
    point = follower_targets(leader, [d_f], [phi_f], form=form)[0]
    angle = rng.uniform(-math.pi, math.pi)
    offset = rng.uniform(*r.start_offset_m) * np.array([math.cos(angle), math.sin(angle)])
    xy = np.clip(point + offset, 0.2, POOL_SIZE - 0.2)
    yaw = leader[2] + math.radians(rng.uniform(-r.start_yaw_deg, r.start_yaw_deg))
    layout = Layout(
        waypoints=waypoints,
        switch_distance=r.switch_distance,
        leader_start=leader,
        d_f=np.array([d_f]),
        phi_f=np.array([phi_f]),
    )
    return Mission(layout, form, np.array([xy[0], xy[1], yaw, 0.0, 0.0, 0.0]))


def random_layout(rng: Random, ranges: MissionRanges = MissionRanges()) -> Layout:
    """A school's layout drawn from ``rng`` alone: a mission's leader start and waypoints and
    ``ranges.followers`` followers, each eq (1) point ``spacing_m`` or more from the others (a
    follower that finds no room in 100 draws starts the offsets over)."""
    r = ranges
    leader = _leader_start(rng, r)
    waypoints = _waypoints(rng, r, leader)
    n = int(rng.choice(np.arange(r.followers[0], r.followers[1] + 1)))
    offsets: list[tuple[float, float]] = []
    misses = 0
    while len(offsets) < n:
        d, phi = _offset(rng, r)
        z = cmath.rect(d, phi)
        if all(abs(z - cmath.rect(*o)) >= r.spacing_m for o in offsets):
            offsets.append((d, phi))
        else:
            misses += 1
            if misses % 100 == 0:
                offsets.clear()
    d_f, phi_f = (np.array(v) for v in zip(*offsets))
    return Layout(waypoints, r.switch_distance, leader, d_f, phi_f)
