"""Checkpoint and policy files without pickled code.

* A training checkpoint is a ``torch.save`` of a dict of tensors, numbers and strings only, read
  back with ``torch.load(weights_only=True)`` (no arbitrary unpickling); RNG states are the
  generators' byte tensors.
* A shipped policy is a numpy ``.npz`` read with ``allow_pickle=False``: the actor's layers
  ``W0, b0, W1, b1, W2, b2`` and the numbers needed to act with it (role, N_p, action scaling,
  d_max).
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import torch

from fishmj.errors import InputError


def save_checkpoint(path: Path, state: dict) -> None:
    """Write ``state`` atomically (temp file, then rename), so a kill never leaves half a file."""
    tmp = path.with_suffix(".tmp")
    torch.save(state, tmp)
    os.replace(tmp, path)


def load_checkpoint(path: Path) -> dict:
    if not path.is_file():
        raise InputError(f"{path}: no checkpoint to resume from")
    return torch.load(path, weights_only=True)


def save_policy(path: Path, layers: list[torch.Tensor], meta: dict[str, float | str]) -> None:
    """Actor ``layers`` ([W0, b0, ...] of one slot) and scalar ``meta`` into an ``.npz``."""
    arrays = {f"{'W' if i % 2 == 0 else 'b'}{i // 2}": t.numpy() for i, t in enumerate(layers)}
    arrays.update({k: np.asarray(v) for k, v in meta.items()})
    np.savez(path, **arrays)


def load_policy(path: str | Path) -> tuple[list[np.ndarray], dict[str, float | str]]:
    """(layers, meta) of a policy ``.npz`` written by :func:`save_policy`."""
    path = Path(path)
    if not path.is_file():
        raise InputError(f"{path}: no such policy file")
    try:
        with np.load(path, allow_pickle=False) as z:
            n = sum(1 for k in z.files if k.startswith("W"))
            layers = [z[f"{p}{i}"] for i in range(n) for p in ("W", "b")]
            meta = {k: z[k].item() for k in z.files if k[0] not in "Wb" or not k[1:].isdigit()}
    except (ValueError, KeyError, OSError) as exc:
        raise InputError(f"{path}: not a PDDPG policy file ({exc})") from None
    if n == 0:
        raise InputError(f"{path}: not a PDDPG policy file (no layers)")
    return layers, meta
