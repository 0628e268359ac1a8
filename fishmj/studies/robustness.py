"""The sim-to-sim robustness study: controllers designed on the analytic model, on MuJoCo plants.

Conditions: the zero-mismatch twin ``mujoco-exact``, the calibrated ``mujoco`` plant, and
one-knob-family sweeps of the ``mujoco`` plant around it: mass x damping (a full 3 x 3 grid),
a water current at each speed along +x, -x, +y and -y (the knob takes any (vx, vy)), a
first-order actuator lag, Gaussian sensor noise of one std on every state component (SI units;
the plant's noise RNG seeded by the cell's seed), quadratic drag, thrust and yaw-moment gain
errors and asymmetric yaw damping (:class:`fishmj.mjcf.Knobs`). The nominal value of each
sweep is the calibrated plant itself (one cell, shared). Each condition runs every task x
controller x seed. Controllers by default are what ships (:data:`CONTROLLERS`): the shipped
leader with the default follower (``pddpg``), NMPC and LOS, and beside them the paper's fixed
model (``+adapt=off``: no online current estimate) of PDDPG, of the paper-faithful follower
(``pddpg+paper+adapt=off``) and of NMPC.

Headline per controller (:func:`fishmj.studies.robustness_stats.sensitivity`): the mean score
on each distinct condition with a 95% t-interval over seeds (each seed's mean over the tasks),
the mean over the MuJoCo conditions (interval likewise), the worst condition, and the drops of
both from the exact twin relative to it. ``report.md`` (:mod:`fishmj.studies.robustness_report`)
leads with that headline and the heatmaps, then has a section per kind of mismatch.
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np

from fishmj.files import atomic_write_text
from fishmj.machine import describe
from fishmj.studies import plots, robustness_report
from fishmj.studies.cells import run_cell
from fishmj.studies.grid import run_grid
from fishmj.studies.robustness_grid import (
    AXES,
    CONTROLLERS,
    EXACT,
    LEVEL,
    SEEDS,
    TASKS,
    USER,
    Condition,
    Setup,
    setup,
    study_cells,
)
from fishmj.studies.robustness_stats import (
    findings,
    headline_table,
    n_p_effect,
    same_plant,
    sensitivity,
)
from fishmj.studies.tables import first_errors, flat_row, group_mean, text_table, write_json

__all__ = ["AXES", "CONTROLLERS", "SEEDS", "TASKS", "USER", "components", "run", "setup"]


def run(s: Setup, out: Path, jobs: int, backend: str) -> dict:
    """Run (or resume) the study into ``out``; the report (also written as JSON)."""
    t0 = time.perf_counter()
    pairs = study_cells(s)
    records = run_grid(
        run_cell, [c for _, c in pairs], out / "cells.jsonl", jobs, backend, desc="robustness"
    )
    labelled = [rec | {"condition": cond} for (cond, _), rec in zip(pairs, records)]
    means = group_mean(
        labelled, lambda r: (r["cell"]["task"], r["cell"]["controller"], r["condition"].label)
    )
    conds = list({c.label: c for c, _ in pairs}.values())
    same = same_plant(conds)
    unique = list({r["key"]: r for r in records}.values())  # a cell shared by conditions once
    report = {
        "study": "robustness",
        "tasks": s.tasks,
        "controllers": s.controllers,
        "seeds": s.seeds,
        "level": LEVEL,
        "time_limits": s.time_limits,
        "grid": s.grid,
        "axes": s.axes,
        "conditions": [
            {"axis": c.axis, "label": c.label, "plant": c.plant, "knobs": c.knobs}
            | ({"randomize": c.randomize} if c.randomize else {})
            | {"mismatched": c.mismatched, "counted_as": same[c.label]}
            for c in conds
        ],
        "n_mujoco_conditions": len({same[c.label] for c in conds if c.plant != EXACT}),
        "n_cells": len(unique),
        # the cells' own run time, whichever run of the study ran them (a resume reruns none)
        "cell_seconds": sum(r["seconds"] for r in unique),
        "n_errors": sum(1 for r in unique if r["error"]),
        "errors": first_errors(records),
        "table": [
            {
                "task": t,
                "controller": c,
                "axis": cond.axis,
                "condition": cond.label,
                "plant": cond.plant,
                "knobs": cond.knobs,
            }
            | means[(t, c, cond.label)]
            for t in s.tasks
            for c in s.controllers
            for cond in conds
            if (t, c, cond.label) in means
        ],
        "cells": [flat_row(r) for r in unique],
    }
    report["components"] = components(s, [r for r in unique if r["cell"]["plant"] != EXACT])
    report["sensitivity"] = sensitivity(labelled)
    report["n_p"] = n_p_effect(report["sensitivity"])
    report["findings"] = findings(report)
    files = figures(s, conds, means, out) | robustness_report.figures(report, out)
    report["files"] = {k: str(v) for k, v in files.items()}
    report["tables"] = [headline_table(report["sensitivity"]), *tables(s, conds, means)]
    atomic_write_text(
        out / "robustness.txt",
        "\n\n".join(report["tables"]) + "\n\n" + "\n".join(report["findings"]) + "\n",
    )
    report["seconds"] = time.perf_counter() - t0
    report["machine"] = describe()
    atomic_write_text(out / "report.md", robustness_report.markdown(report))
    write_json(out / "robustness.json", report)
    return report


def components(s: Setup, records: list[dict]) -> list[dict]:
    """What each task's score is made of, per controller over ``records`` (each MuJoCo cell
    once): the score, the episode's steps (a success ends it early), the success rate, and in
    a school the followers' score, their mean distance to their points and phi_sg RMSE over
    the window."""

    def mean(values: list) -> float | None:
        x = np.array([np.nan if v is None else v for v in values], dtype=float)
        return float(np.nanmean(x)) if np.isfinite(x).any() else None

    grouped: dict[tuple[str, str], list[dict]] = {}
    for r in records:
        if r["result"]:
            grouped.setdefault((r["cell"]["task"], r["cell"]["controller"]), []).append(r["result"])
    out = []
    for task in s.tasks:
        for ctrl in s.controllers:
            res = grouped.get((task, ctrl))
            if not res:
                continue
            followers = [f for r in res for f in r.get("followers", [])]
            out.append(
                {
                    "task": task,
                    "controller": ctrl,
                    "score": mean([r["score"] for r in res]),
                    "steps": mean([r["steps"] for r in res]),
                    "success_rate": mean([float(r["success"]) for r in res]),
                    "followers_score": mean([r.get("followers_score") for r in res]),
                    "mean_distance_m": mean([f["mean_distance_m"] for f in followers]),
                    "phi_rmse_deg": mean([f["phi_rmse_deg"] for f in followers]),
                    "n": len(res),
                }
            )
    return out


def _matrix(s: Setup, task: str, conds: list[Condition], means: dict) -> np.ndarray:
    return np.array(
        [
            [means.get((task, c, cond.label), {}).get("score", np.nan) for c in s.controllers]
            for cond in conds
        ]
    )


def tables(s: Setup, conds: list[Condition], means: dict) -> list[str]:
    """One score table per task: conditions x controllers."""
    return [
        text_table(task, [c.label for c in conds], s.controllers, _matrix(s, task, conds, means))
        for task in s.tasks
    ]


def figures(s: Setup, conds: list[Condition], means: dict, out: Path) -> dict[str, Path]:
    """Heatmaps: every condition x controller per task, and mass x damping per task x
    controller."""
    files = {
        "heatmap_conditions": plots.save_heatmaps(
            out / "robustness_conditions.png",
            [
                plots.Panel(
                    task, _matrix(s, task, conds, means), [c.label for c in conds], s.controllers
                )
                for task in s.tasks
            ],
            ncols=len(s.tasks),
        )
    }
    if "mass_damping" in s.axes:
        masses, damps = s.grid["mass"], s.grid["damping"]
        panels = [
            plots.Panel(
                f"{task} {ctrl}",
                np.array(
                    [
                        [
                            means.get((task, ctrl, f"mass {m:g} damping {d:g}"), {}).get(
                                "score", np.nan
                            )
                            for d in damps
                        ]
                        for m in masses
                    ]
                ),
                [f"{m:g}" for m in masses],
                [f"{d:g}" for d in damps],
                xlabel="damping x",
                ylabel="mass x",
            )
            for task in s.tasks
            for ctrl in s.controllers
        ]
        files["heatmap_mass_damping"] = plots.save_heatmaps(
            out / "robustness_mass_damping.png", panels, ncols=len(s.controllers)
        )
    return files
