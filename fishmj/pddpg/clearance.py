"""How far two fish's bodies reach into each other: the follow episodes' clearance penalty.

A body is the horizontal section of the MJCF collision geom (an ellipse of semi-axes
``BODY_HALF``, models/fish.xml). :func:`overlap` samples points along each fish's long axis,
tail to nose, and measures the deepest of them inside the other's ellipse grown by the half
width of the first and ``MARGIN``: 0 while the bodies keep about ``MARGIN`` apart, about 0.26
when they touch side by side or nose to tail, 1 with one's axis through the other's centre. It
needs only the two states, so it is the same on every plant.
"""

from __future__ import annotations

import numpy as np

BODY_HALF = (0.30, 0.07)  # m, the collision ellipsoid's semi-axes in the plane
MARGIN = 0.05  # m of clearance between the bodies that still costs nothing
AXIS_SAMPLES = np.linspace(-1.0, 1.0, 5)  # points of a body's axis, in half-lengths


def _depth(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """How deep the axis of fish ``a`` (..., >=3) reaches into fish ``b``'s grown ellipse."""
    heading = np.stack([np.cos(a[..., 2]), np.sin(a[..., 2])], axis=-1)
    points = a[..., None, :2] + BODY_HALF[0] * AXIS_SAMPLES[:, None] * heading[..., None, :]
    rel = points - b[..., None, :2]
    c, s = np.cos(b[..., 2])[..., None], np.sin(b[..., 2])[..., None]
    x, y = c * rel[..., 0] + s * rel[..., 1], -s * rel[..., 0] + c * rel[..., 1]
    grow = BODY_HALF[1] + MARGIN  # a's half width, then the margin
    rho = np.hypot(x / (BODY_HALF[0] + grow), y / (BODY_HALF[1] + grow))
    return np.clip(1.0 - rho.min(axis=-1), 0.0, 1.0)


def overlap(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """The deeper of fish ``a`` in ``b`` and ``b`` in ``a`` (..., states (..., >=3)), in [0, 1]."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    return np.maximum(_depth(a, b), _depth(b, a))
