"""What ``+adapt`` costs per control period: the estimator alone (the current; ``=full``: and
the mass scale), and NMPC and PDDPG with and without it, in closed loop in a 0.2 m/s current
along +x.

The plant is the analytic model in the current (``fishmj.dynamics.rk4_step(..., current=)``);
the fish goes through the five fixed targets of ``bench_nmpc.py`` (``--hold`` steps each).
Per controller: median and p95 wall-clock ms per ``act`` call (the estimator's update included
with ``+adapt``), CPU ms (this thread's), and the current estimate's error at the end. Prints
a table, then one JSON line with the machine.
"""

from __future__ import annotations

import argparse
import json
import logging
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench_nmpc import FIXPOINTS, START  # noqa: E402
from machine import machine_info  # noqa: E402

from fishmj.controllers import controller_from_spec  # noqa: E402
from fishmj.controllers.adapt import OnlineEstimator  # noqa: E402
from fishmj.dynamics import rk4_step  # noqa: E402

CURRENT = np.array([0.2, 0.0])
SPECS = (
    "nmpc+adapt=off",
    "nmpc",
    "nmpc+adapt=full",
    "pddpg+adapt=off",
    "pddpg+adapt=current",
    "pddpg",
)


def closed_loop(spec: str, steps: int, hold: int) -> dict:
    """Wall and CPU ms per ``act`` of ``spec``'s leader in the current, and its estimate."""
    ctrl = controller_from_spec(spec, "leader")
    state, wall, cpu = START.copy(), [], []
    for k in range(steps):
        target = FIXPOINTS[min(k // hold, len(FIXPOINTS) - 1)]
        t0, c0 = time.perf_counter(), time.thread_time()
        action = ctrl.act(state, target)
        wall.append(time.perf_counter() - t0)
        cpu.append(time.thread_time() - c0)
        state = rk4_step(state, action, current=CURRENT)
    wall, cpu = np.array(wall[1:]) * 1e3, np.array(cpu[1:]) * 1e3  # the first builds
    est = ctrl.water_current()
    return {
        "controller": spec,
        "steps": steps,
        "median_ms": float(np.median(wall)),
        "p95_ms": float(np.percentile(wall, 95)),
        "cpu_median_ms": float(np.median(cpu)),
        "estimate_error_m_s": None if est is None else float(np.hypot(*(est - CURRENT))),
    }


def estimator_us(steps: int, mass: bool) -> dict:
    """Median and p95 microseconds of one estimator update (observe + applied)."""
    est, state, times = OnlineEstimator(mass=mass), START.copy(), []
    for k in range(steps):
        action = np.array([4.0 + 2.0 * np.sin(0.3 * k), 2.0 * np.sin(0.5 * k)])
        t0 = time.perf_counter()
        est.observe(state)
        est.applied(action)
        times.append(time.perf_counter() - t0)
        state = rk4_step(state, action, current=CURRENT)
    us = np.array(times[1:]) * 1e6
    return {"median_us": float(np.median(us)), "p95_us": float(np.percentile(us, 95))}


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument("--steps", type=int, default=500, help="closed-loop steps per controller")
    ap.add_argument("--hold", type=int, default=100, help="steps each fixed target is held")
    args = ap.parse_args(argv)
    logging.basicConfig(level=logging.ERROR, stream=sys.stderr)

    est = {mode: estimator_us(args.steps, mode == "full") for mode in ("current", "full")}
    rows = [closed_loop(spec, args.steps, args.hold) for spec in SPECS]
    for mode, e in est.items():
        print(
            f"estimator update ({mode}): median {e['median_us']:.0f} us, p95 {e['p95_us']:.0f} us"
        )
    print(f"closed loop in a {CURRENT[0]:g} m/s current, ms per control period (wall; cpu median)")
    print(f"{'controller':<20}{'median':>9}{'p95':>9}{'cpu med':>9}{'|c - c^| m/s':>14}")
    for r in rows:
        err = r["estimate_error_m_s"]
        print(
            f"{r['controller']:<20}{r['median_ms']:>9.3f}{r['p95_ms']:>9.3f}"
            f"{r['cpu_median_ms']:>9.3f}{'-' if err is None else f'{err:.4f}':>14}"
        )
    print(
        json.dumps(
            {
                "estimator": est,
                "closed_loop": rows,
                "current": CURRENT.tolist(),
                "machine": machine_info("casadi", "numpy", "torch"),
            }
        )
    )


if __name__ == "__main__":
    main()
