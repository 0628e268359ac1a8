"""The training episodes, named by the suite task they stand for, with their task arguments.

``TrainConfig.task`` names a suite task and ``TrainConfig.task_kwargs`` holds its arguments, as
``fishmj.suite.load(domain, task, task_kwargs=...)`` takes them: ``fish/cruise`` (the paper's
fix points) or ``school/mission`` (ours: a follower behind a leader on a random mission). The
trainer plays K episodes of the task at once through a batched view of the suite
(``fishmj.training.env.SuiteBatch``). The arguments of a task are the fields of its class below
(an unknown one is an InputError naming it): some go to the suite task
(:meth:`Episodes.suite_kwargs`), the others are Algorithm 1's rules, which the trainer keeps
(its step limit, Done, d_max, the reward's offset).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields
from functools import cached_property

import numpy as np

from fishmj.dynamics import CONTROL_PERIOD
from fishmj.errors import InputError
from fishmj.paper import paper
from fishmj.plants import check_plant_kwargs
from fishmj.suite.follow_mission import thrust_scale_range
from fishmj.training.legacy import RENAMED_TASKS

# Plant knobs domain randomisation may draw (``fishmj.mjcf.Knobs`` and the MuJoCo plant's
# sensor noise); ``current`` is a speed (m/s) whose direction is drawn uniform.
RANDOMISABLE = (
    "mass_scale",
    "damping_scale",
    "drag_scale",
    "thrust_gain",
    "moment_gain",
    "tau_s",
    "current",
    "noise_std",
)
RANDOMISE_STREAM = 1  # the episode's knobs: Generator([1, seed]), apart from its task draw

# s: the paper's 300 steps of 0.1 s per training episode (Sec. 4)
TIME_LIMIT = round(int(paper()["pddpg"]["steps_per_episode"]) * CONTROL_PERIOD, 9)


@dataclass(frozen=True)
class Episodes:
    """Arguments every training task takes."""

    time_limit: float = TIME_LIMIT  # s: the episode's step limit is time_limit / 0.1 s
    success_distance: float = 0.3  # m: Done when d_sg is below it
    # Done ends the episode as a terminal state (the paper's Done); False keeps the fish at the
    # target until the time limit (station keeping, non-terminal), Done then meaning "reached".
    terminate_on_success: bool = True
    # A held d_max (m, Sec. 4.2.3's 6 m for followers); None: eq (8) per episode for a leader
    # on fix points, 6 m for a follower or in follow episodes.
    d_max: float | None = None
    # Eq (10)'s r1 = -|d~| rewards sitting on the target (0, the paper); a positive value (m)
    # rewards keeping that distance, r1 = -k1 |d_sg - keep_distance| / d_max (ours).
    keep_distance: float = 0.0
    # Domain randomisation (ours): "KNOB=LO:HI,..." draws each KNOB (RANDOMISABLE) uniform in
    # [LO, HI] per episode on the MuJoCo plants; "" trains on the plant as given (the paper).
    randomise: str = ""

    def __post_init__(self) -> None:
        self.ranges  # validates randomise  # noqa: B018
        checks = {
            "time_limit": math.isfinite(self.time_limit) and self.steps >= 1,
            "success_distance": math.isfinite(self.success_distance) and self.success_distance > 0,
            "d_max": self.d_max is None or (math.isfinite(self.d_max) and self.d_max > 0),
            "keep_distance": math.isfinite(self.keep_distance) and self.keep_distance >= 0,
        }
        for name, ok in checks.items():
            if not ok:
                raise InputError(f"task_kwargs {name}={getattr(self, name)!r}: out of range")

    @cached_property
    def ranges(self) -> dict[str, tuple[float, float]]:
        """``randomise`` as {knob: (lo, hi)}."""
        return _ranges(self.randomise)

    @property
    def steps(self) -> int:
        """Control periods per episode."""
        return round(self.time_limit / CONTROL_PERIOD)

    def suite_kwargs(self) -> dict:
        """The suite task's arguments: the trainer counts the steps and decides Done itself,
        so the suite task runs without a time limit (and without an end at success)."""
        return {"time_limit": math.inf}

    def plant_kwargs(self, seed: int) -> dict:
        """The plant knobs of the episode of ``seed``: each of ``randomise`` drawn from its
        range (a current's direction uniform; noise gets its own seed); {} without."""
        rng = np.random.default_rng([RANDOMISE_STREAM, seed])
        out: dict = {}
        for knob, (lo, hi) in self.ranges.items():
            value = float(rng.uniform(lo, hi))
            if knob == "current":
                angle = rng.uniform(-math.pi, math.pi)
                out[knob] = (value * math.cos(angle), value * math.sin(angle))
            else:
                out[knob] = value
        if "noise_std" in out:
            out["seed"] = int(rng.integers(2**32))
        return out


def _ranges(text: str) -> dict[str, tuple[float, float]]:
    """``randomise``'s "KNOB=LO:HI,..." as {knob: (lo, hi)}; InputError naming what is wrong."""
    out: dict[str, tuple[float, float]] = {}
    for item in filter(None, (p.strip() for p in str(text).split(","))):
        knob, _, bounds = item.partition("=")
        try:
            lo, hi = (float(v) for v in bounds.split(":"))
        except ValueError:
            lo = hi = math.nan
        if knob not in RANDOMISABLE:
            raise InputError(
                f"task_kwargs randomise {item!r}: expected KNOB=LO:HI, KNOB one of "
                f"{', '.join(RANDOMISABLE)}"
            )
        if not (math.isfinite(lo) and math.isfinite(hi) and 0 <= lo <= hi):
            raise InputError(f"task_kwargs randomise {item!r}: expected 0 <= LO <= HI")
        if knob in out:
            raise InputError(f"task_kwargs randomise {text!r}: {knob} is given twice")
        for end in (lo, hi):  # both ends values the plant takes
            value = (end, 0.0) if knob == "current" else end
            check_plant_kwargs("mujoco", {knob: value}, f"task_kwargs randomise {item!r}:")
        out[knob] = (lo, hi)
    return out


@dataclass(frozen=True)
class CruiseEpisodes(Episodes):
    """``fish/cruise``: start x, y uniform in [1, 7] m, yaw uniform, at rest; the target uniform
    in the same square at least ``min_distance`` away (``fishmj.suite.fish.sample_fixpoint``)."""

    min_distance: float = 1.0  # m between start and target

    def __post_init__(self) -> None:
        super().__post_init__()
        if not (math.isfinite(self.min_distance) and self.min_distance >= 0):
            raise InputError(f"task_kwargs min_distance={self.min_distance!r}: out of range")

    def suite_kwargs(self) -> dict:
        return super().suite_kwargs() | {
            "min_distance": self.min_distance,
            "success_distance": self.success_distance,
            "terminate_on_success": False,  # Done is Algorithm 1's rule, the trainer's
        }


@dataclass(frozen=True)
class MissionEpisodes(Episodes):
    """``school/mission`` (``fishmj.suite.follow_mission.FollowMission``): the target is the eq (1)
    point of a virtual leader swimming a random waypoint mission on the analytic model, driven
    by ``leader_controller`` with its thrust scaled by a factor drawn from
    ``leader_thrust_scale``; no end at success by default (station keeping)."""

    terminate_on_success: bool = False
    leader_controller: str = "pddpg"  # the leader's controller: pddpg, los or a spec
    leader_thrust_scale: tuple[float, float] = (0.8, 1.0)  # range of the leader's thrust factor

    def __post_init__(self) -> None:
        super().__post_init__()
        scale = thrust_scale_range(self.leader_thrust_scale)
        object.__setattr__(self, "leader_thrust_scale", scale)
        if self.leader_controller not in VIRTUAL_LEADERS:
            from fishmj.controllers.spec import parse_spec

            parse_spec(self.leader_controller, "task_kwargs leader_controller")

    def suite_kwargs(self) -> dict:
        return super().suite_kwargs() | {
            "leader_controller": VIRTUAL_LEADERS.get(
                self.leader_controller, self.leader_controller
            ),
            "leader_thrust_scale": self.leader_thrust_scale,
            "success_distance": self.success_distance,
        }


# The virtual leader's controller spec by name (any other spec is taken as given): it swims in
# the analytic model's still water, where an online estimate has nothing to find, so PDDPG flies
# the paper's fixed model (as it did when the shipped follower was trained).
VIRTUAL_LEADERS = {"pddpg": "pddpg+adapt=off", "los": "los"}

TASKS: dict[str, type[Episodes]] = {
    "fish/cruise": CruiseEpisodes,
    "school/mission": MissionEpisodes,
}


def episode_task(task: str, kwargs: dict) -> Episodes:
    """The episodes of suite task ``task`` with arguments ``kwargs``; InputError for an unknown
    task or argument."""
    if task not in TASKS:
        hint = (
            f" ({task}'s episodes are now {RENAMED_TASKS[task]})" if task in RENAMED_TASKS else ""
        )
        raise InputError(f"task={task!r}: expected one of {', '.join(TASKS)}{hint}")
    cls = TASKS[task]
    names = [f.name for f in fields(cls)]
    for key in kwargs:
        if key not in names:
            raise InputError(
                f"task_kwargs {key!r}: not an argument of {task}; expected one of "
                f"{', '.join(names)}"
            )
    try:
        return cls(**kwargs)
    except TypeError as exc:  # a value of the wrong type (a string for a number, ...)
        raise InputError(f"task_kwargs of {task}: {exc}") from None
