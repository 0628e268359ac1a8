"""Helpers shared by CLI commands: parsing vectors, reading/writing CSV, printing JSON."""

from __future__ import annotations

import argparse
import csv
import json
import math
import sys
from pathlib import Path
from typing import Any

import numpy as np

from fishmj.errors import InputError


def add_command(sub, name: str, help: str, func) -> argparse.ArgumentParser:
    """Add sub-command ``name`` whose --help shows defaults."""
    p = sub.add_parser(
        name, help=help, description=help, formatter_class=argparse.ArgumentDefaultsHelpFormatter
    )
    p.set_defaults(func=func)
    return p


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


def read_csv_columns(path: str, columns: list[str]) -> np.ndarray:
    """Rows of a CSV whose header is exactly ``columns``, as a float array (T, len(columns))."""
    file = Path(path)
    if not file.is_file():
        raise InputError(f"{path}: no such file")
    with file.open(newline="") as fh:
        reader = csv.reader(fh)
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


def write_csv(path: str | None, columns: list[str], rows: np.ndarray) -> None:
    """Write ``rows`` under ``columns`` to ``path`` (stdout when None)."""
    fh = sys.stdout if path is None else check_output_file("--out", path).open("w", newline="")
    try:
        w = csv.writer(fh)
        w.writerow(columns)
        w.writerows([[repr(float(v)) for v in row] for row in rows])
    finally:
        if path is not None:
            fh.close()


def check_output_file(option: str, path: str) -> Path:
    """``path`` as a Path to write, or InputError naming ``option`` when it is a folder or a
    folder on its way is a file; missing folders are created."""
    file = Path(path)
    if file.is_dir():
        raise InputError(f"{option} {path}: is a folder; expected a file path")
    check_output_dir(option, str(file.parent))
    return file


def check_output_dir(option: str, path: str) -> Path:
    """``path`` as a folder to write into (created if missing), or InputError naming ``option``
    when it or a folder on its way is a file."""
    folder = Path(path)
    for p in (folder, *folder.parents):
        if p.exists():
            if not p.is_dir():
                raise InputError(f"{option} {path}: {p} is a file; expected a folder")
            break
    folder.mkdir(parents=True, exist_ok=True)
    return folder


def print_json(obj: Any) -> None:
    """Print ``obj`` as one JSON line on stdout (the last line of a --json command)."""
    print(json.dumps(obj, default=_jsonable))


def _jsonable(obj: Any) -> Any:
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    if isinstance(obj, np.generic):
        return obj.item()
    raise TypeError(f"not JSON serialisable: {type(obj)}")
