"""Planar geometry: angle wrapping, distance and bearing error, eq (1) follower targets."""

from __future__ import annotations

from typing import Literal

import numpy as np

from fishmj.errors import InputError

Eq1Form = Literal["rigid", "printed"]
POOL_SIZE = 8.0  # m: the pool is [0, 8]^2, the paper's coordinates (Sec. 4.2)


def wrap_angle(angle: np.ndarray | float) -> np.ndarray | float:
    """Wrap to [-pi, pi)."""
    return (angle + np.pi) % (2.0 * np.pi) - np.pi


def target_error(pose: np.ndarray, target: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Distance d_sg and bearing error phi_sg from ``pose`` (..., >=3: x, y, phi) to ``target``
    (..., 2). phi_sg = wrap(atan2(y_g - y, x_g - x) - phi): positive when the target lies to the
    fish's left (counter-clockwise), zero when it swims straight at it."""
    pose = np.asarray(pose, dtype=float)
    target = np.asarray(target, dtype=float)
    dx = target[..., 0] - pose[..., 0]
    dy = target[..., 1] - pose[..., 1]
    return np.hypot(dx, dy), wrap_angle(np.arctan2(dy, dx) - pose[..., 2])


def circle_points(center, radius: float, n: int, first: int = 0) -> np.ndarray:
    """``n`` points (n, 2) evenly spaced counter-clockwise on a circle, starting ``first``
    steps of 2 pi / n past angle 0."""
    angles = 2.0 * np.pi * (np.arange(n) + first) / n
    return np.asarray(center, dtype=float) + radius * np.column_stack(
        [np.cos(angles), np.sin(angles)]
    )


def follower_targets(
    leader_pose: np.ndarray,
    d_f: np.ndarray | float,
    phi_f: np.ndarray | float,
    form: Eq1Form = "rigid",
) -> np.ndarray:
    """Eq (1): target points (n, 2) of n followers at distance ``d_f`` and direction ``phi_f``
    (radians) from the leader at ``leader_pose`` (x, y, phi, ...).

    ``form="rigid"`` (default) uses the angle phi_l + phi_f: the offset turns with the leader, so
    a follower with phi_f = 135 deg stays behind-left of the leader whatever its heading. The
    paper prints phi_f - phi_l (``form="printed"``), which mirrors the offset as the leader
    turns (at phi_l = 90 deg a 135 deg follower would sit ahead-right); it is kept as an option
    for comparison with the text.
    """
    leader_pose = np.asarray(leader_pose, dtype=float)
    if leader_pose.ndim != 1 or leader_pose.shape[0] < 3:
        raise InputError(f"leader_pose: expected (x, y, phi, ...), got shape {leader_pose.shape}")
    d_f = np.atleast_1d(np.asarray(d_f, dtype=float))
    phi_f = np.atleast_1d(np.asarray(phi_f, dtype=float))
    if d_f.shape != phi_f.shape or d_f.ndim != 1:
        raise InputError(
            f"d_f and phi_f: expected equal 1-D shapes, got {d_f.shape}, {phi_f.shape}"
        )
    if not (np.all(np.isfinite(d_f)) and np.all(d_f >= 0)):
        raise InputError(f"d_f={d_f.tolist()}: expected finite distances >= 0")
    if not np.all(np.isfinite(phi_f)):
        raise InputError(f"phi_f={phi_f.tolist()}: expected finite angles")
    x_l, y_l, phi_l = leader_pose[:3]
    if form == "rigid":
        angle = phi_l + phi_f
    elif form == "printed":
        angle = phi_f - phi_l
    else:
        raise InputError(f"form={form!r}: expected 'rigid' or 'printed'")
    return np.stack([x_l + d_f * np.cos(angle), y_l + d_f * np.sin(angle)], axis=-1)
