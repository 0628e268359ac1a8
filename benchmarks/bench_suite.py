"""Cost of one dm_control ``env.step`` of a suite task against its plant's bare step.

The task layer's share of a control period: for ``fish/cruise`` (1 fish) and
``school/square`` (leader scripted by LOS, 2 followers) on each plant, ``env.step(action)``
(action mapping, the Physics's step of the plant and its ``mj_forward``, targets, markers,
observation, reward) against ``plant.step(actions)`` of an identical plant with the same
physical actions, alternating blocks in the same run. Medians and p95 over ``--repeats`` blocks
of ``--steps`` periods. Readable table, then one JSON line with the machine.

    python benchmarks/bench_suite.py [--repeats 15] [--steps 50]
"""

from __future__ import annotations

import argparse
import json
import time

import numpy as np
from machine import machine_info

from fishmj import suite
from fishmj.plants import PLANTS, make_plant

TASKS = {"fish/cruise": {}, "school/square": {"leader_controller": "los"}}


def _block(step, steps: int) -> float:
    """Microseconds per period over ``steps`` calls of ``step``."""
    t0 = time.perf_counter()
    for _ in range(steps):
        step()
    return 1e6 * (time.perf_counter() - t0) / steps


def measure(task: str, plant: str, repeats: int, steps: int) -> dict:
    env = suite.load_name(task, task_kwargs={"plant": plant, "random": 0, **TASKS[task]})
    env.reset()
    action = np.zeros(env.action_spec().shape)
    env.step(action)
    physical = env.physics.action  # what the task made of ``action`` (the leader's included)
    bare = make_plant(plant, n_fish=env.physics.n_fish)
    bare.reset(env.physics.fish_states())
    env_us, plant_us = [], []
    for _ in range(repeats):
        if env.step(action).last():
            env.reset()
        env_us.append(_block(lambda: env.step(action), steps))
        bare.reset(env.physics.fish_states())
        plant_us.append(_block(lambda: bare.step(physical), steps))
        env.reset()
    return {
        "task": task,
        "plant": plant,
        "env_us_median": float(np.median(env_us)),
        "env_us_p95": float(np.percentile(env_us, 95)),
        "plant_us_median": float(np.median(plant_us)),
        "ratio": float(np.median(env_us) / np.median(plant_us)),
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--repeats", type=int, default=15)
    parser.add_argument("--steps", type=int, default=50)
    args = parser.parse_args()
    rows = [measure(t, p, args.repeats, args.steps) for t in TASKS for p in PLANTS]
    print(f"{'task':<15} {'plant':<13} {'env.step us':>11} {'p95':>8} {'plant.step us':>13} ratio")
    for r in rows:
        print(
            f"{r['task']:<15} {r['plant']:<13} {r['env_us_median']:11.1f} {r['env_us_p95']:8.1f}"
            f" {r['plant_us_median']:13.1f} {r['ratio']:5.2f}"
        )
    print(
        json.dumps(
            {
                "benchmark": "suite_step",
                "repeats": args.repeats,
                "steps": args.steps,
                "rows": rows,
                "machine": machine_info("mujoco", "dm-control", "numpy"),
            }
        )
    )


if __name__ == "__main__":
    main()
