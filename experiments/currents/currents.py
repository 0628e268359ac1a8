"""The water-current check (issue 30): school/square on the ``mujoco`` plant in still water and in
a 0.2 m/s current along +x, -x, +y and -y, each controller spec driving every fish.

Per controller and condition: the suite-style score, the followers' score and their phi_sg RMSE
over the task's window (means over seeds), and the score and RMSE as ratios of the controller's
own still-water figures; ``holds`` says whether a condition keeps >= 0.95 of the still-water score
with the RMSE within 1.25 x. With ``los`` among the controllers, ``score_vs_los`` is each score
over LOS's under the same current (a current slows every leader along the route, which the score
pays). The library's own study of currents is ``fishmj robustness`` (its ``current`` axis).

    python experiments/currents/currents.py --controllers nmpc,nmpc+adapt,pddpg,los --jobs 1

The records that ran it: experiments/online_estimation, nmpc_standoff, nmpc_crab,
domain_randomisation (their READMEs).
"""

from __future__ import annotations

import argparse
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from fishmj.cli.common import print_json, study_controllers, study_status
from fishmj.controllers.spec import parse_spec
from fishmj.errors import InputError
from fishmj.paths import check_output_dir
from fishmj.studies.cells import make_cell, run_cell
from fishmj.studies.grid import jsonable, run_grid
from fishmj.studies.options import add_grid_arguments, check_seeds
from fishmj.studies.robustness_grid import DIRECTIONS, QUICK_TIME_LIMITS, current
from fishmj.studies.robustness_report import BASELINE
from fishmj.studies.tables import first_errors, mean_finite, text_table, write_json

TASK, PLANT = "school/square", "mujoco"
CONDITIONS = ("still", *DIRECTIONS)
CONTROLLERS = "nmpc+adapt=off,nmpc,pddpg+adapt=off,pddpg,los"
SCORE_KEPT, RMSE_GROWTH = 0.95, 1.25  # a condition "holds" within these of still water


@dataclass
class Setup:
    """What one run covers."""

    controllers: list[str]
    seeds: int = 3
    speed: float = 0.2  # m/s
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


def means(results: list[dict]) -> dict:
    """Mean score, followers' score and followers' phi_sg RMSE of episodes."""
    return {
        "score": float(np.mean([r["score"] for r in results])),
        "followers_score": mean_finite([r["followers_score"] for r in results]),
        "phi_rmse_deg": mean_finite(
            [mean_finite([f["phi_rmse_deg"] for f in r["followers"]]) for r in results]
        ),
    }


def summarise(labelled: list[tuple[str, dict]], controllers: list[str]) -> list[dict]:
    """One row per controller and condition: means over seeds and ratios to still water."""
    rows: dict[tuple[str, str], list[dict]] = {}
    for label, rec in labelled:
        if rec["result"] is not None:
            rows.setdefault((rec["cell"]["controller"], label), []).append(rec["result"])
    out = []
    for ctrl in controllers:
        still = rows.get((ctrl, "still"))
        for label in CONDITIONS:
            if not rows.get((ctrl, label)):
                continue
            row = {"controller": ctrl, "condition": label, "n": len(rows[(ctrl, label)])}
            row |= means(rows[(ctrl, label)])
            if still:
                base = means(still)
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


def tables(rows: list[dict], controllers: list[str]) -> list[str]:
    """Each figure of the rows as a conditions x controllers table."""
    by = {(r["condition"], r["controller"]): r for r in rows}
    shown = [
        ("score", "score", "{:.0f}"),
        ("followers' score", "followers_score", "{:.0f}"),
        ("phi_sg RMSE deg", "phi_rmse_deg", "{:.1f}"),
        ("score / still", "score_ratio", "{:.3f}"),
        ("RMSE / still", "rmse_ratio", "{:.2f}"),
    ] + ([("score / los's", "score_vs_los", "{:.3f}")] if BASELINE in controllers else [])
    return [
        text_table(
            title,
            list(CONDITIONS),
            controllers,
            np.array(
                [[by.get((c, k), {}).get(key, np.nan) for k in controllers] for c in CONDITIONS],
                dtype=float,
            ),
            fmt,
        )
        for title, key, fmt in shown
    ]


def run(s: Setup, out: Path, jobs: int, backend: str) -> dict:
    """Run (or resume) the cells into ``out``; the report (also ``out/currents.json``)."""
    t0 = time.perf_counter()
    pairs = s.cells()
    records = run_grid(
        run_cell, [c for _, c in pairs], out / "cells.jsonl", jobs, backend, "currents"
    )
    rows = summarise([(label, rec) for (label, _), rec in zip(pairs, records)], s.controllers)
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


def reads_folder(spec: str) -> bool:
    """Whether PDDPG spec ``spec`` takes its policy from --policies (``np``, ``paper``)."""
    parsed = parse_spec(spec)
    return parsed.policy is None and parsed.reads_policy_folder


def parse(argv: list[str] | None) -> argparse.Namespace:
    """The command line (the grid options of fishmj's studies, plus the current)."""
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--controllers", default=CONTROLLERS, help="specs, each driving every fish")
    p.add_argument("--speed", type=float, default=Setup([]).speed, help="the current, m/s")
    p.add_argument("--time-limit", type=float, default=Setup([]).time_limit, help="s per episode")
    p.add_argument("--policies", default=None, help="folder of PDDPG policies; None: the shipped")
    add_grid_arguments(p, out="runs/currents", seeds=(1, Setup([]).seeds))
    return p.parse_args(argv)


def main(argv: list[str] | None = None) -> int:
    """Run the check; a bad argument is one stderr line and exit status 2."""
    args = parse(argv)
    try:
        controllers, policy_dir = study_controllers(args.controllers, args.policies)
        if not (0 <= args.speed < float("inf")):
            raise InputError(f"--speed {args.speed}: expected a current in m/s, finite and >= 0")
        if not (0 < args.time_limit < float("inf")):
            raise InputError(f"--time-limit {args.time_limit}: expected seconds, finite and > 0")
        unread = [c for c in controllers if c.startswith("pddpg") and not reads_folder(c)]
        if policy_dir is not None and unread:
            raise InputError(
                f"--policies {args.policies}: {', '.join(unread)} would not read it (plain pddpg "
                "is the shipped pair; pddpg+np=N and pddpg+paper read the folder)"
            )
        s = Setup(
            controllers=controllers,
            seeds=check_seeds(args.seeds) or (1 if args.quick else Setup([]).seeds),
            speed=args.speed,
            time_limit=args.time_limit,
            policy_dir=policy_dir,
        )
        report = run(s, check_output_dir("--out", args.out), args.jobs, args.backend)
    except InputError as exc:
        print(f"currents.py: error: {exc}", file=sys.stderr)
        return 2
    print("\n\n".join(report["tables"]), file=sys.stderr if args.json else sys.stdout)
    if args.json:
        print_json(jsonable(report))
    return study_status("currents", report)


if __name__ == "__main__":
    sys.exit(main())
