"""The paper's metrics, computed from recorded trajectories.

* path length: sum of the distances between consecutive positions;
* phi_sg RMSE / MAE (deg) over a time window, t in [10 s, 20 s] for the square (Sec. 4.2.3);
* steady following distance: mean d_sg once following (circle, Sec. 4.2.2: t >= ``t_steady``);
* cruise overshoot: ``overshoot_m`` is the largest distance of the path from the straight
  start-target line on the far side from where the fish started turning (a path that swings
  past the line); ``overshoot_deg`` is the largest |phi_sg| after phi_sg first changes sign
  (the heading swinging past the bearing to the target).
"""

from __future__ import annotations

import numpy as np

from fishmj.errors import InputError


def path_length(xy: np.ndarray) -> float:
    """Length of the polyline ``xy`` (T, 2) in m."""
    xy = np.asarray(xy, dtype=float)
    return float(np.sum(np.hypot(*np.diff(xy, axis=0).T))) if len(xy) > 1 else 0.0


def window(t: np.ndarray, t0: float, t1: float) -> np.ndarray:
    """Boolean mask of samples with t0 <= t <= t1 (raises if empty)."""
    mask = (np.asarray(t) >= t0 - 1e-9) & (np.asarray(t) <= t1 + 1e-9)
    if not mask.any():
        raise InputError(f"metric window [{t0}, {t1}] s: no samples (episode too short?)")
    return mask


def rmse_mae_deg(phi_sg: np.ndarray, t: np.ndarray, t0: float, t1: float) -> tuple[float, float]:
    """RMSE and MAE of phi_sg (rad in, degrees out) over t in [t0, t1]."""
    err = np.rad2deg(np.asarray(phi_sg)[window(t, t0, t1)])
    return float(np.sqrt(np.mean(err**2))), float(np.mean(np.abs(err)))


def steady_distance(d_sg: np.ndarray, t: np.ndarray, t_steady: float) -> float:
    """Mean d_sg over t >= t_steady."""
    return float(np.mean(np.asarray(d_sg)[window(t, t_steady, np.inf)]))


def cruise_overshoot(xy: np.ndarray, target: np.ndarray, phi_sg: np.ndarray) -> tuple[float, float]:
    """(overshoot_m, overshoot_deg) of a fix-point run, as defined in the module docstring."""
    xy = np.asarray(xy, dtype=float)
    line = np.asarray(target, dtype=float) - xy[0]
    n = np.array([-line[1], line[0]]) / max(np.hypot(*line), 1e-9)
    side = (xy - xy[0]) @ n  # signed distance from the start-target line
    phi_sg = np.asarray(phi_sg, dtype=float)
    turn_side = np.sign(phi_sg[0]) if phi_sg[0] != 0 else 1.0
    overshoot_m = float(
        max(0.0, np.max(turn_side * side))
    )  # heading right of the line -> left is past it
    flipped = np.flatnonzero(np.sign(phi_sg) == -turn_side)
    overshoot_deg = float(np.rad2deg(np.max(np.abs(phi_sg[flipped[0] :])))) if flipped.size else 0.0
    return overshoot_m, overshoot_deg
