"""Input validation in one place: each check returns the value it accepts or raises InputError.

The message names the argument (an option, a task or plant argument, a file) and what was
expected; the CLI prints it as one stderr line and exits 2 (``fishmj.cli.main``).
"""

from __future__ import annotations

import csv
import inspect
import math
import re
from collections.abc import Callable, Iterable
from pathlib import Path
from typing import Any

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


def parse_int_list(name: str, text: str) -> list[int]:
    """Parse ``"1,2,3"`` into integers, or raise InputError naming ``name``."""
    try:
        return [int(v) for v in text.split(",")]
    except ValueError:
        raise InputError(f"{name} {text!r}: expected comma-separated integers") from None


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


def parse_vector(name: str, text: str, n: int) -> np.ndarray:
    """Parse ``"a,b,c"`` into ``n`` finite floats, or raise InputError naming ``name``."""
    parts = text.split(",")
    try:
        values = [float(p) for p in parts]
    except ValueError:
        raise InputError(f"{name} {text!r}: expected {n} comma-separated numbers") from None
    if len(values) != n or not all(math.isfinite(v) for v in values):
        raise InputError(f"{name} {text!r}: expected {n} comma-separated finite numbers")
    return np.array(values)


# ----- KEY=VALUE arguments (--task-arg, --plant-arg) -------------------------------------
_BOOLEANS = {"on": True, "true": True, "yes": True, "off": False, "false": False, "no": False}


def parse_value(text: str) -> Any:
    """A command-line value: a boolean (on/off/true/false/yes/no), a number, a comma list of
    numbers (a tuple), ``none``, else the string itself."""
    low = text.strip().lower()
    if low in _BOOLEANS:
        return _BOOLEANS[low]
    if low in ("none", "null"):
        return None
    numbers = [_number(p) for p in text.split(",")]
    if all(v is not None for v in numbers):
        return numbers[0] if len(numbers) == 1 else tuple(numbers)
    return text


def _number(text: str) -> int | float | None:
    try:
        return int(text)
    except ValueError:
        pass
    try:
        return float(text)
    except ValueError:
        return None


def argument_names(func: Callable, exclude: Iterable[str] = ()) -> list[str]:
    """The named arguments of ``func`` (a class: its constructor), without ``exclude``."""
    params = inspect.signature(func).parameters.values()
    return [
        p.name
        for p in params
        if p.kind in (p.POSITIONAL_OR_KEYWORD, p.KEYWORD_ONLY) and p.name not in exclude
    ]


def parse_key_values(
    option: str, items: Iterable[str], valid: Iterable[str] | None = None
) -> dict[str, Any]:
    """``KEY=VALUE`` items as a dict of parsed values; a key not in ``valid`` (None: any key,
    the caller checks them) is an InputError naming ``option`` and the key and listing the
    valid keys."""
    valid = None if valid is None else list(valid)
    out: dict[str, Any] = {}
    for item in items:
        key, sep, text = item.partition("=")
        key = key.strip()
        if not sep or not key:
            raise InputError(f"{option} {item!r}: expected KEY=VALUE")
        if valid is not None and key not in valid:
            raise InputError(f"{option} {key!r}: unknown key; expected one of {', '.join(valid)}")
        out[key] = parse_value(text)
    return out


# ----- files -----------------------------------------------------------------------------
def check_output_file(option: str, path: str) -> Path:
    """``path`` as a Path to write, or InputError naming ``option`` when it is a folder or its
    folder cannot be created; missing folders are created."""
    file = Path(path)
    if file.is_dir():
        raise InputError(f"{option} {path}: is a folder; expected a file path")
    check_output_dir(option, str(file.parent))
    return file


def check_not_input(option: str, path: str | None, inputs: dict[str, str]) -> None:
    """InputError naming ``option`` when output ``path`` is one of the files ``inputs`` (option
    -> path) reads: writing it would overwrite the input it is made from."""
    if path is None:
        return
    out = Path(path).resolve()
    for name, src in inputs.items():
        if out == Path(src).resolve():
            raise InputError(
                f"{option} {path}: is the {name} file; expected another file (it would "
                "overwrite its own input)"
            )


def check_output_dir(option: str, path: str) -> Path:
    """``path`` as a folder to write into (created if missing), or InputError naming ``option``
    when it or a folder on its way is a file, or it cannot be created."""
    folder = Path(path)
    for p in (folder, *folder.parents):
        if p.exists():
            if not p.is_dir():
                raise InputError(f"{option} {path}: {p} is a file; expected a folder")
            break
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise InputError(f"{option} {path}: cannot create the folder ({exc.strerror})") from None
    return folder


def read_text(name: str, path: str | Path) -> str:
    """The UTF-8 text of file ``path`` (a byte-order mark, as spreadsheet programs write, is
    dropped), or InputError naming ``name`` (missing, unreadable or not UTF-8)."""
    file = Path(path)
    if not file.is_file():
        raise InputError(f"{name} {path}: no such file")
    try:
        return file.read_text(encoding="utf-8-sig")
    except UnicodeDecodeError as exc:
        raise InputError(f"{name} {path}: not UTF-8 text (byte {exc.start})") from None
    except OSError as exc:
        raise InputError(f"{name} {path}: cannot read ({exc.strerror})") from None


def read_csv_columns(path: str, columns: list[str], name: str = "file") -> np.ndarray:
    """Rows of a CSV whose header is exactly ``columns``, as a float array (T, len(columns))."""
    reader = csv.reader(read_text(name, path).splitlines())
    header = next(reader, None)
    if header is None or [h.strip() for h in header] != columns:
        raise InputError(f"{path}: expected header {','.join(columns)}, got {header}")
    rows = []
    for lineno, row in enumerate(reader, start=2):
        if not row or all(not c.strip() for c in row):
            continue
        try:
            values = [float(c) for c in row]
        except ValueError:
            raise InputError(f"{path} line {lineno}: expected numbers, got {row}") from None
        if len(values) != len(columns) or not all(math.isfinite(v) for v in values):
            raise InputError(
                f"{path} line {lineno}: expected {len(columns)} finite numbers, got {row}"
            )
        rows.append(values)
    if not rows:
        raise InputError(f"{path}: no data rows")
    return np.array(rows)


_NEGATIVE = re.compile(r"-\.?\d[\d.,eE+\-]*")


def join_negative_values(argv: list[str]) -> list[str]:
    """``["--init", "-50,0,..."]`` -> ``["--init=-50,0,..."]``: argparse takes a value that starts
    with ``-`` (a negative number list) for an option and rejects it otherwise."""
    out: list[str] = []
    for arg in argv:
        prev = out[-1] if out else ""
        if _NEGATIVE.fullmatch(arg) and prev.startswith("--") and "=" not in prev:
            out[-1] = f"{prev}={arg}"
        else:
            out.append(arg)
    return out
