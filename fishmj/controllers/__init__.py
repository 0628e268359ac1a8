"""Controllers by name: ``pddpg``, ``nmpc``, ``los`` (see ``make_controller``)."""

from __future__ import annotations

import importlib

from fishmj.controllers.base import Controller, Role, StepStats, action_bounds
from fishmj.errors import InputError

# name -> "module:Class"; modules are imported on first use (torch and CasADi load slowly).
CONTROLLERS: dict[str, str] = {
    "los": "fishmj.controllers.los:LOSController",
    "nmpc": "fishmj.controllers.nmpc:NMPCController",
    "pddpg": "fishmj.controllers.pddpg:PDDPGController",
    "selector": "fishmj.controllers.selector:SelectorController",
}


def make_controller(name: str, role: Role = "follower", **kwargs) -> Controller:
    """Build the controller called ``name`` for ``role``; ``kwargs`` go to its constructor."""
    if name not in CONTROLLERS:
        raise InputError(f"controller {name!r}: expected one of {', '.join(CONTROLLERS)}")
    module, cls = CONTROLLERS[name].split(":")
    return getattr(importlib.import_module(module), cls)(role=role, **kwargs)


def spec_name(spec: str) -> str:
    """The controller a spec builds: ``pddpg`` for ``pddpg:PATH`` and ``pddpg+lead=K``."""
    return "pddpg" if spec.startswith(("pddpg:", "pddpg+")) else spec


def controller_from_spec(spec: str, role: Role = "follower") -> Controller:
    """A controller from a name or ``pddpg[:PATH][+lead=K]``: PDDPG acting with the policy file
    PATH, its ``distance_lead`` set to K control periods."""
    kwargs: dict = {}
    if spec.startswith("pddpg"):
        spec, sep, lead = spec.partition("+lead=")
        if sep:
            try:
                kwargs["distance_lead"] = float(lead)
            except ValueError:
                raise InputError(f"{spec}+lead={lead}: expected a number of periods") from None
    if spec.startswith("pddpg:"):
        return make_controller("pddpg", role=role, policy=spec.split(":", 1)[1], **kwargs)
    return make_controller(spec, role=role, **kwargs)


__all__ = [
    "CONTROLLERS",
    "Controller",
    "Role",
    "StepStats",
    "action_bounds",
    "controller_from_spec",
    "make_controller",
    "spec_name",
]
