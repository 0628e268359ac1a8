"""The files a command reads and writes, checked: an output path or folder that can be written,
an output that is not one of its own inputs, a text or CSV input that can be read. A bad one is
an InputError naming the option or file (the CLI prints it as one stderr line and exits 2)."""

from __future__ import annotations

import csv
import math
from pathlib import Path

import numpy as np

from fishmj.errors import InputError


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
