"""Per-task metrics of recorded episodes, as ``fishmj run --json`` reports them.

Windows and thresholds are the paper's where it gives them (phi_sg RMSE / MAE over
t in [10 s, 20 s], Sec. 4.2.3); the circle's "once following" starts at ``CIRCLE_STEADY_S``
= 10 s (about a quarter lap, well after the fish has caught the moving target).
"""

from __future__ import annotations

import numpy as np

from fishmj import metrics
from fishmj.geometry import target_error
from fishmj.paper import paper
from fishmj.runner import Episode
from fishmj.suite.common import TargetTask
from fishmj.suite.fish import Circle, Cruise
from fishmj.suite.school import School

CIRCLE_STEADY_S = 10.0
SQUARE_WINDOW_S: tuple[float, float] = tuple(paper()["results"]["square_metric_window_s"])


def episode_metrics(task: TargetTask, ep: Episode) -> dict:
    """Metrics of one episode of ``task`` (the keys depend on the task's kind)."""
    d, phi = target_error(ep.states, ep.targets)  # (T, n_fish)
    out: dict = {"return": ep.episode_return, "success": bool(ep.success), "duration_s": ep.t[-1]}
    if isinstance(task, Cruise):
        out["overshoot_m"], out["overshoot_deg"] = metrics.cruise_overshoot(
            ep.states[:, 0, :2], ep.targets[0, 0], phi[:, 0]
        )
        out["final_distance_m"] = float(d[-1, 0])
    elif isinstance(task, Circle):
        out["steady_distance_m"] = (
            metrics.steady_distance(d[:, 0], ep.t, CIRCLE_STEADY_S)
            if ep.t[-1] >= CIRCLE_STEADY_S
            else float("nan")
        )
    elif isinstance(task, School):
        t0, t1 = SQUARE_WINDOW_S
        have_window = ep.t[-1] >= t1
        out["leader"] = {"path_length_m": metrics.path_length(ep.states[:, 0, :2])}
        followers = []
        for i in range(1, task.n_fish):
            f = {
                "controller": ep.controllers[i],
                "path_length_m": metrics.path_length(ep.states[:, i, :2]),
            }
            if have_window:
                f["phi_rmse_deg"], f["phi_mae_deg"] = metrics.rmse_mae_deg(phi[:, i], ep.t, t0, t1)
                f["mean_distance_m"] = float(np.mean(d[metrics.window(ep.t, t0, t1), i]))
            else:
                f["phi_rmse_deg"] = f["phi_mae_deg"] = f["mean_distance_m"] = float("nan")
            followers.append(f)
        out["followers"] = followers
    return out


def _mean(values: list) -> float:
    arr = np.asarray(values, dtype=float)
    return float(np.nanmean(arr)) if np.any(np.isfinite(arr)) else float("nan")


def summarize(per_episode: list[dict]) -> dict:
    """Means over episodes, with the interface's keys (success_rate, mean_return, episodes...)."""
    out: dict = {
        "episodes": len(per_episode),
        "success_rate": _mean([m["success"] for m in per_episode]),
        "mean_return": _mean([m["return"] for m in per_episode]),
    }
    first = per_episode[0]
    for key in ("overshoot_m", "overshoot_deg", "final_distance_m", "steady_distance_m"):
        if key in first:
            out[key] = _mean([m[key] for m in per_episode])
    if "leader" in first:
        out["leader"] = {
            "path_length_m": _mean([m["leader"]["path_length_m"] for m in per_episode])
        }
        out["followers"] = [
            {"controller": f["controller"]}
            | {
                k: _mean([m["followers"][i][k] for m in per_episode])
                for k in f
                if k != "controller"
            }
            for i, f in enumerate(first["followers"])
        ]
    return out
