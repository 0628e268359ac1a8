"""The dm_control Environment of a fishmj task and the suite's factories: ``name(time_limit,
random, plant, plant_kwargs, environment_kwargs, randomize, *, <the task's arguments>)``."""

from __future__ import annotations

import inspect
import math
from collections.abc import Callable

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


_ENVIRONMENT_PARAMETERS = (
    inspect.Parameter("time_limit", inspect.Parameter.POSITIONAL_OR_KEYWORD, annotation="float"),
    inspect.Parameter("random", inspect.Parameter.POSITIONAL_OR_KEYWORD, default=None),
    inspect.Parameter(
        "plant", inspect.Parameter.POSITIONAL_OR_KEYWORD, default="mujoco", annotation="str"
    ),
    inspect.Parameter(
        "plant_kwargs",
        inspect.Parameter.POSITIONAL_OR_KEYWORD,
        default=None,
        annotation="dict | None",
    ),
    inspect.Parameter(
        "environment_kwargs",
        inspect.Parameter.POSITIONAL_OR_KEYWORD,
        default=None,
        annotation="dict | None",
    ),
    inspect.Parameter(
        "randomize", inspect.Parameter.POSITIONAL_OR_KEYWORD, default=None, annotation="object"
    ),
)


def task_factory(
    name: str, task_class: Callable[..., TargetTask], time_limit: float, doc: str, **defaults
):
    """A suite factory ``name(time_limit, random, plant, plant_kwargs, environment_kwargs, *,
    <task_class's arguments>)`` whose task is ``task_class(random=random, **task_args)``
    (``task_class``: a task class, or a function building one).

    ``defaults`` replace the class's own defaults for this task. The factory carries the real
    ``__signature__`` (so ``inspect``, ``help()`` and the studies see every task argument) and
    binds calls against it: an unknown argument is a TypeError naming it."""
    task_params = [
        p for p in inspect.signature(task_class).parameters.values() if p.name != "random"
    ]
    if any(p.kind in (p.VAR_POSITIONAL, p.VAR_KEYWORD) for p in task_params):
        raise TypeError(f"{name}: {task_class.__name__} must name its arguments (no *args, **kw)")
    unknown = set(defaults) - {p.name for p in task_params}
    if unknown:
        raise TypeError(f"{name}: {task_class.__name__} has no arguments {sorted(unknown)}")
    signature = inspect.Signature(
        [
            _ENVIRONMENT_PARAMETERS[0].replace(default=time_limit),
            *_ENVIRONMENT_PARAMETERS[1:],
            *(
                p.replace(kind=p.KEYWORD_ONLY, default=defaults.get(p.name, p.default))
                for p in task_params
            ),
        ]
    )
    env_names = [p.name for p in _ENVIRONMENT_PARAMETERS]

    def factory(*args, **kwargs) -> control.Environment:
        bound = signature.bind(*args, **kwargs)
        bound.apply_defaults()
        env_args = {k: bound.arguments.pop(k) for k in env_names}
        random = env_args.pop("random")
        task = task_class(random=check_random(random), **bound.arguments)
        seed = int(random) if isinstance(random, (int, np.integer)) else None
        return make_environment(task, **env_args, seed=seed)

    factory.__name__ = factory.__qualname__ = name
    factory.__doc__ = doc
    factory.__signature__ = signature
    return factory
