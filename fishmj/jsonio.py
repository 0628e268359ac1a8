"""Strict JSON: numpy values made native and NaN or infinity made null, so that every parser
(``json.loads`` with ``parse_constant`` raising, JavaScript's ``JSON.parse``) reads the output."""

from __future__ import annotations

import json
import math
from typing import Any

import numpy as np


def jsonable(obj: Any) -> Any:
    """``obj`` with numpy values made native and non-finite floats made None."""
    if isinstance(obj, dict):
        return {str(k): jsonable(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple | np.ndarray):
        return [jsonable(v) for v in obj]
    if isinstance(obj, np.generic):
        obj = obj.item()
    if isinstance(obj, float) and not math.isfinite(obj):
        return None
    return obj


def dumps(obj: Any, **kw: Any) -> str:
    """``obj`` as strict JSON text (``kw`` go to ``json.dumps``)."""
    return json.dumps(jsonable(obj), allow_nan=False, **kw)
