"""Plants by name: ``analytic``, ``mujoco``, ``mujoco-exact`` (see ``make_plant``)."""

from __future__ import annotations

import inspect
from collections.abc import Callable

from fishmj.errors import InputError
from fishmj.plants.base import Plant
from fishmj.validation import check_arguments, check_seed


def _analytic(**kw) -> Plant:
    from fishmj.plants.analytic import AnalyticPlant

    known = inspect.signature(AnalyticPlant).parameters
    for name in kw:
        if name not in known:  # e.g. a MuJoCo knob such as wake or tail_hz
            raise InputError(
                f"{name}: not an argument of the analytic plant (expected one of "
                f"{', '.join(known)})"
            )
    check_arguments(AnalyticPlant, kw)
    return AnalyticPlant(**kw)


def _mujoco(**kw) -> Plant:
    from fishmj.plants.mujoco import MujocoPlant

    check_mujoco_arguments(kw)
    return MujocoPlant(exact=False, **kw)


def _mujoco_exact(**kw) -> Plant:
    from fishmj.plants.mujoco import MujocoPlant

    check_mujoco_arguments(kw)
    return MujocoPlant(exact=True, **kw)


def check_mujoco_arguments(kw: dict) -> None:
    """The MuJoCo plants' arguments and model knobs (fishmj.mjcf.Knobs) checked by type."""
    from fishmj.mjcf import Knobs
    from fishmj.plants.mujoco import MujocoPlant

    check_arguments(MujocoPlant, kw)
    check_arguments(Knobs, kw)
    if kw.get("seed") is not None:
        check_seed("seed", kw["seed"])


MUJOCO_PLANTS = ("mujoco", "mujoco-exact")  # plants that are an MjModel/MjData of their own

PLANTS: dict[str, Callable[..., Plant]] = {
    "analytic": _analytic,
    "mujoco": _mujoco,
    "mujoco-exact": _mujoco_exact,
}


def make_plant(name: str, n_fish: int = 1, **kwargs) -> Plant:
    """Build the plant called ``name`` for ``n_fish`` fish; ``kwargs`` go to its constructor."""
    if name not in PLANTS:
        raise InputError(f"plant {name!r}: expected one of {', '.join(PLANTS)}")
    return PLANTS[name](n_fish=n_fish, **kwargs)


__all__ = ["MUJOCO_PLANTS", "PLANTS", "Plant", "make_plant"]
