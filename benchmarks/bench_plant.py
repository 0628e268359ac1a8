"""Cost of one 0.1 s control period on each plant, 1, 8 and 64 fish, against raw ``mj_step``.

For each MuJoCo plant and school size: ``plant.step(actions)`` (write ctrl, ``substeps``
engine steps, read the (n, 6) state) against ``mj_step(model, data, substeps)`` on a copy of
the same model in the same run, with the wake knob off and on (``wake_ratio``: on / off, the
issue-13 budget is 2 at 8 fish). Medians and p95 over ``--repeats`` blocks of ``--steps``
periods (per-period time = block time / steps). The analytic plant is listed for reference.
Readable table, then one JSON line.

    python benchmarks/bench_plant.py [--repeats 15] [--steps 50]
"""

from __future__ import annotations

import argparse
import json
import time

import mujoco
import numpy as np
from machine import machine_info

from fishmj.plants import make_plant

PLANTS = ("analytic", "mujoco", "mujoco-exact")
SCHOOLS = (1, 8, 64)


def school_states(n: int) -> np.ndarray:
    """n fish gliding forward: up to 8 fish 2 m apart, more on a 1 m grid (8 per row)."""
    if n <= 8:
        xy = [(1.0 + 2.0 * (i % 4), 2.0 + 4.0 * (i // 4)) for i in range(n)]
    else:
        xy = [(0.5 + i % 8, 0.5 + i // 8) for i in range(n)]
    return np.array([[x, y, 0.0, 0.2, 0.0, 0.0] for x, y in xy])


def per_period_us(fn, steps: int, repeats: int) -> np.ndarray:
    """Microseconds per call of ``fn`` for each of ``repeats`` blocks of ``steps`` calls."""
    out = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        for _ in range(steps):
            fn()
        out.append((time.perf_counter() - t0) / steps * 1e6)
    return np.array(out)


def bench(name: str, n: int, steps: int, repeats: int, wake: bool = False) -> dict:
    plant = make_plant(name, n_fish=n, **({"wake": "on"} if wake else {}))
    plant.reset(school_states(n))
    actions = np.random.default_rng(0).uniform([0.0, -6.0], [8.0, 6.0], size=(n, 2)) * 0.5
    plant_us = per_period_us(lambda: plant.step(actions), steps, repeats)
    row = {
        "plant": name,
        "n_fish": n,
        "wake": wake,
        "plant_us_median": float(np.median(plant_us)),
        "plant_us_p95": float(np.percentile(plant_us, 95)),
    }
    if hasattr(plant, "model"):
        model = plant.model
        data = mujoco.MjData(model)
        data.qpos[:], data.qvel[:], data.ctrl[:] = plant.data.qpos, plant.data.qvel, plant.data.ctrl
        raw_us = per_period_us(lambda: mujoco.mj_step(model, data, plant.substeps), steps, repeats)
        row.update(
            substeps=plant.substeps,
            raw_us_median=float(np.median(raw_us)),
            raw_us_p95=float(np.percentile(raw_us, 95)),
            ratio=float(np.median(plant_us) / np.median(raw_us)),
        )
    return row


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=15)
    parser.add_argument("--steps", type=int, default=50)
    args = parser.parse_args()
    rows = [
        bench(p, n, args.steps, args.repeats, wake)
        for p in PLANTS
        for n in SCHOOLS
        for wake in ((False, True) if p != "analytic" else (False,))
    ]
    for r in rows:
        if r["wake"]:
            off = next(
                o
                for o in rows
                if o["plant"] == r["plant"] and o["n_fish"] == r["n_fish"] and not o["wake"]
            )
            r["wake_ratio"] = r["plant_us_median"] / off["plant_us_median"]
    print(
        f"{'plant':13} {'fish':>4} {'wake':>4} {'plant us':>9} {'p95':>8} "
        f"{'raw mj_step us':>15} {'ratio':>6} {'wake x':>6}"
    )
    for r in rows:
        raw = f"{r['raw_us_median']:15.1f}" if "raw_us_median" in r else f"{'-':>15}"
        ratio = f"{r['ratio']:6.2f}" if "ratio" in r else f"{'-':>6}"
        wake = f"{r['wake_ratio']:6.2f}" if "wake_ratio" in r else f"{'-':>6}"
        print(
            f"{r['plant']:13} {r['n_fish']:4d} {'on' if r['wake'] else 'off':>4} "
            f"{r['plant_us_median']:9.1f} {r['plant_us_p95']:8.1f} {raw} {ratio} {wake}"
        )
    goal = max(r["ratio"] for r in rows if r["n_fish"] == 8 and "ratio" in r and not r["wake"])
    wake_8 = max(r["wake_ratio"] for r in rows if r["n_fish"] == 8 and "wake_ratio" in r)
    print(
        json.dumps(
            {
                "benchmark": "bench_plant",
                "control_period_s": 0.1,
                "repeats": args.repeats,
                "steps": args.steps,
                "results": rows,
                "max_ratio_8_fish": goal,
                "goal_ratio_8_fish": 1.5,
                "goal_met": goal <= 1.5,
                "max_wake_ratio_8_fish": wake_8,
                "goal_wake_ratio_8_fish": 2.0,
                "wake_goal_met": wake_8 <= 2.0,
                "machine": machine_info("mujoco", "numpy"),
            }
        )
    )


if __name__ == "__main__":
    main()
