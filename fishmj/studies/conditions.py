"""A user's own robustness conditions, from a TOML or JSON file (``fishmj robustness
--conditions FILE``).

Each condition has a ``name`` and any of: ``plant`` (``mujoco``, the default, or
``mujoco-exact``), ``knobs`` (the plant's named arguments, as ``--plant-arg`` takes them, e.g.
``mass_scale = 1.3`` or ``current = [0.1, 0.0]``), ``model`` (edits of ``physics.model`` applied
at every episode start from the built model's values, ``FIELD`` or ``FIELD[NAME]`` set to a value
or ``{scale = K}``: :mod:`fishmj.suite.randomize`) and ``randomize`` (an entry point
``FILE.py:NAME`` / ``MODULE:NAME`` of a hook ``randomize(physics, rng)`` run after the edits)::

    [[condition]]
    name = "heavy fish in a current"
    knobs = { mass_scale = 1.3, current = [0.1, 0.0] }

    [[condition]]
    name = "stiff yaw joints"
    model = { dof_damping = { scale = 1.5 }, "body_mass[fish0]" = 9.0 }

JSON holds the same as ``{"condition": [{...}, ...]}``. Every condition is checked when the file
is read (its knobs by :func:`fishmj.plants.check_plant_kwargs`, its edits and hook resolved), so
a bad one is an InputError naming the file and the condition before anything runs. Cells are
keyed by the conditions' content and the hook's source.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from fishmj.errors import InputError
from fishmj.plants import MUJOCO_PLANTS, check_plant_kwargs
from fishmj.suite.randomize import check_edits, resolve_hook

try:
    import tomllib
except ModuleNotFoundError:  # Python 3.10
    import tomli as tomllib

KEYS = ("name", "plant", "knobs", "model", "randomize")


def read_conditions(path: str | Path) -> list[dict[str, Any]]:
    """The conditions of ``path``: dicts ``{name, plant, knobs, model, randomize}``, checked."""
    path = Path(path)
    label = f"--conditions {path}"
    if not path.is_file():
        raise InputError(f"{label}: no such file")
    text = path.read_text(encoding="utf-8", errors="replace")
    try:
        data = json.loads(text) if path.suffix.lower() == ".json" else tomllib.loads(text)
    except (json.JSONDecodeError, tomllib.TOMLDecodeError) as exc:
        kind = "JSON" if path.suffix.lower() == ".json" else "TOML"
        raise InputError(f"{label}: not valid {kind} ({exc})") from None
    items = data.get("condition") if isinstance(data, dict) else None
    if not isinstance(items, list) or not items:
        raise InputError(f"{label}: expected one or more [[condition]] tables (JSON: a list)")
    out, names = [], set()
    for k, item in enumerate(items):
        cond = _check(item, f"{label} condition {k + 1}")
        if cond["name"] in names:
            raise InputError(f"{label}: condition name {cond['name']!r} given twice")
        names.add(cond["name"])
        out.append(cond)
    return out


def _check(item: Any, label: str) -> dict[str, Any]:
    if not isinstance(item, dict):
        raise InputError(f"{label}: expected a table, got {item!r}")
    unknown = [k for k in item if k not in KEYS]
    if unknown:
        raise InputError(f"{label}: unknown key {unknown[0]!r} (expected {', '.join(KEYS)})")
    name = item.get("name")
    if not isinstance(name, str) or not name.strip():
        raise InputError(f"{label}: needs a name (a non-empty string)")
    label = f"{label} ({name!r})"
    plant = item.get("plant", "mujoco")
    if plant not in MUJOCO_PLANTS:
        raise InputError(f"{label}: plant {plant!r}: expected one of {', '.join(MUJOCO_PLANTS)}")
    knobs = item.get("knobs", {})
    if not isinstance(knobs, dict):
        raise InputError(f"{label}: knobs: expected a table of KNOB = VALUE")
    check_plant_kwargs(plant, knobs, f"{label}: knobs")
    edits = check_edits(item.get("model", {}), f"{label}: model")
    hook = item.get("randomize")
    if hook is not None:
        if not isinstance(hook, str):
            raise InputError(f"{label}: randomize: expected FILE.py:NAME or MODULE:NAME")
        try:
            resolve_hook(hook)
        except InputError as exc:
            raise InputError(f"{label}: {exc}") from None
    return {
        "name": name.strip(),
        "plant": plant,
        "knobs": knobs,
        "model": edits,
        "randomize": hook,
    }
