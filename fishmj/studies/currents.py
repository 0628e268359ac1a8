"""The water-current check of issue 30: a 0.2 m/s current along +x, -x, +y and -y.

One task (school/square on the ``mujoco`` plant, the robustness study's quick window), each
controller spec driving every fish, still water and the four currents, a few seeds. Per
controller and condition: the suite-style score (:mod:`fishmj.studies.cells`), the followers'
phi_sg RMSE over the task's window (mean over followers and seeds), and both as ratios of the
controller's own still-water figures; ``holds`` says whether a condition keeps >= 0.95 of the
still-water score with the RMSE within 1.25 x (issue 30's first must-show). With ``los`` among
the controllers, ``score_vs_los`` is each score over LOS's under the same condition: a current
slows every leader's progress along the route, which the score pays, so the issue compares
against LOS there rather than against still water.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from fishmj.studies.cells import make_cell, run_cell
from fishmj.studies.grid import run_grid
from fishmj.studies.robustness_grid import DIRECTIONS, QUICK_TIME_LIMITS, current
from fishmj.studies.robustness_report import BASELINE
from fishmj.studies.tables import first_errors, text_table, write_json

TASK = "school/square"
PLANT = "mujoco"
SPEED = 0.2  # m/s
CONDITIONS = ("still", *DIRECTIONS)
CONTROLLERS = ("nmpc+adapt=off", "nmpc", "pddpg+adapt=off", "pddpg", "los")
SEEDS = 3
SCORE_KEPT, RMSE_GROWTH = 0.95, 1.25  # the must-show's bounds


@dataclass
class Setup:
    """What one run covers."""

    controllers: list[str]
    seeds: int = SEEDS
    speed: float = SPEED
    time_limit: float = QUICK_TIME_LIMITS[TASK]
    policy_dir: Path | None = None

    def conditions(self) -> dict[str, dict]:
        """Condition label -> plant knobs: none in still water, else the current."""
        return {"still": {}} | {d: {"current": list(current(self.speed, d))} for d in DIRECTIONS}

    def cells(self) -> list[tuple[str, dict]]:
        """(condition, cell) for every condition x controller x seed."""
        return [
            (label, make_cell(TASK, ctrl, PLANT, knobs, seed, self.time_limit, self.policy_dir))
            for label, knobs in self.conditions().items()
            for ctrl in self.controllers
            for seed in range(self.seeds)
        ]


def _finite_mean(values: list) -> float:
    """The mean of the finite ``values`` (NaN when none: an episode ended before the window)."""
    finite = [v for v in values if v is not None and np.isfinite(v)]
    return float(np.mean(finite)) if finite else float("nan")


def followers_rmse(result: dict) -> float:
    """The mean phi_sg RMSE (deg) of an episode's followers over the task's window."""
    return _finite_mean([f["phi_rmse_deg"] for f in result["followers"]])


def summarise(labelled: list[tuple[str, dict]], controllers: list[str]) -> list[dict]:
    """One row per controller and condition: means over seeds and ratios to still water."""
    rows = {}
    for label, rec in labelled:
        if rec["result"] is not None:
            rows.setdefault((rec["cell"]["controller"], label), []).append(rec["result"])
    out = []
    for ctrl in controllers:
        still = rows.get((ctrl, "still"))
        for label in CONDITIONS:
            results = rows.get((ctrl, label))
            if not results:
                continue
            row = {"controller": ctrl, "condition": label, "n": len(results)} | _means(results)
            if still:
                base = _means(still)
                row["score_ratio"] = row["score"] / base["score"]
                row["rmse_ratio"] = row["phi_rmse_deg"] / base["phi_rmse_deg"]
                row["holds"] = bool(
                    row["score_ratio"] >= SCORE_KEPT and row["rmse_ratio"] <= RMSE_GROWTH
                )
            out.append(row)
    los = {r["condition"]: r["score"] for r in out if r["controller"] == BASELINE}
    for row in out:
        if row["condition"] in los:
            row["score_vs_los"] = row["score"] / los[row["condition"]]
    return out


def _means(results: list[dict]) -> dict:
    """Mean score, followers' score and followers' phi_sg RMSE of episodes."""
    return {
        "score": float(np.mean([r["score"] for r in results])),
        "followers_score": _finite_mean([r["followers_score"] for r in results]),
        "phi_rmse_deg": _finite_mean([followers_rmse(r) for r in results]),
    }


def tables(rows: list[dict], controllers: list[str]) -> list[str]:
    """Score, followers' score, followers' phi_sg RMSE and the ratios: conditions x
    controllers."""
    labels = list(CONDITIONS)
    by = {(r["condition"], r["controller"]): r for r in rows}

    def matrix(key: str) -> np.ndarray:
        return np.array(
            [[by.get((lab, c), {}).get(key, np.nan) for c in controllers] for lab in labels],
            dtype=float,
        )

    return [
        text_table("score", labels, controllers, matrix("score")),
        text_table("followers' score", labels, controllers, matrix("followers_score")),
        text_table("phi_sg RMSE deg", labels, controllers, matrix("phi_rmse_deg"), "{:.1f}"),
        text_table("score / still", labels, controllers, matrix("score_ratio"), "{:.3f}"),
        text_table("RMSE / still", labels, controllers, matrix("rmse_ratio"), "{:.2f}"),
    ] + (
        [text_table("score / los's", labels, controllers, matrix("score_vs_los"), "{:.3f}")]
        if BASELINE in controllers
        else []
    )


def run(s: Setup, out: Path, jobs: int, backend: str) -> dict:
    """Run (or resume) the cells into ``out``; the report (also ``currents.json``)."""
    t0 = time.perf_counter()
    pairs = s.cells()
    cells = [c for _, c in pairs]
    records = run_grid(run_cell, cells, out / "cells.jsonl", jobs, backend, "currents")
    labelled = [(label, rec) for (label, _), rec in zip(pairs, records)]
    rows = summarise(labelled, s.controllers)
    report = {
        "study": "currents",
        "task": TASK,
        "plant": PLANT,
        "speed": s.speed,
        "seeds": s.seeds,
        "time_limit": s.time_limit,
        "controllers": s.controllers,
        "conditions": s.conditions(),
        "n_errors": sum(1 for r in records if r["error"]),
        "errors": first_errors(records),
        "table": rows,
        "tables": tables(rows, s.controllers),
        "seconds": time.perf_counter() - t0,
    }
    write_json(out / "currents.json", report)
    return report
