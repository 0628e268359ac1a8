"""Metrics of recorded episodes, as ``fishmj run --json`` reports them.

Each task owns its per-episode metrics (``task.metrics(episode)``, e.g.
:meth:`fishmj.suite.fish.Cruise.metrics`); this module is the public call and the summary over
episodes. Windows and thresholds live with their tasks (``CIRCLE_STEADY_S`` in
``fishmj.suite.fish``, ``SQUARE_WINDOW_S`` in ``fishmj.suite.school``).
"""

from __future__ import annotations

import numbers

import numpy as np

from fishmj.suite.common import TargetTask
from fishmj.suite.episode import Episode
from fishmj.suite.school import SQUARE_WINDOW_S

__all__ = ["SQUARE_WINDOW_S", "episode_metrics", "summarize"]


def episode_metrics(task: TargetTask, ep: Episode) -> dict:
    """Metrics of one episode of ``task`` (the keys depend on the task: ``task.metrics``)."""
    return task.metrics(ep)


def _mean(values: list) -> float:
    arr = np.asarray(values, dtype=float)
    return float(np.nanmean(arr)) if np.any(np.isfinite(arr)) else float("nan")


def _means(entries: list[dict]) -> dict:
    """Means over episodes of every number in ``entries`` (dicts with the same keys); other
    values (a controller's name) are taken from the first."""
    return {
        k: _mean([e[k] for e in entries]) if isinstance(v, numbers.Number) else v
        for k, v in entries[0].items()
    }


def summarize(per_episode: list[dict]) -> dict:
    """Means over episodes, with the interface's keys (success_rate, mean_return, episodes...),
    the leader's and each follower's entry where a task has them."""
    first = per_episode[0]
    out: dict = {
        "episodes": len(per_episode),
        "success_rate": _mean([m["success"] for m in per_episode]),
        "mean_return": _mean([m["return"] for m in per_episode]),
    }
    out |= _means(
        [
            {k: v for k, v in m.items() if k not in ("return", "success", "leader", "followers")}
            for m in per_episode
        ]
    )
    if "leader" in first:
        out["leader"] = _means([m["leader"] for m in per_episode])
        # follower i over the episodes that have one (school/random's schools differ in size)
        n_followers = max(len(m["followers"]) for m in per_episode)
        out["followers"] = [
            _means([m["followers"][i] for m in per_episode if i < len(m["followers"])])
            for i in range(n_followers)
        ]
    return out
