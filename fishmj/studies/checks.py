"""Test-time checks of a controller on the suite's own tasks: fix-point success and the circle.

* ``fix_point``: ``n`` episodes of ``fish/cruise`` (its :func:`~fishmj.suite.fish.sample_fixpoint`
  draw, the training episodes' draw, from a RandomState seeded with ``seed``, distinct from
  training seeds; the controller's role sets the thrust range): success when d_sg < 0.3 m within
  300 steps of 0.1 s; leaving the pool is a failure.
* ``circle``: the ``fish/circle`` task (Sec. 4.2.2, one lap of 200 points), ``steps`` control
  periods at most; reports the points reached and the task's steady distance.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from fishmj import suite
from fishmj.controllers.base import Controller
from fishmj.dynamics import CONTROL_PERIOD
from fishmj.runner import ControllerPolicy, run_episode


def fix_point(
    make: Callable[[], Controller], plant: str = "mujoco", n: int = 100, seed: int = 12345
) -> dict:
    """Success rate of fresh controllers from ``make`` over ``n`` ``fish/cruise`` episodes."""
    env = suite.load(
        "fish", "cruise", task_kwargs={"random": seed, "plant": plant, "role": make().role}
    )
    successes, steps = [], []
    for _ in range(n):
        ep = run_episode(env, ControllerPolicy(env.task, [make()]))
        successes.append(ep.success)
        steps.append(len(ep.rewards))
    ok_steps = [s for s, o in zip(steps, successes) if o]
    return {
        "plant": plant,
        "episodes": n,
        "success_rate": float(np.mean(successes)),
        "mean_steps_to_success": float(np.mean(ok_steps)) if ok_steps else None,
    }


def circle(
    make: Callable[[], Controller], plant: str = "mujoco", steps: int = 1000, seed: int = 0
) -> dict:
    """Points of the ``fish/circle`` lap reached in ``steps`` control periods (at most one lap:
    the task ends there), and its steady distance."""
    env = suite.load(
        "fish",
        "circle",
        task_kwargs={"random": seed, "plant": plant, "time_limit": steps * CONTROL_PERIOD},
    )
    ep = run_episode(env, ControllerPolicy(env.task, [make()]))
    reached = env.task.tracker.index
    steady = env.task.metrics(ep)["steady_distance_m"]
    return {
        "plant": plant,
        "points_reached": reached,
        "laps": reached / len(env.task.tracker.points),
        "steady_distance_m": None if np.isnan(steady) else steady,
    }
