"""Files that keep what they had: atomic writes, torn-tail repair of append-only logs, digests.

A results file is written to a temporary file beside it and renamed over it, so a kill leaves
either the old file or the new one, never half of one. An append-only log (one record a line)
killed mid-write ends in a torn line; :func:`truncate_torn_tail` cuts it before a resume
appends to it.
"""

from __future__ import annotations

import hashlib
import os
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import IO


@contextmanager
def atomic_writer(path: str | Path, newline: str | None = None) -> Iterator[IO[str]]:
    """A text handle whose content replaces ``path`` when the block ends without an error (the
    temporary file is removed otherwise)."""
    path = Path(path)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "w", encoding="utf-8", newline=newline) as fh:
            yield fh
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def atomic_write_text(path: str | Path, text: str) -> None:
    """Write ``text`` to ``path`` atomically (temporary file, then rename)."""
    with atomic_writer(path) as fh:
        fh.write(text)


def truncate_torn_tail(path: str | Path) -> None:
    """Cut ``path`` (an append-only log of lines) after its last newline: a record a kill left
    half-written is dropped, so the next append starts a line of its own."""
    path = Path(path)
    if not path.is_file():
        return
    with path.open("rb+") as fh:
        data = fh.read()
        if data and not data.endswith(b"\n"):
            fh.truncate(data.rfind(b"\n") + 1)


def file_digest(path: str | Path) -> str:
    """The SHA-256 of a file's bytes (hex, 16 digits): what a cache key needs of an input file."""
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()[:16]
