"""Command-line values: comma lists, ``KEY=VALUE`` options (``--task-arg``, ``--plant-arg``),
and negative numbers argparse would read as options; a bad one is an InputError naming the
option (the CLI prints it as one stderr line and exits 2)."""

from __future__ import annotations

import inspect
import math
import re
from collections.abc import Callable, Iterable
from typing import Any

import numpy as np

from fishmj.errors import InputError


def parse_int_list(name: str, text: str) -> list[int]:
    """Parse ``"1,2,3"`` into integers, or raise InputError naming ``name``."""
    try:
        return [int(v) for v in text.split(",")]
    except ValueError:
        raise InputError(f"{name} {text!r}: expected comma-separated integers") from None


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
