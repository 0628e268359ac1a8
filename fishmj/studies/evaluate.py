"""Suite-style evaluation: every BENCHMARKING task x controller x seed on one plant, scored 0-1000
(:mod:`fishmj.studies.cells`), aggregated with IQM, mean and probability of improvement and their
95 % stratified-bootstrap CIs (:mod:`fishmj.studies.stats`), and performance profiles;
``report.md`` leads with the aggregates.

On the tasks with a leader (the school tasks) the leader is ``leader`` (the shipped ``pddpg`` by
default) whatever the row, so that only the followers change there, and the tables add the
followers' score. The reference policies (``zero``, ``random``: :data:`fishmj.runner.REFERENCES`)
are rows like any controller's: the floors. Every task's score is at most 1000 (rewards in
[0, 1] per step).

Aggregates need a controller's full (seeds, tasks) matrix: a controller with a failed cell is
reported per task where it ran, listed under ``errors`` and left out of the aggregates.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from itertools import permutations
from pathlib import Path

import numpy as np

from fishmj import suite
from fishmj.files import atomic_write_text
from fishmj.studies import plots, stats
from fishmj.studies.cells import default_time_limit, make_cell, run_cell
from fishmj.studies.grid import run_grid
from fishmj.studies.tables import (
    first_errors,
    flat_row,
    group_mean,
    markdown_table,
    text_table,
    write_json,
)

TASKS = tuple(f"{d}/{t}" for d, t in suite.BENCHMARKING)
SEEDS = (5, 10)  # per task x controller: quick, full
LEADER = "pddpg"  # the school tasks' leader in every row
TAUS = np.linspace(0.0, 1000.0, 101)


@dataclass
class Setup:
    """What one evaluation covers."""

    controllers: list[str]
    tasks: list[str]
    seeds: int
    plant: str
    time_limits: dict[str, float]
    reps: int = 2000
    policy_dir: Path | None = None
    leader: str = LEADER


def setup(
    controllers: list[str],
    quick: bool,
    plant: str = "mujoco",
    seeds: int | None = None,
    tasks: list[str] | None = None,
    reps: int = 2000,
    policy_dir: Path | None = None,
    leader: str = LEADER,
) -> Setup:
    """The evaluation grid with the caller's overrides: the suite's time limits, ``SEEDS``."""
    tasks = list(tasks or TASKS)
    return Setup(
        controllers,
        tasks,
        seeds or SEEDS[not quick],
        plant,
        {t: default_time_limit(t) for t in tasks},
        reps,
        policy_dir,
        leader,
    )


def score_matrix(records: list[dict], controller: str, tasks: list[str], seeds: int) -> np.ndarray:
    """(seeds, tasks) scores of ``controller`` (NaN where a cell failed)."""
    m = np.full((seeds, len(tasks)), np.nan)
    for rec in records:
        c = rec["cell"]
        if c["controller"] == controller and rec["result"] is not None:
            m[c["seed"], tasks.index(c["task"])] = rec["result"]["score"]
    return m


def aggregates(matrices: dict[str, np.ndarray], reps: int) -> dict:
    """IQM and mean with CIs per controller, P(X > Y) for every ordered pair, profile curves."""
    agg = {
        c: {
            "iqm": stats.aggregate(m, stats.iqm, reps),
            "mean": stats.aggregate(m, lambda s: s.mean(axis=(-2, -1)), reps),
        }
        for c, m in matrices.items()
    }
    poi = [
        {"x": x, "y": y} | stats.improvement(matrices[x], matrices[y], reps)
        for x, y in permutations(matrices, 2)
    ]
    profiles = {c: stats.profile_band(m, TAUS, reps) for c, m in matrices.items()}
    return {"aggregate": agg, "probability_of_improvement": poi, "profiles": profiles}


def run(s: Setup, out: Path, jobs: int, backend: str) -> dict:
    """Run (or resume) the evaluation into ``out``; the report (also written as JSON)."""
    t0 = time.perf_counter()
    cells = [
        make_cell(t, c, s.plant, {}, seed, s.time_limits[t], s.policy_dir, leader=s.leader)
        for t in s.tasks
        for c in s.controllers
        for seed in range(s.seeds)
    ]
    records = run_grid(run_cell, cells, out / "cells.jsonl", jobs, backend, desc="eval")
    per_task = group_mean(records, lambda r: (r["cell"]["task"], r["cell"]["controller"]))
    matrices = {c: score_matrix(records, c, s.tasks, s.seeds) for c in s.controllers}
    complete = {c: m for c, m in matrices.items() if np.isfinite(m).all()}
    result = aggregates(complete, s.reps)
    profiles = result.pop("profiles")
    files = (
        {
            "performance_profile": plots.save_profiles(
                out / "performance_profile.png", TAUS, profiles
            )
        }
        if profiles
        else {}
    )
    report = {
        "study": "eval",
        "plant": s.plant,
        "tasks": s.tasks,
        "controllers": s.controllers,
        "leader": s.leader,
        "seeds": s.seeds,
        "time_limits": s.time_limits,
        "bootstrap_reps": s.reps,
        "n_cells": len(records),
        "n_errors": sum(1 for r in records if r["error"]),
        "errors": first_errors(records),
        "per_task": [
            {"task": t, "controller": c} | per_task[(t, c)]
            for t in s.tasks
            for c in s.controllers
            if (t, c) in per_task
        ],
        **result,
        "profile_taus": TAUS,
        "profile": {
            c: {"fraction": f, "ci_low": lo, "ci_high": hi} for c, (f, lo, hi) in profiles.items()
        },
        "files": {k: str(v) for k, v in files.items()},
        "cells": [flat_row(r) for r in records],
    }
    report["table"] = table(s, matrices, result, per_task)
    atomic_write_text(out / "eval.txt", report["table"] + "\n")
    report["seconds"] = time.perf_counter() - t0
    atomic_write_text(out / "report.md", markdown(report))
    write_json(out / "eval.json", report)
    return report


def followers_means(s: Setup, per_task: dict[tuple, dict]) -> tuple[list[str], np.ndarray]:
    """The tasks with followers and their mean followers' score per controller (NaN where a
    cell failed)."""
    tasks = [
        t
        for t in s.tasks
        if any("followers_score" in v for (u, _), v in per_task.items() if u == t)
    ]
    means = np.array(
        [
            [per_task.get((t, c), {}).get("followers_score", np.nan) for c in s.controllers]
            for t in tasks
        ]
    )
    return tasks, means


def table(
    s: Setup, matrices: dict[str, np.ndarray], result: dict, per_task: dict[tuple, dict]
) -> str:
    """IQM [95 % CI] per controller (the headline), then per-task mean scores (tasks x
    controllers), the followers' scores of the tasks with followers (their leader ``s.leader``)
    and P(X > Y) [95 % CI] per ordered pair."""
    agg = result["aggregate"]
    means = np.array(
        [
            [
                np.nanmean(m[:, j]) if np.isfinite(m[:, j]).any() else np.nan
                for m in matrices.values()
            ]
            for j in range(len(s.tasks))
        ]
    )
    lines = []
    for c in s.controllers:
        if c in agg:
            q = agg[c]["iqm"]
            lines.append(f"IQM {c:<12} {q['value']:6.0f}  [{q['ci_low']:.0f}, {q['ci_high']:.0f}]")
        else:
            lines.append(f"IQM {c:<12} (not aggregated: failed cells)")
    lines += ["", text_table(f"{s.plant}, {s.seeds} seeds", s.tasks, list(matrices), means), ""]
    tasks, followers = followers_means(s, per_task)
    if tasks:
        title = f"followers' score (leader {s.leader})"
        lines += [text_table(title, tasks, list(s.controllers), followers), ""]
    for p in result["probability_of_improvement"]:
        lines.append(
            f"P({p['x']} > {p['y']}) {p['value']:.2f}  [{p['ci_low']:.2f}, {p['ci_high']:.2f}]"
        )
    return "\n".join(lines)


def _figure(value: float | None) -> str:
    """A mean score as the tables print it (``–`` where none: a failed cell, JSON's null)."""
    return "–" if value is None or not np.isfinite(value) else f"{value:.0f}"


def _ci(q: dict, fmt: str = ".0f") -> str:
    return f"{q['value']:{fmt}} [{q['ci_low']:{fmt}}, {q['ci_high']:{fmt}}]"


def markdown(report: dict) -> str:
    """report.md: the headline (IQM and mean per controller, 95 % CIs) and the performance
    profiles first, then the mean score per task and P(X > Y) per ordered pair."""
    agg, controllers = report["aggregate"], report["controllers"]
    head = [
        [c, _ci(agg[c]["iqm"]), _ci(agg[c]["mean"])] if c in agg else [c, "failed cells", "–"]
        for c in controllers
    ]
    per_task = {(r["task"], r["controller"]): r for r in report["per_task"]}

    def rows(key: str) -> list[list[str]]:
        return [
            [t, *(_figure(per_task.get((t, c), {}).get(key)) for c in controllers)]
            for t in report["tasks"]
            if any(key in per_task.get((t, c), {}) for c in controllers)
        ]

    pairs = [
        [f"P({p['x']} > {p['y']})", _ci(p, ".2f")] for p in report["probability_of_improvement"]
    ]
    lines = [
        f"# Evaluation on {report['plant']}: {len(report['tasks'])} tasks x "
        f"{len(controllers)} controllers x {report['seeds']} seeds",
        "",
        "## Headline",
        "",
        *markdown_table(["controller", "IQM [95% CI]", "mean [95% CI]"], head),
        "",
        f"Scores 0-1000 over every task and seed; stratified-bootstrap CIs "
        f"({report['bootstrap_reps']} resamples).",
        "",
    ]
    if "performance_profile" in report["files"]:
        lines += ["![performance profiles](performance_profile.png)", ""]
    lines += ["## Mean score per task", "", *markdown_table(["task", *controllers], rows("score"))]
    lines += ["", "Every task's score is at most 1000 (rewards in [0, 1] per step).", ""]
    if rows("followers_score"):
        lines += [
            f"## Followers' score per task (leader `{report['leader']}`)",
            "",
            *markdown_table(["task", *controllers], rows("followers_score")),
            "",
        ]
    if pairs:
        lines += [
            "## Probability of improvement",
            "",
            *markdown_table(["pair", "P [95% CI]"], pairs),
            "",
        ]
    lines += [
        f"{report['n_cells']} cells ({report['n_errors']} failed) in {report['seconds']:.0f} s.",
        "",
    ]
    return "\n".join(lines)
