"""School mission layouts: the data files in the repository's ``tasks/`` folder."""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path
from typing import get_args

import numpy as np

from fishmj.errors import InputError
from fishmj.geometry import POOL_SIZE, Eq1Form, follower_targets
from fishmj.paths import read_text
from fishmj.resources import data_path
from fishmj.validation import check_number, check_points, check_pose, check_positive

TASKS_DIR = data_path("tasks")
MAX_FOLLOWERS = 127  # a school of 128 fish, twice tasks/school64.json


@dataclass(frozen=True)
class Layout:
    """Leader waypoints, switch distance, leader start pose and follower offsets (eq 1)."""

    waypoints: np.ndarray
    switch_distance: float
    leader_start: np.ndarray
    d_f: np.ndarray
    phi_f: np.ndarray  # rad


def available() -> list[str]:
    return sorted(p.stem for p in TASKS_DIR.glob("*.json"))


def layout_path(name_or_path: str) -> Path:
    """The file of layout ``name_or_path``: ``tasks/<name>.json`` for a bare name."""
    path = Path(name_or_path)
    return TASKS_DIR / f"{name_or_path}.json" if not path.suffix else path


def load_layout(name_or_path: str) -> Layout:
    """Layout ``tasks/<name>.json`` or a JSON file path; errors name the file and the field."""
    path = layout_path(name_or_path)
    if not path.is_file():
        raise InputError(f"layout {name_or_path!r}: no such layout; expected one of {available()}")
    try:
        return layout_from_dict(json.loads(read_text("layout", path), parse_float=_finite))
    except json.JSONDecodeError as exc:
        raise InputError(f"{path}: not valid JSON ({exc})") from None
    except (KeyError, TypeError) as exc:
        raise InputError(f"{path}: missing or malformed field {exc}") from None
    except InputError as exc:
        if str(path) in str(exc):
            raise
        raise InputError(f"{path}: {exc}") from None


def _finite(text: str) -> float:
    """A JSON number as a float, InputError naming it when no finite float holds it."""
    value = float(text)
    if not math.isfinite(value):
        raise InputError(f"{text}: beyond the range of a finite number")
    return value


def _no_booleans(value, where: str) -> None:
    """InputError naming the field where ``value`` (a layout's JSON) holds true or false: a
    layout's fields are numbers, and JSON's booleans would pass as 1 and 0."""
    if isinstance(value, bool):
        raise InputError(f"{where}={str(value).lower()}: expected a number")
    if isinstance(value, dict | list):
        for key, item in value.items() if isinstance(value, dict) else enumerate(value):
            _no_booleans(item, f"{where}.{key}" if isinstance(key, str) else f"{where}[{key}]")


def layout_from_dict(data: dict) -> Layout:
    """Validate a layout given as a dict with the fields of the JSON files. Every follower
    must start inside the pool in both eq (1) forms (the task argument ``eq1_form`` picks one;
    a fish that starts outside ends its episode at once)."""
    if not isinstance(data, dict):
        raise InputError(f"layout: expected an object with fields, got {type(data).__name__}")
    for key, value in data.items():
        _no_booleans(value, key)
    missing = {"waypoints", "switch_distance", "leader_start", "followers"} - set(data)
    if missing:
        raise InputError(f"layout: missing field(s) {sorted(missing)}")
    waypoints = check_points("waypoints", data["waypoints"])
    start = check_pose("leader_start", data["leader_start"])
    followers = data["followers"]
    if not isinstance(followers, list) or not all(
        isinstance(f, dict) and {"d_f", "phi_f_deg"} <= set(f) for f in followers
    ):
        raise InputError('followers: expected a list of {"d_f": m, "phi_f_deg": deg}')
    if len(followers) > MAX_FOLLOWERS:
        raise InputError(
            f"followers: {len(followers)} in the layout; expected at most {MAX_FOLLOWERS} "
            "(every step simulates every fish and the school's contacts, so a larger school "
            "runs for hours)"
        )
    d_f = np.array([check_positive("d_f", f["d_f"]) for f in followers], dtype=float)
    phi = np.deg2rad(
        [check_number("phi_f_deg", f["phi_f_deg"], -math.inf, False) for f in followers]
    )
    for form in get_args(Eq1Form):
        for i, xy in enumerate(follower_targets(start, d_f, phi, form=form), start=1):
            if np.any(xy < 0) or np.any(xy > POOL_SIZE):
                raise InputError(
                    f"followers[{i - 1}]: starts at ({xy[0]:.2f}, {xy[1]:.2f}) m "
                    f"({form} eq (1) from leader_start), outside the pool "
                    f"[0, {POOL_SIZE}] m"
                )
    return Layout(
        waypoints=waypoints,
        switch_distance=check_positive("switch_distance", data["switch_distance"]),
        leader_start=start,
        d_f=d_f.reshape(-1),
        phi_f=np.asarray(phi, dtype=float).reshape(-1),
    )
