"""The paper's numbers (Table 1, hyper-parameters, scenarios, reported results).

The package carries its own copy in ``fishmj/data/paper.toml`` so that nothing at run time
reads outside the package.
"""

from __future__ import annotations

import sys
from functools import lru_cache
from importlib import resources
from typing import Any

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib


@lru_cache(maxsize=1)
def paper() -> dict[str, Any]:
    """Return the parsed ``paper.toml`` (cached; treat as read-only)."""
    text = resources.files("fishmj").joinpath("data/paper.toml").read_text()
    return tomllib.loads(text)
