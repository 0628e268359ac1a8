"""The dm_control Environment of a fishmj task, and what the suite's plain factories share:
``name(time_limit, random, **kwargs)`` marked with the task it builds (:func:`builds`), its
keywords the environment's (plant, plant_kwargs, environment_kwargs, randomize) and the task's
(:func:`task_arguments` lists them with their defaults)."""

from __future__ import annotations

import inspect
import math
from collections.abc import Callable
from typing import Any

import numpy as np
from dm_control.rl import control

from fishmj.dynamics import CONTROL_PERIOD
from fishmj.errors import InputError
from fishmj.suite.common import TargetTask
from fishmj.suite.physics import FishPhysics
from fishmj.suite.randomize import Randomization, as_randomization
from fishmj.validation import check_random, check_time_limit

# what a user may pass to dm_control's Environment (fishmj sets the rest)
ENVIRONMENT_OPTIONS = tuple(
    name
    for name in inspect.signature(control.Environment).parameters
    if name not in ("self", "physics", "task", "time_limit", "control_timestep")
)


def make_environment(
    task: TargetTask,
    time_limit: float,
    plant: str,
    plant_kwargs: dict | None,
    environment_kwargs: dict | None,
    randomize: Callable | str | Randomization | None = None,
    seed: int | None = None,
) -> control.Environment:
    """The dm_control Environment of ``task`` on ``plant``, one marker per fish; ``randomize``
    changes its physics every episode (:mod:`fishmj.suite.randomize`, its numbers drawn from
    ``seed``)."""
    task.randomization = as_randomization(randomize)
    if task.randomization is not None:
        task.randomization.seed(seed)
    time_limit = check_time_limit(time_limit)
    environment_kwargs = dict(environment_kwargs or {})
    n_sub_steps = environment_kwargs.pop("n_sub_steps", None)  # the plant's, or refused
    for key in environment_kwargs:
        if key not in ENVIRONMENT_OPTIONS:
            raise InputError(
                f"environment_kwargs {key!r}: expected one of {', '.join(ENVIRONMENT_OPTIONS)}"
            )
    physics = FishPhysics.for_plant(
        plant, n_fish=task.n_fish, n_markers=task.n_fish, plant_kwargs=plant_kwargs
    )
    if not math.isclose(physics.plant.dt, CONTROL_PERIOD):
        raise InputError(
            f"dt={physics.plant.dt:g}: a suite task's plant steps its {CONTROL_PERIOD:g} s "
            "control period (dt is for plants stepped directly)"
        )
    if n_sub_steps is not None and n_sub_steps != physics.n_sub_steps:
        raise InputError(
            f"environment_kwargs n_sub_steps={n_sub_steps!r}: the {CONTROL_PERIOD:g} s control "
            f"period is {physics.n_sub_steps} physics steps on plant {plant!r}"
        )
    steps = time_limit / CONTROL_PERIOD
    task.step_limit = math.ceil(steps - 1e-9) if math.isfinite(steps) else None
    return control.Environment(
        physics,
        task,
        time_limit=time_limit,
        control_timestep=CONTROL_PERIOD,
        **environment_kwargs,
    )


# what every factory takes beside its task's arguments, with the defaults
ENVIRONMENT_ARGUMENTS = {
    "plant": "mujoco",
    "plant_kwargs": None,
    "environment_kwargs": None,
    "randomize": None,
}


def builds(task_class: Callable[..., TargetTask]) -> Callable[[Callable], Callable]:
    """Mark a suite factory as building ``task_class`` (a task class, or a function building
    one), whose arguments the factory takes as keywords (:func:`task_arguments`)."""

    def mark(factory: Callable) -> Callable:
        factory.task_class = task_class
        return factory

    return mark


def task_arguments(factory: Callable) -> dict[str, Any]:
    """Every keyword argument of a suite factory with its default: the factory's own (its
    ``time_limit`` and the task's defaults it sets), the environment's, then its task's."""
    own = {
        k: p.default
        for k, p in inspect.signature(factory).parameters.items()
        if p.kind is not p.VAR_KEYWORD
    }
    task = {
        k: p.default
        for k, p in inspect.signature(factory.task_class).parameters.items()
        if k != "random"
    }
    merged = task | ENVIRONMENT_ARGUMENTS | own
    return {k: merged[k] for k in dict.fromkeys([*own, *ENVIRONMENT_ARGUMENTS, *task])}


def scripted_leader(factory: Callable) -> bool:
    """Whether the factory's task drives its leader by a controller of its own by default
    (``school/follow``, ``school/mission``), which a caller may replace."""
    return task_arguments(factory).get("leader_controller") not in (None, inspect.Parameter.empty)


def build(factory: Callable, time_limit: float, random, **kwargs) -> control.Environment:
    """The Environment ``factory`` returns: ``factory.task_class(random=random, **task
    arguments)`` on the plant and with the options among ``kwargs``
    (:data:`ENVIRONMENT_ARGUMENTS`); a name that is neither is a TypeError naming it."""
    env = {k: kwargs.pop(k, default) for k, default in ENVIRONMENT_ARGUMENTS.items()}
    known = task_arguments(factory)
    for name in kwargs:
        if name not in known:
            raise TypeError(f"{factory.__name__}() got an unexpected keyword argument {name!r}")
    task = factory.task_class(random=check_random(random), **kwargs)
    seed = int(random) if isinstance(random, (int, np.integer)) else None
    return make_environment(task, time_limit, **env, seed=seed)
