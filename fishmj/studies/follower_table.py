"""The follower comparison: every follower controller on every school layout, plant
and eq-(1) form, with the same leader, scored by the paper's phi_sg RMSE / MAE over t in
[10 s, 20 s] and the mean follower-target distance over that window, beside the followers' score
(the suite's, ``followers_score``: 0-1000 over the whole episode).

    fishmj follower-table [--followers SPEC,...] [--leader SPEC] [--seeds N] [--first-seed S]
        [--plant-arg KEY=VALUE] [--n-followers N] [--json]

Each cell (layout, plant, eq1_form, follower controller) runs ``seeds`` episodes (start jitter
drawn from seeds ``first_seed``, ``first_seed + 1``, ...) with every follower of the layout
driven by that controller and the leader by ``--leader`` (default ``pddpg``, the shipped
leader). The layout ``random`` is the task ``school/random``, one row per seed S
(``random:S``, one episode on the school that S draws: N seeds = N layouts). Followers and
leader are controller specs (:mod:`fishmj.controllers.spec`, e.g. ``pddpg:PATH`` a policy
file, ``pddpg+lead=0`` no distance lead). Figures are means over seeds and over the layout's
followers (the progress lines and the JSON add how close each follower's centre comes to the
leader's and the leader's slowest and top surge speed over the window: a follower that pushes
the leader shows as a leader faster than it swims alone, one that blocks it as a leader that
all but stops); ``wins`` says, per (layout, plant, form), whether the first controller has the
lowest RMSE (``lowest_rmse``) with mean distance <= ``max_distance`` (0.6 m, ``close``).
``--plant-arg`` sets a model knob of the MuJoCo plants (:class:`fishmj.mjcf.Knobs`, e.g.
``fish_contacts=off``); the analytic plant has none.
"""

from __future__ import annotations

import sys
import time

import numpy as np

from fishmj import metrics, suite
from fishmj.controllers import Controller, controller_from_spec
from fishmj.errors import InputError
from fishmj.runner import ControllerPolicy, run_episode
from fishmj.studies.stats import mean_ci
from fishmj.suite.school import SQUARE_WINDOW_S
from fishmj.suite.summary import episode_metrics

LAYOUTS = ("square", "triangle", "zigzag")
RANDOM = "random"  # the layout name of the task school/random (one drawn school per seed)
PLANTS = ("analytic", "mujoco")
FORMS = ("rigid", "printed")
FOLLOWERS = ("pddpg", "nmpc", "los")  # the default comparison, the first is compared


def contact_figures(episode) -> tuple[list[float], float, float]:
    """How close each follower's centre comes to the leader's over t in [10, 20] s (m), and
    the leader's top and slowest surge speed there (m/s): above what it swims alone, a
    follower pushes it; near zero, a follower blocks it. NaN for an episode shorter than the
    window, as the task's own figures."""
    if episode.t[-1] < SQUARE_WINDOW_S[1]:
        return [float("nan")] * (episode.states.shape[1] - 1), float("nan"), float("nan")
    w = metrics.window(episode.t, *SQUARE_WINDOW_S)
    rel = episode.states[w, 1:, :2] - episode.states[w, :1, :2]
    surge = episode.states[w, 0, 3]
    return (
        np.hypot(rel[..., 0], rel[..., 1]).min(axis=0).tolist(),
        float(surge.max()),
        float(surge.min()),
    )


def follower_figures(episodes: list[dict], follower: str, leader: str) -> dict[str, list[float]]:
    """phi_sg RMSE / MAE (deg) and mean distance (m) over t in [10, 20] s, and the score
    (``followers_score``: each follower's suite score, 0-1000), of every follower in
    the school episodes ``episodes`` (``task_kwargs`` of ``school/square``, each with its
    ``random`` seed; a ``layout`` in them replaces the square, ``random`` is school/random's
    school of that seed), every follower driven by
    ``follower`` and the leader by ``leader``; and :func:`contact_figures` (the leader's
    speeds once per follower)."""
    figures: dict[str, list[float]] = {
        "phi_rmse_deg": [],
        "phi_mae_deg": [],
        "mean_distance_m": [],
        "followers_score": [],
        "closest_to_leader_m": [],
        "leader_top_speed_m_s": [],
        "leader_slowest_speed_m_s": [],
    }
    followers: list[Controller] = []  # built once; every episode resets them
    lead = controller_from_spec(leader, "leader")
    for kwargs in episodes:
        task = "square"
        if kwargs.get("layout") == RANDOM:
            task, kwargs = RANDOM, {k: v for k, v in kwargs.items() if k != "layout"}
        env = suite.load("school", task, task_kwargs=kwargs)
        n = env.task.n_controlled
        while len(followers) < n - 1:
            followers.append(controller_from_spec(follower, "follower"))
        ctrls: list[str | Controller] = [lead, *followers[: n - 1]]
        names = [leader] + [follower] * (n - 1)
        policy = ControllerPolicy(env.task, ctrls, seed=kwargs["random"], names=names)
        episode = run_episode(env, policy)
        closest, top, slowest = contact_figures(episode)
        for f, near in zip(episode_metrics(env.task, episode)["followers"], closest):
            f |= {
                "followers_score": f["score"],
                "closest_to_leader_m": near,
                "leader_top_speed_m_s": top,
                "leader_slowest_speed_m_s": slowest,
            }
            for key, values in figures.items():
                values.append(f[key])
    return figures


def run_cell(
    layout: str,
    plant: str,
    form: str,
    follower: str,
    leader: str,
    seeds: list[int],
    time_limit: float,
    knobs: dict | None = None,
    n_followers: int | None = None,
) -> dict:
    """Mean follower figures of one cell over ``seeds`` (and the layout's followers, or its
    first ``n_followers``); ``knobs`` (model knobs) apply where ``plant`` is a MuJoCo plant."""
    plant_kwargs = (knobs or None) if plant.startswith("mujoco") else None
    episodes = [
        {
            "layout": RANDOM if layout.startswith(RANDOM + ":") else layout,
            "plant": plant,
            "random": s,
            "eq1_form": form,
            "time_limit": time_limit,
            "plant_kwargs": plant_kwargs,
            "n_followers": n_followers,
        }
        for s in seeds
    ]
    figures = follower_figures(episodes, follower, leader)
    return {
        "layout": layout,
        "plant": plant,
        "eq1_form": form,
        "follower": follower,
        **{key: float(np.mean(values)) for key, values in figures.items()},
        "phi_rmse_deg_per_run": [round(float(v), 2) for v in figures["phi_rmse_deg"]],
    }


def layout_rows(layouts, seeds: list[int]) -> list[tuple[str, list[int]]]:
    """(row label, seeds) per layout: a named layout runs every seed; ``random`` gives one row
    per seed S, ``random:S``, the school that seed draws, and ``random:S`` that row alone."""
    rows = []
    for layout in layouts:
        if layout == RANDOM:
            rows += [(f"{RANDOM}:{s}", [s]) for s in seeds]
        elif layout.startswith(RANDOM + ":"):
            seed = layout.partition(":")[2]
            if not seed.isdigit() or int(seed) >= 2**32:
                raise InputError(f"--layouts {layout}: expected random:SEED, SEED in 0..2**32-1")
            rows.append((f"{RANDOM}:{int(seed)}", [int(seed)]))
        else:
            rows.append((layout, seeds))
    return rows


def follower_table(
    followers: list[str],
    leader: str = "pddpg",
    seeds: int = 3,
    layouts=LAYOUTS,
    plants=PLANTS,
    forms=FORMS,
    time_limit: float = 25.0,
    max_distance: float = 0.6,
    progress: bool = True,
    knobs: dict | None = None,
    n_followers: int | None = None,
    first_seed: int = 0,
) -> dict:
    """Every cell, and per (layout, plant, form) whether ``followers[0]`` wins (its RMSE the
    lowest, ``lowest_rmse``, and its mean distance <= ``max_distance``, ``close``); ``knobs``
    are model knobs of the MuJoCo plants; ``n_followers``: each layout's first N followers
    (None: all)."""
    rows = layout_rows(layouts, list(range(first_seed, first_seed + seeds)))
    cells = []
    for layout, row_seeds in rows:
        for plant in plants:
            for form in forms:
                for f in followers:
                    t0 = time.perf_counter()
                    cells.append(
                        run_cell(
                            layout,
                            plant,
                            form,
                            f,
                            leader,
                            row_seeds,
                            time_limit,
                            knobs,
                            n_followers,
                        )
                    )
                    if progress:
                        c = cells[-1]
                        print(
                            f"{layout:8s} {plant:8s} {form:7s} {f:40s} "
                            f"{c['phi_rmse_deg']:6.1f} {c['phi_mae_deg']:6.1f} "
                            f"{c['mean_distance_m']:5.2f}  score {c['followers_score']:4.0f}"
                            f"  closest {c['closest_to_leader_m']:.2f} m"
                            f", leader {c['leader_slowest_speed_m_s']:.3f}"
                            f"-{c['leader_top_speed_m_s']:.3f} m/s"
                            f"  ({time.perf_counter() - t0:.0f} s)",
                            file=sys.stderr,
                        )
    groups = [
        [c for c in cells if (c["layout"], c["plant"], c["eq1_form"]) == (layout, plant, form)]
        for layout, _ in rows
        for plant in plants
        for form in forms
    ]
    wins = []
    for group in groups:
        first = group[0]
        best = min(c["phi_rmse_deg"] for c in group[1:]) if len(group) > 1 else np.inf
        lowest = bool(first["phi_rmse_deg"] < best)
        close = bool(first["mean_distance_m"] <= max_distance)
        wins.append(
            {
                "layout": first["layout"],
                "plant": first["plant"],
                "eq1_form": first["eq1_form"],
                "win": lowest and close,
                "lowest_rmse": lowest,
                "close": close,
            }
        )
    return {
        "leader": leader,
        "seeds": seeds,
        "first_seed": first_seed,
        "knobs": dict(knobs or {}),
        "n_followers": n_followers,
        "time_limit_s": time_limit,
        "max_distance_m": max_distance,
        "cells": cells,
        "wins": wins,
        "cells_won": sum(w["win"] for w in wins),
        "cells_lowest_rmse": sum(w["lowest_rmse"] for w in wins),
        "cells_close": sum(w["close"] for w in wins),
        "cells_total": len(wins),
        **comparison(groups, max_distance),
    }


def comparison(groups: list[list[dict]], max_distance: float) -> dict:
    """Beside the counts: the first follower's phi_sg RMSE less each other's, paired by cell,
    with a 95% t-interval over the cells (``rmse_gap_deg``), how many cells each follower keeps
    within ``max_distance`` (``cells_close_by_follower``), and in how many any of them does
    (``cells_any_close``: how far the task lets a follower come, as far as these show), and
    :func:`score_against_rmse`."""
    names = [c["follower"] for c in groups[0]] if groups else []
    return {
        "rmse_gap_deg": {
            other: mean_ci([g[0]["phi_rmse_deg"] - g[i]["phi_rmse_deg"] for g in groups])
            for i, other in enumerate(names)
            if i
        },
        "cells_close_by_follower": {
            f: sum(g[i]["mean_distance_m"] <= max_distance for g in groups)
            for i, f in enumerate(names)
        },
        "cells_any_close": sum(
            min(c["mean_distance_m"] for c in g) <= max_distance for g in groups
        ),
        **score_against_rmse(groups),
    }


def score_against_rmse(groups: list[list[dict]]) -> dict:
    """Where the followers' score and phi_sg RMSE agree: per cell, the follower with the
    highest score against the one with the lowest RMSE (``best_by_score``, ``best_by_rmse``),
    how many cells the first follower scores highest in (``cells_highest_score``) and the cells
    where the two orders pick different followers (``score_rmse_disagree``)."""
    best = [
        {
            "layout": g[0]["layout"],
            "plant": g[0]["plant"],
            "eq1_form": g[0]["eq1_form"],
            "best_by_score": max(g, key=lambda c: c["followers_score"])["follower"],
            "best_by_rmse": min(g, key=lambda c: c["phi_rmse_deg"])["follower"],
        }
        for g in groups
    ]
    first = groups[0][0]["follower"] if groups else None
    return {
        "cells_highest_score": sum(b["best_by_score"] == first for b in best),
        "score_rmse_disagree": [b for b in best if b["best_by_score"] != b["best_by_rmse"]],
    }


def markdown(out: dict) -> str:
    """The cells as a Markdown table: one row per (layout, plant, form), one column per
    follower with phi_sg RMSE / MAE (deg), mean distance (m) and the followers' score."""
    followers = list(dict.fromkeys(c["follower"] for c in out["cells"]))
    lines = [
        "| layout | plant | eq (1) | " + " | ".join(followers) + " | first wins |",
        "|---|---|---|" + "---|" * (len(followers) + 1),
    ]
    for w in out["wins"]:
        key = (w["layout"], w["plant"], w["eq1_form"])
        row = {
            c["follower"]: c
            for c in out["cells"]
            if (c["layout"], c["plant"], c["eq1_form"]) == key
        }
        figs = [
            f"{row[f]['phi_rmse_deg']:.1f}° / {row[f]['phi_mae_deg']:.1f}°, "
            f"{row[f]['mean_distance_m']:.2f} m, score {row[f]['followers_score']:.0f}"
            for f in followers
        ]
        lines.append(f"| {' | '.join(key)} | {' | '.join(figs)} | {'yes' if w['win'] else 'no'} |")
    return "\n".join(lines)
