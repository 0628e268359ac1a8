"""What machine and software a benchmark ran on (printed in every benchmark's JSON)."""

from __future__ import annotations

import os
import platform
import sys
from importlib import metadata

from fishmj.machine import cpu_name


def machine_info(*packages: str) -> dict:
    """Platform, CPU, core count, Python and the versions of ``packages``."""
    info = {
        "platform": platform.platform(),
        "cpu": cpu_name(),
        "cores": os.cpu_count(),
        "python": sys.version.split()[0],
    }
    for pkg in packages:
        try:
            info[pkg] = metadata.version(pkg)
        except metadata.PackageNotFoundError:
            info[pkg] = None
    return info
