"""The sim-to-sim robustness study: controllers designed on the analytic model, on MuJoCo plants.

Conditions: the zero-mismatch twin ``mujoco-exact``, the calibrated ``mujoco`` plant, and
one-knob-family sweeps of the ``mujoco`` plant around it: mass x damping (a full 3 x 3 grid),
a water current along +x, a first-order actuator lag, and Gaussian sensor noise of one std on
every state component (SI units; the plant's noise RNG seeded by the cell's seed). The nominal
value of each sweep is the calibrated plant itself (one cell, shared). Each condition runs every
task x controller x seed; the question: does PDDPG's N_p prediction (its predictor the analytic
model) help or hurt when that model is wrong?
"""

from __future__ import annotations

import json
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from fishmj.controllers import parse_spec
from fishmj.files import atomic_write_text
from fishmj.studies import plots
from fishmj.studies.cells import default_time_limit, make_cell, run_cell
from fishmj.studies.grid import run_grid
from fishmj.studies.report import first_errors, flat_row, group_mean, text_table, write_json

TASKS = ("fish/cruise", "fish/circle", "school/square")
QUICK_TIME_LIMITS = {"fish/cruise": 20.0, "fish/circle": 20.0, "school/square": 25.0}
FULL_GRID = {
    "mass": (0.7, 1.0, 1.3),
    "damping": (0.5, 1.0, 2.0),
    "current": (0.0, 0.05, 0.1, 0.2),
    "lag": (0.0, 0.1, 0.2, 0.3),
    "noise": (0.0, 0.02, 0.05, 0.1),
}
QUICK_GRID = FULL_GRID | {
    "current": (0.0, 0.1, 0.2),
    "lag": (0.0, 0.15, 0.3),
    "noise": (0.0, 0.05, 0.1),
}
AXES = ("plant", "mass_damping", "current", "lag", "noise")
EXACT = "mujoco-exact"
SEEDS = (1, 3)  # per cell: quick, full


@dataclass
class Condition:
    """One plant setting of the study: its sweep (axis), label, plant and knobs."""

    axis: str
    label: str
    plant: str = "mujoco"
    knobs: dict = field(default_factory=dict)

    def plant_kwargs(self, seed: int) -> dict:
        """The knobs of a cell of ``seed`` (noise also gets its RNG seed)."""
        return self.knobs | ({"seed": seed} if "noise_std" in self.knobs else {})


def conditions(grid: dict) -> list[Condition]:
    """Every condition of ``grid`` (values equal to the nominal give no knob)."""
    out = [Condition("plant", EXACT, EXACT), Condition("plant", "mujoco")]
    for m in grid["mass"]:
        for d in grid["damping"]:
            knobs = ({"mass_scale": m} if m != 1 else {}) | ({"damping_scale": d} if d != 1 else {})
            out.append(Condition("mass_damping", f"mass {m:g} damping {d:g}", knobs=knobs))
    out += [
        Condition("current", f"current {c:g} m/s", knobs={"current": [c, 0.0]} if c else {})
        for c in grid["current"]
    ]
    out += [Condition("lag", f"lag {t:g} s", knobs={"tau_s": t} if t else {}) for t in grid["lag"]]
    out += [
        Condition("noise", f"noise {s:g}", knobs={"noise_std": s} if s else {})
        for s in grid["noise"]
    ]
    return out


@dataclass
class Setup:
    """What one robustness run covers."""

    controllers: list[str]
    tasks: list[str]
    seeds: int
    time_limits: dict[str, float]
    grid: dict
    axes: list[str]
    policy_dir: Path | None


def setup(
    controllers: list[str],
    quick: bool,
    tasks: list[str] | None = None,
    seeds: int | None = None,
    axes: list[str] | None = None,
    policy_dir: Path | None = None,
) -> Setup:
    """The study's grid, quick or full, with the caller's overrides."""
    tasks = list(tasks or TASKS)
    return Setup(
        controllers=controllers,
        tasks=tasks,
        seeds=seeds or SEEDS[not quick],
        time_limits={
            t: QUICK_TIME_LIMITS.get(t, 20.0) if quick else default_time_limit(t) for t in tasks
        },
        grid=QUICK_GRID if quick else FULL_GRID,
        axes=list(axes or AXES),
        policy_dir=policy_dir,
    )


def study_cells(s: Setup) -> list[tuple[Condition, dict]]:
    """(condition, cell) for every condition x task x controller x seed."""
    return [
        (
            cond,
            make_cell(
                task,
                ctrl,
                cond.plant,
                cond.plant_kwargs(seed),
                seed,
                s.time_limits[task],
                s.policy_dir,
            ),
        )
        for cond in conditions(s.grid)
        if cond.axis in s.axes
        for task in s.tasks
        for ctrl in s.controllers
        for seed in range(s.seeds)
    ]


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
    report = {
        "study": "robustness",
        "tasks": s.tasks,
        "controllers": s.controllers,
        "seeds": s.seeds,
        "time_limits": s.time_limits,
        "grid": s.grid,
        "axes": s.axes,
        "n_cells": len({r["key"] for r in records}),
        "n_errors": sum(1 for r in {r["key"]: r for r in records}.values() if r["error"]),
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
        "cells": [flat_row(r) for r in {r["key"]: r for r in records}.values()],
    }
    report["sensitivity"] = sensitivity(report["table"])
    report["n_p"] = n_p_effect(report["sensitivity"])
    report["findings"] = findings(report)
    report["files"] = {k: str(v) for k, v in figures(s, conds, means, out).items()}
    report["tables"] = tables(s, conds, means)
    atomic_write_text(
        out / "robustness.txt",
        "\n\n".join(report["tables"]) + "\n\n" + "\n".join(report["findings"]) + "\n",
    )
    report["seconds"] = time.perf_counter() - t0
    write_json(out / "robustness.json", report)
    return report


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


def _identity(row: dict) -> str:
    """The plant a table row ran on (the nominal shows under several sweeps' labels)."""
    return json.dumps([row["plant"], row["knobs"]], sort_keys=True)


def sensitivity(table: list[dict]) -> dict[str, dict]:
    """Per controller, over tasks: mean score on the exact twin, on the calibrated plant, over
    the distinct MuJoCo conditions, and the worst condition (by its mean over tasks)."""
    by: dict[str, dict[str, dict[str, float]]] = {}
    labels: dict[str, str] = {}
    for row in table:
        ident = labels.setdefault(_identity(row), row["condition"])
        by.setdefault(row["controller"], {}).setdefault(ident, {})[row["task"]] = row["score"]
    out = {}
    for ctrl, conds in by.items():
        mean = {label: float(np.mean(list(v.values()))) for label, v in conds.items()}
        mujoco = {k: v for k, v in mean.items() if k != EXACT}
        worst = min(mujoco, key=mujoco.get) if mujoco else None
        out[ctrl] = {
            "exact": mean.get(EXACT, np.nan),
            "mujoco": mean.get("mujoco", np.nan),
            "mean_mujoco_conditions": float(np.mean(list(mujoco.values()))) if mujoco else np.nan,
            "worst_condition": worst,
            "worst": mujoco[worst] if worst else np.nan,
        }
    return out


def n_p_effect(sens: dict[str, dict]) -> list[dict]:
    """The PDDPG variants' sensitivity rows by N_p (and test-time prediction), ascending."""
    rows = []
    for ctrl, v in sens.items():
        options = parse_spec(ctrl).options
        if "np" in options:
            rows.append(
                {
                    "controller": ctrl,
                    "n_p": options["np"],
                    "predict_at_test": options.get("predict", True),  # PDDPG's default: on
                    "drop": v["exact"] - v["mean_mujoco_conditions"],
                }
                | v
            )
    return sorted(rows, key=lambda r: (r["predict_at_test"], r["n_p"]))


def _score(value: float, fmt: str = ".0f") -> str:
    """A score for a sentence ("n/a" where no cell ran)."""
    return format(value, fmt) if np.isfinite(value) else "n/a"


def findings(report: dict) -> list[str]:
    """Three sentences with the study's headline numbers."""
    sens, errors = report["sensitivity"], report["errors"]
    ran = ", ".join(f"{c} {_score(v['exact'])} -> {_score(v['mujoco'])}" for c, v in sens.items())
    first = (
        f"Mean score over {', '.join(report['tasks'])} from the exact twin to the "
        f"calibrated MuJoCo plant: {ran or 'no controller ran'}."
    )
    scored = [c for c, v in sens.items() if v["worst_condition"] is not None]
    if scored:
        best = max(scored, key=lambda c: sens[c]["mean_mujoco_conditions"])
        worst = min(scored, key=lambda c: sens[c]["worst"])
        n_conditions = len({_identity(r) for r in report["table"] if r["plant"] != EXACT})
        b = sens[best]
        change = _score(b["mean_mujoco_conditions"] - b["exact"], "+.0f")
        second = (
            f"Over the {n_conditions} distinct MuJoCo conditions the best mean score is "
            f"{best}'s {b['mean_mujoco_conditions']:.0f} ({change} from the twin), and "
            f"the lowest condition mean is {worst}'s {sens[worst]['worst']:.0f} under "
            f"{sens[worst]['worst_condition']}."
        )
    else:
        second = "No cell finished, so there is no robustness ranking."
    rows = report["n_p"]
    if len(rows) >= 2:
        listed = ", ".join(
            f"N_p={r['n_p']}{' +predict' if r['predict_at_test'] else ''} "
            f"{r['mean_mujoco_conditions']:.0f}"
            for r in rows
        )
        best = max(rows, key=lambda r: r["mean_mujoco_conditions"])
        third = (
            f"PDDPG mean score under mismatch by N_p: {listed}; the best is N_p="
            f"{best['n_p']}{' with test-time prediction' if best['predict_at_test'] else ''}."
        )
    elif rows:
        third = (
            f"Only one PDDPG policy ran (N_p={rows[0]['n_p']}, mean "
            f"{rows[0]['mean_mujoco_conditions']:.0f} under mismatch): no N_p comparison."
        )
    else:
        why = next((e for c, e in errors.items() if c.startswith("pddpg")), "not requested")
        third = f"PDDPG did not run ({why}), so the N_p question stays open."
    return [first, second, third]
