"""Plants by name: ``analytic``, ``mujoco``, ``mujoco-exact`` (see ``make_plant``).

Each plant's argument names (:func:`plant_arguments`) and their check
(:func:`check_plant_kwargs`: names, then the plant's own value checks) live here, for
``make_plant``, the CLI's ``--plant-arg`` and condition files alike.
"""

from __future__ import annotations

from collections.abc import Callable

from fishmj.arguments import argument_names
from fishmj.errors import InputError
from fishmj.plants.base import Plant


def _analytic(**kw) -> Plant:
    from fishmj.plants.analytic import AnalyticPlant

    return AnalyticPlant(**kw)


def _mujoco(**kw) -> Plant:
    from fishmj.plants.mujoco import MujocoPlant

    return MujocoPlant(exact=False, **kw)


def _mujoco_exact(**kw) -> Plant:
    from fishmj.plants.mujoco import MujocoPlant

    return MujocoPlant(exact=True, **kw)


MUJOCO_PLANTS = ("mujoco", "mujoco-exact")  # plants that are an MjModel/MjData of their own

PLANTS: dict[str, Callable[..., Plant]] = {
    "analytic": _analytic,
    "mujoco": _mujoco,
    "mujoco-exact": _mujoco_exact,
}
SET_BY_CALLER = ("n_fish", "exact")  # the task's fish count; the plant's name
OBJECTS = ("params", "model")  # arguments that take Python objects (no command-line form)


def plant_class(name: str) -> type[Plant]:
    """The class of plant ``name``, else InputError listing the plants."""
    if name not in PLANTS:
        raise InputError(f"plant {name!r}: expected one of {', '.join(PLANTS)}")
    if name == "analytic":
        from fishmj.plants.analytic import AnalyticPlant

        return AnalyticPlant
    from fishmj.plants.mujoco import MujocoPlant

    return MujocoPlant


def model_knobs() -> list[str]:
    """The MuJoCo plants' model knobs (:class:`fishmj.mjcf.Knobs`)."""
    from fishmj.mjcf import Knobs

    return list(Knobs.__dataclass_fields__)


def plant_arguments(name: str, command_line: bool = False) -> list[str]:
    """The keyword arguments a user may give plant ``name``: its constructor's named arguments
    (the MuJoCo plants' with their model knobs) but n_fish and exact, which the caller sets;
    with ``command_line``, also without those taking Python objects (params, model)."""
    own = argument_names(plant_class(name), SET_BY_CALLER + (OBJECTS if command_line else ()))
    return own + (model_knobs() if name in MUJOCO_PLANTS else [])


def check_plant_names(name: str, kwargs: dict, option: str | None = None) -> dict:
    """``kwargs`` when each is an argument of plant ``name`` (:func:`plant_arguments`), else
    InputError starting with ``option`` (where they come from: ``--plant-arg``, a condition's
    knobs; those hold no Python objects, params or model) and listing the valid names."""
    label = option or "plant_kwargs"
    if not isinstance(kwargs, dict):
        raise InputError(f"{label} {kwargs!r}: expected argument names and values")
    valid = plant_arguments(name, command_line=option is not None)
    for key in kwargs:
        if key not in valid:
            raise InputError(f"{label} {key!r}: unknown key; expected one of {', '.join(valid)}")
    return kwargs


def check_plant_kwargs(name: str, kwargs: dict, option: str | None = None) -> dict:
    """:func:`check_plant_names`, then each value by the plant's own check (``check_kwargs``,
    the one its constructor runs, here without building a model): for values a command takes
    before it builds anything, its error starting with ``option``."""
    check_plant_names(name, kwargs, option)
    try:
        plant_class(name).check_kwargs(kwargs)
    except InputError as exc:
        raise InputError(f"{option} {exc}" if option else str(exc)) from None
    return kwargs


def make_plant(name: str, n_fish: int = 1, **kwargs) -> Plant:
    """Build the plant called ``name`` for ``n_fish`` fish; ``kwargs`` go to its constructor
    (their names checked here, their values by the constructor)."""
    check_plant_names(name, kwargs)
    return PLANTS[name](n_fish=n_fish, **kwargs)


__all__ = [
    "MUJOCO_PLANTS",
    "PLANTS",
    "Plant",
    "check_plant_kwargs",
    "check_plant_names",
    "make_plant",
    "plant_arguments",
]
