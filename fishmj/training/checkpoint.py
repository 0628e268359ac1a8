"""Training checkpoints without pickled code: a ``torch.save`` of a dict of tensors, numbers and
strings only, read back with ``torch.load(weights_only=True)`` (no arbitrary unpickling); RNG
states are the generators' byte tensors. Policy files are the acting path's
(:mod:`fishmj.controllers.pddpg.policy`).
"""

from __future__ import annotations

import os
import pickle
import zipfile
from pathlib import Path

import torch

from fishmj.controllers.pddpg.policy import first_line
from fishmj.errors import InputError


def save_checkpoint(path: Path, state: dict) -> None:
    """Write ``state`` atomically (temp file, then rename), so a kill never leaves half a file."""
    tmp = path.with_suffix(".tmp")
    torch.save(state, tmp)
    os.replace(tmp, path)


def load_checkpoint(path: Path) -> dict:
    """The state dict of a checkpoint; InputError naming ``path`` when it is missing, empty,
    damaged or holds anything but tensors, numbers and strings (torch's own hint to load it
    with ``weights_only=False``, i.e. to run its pickled code, is not relayed)."""
    if not path.is_file():
        raise InputError(f"{path}: no checkpoint to resume from")
    if path.stat().st_size == 0:
        raise InputError(f"{path}: empty checkpoint (0 bytes)")
    try:
        state = torch.load(path, weights_only=True)
    except pickle.UnpicklingError:
        raise InputError(
            f"{path}: not a fishmj checkpoint (only tensors, numbers and strings "
            "are loaded, and it holds something else or is not a torch file)"
        ) from None
    except (RuntimeError, EOFError, OSError, ValueError, zipfile.BadZipFile) as exc:
        raise InputError(f"{path}: damaged checkpoint ({first_line(exc)})") from None
    if not isinstance(state, dict):
        raise InputError(f"{path}: not a fishmj checkpoint (expected a dict)")
    return state
