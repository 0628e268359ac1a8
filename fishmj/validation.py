"""Domain checks in one place: numbers, seeds, times, poses, points, states and actions, each
returning the value it accepts or raising InputError.

The message names the argument (an option, a task or plant argument) and what was expected;
the CLI prints it as one stderr line and exits 2 (``fishmj.cli.main``). Command-line parsing
is :mod:`fishmj.arguments`; files a command reads and writes, :mod:`fishmj.paths`.
"""

from __future__ import annotations

import math

import numpy as np

from fishmj.errors import InputError
from fishmj.geometry import POOL_SIZE
from fishmj.state import XY

SEED_MAX = 2**32 - 1  # numpy's RandomState (dm_control tasks) takes seeds in [0, 2**32 - 1]
# Body-frame speeds and yaw rate a start state may have. The fish swims below 1 m/s; from far
# beyond these the analytic model's RK4 step overflows and MuJoCo resets the fish to rest.
SPEED_MAX = 10.0  # m/s, |u| and |v|
YAW_RATE_MAX = 10.0  # rad/s, |r|


# ----- numbers, seeds, points ------------------------------------------------------------
def check_number(name: str, value, lo: float, strict: bool, hi: float = math.inf) -> float:
    """``value`` as a finite float >= ``lo`` (> when ``strict``) and <= ``hi`` (a bool or a
    string is not a number)."""
    try:
        number = float(value)
        ok = math.isfinite(number) and (number > lo if strict else number >= lo) and number <= hi
    except (TypeError, ValueError):
        ok = False
    ok = ok and not isinstance(value, bool | np.bool_ | str | bytes)
    if not ok:
        rel = ">" if strict else ">="
        rng = f" and <= {hi}" if math.isfinite(hi) else ""
        raise InputError(f"{name}={value!r}: expected a finite number {rel} {lo}{rng}")
    return number


def check_integer(name: str, value, lo: int = 0) -> int:
    """``value`` as an int >= ``lo`` (an integral float too; a bool is not one)."""
    ok = isinstance(value, int | float | np.integer | np.floating)
    ok = ok and not isinstance(value, bool | np.bool_) and math.isfinite(value)
    if not (ok and float(value).is_integer() and value >= lo):
        raise InputError(f"{name}={value!r}: expected an integer >= {lo}")
    return int(value)


def check_flag(name: str, value) -> bool:
    """``value`` as a bool (on or off), else InputError naming ``name``."""
    if not isinstance(value, bool | np.bool_):
        raise InputError(f"{name}={value!r}: expected on or off")
    return bool(value)


def check_positive(name: str, value: float) -> float:
    """``value`` as a float, or InputError naming ``name`` unless finite and > 0."""
    return check_number(name, value, 0.0, strict=True)


def check_random(random):
    """A task's ``random``: None, a seed in [0, 2**32 - 1] or a numpy RandomState (dm_control's
    choices), else InputError naming ``random``."""
    if random is None or isinstance(random, np.random.RandomState):
        return random
    if isinstance(random, int | np.integer) and not isinstance(random, bool):
        if 0 <= random < 2**32:
            return int(random)
    raise InputError(
        f"random={random!r}: expected a seed in [0, 2**32 - 1], a numpy RandomState or None"
    )


def check_time_limit(value) -> float:
    """An episode's ``time_limit`` in s: > 0, ``inf`` for none (NaN and negatives rejected)."""
    if value == math.inf:
        return math.inf
    return check_number("time_limit", value, 0.0, strict=True)


def check_seed(name: str, seed: int, count: int = 1) -> int:
    """``seed`` when it and the ``count - 1`` seeds after it are in [0, SEED_MAX]."""
    number = isinstance(seed, int | float | np.integer | np.floating) and math.isfinite(seed)
    if (
        not number
        or isinstance(seed, bool)
        or int(seed) != seed
        or not 0 <= seed <= SEED_MAX - (count - 1)
    ):
        span = f" (seeds {seed}..{seed + count - 1} are used)" if count > 1 and number else ""
        raise InputError(f"{name} {seed}: expected an integer in [0, {SEED_MAX}]{span}")
    return int(seed)


def check_jitter(value) -> tuple[float, float]:
    """``start_jitter`` as (metres, radians): two finite numbers >= 0."""
    try:
        pair = tuple(float(v) for v in value)
    except (TypeError, ValueError):
        pair = ()
    if len(pair) != 2 or not all(math.isfinite(v) and v >= 0 for v in pair):
        raise InputError(
            f"start_jitter={value!r}: expected (position m, yaw rad), two finite numbers >= 0"
        )
    return pair


def check_points(name: str, points, pool: float = POOL_SIZE) -> np.ndarray:
    """``points`` as a (k, 2) array of finite points inside the pool, k >= 1."""
    try:
        arr = np.asarray(points, dtype=float)
    except (TypeError, ValueError):
        arr = np.zeros(0)
    if arr.ndim != 2 or arr.shape[0] == 0 or arr.shape[1] != 2:
        raise InputError(f"{name}: expected a non-empty list of (x, y) points, got {points!r}")
    if not np.all(np.isfinite(arr)) or np.any(arr < 0) or np.any(arr > pool):
        raise InputError(f"{name}: expected finite points inside the pool [0, {pool}] m")
    return arr


def check_vector(name: str, value, n: int) -> np.ndarray:
    """``value`` as ``n`` finite numbers (a list or tuple; not a bool or a string), else
    InputError naming ``name``."""
    try:
        arr = np.asarray(value, dtype=float).reshape(-1)
    except (TypeError, ValueError):
        arr = np.zeros(0)
    if arr.shape != (n,) or isinstance(value, str) or not np.all(np.isfinite(arr)):
        raise InputError(f"{name}={value!r}: expected {n} finite numbers")
    return arr


def check_pose(name: str, pose) -> np.ndarray:
    """``pose`` as (x, y, yaw) with (x, y) inside the pool, or InputError naming ``name``."""
    try:
        arr = np.asarray(pose, dtype=float).reshape(-1)
    except (TypeError, ValueError):
        arr = np.zeros(0)
    if arr.shape != (3,) or not np.all(np.isfinite(arr)):
        raise InputError(f"{name}={pose!r}: expected (x, y, yaw) as 3 finite numbers")
    check_points(name, [arr[XY]])
    return arr


def check_action(action, shape: tuple[int, ...]) -> np.ndarray:
    """A task's normalised action as an (n, 2) float array when it is shaped as ``shape`` (the
    action spec's), (n, 2) or flat, else InputError naming the action and the shape."""
    try:
        arr = np.asarray(action, dtype=float)
    except (TypeError, ValueError):
        raise InputError(f"action {action!r}: expected numbers of shape {shape}") from None
    size = math.prod(shape)
    if arr.shape not in (tuple(shape), (size // 2, 2), (size,)):
        raise InputError(
            f"action of shape {arr.shape}: expected shape {shape} "
            "(tau_u, tau_r in [-1, 1] per controlled fish)"
        )
    return arr.reshape(-1, 2)


def check_state(name: str, state: np.ndarray) -> np.ndarray:
    """A state (x, y, phi, u, v, r) whose velocities are within SPEED_MAX and YAW_RATE_MAX."""
    u, v, r = state[3:6]
    if max(abs(u), abs(v)) > SPEED_MAX or abs(r) > YAW_RATE_MAX:
        raise InputError(
            f"{name} {','.join(f'{s:g}' for s in state)}: expected |u|, |v| <= "
            f"{SPEED_MAX:g} m/s and |r| <= {YAW_RATE_MAX:g} rad/s"
        )
    return state
